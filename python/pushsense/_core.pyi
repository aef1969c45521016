"""Typed stubs of `pushsense._core`, the Rust binding (crates/pushsense-py)."""

from collections.abc import Mapping, Sequence
from typing import Any, Literal, TypedDict

import numpy as np
from typing_extensions import NotRequired

__version__: str

# errors

class FieldError(ValueError):
    """Bad input: `field` is the dotted path of the offending field, `reason` what is wrong."""

    field: str
    reason: str

# scenario

class CoreScenario:
    """A scenario validated by the core."""

    @property
    def duration(self) -> float:
        """The push's duration (s)."""
    def sample_times(self) -> np.ndarray:
        """Sample times `k / sample_rate` up to `duration`."""
    def object_outline(self, n: int) -> list[tuple[float, float]]:
        """The object's outline in its centroid frame, `max(n, 8)` points."""

def parse_scenario(d: Mapping[str, Any]) -> CoreScenario:
    """Validates a scenario dict; `FieldError` naming the field when it is bad."""

# simulate

#: The trajectory's columns in order, as `Trajectory::columns` declares them.
TRAJECTORY_ARRAYS: tuple[str, ...]
#: `(name, kind)` of each column, kind `"float"`, `"int"` or `"str"`.
TRAJECTORY_COLUMNS: tuple[tuple[str, Literal["float", "int", "str"]], ...]

class FeatureDict(TypedDict):
    """The feature in contact: `feature`, with `edge` and `vertex` (-1 where they do not apply)."""

    feature: Literal["edge", "vertex", "flush", "none"]
    edge: int
    vertex: int

class VelocityDict(TypedDict):
    """The object's velocity."""

    vx: float
    vy: float
    omega: float

class EventDict(TypedDict):
    """An event of a push."""

    t: float
    kind: Literal[
        "vertex", "edge", "flush", "contact_break", "contact", "second_contact", "lift_off", "mode_change", "end"
    ]
    edge: NotRequired[int | None]
    vertex: NotRequired[int]
    feature: NotRequired[int]
    u: NotRequired[float]
    s: NotRequired[float]
    mode: NotRequired[Literal["frictionless", "rolling", "sliding"]]
    # the feature after (and before, under the key "from", a keyword here), and the object's state just after
    to: NotRequired[FeatureDict]
    x: NotRequired[float]
    y: NotRequired[float]
    theta: NotRequired[float]
    vx: NotRequired[float]
    vy: NotRequired[float]
    omega: NotRequired[float]
    # impacts (`flush`, `contact`): the velocities just before, the impulse (N s)
    before: NotRequired[VelocityDict]
    impulse: NotRequired[float]
    impulse_normal: NotRequired[float]
    impulse_tangential: NotRequired[float]
    # `second_contact`: the part that touched; `lift_off`: the part that let go
    second: NotRequired[FeatureDict]

class TrajectoryStats(TypedDict):
    """Integration counts and the largest pose drift (m)."""

    n_rhs: int
    n_steps: int
    n_rejected: int
    max_drift: float

class TrajectoryDict(TypedDict):
    """A simulated push: the columns (`TRAJECTORY_ARRAYS`) and the metadata."""

    t: np.ndarray
    u: np.ndarray
    s: np.ndarray
    edge: np.ndarray
    vertex: np.ndarray
    feature: list[str]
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
    mode: list[str]
    second_feature: list[str]
    second_edge: np.ndarray
    second_vertex: np.ndarray
    second_u: np.ndarray
    second_s: np.ndarray
    second_normal_force: np.ndarray
    second_mode: list[str]
    third_feature: list[str]
    third_edge: np.ndarray
    third_vertex: np.ndarray
    third_u: np.ndarray
    third_s: np.ndarray
    third_normal_force: np.ndarray
    events: list[EventDict]
    status: int
    message: str
    warnings: list[str]
    stats: TrajectoryStats

def simulate(scenario: CoreScenario) -> TrajectoryDict:
    """Simulates one scenario with the GIL released."""

def simulate_many(scenarios: Sequence[CoreScenario], parallel: bool = True) -> list[TrajectoryDict | Exception]:
    """Simulates a batch (in parallel unless told not to); a failed setup gives its exception."""

# friction

class ObjectProperties(TypedDict):
    """Mass properties and outline of an object."""

    area: float
    rho: float
    mass: float
    centroid: tuple[float, float]
    convex: bool
    outline: list[tuple[float, float]]

def friction_integrals(obj: Mapping[str, Any], v: Sequence[float], omega: float) -> tuple[np.ndarray, float]:
    """`(I1, I2)` of eq 18 at body velocity `v`, `omega`; `FieldError` for bad inputs."""

def object_properties(obj: Mapping[str, Any]) -> ObjectProperties:
    """Area, radius of gyration, mass, centroid (input frame), convexity and outline of an object dict."""

# observe

