"""The initial-pose observer: round trips (simulate, read the finger contact,
locate, recover the pose) on generated shapes and pushes; infeasible starts;
symmetric twins against true ambiguities; parallel against serial; the
table; bad problems; the commands. Poses and regions are checked with
geometry written here, independently of the library."""

import copy
import json
import math
import os
import subprocess
import sys

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario
from geom import finger_point, object_point, polygon_props, rot
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

FAST = settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------------------
# Independent geometry
# ---------------------------------------------------------------------------


def true_pose(sc):
    """World pose of the centroid frame for the scenario's initial contact,
    the finger at the origin: tangents antiparallel, contact points equal."""
    c = sc["contact"]
    edge = c.get("edge", 0)
    pf, tf, _ = finger_point(sc["finger"], c["u"])
    pb, tb = object_point(sc["object"], edge, c["s"])
    th = math.atan2(-tf[1], -tf[0]) - math.atan2(tb[1], tb[0])
    pos = pf - rot(th) @ pb
    return pos[0], pos[1], math.atan2(math.sin(th), math.cos(th))


def region_distance(obj, a, b):
    """Largest vertex displacement under the best relabelling (polygon), or
    centre distance plus (a - b)|sin dtheta| (ellipse): 0 iff same region."""
    (xa, ya, ta), (xb, yb, tb) = a, b
    if obj["type"] == "ellipse":
        return math.hypot(xa - xb, ya - yb) + abs(obj["a"] - obj["b"]) * abs(math.sin(ta - tb))
    _, c, _ = polygon_props(obj["vertices"])
    v = np.asarray(obj["vertices"], float) - c
    wa = v @ rot(ta).T + [xa, ya]
    wb = v @ rot(tb).T + [xb, yb]
    return min(np.max(np.linalg.norm(wa - np.roll(wb, -k, axis=0), axis=1)) for k in range(len(v)))


def pose_of(c):
    p = c["pose"]
    return p["x"], p["y"], p["theta"]


def wrap(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


def make_problem(sc, times, noise=None):
    """Simulate the push, read u at `times`, drop contact.edge/s."""
    tr = ps.simulate({**sc, "sample_rate": 1000})
    assert tr.success, tr.message
    us = np.interp(times, tr.t, np.unwrap(tr.u)) if sc["finger"]["type"] != "line" else np.interp(times, tr.t, tr.u)
    readings = []
    for k, (t, u) in enumerate(zip(times, us)):
        u = float(u) + (0.0 if noise is None else float(noise[k]))
        readings.append({"t": float(t), "u": wrap(u) if sc["finger"]["type"] != "line" else u})
    prob = copy.deepcopy(sc)
    prob["contact"] = {"u": sc["contact"]["u"]}
    prob["readings"] = readings
    return prob, tr


def exact_problem(sc, t2):
    """Readings at t2 / 2 and t2, sampled exactly by the simulator."""
    tr = ps.simulate({**sc, "duration": t2, "sample_rate": 2.0 / t2})
    assert tr.success and len(tr.t) == 3, tr.message
    prob = copy.deepcopy(sc)
    prob["contact"] = {"u": sc["contact"]["u"]}
    prob["duration"] = t2
    prob["readings"] = [{"t": float(tr.t[1]), "u": float(tr.u[1])}, {"t": float(tr.t[2]), "u": float(tr.u[2])}]
    return prob, tr


def check_consistent_candidates_reproduce_readings(cands, prob):
    """Every candidate the observer calls consistent, simulated afresh from
    its contact, reproduces the readings."""
    for i, c in enumerate(cands):
        if not c["consistent"]:
            continue
        sc = cands.scenario(i)
        times = [r["t"] for r in prob["readings"]]
        tr = ps.simulate({**sc, "duration": times[-1], "sample_rate": 2.0 / times[-1]})
        assert tr.success
        for r in prob["readings"]:
            k = int(np.argmin(abs(tr.t - r["t"])))
            err = tr.u[k] - r["u"]
            err = wrap(err) if sc["finger"]["type"] != "line" else err
            assert abs(err) < 1e-6, (i, c, err)
        # The reported pose is the contact's.
        assert region_distance(sc["object"], pose_of(c), true_pose(sc)) < 1e-9


# ---------------------------------------------------------------------------
# Generated shapes and pushes
# ---------------------------------------------------------------------------


def convex_polygon(angles, radii):
    pts = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
    # Convex hull (monotone chain), counter-clockwise.
    p = sorted(map(tuple, pts))
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])  # noqa: E731
    lower, upper = [], []
    for q in p:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 1e-12:
            lower.pop()
        lower.append(q)
    for q in reversed(p):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 1e-12:
            upper.pop()
        upper.append(q)
    return [list(v) for v in lower[:-1] + upper[:-1]]


