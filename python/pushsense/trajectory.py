"""Simulation results, in the manner of `scipy.integrate.solve_ivp`."""

from __future__ import annotations

import csv
import io
import json
import os
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .errors import field_error
from .result import Result

#: Columns of a trajectory, one entry per sample (the contract's order), as
#: the core declares them.
ARRAYS: tuple[str, ...] = tuple(_core.TRAJECTORY_ARRAYS)
#: Each column's kind: `"float"`, `"int"` or `"str"`.
KINDS: dict[str, str] = dict(_core.TRAJECTORY_COLUMNS)
#: What a trajectory holds besides its columns (a CSV's sidecar).
META = ("events", "status", "message", "warnings", "stats")

_DTYPES: dict[str, Any] = {"float": float, "int": np.int64, "str": str}

#: The NaN that events hold (one object, so that `==` on events holds after
#: a round trip: containers compare items by identity first).
NAN = float("nan")

#: Columns that files of earlier layouts lack, by group, and their values
#: there: a file written before the contact's feature was recorded (such
#: pushes ended at the first hand-over, so every sample lies on an edge),
#: one written before two-point contacts were followed (no second contact
#: anywhere), and one written before three-point contacts were followed (no
#: third contact anywhere).
_EARLIER = (
    {"feature": "edge", "vertex": -1},
    {
        "second_feature": "none",
        "second_edge": -1,
        "second_vertex": -1,
        "second_u": NAN,
        "second_s": NAN,
        "second_normal_force": 0.0,
        "second_mode": "frictionless",
    },
    {
        "third_feature": "none",
        "third_edge": -1,
        "third_vertex": -1,
        "third_u": NAN,
        "third_s": NAN,
        "third_normal_force": 0.0,
    },
)


