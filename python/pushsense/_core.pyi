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

class CoreGho:
    correcting: bool
    def update(self, t: float, u: float) -> tuple[float, float, float, float, float]: ...
    def update_many(self, t: np.ndarray, u: np.ndarray) -> dict[str, np.ndarray]: ...
    def estimate(self) -> tuple[float, float, float, float, float]: ...
    def stats(self) -> dict[str, int]: ...

def make_gho(
    scenario: CoreScenario,
    edge: int,
    t0: float,
    u0: float,
    s: float,
    omega: float,
    v_t: float,
    model: str,
    zeta: float,
    duty: tuple[float, float] | None,
    h_max: float,
    guard: bool = True,
) -> CoreGho: ...
def observe_readings(
    scenario: CoreScenario,
    t: np.ndarray,
    u: np.ndarray,
    edge: int | None,
    estimate: tuple[float, float, float] | None,
    model: str,
    zeta: float,
    duty: tuple[float, float] | None,
    h_max: float,
    convergence_period: float,
    track_tol: float,
    window: float,
    parallel: bool,
    guard: bool = True,
    restarts: int = 1,
) -> dict[str, Any]: ...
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
