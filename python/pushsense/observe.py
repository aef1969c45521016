"""The asymptotic (Gauthier-Hammouri-Othman) observer, Section 4.1 of the
seed paper: from the finger contact alone, the pose and motion of a polygon
pushed by a disk.

    est = ps.observe(problem)                    # batch: readings in, estimates out
    obs = ps.GHOObserver(problem, edge=2)        # streaming: obs.update(t, u)

A *problem* is a scenario without `contact` and `object_velocity`, with
`readings: {"t": [...], "u": [...]}` (u the contact's polar angle on the disk,
radians; optionally `"valid": [...]`, a sensor's flags, invalid readings
dropped, and `"noise"`, the readings' standard deviation in rad, which
widens the tracking tolerance to 4 of them and lowers the default gain to
3), optionally `contact: {"edge": i}` when the contact edge is known,
`initial_estimate: {"s", "omega", "v_t"}` and `observer: {...}` options.
`finger_velocity` and `finger_motion` describe the finger from the first
reading on. The model is the frictionless one, (32), when `contact_friction`
is 0 and the rolling one, (43), otherwise, unless `observer.model` says.

Observer options (`observer: {...}` or keyword arguments):
`model`, `zeta` (10; 0 gives the model's open-loop prediction), `duty_cycle`
(`{"period": 0.1, "off": 0.04}` or `true` for the paper's; off by default),
`h_max` (largest RK4 step, 2e-3 s), and for an unknown edge
`convergence_period` (0.9 s), `track_tol` (2e-3 rad), `window` (0.2 s,
also the final window that decides `converged`) and `parallel` (True).
Beyond the paper: `restarts` (4): a known edge is observed by a bank of that
many observers (the given estimate and points along the edge), the reported
estimate being the member whose open-loop predictions explain the readings
best so far (1: the paper's single observer); `guard` (True) keeps the
estimate in a generous box so that a nearly singular Jacobian cannot throw
it to infinity (False: the paper's plain observer).
"""

from __future__ import annotations

import copy
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from . import _core
from .friction import object_properties
from .scenario import read_mapping

PAPER_DUTY = (0.1, 0.04)
DEFAULTS = {
    "zeta": 10.0,
    "duty_cycle": None,
    "h_max": 2e-3,
    "convergence_period": 0.9,
    "track_tol": 2e-3,
    "window": 0.2,
    "parallel": True,
    "restarts": 4,
    "guard": True,
}
OPTION_KEYS = {"model", *DEFAULTS}
# Length (s) over which the finger's motion is set up; readings beyond it
# are refused by the core.
STREAM_HORIZON = 1e4
READING_KEYS = {"t", "u", "valid", "noise"}
NOISY_ZETA = 3.0
PROBLEM_ONLY = ("readings", "initial_estimate", "observer", "contact", "object_velocity", "sample_rate", "duration")


class Estimate(NamedTuple):
    t: float
    u: float
    s: float
    omega: float
    v_t: float


def _load(problem: Any) -> dict:
    if isinstance(problem, (str, os.PathLike)):
        return read_mapping(problem)
    if hasattr(problem, "to_dict"):
        return problem.to_dict()
    if not isinstance(problem, Mapping):
        raise ValueError(f"problem: must be a mapping or a file, got {type(problem).__name__}")
    return copy.deepcopy(dict(problem))


def _readings(p: dict) -> tuple[np.ndarray, np.ndarray]:
    r = p.get("readings")
    if r is None:
        raise ValueError('readings: required, as {"t": [...], "u": [...]}')
    valid = None
    if isinstance(r, Mapping):
        if set(r) - READING_KEYS:
            raise ValueError(f"readings: unknown keys {sorted(set(r) - READING_KEYS)}; known: {sorted(READING_KEYS)}")
        if "t" not in r or "u" not in r:
            raise ValueError("readings: needs both t and u")
        t, u = r["t"], r["u"]
        valid = r.get("valid")
    elif isinstance(r, (list, tuple)):
        try:
            t, u = [x["t"] for x in r], [x["u"] for x in r]
        except (TypeError, KeyError):
            raise ValueError('readings: a list must hold {"t", "u"} mappings') from None
    else:
        raise ValueError(f'readings: must be {{"t": [...], "u": [...]}}, got {type(r).__name__}')
    try:
        t = np.asarray(t, dtype=float).ravel()
        u = np.asarray(u, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError("readings: t and u must be numbers") from None
    if len(t) != len(u):
        raise ValueError(f"readings: t and u differ in length ({len(t)} and {len(u)})")
    if valid is not None:
        # A sensor's stream (`pushsense sense`): readings flagged invalid
        # (too little contact force) are dropped.
        valid = np.asarray(valid).ravel()
        if len(valid) != len(t) or valid.dtype.kind not in "biu":
            raise ValueError("readings.valid: must be booleans, one per reading")
        t, u = t[valid.astype(bool)], u[valid.astype(bool)]
    if len(t) < 2:
        raise ValueError("readings: needs at least two readings")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(u))):
        raise ValueError("readings: t and u must be finite")
    if np.any(np.diff(t) <= 0):
        raise ValueError("readings.t: must increase strictly")
    return t, u


