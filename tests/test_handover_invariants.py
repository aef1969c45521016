"""Laws a push must obey through hand-overs, on random pushes (hypothesis):
nothing of the object inside the finger, active gaps zero, normal forces
non-negative, the state continuous through every hand-over that is not an
impact, impacts that only dissipate energy with an impulse along the normal,
mirror symmetry; `stop_on` reproducing the trajectories of the simulator
before hand-overs; bad input refused with a ValueError naming the field.

The geometry here is written from the contract's definitions, independently
of pushsense."""

from __future__ import annotations

import copy
import json
import math
import os
import sys

import numpy as np
import pytest
from geom import finger_point, object_point, object_rho2, polygon_props, rot
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from reference.handover_scenarios import mirror_edge, mirror_vertex, mirrored  # noqa: E402

pytestmark = pytest.mark.handover

SETTINGS = settings(max_examples=12, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
STOP_BEFORE = ["vertex", "contact_break", "second_contact"]
FIXTURES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixtures", "stop_on_before.json")
IMPACTS = ("contact", "flush")


# ---------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------


def centred(vertices):
    _, c, _ = polygon_props(vertices)
    return np.asarray(vertices, float) - c


def edge_normal(P, i):
    d = P[(i + 1) % len(P)] - P[i]
    return np.array([d[1], -d[0]]) / np.linalg.norm(d)


def world_corners(P, tr, i):
    return np.array([tr.x[i], tr.y[i]]) + P @ rot(tr.theta[i]).T


def finger_at(sc, t):
    """Finger reference point and velocity at t (pieces of constant
    acceleration, then constant velocity)."""
    p = np.zeros(2)
    v = np.asarray(sc.get("finger_velocity", [0.0, 0.0]), float)
    t0 = 0.0
    for m in sc["finger_motion"]:
        dt = min(m["duration"], max(t - t0, 0.0))
        a = np.asarray(m["acceleration"], float)
        p, v = p + v * dt + 0.5 * a * dt * dt, v + a * dt
        t0 += m["duration"]
    if t > t0:
        p = p + v * (t - t0)
    return p, v


def level(finger, q):
    """Signed distance-like value of points q (rows, finger frame) to the
    finger's boundary, in metres (> 0 outside); for an ellipse an upper
    bound on the depth inside."""
    kind = finger["type"]
    q = np.atleast_2d(q)
    if kind == "disk":
        return np.hypot(q[:, 0], q[:, 1]) - finger["radius"]
    if kind == "line":
        n = np.asarray(finger["normal"], float)
        return q @ (n / np.linalg.norm(n))
    a, b, ang = finger["a"], finger["b"], finger.get("angle", 0.0)
    qb = q @ rot(ang)  # rows: R^T q
    s = np.hypot(qb[:, 0] / a, qb[:, 1] / b) - 1.0
    return np.where(s < 0, s * max(a, b), s * min(a, b))


def outline_depth(finger, W):
    """Largest depth (m) of the outline (corners W, finger frame) inside the
    finger: edges as segments, not only corners."""
    if finger["type"] == "line":
        return float(-level(finger, W).min())
    A, B = W, np.roll(W, -1, axis=0)
    if finger["type"] == "ellipse":
        a, b, ang = finger["a"], finger["b"], finger.get("angle", 0.0)
        S = np.diag([1 / a, 1 / b]) @ rot(ang).T
        A, B, rad, scale = A @ S.T, B @ S.T, 1.0, max(a, b)
    else:
        rad, scale = finger["radius"], 1.0
    D = B - A
    tt = np.clip(-(A * D).sum(1) / (D * D).sum(1), 0, 1)
    C = A + tt[:, None] * D
    return float(-(np.hypot(C[:, 0], C[:, 1]) - rad).min() * scale)


# ---------------------------------------------------------------------------
# random pushes through hand-overs
# ---------------------------------------------------------------------------


def convex(V):
    V = np.asarray(V)
    d = np.roll(V, -1, 0) - V
    cr = d[:, 0] * np.roll(d, -1, 0)[:, 1] - d[:, 1] * np.roll(d, -1, 0)[:, 0]
    return bool(np.all(cr > 1e-6 * np.abs(cr).max()))


@st.composite
def pushes(draw):
    kind = draw(st.sampled_from(["disk", "ellipse", "line"]))
    n = draw(st.integers(3, 9))
    R = draw(st.floats(0.02, 0.035))
    phase = draw(st.floats(0, 2 * math.pi))
    radii = [R * (1 + draw(st.floats(-0.06, 0.06))) for _ in range(n)]
    V = [
        [r * math.cos(2 * math.pi * k / n + phase), r * math.sin(2 * math.pi * k / n + phase)]
        for k, r in enumerate(radii)
    ]
    assume(convex(V))
    finger = {
        "disk": {"type": "disk", "radius": draw(st.floats(0.005, 0.02))},
        "ellipse": {"type": "ellipse", "a": 0.015, "b": draw(st.floats(0.006, 0.012)), "angle": draw(st.floats(-1, 1))},
        "line": {"type": "line", "normal": [draw(st.floats(-0.4, 0.4)), 1.0]},
    }[kind]
    u = draw(st.floats(-0.01, 0.01)) if kind == "line" else draw(st.floats(-math.pi, math.pi))
    nF = finger_point(finger, u)[2]
    P = centred(V)
    if draw(st.booleans()):  # start on a corner
        k = draw(st.integers(0, n - 1))
        n0, n1 = edge_normal(P, (k - 1) % n), edge_normal(P, k)
        a0 = math.atan2(n0[1], n0[0])
        d = (math.atan2(n1[1], n1[0]) - a0) % (2 * math.pi)
        theta = math.atan2(-nF[1], -nF[0]) - (a0 + draw(st.floats(0.15, 0.85)) * d)
        contact = {"vertex": k, "u": u, "theta": theta}
    else:
        i = draw(st.integers(0, n - 1))
        contact = {"edge": i, "u": u}
        if kind != "line":
            a, b = P[i], P[(i + 1) % n]
            e = (b - a) / np.linalg.norm(b - a)
            foot = a - e * (a @ e)
            lo, hi = (a - foot) @ e, (b - foot) @ e
            contact["s"] = float(lo + (hi - lo) * draw(st.floats(0.2, 0.8)))
    tan = np.array([-nF[1], nF[0]])
    amp = draw(st.floats(0.2, 1.0))
    acc = amp * nF + amp * draw(st.floats(-0.5, 0.5)) * tan
    sc = {
        "finger": finger,
        "object": {"type": "polygon", "vertices": V, "mass": 0.1},
        "support_friction": draw(st.sampled_from([0.0, 0.3])),
        "contact_friction": draw(st.sampled_from([0.0, 0.0, 0.4])),
        "contact": contact,
        "finger_motion": [{"duration": 0.4, "acceleration": acc.tolist()}],
        "duration": 0.4,
        "sample_rate": 200,
    }
    if draw(st.booleans()):  # brake harder than friction, then push again
        sc["finger_velocity"] = (0.08 * nF).tolist()
        sc["finger_motion"] = [
            {"duration": 0.08, "acceleration": acc.tolist()},
            {"duration": 0.04, "acceleration": (-4.0 * nF).tolist()},
            {"duration": 0.28, "acceleration": (3 * acc).tolist()},
        ]
    return sc


def simulate(ps, sc):
    tr = ps.simulate(copy.deepcopy(sc))
    assert tr.success, tr.message
    assert tr.status == 0, tr.message
    return tr


def feature(tr):
    return np.asarray(tr.feature).astype(str)


def index(d, key):
    v = d.get(key)
    return -1 if v is None else int(v)


def finger_frame_energy(m, rho2, vF, z):
    """Kinetic energy of the object's velocity z = (vx, vy, omega) in the
    finger's frame (the finger is driven: impacts dissipate there)."""
    return 0.5 * m * ((z[0] - vF[0]) ** 2 + (z[1] - vF[1]) ** 2 + rho2 * z[2] ** 2)


def mirrored_events(a, b):
    """The mirrored push b of a: the same event kinds (mode changes aside)
    at the same times (1e-6 s), x mirrored and y the same (5e-7 m); the
    pairs of events, for the feature checks of each caller."""
    ea = [e for e in a.events if e["kind"] != "mode_change"]
    eb = [e for e in b.events if e["kind"] != "mode_change"]
    assert [e["kind"] for e in ea] == [e["kind"] for e in eb]
    for x, y in zip(ea, eb):
        assert abs(x["t"] - y["t"]) < 1e-6
    np.testing.assert_allclose(b.x, -np.asarray(a.x), atol=5e-7)
    np.testing.assert_allclose(b.y, a.y, atol=5e-7)
    return list(zip(ea, eb))


# ---------------------------------------------------------------------------
# the laws
# ---------------------------------------------------------------------------


@SETTINGS
@given(pushes())
def test_nothing_inside_the_finger_and_active_gaps_zero(ps, sc):
    tr = simulate(ps, sc)
    P = centred(sc["object"]["vertices"])
    n = len(P)
    fi = sc["finger"]
    fe = feature(tr)
    for i in range(len(tr.t)):
        f = np.array([tr.finger_x[i], tr.finger_y[i]])
        W = world_corners(P, tr, i) - f
        assert outline_depth(fi, W) < 1e-9, (tr.t[i], fe[i])
        if fe[i] == "vertex":
            assert abs(level(fi, W[int(tr.vertex[i])])[0]) < 1e-9
        elif fe[i] == "flush":
            e = int(tr.edge[i])
            assert np.abs(level(fi, W[[e, (e + 1) % n]])).max() < 1e-9
        elif fe[i] == "edge":
            pf = finger_point(fi, tr.u[i])[0]
            pb, _ = object_point(sc["object"], int(tr.edge[i]), tr.s[i])
            gap = f + pf - (np.array([tr.x[i], tr.y[i]]) + rot(tr.theta[i]) @ pb)
            assert np.linalg.norm(gap) < 1e-9
        else:
            assert fe[i] == "none" and math.isnan(tr.u[i])


@SETTINGS
@given(pushes())
def test_normal_forces_are_not_negative(ps, sc):
    tr = simulate(ps, sc)
    assert np.all(np.asarray(tr.normal_force) >= -1e-9)
    fe = feature(tr)
    assert np.all(np.asarray(tr.normal_force)[fe == "none"] == 0)


@SETTINGS
@given(pushes())
def test_state_continuous_through_hand_overs_that_are_not_impacts(ps, sc):
    sc = dict(sc, sample_rate=2000)
    tr = simulate(ps, sc)
    t = np.asarray(tr.t)
    S = np.c_[tr.x, tr.y, tr.theta, tr.vx, tr.vy, tr.omega]
    dS = np.abs(np.diff(S, axis=0))
    impacts = [e["t"] for e in tr.events if e["kind"] in IMPACTS]
    for e in tr.events:
        if e["kind"] in IMPACTS or e["kind"] == "end" or e["t"] <= t[0] or e["t"] >= t[-1]:
            continue
        j = int(np.searchsorted(t, e["t"])) - 1  # t[j] < t_e <= t[j + 1]
        if any(t[max(j - 4, 0)] <= ti <= t[min(j + 5, len(t) - 1)] for ti in impacts):
            continue
        near = np.r_[dS[max(j - 4, 0) : j], dS[j + 1 : j + 5]]
        bound = 3 * near.max(axis=0) + 1e-9
        assert np.all(dS[j] <= bound), (e["kind"], e["t"], dS[j], bound)
        # the event's state is the state at its instant
        state = np.array([e[k] for k in ("x", "y", "theta", "vx", "vy", "omega")])
        w = (e["t"] - t[j]) / (t[j + 1] - t[j])
        assert np.all(np.abs(state - ((1 - w) * S[j] + w * S[j + 1])) <= bound)


@SETTINGS
@given(pushes())
def test_impacts_dissipate_and_push_along_the_normal(ps, sc):
    tr = simulate(ps, sc)
    m = sc["object"]["mass"]
    rho2 = object_rho2(sc["object"])
    P = centred(sc["object"]["vertices"])
    fi = sc["finger"]
    mu_c = sc.get("contact_friction", 0.0)
    for e in tr.events:
        if e["kind"] not in IMPACTS:
            continue
        f, vF = finger_at(sc, e["t"])
        b = e["before"]
        before = np.array([b["vx"], b["vy"], b["omega"]])
        after = np.array([e["vx"], e["vy"], e["omega"]])

        assert finger_frame_energy(m, rho2, vF, after) <= finger_frame_energy(m, rho2, vF, before) + 1e-12
        to = e["to"]
        Rm = rot(e["theta"])
        X = np.array([e["x"], e["y"]])
        if fi["type"] == "line":
            nrm = np.asarray(fi["normal"], float) / np.linalg.norm(fi["normal"])
        elif to["feature"] == "vertex":
            q = X + Rm @ P[index(to, "vertex")] - f
            nrm = q / np.linalg.norm(q) if fi["type"] == "disk" else None
        elif to["feature"] == "edge":
            nrm = -(Rm @ edge_normal(P, index(to, "edge")))
        else:
            nrm = None
        dv = m * (after[:2] - before[:2])  # the impulse on the object
        raw = e["impulse"]
        imp = (
            np.array([float(v) for v in raw.values()])
            if isinstance(raw, dict)
            else np.atleast_1d(np.asarray(raw, float))
        )
        if not isinstance(raw, dict) and imp.size == 2:
            np.testing.assert_allclose(imp, dv, atol=1e-9 + 1e-6 * np.linalg.norm(dv))
        else:  # a magnitude, or components in another frame
            assert abs(np.linalg.norm(imp) - np.linalg.norm(dv)) <= 1e-9 + 1e-6 * np.linalg.norm(dv)
        if nrm is not None:
            # frictionless: along the normal; finger friction: inside the cone
            pn, pt = dv @ nrm, abs(dv[0] * nrm[1] - dv[1] * nrm[0])
            assert pn >= -1e-12
            assert pt <= mu_c * pn + 1e-9 + 1e-6 * np.linalg.norm(dv)
        # after a plastic impact no active contact approaches the finger
        if to["feature"] in ("vertex", "flush"):
            e0 = index(to, "edge")
            ks = [index(to, "vertex")] if to["feature"] == "vertex" else [e0, (e0 + 1) % len(P)]
            for k in ks:
                r = Rm @ P[k]
                vc = after[:2] + after[2] * np.array([-r[1], r[0]]) - vF
                h = 1e-7
                g1 = level(fi, X + r - f + h * vc)[0]
                g0 = level(fi, X + r - f)[0]
                assert (g1 - g0) / h >= -1e-6


@SETTINGS
@given(pushes())
def test_mirror_symmetry_through_hand_overs(ps, sc):
    a, b = simulate(ps, sc), simulate(ps, mirrored(sc))
    n = len(sc["object"]["vertices"])
    pairs = mirrored_events(a, b)
    for x, y in pairs:
        assert y["to"]["feature"] == x["to"]["feature"]
        assert index(y["to"], "vertex") == mirror_vertex(n, index(x["to"], "vertex"))
        assert index(y["to"], "edge") == mirror_edge(n, index(x["to"], "edge"))
    t = np.asarray(a.t)
    keep = np.ones(len(t), bool)
    for e, _ in pairs:
        keep &= np.abs(t - e["t"]) > 2e-6
    assert np.array_equal(feature(a)[keep], feature(b)[keep])
    np.testing.assert_allclose(np.asarray(b.theta) - b.theta[0], -(np.asarray(a.theta) - a.theta[0]), atol=2e-5)


# ---------------------------------------------------------------------------
# non-convex objects: two-point contacts
# ---------------------------------------------------------------------------


def check_two_point_impacts(sc, tr):
    """Every impact (two-point ones too) dissipates in the finger's frame,
    pushes, and its impulse (summed over the contacts, each in its own
    frame) lies inside the Coulomb cone; an accumulation of impacts ends
    with a normal landing of both contacts below the settle speed (1e-7
    m/s), which may move the sum by up to m times that."""
    mu_c = sc.get("contact_friction", 0.0)
    m, rho2 = sc["object"]["mass"], object_rho2(sc["object"])
    for e in tr.events:
        if e["kind"] not in IMPACTS + ("second_contact",):
            continue
        _, vF = finger_at(sc, e["t"])
        b = e["before"]
        before = np.array([b["vx"], b["vy"], b["omega"]])
        after = np.array([e["vx"], e["vy"], e["omega"]])

        assert finger_frame_energy(m, rho2, vF, after) <= finger_frame_energy(m, rho2, vF, before) + 1e-12
        assert e["impulse_normal"] >= -1e-12
        land = m * 1e-7 * (1 + mu_c) if e["kind"] == "second_contact" else 0.0
        assert abs(e["impulse_tangential"]) <= mu_c * e["impulse_normal"] + 1e-12 + 1e-9 * e["impulse"] + land


@st.composite
def concave_pushes(draw):
    """A disk or ellipse finger on edge 2 of an L (arm thickness w), near its
    reflex corner 3 (1 to 6 mm from touching edge 3 for a disk), pushed into
    the edge and toward the corner (it meets
    edge 3 and wedges), then possibly turned: either contact may let go."""
    w = draw(st.floats(0.015, 0.025))
    V = [[0.0, 0.0], [0.06, 0.0], [0.06, w], [w, w], [w, 0.06], [0.0, 0.06]]
    P = centred(V)
    kind = draw(st.sampled_from(["disk", "ellipse"]))
    finger = {
        "disk": {"type": "disk", "radius": draw(st.floats(0.005, 0.012))},
        "ellipse": {"type": "ellipse", "a": 0.012, "b": draw(st.floats(0.006, 0.01)), "angle": draw(st.floats(-1, 1))},
    }[kind]
    u = -0.5 * math.pi + draw(st.floats(-0.3, 0.3))
    nF = finger_point(finger, u)[2]
    # the contact on edge 2 (direction -x in the body), near corner 3
    e = P[3] - P[2]
    e /= np.linalg.norm(e)
    foot = P[2] - e * (P[2] @ e)
    size = finger.get("radius", finger.get("a"))
    s_corner = (P[3] - foot) @ e
    s = float(s_corner - size - draw(st.floats(0.001, 0.006)))
    assume(s > (P[2] - foot) @ e + 0.002)
    # the body's -x (toward the corner) in the world, the edge's normal along -nF
    th = math.atan2(-nF[1], -nF[0]) - 0.5 * math.pi
    toward = rot(th) @ np.array([-1.0, 0.0])
    amp = draw(st.floats(0.2, 0.8))
    acc = amp * (nF + draw(st.floats(0.5, 1.5)) * toward)
    motion = [{"duration": 0.3, "acceleration": acc.tolist()}]
    if draw(st.booleans()):  # then turn the finger
        ang = draw(st.floats(-math.pi, math.pi))
        motion.append({"duration": 0.3, "acceleration": (0.8 * np.array([math.cos(ang), math.sin(ang)])).tolist()})
    return {
        "finger": finger,
        "object": {"type": "polygon", "vertices": V, "mass": 0.1},
        "support_friction": draw(st.sampled_from([0.0, 0.3])),
        "contact_friction": draw(st.sampled_from([0.0, 0.0, 0.2, 0.4, 1.0])),
        "contact": {"edge": 2, "s": s, "u": u},
        "finger_velocity": (0.02 * nF).tolist(),
        "finger_motion": motion,
        "duration": sum(m["duration"] for m in motion),
        "sample_rate": 200,
    }


def simulate_concave(ps, sc):
    """simulate, skipping a drawn start where the finger (an ellipse reaching
    farther than its contact point) already overlaps edge 3."""
    try:
        ps.simulate(dict(copy.deepcopy(sc), duration=0.005))
    except ValueError as err:
        assume("overlaps" not in str(err))
        raise
    return simulate(ps, sc)


def second_gap(sc, tr, i):
    """The gap (m) at sample i between the finger and the second contact's
    part: the finger point at second_u to edge second_edge's line, or the
    corner second_vertex to the finger's boundary."""
    P = centred(sc["object"]["vertices"])
    fi = sc["finger"]
    f = np.array([tr.finger_x[i], tr.finger_y[i]])
    W = world_corners(P, tr, i) - f
    j = int(tr.second_edge[i])
    if j >= 0:
        nrm = rot(tr.theta[i]) @ edge_normal(P, j)
        return float(nrm @ (finger_point(fi, tr.second_u[i])[0] - W[j]))
    return float(level(fi, W[int(tr.second_vertex[i])])[0])


@SETTINGS
@given(concave_pushes())
def test_nonconvex_nothing_inside_the_finger_and_both_gaps_zero(ps, sc):
    tr = simulate_concave(ps, sc)
    P = centred(sc["object"]["vertices"])
    fi = sc["finger"]
    fe, second = feature(tr), np.asarray(tr.second_feature).astype(str)
    for i in range(len(tr.t)):
        f = np.array([tr.finger_x[i], tr.finger_y[i]])
        W = world_corners(P, tr, i) - f
        assert outline_depth(fi, W) < 1e-9, (tr.t[i], fe[i], second[i])
        if second[i] != "none":
            assert fe[i] in ("edge", "vertex")
            assert abs(second_gap(sc, tr, i)) < 1e-9, (tr.t[i], second_gap(sc, tr, i))
        if fe[i] == "edge":
            pf = finger_point(fi, tr.u[i])[0]
            pb, _ = object_point(sc["object"], int(tr.edge[i]), tr.s[i])
            gap = f + pf - (np.array([tr.x[i], tr.y[i]]) + rot(tr.theta[i]) @ pb)
            assert np.linalg.norm(gap) < 1e-9


@SETTINGS
@given(concave_pushes())
def test_nonconvex_forces_push_and_impacts_dissipate(ps, sc):
    tr = simulate_concave(ps, sc)
    second = np.asarray(tr.second_feature).astype(str)
    assert np.all(np.asarray(tr.normal_force) >= -1e-9)
    assert np.all(np.asarray(tr.second_normal_force) >= -1e-9)
    assert np.all(np.asarray(tr.second_normal_force)[second == "none"] == 0)
    assert np.all(np.isnan(np.asarray(tr.second_u)) == (second == "none"))
    check_two_point_impacts(sc, tr)
    # every lift-off names the part that let go, and it lets go for good at once
    for e in tr.events:
        if e["kind"] == "lift_off":
            assert e["second"]["feature"] in ("edge", "vertex")


@SETTINGS
@given(concave_pushes())
def test_nonconvex_mirror_symmetry(ps, sc):
    a, b = simulate_concave(ps, sc), simulate(ps, mirrored(sc))
    n = len(sc["object"]["vertices"])
    for x, y in mirrored_events(a, b):
        if "second" in x:
            assert index(y["second"], "edge") == mirror_edge(n, index(x["second"], "edge"))
            assert index(y["second"], "vertex") == mirror_vertex(n, index(x["second"], "vertex"))
    np.testing.assert_allclose(b.second_normal_force, a.second_normal_force, atol=1e-6)


# ---------------------------------------------------------------------------
# stop_on: the trajectories before hand-overs
# ---------------------------------------------------------------------------

with open(FIXTURES) as fh:
    BEFORE = json.load(fh)["cases"]


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_stop_on_reproduces_the_pushes_before_hand_overs(ps, name):
    case = BEFORE[name]
    tr = ps.simulate(dict(copy.deepcopy(case["scenario"]), stop_on=STOP_BEFORE))
    assert tr.status == case["status"], tr.message
    assert [e["kind"] for e in tr.events] == [e["kind"] for e in case["events"]]
    np.testing.assert_allclose([e["t"] for e in tr.events], [e["t"] for e in case["events"]], rtol=0, atol=1e-11)
    for key, want in case["arrays"].items():
        got = np.asarray(getattr(tr, key), float)
        assert got.shape == (len(want),), key
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-11, err_msg=key)
    assert list(np.asarray(tr.edge, int)) == case["edge"]


