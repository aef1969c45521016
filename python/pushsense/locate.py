"""The initial-pose observer (seed paper, Section 4.2).

    cands = ps.locate(problem)     # best first
    cands[0]["edge"], cands[0]["s"], cands[0]["pose"]
    cands.ambiguous, cands.success, cands.message

A *problem* is a scenario without `contact.edge` / `contact.s`, with the
initial finger contact `contact.u` and `readings` taken during the push:
`[{"t": 0.4, "u": ...}, {"t": 0.8, "u": ...}]` (or `{"t": [...], "u": [...]}`).
Optional `observer` settings (also as keyword arguments, which win):

- `guesses`: starting guesses per boundary feature (3 per polygon edge and
  10 on an ellipse by default, as in the paper);
- `tolerance`: Newton's tolerance on `|u(t1) - u1|` (default 1e-8, in the
  units of `u`: rad, or m for a line finger);
- `noise`: the standard deviation of the reading noise (default 0);
- `pose_tolerance`: poses whose regions differ by at most this (m, default
  1e-5) are one pose;
- `max_iterations` (default 30), `parallel` (default true; the answer is
  the same either way), `table` (a file from `build_locate_table`);
- `measurement`: what the readings' `u` is, `"contact"` or
  `"force_direction"` (the force's direction as two bending bridges report
  it, which contact friction turns off the contact normal by `atan2(T, N)`;
  then each simulated push predicts that direction from its contact forces).
  Default: the stream's own `measurement` (`ps.sense(...).readings()` says
  which), else `"contact"`. Disk and ellipse fingers only.
- `follow`: which pushes the shooting follows: `"auto"` (default: first
  those that keep their initial edge through the last reading, as the
  paper's, then, if none explains the readings, every push through its
  corners, flush contact, breaks and regained contact), `"edge"` (only the
  first kind) or `"all"` (only the second);
- `gap_force`: a reading without contact (`{"t": .., "u": None}`, or a
  stream's `valid: False`) rules out a push that touches the finger there
  with more than this force (N, default 0.02, the sensor's default
  `force_threshold`).
"""

from __future__ import annotations

import copy
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Union

from . import _core
from .errors import field_error
from .result import Result
from .scenario import read_mapping

ProblemLike = Union[Mapping[str, Any], str, os.PathLike]

_OPTIONS = (
    "guesses",
    "tolerance",
    "noise",
    "pose_tolerance",
    "max_iterations",
    "parallel",
    "table",
    "measurement",
    "follow",
    "gap_force",
)


