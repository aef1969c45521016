"""Finger-contact friction (rolling / sliding, the seed paper's Section 5).

Part 1 checks the independent reference (tests/reference/contact_friction.py)
against laws and formulations it does not use; part 2 compares
`pushsense.simulate` with it.

Reference: Newton-Euler on the object with the finger force F = N n + T t at
the contact, N from the support-function gap constraint and, while rolling,
T from a no-slip constraint on the object's material point at the contact
(both at the acceleration level with Baumgarte terms); while sliding
T = sigma mu_c N.  DOP853 at rtol 1e-12, mode changes located by solve_ivp
terminal events (its own accuracy here, by rtol / Baumgarte / quadrature
variations: <= 2e-11 in u, s, theta and in the mode-change times).

Conventions (what pushsense's arrays must mean):
* n: unit contact normal from the finger into the object; t = (-n_y, n_x),
  the finger's counter-clockwise tangent, the direction in which the finger
  contact u increases (disk / ellipse: polar angle about the finger centre;
  line: distance along (-n_y, n_x)).
* normal_force = N >= 0, tangential_force = T, the component along t of the
  finger's force on the object (newtons).
* slip w_t = t . (velocity of the object's material point at the contact -
  v_F); sliding has T = -sign(w_t) mu_c N.
* mode rule: at zero slip (start, or slip reaching 0) rolling if N_r > 0 and
  |T_r| <= mu_c N_r, else sliding with T = sign(T_r) mu_c N; rolling ->
  sliding when |T| reaches mu_c N; at a finger-acceleration switch a rolling
  force that jumps out of the cone starts sliding at the switch time.
* at a sample that coincides with a finger switch (and so possibly with a
  mode change, as in disk_polygon-switch_slide at 0.4 s) the reference
  reports the mode and forces after it; either one-sided value is accepted:
  such samples are left out of the per-sample mode and force comparisons.

Run: `python -m pytest tests/test_contact_friction.py -q` (part 1 alone:
`-k reference`; about 20 s on 2 cores).
"""

from __future__ import annotations

import copy
import functools
import math
import os
import sys

import numpy as np
import pytest
from scipy.integrate import quad

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from reference.contact_friction import (  # noqa: E402
    ContactFrictionModel,
    PainleveError,
    mode_sequence,
    reference_simulate_cf,
)
from reference.friction import friction_integrals_shape  # noqa: E402
from reference.scenarios import (  # noqa: E402
    CF_NAMES,
    cf_scenario,
    contact_report,
)
from reference.scenarios import scenario as trajectory_scenario
from reference.shapes import make_shape  # noqa: E402
from reference.simulator import _rot, reference_simulate, sample_times  # noqa: E402

ANGLE_TOL = 1e-7  # u, theta (rad)
LENGTH_TOL = 1e-7  # polygon s (m)
EVENT_TOL = 1e-6  # mode-change times (s)
FORCE_TOL = 1e-6  # N and T, relative to max N

# the reference's mode sequence and mode-change times for each case (rtol 1e-12)
EXPECTED = {
    "disk_polygon-rolling": (["rolling"], []),
    "disk_polygon-sliding": (["sliding"], []),
    "disk_polygon-roll_slide_roll": (["rolling", "sliding", "rolling"], [0.316397367215, 0.433759328901]),
    "disk_polygon-switch_slide": (["rolling", "sliding"], [0.4]),
    "disk_polygon-slide_roll_slide": (["sliding", "rolling", "sliding"], [0.484144380958, 0.625474782829]),
    "disk_polygon-moving_rolling": (["rolling"], []),
    "ellipse_polygon-rolling": (["rolling"], []),
    "ellipse_polygon-sliding": (["sliding"], []),
    "ellipse_polygon-roll_slide_roll": (["rolling", "sliding", "rolling"], [0.389016776090, 0.616244595370]),
}
WITH_CHANGES = [n for n in CF_NAMES if EXPECTED[n][1]]


@functools.cache
def _reference(name, **kw):
    return reference_simulate_cf(cf_scenario(name), **kw)


