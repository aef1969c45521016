"""Three-point contact: a curved finger touching a non-convex object at three
places (the object locked in a pocket). The lock's forces against an
independent numpy solve (and scipy's linprog with finger friction), the
lift-off instant against a scan of the force's sign, energy at the impacts,
and seeded random pockets (U notches, disk and ellipse fingers, finger
friction 0, 0.2, 1) that run to their duration without penetration."""

from __future__ import annotations

import copy
import os
import sys

import numpy as np
import pushsense as ps
import pytest
from geom import polygon_props, rot
from scipy.optimize import linprog

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from test_handover_invariants import check_two_point_impacts, finger_at  # noqa: E402

pytestmark = pytest.mark.handover

U = [[0, 0], [0.07, 0], [0.07, 0.04], [0.05, 0.04], [0.05, 0.015], [0.02, 0.015], [0.02, 0.04], [0, 0.04]]
NOTCH = {
    "finger": {"type": "ellipse", "a": 0.016, "b": 0.005, "angle": 1.1},
    "object": {"type": "polygon", "mass": 0.2, "vertices": U},
    "support_friction": 0.3,
    "contact": {"edge": 4, "s": -0.012, "u": -2.1214372411860545},
    "finger_velocity": [-0.02, 0.0],
    "finger_motion": [{"duration": 0.5, "acceleration": [-0.3, 0.0]}, {"duration": 0.3, "acceleration": [0.0, 0.6]}],
    "duration": 0.8,
    "sample_rate": 500,
}


def accel_at(sc, t):
    t0 = 0.0
    for m in sc["finger_motion"]:
        if t <= t0 + m["duration"]:  # a sample at a piece's end is the piece's
            return np.asarray(m["acceleration"], float)
        t0 += m["duration"]
    return np.zeros(2)


def centred(sc):
    _, c, _ = polygon_props(sc["object"]["vertices"])
    return np.asarray(sc["object"]["vertices"], float) - c


def finger_normal_of_edge(P, theta, i):
    """The finger's outward normal on edge i (the edge's inward normal), world."""
    d = rot(theta) @ (P[(i + 1) % len(P)] - P[i])
    d /= np.linalg.norm(d)
    return np.array([-d[1], d[0]])


def ellipse_point(f, m):
    """The ellipse finger's point (from its centre) whose outward normal is m."""
    R = rot(f["angle"])
    ml = R.T @ m
    a, b = f["a"], f["b"]
    return R @ (np.array([a * a * ml[0], b * b * ml[1]]) / np.hypot(a * ml[0], b * ml[1]))


def lock_columns(sc, tr, k, edges):
    """Columns (n, r x n) of the three contacts at sample k, and the offsets r."""
    P = centred(sc)
    pf = np.array([tr.finger_x[k], tr.finger_y[k]])
    pos = np.array([tr.x[k], tr.y[k]])
    cols, rs = [], []
    for i in edges:
        n = finger_normal_of_edge(P, tr.theta[k], i)
        r = pf + ellipse_point(sc["finger"], n) - pos
        cols.append([n[0], n[1], r[0] * n[1] - r[1] * n[0]])
        rs.append(r)
    return np.array(cols).T, rs


def need(sc, v, a):
    """m a_F minus the support friction of a block translating at v (uniform
    pressure: -mu m g along v, no moment about the centroid)."""
    m = sc["object"]["mass"]
    fr = -sc["support_friction"] * 9.81 * m * v / np.linalg.norm(v)
    return np.array([m * a[0] - fr[0], m * a[1] - fr[1], 0.0])


