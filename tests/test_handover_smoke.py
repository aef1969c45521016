"""Smoke tests of the hand-over outputs: the per-sample feature and corner,
events with `from`, `to` and the state after, impacts with the velocities
before and the impulse, `stop_on`."""

import math

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario

LEGACY = ["vertex", "contact_break", "second_contact"]

BOX = {"type": "polygon", "vertices": [[-0.02, -0.015], [0.02, -0.015], [0.02, 0.015], [-0.02, 0.015]], "mass": 0.1}

# The disk slides off the end of a rectangle's edge, rolls round the corner
# and lets go.
CORNER = scenario(
    object={"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.04, 0.03], [0, 0.03]], "mass": 0.1},
    contact={"edge": 0, "s": 0.015, "u": math.pi / 2},
    finger_motion=[{"duration": 0.8, "acceleration": [0.0, 0.3]}],
)


def line_push(contact, normal=(0.0, 1.0), obj=BOX):
    return scenario(
        finger={"type": "line", "normal": list(normal)},
        object=obj,
        contact=contact,
        finger_motion=[{"duration": 1.0, "acceleration": [0.0, 0.3]}],
        duration=1.0,
    )


def test_feature_arrays_follow_the_contact_round_a_corner():
    tr = ps.simulate(CORNER)
    assert tr.status == 0, tr.message
    kinds = [e["kind"] for e in tr.events]
    assert kinds[:2] == ["vertex", "contact_break"] and kinds[-1] == "end"
    assert tr.feature.dtype.kind == "U" and set(tr.feature) == {"edge", "vertex", "none"}
    on_edge, on_corner, free = tr.feature == "edge", tr.feature == "vertex", tr.feature == "none"
    assert np.all(tr.vertex[on_corner] == 1) and np.all(tr.vertex[~on_corner] == -1)
    assert np.all(tr.edge[on_edge] == 0) and np.all(tr.edge[~on_edge] == -1)
    assert np.all(np.isnan(tr.s[~on_edge])) and np.all(np.isfinite(tr.s[on_edge]))
    assert np.all(np.isnan(tr.u[free])) and np.all(np.isfinite(tr.u[~free]))
    assert np.all(tr.normal_force[free] == 0) and np.all(tr.normal_force >= -1e-9)
    v = tr.events[0]
    assert v["from"] == {"feature": "edge", "edge": 0, "vertex": -1}
    assert v["to"] == {"feature": "vertex", "edge": -1, "vertex": 1}
    for k in ("x", "y", "theta", "vx", "vy", "omega"):
        assert math.isfinite(v[k])
    # The corner sits on the disk at the hand-over.
    assert v["s"] == pytest.approx(0.02, abs=1e-10)


def test_stop_on_reproduces_the_earlier_push_sample_for_sample():
    full = ps.simulate(CORNER)
    stopped = ps.simulate(dict(CORNER, stop_on=LEGACY))
    assert stopped.status == 1 and [e["kind"] for e in stopped.events] == ["vertex"]
    n = len(stopped)
    for k in ("t", "u", "s", "x", "y", "theta", "vx", "vy", "omega", "normal_force"):
        np.testing.assert_array_equal(getattr(stopped, k), getattr(full, k)[:n])
    assert stopped.events[0]["t"] == full.events[0]["t"]


def test_a_line_finger_pivots_on_a_corner_until_the_edge_lands_flush():
    tr = ps.simulate(line_push({"vertex": 0, "u": 0.005, "theta": 0.3}))
    assert tr.status == 0, tr.message
    flush = [e for e in tr.events if e["kind"] == "flush"]
    assert len(flush) == 1
    e = flush[0]
    assert e["from"]["feature"] == "vertex" and e["to"] == {"feature": "flush", "edge": 0, "vertex": -1}
    assert set(e["before"]) == {"vx", "vy", "omega"} and e["impulse"] > 0
    assert e["omega"] == pytest.approx(0.0, abs=1e-12) and e["before"]["omega"] < 0
    after = tr.t > e["t"]
    assert np.all(tr.feature[after] == "flush") and np.all(tr.edge[after] == 0)
    assert np.allclose(tr.theta[after], 0.0, atol=1e-9)
    # Plastic: the kinetic energy in the finger's frame does not grow.
    m, rho2 = 0.1, (0.04**2 + 0.03**2) / 12
    vf = 0.3 * e["t"]
    e0 = e["before"]["vx"] ** 2 + (e["before"]["vy"] - vf) ** 2 + rho2 * e["before"]["omega"] ** 2
    e1 = e["vx"] ** 2 + (e["vy"] - vf) ** 2 + rho2 * e["omega"] ** 2
    assert e1 <= e0 and m > 0


def test_a_line_finger_starts_flush_with_u_the_centre_of_pressure():
    tr = ps.simulate(line_push({"edge": 0, "u": 0.003}))
    assert tr.status == 0, tr.message
    assert np.all(tr.feature == "flush") and np.all(tr.vertex == -1) and np.all(np.isnan(tr.s))
    # A translating box pushed flush: the pressure centre stays under its centroid.
    np.testing.assert_allclose(tr.u, 0.003, atol=1e-9)
    np.testing.assert_allclose(tr.theta, 0.0, atol=1e-12)
    assert np.all(tr.normal_force[1:] > 0)


def test_contact_lost_and_regained_with_a_plastic_impact():
    # The finger brakes hard (the object slides on, free), then speeds up
    # again and catches it.
    d = scenario(
        finger_velocity=[0.0, 0.2],
        contact={"edge": 0, "s": 0.004, "u": math.pi / 2},
        finger_motion=[{"duration": 0.06, "acceleration": [0.0, -4.0]}, {"duration": 0.74, "acceleration": [0.0, 1.5]}],
    )
    tr = ps.simulate(d)
    assert tr.status == 0, tr.message
    kinds = [e["kind"] for e in tr.events]
    assert kinds[:2] == ["contact_break", "contact"], kinds
    c = tr.events[1]
    # Friction stopped the free object before the finger came back.
    assert c["before"] == {"vx": 0.0, "vy": 0.0, "omega": 0.0} and 0.1 < c["t"] < 0.2
    assert c["from"]["feature"] == "none" and c["to"]["feature"] in ("edge", "vertex")
    assert c["impulse"] >= 0 and "before" in c
    assert "none" in set(tr.feature)


def test_bad_stop_on_and_corner_name_the_field():
    with pytest.raises(ValueError, match=r"stop_on\[0\]"):
        ps.simulate(dict(CORNER, stop_on=["corner"]))
    with pytest.raises(ValueError, match="contact.vertex"):
        ps.simulate(dict(CORNER, contact={"vertex": 7, "u": 0.0, "theta": 0.0}))
    with pytest.raises(ValueError, match="contact.theta"):
        # Corner 0 of the box on a line finger, turned so that corner 1 is below the line.
        ps.simulate(line_push({"vertex": 0, "u": 0.0, "theta": -0.3}))