def ref_mu(name):
    return cf_scenario(name)["contact_friction"]


def _switch_times(sc):
    return np.cumsum([seg["duration"] for seg in sc["finger_motion"]])


def _near(t, times, tol=EVENT_TOL):
    t = np.asarray(t)
    out = np.zeros(t.shape, bool)
    for ts in times:
        out |= np.abs(t - ts) <= tol
    return out


# ===========================================================================
# Part 1: self-checks of the reference (no pushsense)
# ===========================================================================


@pytest.mark.parametrize("name", CF_NAMES)
def test_reference_cf_scenario_is_valid(name):
    """Mode pattern as designed; the contact stays on its edge, away from a
    second contact, with a normal force well above zero; mode changes other
    than at a finger switch lie away from the samples."""
    sc = cf_scenario(name)
    ref = _reference(name)
    seq, times = EXPECTED[name]
    assert ref["status"] == 0 and len(ref["t"]) == 81
    assert mode_sequence(ref["mode"]) == seq
    assert len(ref["mode_change_times"]) == len(times)
    assert np.allclose(ref["mode_change_times"], times, rtol=0, atol=1e-9), ref["mode_change_times"]
    rep = contact_report(sc, ref)
    assert rep["min_normal_force"] > 0.2
    assert rep["edge_margin"] > 0.005 and rep["second_contact_margin"] > 0.005
    assert np.max(np.abs(ref["gap"])) < 1e-12
    assert ref["min_D"] > 0.9  # far from the Painleve case
    samples = sample_times(sc)
    for c in ref["mode_changes"]:
        if c["why"] != "finger_switch":
            assert np.min(np.abs(samples - c["t"])) > 5e-4


@pytest.mark.parametrize("name", CF_NAMES)
def test_reference_rolling_and_sliding_laws(name):
    """Rolling: no slip and |T| <= mu_c N.  Sliding: |T| = mu_c N, T against
    the slip."""
    sc = cf_scenario(name)
    ref = _reference(name)
    mu_c = sc["contact_friction"]
    N, T, w = ref["normal_force"], ref["tangential_force"], ref["slip"]
    roll = ref["mode"] == "rolling"
    slide = ref["mode"] == "sliding"
    assert np.all(roll | slide)
    if roll.any():
        assert np.max(np.abs(w[roll])) < 1e-12
        assert np.all(np.abs(T[roll]) <= mu_c * N[roll] * (1 + 1e-12))
    if slide.any():
        assert np.max(np.abs(np.abs(T[slide]) - mu_c * N[slide])) < 1e-13
        moving = slide & (np.abs(w) > 1e-9)
        assert np.all(np.sign(T[moving]) == -np.sign(w[moving]))
        # a sample that is sliding with ~no slip is at the start of sliding
        still = np.flatnonzero(slide & ~moving)
        starts = [0.0] + [c["t"] for c in ref["mode_changes"] if c["to"] == "sliding"]
        for i in still:
            assert min(abs(ref["t"][i] - s) for s in starts) < 1e-3


@pytest.mark.parametrize("name", WITH_CHANGES)
def test_reference_mode_changes_are_continuous(name):
    """At rolling -> sliding through the cone edge the force is continuous
    (both hypotheses give the same force there); at sliding -> rolling the
    slip is zero; the slip is zero at every change."""
    ref = _reference(name)
    for c in ref["mode_changes"]:
        assert abs(c["slip"]) < 1e-12, c
        if c["why"] in ("cone+", "cone-"):
            assert np.allclose(c["force_before"], c["force_after"], rtol=0, atol=1e-10), c
            N, T = c["force_after"]
            assert abs(abs(T) - ref_mu(name) * N) < 1e-10
        if c["why"] == "finger_switch":
            N, T = c["force_before"]  # rolling force, left of the switch
            assert abs(T) < ref_mu(name) * N