def well_formed(vs, size):
    n = len(vs)
    if n < 3:
        return False
    v = np.asarray(vs)
    for i in range(n):
        e1, e2 = v[i] - v[i - 1], v[(i + 1) % n] - v[i]
        turn = math.atan2(e1[0] * e2[1] - e1[1] * e2[0], e1 @ e2)
        if np.linalg.norm(e1) < 0.2 * size or turn < math.radians(15):
            return False
    return True


def push(finger, obj, edge, frac_or_s, u0, mag, dev, dur, mu):
    sc = {
        "finger": finger,
        "object": obj,
        "support_friction": mu,
        "gravity": 9.81,
        "contact": {"u": u0, "s": 0.0},
        "finger_motion": [{"duration": dur, "acceleration": [0.0, 0.0]}],
        "duration": dur,
        "sample_rate": 100,
    }
    if obj["type"] == "polygon":
        _, c, _ = polygon_props(obj["vertices"])
        v = np.asarray(obj["vertices"], float) - c
        a, b = v[edge], v[(edge + 1) % len(v)]
        e = (b - a) / np.linalg.norm(b - a)
        lo, hi = a @ e, b @ e
        sc["contact"] = {"edge": edge, "s": float(lo + (hi - lo) * frac_or_s), "u": u0}
    else:
        sc["contact"]["s"] = frac_or_s
    _, _, n = finger_point(finger, u0)
    d = rot(dev) @ n * mag
    sc["finger_motion"][0]["acceleration"] = [float(d[0]), float(d[1])]
    return sc


