"""The initial-pose observer through hand-overs: a push across two corners,
a flat pusher on a box that lands flush, a push that loses contact and
regains it; readings without contact (`u: null`, `valid: false`) as
evidence; bad readings; parallel against serial; the commands. Poses are
checked with geometry written here, independently of the library."""

import copy
import json
import math
import subprocess
import sys

import numpy as np
import pushsense as ps
import pytest
from geom import finger_point, object_point, polygon_props, rot

R = [0.03, 0.034, 0.028, 0.036, 0.03, 0.026]
HEXAGON = [[R[k] * math.cos(2 * math.pi * k / 6 + 0.2), R[k] * math.sin(2 * math.pi * k / 6 + 0.2)] for k in range(6)]
BOX = [[-0.03, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]]


def edge_pose(sc):
    """World pose of the centroid frame for an edge contact, the finger at
    the origin: tangents antiparallel, contact points equal."""
    c = sc["contact"]
    pf, tf, _ = finger_point(sc["finger"], c["u"])
    pb, tb = object_point(sc["object"], c["edge"], c["s"])
    th = math.atan2(-tf[1], -tf[0]) - math.atan2(tb[1], tb[0])
    pos = pf - rot(th) @ pb
    return pos[0], pos[1], math.remainder(th, 2 * math.pi)


def corner_pose(sc):
    """A line finger (through the origin, normal n) touching corner k at u
    (along the tangent (-n_y, n_x)), the object turned by theta."""
    c, n = sc["contact"], np.asarray(sc["finger"]["normal"], float)
    n = n / np.linalg.norm(n)
    p = c["u"] * np.array([-n[1], n[0]])
    _, centroid, _ = polygon_props(sc["object"]["vertices"])
    v = np.asarray(sc["object"]["vertices"][c["vertex"]], float) - centroid
    pos = p - rot(c["theta"]) @ v
    return pos[0], pos[1], c["theta"]


def region_distance(obj, a, b):
    """Largest vertex displacement under the best cyclic relabelling: 0 iff
    the polygon occupies the same region."""
    (xa, ya, ta), (xb, yb, tb) = a, b
    _, c, _ = polygon_props(obj["vertices"])
    v = np.asarray(obj["vertices"], float) - c
    wa = v @ rot(ta).T + [xa, ya]
    wb = v @ rot(tb).T + [xb, yb]
    return min(np.max(np.linalg.norm(wa - np.roll(wb, -k, axis=0), axis=1)) for k in range(len(v)))


def pose_of(c):
    p = c["pose"]
    return p["x"], p["y"], p["theta"]


def problem(sc, times, stream=False):
    """The push's readings at `times` (1 kHz simulation, exact), a reading
    without contact as `u: None` (rows) or `valid: False` (a stream)."""
    tr = ps.simulate({**sc, "sample_rate": 1000})
    assert tr.success, tr.message
    k = [round(t * 1000) for t in times]
    u = [float(tr.u[i]) for i in k]
    touching = [tr.feature[i] != "none" for i in k]
    p = copy.deepcopy(sc)
    p["contact"] = {"u": sc["contact"]["u"]}
    if stream:
        p["readings"] = {"t": list(times), "u": [x if ok else 0.0 for x, ok in zip(u, touching)], "valid": touching}
    else:
        p["readings"] = [{"t": t, "u": x if ok else None} for t, x, ok in zip(times, u, touching)]
    return p, tr


def two_corners():
    a = 0.3
    return {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": HEXAGON, "mass": 0.1},
        "support_friction": 0.0,
        "contact": {"edge": 1, "s": 0.006, "u": math.pi / 2 - 0.5},
        "finger_motion": [{"duration": 1.5, "acceleration": [a * math.sin(0.4), a * math.cos(0.4)]}],
        "duration": 1.5,
    }


def lost_and_regained():
    return {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": HEXAGON, "mass": 0.1},
        "support_friction": 0.0,
        "contact": {"edge": 2, "s": 0.005, "u": math.pi / 2 - 0.3},
        "finger_motion": [{"duration": 1.2, "acceleration": [0.0, 0.25]}],
        "duration": 1.2,
    }