def test_reference_state_is_continuous_across_mode_changes():
    """Samples 1e-5 s either side of each mode change: positions move as the
    mean velocity says (to O(dt^2)), velocities by O(dt) only."""
    name = "disk_polygon-roll_slide_roll"
    sc = cf_scenario(name)
    times = EXPECTED[name][1]
    dt = 1e-5
    te = np.sort(np.concatenate([[0.0], [t + s * dt for t in times for s in (-1, 1)], [0.8]]))
    ref = reference_simulate_cf(sc, t_eval=te)
    assert ref["mode"].tolist() == ["rolling", "rolling", "sliding", "sliding", "rolling", "rolling"]
    acc = 10.0  # bound on |accelerations| (m/s^2, rad/s^2) here
    for i in (1, 3):
        for q, v in (("x", "vx"), ("y", "vy"), ("theta", "omega")):
            dq = ref[q][i + 1] - ref[q][i]
            assert abs(dq - 0.5 * (ref[v][i] + ref[v][i + 1]) * 2 * dt) < acc * (2 * dt) ** 2, (q, i)
            assert abs(ref[v][i + 1] - ref[v][i]) < acc * 2 * dt, (v, i)
        # the slip is continuous too: ~0 either side
        assert abs(ref["slip"][i]) < acc * dt and abs(ref["slip"][i + 1]) < acc * dt


@pytest.mark.parametrize("name", CF_NAMES)
def test_reference_energy_balance(name):
    """Kinetic energy change = work of F at the finger's velocity + slip work
    (T w_t, <= 0, zero while rolling) + support-friction work."""
    ref = _reference(name)
    KE = ref["kinetic_energy"] - ref["kinetic_energy"][0]
    bal = KE - (ref["work_finger"] + ref["work_slip"] + ref["work_friction"])
    scale = np.max(np.abs(ref["work_finger"]))
    assert np.max(np.abs(bal)) < 1e-10 * scale
    ws = ref["work_slip"]
    assert np.all(np.diff(ws) <= 1e-15 * scale)
    roll = ref["mode"] == "rolling"
    both = roll[1:] & roll[:-1]
    assert np.max(np.abs(np.diff(ws)[both]), initial=0.0) < 1e-13 * scale
    if (ref["mode"] == "sliding").sum() > 5:
        assert ws[-1] < -1e-4 * scale or np.min(np.diff(ws)) < -1e-6 * scale


@pytest.mark.parametrize("pair", ["disk_polygon", "ellipse_polygon"])
def test_reference_zero_mu_c_is_the_frictionless_reference(pair):
    """mu_c = 0 is the frictionless reference (to rounding); mu_c = 1e-8, 2e-8
    (always sliding) differ from it linearly in mu_c."""
    sc = trajectory_scenario(pair, 0.3, False)
    ref0 = reference_simulate(sc)
    a = reference_simulate_cf(sc)
    assert set(a["mode"]) == {"frictionless"} and len(a["mode_changes"]) == 0
    assert np.all(a["tangential_force"] == 0.0)
    for key in ("u", "s", "theta", "x", "y", "omega"):
        assert np.max(np.abs(a[key] - ref0[key])) < 1e-12, key
    assert np.max(np.abs(a["normal_force"] - ref0["normal_force"])) < 1e-12
    d = []
    for mu_c in (1e-8, 2e-8):
        b = reference_simulate_cf(dict(sc, contact_friction=mu_c))
        assert set(b["mode"]) == {"sliding"}
        d.append(np.concatenate([b[key] - ref0[key] for key in ("u", "s", "theta")]))
    assert 0 < np.max(np.abs(d[0])) < 1e-6
    assert np.max(np.abs(d[1] - 2 * d[0])) < 1e-3 * np.max(np.abs(d[0]))


def _finger_arc(finger, u0, u):
    """arc length along the finger boundary from u0 to u (CCW positive)."""
    if finger["type"] == "disk":
        return finger["radius"] * (u - u0)
    a, b, psi = finger["a"], finger["b"], finger.get("angle", 0.0)

    def speed(x):
        c, s = math.cos(x - psi), math.sin(x - psi)
        rad = 1.0 / math.sqrt((c / a) ** 2 + (s / b) ** 2)
        drad = -(rad**3) * c * s * (1 / b**2 - 1 / a**2)
        return math.hypot(rad, drad)

    return quad(speed, u0, u, epsabs=1e-16, epsrel=1e-14, limit=200)[0]


