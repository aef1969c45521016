"""The GHO observer beyond the disk on a polygon (the moving-horizon
estimator through the simulator) for curved fingers and ellipse objects: an
ellipse finger followed from a box's corner onto its edge, every finger on
an ellipse, lost and regained contact, a known edge, bad input names the
field, same inputs, same numbers."""

import json

import numpy as np
import pushsense as ps
import pytest
from pushsense.cli import main
from test_observe_flat import truth_and_problem as readings_problem

BOX = [[-0.03, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]]
UP = np.pi / 2
ELLIPSE_FINGER = {"type": "ellipse", "a": 0.02, "b": 0.008, "angle": 0.0}
ON_BOX = {
    "finger": ELLIPSE_FINGER,
    "object": {"type": "polygon", "vertices": BOX, "mass": 0.2},
    "support_friction": 0.3,
    "finger_velocity": [0.0, 0.0],
    "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.3]}],
}
ON_ELLIPSE = {
    "finger": {"type": "disk", "radius": 0.01},
    "object": {"type": "ellipse", "a": 0.04, "b": 0.025, "mass": 0.1},
    "support_friction": 0.2,
    "finger_velocity": [0.0, 0.0],
    "finger_motion": [
        {"duration": 0.5, "acceleration": [0.1, 0.4]},
        {"duration": 0.6, "acceleration": [-0.2, 0.3]},
    ],
}
FINGERS = {
    "disk": ({"type": "disk", "radius": 0.01}, UP),
    "ellipse": ({"type": "ellipse", "a": 0.015, "b": 0.006, "angle": 0.4}, UP),
    "line": ({"type": "line", "normal": [0.0, 1.0]}, 0.003),
}


def truth_and_problem(push, start, rate=1000.0, **extra):
    """The flat pusher tests' truth and problem, at 1000 Hz, the push run to its end."""
    tr, p = readings_problem(push, start, rate=rate, **extra)
    assert tr.status == 0, tr.message
    return tr, p


def late_errors(est, tr):
    """The worst position and orientation errors over the last 0.2 s; a
    pose turned by pi (the box's and the ellipse's twin, the same region of
    the plane) counts as the same pose."""
    i = np.searchsorted(tr.t, est.t - 1e-9)
    dp = np.hypot(est.x - tr.x[i], est.y - tr.y[i])
    d = np.abs((est.theta - tr.theta[i] + np.pi) % (2 * np.pi) - np.pi)
    end = est.t >= est.t[-1] - 0.2
    return dp[end].max(), np.minimum(d, np.pi - d)[end].max()


@pytest.mark.parametrize("mu_c", [0.0, 0.2])
def test_an_ellipse_finger_is_followed_from_a_box_corner_onto_its_edge(mu_c):
    push = {**ON_BOX, "contact_friction": mu_c}
    tr, p = truth_and_problem(push, {"vertex": 0, "u": UP, "theta": 0.35})
    assert tr.events[0]["kind"] == "edge"
    est = ps.observe(p)
    assert late_errors(est, tr) < (1e-3, np.radians(1.0)), late_errors(est, tr)
    # A corner first (s NaN), then a point of an edge (s real).
    assert est.feature[0] == "vertex" and np.isnan(est.s[0])
    on_edge = est.feature == "edge"
    assert on_edge.any() and np.isfinite(est.s[on_edge]).all() and (est.edge[on_edge] >= 0).all()
    # u is an angle: the disk GHO's default tolerance.
    assert est.options["track_tol"] == pytest.approx(2e-3)
    assert est.final["converged"]


def test_a_known_edge_starts_at_a_point_of_it():
    tr, p = truth_and_problem(ON_BOX, {"edge": 0, "s": 0.01, "u": UP}, contact={"edge": 0})
    est = ps.observe(p)
    assert est.feature[0] == "edge" and est.edge[0] == 0
    assert late_errors(est, tr) < (1e-3, np.radians(1.0))
    assert abs(est.s[-1] - tr.s[-1]) < 1e-3


@pytest.mark.parametrize("finger", list(FINGERS))
def test_every_finger_on_an_ellipse_ends_within_a_millimetre_and_a_degree(finger):
    f, u = FINGERS[finger]
    tr, p = truth_and_problem({**ON_ELLIPSE, "finger": f, "contact_friction": 0.2}, {"s": -2.0, "u": u})
    est = ps.observe(p)
    assert late_errors(est, tr) < (1e-3, np.radians(1.0)), late_errors(est, tr)
    # The ellipse's boundary throughout: feature "edge", edge -1 (as in a
    # simulated trajectory), s its parametric angle.
    assert set(est.feature) == {"edge"} and set(est.edge) == {-1} and np.isfinite(est.s).all()
    assert est.initial_edge == 0 and est.final["converged"]