def _canonical(v: Any) -> Any:
    """`v` (an event, or a value in one) with every NaN the shared `NAN`,
    tuples as lists and numpy scalars as Python numbers: what a JSON round
    trip gives back."""
    if isinstance(v, Mapping):
        return {str(k): _canonical(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_canonical(x) for x in v]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and v != v:
        return NAN
    return v


def _load_json(text: str) -> Any:
    return json.loads(text, parse_constant=lambda c: NAN if c == "NaN" else float(c))


def sidecar(path: str | os.PathLike) -> Path:
    """The metadata file beside a trajectory CSV: `x.csv` -> `x.meta.json`."""
    return Path(path).with_suffix(".meta.json")


class Trajectory(Result):
    """A sampled push.

    Attributes are numpy arrays, one entry per sample time `k / sample_rate`
    (up to `duration` or the stopping event), the columns the core declares
    (`ARRAYS`): `t, u, s, edge, vertex, feature, x, y, theta, vx, vy, omega,
    finger_x, finger_y, normal_force, tangential_force, mode`, then the
    second contact's `second_feature, second_edge, second_vertex, second_u,
    second_s, second_normal_force, second_mode`, and the third contact's
    `third_feature, third_edge, third_vertex, third_u, third_s,
    third_normal_force`. `feature` is the feature in contact
    (`"edge"`, `"vertex"`, `"flush"` or `"none"`); `edge` (for `edge` and
    `flush`) and `vertex` (for `vertex`) index it, -1 otherwise; `s` is NaN
    off an edge and `u` NaN without contact. A non-convex object touching
    the finger at a second place too has that contact in the `second_*`
    columns (`second_feature` `"none"` otherwise); `normal_force` is then the
    first contact's alone. A curved finger touching it at a third place too
    (the object locked in a pocket) has that contact in the `third_*`
    columns.

    `events` is a list of dicts `{"t", "kind", ...}` with kinds `vertex`,
    `edge`, `flush`, `contact_break`, `contact`, `second_contact`,
    `lift_off`, `mode_change`, `end`; an event that switches the feature
    carries `from` and `to` (`{"feature", "edge", "vertex"}`), every event
    the object's state just after it, an impact also `before` and `impulse`,
    `second_contact` and `lift_off` the `second` part that touched or let
    go. They are JSON-able
    as they are; a NaN in them is the module's `NAN`, so that events compare
    equal after a round trip through a file.

    `status` is 0 (reached `duration`), 1 (stopped by an event of the
    scenario's `stop_on`) or -1 (the integration failed); `success` is
    `status >= 0`; `message` says why. `stats` counts right-hand-side
    evaluations and steps.
    """

    t: np.ndarray
    u: np.ndarray
    s: np.ndarray
    edge: np.ndarray
    vertex: np.ndarray
    feature: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    finger_x: np.ndarray
    finger_y: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    mode: np.ndarray
    second_feature: np.ndarray
    second_edge: np.ndarray
    second_vertex: np.ndarray
    second_u: np.ndarray
    second_s: np.ndarray
    second_normal_force: np.ndarray
    second_mode: np.ndarray
    third_feature: np.ndarray
    third_edge: np.ndarray
    third_vertex: np.ndarray
    third_u: np.ndarray
    third_s: np.ndarray
    third_normal_force: np.ndarray

    def __init__(
        self,
        arrays: Mapping[str, Any],
        events: list[dict],
        status: int,
        message: str,
        stats: dict | None = None,
        warnings: list[str] | None = None,
    ):
        for k in ARRAYS:
            setattr(self, k, np.asarray(arrays[k]).astype(_DTYPES[KINDS[k]]))
        self.events = [_canonical(e) for e in events]
        self.status = int(status)
        self.message = str(message)
        self.stats = dict(stats or {})
        self.warnings = [str(w) for w in (warnings or [])]

    @classmethod
    def _from_core(cls, d: Mapping[str, Any]) -> Trajectory:
        return cls(d, d["events"], d["status"], d["message"], d.get("stats"), d.get("warnings"))

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, key: str) -> Any:
        return getattr(self, key)

    def __repr__(self) -> str:
        return f"Trajectory({len(self)} samples, status={self.status}, message={self.message!r})"

    def meta(self) -> dict[str, Any]:
        """Everything but the columns (`META`), JSON-able."""
        return {
            "events": self.events,
            "status": self.status,
            "message": self.message,
            "warnings": self.warnings,
            "stats": self.stats,
        }

    def to_dict(self) -> dict:
        """Plain JSON-able data."""
        d: dict[str, Any] = {k: getattr(self, k).tolist() for k in ARRAYS}
        d.update(
            events=self.events,
            status=self.status,
            success=self.success,
            message=self.message,
            stats=self.stats,
            warnings=self.warnings,
        )
        return d

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

    def save(self, path: str | os.PathLike) -> None:
        """Writes by the suffix: `.json` (`to_dict()`), `.npz` (the columns
        and the metadata), or `.csv`: a plain table (a header row, then one
        row per sample) with the metadata (events, status, message, warnings,
        stats) in the JSON sidecar `x.meta.json` beside `x.csv`."""
        p = Path(path)
        suffix = p.suffix.lower()
        if suffix == ".json":
            p.write_text(self.to_json() + "\n", encoding="utf-8")
        elif suffix == ".csv":
            buf = io.StringIO()
            w = csv.writer(buf, lineterminator="\n")
            w.writerow(ARRAYS)
            cols = [getattr(self, k).tolist() for k in ARRAYS]
            floats = [KINDS[k] == "float" for k in ARRAYS]
            for row in zip(*cols):
                w.writerow([repr(v) if f else v for v, f in zip(row, floats)])
            p.write_text(buf.getvalue(), encoding="utf-8")
            sidecar(p).write_text(json.dumps(self.meta(), indent=1) + "\n", encoding="utf-8")
        elif suffix == ".npz":
            np.savez(
                p,
                **{k: getattr(self, k) for k in ARRAYS},
                events=np.array(json.dumps(self.events)),
                status=np.array(self.status),
                message=np.array(self.message),
                warnings=np.array(json.dumps(self.warnings)),
                stats=np.array(json.dumps(self.stats)),
            )
        else:
            raise field_error("output", f"unknown suffix {suffix!r}; use .json, .csv or .npz")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Trajectory:
        """Reads a trajectory written by `save`: `.json`, `.npz`, or `.csv`
        with its sidecar `.meta.json` (without it: no events, status 0 and a
        warning saying the metadata is missing). A file that cannot be read
        or decoded raises `FieldError` (a `ValueError`) naming the path."""
        p = Path(path)
        if not p.is_file():
            raise field_error("trajectory", f"no such file: {p}")
        suffix = p.suffix.lower()
        if suffix == ".npz":
            arrays, meta = _read_npz(p)
        elif suffix == ".csv":
            arrays, meta = _read_csv(p)
        else:
            d = _read_json(p, p)
            if not isinstance(d, dict):
                raise field_error("trajectory", f"{p} must hold a JSON object, got {type(d).__name__}")
            arrays, meta = d, d
        return _build(cls, p, arrays, meta)


