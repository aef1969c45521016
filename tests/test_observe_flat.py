"""The GHO observer on a flat pusher (a line finger on a polygon): the
moving-horizon estimator through the simulator. A box on a tilted corner
that turns and lands flush ends within 1 mm and 1 degree; a push whose
contact is lost and regained is followed through the gap; noisy readings;
bad input names the field; same inputs, same numbers."""

import json

import numpy as np
import pushsense as ps
import pytest
from pushsense.cli import main

BOX = [[-0.03, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]]
PUSH = {
    "finger": {"type": "line", "normal": [0.0, 1.0]},
    "object": {"type": "polygon", "vertices": BOX, "mass": 0.2},
    "support_friction": 0.3,
    "contact_friction": 0.2,
    "finger_velocity": [0.0, 0.0],
    "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.3]}],
}
# Braking at 0.4 s the finger loses the box, which slides on alone; the
# finger catches it again at 0.58 s.
GAP = {
    **PUSH,
    "support_friction": 0.1,
    "finger_motion": [
        {"duration": 0.4, "acceleration": [0.0, 0.5]},
        {"duration": 0.1, "acceleration": [0.0, -1.5]},
        {"duration": 0.6, "acceleration": [0.0, 1.0]},
    ],
}


def truth_and_problem(push, start, rate=2000.0, sigma=0.0, seed=0, **extra):
    sc = {**push, "contact": start, "duration": 1.0, "sample_rate": rate}
    tr = ps.simulate(sc)
    valid = np.isfinite(tr.u)
    u = np.where(valid, tr.u, 0.0)
    if sigma > 0:
        u = u + np.random.default_rng(seed).normal(0.0, sigma, len(u))
    readings = {"t": tr.t.tolist(), "u": u.tolist(), "valid": valid.tolist()}
    if sigma > 0:
        readings["noise"] = sigma
    return tr, {**push, "readings": readings, **extra}


def pose_errors(est, tr):
    """Position and orientation errors at every estimate; the box's twin
    (turned by pi, the same region of the plane) counts as the same pose."""
    i = np.searchsorted(tr.t, est.t - 1e-9)
    dp = np.hypot(est.x - tr.x[i], est.y - tr.y[i])
    d = np.abs((est.theta - tr.theta[i] + np.pi) % (2 * np.pi) - np.pi)
    return dp, np.minimum(d, np.pi - d)


def late(est, dp, dth):
    end = est.t >= est.t[-1] - 0.2
    return dp[end].max(), dth[end].max()


@pytest.mark.parametrize("mu_c", [0.0, 0.2])
def test_a_flat_pusher_on_a_box_from_a_tilted_corner_lands_flush_within_a_millimetre_and_a_degree(mu_c):
    push = {**PUSH, "contact_friction": mu_c}
    tr, p = truth_and_problem(push, {"vertex": 0, "u": 0.0, "theta": 0.35})
    assert [e["kind"] for e in tr.events][0] == "flush"
    est = ps.observe(p)
    dp, dth = pose_errors(est, tr)
    assert late(est, dp, dth) < (1e-3, np.radians(1.0)), late(est, dp, dth)
    # Within 0.1 mm on the corner already (the first fit stops at an RMS
    # misfit of 0.2 um), and after the landing; on a corner first, flush
    # at the end, never on an edge point.
    assert dp.max() < 1e-4 and dth.max() < 1e-3, (dp.max(), dth.max())
    assert est.feature[0] == "vertex" and est.vertex[0] in (0, 2) and est.edge[0] == -1
    f = est.final
    assert f["feature"] == "flush" and f["edge"] in (0, 2) and f["vertex"] == -1 and np.isnan(f["s"])
    assert np.isnan(est.s).all() and f["converged"]
    # The message speaks of the line's length, not an angle.
    assert est.message.startswith("converged: ") and " m of the readings" in est.message, est.message
    # The landing is where the truth's is (within one reading).
    k = np.argmax(est.feature == "flush")
    assert abs(est.t[k] - tr.events[0]["t"]) <= 1e-3


def test_a_flush_start_with_its_edge_known_stays_flush():
    tr, p = truth_and_problem(PUSH, {"edge": 0, "u": 0.005}, contact={"edge": 0})
    est = ps.observe(p)
    dp, dth = pose_errors(est, tr)
    assert dp.max() < 1e-5 and dth.max() < 1e-6
    assert set(est.feature) == {"flush"} and set(est.edge) == {0}
    # Flush, the reading is the centre of pressure: with contact friction
    # rolling along, it is the centroid's place on the line.
    assert np.allclose(est.u, -est.x, atol=1e-7)


