"""The GHO observer (Section 4.1): an exact copy of the system at zero gain,
convergence from perturbed estimates, streaming equals batch, the unknown
edge search, no NaN at singular Jacobians, and bad input."""

import copy
import math
import pathlib

import numpy as np
import pushsense as ps
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_contract import run_cli

HEXAGON = [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03], [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]
EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples" / "observe"
TIGHT = {"method": "dopri5", "rtol": 1e-12, "atol": 1e-14}


def push(
    vertices=HEXAGON,
    edge=3,
    s=-0.004,
    u=1.5,
    omega=0.3,
    v_t=0.004,
    mu_c=0.0,
    a=0.025,
    duration=0.8,
    rate=100,
    integrator=None,
):
    sc = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": vertices, "mass": 0.2},
        "support_friction": 0.3,
        "contact_friction": mu_c,
        "gravity": 9.81,
        "contact": {"edge": edge, "s": s, "u": u},
        "object_velocity": {"omega": omega, "v_t": v_t},
        "finger_velocity": [0.0, 0.05],
        "finger_motion": [{"duration": duration, "acceleration": [0.0, a]}],
        "duration": duration,
        "sample_rate": rate,
    }
    if integrator:
        sc["integrator"] = integrator
    return sc


def problem_of(sc, tr, edge=None, **extra):
    p = {
        k: v for k, v in sc.items() if k not in ("contact", "object_velocity", "sample_rate", "duration", "integrator")
    }
    p["readings"] = {"t": tr.t.tolist(), "u": tr.u.tolist()}
    if edge is not None:
        p["contact"] = {"edge": edge}
    p.update(extra)
    return p


def v_t_of(tr):
    return -np.sin(tr.u) * tr.vx + np.cos(tr.u) * tr.vy


def rolling_v_t(sc):
    """No slip at the start: v_T = v_FT + omega h (41)."""
    props = ps.object_properties(sc["object"])
    v = np.asarray(props["outline"], float)
    e = sc["contact"]["edge"]
    a, b = v[e], v[(e + 1) % len(v)]
    t = (b - a) / np.linalg.norm(b - a)
    h = abs(a[0] * t[1] - a[1] * t[0])
    u = sc["contact"]["u"]
    return math.cos(u) * 0.05 + sc["object_velocity"]["omega"] * h


@pytest.mark.parametrize("model", ["frictionless", "rolling"])
def test_zero_gain_copy_reproduces_the_simulator(model):
    """With zero gain and the true initial state the observer is the system
    itself: this catches sign errors in (32) and (43)."""
    sc = push(mu_c=0.0 if model == "frictionless" else 5.0, rate=500, integrator=TIGHT)
    if model == "rolling":
        sc["object_velocity"]["v_t"] = rolling_v_t(sc)
    tr = ps.simulate(sc)
    assert tr.status == 0 and set(tr.mode) == {"frictionless" if model == "frictionless" else "rolling"}
    est = {"s": float(tr.s[0]), "omega": float(tr.omega[0]), "v_t": float(v_t_of(tr)[0])}
    r = ps.observe(problem_of(sc, tr, edge=3, initial_estimate=est), zeta=0.0, h_max=5e-4)
    assert r.model == model
    np.testing.assert_allclose(r.u, tr.u, atol=1e-9)
    np.testing.assert_allclose(r.s, tr.s, atol=1e-10)
    np.testing.assert_allclose(r.omega, tr.omega, atol=1e-8)
    np.testing.assert_allclose(r.v_t, v_t_of(tr), atol=1e-10)