# Most random pushes leave their edge (the assume below), so filtering is expected.
@settings(FAST, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(
    n=st.integers(3, 7),
    seed=st.integers(0, 2**32 - 1),
    frac=st.floats(0.25, 0.75),
    u0=st.floats(-math.pi, math.pi),
    dev=st.floats(-0.5, 0.5),
    mu=st.sampled_from([0.0, 0.3]),
    finger=st.sampled_from(["disk", "ellipse"]),
)
def test_round_trip_polygon(n, seed, frac, u0, dev, mu, finger):
    rng = np.random.default_rng(seed)
    size = rng.uniform(0.02, 0.035)
    vs = convex_polygon(np.sort(rng.uniform(0, 2 * math.pi, n)), size * rng.uniform(0.7, 1.0, n))
    assume(well_formed(vs, size))
    obj = {"type": "polygon", "vertices": vs, "mass": 0.1}
    fg = (
        {"type": "disk", "radius": 0.01}
        if finger == "disk"
        else {"type": "ellipse", "a": 0.012, "b": 0.007, "angle": 0.4}
    )
    sc = push(fg, obj, int(rng.integers(len(vs))), frac, u0, 0.3, dev, 0.6, mu)
    # Only pushes that stay on their edge can be located.
    tr = ps.simulate(dict(sc, stop_on=["vertex", "contact_break", "second_contact"]))
    assume(tr.status == 0)
    prob, _ = exact_problem(sc, 0.6)
    cands = ps.locate(prob)
    assert cands.success and not cands.ambiguous, cands.message
    assert region_distance(obj, pose_of(cands[0]), true_pose(sc)) < 1e-6
    # The simulator's own pose at t = 0 agrees.
    assert region_distance(obj, pose_of(cands[0]), (tr.x[0], tr.y[0], tr.theta[0])) < 1e-6
    check_consistent_candidates_reproduce_readings(cands, prob)


@FAST
@given(
    a=st.floats(0.015, 0.04),
    ratio=st.floats(0.35, 0.85),
    s0=st.floats(-math.pi, math.pi),
    u0=st.floats(-math.pi, math.pi),
    dev=st.floats(-0.5, 0.5),
    finger=st.sampled_from(["ellipse", "line"]),
)
def test_round_trip_ellipse(a, ratio, s0, u0, dev, finger):
    obj = {"type": "ellipse", "a": a, "b": a * ratio, "mass": 0.1}
    if finger == "line":
        fg = {"type": "line", "normal": [math.cos(u0), math.sin(u0)]}
        u0 = 0.004
    else:
        fg = {"type": "ellipse", "a": 0.01, "b": 0.006, "angle": 1.0}
    sc = push(fg, obj, 0, s0, u0, 0.3, dev, 0.7, 0.0)
    assume(ps.simulate(dict(sc, stop_on=["vertex", "contact_break", "second_contact"])).status == 0)
    # Near the ends of the major axis the push sits on an unstable point and
    # the finger contact barely depends on s0: leave those to Table 3.
    assume(min(abs(wrap(s0)), abs(wrap(s0 - math.pi))) > 0.3)
    prob, _ = exact_problem(sc, 0.7)
    cands = ps.locate(prob)
    assert cands.success and not cands.ambiguous, cands.message
    assert region_distance(obj, pose_of(cands[0]), true_pose(sc)) < 1e-6
    # s0 and s0 + pi: one pose, reported together.
    twins = [cands[0]["s"]] + [t["s"] for t in cands[0]["symmetric_to"]]
    assert len(twins) == 2 and abs(abs(wrap(twins[0] - twins[1])) - math.pi) < 1e-6
    check_consistent_candidates_reproduce_readings(cands, prob)


# ---------------------------------------------------------------------------
# Symmetry, ambiguity, infeasibility
# ---------------------------------------------------------------------------


def hexagon():
    r = [0.03, 0.034, 0.028, 0.036, 0.03, 0.026]
    return [[r[k] * math.cos(2 * math.pi * k / 6 + 0.2), r[k] * math.sin(2 * math.pi * k / 6 + 0.2)] for k in range(6)]


def hex_push():
    return scenario(
        object={"type": "polygon", "vertices": hexagon(), "mass": 0.1},
        contact={"edge": 2, "s": 0.003, "u": math.pi / 2},
    )


def test_square_edges_are_one_pose_not_an_ambiguity():
    sq = {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.04, 0.04], [0, 0.04]], "mass": 0.1}
    sc = scenario(
        object=sq,
        contact={"edge": 1, "s": 0.006, "u": 1.2},
        duration=0.6,
        finger_motion=[{"duration": 0.6, "acceleration": [0.05, 0.3]}],
    )
    prob, _ = exact_problem(sc, 0.6)
    cands = ps.locate(prob)
    assert cands.success and not cands.ambiguous
    best = cands[0]
    assert sorted([best["edge"]] + [t["edge"] for t in best["symmetric_to"]]) == [0, 1, 2, 3]
    for t in best["symmetric_to"]:
        assert region_distance(sq, pose_of(best), pose_of(t)) < 1e-8
        # As poses (x, y, theta) they differ by quarter turns.
        q = wrap(t["pose"]["theta"] - best["pose"]["theta"]) / (math.pi / 2)
        assert abs(q - round(q)) < 1e-6 and round(q) % 4 != 0
    assert region_distance(sq, pose_of(best), true_pose(sc)) < 1e-8


def test_different_poses_explaining_one_reading_are_an_ambiguity():
    prob, _ = exact_problem(hex_push(), 0.8)
    prob["readings"] = prob["readings"][:1]
    cands = ps.locate(prob)
    assert cands.success and cands.ambiguous
    ok = [c for c in cands if c["consistent"]]
    assert len(ok) >= 2
    obj = prob["object"]
    assert region_distance(obj, pose_of(ok[0]), pose_of(ok[1])) > 1e-3
    # The second reading settles it.
    full, _ = exact_problem(hex_push(), 0.8)
    settled = ps.locate(full)
    assert settled.success and not settled.ambiguous
    assert region_distance(obj, pose_of(settled[0]), true_pose(hex_push())) < 1e-8


def test_infeasible_guesses_are_not_errors():
    # A triangle with a short edge: every guess on edge 0 runs into a vertex.
    sc = {
        "finger": {"type": "ellipse", "a": 0.014237172742352599, "angle": 2.246078299951651, "b": 0.008776970248649443},
        "object": {
            "type": "polygon",
            "mass": 0.1,
            "vertices": [
                [-0.01935223987814433, 0.000887460984676703],
                [-0.013300589855868896, -0.005568954483645326],
                [0.0194936342120842, 0.003580464313603421],
            ],
        },
        "support_friction": 0.3,
        "contact": {"edge": 1, "s": 0.0008842071421050583, "u": 2.240790525228367},
        "finger_motion": [{"acceleration": [-0.0784354724993837, 0.19811021259192504], "duration": 0.6411295658961313}],
    }
    t2 = 0.6411295658961313
    prob, _ = exact_problem(sc, t2)
    cands = ps.locate(prob)
    assert sum(cands.stats["infeasible_starts"].values()) >= 3
    assert cands.success and not cands.ambiguous, cands.message
    assert region_distance(sc["object"], pose_of(cands[0]), true_pose(sc)) < 1e-7