def test_a_push_with_lost_and_regained_contact_holds_the_pose_through_the_gap():
    tr, p = truth_and_problem(GAP, {"vertex": 0, "u": 0.0, "theta": 0.3})
    kinds = [e["kind"] for e in tr.events]
    assert "contact_break" in kinds and "contact" in kinds
    t_break = next(e["t"] for e in tr.events if e["kind"] == "contact_break")
    t_back = next(e["t"] for e in tr.events if e["kind"] == "contact")
    assert t_back - t_break > 0.15
    est = ps.observe(p)
    # One estimate per valid reading: none inside the gap.
    assert len(est.t) == np.isfinite(tr.u).sum()
    dp, dth = pose_errors(est, tr)
    assert late(est, dp, dth) < (1e-3, np.radians(1.0))
    # Across the gap the prediction (the box sliding free) holds: the pose
    # where the finger catches the box again is the truth's.
    after = est.t >= t_back
    assert dp[after][:20].max() < 1e-4 and dth[after][:20].max() < 1e-3, (dp[after][:20].max(), dth[after][:20].max())
    assert est.final["converged"]


def test_noisy_readings_a_half_degree_equivalent():
    sigma = np.radians(0.5) * 0.01
    tr, p = truth_and_problem(PUSH, {"vertex": 0, "u": 0.0, "theta": 0.35}, sigma=sigma, seed=3)
    est = ps.observe(p)
    assert est.options["track_tol"] == pytest.approx(4 * sigma)
    dp, dth = pose_errors(est, tr)
    assert late(est, dp, dth) < (1e-3, np.radians(1.0)), late(est, dp, dth)


def test_same_inputs_same_numbers_serial_or_parallel():
    _, p = truth_and_problem(PUSH, {"vertex": 0, "u": 0.0, "theta": 0.35}, rate=500.0)
    a, b = ps.observe(p), ps.observe(p)
    c = ps.observe({**p, "observer": {"parallel": False}})
    for name in ("t", "u", "x", "y", "theta", "vx", "vy", "omega", "v_t", "edge", "vertex"):
        for o in (b, c):
            assert np.array_equal(getattr(a, name), getattr(o, name), equal_nan=True), name
    assert list(a.feature) == list(c.feature)


def test_the_cli_follows_a_flat_pusher(tmp_path, capsys):
    _, p = truth_and_problem(PUSH, {"vertex": 0, "u": 0.0, "theta": 0.35}, rate=500.0)
    f = tmp_path / "p.json"
    f.write_text(json.dumps(p))
    out = tmp_path / "o.json"
    assert main(["observe", str(f), "-o", str(out), "--plot", str(tmp_path / "o.png")]) == 0
    text = capsys.readouterr()
    assert "final flush on edge" in text.out + text.err
    d = json.loads(out.read_text())
    assert d["feature"][0] == "vertex" and d["feature"][-1] == "flush" and d["final"]["converged"]


BAD = [
    (lambda p: p.update(contact={"edge": 4}), "contact.edge"),
    (lambda p: p.update(contact={"vertex": 0}), "contact.vertex"),
    (lambda p: p.update(initial_estimate={"s": 0.0}), "initial_estimate.s"),
    (lambda p: p.update(observer={"measurement": "force_direction"}), "observer.measurement"),
    (lambda p: p["readings"].update(measurement="force_direction"), "readings.measurement"),
    (lambda p: p.update(observer={"track_tol": -1}), "observer.track_tol"),
    (lambda p: p.update(object={"type": "ellipse", "a": 0.03, "b": 0.02}, contact={"edge": 1}), "contact.edge"),
]


@pytest.mark.parametrize("change, field", BAD, ids=[f for _, f in BAD])
def test_bad_problems_name_the_field(change, field):
    _, p = truth_and_problem(PUSH, {"vertex": 0, "u": 0.0, "theta": 0.35}, rate=100.0)
    change(p)
    with pytest.raises(ps.FieldError, match=field.replace(".", r"\.")):
        ps.observe(p)


def test_the_stream_stays_refused():
    _, p = truth_and_problem(PUSH, {"vertex": 0, "u": 0.0, "theta": 0.35}, rate=100.0)
    # The streaming observer follows one edge of a disk finger.
    with pytest.raises(ps.FieldError, match="finger.type.*observe"):
        ps.GHOObserver(p, edge=0)


def test_initial_estimate_gives_the_seeds_velocities():
    # The box moving at the start: its velocities given, the seeds start
    # from them (the default seeds push it along from rest).
    sc = {**PUSH, "object_velocity": {"omega": -0.5, "v_t": 0.01}}
    tr, p = truth_and_problem(sc, {"vertex": 0, "u": 0.0, "theta": 0.35}, rate=1000.0)
    p.pop("object_velocity")
    est = ps.observe({**p, "initial_estimate": {"omega": -0.5, "v_t": 0.01}})
    dp, dth = pose_errors(est, tr)
    assert dp.max() < 1e-4 and dth.max() < 1e-3, (dp.max(), dth.max())