def _noise(p: dict) -> float:
    """The readings' stated noise (std of u, rad), 0 if not stated."""
    r = p.get("readings")
    x = r.get("noise", 0.0) if isinstance(r, Mapping) else 0.0
    try:
        x = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"readings.noise: must be a number (rad), got {x!r}") from None
    if not (math.isfinite(x) and x >= 0):
        raise ValueError(f"readings.noise: must be finite and >= 0 (rad), got {x}")
    return x


def _options(p: dict, kwargs: dict) -> dict:
    o = dict(p.get("observer") or {})
    if not isinstance(o, Mapping):
        raise ValueError("observer: must be a mapping of options")
    unknown = set(o) - OPTION_KEYS
    if unknown:
        raise ValueError(f"observer: unknown options {sorted(unknown)}; known: {sorted(OPTION_KEYS)}")
    for k in kwargs:
        if k not in OPTION_KEYS:
            raise ValueError(f"{k}: not an observer option; known: {sorted(OPTION_KEYS)}")
    o.update(kwargs)
    out = dict(DEFAULTS)
    out.update({k: v for k, v in o.items() if v is not None or k == "duty_cycle"})
    mu_c = float(p.get("contact_friction", 0.0) or 0.0)
    out["model"] = o.get("model") or ("frictionless" if mu_c == 0 else "rolling")
    if out["model"] not in ("frictionless", "rolling"):
        raise ValueError(f'observer.model: must be "frictionless" or "rolling", got {out["model"]!r}')
    d = out["duty_cycle"]
    if d is True:
        out["duty_cycle"] = PAPER_DUTY
    elif d in (None, False):
        out["duty_cycle"] = None
    elif isinstance(d, Mapping):
        try:
            out["duty_cycle"] = (float(d["period"]), float(d["off"]))
        except (KeyError, TypeError, ValueError):
            raise ValueError("observer.duty_cycle: needs numbers period and off") from None
    else:
        try:
            a, b = d
            out["duty_cycle"] = (float(a), float(b))
        except (TypeError, ValueError):
            raise ValueError('observer.duty_cycle: true, or {"period", "off"}') from None
    for k in ("zeta", "h_max", "convergence_period", "track_tol", "window"):
        try:
            out[k] = float(out[k])
        except (TypeError, ValueError):
            raise ValueError(f"observer.{k}: must be a number, got {out[k]!r}") from None
    # Stated reading noise: the tracking tolerance (edge search, `converged`)
    # is at least 4 standard deviations, unless set explicitly.
    noise = _noise(p)
    if "track_tol" not in o:
        out["track_tol"] = max(out["track_tol"], 4.0 * noise)
    # Noisy readings: a lower gain filters them (on the Table 1 protocol at
    # 0.5 degree and 2000 Hz, zeta 3 succeeds in 89% of tests, zeta 10 in
    # 58%), unless zeta is set explicitly.
    if noise > 0 and "zeta" not in o:
        out["zeta"] = NOISY_ZETA
    out["parallel"] = bool(out["parallel"])
    out["guard"] = bool(out["guard"])
    try:
        out["restarts"] = int(out["restarts"])
    except (TypeError, ValueError):
        raise ValueError(f"observer.restarts: must be an integer >= 1, got {out['restarts']!r}") from None
    if out["restarts"] < 1:
        raise ValueError(f"observer.restarts: must be an integer >= 1, got {out['restarts']}")
    return out


def _edge_ranges(obj: Mapping) -> list[tuple]:
    props = object_properties(obj)
    if obj.get("type") != "polygon":
        raise ValueError(
            "object.type: the GHO observer is built for a polygon object (the paper's disk-polygon system)"
        )
    v = np.asarray(props["outline"], float)
    out = []
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        e = (b - a) / np.linalg.norm(b - a)
        out.append((float(a @ e), float(b @ e)))
    return out


