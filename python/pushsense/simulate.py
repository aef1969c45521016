"""The simulator's Python entry points."""

from __future__ import annotations

from collections.abc import Iterable

from . import _core
from .errors import FieldError, field_error
from .scenario import ScenarioLike, load_scenario
from .trajectory import Trajectory


def simulate(scenario: ScenarioLike) -> Trajectory:
    """Simulates a push.

    `scenario` is a dict in the contract's format, a path to a JSON or TOML
    file, or a `Scenario`. Returns a `Trajectory` (numpy arrays, `events`,
    `status`/`success`/`message` as `scipy.integrate.solve_ivp` results).
    Raises `FieldError` (a `ValueError`) naming the field for bad input.
    """
    sc = load_scenario(scenario)
    return Trajectory._from_core(_core.simulate(sc._core))


def simulate_many(scenarios: Iterable[ScenarioLike], parallel: bool = True) -> list[Trajectory]:
    """Simulates a batch on all cores (the GIL released); the results equal
    the serial loop's, in order. All scenarios are validated first, so bad
    input raises before any work starts."""
    scs = [load_scenario(s) for s in scenarios]
    out = _core.simulate_many([s._core for s in scs], parallel)
    trajs = []
    for i, r in enumerate(out):
        if isinstance(r, FieldError):
            raise field_error(f"scenarios[{i}].{r.field}", r.reason)
        if isinstance(r, BaseException):
            raise r
        trajs.append(Trajectory._from_core(r))
    return trajs
