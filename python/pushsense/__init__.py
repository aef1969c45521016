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
from .friction import friction_integrals, object_properties
from .locate import Candidates, build_locate_table, locate
from .scenario import Scenario, load_scenario
from .simulate import simulate, simulate_many
from .trajectory import Trajectory

__all__ = [
    "Candidates",
    "Scenario",
    "Trajectory",
    "build_locate_table",
    "friction_integrals",
    "load_scenario",
    "locate",
    "object_properties",
    "simulate",
    "simulate_many",
    "__version__",
]
