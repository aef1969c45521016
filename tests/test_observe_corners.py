"""The GHO observer through corners and lost contact: the estimate hands
over to the simulator's model at a corner and when the readings stop, and
a new bank takes over on the next edge; a push across two different
corners ends within 1 mm and 1 degree; the streaming observer refuses a
line finger (flush) with a clear message (the batch observer follows it:
test_observe_flat.py); `reproduce table1 --all-pushes` counts pushes that
reach a corner."""

import numpy as np
import pushsense as ps
import pytest
from pushsense.cli import main

HEXAGON = [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03], [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]


def readings_problem(sc, tr, edge):
    """The observe problem of a simulated push: the true contact as a
    sensor's stream, the readings without contact flagged invalid."""
    p = {k: v for k, v in sc.items() if k not in ("contact", "object_velocity", "sample_rate", "duration")}
    valid = np.isfinite(tr.u)
    p["readings"] = {"t": tr.t.tolist(), "u": np.where(valid, tr.u, 0.0).tolist(), "valid": valid.tolist()}
    p["contact"] = {"edge": edge}
    return p


def pose_errors(est, tr):
    """Position (m) and orientation (rad) errors at each estimate."""
    i = np.searchsorted(tr.t, est.t - 1e-9)  # (times equal up to rounding)
    assert np.allclose(tr.t[i], est.t)
    dp = np.hypot(est.x - tr.x[i], est.y - tr.y[i])
    dth = np.abs((est.theta - tr.theta[i] + np.pi) % (2 * np.pi) - np.pi)
    return dp, dth


def runs(est):
    """The features in contact, in order, each once per stretch."""
    out = []
    for f, e, v in zip(est.feature, est.edge, est.vertex):
        if not out or out[-1] != (f, int(e), int(v)):
            out.append((f, int(e), int(v)))
    return out


def test_a_push_over_corners_is_followed_to_the_end():
    # Rolling on edge 5, the contact reaches corner 0, hands over to edge 0,
    # slides back and reaches corner 0 again: two corner hand-overs.
    sc = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": HEXAGON, "mass": 0.1},
        "support_friction": 0.3,
        "contact_friction": 0.5,
        "contact": {"edge": 5, "s": 0.0076, "u": 1.176},
        "finger_velocity": [0.0, 0.0],
        "finger_motion": [{"duration": 3.0, "acceleration": [0.0, 0.1]}],
        "duration": 1.67,
        "sample_rate": 200,
    }
    tr = ps.simulate(sc)
    kinds = [e["kind"] for e in tr.events if e["kind"] not in ("mode_change", "end")]
    assert kinds == ["vertex", "edge", "vertex"], kinds
    est = ps.observe(readings_problem(sc, tr, 5))
    assert runs(est) == [("edge", 5, -1), ("vertex", -1, 0), ("edge", 0, -1), ("vertex", -1, 0)]
    dp, dth = pose_errors(est, tr)
    # Converged on edge 5 within 0.5 s; held through both corners and the
    # edge between them (the rolling model's bank, the simulator's corner).
    late = est.t >= 0.5
    assert dp[late].max() < 2e-4 and dth[late].max() < np.radians(0.2), (dp[late].max(), dth[late].max())
    assert est.final["feature"] == "vertex" and est.final["vertex"] == 0


# A frictionless 5-gon: corner 0 at 1.48 s, edge 0, corner 1 at 1.95 s
# (where the contact breaks).
PENTAGON = [
    [0.04975998163848536, 0.009524943076682262],
    [0.03493703361833395, 0.036840569999637925],
    [-0.016250037396633776, 0.04953752454420384],
    [-0.05094422839185474, 0.008030500539281053],
    [0.03756346187301228, -0.04304807758242594],
]


