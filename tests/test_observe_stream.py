"""The streaming GHO observer (`GHOObserver`) through corners: it hands
over to the simulator's prediction at the edge's end, fits it once the
readings after have come, and takes up the next edge; `follow=False` keeps
one edge. The feature in contact is reported at every reading."""

import numpy as np
import pushsense as ps
import pytest

# Two pushes of benchmarks/study_gho_corners.py (seed 0, tests 2 and 9): a
# frictionless 5-gon turning on edge 2 reaches corner 2 at 1.36 s, lands on
# edge 1 at 1.51 s and reaches corner 1 at 1.84 s, where the contact breaks;
# a rolling one reaches corner 2 at 1.74 s, turns back onto edge 1 and
# leaves it at corner 1 at 2.11 s.
FRICTIONLESS = {
    "finger": {"type": "disk", "radius": 0.01},
    "object": {
        "type": "polygon",
        "mass": 0.1,
        "vertices": [
            [0.02413756289371631, 0.0016284777297991685],
            [-0.019232686156244044, 0.017151042574034072],
            [-0.02449703248175103, 0.00178595680659828],
            [-0.0218750027050431, -0.013822744654674252],
            [0.02040282352366139, -0.013487153188563786],
        ],
    },
    "support_friction": 0.24205591858328848,
    "contact_friction": 0.0,
    "contact": {"edge": 2, "s": -2.453177158799109e-05, "u": 1.3661639822195775},
    "object_velocity": {"omega": -0.9023823119394918, "v_t": 0.003627557275131179},
    "finger_velocity": [0.0, 0.05],
    "finger_motion": [{"duration": 2.3, "acceleration": [0.0, 0.0]}],
    "duration": 2.2,
    "sample_rate": 200,
}
ROLLING = {
    "finger": {"type": "disk", "radius": 0.01},
    "object": {
        "type": "polygon",
        "mass": 0.1,
        "vertices": [
            [0.029483879273426314, 0.043934230161655895],
            [-0.028161447102217383, 0.04474335175021913],
            [-0.0410867459813835, 0.022592366625385208],
            [-0.04875198888656791, 0.003576173396873294],
            [0.0356454936710956, -0.03429822233596834],
        ],
    },
    "support_friction": 0.11369436903439646,
    "contact_friction": 1.0,
    "contact": {"edge": 1, "s": -0.0009950647907029462, "u": 1.3415645155268667},
    "finger_velocity": [0.0, 0.05],
    "finger_motion": [{"duration": 2.3, "acceleration": [0.0, 0.025]}],
    "duration": 2.2,
    "sample_rate": 200,
}
TWO_CORNERS = FRICTIONLESS


def stream(sc, rate, **kw):
    """The truth of `sc` at `rate` and the stream's estimates of its valid
    readings (the observer from its default start, mid-edge)."""
    tr = ps.simulate(dict(sc, sample_rate=rate))
    ok = np.isfinite(tr.u)
    t, u = tr.t[ok], tr.u[ok]
    p = {k: v for k, v in sc.items() if k not in ("contact", "object_velocity", "duration", "sample_rate")}
    p["contact"] = {"edge": sc["contact"]["edge"]}
    g = ps.GHOObserver(p, t0=float(t[0]), u0=float(u[0]), **kw)
    out = g.update_many(t[1:], u[1:])
    i = np.searchsorted(tr.t, out["t"] - 1e-9)
    dp = np.hypot(out["x"] - tr.x[i], out["y"] - tr.y[i])
    dth = np.abs((out["theta"] - tr.theta[i] + np.pi) % (2 * np.pi) - np.pi)
    return tr, g, out, dp, dth, i


@pytest.mark.parametrize("rate", [200, 2000])
@pytest.mark.parametrize("sc", [FRICTIONLESS, ROLLING], ids=["frictionless", "rolling"])
def test_a_stream_across_two_corners_ends_on_the_pose(sc, rate):
    tr, g, out, dp, dth, _ = stream(sc, rate)
    end = out["t"] >= out["t"][-1] - 0.2
    assert dp[end].max() < 1e-3 and np.degrees(dth[end].max()) < 1.0, (dp[end].max(), dth[end].max())
    assert g.state["hand_overs"] >= 1
    # the features it went through: edge, corner 2, edge 1
    runs = [f for k, f in enumerate(out["feature"]) if k == 0 or f != out["feature"][k - 1]]
    assert runs[:3] == ["edge", "vertex", "edge"], runs
    assert set(out["edge"][out["feature"] == "edge"]) <= {1, 2}
    assert set(out["vertex"][out["feature"] == "vertex"]) <= {1, 2}
    assert np.all((out["vertex"] >= 0) == (out["feature"] == "vertex"))
    # s only on an edge
    assert np.all(np.isnan(out["s"][out["feature"] == "vertex"]))


def test_one_edge_does_not_follow_the_corner():
    _, g, out, dp, _, _ = stream(TWO_CORNERS, 200, follow=False)
    assert set(out["feature"]) == {"edge"} and g.state["hand_overs"] == 0
    assert dp[out["t"] >= out["t"][-1] - 0.2].max() > 1e-2  # centimetres off after the corner


def test_on_one_edge_follow_changes_nothing():
    sc = dict(TWO_CORNERS, duration=1.25)  # before the first corner (1.36 s)
    _, _, a, _, _, _ = stream(sc, 200)
    _, _, b, _, _, _ = stream(sc, 200, follow=False)
    for key in ("t", "u", "s", "omega", "v_t", "x", "y", "theta"):
        np.testing.assert_array_equal(a[key], b[key])


def test_the_stream_is_deterministic_and_reading_by_reading_the_same():
    tr, _, a, _, _, _ = stream(TWO_CORNERS, 200)
    p = {k: v for k, v in TWO_CORNERS.items() if k not in ("contact", "object_velocity", "duration", "sample_rate")}
    p["contact"] = {"edge": 2}
    ok = np.isfinite(tr.u)
    t, u = tr.t[ok], tr.u[ok]
    g = ps.GHOObserver(p, t0=float(t[0]), u0=float(u[0]))
    one = [g.update(x, y) for x, y in zip(t[1:], u[1:])]
    np.testing.assert_array_equal([e.x for e in one], a["x"])
    np.testing.assert_array_equal([e.theta for e in one], a["theta"])
    assert g.state["feature"] == a["feature"][-1]


def test_bad_follow_names_the_field():
    p = {k: v for k, v in TWO_CORNERS.items() if k not in ("contact", "object_velocity", "duration", "sample_rate")}
    with pytest.raises(ps.FieldError, match="follow"):
        ps.GHOObserver(p, edge=2, t0=0.0, u0=1.4, follow="yes")
    g = ps.GHOObserver(p, edge=2, t0=0.0, u0=1.4)
    g.update(0.01, 1.4)
    with pytest.raises(ValueError, match="readings.t"):
        g.update(0.005, 1.4)