class _Prepared(NamedTuple):
    core: Any
    t: np.ndarray
    u: np.ndarray
    edge: int | None
    estimate: tuple | None
    options: dict
    n_edges: int


def _prepare(problem: Any, kwargs: dict, edge: int | None = None) -> _Prepared:
    p = _load(problem)
    t, u = _readings(p)
    opts = _options(p, kwargs)
    if p.get("finger", {}).get("type") != "disk":
        raise ValueError("finger.type: the GHO observer is built for a disk finger (the paper's disk-polygon system)")
    if "object" not in p:
        raise ValueError("object: required")
    ranges = _edge_ranges(p["object"])
    c = p.get("contact") or {}
    if not isinstance(c, Mapping) or set(c) - {"edge"}:
        raise ValueError('contact: an observe problem may only give the known edge, as {"edge": i}')
    if edge is None and "edge" in c:
        edge = c["edge"]
    if edge is not None:
        if isinstance(edge, bool) or not isinstance(edge, (int, np.integer)) or not 0 <= int(edge) < len(ranges):
            raise ValueError(f"contact.edge: must be an integer in [0, {len(ranges)}), got {edge!r}")
        edge = int(edge)
    est = p.get("initial_estimate")
    if est is not None:
        if not isinstance(est, Mapping) or set(est) - {"s", "omega", "v_t"}:
            raise ValueError("initial_estimate: a mapping of s, omega, v_t")
        lo, hi = ranges[edge if edge is not None else 0]
        vals = []
        for k, dflt in (("s", 0.5 * (lo + hi)), ("omega", 0.0), ("v_t", None)):
            x = est.get(k, dflt)
            if x is None:
                vf = p.get("finger_velocity", [0.0, 0.0])
                x = -math.sin(u[0]) * vf[0] + math.cos(u[0]) * vf[1]
            try:
                x = float(x)
            except (TypeError, ValueError):
                raise ValueError(f"initial_estimate.{k}: must be a number, got {x!r}") from None
            if not math.isfinite(x):
                raise ValueError(f"initial_estimate.{k}: must be finite, got {x}")
            vals.append(x)
        est = tuple(vals)
    carrier = {k: v for k, v in p.items() if k not in PROBLEM_ONLY}
    e0 = edge if edge is not None else 0
    lo, hi = ranges[e0]
    carrier["contact"] = {"edge": e0, "s": 0.5 * (lo + hi), "u": float(u[0])}
    # The finger's motion is defined well past the readings (after the last
    # piece it keeps its velocity), the same for a stream and a batch.
    carrier["duration"] = STREAM_HORIZON
    carrier.pop("integrator", None)
    core = _core.parse_scenario(carrier)
    return _Prepared(core, t, u, edge, est, opts, len(ranges))


class ObserveResult:
    """The estimate over time (arrays `t, edge, u, s, omega, v_t`; `u` is the
    estimated contact) and the final `{"edge", "s", "omega", "v_t",
    "converged"}`; for an unknown edge, `hypotheses` says what became of
    each edge's hypothesis."""

    def __init__(self, d: dict, readings_u: np.ndarray, model: str):
        self.t = np.asarray(d["t"], float)
        self.u = np.asarray(d["u"], float)
        self.s = np.asarray(d["s"], float)
        self.omega = np.asarray(d["omega"], float)
        self.v_t = np.asarray(d["v_t"], float)
        self.edge = np.full(len(self.t), int(d["edge"]), dtype=np.int64)
        self.readings_u = np.asarray(readings_u, float)
        self.converged = bool(d["converged"])
        self.hypotheses = list(d.get("hypotheses", []))
        self.model = model
        self.n_ill_conditioned = int(d.get("n_ill_conditioned", 0))

    @property
    def final(self) -> dict:
        return {
            "edge": int(self.edge[-1]),
            "s": float(self.s[-1]),
            "omega": float(self.omega[-1]),
            "v_t": float(self.v_t[-1]),
            "converged": self.converged,
        }

    def to_dict(self) -> dict:
        return {
            "t": self.t.tolist(),
            "edge": self.edge.tolist(),
            "u": self.u.tolist(),
            "s": self.s.tolist(),
            "omega": self.omega.tolist(),
            "v_t": self.v_t.tolist(),
            "final": self.final,
            "model": self.model,
            "hypotheses": self.hypotheses,
            "n_ill_conditioned": self.n_ill_conditioned,
        }

    def save(self, path: str | os.PathLike) -> None:
        p = Path(path)
        if p.suffix.lower() != ".json":
            raise ValueError(f"output: unknown suffix {p.suffix!r}; use .json")
        p.write_text(json.dumps(self.to_dict(), indent=1) + "\n", encoding="utf-8")

    def __repr__(self) -> str:
        f = self.final
        return (
            f"ObserveResult(edge={f['edge']}, s={f['s']:.6g}, omega={f['omega']:.6g}, "
            f"v_t={f['v_t']:.6g}, converged={f['converged']})"
        )


