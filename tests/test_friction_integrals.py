"""pushsense.friction_integrals against an independent brute-force quadrature.

The reference (tests/reference/friction.py) integrates vhat_p and p x vhat_p
over the object with adaptive two-dimensional Gauss rules (Duffy collapse at
the instantaneous rotation centre), not with the seed paper's polar closed
form.  Its own accuracy is ~1e-14 in the measure used here,

    err = |dI1| / A + |dI2| / (A R),     R = max vertex radius about the centroid,

(see `python -m reference.selfcheck friction`).  Demanded of the library:
1e-9 for polygons, 1e-6 for ellipses.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from reference.friction import brute_friction_integrals  # noqa: E402
from reference.shapes import make_shape  # noqa: E402

POLY_TOL = 1e-9
ELLIPSE_TOL = 1e-6

SETTINGS = settings(
    max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much]
)


def _measure(obj, got, ref):
    sh = make_shape(obj)
    I1, I2 = got
    I1 = np.asarray(I1, dtype=float)
    assert I1.shape == (2,), f"I1 must be a 2-vector, got shape {I1.shape}"
    I2 = float(np.asarray(I2, dtype=float))
    assert np.all(np.isfinite(I1)) and math.isfinite(I2)
    return np.linalg.norm(I1 - ref[0]) / sh.area + abs(I2 - ref[1]) / (sh.area * sh.R)


def _check(ps, obj, v, omega, tol):
    v = np.asarray(v, dtype=float)
    ref = brute_friction_integrals(obj, v, omega)
    got = ps.friction_integrals(obj, v.copy(), float(omega))
    err = _measure(obj, got, ref)
    assert err <= tol, (
        f"friction_integrals off by {err:.3e} (> {tol:g}) for {obj}, v={v.tolist()}, "
        f"omega={omega!r}: got I1={np.asarray(got[0]).tolist()}, I2={float(got[1])!r}; "
        f"reference I1={ref[0].tolist()}, I2={ref[1]!r}"
    )


# ---------------------------------------------------------------------------
# strategies
# ---------------------------------------------------------------------------


@st.composite
def polygons(draw):
    n = draw(st.integers(3, 12))
    convex = draw(st.booleans())
    gaps = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    ang = np.cumsum(gaps) / gaps.sum() * 2 * np.pi + draw(st.floats(0, 2 * np.pi))
    assume(np.max(gaps / gaps.sum() * 2 * np.pi) < 0.9 * np.pi)
    size = draw(st.floats(0.01, 0.1))
    if convex:
        r = np.ones(n)
        squash = draw(st.floats(0.3, 1.0))
    else:
        r = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
        squash = 1.0
    P = np.c_[r * np.cos(ang), squash * r * np.sin(ang)] * size
    rot = draw(st.floats(0, 2 * np.pi))
    c, s = math.cos(rot), math.sin(rot)
    P = P @ np.array([[c, s], [-s, c]])
    off = np.array([draw(st.floats(-0.1, 0.1)), draw(st.floats(-0.1, 0.1))])
    P = P + off  # any body frame: the library re-expresses about the centroid
    area = 0.5 * np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1])
    assume(area > 1e-3 * size * size)
    return {"type": "polygon", "vertices": P.tolist()}


@st.composite
def ellipses(draw):
    return {"type": "ellipse", "a": draw(st.floats(0.01, 0.1)), "b": draw(st.floats(0.01, 0.1))}


@st.composite
def velocities(draw, obj):
    """|omega| R / |v| log-uniform in [1e-9, 1e3], random direction and sign."""
    R = make_shape(obj).R
    k = 10.0 ** draw(st.floats(-9, 3))
    om = draw(st.sampled_from([-1.0, 1.0])) * 10.0 ** draw(st.floats(-1, 1))
    phi = draw(st.floats(0, 2 * np.pi))
    speed = abs(om) * R / k
    return np.array([speed * math.cos(phi), speed * math.sin(phi)]), om


def _v_for_centre(c, om):
    """centroid velocity that puts the instantaneous rotation centre at c"""
    return np.array([om * c[1], -om * c[0]])


@st.composite
def centre_inside(draw, obj):
    sh = make_shape(obj)
    if sh.kind == "polygon":
        tris = sh.triangulate()
        T = tris[draw(st.integers(0, len(tris) - 1))]
        w = np.array([draw(st.floats(0.01, 1.0)) for _ in range(3)])
        c = (w / w.sum()) @ T
    else:
        rho = draw(st.one_of(st.just(0.0), st.floats(1e-6, 0.999)))
        t = draw(st.floats(0, 2 * np.pi))
        c = np.array([sh.a * rho * math.cos(t), sh.b * rho * math.sin(t)])
    om = draw(st.sampled_from([-1.0, 1.0])) * 10.0 ** draw(st.floats(-1, 1))
    return _v_for_centre(c, om), om


@st.composite
def centre_outside(draw, obj):
    sh = make_shape(obj)
    far = draw(st.booleans())
    if far or sh.kind == "ellipse":
        # beyond the circumscribed circle (or just outside the ellipse)
        phi = draw(st.floats(0, 2 * np.pi))
        if sh.kind == "ellipse" and not far:
            f = 1.0 + 10.0 ** draw(st.floats(-8, -0.5))
            c = f * np.array([sh.a * math.cos(phi), sh.b * math.sin(phi)])
        else:
            c = sh.R * draw(st.floats(1.0001, 5.0)) * np.array([math.cos(phi), math.sin(phi)])
    else:
        # just outside a convex vertex's neighbourhood: off an edge along its outward normal
        V = sh.vertices
        i = draw(st.integers(0, len(V) - 1))
        p0, p1, t, n, foot = sh.edge(i)
        q = p0 + draw(st.floats(0.05, 0.95)) * (p1 - p0)
        c = q + n * sh.R * 10.0 ** draw(st.floats(-8, -1))
    om = draw(st.sampled_from([-1.0, 1.0])) * 10.0 ** draw(st.floats(-1, 1))
    return _v_for_centre(c, om), om


# ---------------------------------------------------------------------------
# property tests
# ---------------------------------------------------------------------------


@SETTINGS
@given(data=st.data())
def test_polygon_random_velocity(ps, data):
    obj = data.draw(polygons())
    v, om = data.draw(velocities(obj))
    _check(ps, obj, v, om, POLY_TOL)


@SETTINGS
@given(data=st.data())
def test_polygon_rotation_centre_inside(ps, data):
    obj = data.draw(polygons())
    v, om = data.draw(centre_inside(obj))
    _check(ps, obj, v, om, POLY_TOL)


@SETTINGS
@given(data=st.data())
def test_polygon_rotation_centre_outside(ps, data):
    obj = data.draw(polygons())
    v, om = data.draw(centre_outside(obj))
    _check(ps, obj, v, om, POLY_TOL)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_ellipse_random_velocity(ps, data):
    obj = data.draw(ellipses())
    v, om = data.draw(velocities(obj))
    _check(ps, obj, v, om, ELLIPSE_TOL)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_ellipse_rotation_centre_inside_and_outside(ps, data):
    obj = data.draw(ellipses())
    if data.draw(st.booleans()):
        v, om = data.draw(centre_inside(obj))
    else:
        v, om = data.draw(centre_outside(obj))
    _check(ps, obj, v, om, ELLIPSE_TOL)


# ---------------------------------------------------------------------------
# explicit cases
# ---------------------------------------------------------------------------

CONTRACT_POLY = {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.05, 0.03], [0.01, 0.05]]}
L_SHAPE = {"type": "polygon", "vertices": [[0, 0], [0.06, 0], [0.06, 0.02], [0.02, 0.02], [0.02, 0.05], [0, 0.05]]}
POLYS = {"contract": CONTRACT_POLY, "L": L_SHAPE}


def _centroid_frame_vertices(obj):
    return make_shape(obj).vertices


@pytest.mark.parametrize("name", list(POLYS))
@pytest.mark.parametrize("edge", [0, 1, 2, 3])
@pytest.mark.parametrize("frac", [0.5, 0.2])
@pytest.mark.parametrize("om", [1.3, -0.4])
def test_rotation_centre_on_edge(ps, name, edge, frac, om):
    obj = POLYS[name]
    V = _centroid_frame_vertices(obj)
    c = V[edge] + frac * (V[(edge + 1) % len(V)] - V[edge])
    _check(ps, obj, _v_for_centre(c, om), om, POLY_TOL)


@pytest.mark.parametrize("name", list(POLYS))
@pytest.mark.parametrize("vertex", [0, 1, 2, 3])
@pytest.mark.parametrize("om", [0.7, -2.0])
def test_rotation_centre_at_vertex(ps, name, vertex, om):
    obj = POLYS[name]
    c = _centroid_frame_vertices(obj)[vertex]
    _check(ps, obj, _v_for_centre(c, om), om, POLY_TOL)


@pytest.mark.parametrize(
    "obj", [CONTRACT_POLY, L_SHAPE, {"type": "ellipse", "a": 0.04, "b": 0.025}], ids=["contract", "L", "ellipse"]
)
@pytest.mark.parametrize("v", [[0.1, 0.0], [-0.03, 0.04], [0.0, -1e-3]])
def test_pure_translation_eq16(ps, obj, v):
    """omega = 0: I1 = A vhat, I2 = 0 (eq 16)."""
    sh = make_shape(obj)
    v = np.array(v)
    exact = (sh.area * v / np.linalg.norm(v), 0.0)
    got = ps.friction_integrals(obj, v.copy(), 0.0)
    tol = POLY_TOL if obj["type"] == "polygon" else ELLIPSE_TOL
    assert _measure(obj, got, exact) <= tol


@pytest.mark.parametrize("obj", [CONTRACT_POLY, L_SHAPE], ids=["contract", "L"])
@pytest.mark.parametrize("om", [1.0, -0.25])
def test_pure_rotation(ps, obj, om):
    """v = 0: rotation about the centroid."""
    _check(ps, obj, [0.0, 0.0], om, POLY_TOL)


def test_pure_rotation_analytic(ps):
    """square of side 2 about its centre: I2 = (4/3)(sqrt 2 + ln(1 + sqrt 2)); disk: 2 pi a^3 / 3."""
    sq = {"type": "polygon", "vertices": [[1, 1], [3, 1], [3, 3], [1, 3]]}
    exact = 4.0 / 3.0 * (math.sqrt(2) + math.log(1 + math.sqrt(2)))
    assert _measure(sq, ps.friction_integrals(sq, np.zeros(2), 2.0), (np.zeros(2), exact)) <= POLY_TOL
    assert _measure(sq, ps.friction_integrals(sq, np.zeros(2), -2.0), (np.zeros(2), -exact)) <= POLY_TOL
    disk = {"type": "ellipse", "a": 0.03, "b": 0.03}
    exact = 2 * math.pi * 0.03**3 / 3
    assert _measure(disk, ps.friction_integrals(disk, np.zeros(2), 1.0), (np.zeros(2), exact)) <= ELLIPSE_TOL


@pytest.mark.parametrize("k", [1e-9, 1e-7, 1e-5, 1e-4, 1e-3, 1e-2, 0.3, 3.0, 30.0, 1e3])
@pytest.mark.parametrize("obj", [CONTRACT_POLY, L_SHAPE], ids=["contract", "L"])
def test_rotation_ratio_sweep(ps, obj, k):
    """|omega| R/|v| = k through the regime where the closed form about the
    i.r.c. loses accuracy (there the torque can come out with the wrong sign near 1e-4)."""
    R = make_shape(obj).R
    om = 0.8
    speed = om * R / k
    v = speed * np.array([math.cos(0.7), math.sin(0.7)])
    _check(ps, obj, v, om, POLY_TOL)
    _check(ps, obj, -v, -om, POLY_TOL)


@pytest.mark.parametrize("k", [1e-9, 1e-4, 1e-2, 1.0, 1e3])
def test_ellipse_ratio_sweep(ps, k):
    obj = {"type": "ellipse", "a": 0.04, "b": 0.025}
    om = -1.1
    speed = abs(om) * 0.04 / k
    _check(ps, obj, speed * np.array([math.cos(2.0), math.sin(2.0)]), om, ELLIPSE_TOL)


def test_small_rotation_torque_sign(ps):
    """At |omega| R/|v| = 1e-4 the torque must have the sign of the reference
    (where a naive closed form gets it wrong) and agree to 1e-9 in the measure."""
    obj = CONTRACT_POLY
    sh = make_shape(obj)
    om = 1.0
    v = (om * sh.R / 1e-4) * np.array([0.6, 0.8])
    ref = brute_friction_integrals(obj, v, om)
    I1, I2 = ps.friction_integrals(obj, v, om)
    assert np.sign(float(I2)) == np.sign(ref[1])
    assert abs(float(I2) - ref[1]) <= POLY_TOL * sh.area * sh.R