def flat_pusher():
    return {
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "vertices": BOX, "mass": 0.1},
        "support_friction": 0.3,
        "contact": {"vertex": 0, "u": 0.004, "theta": 0.3},
        "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.4]}],
        "duration": 0.8,
    }


def kinds(tr):
    return [e["kind"] for e in tr.events]


def reproduces(cands, prob, tol=1e-7):
    """The best candidate's push, simulated by the library from its own
    scenario, touches at every reading with that u and at no gap."""
    tr = ps.simulate({**cands.scenario(0), "sample_rate": 1000})
    rows = prob["readings"]
    for r in rows:
        i = round(r["t"] * 1000)
        if r["u"] is None:
            assert tr.feature[i] == "none"
        else:
            assert abs(math.remainder(tr.u[i] - r["u"], 2 * math.pi)) < tol


def test_a_push_across_two_corners():
    sc = two_corners()
    prob, tr = problem(sc, [0.75, 1.2, 1.4, 1.5])
    assert kinds(tr).count("vertex") == 2 and "edge" in kinds(tr) and "contact_break" not in kinds(tr)
    cands = ps.locate(prob)
    assert cands.success and not cands.ambiguous and cands.stats["through"], cands.message
    best = cands[0]
    assert best["feature"] == "edge" and best["edge"] == 1 and abs(best["s"] - 0.006) < 1e-8
    assert region_distance(sc["object"], pose_of(best), edge_pose(sc)) < 1e-8
    reproduces(cands, prob)
    # Only the pushes that keep their first edge: nothing explains the
    # readings past the corner.
    only = ps.locate(prob, follow="edge")
    assert not only.success and not only.stats["through"]


def test_readings_before_the_first_corner_give_the_same_candidates():
    prob, _ = problem(two_corners(), [0.5, 1.0])
    auto, edge = ps.locate(prob), ps.locate(prob, follow="edge")
    assert auto.to_json() == edge.to_json() and auto.success and not auto.stats["through"]


def test_a_flat_pusher_on_a_box_that_lands_flush():
    sc = flat_pusher()
    prob, tr = problem(sc, [0.2, 0.4, 0.6, 0.8])
    assert "flush" in kinds(tr) and tr.feature[0] == "vertex" and tr.feature[-1] == "flush"
    cands = ps.locate(prob)
    assert cands.success and not cands.ambiguous, cands.message
    best = cands[0]
    # Corner 0 at 0.3 rad (or corner 2 of the box turned by pi: the same region).
    assert best["feature"] == "vertex" and best["vertex"] in (0, 2) and best["edge"] == -1 and math.isnan(best["s"])
    assert region_distance(sc["object"], pose_of(best), corner_pose(sc)) < 1e-8
    reproduces(cands, prob)
    assert any(c["feature"] == "flush" and not c["consistent"] for c in cands)


def test_a_push_that_loses_and_regains_contact():
    sc = lost_and_regained()
    prob, tr = problem(sc, [0.4, 0.8, 1.0, 1.15])
    assert {"contact_break", "contact"} <= set(kinds(tr))
    assert [r["u"] is None for r in prob["readings"]] == [False, True, False, True]
    cands = ps.locate(prob)
    assert cands.success and not cands.ambiguous and cands.stats["through"], cands.message
    assert cands[0]["edge"] == 2
    assert region_distance(sc["object"], pose_of(cands[0]), edge_pose(sc)) < 1e-8
    reproduces(cands, prob)
    # The same as a stream flagging the gaps invalid.
    stream, _ = problem(sc, [0.4, 0.8, 1.0, 1.15], stream=True)
    again = ps.locate(stream)
    assert again.success and again[0]["edge"] == 2 and abs(again[0]["s"] - cands[0]["s"]) < 1e-12