@pytest.mark.parametrize("name", ["disk_polygon-rolling", "ellipse_polygon-rolling"])
def test_reference_large_mu_c_is_pure_rolling(name):
    """mu_c = 50 rolls throughout and reproduces the mu_c case that rolls;
    rolling kinematics: the contact moves the same arc length along finger and
    edge (finger arc from u0 = -(s - s0))."""
    sc = cf_scenario(name, contact_friction=50.0)
    big = reference_simulate_cf(sc)
    ref = _reference(name)
    assert set(big["mode"]) == {"rolling"} and not big["mode_changes"]
    for key in ("u", "s", "theta", "normal_force", "tangential_force"):
        assert np.max(np.abs(big[key] - ref[key])) < 1e-13, key
    u, s = ref["u"], ref["s"]
    arc = np.array([_finger_arc(sc["finger"], u[0], uk) for uk in u])
    assert np.max(np.abs(arc + (s - s[0]))) < 1e-12


@pytest.mark.parametrize("name", ["ellipse_polygon-roll_slide_roll", "disk_polygon-slide_roll_slide"])
def test_reference_rolling_phases_keep_arc_lengths(name):
    sc = cf_scenario(name)
    ref = _reference(name)
    roll = (ref["mode"] == "rolling") & ~_near(ref["t"], ref["mode_change_times"])
    idx = np.flatnonzero(roll)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    assert len(runs) >= 1 and all(len(r) > 5 for r in runs)
    for r in runs:
        u, s = ref["u"][r], ref["s"][r]
        arc = np.array([_finger_arc(sc["finger"], u[0], uk) for uk in u])
        assert np.max(np.abs(arc + (s - s[0]))) < 1e-11


def test_reference_rolling_matches_eq_38():
    """Disk-polygon rolling: omega_dot from the Lagrange-multiplier reference
    against the seed paper's (38), reduced to
    omega_dot (s^2 + h^2 + rho^2) = R beta x a_F + r s omega^2
                                   + (mu g / A)(beta x I1 - I2),
    with I1, I2 by the brute-force quadrature (method B)."""
    name = "disk_polygon-rolling"
    sc = cf_scenario(name)
    ref = _reference(name)
    shape = make_shape(sc["object"])
    p0, p1, tb, nb, foot = shape.edge(sc["contact"]["edge"])
    r = sc["finger"]["radius"]
    mu, g = sc["support_friction"], sc["gravity"]
    aF = np.array(sc["finger_motion"][0]["acceleration"])
    worst = 0.0
    for k in range(1, len(ref["t"])):
        s, th, om = ref["s"][k], ref["theta"][k], ref["omega"][k]
        beta = foot + s * tb
        Rm = _rot(th)
        V = np.array([ref["vx"][k], ref["vy"][k]])
        I1, I2 = friction_integrals_shape(shape, Rm.T @ V, om, method="B")
        Rb = Rm @ beta
        num = (
            (Rb[0] * aF[1] - Rb[1] * aF[0])
            + r * s * om**2
            + mu * g / shape.area * ((beta[0] * I1[1] - beta[1] * I1[0]) - I2)
        )
        wd = num / (beta @ beta + shape.rho2)
        worst = max(worst, abs(wd - ref["omega_dot"][k]) / (abs(wd) + 1e-3))
    assert worst < 1e-10


