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

Observer options (`observer: {...}` or keyword arguments, which win):
`model`, `zeta` (10; 0 gives the model's open-loop prediction), `duty_cycle`
(`{"period": 0.1, "off": 0.04}` or `true` for the paper's; off by default),
`h_max` (largest RK4 step, 2e-3 s), and for an unknown edge
`convergence_period` (0.9 s), `track_tol` (2e-3 rad), `window` (0.2 s,
also the final window that decides `converged`) and `parallel` (True).
Beyond the paper: `restarts` (None): a known edge (and, searching, each
edge) is observed by a bank of observers started along the edge, one per
2.5 mm of it, the best 3 kept after `4 / zeta` s; the reported estimate is
the member whose open-loop predictions explain the readings best so far
(`k`: a bank of `k` throughout, on the known or chosen edge; 1: the paper's
single observer); `guard` (True) keeps the
estimate in a generous box so that a nearly singular Jacobian cannot throw
it to infinity (False: the paper's plain observer).

The core parses and checks the problem (every error a `FieldError` naming
the field) and holds every default: `DEFAULTS` is `_core.OBSERVE_DEFAULTS`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from . import _core
from .errors import field_error
from .result import Result
from .scenario import read_mapping

#: Every default of an observe problem, as the core defines it.
DEFAULTS: dict[str, Any] = dict(_core.OBSERVE_DEFAULTS)
#: The options an `observer` mapping (or a keyword argument) may give.
OPTION_KEYS: tuple[str, ...] = tuple(_core.OBSERVE_OPTIONS)
#: The paper's duty cycle `(period, off)` (s).
PAPER_DUTY: tuple[float, float] = tuple(DEFAULTS["paper_duty"])


class Estimate(NamedTuple):
    """The state estimate `(u, s, omega, v_t)` at `t` and the object's world
    pose `(x, y, theta)` and centroid velocity `(vx, vy)` it implies."""

    t: float
    u: float
    s: float
    omega: float
    v_t: float
    x: float
    y: float
    theta: float
    vx: float
    vy: float


def _load(problem: Any) -> dict:
    if isinstance(problem, (str, os.PathLike)):
        return read_mapping(problem, "problem")
    if hasattr(problem, "to_dict"):
        return problem.to_dict()
    if not isinstance(problem, Mapping):
        raise field_error("problem", f"must be a mapping or a file, got {type(problem).__name__}")
    return dict(problem)


def _with_options(p: dict, options: dict) -> dict:
    """`p` with the keyword `options` merged into its `observer` (keywords win)."""
    for k in options:
        if k not in OPTION_KEYS:
            raise field_error(k, f"not an observer option; known: {', '.join(OPTION_KEYS)}")
    if not options:
        return p
    o = p.get("observer")
    if o is None:
        o = {}
    if not isinstance(o, Mapping):
        raise field_error("observer", f"must be a mapping of options, got {type(o).__name__}")
    return {**p, "observer": {**o, **options}}


class ObserveResult(Result):
    """The estimate over time: arrays `t, edge, u, s, omega, v_t` (`u` is the
    estimated contact), the object's world pose `x, y, theta` and centroid
    velocity `vx, vy` (with `omega`; the finger's centre at the origin at
    the first reading), and the feature in contact (`feature`: "edge",
    "vertex", "flush" (a line finger along a whole edge) or "none"; `edge`
    -1 off an edge or flush and on an ellipse (whose boundary is its one
    "edge", `s` the parametric angle), `vertex` -1 off a corner; `s` NaN
    off an edge (a corner, flush, no contact),
    `u` and `v_t` NaN without contact); `final` is the
    last of them with `converged`, `initial_edge` the edge the estimate
    started on (given or chosen). For an unknown edge, `hypotheses` says
    what became of each edge's hypothesis.
    `status` is 0 when converged (the model explains the last `window` of
    readings open loop), 1 when not; `success` only with status 0.
    `readings_u` are the readings used, `options` the options in force."""

    def __init__(self, d: dict):
        self.t = np.asarray(d["t"], float)
        self.u = np.asarray(d["u"], float)
        self.s = np.asarray(d["s"], float)
        self.omega = np.asarray(d["omega"], float)
        self.v_t = np.asarray(d["v_t"], float)
        self.x = np.asarray(d["x"], float)
        self.y = np.asarray(d["y"], float)
        self.theta = np.asarray(d["theta"], float)
        self.vx = np.asarray(d["vx"], float)
        self.vy = np.asarray(d["vy"], float)
        self.initial_edge = int(d["edge"])
        self.edge = np.asarray(d["edges"], dtype=np.int64)
        self.feature = np.asarray(d["features"], dtype=object)
        self.vertex = np.asarray(d["vertices"], dtype=np.int64)
        self.readings_u = np.asarray(d["readings_u"], float)
        self.converged = bool(d["converged"])
        self.hypotheses = list(d.get("hypotheses", []))
        self.model = str(d["model"])
        self.n_ill_conditioned = int(d.get("n_ill_conditioned", 0))
        self.n_steps = int(d.get("n_steps", 0))
        self.options = dict(d.get("options", {}))
        self.status = int(d["status"])
        self.message = str(d["message"])

    @property
    def success(self) -> bool:
        return self.status == 0

    @property
    def final(self) -> dict:
        return {
            "feature": str(self.feature[-1]),
            "edge": int(self.edge[-1]),
            "vertex": int(self.vertex[-1]),
            "s": float(self.s[-1]),
            "omega": float(self.omega[-1]),
            "v_t": float(self.v_t[-1]),
            "x": float(self.x[-1]),
            "y": float(self.y[-1]),
            "theta": float(self.theta[-1]),
            "vx": float(self.vx[-1]),
            "vy": float(self.vy[-1]),
            "converged": self.converged,
        }

    def to_dict(self) -> dict:
        return {
            "t": self.t.tolist(),
            "edge": self.edge.tolist(),
            "feature": self.feature.tolist(),
            "vertex": self.vertex.tolist(),
            "u": self.u.tolist(),
            "s": self.s.tolist(),
            "omega": self.omega.tolist(),
            "v_t": self.v_t.tolist(),
            "x": self.x.tolist(),
            "y": self.y.tolist(),
            "theta": self.theta.tolist(),
            "vx": self.vx.tolist(),
            "vy": self.vy.tolist(),
            "final": self.final,
            "initial_edge": self.initial_edge,
            "model": self.model,
            "hypotheses": self.hypotheses,
            "n_ill_conditioned": self.n_ill_conditioned,
            "n_steps": self.n_steps,
            "status": self.status,
            "success": self.success,
            "message": self.message,
        }

    def save(self, path: str | os.PathLike) -> None:
        p = Path(path)
        if p.suffix.lower() != ".json":
            raise field_error("output", f"unknown suffix {p.suffix!r}; use .json")
        p.write_text(json.dumps(self.to_dict(), indent=1) + "\n", encoding="utf-8")

    def __repr__(self) -> str:
        f = self.final
        return (
            f"ObserveResult(feature={f['feature']}, edge={f['edge']}, vertex={f['vertex']}, s={f['s']:.6g}, "
            f"omega={f['omega']:.6g}, "
            f"v_t={f['v_t']:.6g}, x={f['x']:.6g}, y={f['y']:.6g}, theta={f['theta']:.6g}, "
            f"converged={f['converged']})"
        )


def observe(problem: Any, **options: Any) -> ObserveResult:
    """The GHO observer over all readings of `problem` (a dict or a JSON/TOML
    file); the contact edge searched for when the problem does not give it."""
    return ObserveResult(_core.observe(_with_options(_load(problem), options)))


class GHOObserver:
    """A streaming GHO observer on a known edge: feed it `update(t, u)` as
    the sensor reports (100 to 2000 Hz). Between readings it integrates the
    model with RK4, the reading interpolated linearly, so on an edge a
    stream and `observe(..., restarts=1)` on the same readings give the
    same numbers (a stream is one observer, not a bank).

    With `follow` (the default) it goes on past corners: when the estimate
    leaves its edge, the simulator's prediction from that estimate is the
    estimate (fitted to the readings once 0.15 s of them have come), and
    when the prediction has the next edge in contact and drifts from the
    readings, an observer on that edge takes over; `follow=False` keeps
    one edge. `state` says which feature is in contact.

    `problem` needs what `observe` needs except the readings; pass the first
    reading as `t0`, `u0` (or give `readings` with at least one).
    """

    def __init__(
        self,
        problem: Any,
        edge: int | None = None,
        t0: float | None = None,
        u0: float | None = None,
        follow: bool = True,
        **options: Any,
    ):
        if not isinstance(follow, bool):
            raise field_error("follow", f"must be true or false, got {follow!r}")
        p = _with_options(_load(problem), options)
        self._g = _core.GhoStream(p, edge, t0, u0, follow)
        self.model = self._g.model
        self.follow = follow

    @property
    def edge(self) -> int:
        """The edge in contact now (-1 on a corner or without contact)."""
        return self._g.edge

    @property
    def feature(self) -> str:
        """The feature in contact now: `edge`, `vertex` or `none`."""
        return self._g.feature()[0]

    def update(self, t: float, u: float) -> Estimate:
        """Advances to the reading `(t, u)`; returns the estimate there, with
        the object's world pose and velocity."""
        return Estimate(*self._g.update(float(t), float(u)))

    def update_many(self, t, u) -> dict[str, np.ndarray]:
        """Feeds arrays of readings at once (the loop in Rust); the
        estimates' arrays, with `feature`, `edge` and `vertex` at each."""
        out = self._g.update_many(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(u, dtype=float))
        out["feature"] = np.asarray(out["feature"], dtype=str)
        return out

    @property
    def estimate(self) -> Estimate:
        return Estimate(*self._g.estimate())

    @property
    def state(self) -> dict:
        e = self.estimate
        feature, edge, vertex = self._g.feature()
        return {
            "t": e.t,
            "edge": edge,
            "feature": feature,
            "vertex": vertex,
            "u": e.u,
            "s": e.s,
            "omega": e.omega,
            "v_t": e.v_t,
            "x": e.x,
            "y": e.y,
            "theta": e.theta,
            "vx": e.vx,
            "vy": e.vy,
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
