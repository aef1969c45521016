"""Simulation results, in the manner of `scipy.integrate.solve_ivp`."""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

#: Columns of a trajectory, one entry per sample (the contract's order).
ARRAYS = (
    "t",
    "u",
    "s",
    "edge",
    "x",
    "y",
    "theta",
    "vx",
    "vy",
    "omega",
    "finger_x",
    "finger_y",
    "normal_force",
    "tangential_force",
    "mode",
)


class Trajectory:
    """A sampled push.

    Attributes are numpy arrays, one entry per sample time `k / sample_rate`
    (up to `duration` or the stopping event): `t, u, s, edge, x, y, theta,
    vx, vy, omega, finger_x, finger_y, normal_force, tangential_force, mode`.
    `events` is a list of dicts `{"t", "kind", ...}` with kinds
    `contact_break`, `vertex`, `second_contact`, `mode_change`, `end`.
    `status` is 0 (reached `duration`), 1 (stopped by an event) or -1 (the
    integration failed); `success` is `status >= 0`; `message` says why.
    `stats` counts right-hand-side evaluations and steps.
    """

    t: np.ndarray
    u: np.ndarray
    s: np.ndarray
    edge: np.ndarray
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

    def __init__(
        self,
        arrays: dict[str, Any],
        events: list[dict],
        status: int,
        message: str,
        stats: dict | None = None,
        warnings: list[str] | None = None,
    ):
        for k in ARRAYS:
            a = np.asarray(arrays[k])
            if k == "mode":
                a = a.astype(str)
            elif k == "edge":
                a = a.astype(np.int64)
            else:
                a = a.astype(float)
            setattr(self, k, a)
        self.events = list(events)
        self.status = int(status)
        self.message = str(message)
        self.stats = dict(stats or {})
        self.warnings = [str(w) for w in (warnings or [])]

    @classmethod
    def _from_core(cls, d: dict) -> Trajectory:
        return cls(d, d["events"], d["status"], d["message"], d.get("stats"), d.get("warnings"))

    @property
    def success(self) -> bool:
        return self.status >= 0

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, key: str) -> Any:
        return getattr(self, key)

    def __repr__(self) -> str:
        return f"Trajectory({len(self)} samples, status={self.status}, message={self.message!r})"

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
        """Writes `.json`, `.csv` (events as a leading `#` comment line) or
        `.npz`, by the suffix."""
        p = Path(path)
        suffix = p.suffix.lower()
        if suffix == ".json":
            p.write_text(self.to_json() + "\n", encoding="utf-8")
        elif suffix == ".csv":
            buf = io.StringIO()
            head = {"events": self.events, "status": self.status, "message": self.message, "warnings": self.warnings}
            buf.write("# " + json.dumps(head) + "\n")
            w = csv.writer(buf, lineterminator="\n")
            w.writerow(ARRAYS)
            cols = [getattr(self, k) for k in ARRAYS]
            for i in range(len(self)):
                w.writerow([c[i] if k in ("mode", "edge") else repr(float(c[i])) for k, c in zip(ARRAYS, cols)])
            p.write_text(buf.getvalue(), encoding="utf-8")
        elif suffix == ".npz":
            np.savez(
                p,
                **{k: getattr(self, k) for k in ARRAYS},
                events=np.array(json.dumps(self.events)),
                status=np.array(self.status),
                message=np.array(self.message),
                warnings=np.array(json.dumps(self.warnings)),
            )
        else:
            raise ValueError(f"output: unknown suffix {suffix!r}; use .json, .csv or .npz")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Trajectory:
        """Reads a trajectory written by `save` (`.json` or `.npz`)."""
        p = Path(path)
        if p.suffix.lower() == ".npz":
            z = np.load(p)
            warnings = json.loads(str(z["warnings"])) if "warnings" in z.files else []
            return cls(
                {k: z[k] for k in ARRAYS},
                json.loads(str(z["events"])),
                int(z["status"]),
                str(z["message"]),
                None,
                warnings,
            )
        d = json.loads(p.read_text(encoding="utf-8"))
        return cls(d, d["events"], d["status"], d["message"], d.get("stats"), d.get("warnings"))