def test_the_locked_forces_match_an_independent_solve_and_the_lift_off_the_force_sign():
    tr = ps.simulate(NOTCH)
    assert tr.status == 0, tr.message
    lock = np.where(tr.third_feature != "none")[0]
    assert len(lock) > 100
    assert (tr.third_feature[lock] == "edge").all() and (tr.third_edge[lock] == 3).all()
    for k in lock:
        _, vF = finger_at(NOTCH, tr.t[k])
        assert tr.omega[k] == 0.0 and np.allclose([tr.vx[k], tr.vy[k]], vF, atol=1e-13, rtol=0)
        A, _ = lock_columns(NOTCH, tr, k, [4, 5, 3])
        lam, *_ = np.linalg.lstsq(A, need(NOTCH, vF, accel_at(NOTCH, tr.t[k])), rcond=None)
        got = np.array([tr.normal_force[k], tr.second_normal_force[k], tr.third_normal_force[k]])
        np.testing.assert_allclose(got, lam, rtol=1e-7, atol=1e-9)
        assert (got >= 0).all()
    # The lift-off: the right wall (edge 3) lets go where its force, scanned
    # on a 1 us grid from the last locked sample, changes sign.
    lift = [e for e in tr.events if e["kind"] == "lift_off"]
    assert len(lift) == 1 and lift[0]["second"] == {"feature": "edge", "edge": 3, "vertex": -1}
    k = lock[-1]
    A, _ = lock_columns(NOTCH, tr, k, [4, 5, 3])
    ts = np.arange(tr.t[k], 0.8, 1e-6)
    third = [np.linalg.solve(A, need(NOTCH, finger_at(NOTCH, t)[1], accel_at(NOTCH, t)))[2] for t in ts]
    scan = ts[np.argmax(np.array(third) < 0)]
    assert abs(scan - lift[0]["t"]) <= 2e-6
    check_two_point_impacts(NOTCH, tr)


def test_with_finger_friction_the_locked_forces_lie_in_their_cones():
    sc = copy.deepcopy(NOTCH)
    sc["contact_friction"] = 0.2
    tr = ps.simulate(sc)
    assert tr.status == 0, tr.message
    lock = np.where(tr.third_feature != "none")[0]
    assert len(lock) > 100 and (tr.mode[lock] == "rolling").all()
    mu = 0.2
    for k in lock[::10]:
        _, vF = finger_at(sc, tr.t[k])
        b = need(sc, vF, accel_at(sc, tr.t[k]))
        A, rs = lock_columns(sc, tr, k, [4, 5, 3])
        ns = A[:2].T
        ts_ = [np.array([-n[1], n[0]]) for n in ns]
        tcols = np.array([[t[0], t[1], r[0] * t[1] - r[1] * t[0]] for t, r in zip(ts_, rs)]).T
        # Some forces inside the three cones exist (linprog over the cones' edges).
        edges = np.hstack([A + mu * tcols, A - mu * tcols])
        res = linprog(np.zeros(6), A_eq=edges, b_eq=b, bounds=[(0, None)] * 6, method="highs")
        assert res.status == 0
        # The reported normal forces with some tangential ones inside the
        # cones solve the rigid motion (the primary's tangential one as
        # reported; the finger's tangent there is either sign of ts_).
        lam = np.array([tr.normal_force[k], tr.second_normal_force[k], tr.third_normal_force[k]])
        assert (lam >= 0).all() and abs(tr.tangential_force[k]) <= mu * lam[0] + 1e-12
        rest = b - A @ lam
        res = linprog(
            np.zeros(3),
            A_eq=tcols,
            b_eq=rest,
            bounds=[(-mu * lam[i] - 1e-9, mu * lam[i] + 1e-9) for i in range(3)],
            method="highs",
        )
        assert res.status == 0
    check_two_point_impacts(sc, tr)


def clearance(sc, tr, k):
    """Least distance-like clearance of the whole outline from the finger
    at sample k (metres for a disk; the unit-disk frame for an ellipse)."""
    P = centred(sc)
    pf = np.array([tr.finger_x[k], tr.finger_y[k]])
    Q = np.array([tr.x[k], tr.y[k]]) + P @ rot(tr.theta[k]).T - pf
    f = sc["finger"]
    if f["type"] == "ellipse":
        Q = Q @ rot(f["angle"])
        Q = Q / np.array([f["a"], f["b"]])
        r = 1.0
    else:
        r = f["radius"]
    best = np.inf
    for i in range(len(Q)):
        a, b = Q[i], Q[(i + 1) % len(Q)]
        d = b - a
        s = np.clip(-a @ d / (d @ d), 0, 1)
        best = min(best, np.linalg.norm(a + s * d) - r)
    return best


