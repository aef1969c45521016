"""Self-checks of the hand-over reference (no pushsense needed): energy,
no penetration of the whole outline, mirror symmetry, agreement with the
single-contact reference where nothing hands over, and plastic impacts
against hand-computed cases."""

from __future__ import annotations

import functools
import json
import math
import os

import numpy as np
import pytest

from .contact_friction import reference_simulate_cf
from .handover import HandoverModel, feat, reference_simulate_handover
from .handover_scenarios import HANDOVER, HANDOVER_NAMES, mirror_edge, mirror_vertex, mirrored, reference
from .scenarios import cf_scenario, scenario
from .simulator import reference_simulate


def run(name):
    return reference(name)


@functools.cache
def run_mirrored(name):
    return reference_simulate_handover(mirrored(HANDOVER[name]))


def kinds(res):
    return [e["kind"] for e in res["events"]]


EXPECTED = {
    "disk-nonagon-rolling": ["edge", "vertex", "edge", "vertex", "end"],
    "ellipse-nonagon-rolling": ["edge", "vertex", "edge", "vertex", "contact_break", "end"],
    "disk-nonagon-corner_break": ["vertex", "contact_break", "end"],
    "line-box-pivot": ["flush", "end"],
    "line-box-pivot-tilted": ["flush", "end"],
    "line-triangle-pivot": ["flush", "end"],
    "line-triangle-pivot-tilted": ["flush", "end"],
    "disk-nonagon-brake": ["contact_break", "contact", "end"],
    "line-box-brake": ["contact_break", "contact", "end"],
    "line-triangle-liftoff": ["vertex", "flush", "end"],
    "disk-nonagon-corner-friction": ["mode_change", "end"],
    "disk-nonagon-brake-friction": ["contact_break", "contact", "mode_change", "mode_change", "end"],
    "disk-nonagon-brake-friction-sideways": [
        "contact_break",
        "contact",
        "contact_break",
        "contact",
        "vertex",
        "contact_break",
        "end",
    ],
    "disk-L-wedged": ["second_contact", "end"],
    "disk-L-liftoff": ["second_contact", "lift_off", "contact_break", "end"],
    "disk-L-primary-liftoff": ["second_contact", "lift_off", "vertex", "contact_break", "end"],
    "ellipse-L-wedge": ["second_contact", "lift_off", "contact_break", "contact", "end"],
    "disk-U-corners": ["second_contact", "lift_off", "contact_break", "end"],
    "line-chevron": ["second_contact", "end"],
    "line-table-pivot": ["second_contact", "end"],
    "line-table-pivot-friction": ["second_contact", "mode_change", "mode_change", "mode_change", "end"],
    "line-stool-liftoff-friction": ["second_contact", "lift_off", "second_contact", "lift_off", "end"],
    "line-stool-drag-friction": ["lift_off", "end"],
    "line-table-catch": ["contact_break", "contact", "end"],
    "line-table-catch-friction": ["contact_break", "contact", "mode_change", "end"],
    "line-notched-catch": ["contact_break", "contact", "end"],
    "line-notched-catch-friction": ["contact_break", "contact", "mode_change", "end"],
    "disk-L-wedged-friction": ["second_contact", "lift_off", "second_contact", "mode_change", "mode_change", "end"],
    "disk-L-liftoff-friction": [
        "second_contact",
        "lift_off",
        "second_contact",
        "mode_change",
        "mode_change",
        "mode_change",
        "mode_change",
        "lift_off",
        "vertex",
        "contact_break",
        "end",
    ],
    "ellipse-L-wedge-friction": ["second_contact", "mode_change", "lift_off", "mode_change", "contact_break", "end"],
    "disk-ellipse-brake": ["contact_break", "contact", "contact_break", "end"],
    "disk-ellipse-brake-friction": ["contact_break", "contact", "mode_change", "end"],
    "disk-ellipse-brake-friction-lost": ["contact_break", "contact", "mode_change", "contact_break", "end"],
    "ellipse-ellipse-brake": ["contact_break", "contact", "contact_break", "end"],
    "ellipse-ellipse-brake-friction": [
        "mode_change",
        "contact_break",
        "contact",
        "mode_change",
        "contact_break",
        "end",
    ],
    "line-ellipse-brake": ["contact_break", "contact", "end"],
    "line-ellipse-brake-friction": ["mode_change", "contact_break", "contact", "mode_change", "end"],
    "line-box-pivot-friction": ["flush", "mode_change", "mode_change", "mode_change", "mode_change", "end"],
    "line-box-pivot-friction-sliding": ["flush", "end"],
    "line-triangle-liftoff-friction": ["vertex", "mode_change", "flush", "mode_change", "end"],
    "line-box-brake-friction": ["contact_break", "contact", "end"],
    "line-triangle-liftoff-friction-sliding": ["vertex", "flush", "end"],
    "ellipse-step-wedge": ["second_contact", "vertex", "lift_off", "end"],
    "ellipse-L-stick-liftoff-friction": [
        "second_contact",
        "lift_off",
        "mode_change",
        "contact_break",
        "contact",
        "mode_change",
        "vertex",
        "contact_break",
        "end",
    ],
    "disk-U-corners-friction": [
        "second_contact",
        "mode_change",
        "mode_change",
        "mode_change",
        "lift_off",
        "contact_break",
        "end",
    ],
    "disk-L-wedge-friction": [
        "second_contact",
        "lift_off",
        "second_contact",
        "mode_change",
        "mode_change",
        "contact_break",
        "end",
    ],
    "ellipse-L-wedge-impact-friction": [
        "mode_change",
        "mode_change",
        "second_contact",
        "mode_change",
        "mode_change",
        "lift_off",
        "end",
    ],
}