def test_stop_on_ends_at_the_first_named_event(ps):
    sc = BEFORE["disk-nonagon-corner_break"]["scenario"]
    full = ps.simulate(copy.deepcopy(sc))
    assert full.status == 0 and full.t[-1] == pytest.approx(sc["duration"])
    kinds = [e["kind"] for e in full.events]
    assert "vertex" in kinds and "contact_break" in kinds
    tr = ps.simulate(dict(copy.deepcopy(sc), stop_on=["contact_break"]))
    assert tr.status == 1 and tr.events[-1]["kind"] == "contact_break"
    assert [e["kind"] for e in tr.events] == kinds[: kinds.index("contact_break") + 1]


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------


def _raises_naming(ps, sc, field):
    with pytest.raises(ValueError) as info:
        ps.simulate(sc)
    err = info.value
    named = getattr(err, "field", None) or ""
    assert field in named or field in str(err), (field, named, str(err))


def test_bad_input_names_the_field(ps):
    sc = copy.deepcopy(BEFORE["disk-nonagon-corner_break"]["scenario"])
    n = len(sc["object"]["vertices"])
    start = {"vertex": 7, "u": 0.5 * math.pi}
    P = centred(sc["object"]["vertices"])
    n0, n1 = edge_normal(P, 6), edge_normal(P, 7)
    a0 = math.atan2(n0[1], n0[0])
    d = (math.atan2(n1[1], n1[0]) - a0) % (2 * math.pi)
    good = dict(start, theta=-0.5 * math.pi - (a0 + 0.5 * d))
    ps.simulate(dict(sc, contact=good))  # accepted
    for k in (n, -1, 100):
        _raises_naming(ps, dict(sc, contact=dict(good, vertex=k)), "vertex")
    # turned far outside the corner's cone: a neighbouring corner lies inside the disk
    _raises_naming(ps, dict(sc, contact=dict(good, theta=good["theta"] + 1.2)), "theta")
    # a line finger on a box's corner 0, turned the wrong way: corner 1 lies below the line
    box = {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.04, 0.03], [0, 0.03]], "mass": 0.2}
    line = dict(sc, finger={"type": "line", "normal": [0.0, 1.0]}, object=box)
    ps.simulate(dict(line, contact={"vertex": 0, "u": 0.0, "theta": 0.3}))  # accepted
    _raises_naming(ps, dict(line, contact={"vertex": 0, "u": 0.0, "theta": -0.3}), "theta")
    _raises_naming(ps, dict(line, contact={"vertex": 4, "u": 0.0, "theta": 0.3}), "vertex")
    _raises_naming(ps, dict(sc, stop_on=["corner"]), "stop_on")
    _raises_naming(ps, dict(sc, stop_on=["vertex", "flushed"]), "stop_on")