def random_pocket(rng, kind, mu):
    if kind == "ellipse":
        # A U notch of random width and depth; the long finger on its floor
        # near the left wall, pushed left.
        w = rng.uniform(0.029, 0.032)
        depth = rng.uniform(0.02, 0.03)
        x0 = 0.02
        V = [[0, 0], [0.07, 0], [0.07, depth + 0.015], [x0 + w, depth + 0.015], [x0 + w, 0.015]]
        V += [[x0, 0.015], [x0, depth + 0.015], [0, depth + 0.015]]
        sc = copy.deepcopy(NOTCH)
        sc["object"]["vertices"] = V
        sc["contact"]["s"] = float(rng.uniform(-0.0125, -0.0115))
        sc["finger_velocity"] = [float(rng.uniform(-0.025, -0.015)), 0.0]
        sc["finger_motion"] = [
            {"duration": 0.5, "acceleration": [float(rng.uniform(-0.4, -0.2)), 0.0]},
            {"duration": 0.3, "acceleration": [float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.8, 0.8))]},
        ]
    else:
        # A trapezoidal pocket whose floor and walls are tangent to the disk:
        # the disk slides up the left wall into it.
        top = rng.uniform(0.015, 0.025)
        lean = rng.uniform(0.006, 0.012)
        P, Q = np.array([0.025, 0.0]), np.array([0.025 + lean, top])
        d = (Q - P) / np.linalg.norm(Q - P)
        half = 0.005
        cx = Q[0] + half
        lo, hi = 1e-4, top
        for _ in range(200):
            r = 0.5 * (lo + hi)
            c = np.array([cx, top - r]) - P
            lo, hi = (r, hi) if abs(d[0] * c[1] - d[1] * c[0]) > r else (lo, r)
        V = [[0, 0], P.tolist(), Q.tolist(), [cx + half, top], [2 * cx - P[0], 0], [0.08, 0], [0.08, 0.05], [0, 0.05]]
        n = np.array([-d[1], d[0]])
        # Start a third to a half of the way up the wall: s is measured along
        # the edge from the foot of the centroid's perpendicular.
        _, c, _ = polygon_props(V)
        length = np.linalg.norm(Q - P)
        s = float(rng.uniform(0.3, 0.6) * length - (c - P) @ d)
        sc = {
            "finger": {"type": "disk", "radius": float(r)},
            "object": {"type": "polygon", "mass": 0.2, "vertices": V},
            "support_friction": 0.3,
            "contact": {"edge": 1, "s": s, "u": float(np.arctan2(n[1], n[0]))},
            "finger_velocity": [float(rng.uniform(-0.01, 0.01)), 0.03],
            "finger_motion": [{"duration": 0.4, "acceleration": [0.0, float(rng.uniform(0.1, 0.5))]}],
            "duration": 0.4,
            "sample_rate": 200,
        }
    sc["contact_friction"] = mu
    return sc


@pytest.mark.parametrize("mu", [0.0, 0.2, 1.0])
@pytest.mark.parametrize("kind", ["ellipse", "disk"])
def test_random_pockets_run_to_their_duration_without_penetration(kind, mu):
    rng = np.random.default_rng(11 + int(10 * mu) + (kind == "disk"))
    n_three = 0
    for _ in range(4):
        sc = random_pocket(rng, kind, mu)
        tr = ps.simulate(sc)
        assert tr.status == 0, (tr.message, sc)
        tol = 1e-9 / (sc["finger"]["b"] if kind == "ellipse" else 1.0)
        for k in range(len(tr)):
            assert clearance(sc, tr, k) >= -tol, (k, sc)
        assert (tr.third_normal_force >= 0).all()
        check_two_point_impacts(sc, tr)
        n_three += (tr.third_feature != "none").any()
    # (At finger friction 1 the long finger sticks on the floor and wall and
    # never turns far enough to reach the far wall.)
    assert n_three > 0 or (kind == "ellipse" and mu == 1.0)


