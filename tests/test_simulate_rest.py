"""Pushes from rest, however gentle: they start, keep contact and run to
their duration; the start matches the minimiser of the Gauss function.

At rest the support friction opposes the (unknown) acceleration, so the
start is the minimiser of the convex Gauss function
    1/2 (|a|^2 + rho^2 alpha^2) + (mu g / A) integral |a + alpha x p| dA
under the contact's constraints. Its stationarity conditions are
Newton-Euler with the friction of the acceleration field; we solve them with
scipy and the reference's brute-force friction integrals (adaptive
quadrature, never pushsense's closed forms).
"""

import copy
import json
import math
from pathlib import Path

import numpy as np
import pushsense as ps
import pytest
from reference.friction import brute_friction_integrals
from reference.shapes import make_shape
from scipy.optimize import fsolve

EXAMPLE = json.loads((Path(__file__).parent.parent / "examples" / "disk_polygon.json").read_text())
BOX = [[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]]


def gentle(a, **kw):
    sc = copy.deepcopy(EXAMPLE)
    sc["finger_motion"] = [{"duration": sc["duration"], "acceleration": [0.0, a]}]
    sc.update(kw)
    return sc


@pytest.mark.parametrize("a", [1e-9, 1e-7, 1e-5, 1e-3])
def test_a_push_far_below_the_friction_starts_and_keeps_contact(a):
    tr = ps.simulate(gentle(a))
    assert tr.status == 0, tr.message
    assert [e["kind"] for e in tr.events] == ["end"]
    assert set(tr.feature) == {"edge"}
    assert np.all(tr.normal_force > 0)
    # The object's normal motion at the contact is the finger's a t^2 / 2.
    assert tr.finger_y[-1] - tr.finger_y[0] == pytest.approx(0.5 * a * tr.t[-1] ** 2, rel=1e-12)


@pytest.mark.parametrize("mu_c", [0.2, 0.5, 1.0])
@pytest.mark.parametrize("s", [0.0, 0.007])
def test_a_gentle_push_with_contact_friction_does_not_chatter(mu_c, s):
    sc = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": BOX, "mass": 0.1},
        "support_friction": 0.3,
        "contact_friction": mu_c,
        "contact": {"edge": 0, "s": s, "u": math.pi / 2},
        "finger_motion": [{"duration": 0.1, "acceleration": [0.0, 1e-4]}],
        "duration": 0.1,
        "sample_rate": 100,
    }
    tr = ps.simulate(sc)
    assert tr.status == 0, tr.message
    assert [e["kind"] for e in tr.events] == ["end"]
    assert len(set(tr.mode)) == 1


def test_a_pull_from_rest_breaks_at_once_and_a_tangential_push_leaves_the_object():
    pull = ps.simulate(gentle(-1e-6))
    assert pull.events[0]["kind"] == "contact_break" and pull.events[0]["t"] == 0.0
    assert set(pull.feature[1:]) == {"none"}
    # A flat pusher flush on a box, dragged along the box's edge: no normal
    # force, so the contact lets go at once and the box stays put while the
    # line slides along it.
    sc = {
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "vertices": BOX, "mass": 0.1},
        "support_friction": 0.3,
        "contact_friction": 0.5,
        "contact": {"edge": 0, "u": 0.0},
        "finger_motion": [{"duration": 0.05, "acceleration": [1e-3, 0.0]}],
        "duration": 0.05,
        "sample_rate": 100,
    }
    tr = ps.simulate(sc)
    assert tr.status == 0, tr.message
    assert [(e["kind"], e["t"]) for e in tr.events] == [("contact_break", 0.0), ("end", 0.05)]
    assert np.all(tr.vx == 0) and np.all(tr.vy == 0) and np.all(tr.omega == 0)
    assert np.all(tr.x == tr.x[0]) and np.all(tr.y == tr.y[0])