# ---------------------------------------------------------------------------
# a flat pusher on several corners on one line (tables, U shapes, combs)
# ---------------------------------------------------------------------------


def comb(m, width, tooth, leg, back):
    """An upside-down comb (CCW): m teeth of width `tooth` and length `leg`
    spread over `width`, under a back `back` thick; the teeth's 2 m bottom
    corners (4 j and 4 j + 1) lie on y = 0 (m = 2: a table, a U)."""
    xs = [-width / 2 + j * (width - tooth) / (m - 1) for j in range(m)]
    V = []
    for j, x in enumerate(xs):
        V += [[x, 0.0], [x + tooth, 0.0]]
        if j < m - 1:
            V += [[x + tooth, leg], [xs[j + 1], leg]]
    V += [[xs[-1] + tooth, leg + back], [xs[0], leg + back]]
    return V


@st.composite
def line_comb_pushes(draw):
    """A line finger (its normal turned phi) under a comb of 2 to 4 teeth:
    on an outer tooth's outer corner, tilted so that the teeth land, or
    level on a tooth's bottom (flush on its edge or on one of its corners);
    pushed along the normal and across, possibly turned; finger friction 0
    or 0.2."""
    m = draw(st.integers(2, 4))
    width = draw(st.floats(0.04, 0.09))
    tooth = draw(st.floats(0.004, 0.4 * width / m))
    V = comb(m, width, tooth, draw(st.floats(0.005, 0.05)), draw(st.floats(0.005, 0.05)))
    phi = draw(st.floats(-0.4, 0.4))
    nF = np.array([-math.sin(phi), math.cos(phi)])
    u = draw(st.floats(-0.01, 0.01))
    start = draw(st.sampled_from(["tilted", "flush", "level"]))
    last = 4 * (m - 1) + 1  # the right outer corner
    if start == "tilted":
        tilt = draw(st.floats(0.03, 0.3))
        left = draw(st.booleans())
        contact = {"vertex": 0 if left else last, "u": u, "theta": phi + (tilt if left else -tilt)}
    elif start == "flush":
        contact = {"edge": 4 * draw(st.integers(0, m - 1)), "u": u}
    else:
        contact = {"vertex": 4 * draw(st.integers(0, m - 1)) + draw(st.integers(0, 1)), "u": u, "theta": phi}
    mu_c = draw(st.sampled_from([0.0, 0.2]))
    tan = np.array([-nF[1], nF[0]])
    amp = draw(st.floats(0.2, 1.0))
    ratio = draw(st.floats(-0.3, 0.3))
    acc = amp * nF + amp * ratio * tan
    motion = [{"duration": 0.3, "acceleration": acc.tolist()}]
    if draw(st.booleans()):  # then drag it across
        motion.append({"duration": 0.2, "acceleration": (amp * nF + draw(st.floats(-1.5, 1.5)) * tan).tolist()})
    return {
        "finger": {"type": "line", "normal": nF.tolist()},
        "object": {"type": "polygon", "vertices": V, "mass": 0.1},
        "support_friction": draw(st.sampled_from([0.0, 0.3])),
        "contact_friction": mu_c,
        "contact": contact,
        "finger_motion": motion,
        "duration": sum(p["duration"] for p in motion),
        "sample_rate": 200,
    }


