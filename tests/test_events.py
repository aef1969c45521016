"""Events: each named in `stop_on` stops the trajectory, is reported with its
time, and the time is located to 1e-9 s (checked against a run at far tighter
tolerance)."""

import math

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario

TIGHT = {"method": "dopri5", "rtol": 1e-13, "atol": 1e-16}

U_SHAPE = [[0, 0], [0.08, 0], [0.08, 0.05], [0.06, 0.05], [0.06, 0.01], [0.02, 0.01], [0.02, 0.05], [0, 0.05]]

CASES = {
    # The disk slides to the end of a rectangle's edge.
    "vertex": scenario(
        object={"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.04, 0.03], [0, 0.03]], "mass": 0.1},
        contact={"edge": 0, "s": 0.015, "u": math.pi / 2},
        finger_motion=[{"duration": 0.8, "acceleration": [0.0, 0.3]}],
    ),
    # Inside a U, the object turns until an arm touches the disk.
    "second_contact": scenario(
        finger={"type": "disk", "radius": 0.008},
        object={"type": "polygon", "vertices": U_SHAPE, "mass": 0.1},
        contact={"edge": 4, "s": 0.004, "u": -math.pi / 2},
        finger_motion=[{"duration": 0.8, "acceleration": [0.0, -0.3]}],
    ),
    # The finger brakes harder than friction can stop the object.
    "contact_break": scenario(
        finger_velocity=[0.0, 0.2],
        contact={"edge": 0, "s": 0.004, "u": math.pi / 2},
        finger_motion=[{"duration": 0.8, "acceleration": [0.0, -4.0]}],
    ),
    # Friction stops the object while the finger brakes gently, then the
    # finger pulls back: contact breaks when the object is at rest.
    "contact_break_at_rest": scenario(
        finger_velocity=[0.0, 0.1],
        contact={"edge": 0, "s": 0.004, "u": math.pi / 2},
        finger_motion=[{"duration": 0.8, "acceleration": [0.0, -1.0]}],
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_event_stops_the_push_and_is_located(name):
    kind = name.replace("_at_rest", "")
    d = dict(CASES[name], stop_on=[kind])
    a = ps.simulate(d)
    b = ps.simulate(dict(d, integrator=TIGHT))
    assert a.status == 1 and a.success, a.message
    assert [e["kind"] for e in a.events] == [kind]
    ta, tb = a.events[0]["t"], b.events[0]["t"]
    assert abs(ta - tb) < 1e-9, (ta, tb)
    assert a.t[-1] <= ta and len(a) == math.floor(ta * 100) + 1
    assert kind in a.message


def test_vertex_event_sits_on_the_vertex():
    tr = ps.simulate(dict(CASES["vertex"], stop_on=["vertex"]))
    ev = tr.events[0]
    assert ev["vertex"] == 1 and ev["s"] == pytest.approx(0.02, abs=1e-10)


def test_braking_harder_than_friction_lets_go_at_once_with_no_force():
    # The finger brakes at 4 m/s^2, harder than support friction (0.3 g)
    # can slow the object: the contact lets go at t = 0, and its sample
    # there carries no force (a unilateral contact never pulls).
    d = dict(CASES["contact_break"], stop_on=["contact_break"])
    ev = ps.simulate(d)["events"][0]
    assert ev["kind"] == "contact_break" and ev["t"] == 0.0
    dense = ps.simulate(dict(d, sample_rate=20000, integrator=TIGHT))
    assert dense.t[-1] <= ev["t"] + 1e-9
    assert dense.normal_force[-1] == 0.0 and dense.tangential_force[-1] == 0.0


def test_pulling_away_breaks_contact_at_once():
    d = scenario(finger_motion=[{"duration": 0.8, "acceleration": [0.0, -0.3]}], stop_on=["contact_break"])
    tr = ps.simulate(d)
    assert tr.status == 1 and tr.events[0]["kind"] == "contact_break" and tr.events[0]["t"] == 0.0
    assert len(tr) == 1


def test_resting_contact_without_push_stays_at_rest_then_pushes():
    d = scenario(
        finger_motion=[{"duration": 0.3, "acceleration": [0.0, 0.0]}, {"duration": 0.5, "acceleration": [0.0, 0.25]}]
    )
    tr = ps.simulate(d)
    assert tr.status == 0, tr.message
    still = tr.t <= 0.3
    assert np.all(tr.vx[still] == 0) and np.all(tr.omega[still] == 0)
    assert tr.vy[-1] > 0.05