def star(radii, phase):
    n = len(radii)
    return [
        [r * math.cos(2 * math.pi * k / n + phase), r * math.sin(2 * math.pi * k / n + phase)]
        for k, r in enumerate(radii)
    ]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(5, 8),
    spread=st.floats(0.0, 0.004),
    phase=st.floats(0, 6.28),
    frac=st.floats(0.35, 0.65),
    ds=st.floats(-0.004, 0.004),
    dw=st.floats(-0.3, 0.3),
    model=st.sampled_from(["frictionless", "rolling"]),
)
def test_converges_from_a_perturbed_estimate(n, spread, phase, frac, ds, dw, model):
    radii = [0.03 + spread * math.sin(3.1 * k + 1) for k in range(n)]
    verts = star(radii, phase)
    props = ps.object_properties({"type": "polygon", "vertices": verts})
    v = np.asarray(props["outline"], float)
    # The edge whose outward normal points down (-y): the finger below pushes up.
    normals = [np.array([v[(i + 1) % n][1] - v[i][1], v[i][0] - v[(i + 1) % n][0]]) for i in range(n)]
    edge = int(np.argmin([nn[1] / np.linalg.norm(nn) for nn in normals]))
    a, b = v[edge], v[(edge + 1) % n]
    t = (b - a) / np.linalg.norm(b - a)
    lo, hi = a @ t, b @ t
    s0 = lo + frac * (hi - lo)
    sc = push(
        vertices=verts,
        edge=edge,
        s=float(s0),
        u=math.pi / 2,
        omega=0.2,
        v_t=0.0,
        mu_c=0.0 if model == "frictionless" else 5.0,
        duration=1.0,
    )
    if model == "rolling":
        sc["object_velocity"]["v_t"] = rolling_v_t(sc)
    tr = ps.simulate(sc)
    if tr.status != 0:
        return  # the push itself ended (a vertex): nothing to observe
    est = {"s": float(np.clip(s0 + ds, lo, hi)), "omega": 0.2 + dw, "v_t": float(v_t_of(tr)[0]) + 0.001}
    r = ps.observe(problem_of(sc, tr, edge=edge, initial_estimate=est))
    assert abs(r.s[-1] - tr.s[-1]) < 2e-4, (r.s[-1], tr.s[-1])
    assert abs(r.omega[-1] - tr.omega[-1]) < 5e-3
    assert r.converged


def test_streaming_equals_batch():
    sc = push()
    tr = ps.simulate(sc)
    p = problem_of(sc, tr, edge=3, initial_estimate={"s": 0.0, "omega": 0.0, "v_t": 0.0})
    batch = ps.observe(p, restarts=1)  # a stream is one observer
    obs = ps.GHOObserver(p)
    rows = [obs.estimate] + [obs.update(t, u) for t, u in zip(tr.t[1:], tr.u[1:])]
    for k in ("t", "u", "s", "omega", "v_t"):
        np.testing.assert_array_equal(np.array([getattr(e, k) for e in rows]), getattr(batch, k))
    # And the array form of the stream.
    obs2 = ps.GHOObserver(p)
    many = obs2.update_many(tr.t[1:], tr.u[1:])
    np.testing.assert_array_equal(many["s"], batch.s[1:])
    assert obs2.state["n_updates"] == len(tr.t) - 1


def test_unknown_edge_is_found_and_every_hypothesis_reported():
    p = ps.observe(EXAMPLES / "hexagon_unknown_edge.json")
    truth = ps.Trajectory.load(EXAMPLES / "hexagon_unknown_edge_truth.json")
    assert p.final["edge"] == 3 and p.converged
    assert abs(p.final["s"] - truth.s[-1]) < 1e-4
    fates = {h["edge"]: h["fate"] for h in p.hypotheses}
    assert sorted(fates) == list(range(6)) and fates[3] == "tracked"
    best = max(p.hypotheses, key=lambda h: h["tracked_for"])
    assert best["edge"] == 3
    # Serial and parallel searches agree exactly.
    q = ps.observe(EXAMPLES / "hexagon_unknown_edge.json", parallel=False)
    np.testing.assert_array_equal(p.s, q.s)
    assert p.hypotheses == q.hypotheses


def test_sensor_stream_with_stated_noise():
    """The fingertip sensor's stream at 2000 Hz (default sensor: about 0.2
    degree of noise plus a calibration bias) feeds the observer directly:
    readings flagged invalid are dropped, the stated noise widens the
    tracking tolerance and lowers the default gain."""
    sc = push(rate=2000, duration=1.2)
    r = ps.sense(sc, seed=3)
    tr = r.trajectory
    noise = math.radians(0.5)
    p = problem_of(sc, tr, edge=3, initial_estimate={"s": 0.0, "omega": 0.0, "v_t": 0.0})
    p["readings"] = {"t": r.t.tolist(), "u": r.u.tolist(), "valid": r.valid.tolist(), "noise": noise}
    o = ps.observe(p)
    assert o.converged
    assert abs(o.s[-1] - tr.s[-1]) < 2e-4 and abs(o.omega[-1] - tr.omega[-1]) < 0.02
    assert abs(o.u[-1] - tr.u[-1]) < math.radians(1.0)
    # Invalid readings are dropped, whatever they hold.
    bad = r.valid.copy()
    bad[100:400] = False
    u = r.u.copy()
    u[100:400] = 3.0
    q = copy.deepcopy(p)
    q["readings"].update(u=u.tolist(), valid=bad.tolist())
    kept = copy.deepcopy(p)
    kept["readings"] = {
        "t": np.delete(r.t, range(100, 400)).tolist(),
        "u": np.delete(r.u, range(100, 400)).tolist(),
        "noise": noise,
    }
    np.testing.assert_array_equal(ps.observe(q).s, ps.observe(kept).s)
    # The stated noise sets the defaults; explicit options win.
    assert o.options["zeta"] == 3.0 and o.options["track_tol"] == pytest.approx(4 * noise)
    short = {**p, "readings": {"t": r.t[:20].tolist(), "u": r.u[:20].tolist(), "noise": noise}}
    o = ps.observe({**short, "observer": {"zeta": 10.0, "track_tol": 1e-3}}).options
    assert o["zeta"] == 10.0 and o["track_tol"] == 1e-3