def gauss_start(sc, tr, rolling):
    """Accelerations (world a, alpha) and forces per unit mass (lambda, tau)
    at t = 0 from the Gauss function's stationarity conditions."""
    shape = make_shape(sc["object"])
    k = sc["support_friction"] * sc.get("gravity", 9.81) / shape.area
    th = tr.theta[0]
    c, s_ = math.cos(th), math.sin(th)
    rot = np.array([[c, -s_], [s_, c]])
    u = tr.u[0]
    n = np.array([math.cos(u), math.sin(u)])  # the disk's outward normal: into the object
    t = np.array([-n[1], n[0]])
    pf = np.array([tr.finger_x[0], tr.finger_y[0]])
    r = pf + sc["finger"]["radius"] * n - np.array([tr.x[0], tr.y[0]])
    af = np.array(sc["finger_motion"][0]["acceleration"])
    cross = lambda p, q: p[0] * q[1] - p[1] * q[0]  # noqa: E731
    perp_r = np.array([-r[1], r[0]])

    def eqs(z):
        a, alpha, lam = z[:2], z[2], z[3]
        tau = z[4] if rolling else 0.0
        i1, i2 = brute_friction_integrals(sc["object"], rot.T @ a, alpha, tol=1e-14)
        f = lam * n + tau * t
        out = [
            *(a - f + k * (rot @ np.asarray(i1))),
            # The moment equation times the object's radius: all in m/s^2.
            (alpha - cross(r, f) / shape.rho2 + k * i2 / shape.rho2) * shape.R,
            n @ (a + alpha * perp_r - af),
        ]
        if rolling:
            out.append(t @ (a + alpha * perp_r - af))
        return out

    # Start from the frictionless push (the finger's acceleration).
    z0 = [*af, 0.0, k * shape.area + float(n @ af)] + ([0.0] if rolling else [])
    z, info, ier, msg = fsolve(eqs, z0, xtol=1e-14, full_output=True)
    # Solved to the round-off of the forces (~mu g): fsolve may say it can
    # improve no further.
    assert ier in (1, 3) and np.max(np.abs(eqs(z))) <= 1e-14, msg
    return z


CASES = [
    # (label, scenario, rolling)
    ("creeping, frictionless", gentle(1e-6, duration=1e-3, sample_rate=1e4), False),
    ("creeping, rolling", gentle(1e-6, duration=1e-3, sample_rate=1e4, contact_friction=1.0), True),
    ("the example's push", gentle(0.25, duration=1e-3, sample_rate=1e4), False),
    (
        "off-centre box, oblique",
        {
            "finger": {"type": "disk", "radius": 0.01},
            "object": {"type": "polygon", "vertices": BOX, "mass": 0.2},
            "support_friction": 0.4,
            "contact": {"edge": 0, "s": 0.011, "u": math.pi / 2},
            "finger_motion": [{"duration": 1e-3, "acceleration": [2e-7, 1e-6]}],
            "duration": 1e-3,
            "sample_rate": 1e4,
        },
        False,
    ),
]


@pytest.mark.parametrize("label,sc,rolling", CASES, ids=[c[0] for c in CASES])
def test_the_start_from_rest_minimises_the_gauss_function(label, sc, rolling):
    tr = ps.simulate(sc)
    assert tr.status == 0 and [e["kind"] for e in tr.events] == ["end"], tr.message
    z = gauss_start(sc, tr, rolling)
    m = sc["object"]["mass"]
    # The normal force at t = 0 (the fixed point's), to 1e-9.
    assert tr.normal_force[0] == pytest.approx(m * z[3], rel=1e-9)
    if rolling:
        assert tr.tangential_force[0] == pytest.approx(m * z[4], rel=1e-9, abs=1e-9 * m * z[3])
    # The accelerations: the first sample's velocity over its time (1e-4 s,
    # over which a creeping push's accelerations change by < 1e-12). They
    # are differences of the contact force and the friction (~mu g), each
    # to round-off: to 1e-9 relative or 2e-14 m/s^2 (about ten times the
    # friction's round-off).
    if sc["finger_motion"][0]["acceleration"][1] < 1e-3:
        t1 = tr.t[1]
        q = np.array([tr.vx[1] / t1, tr.vy[1] / t1, tr.omega[1] / t1 * 0.03])
        ref = np.array([z[0], z[1], z[2] * 0.03])
        assert np.max(np.abs(q - ref)) <= 1e-9 * np.max(np.abs(ref)) + 2e-14, (q, ref)
