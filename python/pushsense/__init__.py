"""pushsense: pose and motion of a pushed planar object from fingertip contact.

A translating finger pushes a planar object of known shape across a table
with Coulomb support friction; the only sensing is where the contact sits on
the fingertip. This package simulates such pushes (a Rust core, `pushcore`)
and estimates where the object started from the contact (`locate`, the
seed paper's initial-pose observer).

    import pushsense as ps
    traj = ps.simulate("examples/disk_polygon.json")
    traj.u, traj.s, traj.events

Units are SI, angles radians, polygons counter-clockwise.
"""

from ._core import __version__
from .errors import FieldError
from .friction import friction_integrals, object_properties
from .locate import Candidates, build_locate_table, locate
from .observe import GHOObserver, ObserveResult, observe
from .scenario import Scenario, load_scenario
from .sensor import Calibration, SenseResult, SensorParams, calibrate, sense
from .simulate import simulate, simulate_many
from .trajectory import Trajectory

__all__ = [
    "Calibration",
    "Candidates",
    "FieldError",
    "GHOObserver",
    "ObserveResult",
    "Scenario",
    "SenseResult",
    "SensorParams",
    "Trajectory",
    "build_locate_table",
    "calibrate",
    "friction_integrals",
    "load_scenario",
    "locate",
    "object_properties",
    "observe",
    "sense",
    "simulate",
    "simulate_many",
    "__version__",
]


def __getattr__(name):
    # `pushsense.observability` imports sympy (about 0.3 s): loaded on first use.
    if name == "observability":
        import importlib

        return importlib.import_module(".observability", __name__)
    raise AttributeError(f"module 'pushsense' has no attribute {name!r}")