def test_reference_slip_is_the_contact_kinematics():
    """Sliding disk-polygon: the slip w_t equals the finger-arc rate plus the
    edge-contact rate (w = alpha' u_dot - R beta' s_dot, eq 1), by central
    differences of the u, s recovered from the pose."""
    name = "disk_polygon-sliding"
    sc = cf_scenario(name)
    r = sc["finger"]["radius"]
    h = 1e-4
    ts = [0.2, 0.5, 0.7]
    te = np.sort(np.concatenate([[0.0], [t + d for t in ts for d in (-h, 0.0, h)], [0.8]]))
    ref = reference_simulate_cf(sc, t_eval=te)
    for j in range(len(ts)):
        i = 1 + 3 * j
        rate = (r * (ref["u"][i + 2] - ref["u"][i]) + (ref["s"][i + 2] - ref["s"][i])) / (2 * h)
        w = ref["slip"][i + 1]
        assert abs(w) > 0.01
        assert abs(rate - w) < 1e-6, (ts[j], rate, w)


@pytest.mark.parametrize("name", ["disk_polygon-rolling", "disk_polygon-sliding", "ellipse_polygon-sliding"])
def test_reference_start_from_rest_is_the_t0_limit(name):
    """The joint (mode, support-friction) fixed point at rest is the t -> 0+
    limit of the accelerations: against (4 V(h) - V(2h)) / 2h, error O(h^2)."""
    h = 1e-5
    r = reference_simulate_cf(cf_scenario(name), t_eval=np.array([0.0, h, 2 * h]), rtol=1e-13, atol=1e-22)
    assert r["mode"][0] == EXPECTED[name][0][0]
    ex = np.array([r["ax"][0], r["ay"][0], r["omega_dot"][0]])
    est = (
        4 * np.array([r["vx"][1], r["vy"][1], r["omega"][1]]) - np.array([r["vx"][2], r["vy"][2], r["omega"][2]])
    ) / (2 * h)
    assert np.max(np.abs(est - ex)) < 1e-8 * np.abs(ex).max()


def test_reference_has_converged():
    """rtol 1e-10 vs 1e-12 and Baumgarte 10/s vs 20/s (both constraints)."""
    for name in ("disk_polygon-roll_slide_roll", "ellipse_polygon-roll_slide_roll"):
        ref = _reference(name)
        for kw in (dict(rtol=1e-10, atol=1e-12), dict(baumgarte=10.0)):
            other = reference_simulate_cf(cf_scenario(name), **kw)
            for key in ("u", "s", "theta"):
                assert np.max(np.abs(other[key] - ref[key])) < 1e-10, (name, kw, key)
            assert np.max(np.abs(other["mode_change_times"] - ref["mode_change_times"])) < 1e-10


def test_reference_sliding_coefficient_and_painleve():
    """The sliding normal-force coefficient is D = 1 + (a^2 - sigma mu_c a b)/rho^2
    (a = t.r, b = n.r); where rolling leaves the cone with D <= 0 (here mu_c =
    1000, N -> 0) the reference refuses to slide (PainleveError)."""
    sc = cf_scenario("disk_polygon-rolling")
    m = ContactFrictionModel(sc)
    y = np.concatenate([m.initial_state(), [0.0, 0.0]])
    geo = m.geometry(0.0, y, 0)
    a, b = geo["tan"] @ geo["r"], geo["n"] @ geo["r"]
    assert abs(a - 0.01) < 1e-15 and abs(b + 0.02502008032128514) < 1e-12
    M = geo["M"]
    for sig in (1.0, -1.0):
        D = M[0, 0] + sig * m.mu_c * M[0, 1]
        assert abs(D - (1 + (a * a - sig * m.mu_c * a * b) / m.rho2)) < 1e-14
    bad = cf_scenario("disk_polygon-rolling", contact_friction=1000.0, contact={"edge": 0, "s": 0.01, "u": math.pi / 2})
    with pytest.raises(PainleveError):
        reference_simulate_cf(bad)


# ===========================================================================
# Part 2: pushsense.simulate against the reference
# ===========================================================================


@functools.cache
def _library(ps, name):
    return ps.simulate(copy.deepcopy(cf_scenario(name)))


def _arr(traj, name, dtype=float):
    val = getattr(traj, name, None)
    if val is None and isinstance(traj, dict):
        val = traj[name]
    assert val is not None, f"trajectory has no {name!r}"
    return np.asarray(val, dtype=dtype)