def on_segment(P, a, b, tol=1e-9):
    """The corners on the segment of corners a and b (body frame)."""
    d = P[b] - P[a]
    L = np.linalg.norm(d)
    q = P - P[a]
    cr = np.abs(d[0] * q[:, 1] - d[1] * q[:, 0]) / L
    along = q @ d / L
    return np.flatnonzero((cr < tol) & (along > -tol) & (along < L + tol))


@SETTINGS
@given(line_comb_pushes())
def test_a_flat_pusher_on_collinear_corners_keeps_them_on_the_line(ps, sc):
    tr = simulate(ps, sc)
    P = centred(sc["object"]["vertices"])
    n = len(P)
    fi = sc["finger"]
    mu_c = sc["contact_friction"]
    fe, second = feature(tr), np.asarray(tr.second_feature).astype(str)
    N, N2, T = (np.asarray(getattr(tr, k)) for k in ("normal_force", "second_normal_force", "tangential_force"))
    for i in range(len(tr.t)):
        f = np.array([tr.finger_x[i], tr.finger_y[i]])
        W = world_corners(P, tr, i) - f
        # nothing inside the finger (the whole outline)
        assert outline_depth(fi, W) < 1e-9, (tr.t[i], fe[i], second[i])
        # the active gaps are zero: the contact's corners and every corner
        # on the segment between them
        if second[i] == "vertex":
            assert fe[i] == "vertex"
            on = on_segment(P, int(tr.vertex[i]), int(tr.second_vertex[i]))
        elif fe[i] == "flush":
            e = int(tr.edge[i])
            on = on_segment(P, e, (e + 1) % n)
        elif fe[i] == "vertex":
            on = [int(tr.vertex[i])]
        else:
            assert fe[i] == "none" and second[i] == "none"
            on = []
        assert len(on) == 0 or np.abs(level(fi, W[on])).max() < 1e-9, (tr.t[i], fe[i], second[i])
        # the forces push and lie in the cone (flush: the sum's)
        assert N[i] >= -1e-9 and N2[i] >= -1e-9
        assert abs(T[i]) <= mu_c * N[i] + 1e-9
    check_two_point_impacts(sc, tr)


@SETTINGS
@given(line_comb_pushes())
def test_a_flat_pusher_on_collinear_corners_mirror_symmetry(ps, sc):
    a, b = simulate(ps, sc), simulate(ps, mirrored(sc))
    mirrored_events(a, b)
    np.testing.assert_allclose(b.theta, -np.asarray(a.theta), atol=2e-5)
    # the finger's total force, whichever outer corner is named first
    total = np.asarray(a.normal_force) + np.asarray(a.second_normal_force)
    np.testing.assert_allclose(np.asarray(b.normal_force) + np.asarray(b.second_normal_force), total, atol=1e-6)