def test_gaps_are_evidence():
    sc = lost_and_regained()
    one, _ = problem(sc, [0.4])
    gaps, _ = problem(sc, [0.4, 0.8, 1.15])
    a, b = ps.locate(one), ps.locate(gaps, gap_force=0.0)
    n = lambda c: sum(x["consistent"] for x in c)  # noqa: E731
    assert a.ambiguous and n(b) < n(a), (n(a), n(b))
    assert any(x["consistent"] and region_distance(sc["object"], pose_of(x), edge_pose(sc)) < 1e-7 for x in b)
    # A dense stream, its gaps flagged invalid: every consistent pose
    # agrees with them, and the answer is the truth.
    times = [k / 100 for k in range(1, 116)]
    stream, tr = problem(sc, times, stream=True)
    assert not all(stream["readings"]["valid"])
    c = ps.locate(stream, gap_force=0.0)
    assert c.success and not c.ambiguous and not c.stats["dropouts"], c.message
    assert region_distance(sc["object"], pose_of(c[0]), edge_pose(sc)) < 1e-7


def test_parallel_equals_serial():
    for sc, times in [(two_corners(), [0.75, 1.2, 1.4, 1.5]), (flat_pusher(), [0.2, 0.4, 0.6, 0.8])]:
        prob, _ = problem(sc, times)
        assert ps.locate(prob, parallel=True).to_json() == ps.locate(prob, parallel=False).to_json()


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda p: p["readings"][1].update(u="none"), "readings[1].u"),
        (lambda p: p["readings"][1].update(t=0.3), "readings[1].t"),
        (lambda p: p["readings"][1].update(t=5.0), "readings[1].t"),
        (lambda p: p["readings"][1].update(t=-1.0), "readings[1].t"),
        (lambda p: p["readings"][0].update(u=None), "readings"),
        (lambda p: p["readings"][1].update(valid=False), "readings[1].valid"),
        (lambda p: p.update(observer={"follow": "corners"}), "observer.follow"),
        (lambda p: p.update(observer={"gap_force": -0.1}), "observer.gap_force"),
        (lambda p: p.update(readings={"t": [0.4, 0.8], "u": [1.0, 2.0], "valid": [True, "no"]}), "readings.valid"),
        (lambda p: p.update(readings={"t": [0.4, 9.0], "u": [1.0, 2.0], "valid": [True, False]}), "readings.t[1]"),
    ],
)
def test_bad_readings_name_the_field(edit, field):
    prob, _ = problem(lost_and_regained(), [0.4, 0.8])
    edit(prob)
    with pytest.raises(ps.FieldError) as e:
        ps.locate(prob)
    assert str(e.value).startswith(field + ":"), str(e.value)


def test_a_line_finger_on_a_polygon_searches_every_corner(tmp_path):
    prob, _ = problem(flat_pusher(), [0.2, 0.4])
    prob["contact"]["edge"] = 1
    with pytest.raises(ps.FieldError, match=r"^contact\.edge:"):
        ps.locate(prob)


def test_the_commands(tmp_path):
    prob, _ = problem(two_corners(), [0.75, 1.2, 1.4, 1.5])
    p = tmp_path / "p.json"
    p.write_text(json.dumps(prob))
    cli = [sys.executable, "-m", "pushsense.cli"]
    r = subprocess.run([*cli, "locate", str(p)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["stats"]["through"]
    r = subprocess.run([*cli, "locate", str(p), "--follow", "edge"], capture_output=True, text=True)
    assert r.returncode == 1
    prob["observer"] = {"follow": "sometimes"}
    p.write_text(json.dumps(prob))
    r = subprocess.run([*cli, "locate", str(p)], capture_output=True, text=True)
    assert r.returncode == 2 and "observer.follow" in r.stderr
    out = tmp_path / "t3.json"
    r = subprocess.run(
        [*cli, "reproduce", "table3", "--tests", "3", "--rows", "ellipse-polygon", "--all-pushes", "-q"]
        + ["-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert "All pushes" in r.stdout and "crossing a corner" in r.stdout
    res = json.loads(out.read_text())
    (row,) = res["all_pushes_rows"]
    assert row["tests"] == 3 and row["corners"]["tests"] <= 3 and res["all_pushes"]["rate"] == 100
    assert res["rows"][0]["tests"] == 3
