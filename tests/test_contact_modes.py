"""Laws of finger-object (contact) friction whatever the scenario: rolling
has no slip and its force in the cone, sliding has its force on the cone edge
against the slip, contact is kept in every mode, the limits mu_c -> 0 and
mu_c -> infinity, continuity across mode changes, and the reported
degenerate cases (Theorem 8, Painleve)."""

import copy
import math

import numpy as np
import pushsense as ps
from conftest import scenario
from geom import finger_point, object_point, residuals, rot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_invariants import pushes

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def finger_velocity(d, t):
    """The finger's velocity at times `t` from the scenario (piecewise-constant
    accelerations, then constant velocity), computed here independently."""
    t = np.asarray(t, float)
    v = np.tile(np.asarray(d.get("finger_velocity", [0.0, 0.0]), float), (len(t), 1))
    t0 = 0.0
    for m in d["finger_motion"]:
        dt = np.clip(t - t0, 0.0, m["duration"])
        v += dt[:, None] * np.asarray(m["acceleration"], float)
        t0 += m["duration"]
    return v


def slip(d, tr):
    """Per sample: the unit finger tangent and the slip t . (v_p - v_F) of the
    object's material point at the contact."""
    vf = finger_velocity(d, tr.t)
    tangents, slips = [], []
    for i in range(len(tr.t)):
        pf, tf, _ = finger_point(d["finger"], tr.u[i])
        pb, _ = object_point(d["object"], int(tr.edge[i]) if tr.edge[i] >= 0 else 0, tr.s[i])
        rb = rot(tr.theta[i]) @ pb
        vp = np.array([tr.vx[i], tr.vy[i]]) + tr.omega[i] * np.array([-rb[1], rb[0]])
        tangents.append(tf)
        slips.append(tf @ (vp - vf[i]))
    return np.array(tangents), np.array(slips)


@st.composite
def frictional_pushes(draw):
    d = draw(pushes())
    d["contact_friction"] = draw(st.sampled_from([0.02, 0.08, 0.2, 0.5, 2.0]))
    # A sideways turn of the finger half way makes modes change.
    acc = np.asarray(d["finger_motion"][0]["acceleration"])
    turn = draw(st.floats(-0.3, 0.3)) * np.array([-acc[1], acc[0]]) / np.linalg.norm(acc)
    d["finger_motion"] = [
        {"duration": 0.2, "acceleration": acc.tolist()},
        {"duration": 0.2, "acceleration": (0.5 * acc + turn).tolist()},
    ]
    return d


def run(d):
    # These invariants are those of one edge contact: the push ends where
    # the contact leaves its edge.
    d = dict(d, stop_on=["vertex", "contact_break", "second_contact"])
    try:
        tr = ps.simulate(d)
    except ValueError as e:  # a random shape overlapping the finger elsewhere
        assert "overlaps" in str(e)
        return None
    if not tr.success:
        # With a large mu_c some sliding states have no consistent motion
        # (Painleve); the run must say so, and that is all it can do.
        assert "Painleve" in tr.message, tr.message
        return None
    return tr


@SETTINGS
@given(frictional_pushes())
def test_rolling_and_sliding_obey_coulomb(d):
    tr = run(d)
    if tr is None:
        return
    assert tr.success, tr.message
    mu = d["contact_friction"]
    fn, ft = tr.normal_force, tr.tangential_force
    _, w = slip(d, tr)
    roll, slide = tr.mode == "rolling", tr.mode == "sliding"
    assert np.all(roll | slide)
    assert np.all(np.abs(ft[roll]) <= mu * fn[roll] * (1 + 1e-9) + 1e-12)
    assert np.all(np.abs(w[roll]) < 1e-9), np.abs(w[roll]).max()
    np.testing.assert_allclose(np.abs(ft[slide]), mu * fn[slide], rtol=1e-12, atol=1e-15)
    # The friction opposes the slip (where there is one to speak of).
    moving = slide & (np.abs(w) > 1e-9)
    assert np.all(ft[moving] * w[moving] < 0)
    # Contact is kept in every mode, and the finger pushes.
    gap, tan, dot = residuals(d, tr)
    assert gap.max() < 1e-12 and np.abs(tan).max() < 1e-12 and np.all(dot < 0)
    assert tr.stats["max_drift"] < 1e-9
    assert np.all(fn >= -1e-9)
    # Every mode change names a mode different from the one before, or is
    # a reversal of the slip (sliding to sliding).
    modes = [str(tr.mode[0])] + [e["mode"] for e in tr.events if e["kind"] == "mode_change"]
    assert all(a != b or a == "sliding" for a, b in zip(modes, modes[1:]))


@SETTINGS
@given(frictional_pushes())
def test_state_is_continuous_across_mode_changes(d):
    d = dict(d, sample_rate=20000)
    tr = run(d)
    if tr is None or not any(e["kind"] == "mode_change" for e in tr.events):
        return
    dt = 1.0 / d["sample_rate"]
    r = 0.04  # the objects' size
    for key, scale in [("vx", 1.0), ("vy", 1.0), ("omega", r), ("u", 1.0), ("s", 1.0), ("theta", 1.0)]:
        a = np.unwrap(tr[key]) if key in ("u", "theta") else tr[key]
        jumps = np.abs(np.diff(a)) * scale
        # Accelerations are bounded (~1 m/s^2 here), so one sample step
        # moves a velocity by at most ~dt; a jump would be far larger.
        assert jumps.max() < 50 * dt * max(1.0, np.abs(a).max()), (key, jumps.max())
    # The slip never jumps either: it is zero when a rolling spell starts.
    _, w = slip(d, tr)
    assert np.abs(np.diff(w)).max() < 50 * dt