def test_the_lock_matches_the_independent_reference():
    """The notch push (lock, then the right wall's lift-off) against the
    reference's own formulation: the same events at the same times (1e-6 s),
    the same contacts at every sample, the pose within 2e-5 rad and 5e-7 m,
    the third force within 1e-6 N."""
    from reference.handover import reference_simulate_handover

    tr = ps.simulate(NOTCH)
    ref = reference_simulate_handover(NOTCH)
    assert ref["status"] == 0
    kinds = [e["kind"] for e in tr.events]
    assert kinds == [e["kind"] for e in ref["events"]] == ["second_contact", "second_contact", "lift_off", "end"]
    for a, b in zip(tr.events, ref["events"]):
        assert abs(a["t"] - b["t"]) < 1e-6
        assert a.get("second") == b.get("second")
    np.testing.assert_array_equal(tr.feature, ref["feature"])
    np.testing.assert_array_equal(tr.second_feature, ref["second_feature"])
    np.testing.assert_array_equal(tr.third_feature, ref["third_feature"])
    np.testing.assert_array_equal(tr.third_edge, ref["third_edge"])
    np.testing.assert_allclose(tr.theta, ref["theta"], atol=2e-5, rtol=0)
    np.testing.assert_allclose(tr.x, ref["x"], atol=5e-7, rtol=0)
    np.testing.assert_allclose(tr.y, ref["y"], atol=5e-7, rtol=0)
    np.testing.assert_allclose(tr.third_normal_force, ref["third_normal_force"], atol=1e-6, rtol=0)
    # The reference's impacts dissipate too.
    assert min(ref["impact_dissipation"]) >= -1e-15


def cone_edges(sc, tr, k, mu):
    """The three contacts' cone-edge columns (n +- mu t, r x (n +- mu t)) at sample k."""
    A, rs = lock_columns(sc, tr, k, [4, 5, 3])
    ts_ = [np.array([-n[1], n[0]]) for n in A[:2].T]
    tcols = np.array([[t[0], t[1], r[0] * t[1] - r[1] * t[0]] for t, r in zip(ts_, rs)]).T
    return np.hstack([A + mu * tcols, A - mu * tcols])


def test_with_finger_friction_the_lock_ends_where_no_forces_inside_the_cones_are_left():
    """The finger turns up hard at 0.5 s: the lock holds while some forces
    inside the three cones give the block the finger's acceleration (linprog
    on the locked geometry), and ends, the right wall lifting off and the
    others sliding, where none are left (1 us before: feasible; after: not)."""
    sc = copy.deepcopy(NOTCH)
    sc["contact_friction"] = 0.2
    sc["finger_motion"][1]["acceleration"] = [0.0, 1.5]
    tr = ps.simulate(sc)
    assert tr.status == 0, tr.message
    (lift,) = [e for e in tr.events if e["kind"] == "lift_off"]
    assert lift["second"] == {"feature": "edge", "edge": 3, "vertex": -1}
    k = np.where(tr.third_feature != "none")[0][-1]
    assert tr.t[k] < lift["t"] < tr.t[k + 1] and tr.third_feature[k + 1] == "none"
    edges = cone_edges(sc, tr, k, 0.2)

    def feasible(t):
        b = need(sc, finger_at(sc, t)[1], accel_at(sc, t))
        res = linprog(np.zeros(6), A_eq=edges, b_eq=b, bounds=[(0, None)] * 6, method="highs")
        return res.status == 0

    assert feasible(lift["t"] - 1e-6) and not feasible(lift["t"] + 1e-6)
    after = np.arange(len(tr)) > k
    assert (tr.mode[after] == "sliding").all() and (tr.second_mode[after] == "sliding").all()
    check_two_point_impacts(sc, tr)


@pytest.mark.parametrize("suffix", [".json", ".csv"])
def test_files_without_the_third_contact_columns_read_with_none(tmp_path, suffix):
    """A file written before three-point contacts were followed (JSON, or a
    CSV table) reads with no third contact anywhere."""
    import json

    tr = ps.simulate(NOTCH)
    p = tmp_path / f"old{suffix}"
    tr.save(p)
    if suffix == ".json":
        d = json.loads(p.read_text())
        for k in [k for k in d if k.startswith("third_")]:
            del d[k]
        p.write_text(json.dumps(d))
    else:
        rows = [r.split(",") for r in p.read_text().splitlines()]
        keep = [i for i, k in enumerate(rows[0]) if not k.startswith("third_")]
        assert len(keep) == len(rows[0]) - 6
        p.write_text("\n".join(",".join(r[i] for i in keep) for r in rows) + "\n")
    back = ps.Trajectory.load(p)
    assert (back.third_feature == "none").all() and np.isnan(back.third_u).all()
    assert (back.third_normal_force == 0).all() and (back.third_edge == -1).all()
    np.testing.assert_array_equal(back.second_feature, tr.second_feature)
    np.testing.assert_array_equal(back.x, tr.x)