def test_second_contact_and_overlapping_starts_are_infeasible():
    # A small disk in the notch of a U-shaped octagon: starts near the notch
    # walls overlap the finger, others touch it with a wall during the push.
    sc = json.loads(open(os.path.join(os.path.dirname(__file__), "..", "examples", "nonconvex_polygon.json")).read())
    sc.update(
        finger={"type": "disk", "radius": 0.005},
        contact={"edge": 4, "s": 0.008, "u": -math.pi / 2},
        finger_motion=[{"duration": 0.6, "acceleration": [0.1, -0.25]}],
        duration=0.6,
    )
    prob, _ = exact_problem(sc, 0.6)
    cands = ps.locate(prob)
    inf = cands.stats["infeasible_starts"]
    assert inf.get("second_contact", 0) >= 1 and inf.get("invalid", 0) >= 1, inf
    assert cands.success and not cands.ambiguous, cands.message
    assert cands[0]["edge"] == 4 and abs(cands[0]["s"] - 0.008) < 1e-8
    check_consistent_candidates_reproduce_readings(cands, prob)


def test_a_finger_pulling_away_gives_no_candidates(tmp_path):
    prob = scenario(
        object={"type": "polygon", "vertices": hexagon(), "mass": 0.1},
        contact={"u": math.pi / 2},
        finger_motion=[{"duration": 0.8, "acceleration": [0.0, -0.25]}],
        readings=[{"t": 0.4, "u": 1.6}],
    )
    cands = ps.locate(prob)
    assert not cands.success and len(cands) == 0
    # Every start breaks contact at once: first among the pushes that keep
    # their edge, then (followed through the break) with no contact at 0.4 s.
    assert cands.stats["infeasible_starts"] == {"contact_break": 18, "no_contact_at_a_reading": 18}
    assert cands.stats["through"]
    p = tmp_path / "p.json"
    p.write_text(json.dumps(prob))
    r = subprocess.run([sys.executable, "-m", "pushsense.cli", "locate", str(p)], capture_output=True, text=True)
    assert r.returncode == 1 and "no feasible initial contact" in r.stderr
    assert json.loads(r.stdout)["candidates"] == []


def test_noisy_readings_least_squares():
    sc = hex_push()
    times = np.linspace(0.8 / 6, 0.8, 6)
    sigma = 2e-4
    noise = sigma * np.random.default_rng(7).standard_normal(6)
    prob, _ = make_problem(sc, times, noise)
    cands = ps.locate(prob, noise=sigma)
    assert cands.success and not cands.ambiguous, cands.message
    assert cands.stats["refined"] >= 1
    assert 0.2 * sigma < cands[0]["residual"] < 2 * sigma
    assert region_distance(sc["object"], pose_of(cands[0]), true_pose(sc)) < 3e-4
    # Without saying how noisy the readings are, nothing explains them exactly.
    strict = ps.locate(prob)
    assert not strict.success and "noisier" in strict.message
    assert region_distance(sc["object"], pose_of(strict[0]), pose_of(cands[0])) < 1e-9


def test_a_sensor_stream_is_fitted_whole():
    """The fingertip sensor's 2000 Hz stream (`ps.sense`: calibrated strain
    gauges, about 0.3 degree of error) fed to locate with its stated noise:
    every valid reading enters the least squares, and the pose comes back
    within a millimetre and a degree (the issue's noisy criterion). The
    sensor is tared just before the push: untared, the default 1 K of zero
    drift since calibration (a systematic error of about 0.35 degree) makes
    another edge this push's best fit (see the README's noise section)."""
    sc = scenario(
        object={"type": "polygon", "vertices": hexagon(), "mass": 0.1},
        contact={"edge": 2, "s": 0.003, "u": 1.2},
        duration=0.8,
        finger_motion=[{"duration": 0.8, "acceleration": [0.15, 0.25]}],
    )
    r = ps.sense(sc, seed=2, tare=200)
    assert r.success and r.valid.all()
    keep = r.t > 0  # the reading at t = 0 is contact.u
    prob = copy.deepcopy(sc)
    prob["contact"] = {"u": sc["contact"]["u"]}
    prob["readings"] = {
        "t": r.t[keep].tolist(),
        "u": r.u[keep].tolist(),
        "valid": r.valid[keep].tolist(),
        "noise": math.radians(0.5),
    }
    cands = ps.locate(prob)
    assert cands.success and not cands.ambiguous, cands.message
    best = cands[0]
    assert best["edge"] == 2 and len(best["misfits"]) == keep.sum()
    x, y, th = pose_of(best)
    tx, ty, tth = true_pose(sc)
    assert math.hypot(x - tx, y - ty) < 1e-3
    assert abs(math.remainder(th - tth, 2 * math.pi)) < math.radians(1.0)
    assert cands.stats["refined"] >= 1
    # Invalid readings are dropped: flagging a third of them changes the fit
    # but not the answer.
    flags = np.ones(keep.sum(), bool)
    flags[::3] = False
    prob["readings"]["valid"] = flags.tolist()
    again = ps.locate(prob)
    assert again[0]["edge"] == 2 and len(again[0]["misfits"]) == flags.sum()