def test_a_push_across_two_different_corners_ends_within_a_millimetre():
    sc = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": PENTAGON, "mass": 0.1},
        "support_friction": 0.2402653262839452,
        "contact": {"edge": 4, "s": 0.009931316388723202, "u": 1.6290586523764223},
        "object_velocity": {"omega": -0.8819713792651518, "v_t": 0.0020781182076181166},
        "finger_velocity": [0.0, 0.05],
        "finger_motion": [{"duration": 2.3, "acceleration": [0.0, 0.025]}],
        "duration": 2.2,
        "sample_rate": 200,
    }
    tr = ps.simulate(sc)
    corners = [e["to"]["vertex"] for e in tr.events if e["kind"] == "vertex"]
    assert corners == [0, 1], tr.events
    est = ps.observe(readings_problem(sc, tr, 4))
    assert runs(est)[-3:] == [("edge", 4, -1), ("vertex", -1, 0), ("edge", 0, -1)]
    dp, dth = pose_errors(est, tr)
    # Through corner 0 (the hand-over fitted to the corner's readings, the
    # prediction followed onto edge 0) the pose stays within 0.1 mm; the
    # last 0.2 s of readings, up to corner 1, within 1 mm and 1 degree.
    through = (est.t >= tr.events[0]["t"] - 0.05) & (est.t <= tr.events[1]["t"] + 0.05)
    assert dp[through].max() < 1e-4 and dth[through].max() < np.radians(0.05), (dp[through].max(), dth[through].max())
    end = est.t >= est.t[-1] - 0.2
    assert dp[end].max() < 1e-3 and dth[end].max() < np.radians(1.0), (dp[end].max(), dth[end].max())


def test_lost_and_regained_contact_is_crossed_open_loop():
    # The finger brakes: the object slides on free (no readings), the finger
    # catches it again on the same edge and pushes on.
    sc = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": HEXAGON, "mass": 0.2},
        "support_friction": 0.3,
        "contact": {"edge": 3, "s": -0.004, "u": 1.5},
        "object_velocity": {"omega": 0.3, "v_t": 0.004},
        "finger_velocity": [0.0, 0.1],
        "finger_motion": [
            {"duration": 0.8, "acceleration": [0.0, 0.0]},
            {"duration": 0.04, "acceleration": [0.0, -4.0]},
            {"duration": 1.0, "acceleration": [0.0, 1.0]},
        ],
        "duration": 1.15,
        "sample_rate": 500,
    }
    tr = ps.simulate(sc)
    kinds = [e["kind"] for e in tr.events]
    assert kinds[:2] == ["contact_break", "contact"], kinds
    gap = (tr.events[0]["t"], tr.events[1]["t"])
    assert gap[1] - gap[0] > 0.1 and np.isnan(tr.u).sum() > 50
    est = ps.observe(readings_problem(sc, tr, 3))
    assert not np.any((est.t > gap[0] + 1e-9) & (est.t < gap[1] - 1e-9))  # no readings, no estimates
    dp, dth = pose_errors(est, tr)
    after = est.t > gap[1]
    # The free slide predicted from the converged estimate: the pose where
    # the finger catches the object is the truth's to micrometres.
    assert dp[after].max() < 1e-5 and dth[after].max() < 1e-4, (dp[after].max(), dth[after].max())
    assert set(est.edge[after]) == {3} and est.converged


def test_a_flat_pusher_on_a_box_is_refused_by_the_stream_with_a_clear_message():
    # A line finger on a box touches a corner or lies flush: the streaming
    # observer follows one edge of the paper's disk-polygon system only;
    # `observe` follows it with its own estimator.
    box = [[-0.02, -0.015], [0.02, -0.015], [0.02, 0.015], [-0.02, 0.015]]
    p = {
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "vertices": box},
        "support_friction": 0.3,
        "finger_velocity": [0.0, 0.05],
        "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.0]}],
        "readings": {"t": [0.0, 0.01, 0.02], "u": [0.0, 0.0, 0.0]},
        "contact": {"edge": 0},
    }
    with pytest.raises(ps.FieldError, match="finger.type") as e:
        ps.GHOObserver(p, edge=0)
    assert "disk" in str(e.value)
    assert ps.observe(p).final["feature"] == "flush"


def test_all_pushes_rows_count_the_pushes_that_reach_a_corner(tmp_path, capsys):
    out = tmp_path / "t1.json"
    assert main(["reproduce", "table1", "--tests", "4", "--all-pushes", "--quiet", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "all pushes" in text and "reach a corner" in text
    import json

    res = json.loads(out.read_text())
    assert len(res["rows"]) == 4 and len(res["all_pushes"]) == 4
    for row in res["all_pushes"]:
        o = row["ours"]
        assert o["tests"] == 4 and 0 <= o["corner_successes"] <= o["corner_tests"] <= 4
        assert all(t["redraws"] == 0 for t in row["tests"] if row["model"] == "frictionless")