@pytest.mark.parametrize("name", HANDOVER_NAMES)
def test_events_contact_and_energy(name):
    res = run(name)
    assert kinds(res) == EXPECTED[name]
    assert res["status"] == 0 and len(res["t"]) == round(HANDOVER[name]["duration"] * HANDOVER[name]["sample_rate"]) + 1
    # no part of the outline inside the finger; active gaps zero
    assert res["penetration"].max() < 1e-12
    assert res["gap"].max() < 1e-12
    assert res["normal_force"].min() >= -1e-12
    # energy: between impacts KE changes by the contact and friction work
    # (integrated with the state); impacts only dissipate (finger frame)
    ke = res["kinetic_energy"]
    bal = ke - ke[0] - res["work_contact"] - res["work_friction"]
    jumps = res["impact_dissipation"]
    assert all(d >= -1e-15 for d in jumps)
    t_imp = [e["t"] for e in res["events"] if e["kind"] in ("contact", "flush", "second_contact")]
    assert len(t_imp) == len(jumps)
    seg = np.searchsorted(t_imp, res["t"], side="right")
    for j in range(len(t_imp) + 1):
        b = bal[seg == j]
        if len(b) > 1:
            assert np.ptp(b) < 1e-12 * max(1.0, np.abs(res["work_contact"]).max() * 1e3)
    assert np.all(np.diff(res["work_friction"]) <= 1e-15)
    # finger friction: inside the cone; sliding on its edge
    mu_c = HANDOVER[name].get("contact_friction", 0.0)
    N, T = res["normal_force"], res["tangential_force"]
    assert np.all(np.abs(T) <= mu_c * N + 1e-12)
    sl = (res["mode"] == "sliding") & (res["feature"] != "none")
    assert np.all(np.abs(np.abs(T[sl]) - mu_c * N[sl]) < 1e-12)
    assert np.all(T[sl] * res["slip"][sl] <= 0)
    # features: s only on edges, u only in contact
    on_edge = res["feature"] == "edge"
    assert np.all(np.isnan(res["s"]) == ~on_edge)
    assert np.all(np.isnan(res["u"]) == (res["feature"] == "none"))
    assert np.all((res["vertex"] >= 0) == (res["feature"] == "vertex"))
    if HANDOVER[name]["object"]["type"] == "ellipse":
        assert np.all(res["edge"] == -1)  # no edges: the contact's place is s
    else:
        assert np.all((res["edge"] >= 0) == np.isin(res["feature"], ["edge", "flush"]))
    # a second contact: its force pushes, its coordinates only while it lasts
    two = res["second_feature"] != "none"
    assert np.all(res["second_normal_force"] >= -1e-12)
    assert np.all(np.isnan(res["second_u"]) == ~two)
    assert np.all(np.isnan(res["second_s"]) == (res["second_feature"] != "edge"))
    assert np.all((res["second_mode"] == "frictionless") | two)