def test_singular_jacobian_gives_no_nan():
    """At s = 0, omega = 0 with the finger along the normal, d chi loses rank
    (d L_f omega has no s, omega components there): the correction falls back
    to a truncated pseudo-inverse, and nothing is NaN."""
    sc = push(s=0.0005, omega=0.0, v_t=0.0, u=math.pi / 2, a=0.0)
    tr = ps.simulate(sc)
    r = ps.observe(problem_of(sc, tr, edge=3, initial_estimate={"s": 0.0, "omega": 0.0, "v_t": 0.0}))
    for k in ("u", "s", "omega", "v_t"):
        assert np.all(np.isfinite(getattr(r, k)))


def test_command_writes_estimates_and_plot(tmp_path):
    out, png = tmp_path / "o.json", tmp_path / "o.png"
    res = run_cli(
        "observe",
        str(EXAMPLES / "hexagon_rolling_known_edge.json"),
        "-o",
        str(out),
        "--plot",
        str(png),
        "--truth",
        str(EXAMPLES / "hexagon_rolling_known_edge_truth.json"),
    )
    assert res.returncode == 0, res.stderr
    import json

    d = json.loads(out.read_text())
    final = {"feature", "edge", "vertex", "s", "omega", "v_t", "x", "y", "theta", "vx", "vy", "converged"}
    assert set(d["final"]) == final and d["model"] == "rolling"
    assert set(d["feature"]) == {"edge"} and set(d["vertex"]) == {-1} and d["initial_edge"] == 3
    assert {"t", "edge", "s", "omega", "v_t"} <= set(d)
    assert png.stat().st_size > 10000


BAD = [
    (lambda p: p.pop("readings"), "readings"),
    (lambda p: p["readings"].update(t=[0.0, 0.0]), "readings"),
    (lambda p: p["readings"].update(u=[1.0]), "readings"),
    (lambda p: p["readings"]["u"].__setitem__(1, float("nan")), "readings"),
    (lambda p: p.update(finger={"type": "ellipse", "a": 0.02, "b": -0.01}), "finger.b"),
    (lambda p: p.update(object={"type": "ellipse", "a": 0.03, "b": 0.02}, contact={"edge": 1}), "contact.edge"),
    (lambda p: p.update(contact={"edge": 9}), "contact.edge"),
    (lambda p: p.update(contact={"edge": 1, "s": 0.0}), "contact"),
    (lambda p: p.update(observer={"model": "sliding"}), "observer.model"),
    (lambda p: p.update(observer={"gain": 3}), "observer"),
    (lambda p: p.update(observer={"zeta": -1}), "observer.zeta"),
    (lambda p: p.update(observer={"duty_cycle": {"period": 0.1, "off": 0.2}}), "observer.duty_cycle"),
    (lambda p: p.update(initial_estimate={"s": "x"}), "initial_estimate.s"),
    (lambda p: p.update(support_friction=-1), "support_friction"),
    (lambda p: p["readings"].update(noise=-0.1), "readings.noise"),
    (lambda p: p["readings"].update(valid=[True]), "readings.valid"),
    (lambda p: p["readings"].update(bias=0.1), "readings"),
]


@pytest.mark.parametrize("change, field", BAD, ids=[f for _, f in BAD])
def test_bad_problems_name_the_field(change, field):
    p = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": HEXAGON},
        "finger_velocity": [0, 0.05],
        "finger_motion": [{"duration": 1.0, "acceleration": [0, 0]}],
        "readings": {"t": [0.0, 0.01, 0.02], "u": [1.5, 1.5, 1.5]},
        "contact": {"edge": 3},
    }
    change(p)
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        ps.observe(p)


def small_problem():
    return {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": HEXAGON},
        "finger_velocity": [0, 0.05],
        "finger_motion": [{"duration": 1.0, "acceleration": [0, 0]}],
        "readings": {"t": [0.0, 0.01, 0.02], "u": [1.5, 1.5, 1.5]},
        "contact": {"edge": 3},
    }