def test_vanishing_contact_friction_gives_the_frictionless_push(base):
    ref = ps.simulate(base)
    tr = ps.simulate(dict(base, contact_friction=1e-10))
    assert set(tr.mode) == {"sliding"} or set(tr.mode) <= {"rolling", "sliding"}
    for key in ("u", "s", "theta", "x", "y"):
        np.testing.assert_allclose(tr[key], ref[key], atol=1e-9)
    assert np.all(ref.mode == "frictionless") and np.all(ref.tangential_force == 0)


def test_large_contact_friction_gives_pure_rolling(base):
    d = copy.deepcopy(base)
    d["finger_motion"] = [
        {"duration": 0.4, "acceleration": [0.2, 0.25]},
        {"duration": 0.4, "acceleration": [-0.3, 0.1]},
    ]
    for mu in (5.0, 50.0):
        tr = ps.simulate(dict(d, contact_friction=mu))
        assert tr.success and set(tr.mode) == {"rolling"}
        assert not [e for e in tr.events if e["kind"] == "mode_change"]
    # The same push with little friction slides at some point.
    tr = ps.simulate(dict(d, contact_friction=0.05))
    assert "sliding" in set(tr.mode)


def test_rolling_disk_contact_follows_rolling_kinematics(base):
    """(42): u_dot = omega r and s_dot = -omega r while rolling (u here is the
    polar angle, so u advances with theta and s retreats by r theta)."""
    tr = ps.simulate(dict(base, contact_friction=5.0, sample_rate=200))
    r = base["finger"]["radius"]
    assert set(tr.mode) == {"rolling"}
    np.testing.assert_allclose(tr.u - tr.u[0], tr.theta - tr.theta[0], atol=1e-10)
    np.testing.assert_allclose(tr.s - tr.s[0], -r * (tr.theta - tr.theta[0]), atol=1e-10)


def test_example_rolls_slides_and_rolls_again():
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "rolling_sliding.json"
    tr = ps.simulate(str(path))
    modes = [str(tr.mode[0])] + [e["mode"] for e in tr.events if e["kind"] == "mode_change"]
    assert tr.status == 0 and modes[:3] == ["rolling", "sliding", "rolling"]


def theorem8_scenario(base):
    """A disk pushing the base quadrilateral's edge 0 with mu_c = (r + h)/rho,
    the object slipping along the finger at the start (then it rolls)."""
    props = ps.object_properties(base["object"])
    v = np.asarray(base["object"]["vertices"], float) - props["centroid"]
    e = (v[1] - v[0]) / np.linalg.norm(v[1] - v[0])
    h = abs(v[0][0] * e[1] - v[0][1] * e[0])  # distance of edge 0's line from the centroid
    rho = props["rho"]
    r = base["finger"]["radius"]
    d = copy.deepcopy(base)
    d["contact_friction"] = (r + h) / rho
    d.update(finger_velocity=[0.0, 0.05], object_velocity={"omega": 0.0, "v_t": 0.02}, duration=0.5)
    d["finger_motion"] = [{"duration": 0.5, "acceleration": [0.0, 0.25]}]
    return d


def test_theorem8_case_is_reported(base):
    d = theorem8_scenario(base)
    tr = ps.simulate(d)
    assert tr.success and "sliding" in set(tr.mode)
    assert any("Theorem 8" in w for w in tr.warnings)
    # Away from it, no warning.
    tr = ps.simulate(dict(d, contact_friction=d["contact_friction"] * 0.9))
    assert "sliding" in set(tr.mode) and not tr.warnings


def test_painleve_inconsistency_is_reported_not_integrated():
    """A long rod slid along the finger at its end with a large mu_c: the
    sliding normal force coefficient 1 + (b^2 - sigma mu_c a b)/rho^2 is
    negative, so no consistent sliding motion exists."""
    d = scenario(
        object={
            "type": "polygon",
            "vertices": [[-0.005, -0.1], [0.005, -0.1], [0.005, 0.0], [-0.005, 0.0]],
            "mass": 0.1,
        },
        contact={"edge": 0, "s": 0.0045, "u": math.pi / 2},
        contact_friction=6.0,
        finger_velocity=[0.0, 0.0],
        object_velocity={"omega": 0.0, "v_t": -0.05},
    )
    # The rod hangs below the finger?  Put it above: push edge 2 of a rod
    # standing on the finger (its bottom edge is edge 0 in CCW order).
    d["object"]["vertices"] = [[-0.005, 0.0], [0.005, 0.0], [0.005, 0.1], [-0.005, 0.1]]
    for sign in (1.0, -1.0):
        d["object_velocity"]["v_t"] = -0.05 * sign
        d["contact"]["s"] = 0.0045 * sign
        tr = ps.simulate(d)
        if not tr.success:
            assert "Painleve" in tr.message
            assert np.all(np.isfinite(tr.u))
            return
    raise AssertionError("no Painleve case found: " + tr.message)


def test_contact_friction_is_validated(base):
    import pytest

    for bad in (-0.1, float("nan"), "x"):
        with pytest.raises(ValueError, match="contact_friction"):
            ps.simulate(dict(base, contact_friction=bad))