@pytest.mark.parametrize(
    "name",
    [
        "disk-nonagon-rolling",
        "line-box-pivot-tilted",
        "disk-nonagon-brake",
        "disk-nonagon-brake-friction",
        "disk-L-liftoff",
        "disk-U-corners",
        "disk-ellipse-brake",
        "disk-ellipse-brake-friction",
        "ellipse-ellipse-brake-friction",
        "line-ellipse-brake-friction",
        "line-table-pivot-friction",
        "line-stool-liftoff-friction",
    ],
)
def test_mirror_symmetry(name):
    a, b = run(name), run_mirrored(name)
    n = len(HANDOVER[name]["object"].get("vertices", []))
    assert kinds(a) == kinds(b)
    np.testing.assert_allclose([e["t"] for e in b["events"]], [e["t"] for e in a["events"]], atol=1e-10)
    for ea, eb in zip(a["events"], b["events"]):
        assert eb["to"]["feature"] == ea["to"]["feature"]
        assert eb["to"]["vertex"] == mirror_vertex(n, ea["to"]["vertex"])
        assert eb["to"]["edge"] == mirror_edge(n, ea["to"]["edge"])
    assert list(b["feature"]) == list(a["feature"])
    np.testing.assert_allclose(b["x"], -a["x"], atol=1e-11)
    np.testing.assert_allclose(b["y"], a["y"], atol=1e-11)
    np.testing.assert_allclose(b["theta"] - b["theta"][0], -(a["theta"] - a["theta"][0]), atol=1e-10)
    np.testing.assert_allclose(b["omega"], -a["omega"], atol=1e-9)


@pytest.mark.parametrize("name", ["disk-L-wedge-friction", "ellipse-L-wedge-impact-friction"])
def test_wedged_block_moves_with_the_finger(name):
    """Both contacts rolling: the block's velocity is the finger's, it does
    not turn, and both forces push inside their cones; the wedge is entered
    (by sliding into stick, or by the impact) and left again."""
    sc, res = HANDOVER[name], run(name)
    wedged = (res["mode"] == "rolling") & (res["second_mode"] == "rolling") & (res["second_feature"] != "none")
    assert wedged.sum() > 5 and not wedged[-1]
    t = res["t"][wedged]
    v0 = np.asarray(sc["finger_velocity"], float)
    t1, a1 = sc["finger_motion"][0]["duration"], np.asarray(sc["finger_motion"][0]["acceleration"], float)
    a2 = np.asarray(sc["finger_motion"][1]["acceleration"], float)
    vF = np.where((t <= t1)[:, None], v0 + t[:, None] * a1, v0 + t1 * a1 + (t - t1)[:, None] * a2)
    np.testing.assert_allclose(res["vx"][wedged], vF[:, 0], atol=1e-9)
    np.testing.assert_allclose(res["vy"][wedged], vF[:, 1], atol=1e-9)
    np.testing.assert_allclose(res["omega"][wedged], 0.0, atol=1e-8)
    assert np.all(res["normal_force"][wedged] > 0) and np.all(res["second_normal_force"][wedged] > 0)