def _read_json(p: Path, named: Path) -> Any:
    try:
        return _load_json(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise field_error("trajectory", f"{named} is not readable JSON: {e}") from None


def _read_npz(p: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    meta: dict[str, Any] = {}
    try:
        z = np.load(p, allow_pickle=False)
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise ValueError("a single array, not an .npz archive")
        with z:
            arrays = {k: z[k] for k in z.files if k in ARRAYS}
            for k in META:
                if k in z.files:
                    v = z[k]
                    meta[k] = _load_json(str(v)) if k in ("events", "warnings", "stats") else v.item()
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as e:
        # json.JSONDecodeError is a ValueError.
        raise field_error("trajectory", f"{p} is not a readable trajectory .npz: {e}") from None
    return arrays, meta


def _read_csv(p: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise field_error("trajectory", f"{p} is not readable: {e}") from None
    lines = text.splitlines()
    meta: dict[str, Any] = {}
    if lines and lines[0].startswith("#"):
        # The earlier layout: the metadata as a leading JSON comment line.
        try:
            meta = _load_json(lines[0][1:])
        except json.JSONDecodeError as e:
            raise field_error("trajectory", f"{p}: its leading comment is not JSON: {e}") from None
        lines = lines[1:]
    rows = list(csv.reader(lines))
    if not rows:
        raise field_error("trajectory", f"{p} is empty (no header row)")
    header, body = rows[0], rows[1:]
    for i, r in enumerate(body):
        if len(r) != len(header):
            raise field_error("trajectory", f"{p}: row {i + 2} has {len(r)} values for {len(header)} columns")
    cols = dict(zip(header, zip(*body))) if body else {k: () for k in header}
    arrays: dict[str, Any] = {}
    for k in ARRAYS:
        if k in cols:
            arrays[k] = np.array(cols[k], dtype=str)
        elif not any(k in group for group in _EARLIER):
            raise field_error(f"trajectory.{k}", f"missing from the header of {p}")
    side = sidecar(p)
    if side.is_file():
        m = _read_json(side, side)
        if not isinstance(m, dict):
            raise field_error("trajectory", f"{side} must hold a JSON object, got {type(m).__name__}")
        meta = m
    elif not meta:
        meta = {"status": 0, "message": "", "warnings": [f"no metadata file {side.name}: events, status unknown"]}
    return arrays, meta


def _earlier_layout(arrays: Mapping[str, Any]) -> Mapping[str, Any]:
    """A file of an earlier layout (lacking a whole group of `_EARLIER`)
    read with that group filled in; any other file as it is."""
    if "t" not in arrays:
        return arrays
    n = np.atleast_1d(np.asarray(arrays["t"])).shape[0]
    out = dict(arrays)
    for group in _EARLIER:
        new = [k for k in group if k in ARRAYS]
        if new and not any(k in arrays for k in new):
            out.update({k: [group[k]] * n for k in new})
    return out


def _build(cls: type[Trajectory], p: Path, arrays: Mapping[str, Any], meta: Mapping[str, Any]) -> Trajectory:
    arrays = _earlier_layout(arrays)
    for k in ARRAYS:
        if k not in arrays:
            raise field_error(f"trajectory.{k}", f"missing from {p}")
    for k in ("status", "message"):
        if k not in meta:
            raise field_error(f"trajectory.{k}", f"missing from {p}")
    try:
        tr = cls(
            arrays, meta.get("events", []), meta["status"], meta["message"], meta.get("stats"), meta.get("warnings")
        )
    except (TypeError, ValueError) as e:
        raise field_error("trajectory", f"{p} does not hold a trajectory: {e}") from None
    n = len(tr.t)
    for k in ARRAYS:
        a = getattr(tr, k)
        if a.ndim != 1 or len(a) != n:
            raise field_error(f"trajectory.{k}", f"{p}: {a.shape} entries for {n} times")
    if not all(isinstance(e, dict) for e in tr.events):
        raise field_error("trajectory.events", f"{p}: must be a list of objects")
    return tr