def observe(problem: Any, **options: Any) -> ObserveResult:
    """The GHO observer over all readings of `problem` (a dict or a JSON/TOML
    file); the contact edge searched for when the problem does not give it."""
    pr = _prepare(problem, options)
    o = pr.options
    d = _core.observe_readings(
        pr.core,
        pr.t,
        pr.u,
        pr.edge,
        pr.estimate,
        o["model"],
        o["zeta"],
        o["duty_cycle"],
        o["h_max"],
        o["convergence_period"],
        o["track_tol"],
        o["window"],
        o["parallel"],
        o["guard"],
        o["restarts"],
    )
    return ObserveResult(d, pr.u, o["model"])


class GHOObserver:
    """A streaming GHO observer on a known edge: feed it `update(t, u)` as
    the sensor reports (100 to 2000 Hz). Between readings it integrates the
    model with RK4, the reading interpolated linearly, so a stream and
    `observe(..., restarts=1)` on the same readings give the same numbers
    (a stream is one observer, not a bank).

    `problem` needs what `observe` needs except the readings; pass the first
    reading as `t0`, `u0` (or give `readings` with at least one).
    """

    def __init__(
        self,
        problem: Any,
        edge: int | None = None,
        t0: float | None = None,
        u0: float | None = None,
        **options: Any,
    ):
        p = _load(problem)
        if t0 is not None or u0 is not None:
            if t0 is None or u0 is None:
                raise ValueError("t0, u0: give both (the first reading), or neither")
            p["readings"] = {"t": [float(t0), float(t0) + 1.0], "u": [float(u0), float(u0)]}
        elif p.get("readings") is not None:
            t, u = _readings(p)
            p["readings"] = {"t": [t[0], t[0] + 1.0], "u": [u[0], u[0]]}
        pr = _prepare(p, options, edge)
        if pr.edge is None:
            raise ValueError("contact.edge: the streaming observer needs the edge; use observe() to search for it")
        o = pr.options
        lo, hi = _edge_ranges(p["object"])[pr.edge]
        s, w, vt = pr.estimate if pr.estimate is not None else (0.5 * (lo + hi), 0.0, None)
        if vt is None:
            vf = p.get("finger_velocity", [0.0, 0.0])
            vt = -math.sin(pr.u[0]) * vf[0] + math.cos(pr.u[0]) * vf[1]
        self.edge = pr.edge
        self.model = o["model"]
        self._g = _core.make_gho(
            pr.core,
            pr.edge,
            float(pr.t[0]),
            float(pr.u[0]),
            s,
            w,
            vt,
            o["model"],
            o["zeta"],
            o["duty_cycle"],
            o["h_max"],
            o["guard"],
        )

    def update(self, t: float, u: float) -> Estimate:
        """Advances to the reading `(t, u)`; returns the estimate there."""
        return Estimate(*self._g.update(float(t), float(u)))

    def update_many(self, t, u) -> dict[str, np.ndarray]:
        """Feeds arrays of readings at once (the loop in Rust)."""
        return self._g.update_many(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(u, dtype=float))

    @property
    def estimate(self) -> Estimate:
        return Estimate(*self._g.estimate())

    @property
    def state(self) -> dict:
        e = self.estimate
        return {
            "t": e.t,
            "edge": self.edge,
            "u": e.u,
            "s": e.s,
            "omega": e.omega,
            "v_t": e.v_t,
            "model": self.model,
            "correcting": self._g.correcting,
            **self._g.stats(),
        }

    @property
    def correcting(self) -> bool:
        return self._g.correcting

    @correcting.setter
    def correcting(self, on: bool) -> None:
        self._g.correcting = bool(on)