def test_lost_and_regained_contact_on_an_ellipse_is_followed_through_the_gap():
    motion = [
        {"duration": 0.4, "acceleration": [0.0, 0.5]},
        {"duration": 0.1, "acceleration": [0.0, -1.5]},
        {"duration": 0.6, "acceleration": [0.0, 1.0]},
    ]
    push = {**ON_ELLIPSE, "support_friction": 0.1, "finger_motion": motion}
    tr, p = truth_and_problem(push, {"s": -1.8, "u": UP})
    kinds = [e["kind"] for e in tr.events]
    assert "contact_break" in kinds and "contact" in kinds
    t_back = next(e["t"] for e in tr.events if e["kind"] == "contact")
    est = ps.observe(p)
    # One estimate per valid reading: none inside the gap.
    assert len(est.t) == np.isfinite(tr.u).sum()
    assert late_errors(est, tr) < (1e-3, np.radians(1.0))
    k = np.searchsorted(est.t, t_back)
    i = np.searchsorted(tr.t, est.t[k] - 1e-9)
    assert np.hypot(est.x[k] - tr.x[i], est.y[k] - tr.y[i]) < 1e-3


def test_noisy_readings_on_an_ellipse_widen_the_tolerance():
    sigma = np.radians(0.5)
    tr, p = truth_and_problem(ON_ELLIPSE, {"s": -2.0, "u": UP}, rate=500.0, sigma=sigma, seed=1)
    est = ps.observe(p)
    assert est.options["track_tol"] == pytest.approx(4 * sigma)
    assert np.isfinite(est.x).all() and np.isfinite(est.s).all()


def test_same_inputs_same_numbers_serial_or_parallel():
    _, p = truth_and_problem({**ON_ELLIPSE, "finger": FINGERS["ellipse"][0]}, {"s": -2.0, "u": UP}, rate=200.0)
    a, b = ps.observe(p), ps.observe({**p, "observer": {"parallel": False}})
    for name in ("t", "u", "s", "x", "y", "theta", "vx", "vy", "omega", "v_t", "edge", "vertex"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert list(a.feature) == list(b.feature)


def test_the_cli_follows_a_disk_on_an_ellipse(tmp_path, capsys):
    _, p = truth_and_problem(ON_ELLIPSE, {"s": -2.0, "u": UP}, rate=200.0)
    f = tmp_path / "p.json"
    f.write_text(json.dumps(p))
    out = tmp_path / "o.json"
    assert main(["observe", str(f), "-o", str(out)]) == 0
    text = capsys.readouterr()
    assert "final the ellipse's boundary" in text.out + text.err
    assert json.loads(out.read_text())["final"]["converged"]


BAD = [
    (lambda p: p.update(contact={"edge": 1}), "contact.edge"),
    (lambda p: p.update(observer={"measurement": "force_direction"}), "observer.measurement"),
    (lambda p: p.update(initial_estimate={"s": "x"}), "initial_estimate.s"),
    (lambda p: p.update(finger={"type": "ellipse", "a": 0.01, "b": 0.0}), "finger.b"),
    (lambda p: p.update(observer={"track_tol": 0}), "observer.track_tol"),
]


@pytest.mark.parametrize("change, field", BAD, ids=[f for _, f in BAD])
def test_bad_problems_name_the_field(change, field):
    _, p = truth_and_problem(ON_ELLIPSE, {"s": -2.0, "u": UP}, rate=100.0)
    change(p)
    with pytest.raises(ps.FieldError, match=field.replace(".", r"\.")):
        ps.observe(p)


def test_the_stream_is_refused_for_these_pairs_pointing_at_observe():
    _, p = truth_and_problem(ON_ELLIPSE, {"s": -2.0, "u": UP}, rate=100.0)
    with pytest.raises(ps.FieldError, match="object.type.*observe"):
        ps.GHOObserver(p, edge=0)
    _, q = truth_and_problem(ON_BOX, {"vertex": 0, "u": UP, "theta": 0.35}, rate=100.0)
    with pytest.raises(ps.FieldError, match="finger.type.*observe"):
        ps.GHOObserver(q, edge=0)
