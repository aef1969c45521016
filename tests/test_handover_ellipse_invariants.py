"""The hand-over laws on ellipse objects (hypothesis): a disk, ellipse or
line finger pushes, brakes harder than support friction stops the object,
loses it and catches it again; with and without finger friction.

Nothing of the outline inside the finger (the whole ellipse, its closest
point refined, not only the contact), the active gap zero, normal forces
non-negative, the state continuous through breaks and mode changes,
impacts that only dissipate with the impulse inside the cone, mirror
symmetry. The geometry is written here from the contract's definitions,
independently of pushsense."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from geom import finger_point, object_rho2, rot
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from reference.handover_scenarios import mirrored
from test_handover_invariants import finger_at, finger_frame_energy, level, mirrored_events

pytestmark = pytest.mark.handover

SETTINGS = settings(max_examples=10, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
GRID = np.linspace(-math.pi, math.pi, 2001)


@st.composite
def ellipse_pushes(draw):
    a = draw(st.floats(0.02, 0.045))
    b = a * draw(st.floats(0.35, 0.9))
    kind = draw(st.sampled_from(["disk", "ellipse", "line"]))
    finger = {
        "disk": {"type": "disk", "radius": draw(st.floats(0.005, 0.02))},
        "ellipse": {"type": "ellipse", "a": 0.015, "b": draw(st.floats(0.006, 0.012)), "angle": draw(st.floats(-1, 1))},
        "line": {"type": "line", "normal": [draw(st.floats(-0.4, 0.4)), 1.0]},
    }[kind]
    u = draw(st.floats(-0.01, 0.01)) if kind == "line" else draw(st.floats(-math.pi, math.pi))
    nF = finger_point(finger, u)[2]
    tan = np.array([-nF[1], nF[0]])
    amp = draw(st.floats(0.2, 1.0))
    acc = amp * nF + amp * draw(st.floats(-0.6, 0.6)) * tan
    sc = {
        "finger": finger,
        "object": {"type": "ellipse", "a": a, "b": b, "mass": 0.1},
        "support_friction": draw(st.sampled_from([0.1, 0.3])),
        "contact_friction": draw(st.sampled_from([0.0, 0.3])),
        "contact": {"s": draw(st.floats(-math.pi, math.pi)), "u": u},
        "finger_velocity": (0.08 * nF).tolist(),
        "finger_motion": [
            {"duration": 0.08, "acceleration": acc.tolist()},
            {"duration": 0.04, "acceleration": (-draw(st.floats(2.0, 6.0)) * nF).tolist()},
            {"duration": 0.28, "acceleration": (3 * acc).tolist()},
        ],
        "duration": 0.4,
        "sample_rate": 200,
    }
    return sc


def simulate(ps, sc):
    try:
        tr = ps.simulate(copy.deepcopy(sc))
    except ValueError as err:
        # an ellipse finger reaching past its contact point may overlap the
        # drawn start elsewhere
        assume("overlaps" not in str(err))
        raise
    assert tr.status == 0, tr.message
    return tr


def outline(obj, s):
    """Points and unit outward normals of the ellipse at parameters s (body)."""
    a, b = obj["a"], obj["b"]
    p = np.c_[a * np.cos(s), b * np.sin(s)]
    n = np.c_[b * np.cos(s), a * np.sin(s)]
    return p, n / np.hypot(n[:, 0], n[:, 1])[:, None]


def closest(sc, X, th, f):
    """(level, s): the smallest finger level (m, > 0 outside) over the whole
    outline and where, on a grid refined by golden sections."""
    obj, fi = sc["object"], sc["finger"]
    Rm = rot(th)

    def lev(s):
        p, _ = outline(obj, np.atleast_1d(s))
        return level(fi, X + p @ Rm.T - f)

    vals = lev(GRID)
    k = int(np.argmin(vals))
    lo, hi = GRID[k] - 2 * (GRID[1] - GRID[0]), GRID[k] + 2 * (GRID[1] - GRID[0])
    g = (math.sqrt(5) - 1) / 2
    for _ in range(60):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if lev(m1)[0] < lev(m2)[0]:
            hi = m2
        else:
            lo = m1
    s = 0.5 * (lo + hi)
    return float(min(lev(s)[0], vals[k])), s


def feature(tr):
    return np.asarray(tr.feature).astype(str)


@SETTINGS
@given(ellipse_pushes())
def test_nothing_inside_the_finger_and_the_active_gap_zero(ps, sc):
    tr = simulate(ps, sc)
    fe = feature(tr)
    assert set(fe) <= {"edge", "none"} and np.all(np.asarray(tr.edge) == -1)
    for i in range(len(tr.t)):
        f = np.array([tr.finger_x[i], tr.finger_y[i]])
        X = np.array([tr.x[i], tr.y[i]])
        d, _ = closest(sc, X, tr.theta[i], f)
        assert d > -1e-9, (tr.t[i], fe[i], d)
        if fe[i] == "edge":
            # the contact point (s on the object, u on the finger) coincides
            p, _ = outline(sc["object"], np.array([tr.s[i]]))
            gap = X + rot(tr.theta[i]) @ p[0] - (f + finger_point(sc["finger"], tr.u[i])[0])
            assert np.linalg.norm(gap) < 1e-9 and abs(d) < 1e-9
        else:
            assert math.isnan(tr.u[i]) and math.isnan(tr.s[i])


@SETTINGS
@given(ellipse_pushes())
def test_normal_forces_push_and_stay_in_the_cone(ps, sc):
    tr = simulate(ps, sc)
    N, T = np.asarray(tr.normal_force), np.asarray(tr.tangential_force)
    assert np.all(N >= -1e-9)
    none = feature(tr) == "none"
    assert np.all(N[none] == 0) and np.all(T[none] == 0)
    assert np.all(np.abs(T) <= sc["contact_friction"] * N + 1e-9)


@SETTINGS
@given(ellipse_pushes())
def test_state_continuous_through_breaks_and_mode_changes(ps, sc):
    sc = dict(sc, sample_rate=2000)
    tr = simulate(ps, sc)
    t = np.asarray(tr.t)
    S = np.c_[tr.x, tr.y, tr.theta, tr.vx, tr.vy, tr.omega]
    dS = np.abs(np.diff(S, axis=0))
    impacts = [e["t"] for e in tr.events if e["kind"] == "contact"]
    for e in tr.events:
        if e["kind"] in ("contact", "end") or e["t"] <= t[0] or e["t"] >= t[-1]:
            continue
        j = int(np.searchsorted(t, e["t"])) - 1
        if any(t[max(j - 4, 0)] <= ti <= t[min(j + 5, len(t) - 1)] for ti in impacts):
            continue
        near = np.r_[dS[max(j - 4, 0) : j], dS[j + 1 : j + 5]]
        assert np.all(dS[j] <= 3 * near.max(axis=0) + 1e-9), (e["kind"], e["t"])


@SETTINGS
@given(ellipse_pushes())
def test_impacts_dissipate_with_the_impulse_in_the_cone(ps, sc):
    tr = simulate(ps, sc)
    m, rho2, mu_c = sc["object"]["mass"], object_rho2(sc["object"]), sc["contact_friction"]
    for e in tr.events:
        if e["kind"] != "contact":
            continue
        f, vF = finger_at(sc, e["t"])
        b = e["before"]
        before = np.array([b["vx"], b["vy"], b["omega"]])
        after = np.array([e["vx"], e["vy"], e["omega"]])
        assert finger_frame_energy(m, rho2, vF, after) <= finger_frame_energy(m, rho2, vF, before) + 1e-12
        X, th = np.array([e["x"], e["y"]]), e["theta"]
        d, s = closest(sc, X, th, f)
        assert abs(d) < 1e-9
        p, n = outline(sc["object"], np.array([s]))
        nrm = -(rot(th) @ n[0])  # from the finger into the object
        r = rot(th) @ p[0]
        dv = m * (after[:2] - before[:2])
        pn, pt = dv @ nrm, dv[0] * nrm[1] - dv[1] * nrm[0]
        assert pn >= -1e-12
        assert abs(pt) <= mu_c * pn + 1e-9 + 1e-6 * np.linalg.norm(dv)
        # the impulse's moment about the centroid is the contact point's
        dw = m * rho2 * (after[2] - before[2])
        assert abs(dw - (r[0] * dv[1] - r[1] * dv[0])) <= 1e-9 + 1e-6 * np.linalg.norm(dv) * np.linalg.norm(r)
        # plastic: the contact point does not approach the finger after it
        vc = after[:2] + after[2] * np.array([-r[1], r[0]]) - vF
        assert vc @ nrm >= -1e-7


@SETTINGS
@given(ellipse_pushes())
def test_mirror_symmetry(ps, sc):
    a, b = simulate(ps, sc), simulate(ps, mirrored(sc))
    mirrored_events(a, b)
    np.testing.assert_allclose(np.asarray(b.theta) - b.theta[0], -(np.asarray(a.theta) - a.theta[0]), atol=2e-5)


def test_the_pushes_lose_and_regain_contact(ps):
    """The strategy's pushes do what the laws above are about: most lose the
    object and catch it again (a check on the strategy, not the laws)."""
    kinds = []

    @settings(max_examples=10, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
    @given(ellipse_pushes())
    def collect(sc):
        kinds.append([e["kind"] for e in simulate(ps, sc).events])

    collect()
    caught = sum("contact_break" in k and "contact" in k for k in kinds)
    assert caught >= len(kinds) // 2, kinds