@pytest.mark.parametrize("pair", ["disk_polygon", "ellipse_polygon"])
@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_agrees_with_single_contact_reference(pair, mu):
    sc = scenario(pair, mu, False)
    a, b = reference_simulate_handover(sc), reference_simulate(sc)
    assert kinds(a) == ["end"] and set(a["feature"]) == {"edge"}
    for key in ("u", "s", "x", "y", "theta", "vx", "vy", "omega"):
        assert np.max(np.abs(a[key] - b[key])) < 1e-12, key
    # at a finger-acceleration switch either one-sided force is right
    switches = np.cumsum([m["duration"] for m in sc["finger_motion"]])
    keep = ~np.isin(np.round(a["t"], 12), np.round(switches, 12))
    assert np.max(np.abs(a["normal_force"] - b["normal_force"])[keep]) < 1e-10


def test_tolerance_and_baumgarte_independence():
    sc = HANDOVER["ellipse-nonagon-rolling"]
    a = run("ellipse-nonagon-rolling")
    b = reference_simulate_handover(sc, rtol=1e-10, atol=1e-12, baumgarte=5.0)
    assert kinds(a) == kinds(b)
    assert max(abs(ea["t"] - eb["t"]) for ea, eb in zip(a["events"], b["events"])) < 1e-8
    for key in ("x", "y", "theta"):
        assert np.max(np.abs(a[key] - b[key])) < 1e-9


def _model(finger, vertices):
    sc = {
        "finger": finger,
        "object": {"type": "polygon", "vertices": vertices, "mass": 2.0},
        "contact": {"vertex": 0, "u": 0.0, "theta": 0.0},
        "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.0]}],
    }
    return HandoverModel(sc)


SQUARE = [[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]]


def test_impact_single_point_by_hand():
    """A disk finger moving at v up hits a resting square's bottom edge at
    s: per unit mass Lambda = v / (1 + s^2/rho^2), omega = Lambda s / rho^2."""
    m = _model({"type": "disk", "radius": 0.01}, SQUARE)
    rho2 = 0.04**2 / 6
    v, s = 0.3, 0.007
    X = np.array([-s, 0.01 + 0.02])  # the finger at the origin touches (0, 0.01) = edge point s
    y = np.array([X[0], X[1], 0.0, 0.0, 0.0, 0.0])
    m.motion.V[0] = np.array([0.0, v])
    rows = m.rows(feat("edge", edge=0), 0.0, y, 0)
    zp, Lam, act = m.impact(rows, y[3:6].copy(), np.array([0.0, v]))
    lam = v / (1 + s * s / rho2)
    assert act == (0,)
    assert abs(Lam[0] - lam) < 1e-15 and abs(zp[1] - lam) < 1e-15 and abs(zp[0]) < 1e-18
    assert abs(zp[2] - lam * s / rho2) < 1e-12
    # the contact point moves with the finger afterwards; KE (finger frame) drops
    assert abs(zp[1] + zp[2] * s - v) < 1e-15
    ke = lambda z: (z[0] ** 2 + (z[1] - v) ** 2 + rho2 * z[2] ** 2) / 2
    assert ke(zp) < ke(np.zeros(3))


def test_impact_two_points_by_hand():
    """A line finger moving at v hits the flat bottom of a resting square:
    both corners take m v / 2, no rotation.  The square turning fast enough
    that one corner recedes: only the other corner takes an impulse."""
    m = _model({"type": "line", "normal": [0.0, 1.0]}, SQUARE)
    v = 0.2
    y = np.array([0.0, 0.02, 0.0, 0.0, 0.0, 0.0])
    rows = m.rows(feat("flush", edge=0), 0.0, y, 0)
    zp, Lam, act = m.impact(rows, np.zeros(3), np.array([0.0, v]))
    assert act == (0, 1)
    np.testing.assert_allclose(Lam, [v / 2, v / 2], rtol=1e-14)
    np.testing.assert_allclose(zp, [0.0, v, 0.0], atol=1e-15)
    # spinning (omega > v 0.02/rho^2 = 15/s): holding both would pull at corner 1
    om = 30.0
    zp, Lam, act = m.impact(rows, np.array([0.0, 0.0, om]), np.array([0.0, v]))
    assert act == (0,) and Lam[1] == 0.0 and Lam[0] > 0
    rho2 = 0.04**2 / 6
    # hand: corner 0 at r = (-0.02, -0.02): G = (0, 1, -0.02)
    lam = (v - (-0.02) * om) / (1 + 0.02**2 / rho2)
    assert abs(Lam[0] - lam) < 1e-14
    assert zp[1] - 0.02 * zp[2] == pytest.approx(v, abs=1e-15)  # corner 0 moves with the finger
    assert zp[1] + 0.02 * zp[2] > v  # corner 1 separates