class Candidates(list, Result):
    """The observer's answer: a list of candidate dicts, best first, each
    `{"edge", "s", "feature", "vertex", "residual", "pose": {"x", "y",
    "theta"}, "consistent", "misfits", "symmetric_to": [...]}` (`edge` is -1
    on an ellipse; `feature` is `"edge"`, or for a line finger on a polygon
    `"vertex"`, a corner start, or `"flush"`, with `s` NaN), with

    - `status`: 0 when a pose explains the readings (a candidate is
      `consistent`), 1 when none does;
    - `success`: `status == 0`;
    - `ambiguous`: two or more different poses explain the readings;
    - `message`, `accept` (the residual up to which a candidate explains the
      readings), `method` (`"shooting"` or `"table"`) and `stats`.
    """

    ambiguous: bool
    accept: float
    method: str
    stats: dict[str, Any]

    def __init__(self, result: Mapping[str, Any], problem: Mapping[str, Any]):
        super().__init__(result["candidates"])
        self.status = 0 if result["success"] else 1
        self.ambiguous = bool(result["ambiguous"])
        self.message = str(result["message"])
        self.accept = float(result["accept"])
        self.method = str(result["method"])
        self.stats = dict(result["stats"])
        self._problem = dict(problem)

    @property
    def success(self) -> bool:
        return self.status == 0

    @property
    def best(self) -> dict | None:
        return self[0] if self else None

    def to_dict(self) -> dict:
        """The command's output: `{"candidates": [...], "ambiguous", ...}`."""
        return {
            "candidates": list(self),
            "ambiguous": self.ambiguous,
            "status": self.status,
            "success": self.success,
            "message": self.message,
            "accept": self.accept,
            "method": self.method,
            "stats": self.stats,
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

    def scenario(self, i: int = 0) -> dict:
        """The problem's push started from candidate `i`: a scenario dict
        (readings and observer settings dropped) for `ps.simulate`."""
        c = self[i]
        sc = {k: copy.deepcopy(v) for k, v in self._problem.items() if k not in ("readings", "observer")}
        feature = c.get("feature", "edge")
        if feature == "vertex":
            contact = {"u": sc["contact"]["u"], "vertex": c["vertex"], "theta": c["pose"]["theta"]}
        elif feature == "flush":
            contact = {"u": sc["contact"]["u"], "edge": c["edge"]}
        else:
            contact = {"u": sc["contact"]["u"], "s": c["s"]}
            if c["edge"] >= 0:
                contact["edge"] = c["edge"]
        sc["contact"] = contact
        return sc

    def __repr__(self) -> str:
        flag = ", ambiguous" if self.ambiguous else ""
        return f"Candidates({len(self)} poses{flag}: {self.message})"


def _problem_dict(problem: ProblemLike, overrides: Mapping[str, Any]) -> dict:
    if isinstance(problem, Mapping):
        d = copy.deepcopy(dict(problem))
    elif isinstance(problem, (str, os.PathLike)):
        if not Path(problem).is_file():
            raise field_error("problem", f"no such file: {os.fspath(problem)}")
        d = read_mapping(problem)
    else:
        raise field_error("problem", f"expected a dict or a path to a JSON/TOML file, got {type(problem).__name__}")
    given = {k: v for k, v in overrides.items() if v is not None}
    if given:
        obs = d.get("observer")
        if obs is not None and not isinstance(obs, Mapping):
            raise field_error("observer", f"must be a mapping, got {type(obs).__name__}")
        obs = dict(obs or {})
        if isinstance(given.get("table"), os.PathLike):
            given["table"] = os.fspath(given["table"])
        obs.update(given)
        d["observer"] = obs
    return d


def locate(
    problem: ProblemLike,
    *,
    guesses: int | None = None,
    tolerance: float | None = None,
    noise: float | None = None,
    pose_tolerance: float | None = None,
    max_iterations: int | None = None,
    table: str | os.PathLike | None = None,
    parallel: bool | None = None,
    measurement: str | None = None,
    follow: str | None = None,
    gap_force: float | None = None,
) -> Candidates:
    """Every initial contact consistent with the readings, best first.

    Shooting: Newton's method on `u(t1; s0) = u1` from guesses along the
    boundary (a simulation per evaluation), roots merged, pushes that break
    contact, reach a vertex or touch another feature before the last reading
    dropped, the rest ranked by their residual over all readings (refined by
    least squares when the readings are not matched exactly). If none
    explains the readings, the same through every hand-over (`follow`). Contacts that
    put the object on the same region of the plane (an ellipse's `s` and
    `s + pi`, a square's edges) are one candidate (`symmetric_to`); two
    different poses that explain the readings make `ambiguous` true.

    Raises `FieldError` (a `ValueError`) naming the field for a bad problem.
    """
    d = _problem_dict(
        problem,
        dict(
            guesses=guesses,
            tolerance=tolerance,
            noise=noise,
            pose_tolerance=pose_tolerance,
            max_iterations=max_iterations,
            table=table,
            parallel=parallel,
            measurement=measurement,
            follow=follow,
            gap_force=gap_force,
        ),
    )
    return Candidates(_core.locate(d), d)


def build_locate_table(
    problem: ProblemLike,
    path: str | os.PathLike,
    *,
    resolution: int | None = None,
    parallel: bool | None = None,
) -> dict:
    """Precompiles `u(t_k; s0)` for the problem's push (shapes, friction,
    finger motion, `contact.u`, reading times) over `resolution` initial
    contacts per feature (200 per edge and 720 on an ellipse by default), in
    parallel, and writes it to `path` (JSON). Later problems with the same
    push and any readings locate from it: `locate(problem, table=path)`.
    Returns `{"path", "points", "features", "times"}`."""
    d = _problem_dict(problem, dict(parallel=parallel))
    if resolution is not None and (isinstance(resolution, bool) or not isinstance(resolution, int)):
        raise field_error("resolution", f"must be an integer, got {resolution!r}")
    out = Path(path)
    return dict(_core.build_locate_table(d, os.fspath(out), resolution))


__all__ = ["Candidates", "build_locate_table", "locate"]
