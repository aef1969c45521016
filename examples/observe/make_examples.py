"""Writes the observer examples from simulated pushes (run from anywhere):
a problem (readings, no contact) and the true trajectory to draw against.

    python3 examples/observe/make_examples.py
"""

import json
import pathlib

import pushsense as ps

HERE = pathlib.Path(__file__).resolve().parent

HEXAGON = [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03], [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]


def write(name, scenario, known_edge=False, description=""):
    tr = ps.simulate(scenario)
    assert tr.status == 0, tr.message
    problem = {k: v for k, v in scenario.items() if k not in ("contact", "object_velocity", "sample_rate", "duration")}
    problem["description"] = description
    problem["readings"] = {"t": tr.t.tolist(), "u": tr.u.tolist()}
    if known_edge:
        problem["contact"] = {"edge": scenario["contact"]["edge"]}
    (HERE / f"{name}.json").write_text(json.dumps(problem, indent=1) + "\n")
    tr.save(HERE / f"{name}_truth.json")


base = {
    "finger": {"type": "disk", "radius": 0.01},
    "object": {"type": "polygon", "vertices": HEXAGON, "mass": 0.2},
    "support_friction": 0.3,
    "contact_friction": 0.0,
    "gravity": 9.81,
    "contact": {"edge": 3, "s": -0.004, "u": 1.5},
    "object_velocity": {"omega": 0.3, "v_t": 0.004},
    "finger_velocity": [0.0, 0.05],
    "finger_motion": [{"duration": 1.5, "acceleration": [0.0, 0.025]}],
    "duration": 1.5,
    "sample_rate": 100,
}
write(
    "hexagon_unknown_edge",
    base,
    description="A disk (1 cm) at 5 cm/s, accelerating at 2.5 cm/s^2, pushes a hexagon "
    "with frictionless contact; 100 Hz readings for 1.5 s; the contact edge (3) is not given.",
)
# Rolling: from rest (a start from rest has no slip), finger friction 1.
rolling = {k: v for k, v in base.items() if k != "object_velocity"}
rolling.update(
    contact_friction=1.0,
    finger_velocity=[0.0, 0.0],
    finger_motion=[{"duration": 0.9, "acceleration": [0.0, 0.25]}],
    duration=0.9,
)
write(
    "hexagon_rolling_known_edge",
    rolling,
    known_edge=True,
    description="The hexagon pushed from rest (0.25 m/s^2) with finger friction 1, so it rolls; the edge is known.",
)