def test_stop_on_and_bad_input():
    sc = dict(HANDOVER["disk-nonagon-corner_break"], stop_on=["vertex"])
    res = reference_simulate_handover(sc)
    assert res["status"] == 1 and kinds(res) == ["vertex"]
    assert res["t"][-1] < res["events"][0]["t"] and set(res["feature"]) == {"edge"}
    with pytest.raises(ValueError, match="stop_on"):
        reference_simulate_handover(dict(sc, stop_on=["corner"]))
    bad = dict(HANDOVER["disk-nonagon-rolling"])
    with pytest.raises(ValueError, match="vertex"):
        reference_simulate_handover(dict(bad, contact=dict(bad["contact"], vertex=9)))
    with pytest.raises(ValueError, match="inside the finger"):
        reference_simulate_handover(dict(bad, contact=dict(bad["contact"], theta=bad["contact"]["theta"] + 1.2)))
    assert math.isfinite(run("disk-nonagon-rolling")["u"][-1])


@pytest.mark.parametrize(
    "case", ["disk_polygon-roll_slide_roll", "disk_polygon-slide_roll_slide", "ellipse_polygon-roll_slide_roll"]
)
def test_finger_friction_agrees_with_the_contact_friction_reference(case):
    """Rolling and sliding on an edge without hand-overs: the same as
    contact_friction.py (a different formulation of the tangential force)."""
    sc = cf_scenario(case)
    a, b = reference_simulate_handover(sc), reference_simulate_cf(sc)
    ta = [e["t"] for e in a["events"] if e["kind"] == "mode_change"]
    np.testing.assert_allclose(ta, b["mode_change_times"], atol=1e-9)
    for key in ("u", "s", "x", "y", "theta"):
        assert np.max(np.abs(a[key] - b[key])) < 1e-11, key
    assert np.max(np.abs(a["omega"] - b["omega"])) < 1e-10
    assert list(a["mode"]) == list(b["mode"])


def test_coulomb_impact_by_hand():
    """A disk finger moving at (vt, v) hits a resting square's bottom edge at
    its foot (s = 0, h = 0.02 below the centroid): sticking needs
    Lambda_t / Lambda_n = vt (1 + 0) / (v (1 + h^2/rho^2)); inside the cone
    it sticks, outside it takes Lambda_t = mu Lambda_n."""
    rho2 = 0.04**2 / 6
    h = 0.02
    v, vt = 0.3, 0.1
    y = np.array([0.0, 0.01 + h, 0.0, 0.0, 0.0, 0.0])
    vF = np.array([vt, v])
    ratio = vt / (v * (1 + h * h / rho2))  # the sticking impulse's tangent / normal
    for mu, sticks in ((1.5 * ratio, True), (0.5 * ratio, False)):
        m = _model({"type": "disk", "radius": 0.01}, SQUARE)
        m.mu_c = mu
        (row,) = m.rows(feat("edge", edge=0), 0.0, y, 0)
        zp, imp, md = m.coulomb_impact(row, np.zeros(3), vF)
        P = imp / 2.0  # per unit mass (mass 2)
        assert P[1] == pytest.approx(v, rel=1e-14)  # normal impulse through the centroid: Lambda_n = v
        # the contact point's normal velocity is the finger's
        assert zp[1] == pytest.approx(v, rel=1e-14)
        if sticks:
            assert md == "resolve"
            # tangential: vt = Lambda_t (1 + h^2/rho^2) -> the contact point moves with the finger
            assert P[0] == pytest.approx(vt / (1 + h * h / rho2), rel=1e-13)
            assert zp[0] + h * zp[2] == pytest.approx(vt, rel=1e-12)
        else:
            assert md == "sliding-"  # t = J n = (-1, 0): the tangential force (+x) is negative along t
            assert abs(P[0]) == pytest.approx(mu * P[1], rel=1e-13)
            assert zp[0] + h * zp[2] < vt
        ke = lambda z: ((z[0] - vt) ** 2 + (z[1] - v) ** 2 + rho2 * z[2] ** 2) / 2
        assert ke(zp) < ke(np.zeros(3))