def test_parallel_equals_serial():
    prob, _ = exact_problem(hex_push(), 0.8)
    a = ps.locate(prob, parallel=True)
    b = ps.locate(prob, parallel=False)
    assert a.to_dict() == b.to_dict()
    assert len(a) > 1


def test_candidate_scenario_round_trips():
    prob, _ = exact_problem(hex_push(), 0.8)
    cands = ps.locate(prob)
    sc = cands.scenario(0)
    assert "readings" not in sc and sc["contact"]["edge"] == 2
    tr = ps.simulate(sc)
    assert tr.success
    k = int(np.argmin(abs(tr.t - 0.8)))
    assert abs(tr.u[k] - prob["readings"][1]["u"]) < 1e-8


# ---------------------------------------------------------------------------
# The table
# ---------------------------------------------------------------------------


def test_table_locates_like_shooting_and_refuses_another_push(tmp_path):
    prob, _ = exact_problem(hex_push(), 0.8)
    path = tmp_path / "hex.table.json"
    info = ps.build_locate_table(prob, path, resolution=40)
    assert info["points"] == 240 and path.is_file()
    by_table = ps.locate(prob, table=path)
    by_shooting = ps.locate(prob)
    assert by_table.method == "table" and by_shooting.method == "shooting"
    assert by_table[0]["edge"] == by_shooting[0]["edge"] == 2
    assert abs(by_table[0]["s"] - by_shooting[0]["s"]) < 1e-9
    assert by_table.stats["simulations"] < by_shooting.stats["simulations"]
    # Other readings of the same push use the table; another push does not.
    other = copy.deepcopy(prob)
    other["readings"][0]["u"] += 0.01
    ps.locate(other, table=path)
    other["contact"]["u"] += 0.01
    with pytest.raises(ValueError, match="observer.table"):
        ps.locate(other, table=path)
    with pytest.raises(ValueError, match="observer.table"):
        ps.locate(prob, table=tmp_path / "missing.json")
    (tmp_path / "junk.json").write_text("{}")
    with pytest.raises(ValueError, match="observer.table"):
        ps.locate(prob, table=tmp_path / "junk.json")


# ---------------------------------------------------------------------------
# Bad problems
# ---------------------------------------------------------------------------


def base_problem():
    prob, _ = exact_problem(hex_push(), 0.8)
    return prob


BAD = [
    (lambda d: d.pop("readings"), "readings"),
    (lambda d: d.update(readings=[]), "readings"),
    (lambda d: d.update(readings="soon"), "readings"),
    (lambda d: d["readings"][0].update(t=0.0), "readings[0].t"),
    (lambda d: d["readings"][0].update(t=-1.0), "readings[0].t"),
    (lambda d: d["readings"][1].update(t=0.3), "readings[1].t"),
    (lambda d: d["readings"][1].update(t=2.0), "readings[1].t"),
    (lambda d: d["readings"][0].pop("u"), "readings[0].u"),
    (lambda d: d["readings"][0].update(u=float("nan")), "readings[0].u"),
    (lambda d: d["readings"][0].update(v=1.0), "readings[0].v"),
    (lambda d: d.update(readings={"t": [0.4], "u": [1.0, 2.0]}), "readings.u"),
    (lambda d: d["contact"].update(s=0.003), "contact.s"),
    (lambda d: d["contact"].update(edge=9), "contact.edge"),
    (lambda d: d["contact"].pop("u"), "contact.u"),
    (lambda d: d.pop("contact"), "contact"),
    (lambda d: d.update(observer={"guesses": 0}), "observer.guesses"),
    (lambda d: d.update(observer={"guesses": 2.5}), "observer.guesses"),
    (lambda d: d.update(observer={"tolerance": 0}), "observer.tolerance"),
    (lambda d: d.update(observer={"noise": -1e-3}), "observer.noise"),
    (lambda d: d.update(observer={"pose_tolerance": -1}), "observer.pose_tolerance"),
    (lambda d: d.update(observer={"parallel": "yes"}), "observer.parallel"),
    (lambda d: d.update(observer={"max_iterations": 0}), "observer.max_iterations"),
    (lambda d: d.update(observer={"table": "/nonexistent/table.json"}), "observer.table"),
    (lambda d: d.update(observer={"colour": 1}), "observer.colour"),
    (lambda d: d.update(observer=3), "observer"),
    (lambda d: d["finger"].update(radius=-0.01), "finger.radius"),
    (lambda d: d["object"].update(vertices=[[0, 0], [0.01, 0]]), "object.vertices"),
    (lambda d: d.update(support_friction=-0.3), "support_friction"),
    (lambda d: d.update(finger_motion=[]), "finger_motion"),
    (lambda d: d.update(colour="red"), "colour"),
]