FIELDS = [
    (lambda p: p["readings"].update(t=[0.0, 0.01, 0.01]), {}, "readings.t[2]"),
    (lambda p: p["readings"].update(valid=[True, 2, False]), {}, "readings.valid"),
    (lambda p: p["readings"].update(noise=float("nan")), {}, "readings.noise"),
    (lambda p: p.update(readings=[{"t": 0.0, "u": 1.5}, {"t": 0.1}]), {}, "readings[1].u"),
    (lambda p: p.update(observer={"zeta": -1}), {}, "observer.zeta"),
    (lambda p: p.update(observer={"restarts": 0}), {}, "observer.restarts"),
    (lambda p: p.update(observer={"gain": 3}), {}, "observer.gain"),
    (lambda p: None, {"gain": 3}, "gain"),
    (lambda p: None, {"h_max": "small"}, "observer.h_max"),
    (lambda p: p.update(observer=3), {"zeta": 1.0}, "observer"),
    (lambda p: p.update(contact={"edge": 6}), {}, "contact.edge"),
    (lambda p: p.update(initial_estimate={"omega": None, "v_t": "x"}), {}, "initial_estimate.v_t"),
]


@pytest.mark.parametrize("change, options, field", FIELDS, ids=[f for _, _, f in FIELDS])
def test_field_errors_name_the_field(change, options, field):
    p = small_problem()
    change(p)
    with pytest.raises(ps.FieldError) as e:
        ps.observe(p, **options)
    assert e.value.field == field and str(e.value).startswith(field + ":")


def test_streaming_observer_errors_name_the_field():
    p = small_problem()
    for kwargs, field in [
        ({"edge": 7}, "contact.edge"),
        ({"edge": True}, "contact.edge"),
        ({"t0": 0.0}, "u0"),
        ({"zeta": -1.0}, "observer.zeta"),
        ({"gain": 1.0}, "gain"),
    ]:
        with pytest.raises(ps.FieldError) as e:
            ps.GHOObserver(p, **kwargs)
        assert e.value.field == field, kwargs
    del p["contact"]
    with pytest.raises(ps.FieldError) as e:
        ps.GHOObserver(p)
    assert e.value.field == "contact.edge"
    # The first reading may come as t0, u0 instead of readings.
    del p["readings"]
    obs = ps.GHOObserver(p, edge=3, t0=2.0, u0=1.5)
    assert obs.estimate.t == 2.0 and obs.edge == 3 and obs.model == "frictionless"
    assert obs.update(2.01, 1.5).t == 2.01


def test_core_defaults_are_what_observe_uses():
    from pushsense import _core
    from pushsense.observe import OPTION_KEYS
    from pushsense.reproduce_gho import PAPER_DUTY

    d = _core.OBSERVE_DEFAULTS
    r = ps.observe(small_problem())
    assert r.options == {
        "model": "frictionless",
        "zeta": d["zeta"],
        "duty_cycle": None,
        "h_max": d["h_max"],
        "convergence_period": d["convergence_period"],
        "track_tol": d["track_tol"],
        "window": d["window"],
        "parallel": d["parallel"],
        "restarts": d["restarts"],
        "guard": d["guard"],
        "measurement": "contact",
    }
    assert d["measurement"] is None  # the stream's own
    assert (d["zeta"], d["h_max"], d["restarts"], d["guard"], d["parallel"]) == (10.0, 2e-3, None, True, True)
    assert (d["bank_spacing"], d["bank_min"], d["bank_max"], d["bank_prune"], d["bank_keep"]) == (2.5e-3, 4, 64, 4.0, 3)
    assert set(OPTION_KEYS) == set(r.options)
    # Noisy readings: the noisy gain and the widened tolerance.
    p = small_problem()
    p["readings"]["noise"] = 0.01
    o = ps.observe(p).options
    assert o["zeta"] == d["noisy_zeta"] == 3.0
    assert o["track_tol"] == max(d["track_tol"], d["noise_track_factor"] * 0.01)
    # The paper's duty cycle, here and in the reproduction.
    assert ps.observe(small_problem(), duty_cycle=True).options["duty_cycle"] == tuple(d["paper_duty"]) == PAPER_DUTY
    # Keywords win over the problem's observer options.
    p = small_problem()
    p["observer"] = {"zeta": 5.0, "restarts": 2}
    o = ps.observe(p, zeta=7.0).options
    assert (o["zeta"], o["restarts"]) == (7.0, 2)
    # A result's status and message.
    assert r.status in (0, 1) and r.success == (r.status == 0) and r.message
    assert {"status", "success", "message"} <= set(r.to_dict())
    loc = _core.LOCATE_DEFAULTS
    assert (loc["tolerance"], loc["pose_tolerance"], loc["max_iterations"]) == (1e-8, 1e-5, 30)
    assert (loc["guesses_per_edge"], loc["guesses_on_ellipse"]) == (3, 10)