def test_stop_on_agrees_with_the_fixtures_of_the_simulator_before_hand_overs():
    """The stored trajectories of the simulator before hand-overs (ending at
    the first corner or break): the reference with the same stop_on gives
    the same events and samples to the simulator's default accuracy."""
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fixtures", "stop_on_before.json")
    with open(path) as fh:
        cases = json.load(fh)["cases"]
    for name, case in cases.items():
        res = reference_simulate_handover(dict(case["scenario"], stop_on=["vertex", "contact_break", "second_contact"]))
        assert res["status"] == case["status"], name
        assert kinds(res) == [e["kind"] for e in case["events"]], name
        np.testing.assert_allclose([e["t"] for e in res["events"]], [e["t"] for e in case["events"]], atol=1e-8)
        n = len(case["arrays"]["t"])
        assert len(res["t"]) == n, name
        for key in ("x", "y", "theta", "u", "s"):
            np.testing.assert_allclose(res[key], case["arrays"][key], rtol=0, atol=5e-9, err_msg=f"{name} {key}")


def test_ellipse_object_gap_and_contact_point_by_brute_force():
    """An ellipse object: the separating-direction gap against a disk finger
    is the distance from the finger's centre to the outline (densely
    sampled, then refined by a bounded scalar search) less the radius; in
    contact the finger's point (u) and the object's point (s) coincide."""
    from scipy.optimize import minimize_scalar

    sc = HANDOVER["disk-ellipse-brake"]
    m = HandoverModel(sc)
    a, b, r = sc["object"]["a"], sc["object"]["b"], sc["finger"]["radius"]
    rng = np.random.default_rng(3)
    tt = np.linspace(-math.pi, math.pi, 4097)
    for _ in range(40):
        th = rng.uniform(-math.pi, math.pi)
        c = rng.uniform(0.03, 0.08) * np.array([math.cos(q := rng.uniform(-math.pi, math.pi)), math.sin(q)])
        cb = np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]]) @ c  # centre in the body frame
        d2 = lambda s: (a * math.cos(s) - cb[0]) ** 2 + (b * math.sin(s) - cb[1]) ** 2
        k = int(np.argmin([d2(s) for s in tt]))
        best = minimize_scalar(
            d2, bounds=(tt[max(k - 1, 0)], tt[min(k + 1, 4096)]), method="bounded", options={"xatol": 1e-13}
        )
        brute = math.sqrt(best.fun) - r
        if brute < 1e-3:
            continue  # the finger's centre near or inside the outline
        m.ec.psi = None  # a fresh global search
        got = m.outline_distance(np.zeros(2), th, c)[0]
        assert abs(got - brute) < 1e-11, (got, brute)
    res = run("disk-ellipse-brake")
    on = res["feature"] == "edge"
    assert on.sum() > 5 and (~on).sum() > 5
    for i in np.flatnonzero(on):
        th, s, u = res["theta"][i], res["s"][i], res["u"][i]
        Rm = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        po = np.array([res["x"][i], res["y"][i]]) + Rm @ [a * math.cos(s), b * math.sin(s)]
        pf = np.array([res["finger_x"][i], res["finger_y"][i]]) + r * np.array([math.cos(u), math.sin(u)])
        assert np.linalg.norm(po - pf) < 1e-11