@pytest.mark.parametrize("mutate,field", BAD, ids=[f for _, f in BAD])
def test_bad_problem_gives_value_error_naming_the_field(mutate, field):
    d = base_problem()
    mutate(d)
    with pytest.raises(ValueError) as e:
        ps.locate(d)
    assert field in str(e.value)


def test_bad_keyword_arguments_and_inputs():
    d = base_problem()
    with pytest.raises(ValueError, match="observer.guesses"):
        ps.locate(d, guesses=-3)
    with pytest.raises(ValueError, match="observer.tolerance"):
        ps.locate(d, tolerance=float("inf"))
    with pytest.raises(ValueError, match="problem"):
        ps.locate(42)
    with pytest.raises(ValueError, match="problem: no such file"):
        ps.locate("/nonexistent/problem.json")
    with pytest.raises(ValueError, match="resolution"):
        ps.build_locate_table(d, "/tmp/x.json", resolution=2)


# ---------------------------------------------------------------------------
# The commands
# ---------------------------------------------------------------------------


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "pushsense.cli", *args], capture_output=True, text=True, timeout=120)


def test_locate_command(tmp_path):
    prob = base_problem()
    p = tmp_path / "problem.json"
    p.write_text(json.dumps(prob))
    out = tmp_path / "out.json"
    r = run_cli("locate", str(p), "-o", str(out))
    assert r.returncode == 0, r.stderr
    res = json.loads(out.read_text())
    best = res["candidates"][0]
    assert set(best) >= {"edge", "s", "residual", "pose", "symmetric_to"}
    assert best["edge"] == 2 and abs(best["s"] - 0.003) < 1e-8 and not res["ambiguous"]
    r = run_cli("locate", str(p))
    assert r.returncode == 0 and json.loads(r.stdout)["candidates"][0]["edge"] == 2
    table = tmp_path / "t.json"
    r = run_cli("locate", str(p), "--build-table", str(table), "--resolution", "30")
    assert r.returncode == 0 and table.is_file() and json.loads(r.stdout)["method"] == "table"
    bad = copy.deepcopy(prob)
    bad["readings"][0]["t"] = -1
    p.write_text(json.dumps(bad))
    r = run_cli("locate", str(p))
    assert r.returncode == 2 and "readings[0].t" in r.stderr and "Traceback" not in r.stderr


def test_reproduce_table3_small_and_deterministic(tmp_path):
    from pushsense.reproduce import format_table3, table3

    a = table3(tests=3, seed=5, rows=["ellipse-ellipse", "ellipse-polygon"], progress=False)
    b = table3(tests=3, seed=5, rows=["ellipse-ellipse", "ellipse-polygon"], progress=False, parallel=False)
    assert [r["successes"] for r in a["rows"]] == [r["successes"] for r in b["rows"]]
    assert [r["key"] for r in a["rows"]] == ["ellipse-ellipse", "ellipse-polygon"]
    assert a["rows"][0]["paper"] == {"tests": 1000, "successes": 978, "ratio": 0.978}
    assert "97.8%" in format_table3(a)
    out = tmp_path / "t3.json"
    r = run_cli("reproduce", "table3", "--tests", "2", "--rows", "line-ellipse", "--quiet", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "line" in r.stdout and json.loads(out.read_text())["rows"][0]["tests"] == 2
    r = run_cli("reproduce", "table3", "--tests", "0")
    assert r.returncode == 2 and "tests" in r.stderr