def _angle_diff(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def _report(label, d, t):
    k = int(np.argmax(d))
    return f"max |d{label}| = {d[k]:.3e} at t = {t[k]:.2f}"


def _mode_change_events(traj):
    evs = getattr(traj, "events", None)
    if evs is None and isinstance(traj, dict):
        evs = traj["events"]
    return sorted((e for e in evs if e["kind"] == "mode_change"), key=lambda e: float(e["t"]))


@pytest.mark.parametrize("name", CF_NAMES)
def test_cf_contact_coordinates_match_reference(ps, name):
    cf_scenario(name)
    ref = _reference(name)
    traj = _library(ps, name)
    status = getattr(traj, "status", 0)
    assert status == 0, f"status {status}: {getattr(traj, 'message', '')}"
    t = _arr(traj, "t")
    assert t.shape == ref["t"].shape, f"expected {len(ref['t'])} samples, got {t.shape}"
    assert np.allclose(t, ref["t"], rtol=0, atol=1e-12)
    du = _angle_diff(_arr(traj, "u"), ref["u"])
    ds = np.abs(_arr(traj, "s") - ref["s"])
    dth = _angle_diff(_arr(traj, "theta"), ref["theta"])
    msg = "; ".join([_report("u", du, ref["t"]), _report("s", ds, ref["t"]), _report("theta", dth, ref["t"])])
    assert du.max() < ANGLE_TOL and ds.max() < LENGTH_TOL and dth.max() < ANGLE_TOL, msg


@pytest.mark.parametrize("name", CF_NAMES)
def test_cf_modes_match_reference(ps, name):
    """Same mode sequence, same per-sample modes (away from the changes), and
    mode_change events at the reference's times to 1e-6 s."""
    ref = _reference(name)
    traj = _library(ps, name)
    mode = _arr(traj, "mode", dtype=str)
    assert mode.shape == ref["mode"].shape
    assert mode_sequence(mode) == mode_sequence(ref["mode"]), (
        f"modes {mode_sequence(mode)}, reference {mode_sequence(ref['mode'])}"
    )
    keep = ~_near(ref["t"], ref["mode_change_times"])
    bad = np.flatnonzero((mode != ref["mode"]) & keep)
    assert len(bad) == 0, f"mode differs at t = {ref['t'][bad][:5]}: {mode[bad][:5]} vs {ref['mode'][bad][:5]}"
    evs = _mode_change_events(traj)
    tev = np.array([float(e["t"]) for e in evs])
    tref = ref["mode_change_times"]
    assert len(tev) == len(tref), f"mode_change events at {tev}, reference {tref}"
    if len(tref):
        assert np.max(np.abs(tev - tref)) < EVENT_TOL, f"mode_change events at {tev}, reference {tref}"
    # an event that names the new mode must name the reference's
    new = [c["to"] for c in ref["mode_changes"] if c["frm"] != c["to"]]
    for e, want in zip(evs, new):
        if "mode" in e:
            assert e["mode"] == want, f"mode_change at {e['t']} to {e['mode']!r}, reference {want!r}"


@pytest.mark.parametrize("name", CF_NAMES)
def test_cf_forces_match_reference(ps, name):
    """normal_force N and tangential_force T (component along the finger's CCW
    tangent, the direction of increasing u) to 1e-6 of max N, away from
    finger-acceleration switches and mode changes (where they jump)."""
    sc = cf_scenario(name)
    ref = _reference(name)
    traj = _library(ps, name)
    keep = ~_near(ref["t"], list(_switch_times(sc)) + list(ref["mode_change_times"]), 1e-9)
    scale = np.max(np.abs(ref["normal_force"]))
    for key in ("normal_force", "tangential_force"):
        val = _arr(traj, key)
        assert val.shape == ref[key].shape
        d = np.abs(val - ref[key])[keep]
        assert d.max() < FORCE_TOL * scale, _report(key, d, ref["t"][keep])