@pytest.mark.parametrize("name", ["line-box-pivot-friction", "line-box-pivot-friction-sliding"])
def test_flush_friction_per_corner(name):
    """Flush with finger friction, the aggregate (one tangential force T on
    the line) against Coulomb at each corner (the two-point machinery:
    unknowns N_j, T_j, |T_j| <= mu_c N_j, both rolling or both sliding):
    the same accelerations at every flush sample, the per-corner forces a
    split of T in the cones; and the flush landing's impulse by a brute
    force over impulses: the plastic normal conditions leave the tangential
    impulse free, and Coulomb picks the sticking one if it is in the cone,
    else the one on the cone's edge nearest it."""
    sc = HANDOVER[name]
    m = HandoverModel(sc)
    res = run(name)
    mu = sc["contact_friction"]
    fl = np.flatnonzero((res["feature"] == "flush") & (np.diff(res["t"], prepend=-1) > 0))[1:]
    assert fl.size > 5
    for i in fl:
        t = res["t"][i]
        y = np.array([res[k][i] for k in ("x", "y", "theta", "vx", "vy", "omega")])
        kseg = m.motion.segment(t if t < res["t"][-1] else np.nextafter(t, 0))
        md = {"rolling": "rolling", "sliding": None}[res["mode"][i]]
        fe = feat("flush", edge=res["edge"][i], mode=md or "sliding+")
        if md is None:
            # the sign: against the slip
            wt = m.rows(fe, t, y, kseg)[0]["wt"]
            fe["mode"] = "sliding-" if wt > 0 else "sliding+"
        A, al, lam, rows = m.accelerations(fe, t, y, kseg)
        Af, alf = m.friction_acc(y[2], y[3:5], y[5])
        A2, al2, N, T, slack = m._accel_two(rows, Af, alf, (fe["mode"], fe["mode"]))
        assert np.linalg.norm(A - A2) < 1e-9 * (1 + np.linalg.norm(A)) and abs(al - al2) < 1e-9 * (1 + abs(al))
        np.testing.assert_allclose(N, lam, rtol=1e-8, atol=1e-12)
        assert slack >= 0 and np.all(np.abs(T) <= mu * N + 1e-12)
        assert abs(T.sum() - rows[0]["T"]) < 1e-9 * (1 + abs(rows[0]["T"]))
    # the landing impulse by brute force
    (ev,) = [e for e in res["events"] if e["kind"] == "flush"]
    before = np.array([ev["before"][k] for k in ("vx", "vy", "omega")])
    t = ev["t"]
    y = np.array([ev[k] for k in ("x", "y", "theta")] + list(before))
    kseg = m.motion.segment(t)
    vF = m.motion.state(t, kseg)[1]
    rows = m.rows(feat("flush", edge=ev["to"]["edge"], mode="rolling"), t, y, kseg)
    Gn, Gt = [r["G"] for r in rows], rows[0]["Gt"]
    M = np.array([[g @ (m.W * h) for h in Gn] for g in Gn])

    def scan(grid):
        best = None
        for Lt in grid:
            # the normal impulses making both corners' normal velocities the finger's
            L = np.linalg.solve(M, [g[:2] @ vF - g @ before - Lt * (g @ (m.W * Gt)) for g in Gn])
            if L.min() < 0 or abs(Lt) > mu * L.sum():
                continue
            zp = before + m.W * (L[0] * Gn[0] + L[1] * Gn[1] + Lt * Gt)
            slip = Gt @ zp - Gt[:2] @ vF
            if best is None or abs(slip) < abs(best[0]):
                best = (slip, zp, Lt)
        return best

    best = scan(np.linspace(-0.2, 0.2, 4001))  # per unit mass, N s / kg
    best = scan(np.linspace(best[2] - 2e-4, best[2] + 2e-4, 4001))
    after = np.array([ev[k] for k in ("vx", "vy", "omega")])
    np.testing.assert_allclose(after, best[1], rtol=0, atol=1e-6 * np.abs(after).max())
    if name.endswith("sliding"):
        assert abs(best[0]) > 1e-3  # the cone's edge: it still slips after
    else:
        assert abs(best[0]) < 1e-5