OBSERVE_DEFAULTS: dict[str, Any]
"""Every default of an observe problem (options and rule constants), from the core."""
OBSERVE_OPTIONS: list[str]
"""The options an observe problem's `observer` mapping may hold."""
LOCATE_DEFAULTS: dict[str, Any]
"""The initial-pose observer's defaults (tolerances, iterations, guesses)."""

def observe(problem: Mapping[str, Any]) -> dict[str, Any]:
    """The batch GHO observer over an observe problem; arrays, edge, status, message, hypotheses, options."""

class GhoStream:
    """The GHO observer on a known edge, fed readings in their own time; with `follow` it hands over at corners."""

    correcting: bool
    @property
    def edge(self) -> int: ...
    @property
    def model(self) -> str: ...
    def __init__(
        self,
        problem: Mapping[str, Any],
        edge: int | None = None,
        t0: float | None = None,
        u0: float | None = None,
        follow: bool = True,
    ) -> None: ...
    def feature(self) -> tuple[str, int, int]:
        """`(feature, edge, vertex)` in contact now (-1 where none)."""
    def update(self, t: float, u: float) -> tuple[float, ...]:
        """Advances to the reading `(t, u)`; returns `(t, u, s, omega, v_t, x, y, theta, vx, vy)`."""
    def update_many(self, t: np.ndarray, u: np.ndarray) -> dict[str, np.ndarray]:
        """Feeds many readings; the estimates as arrays."""
    def estimate(self) -> tuple[float, ...]:
        """The estimate now, as `update` returns it."""
    def stats(self) -> dict[str, int]:
        """`n_updates`, `n_steps`, `n_ill_conditioned`, `hand_overs`."""

def gho_table_tests(
    model: str,
    a_f: float,
    unknown_edge: bool,
    zeta: float,
    duty: tuple[float, float] | None,
    seeds: Sequence[int],
    parallel: bool = True,
    guard: bool = True,
    restarts: int | None = 1,
    rate: float = 100.0,
    noise: float = 0.0,
    bias: float = 0.0,
    radii: tuple[float, float] | None = None,
    all_pushes: bool = False,
) -> list[dict[str, Any]]: ...

# locate

class Pose(TypedDict):
    """The object's pose: centroid position (m) and orientation (rad)."""

    x: float
    y: float
    theta: float

class Twin(TypedDict):
    """A contact that puts the object on the same region of the plane as its candidate."""

    edge: int
    s: float
    residual: float
    pose: Pose

class Candidate(TypedDict):
    """An initial contact found by the observer (`edge` -1 on an ellipse)."""

    edge: int
    s: float
    residual: float
    pose: Pose
    consistent: bool
    misfits: list[float]
    symmetric_to: list[Twin]

class LocateStats(TypedDict):
    """Work counts of a locate run."""

    starts: int
    infeasible_starts: dict[str, int]
    no_root: int
    probes: int
    brackets: int
    screened: int
    fallback: bool
    guesses_per_feature: int
    roots: int
    infeasible_roots: int
    refined: int
    simulations: int
    coarse_simulations: int
    rhs_evaluations: int

class Located(TypedDict):
    """The observer's answer, best candidate first."""

    candidates: list[Candidate]
    ambiguous: bool
    success: bool
    message: str
    accept: float
    method: Literal["shooting", "table"]
    stats: LocateStats

class LocateTable(TypedDict):
    """A precompiled table written to `path`."""

    path: str
    points: int
    features: int
    times: list[float]

def locate(problem: Mapping[str, Any]) -> Located:
    """Locates a problem's initial contact with the GIL released."""

def build_locate_table(problem: Mapping[str, Any], path: str, resolution: int | None = None) -> LocateTable:
    """Builds a problem's precompiled table and writes it to `path`."""

# experiments

class Table3Result(TypedDict):
    """One Table 3 test: its verdict, errors, work and generated problem."""

    index: int
    verdict: str
    error: float
    residual: float
    runner_up: float
    candidates: int
    simulations: int
    rhs_evaluations: int
    redraws: int
    noise: float
    bias: float
    strict: bool
    ambiguous: bool
    explained: bool
    position_error: float
    angle_error: float
    readings: int
    true_edge: int
    true_s: float
    problem: dict[str, Any]

class Table3Row(TypedDict):
    """A row of Table 3 and the paper's counts for it."""

    key: str
    name: str
    support_friction: float
    paper_tests: int
    paper_successes: int

def table3_run(
    row: str,
    seed: int,
    start: int,
    count: int,
    parallel: bool = True,
    noise: float = 0.0,
    bias: float = 0.0,
    rate: float = 0.0,
) -> list[Table3Result]:
    """Runs tests `start .. start + count` of a Table 3 row, in index order."""

def table3_rows() -> list[Table3Row]:
    """The rows of Table 3."""

#: The pose error (m) below which a Table 3 test counts as a success.
POSE_CRITERION: float
