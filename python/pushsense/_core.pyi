from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__version__: str

class CoreScenario:
    @property
    def duration(self) -> float: ...
    def sample_times(self) -> np.ndarray: ...
    def object_outline(self, n: int) -> list[tuple[float, float]]: ...

def parse_scenario(d: Mapping[str, Any]) -> CoreScenario: ...
def simulate(scenario: CoreScenario) -> dict[str, Any]: ...
def simulate_many(scenarios: Sequence[CoreScenario], parallel: bool = True) -> list[dict[str, Any] | str]: ...
def friction_integrals(obj: Mapping[str, Any], v: Sequence[float], omega: float) -> tuple[np.ndarray, float]: ...
def object_properties(obj: Mapping[str, Any]) -> dict[str, Any]: ...

OBSERVE_DEFAULTS: dict[str, Any]
"""Every default of an observe problem (options and rule constants), from the core."""
OBSERVE_OPTIONS: list[str]
"""The options an observe problem's `observer` mapping may hold."""
LOCATE_DEFAULTS: dict[str, Any]
"""The initial-pose observer's defaults (tolerances, iterations, guesses)."""

def observe(problem: Mapping[str, Any]) -> dict[str, Any]:
    """The batch GHO observer over an observe problem; arrays, edge, status, message, hypotheses, options."""

class GhoStream:
    """One GHO observer on a known edge, fed readings in their own time."""

    correcting: bool
    @property
    def edge(self) -> int: ...
    @property
    def model(self) -> str: ...
    def __init__(
        self, problem: Mapping[str, Any], edge: int | None = None, t0: float | None = None, u0: float | None = None
    ) -> None: ...
    def update(self, t: float, u: float) -> tuple[float, float, float, float, float]:
        """Advances to the reading `(t, u)`; returns `(t, u, s, omega, v_t)`."""
    def update_many(self, t: np.ndarray, u: np.ndarray) -> dict[str, np.ndarray]:
        """Feeds many readings; the estimates as arrays."""
    def estimate(self) -> tuple[float, float, float, float, float]:
        """The estimate now: `(t, u, s, omega, v_t)`."""
    def stats(self) -> dict[str, int]:
        """`n_updates`, `n_steps`, `n_ill_conditioned`."""

def gho_table_tests(
    model: str,
    a_f: float,
    unknown_edge: bool,
    zeta: float,
    duty: tuple[float, float] | None,
    seeds: Sequence[int],
    parallel: bool = True,
    guard: bool = True,
    restarts: int = 1,
    rate: float = 100.0,
    noise: float = 0.0,
    bias: float = 0.0,
) -> list[dict[str, Any]]: ...
def locate(problem: Mapping[str, Any]) -> dict[str, Any]: ...
def build_locate_table(problem: Mapping[str, Any], path: str, resolution: int | None = None) -> dict[str, Any]: ...
def table3_run(
    row: str,
    seed: int,
    start: int,
    count: int,
    parallel: bool = True,
    noise: float = 0.0,
    bias: float = 0.0,
    rate: float = 0.0,
) -> list[dict[str, Any]]: ...
def table3_rows() -> list[dict[str, Any]]: ...

POSE_CRITERION: float
