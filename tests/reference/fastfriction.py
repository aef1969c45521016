"""Cheaper support-friction integrals for the reference simulator.

Checked against :mod:`reference.friction` (the brute force) in the
self-checks (agreement ~1e-15 in |dI1|/A + |dI2|/(A R)).

* polygon, rotation centre c within 10 R of the centroid: the signed fan of
  triangles (c, p_i, p_{i+1}) over the edges, each integrated in closed form
  (my own elementary antiderivatives of w/|w| and |w| along the edge);
* polygon, c farther (or omega = 0): a fixed 10 x 10 Duffy-Gauss rule on an
  ear-clip triangulation, with vhat = u0 + delta computed without
  cancellation (the integrand is analytic there);
* ellipse: the adaptive brute force (method A) at tol 1e-13.
"""

from __future__ import annotations

import math

import numpy as np

from . import friction as _bf
from .shapes import EllipseShape, PolygonShape


def _asinh_ratio(tau, h):
    """h * asinh(tau/|h|), with the limit 0 at h = 0."""
    ah = np.abs(h)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = h * np.arcsinh(tau / ah)
    return np.where(ah > 0, r, 0.0)


class PolygonFriction:
    def __init__(self, shape: PolygonShape):
        self.shape = shape
        V = shape.vertices
        self.A = V
        self.B = np.roll(V, -1, axis=0)
        d = self.B - self.A
        self.L = np.hypot(d[:, 0], d[:, 1])
        self.e = d / self.L[:, None]
        self.n = np.stack([-self.e[:, 1], self.e[:, 0]], 1)  # J e
        tris = shape.triangulate()
        gx, wx = _bf._gl01(10)
        X = np.repeat(gx, 10)
        Y = np.tile(gx, 10)
        W = np.repeat(wx, 10) * np.tile(wx, 10)
        P0, P1, P2 = tris[:, 0, None, :], tris[:, 1, None, :], tris[:, 2, None, :]
        P = P0 + X[None, :, None] * (P1 - P0) + (X * Y)[None, :, None] * (P2 - P1)
        det = (P1 - P0)[:, 0, 0] * (P2 - P1)[:, 0, 1] - (P1 - P0)[:, 0, 1] * (P2 - P1)[:, 0, 0]
        self.gP = P.reshape(-1, 2)
        self.gW = (det[:, None] * X[None, :] * W[None, :]).reshape(-1)

    def __call__(self, v, omega):
        sh = self.shape
        v = np.asarray(v, float)
        speed = math.hypot(v[0], v[1])
        if omega == 0.0:
            if speed == 0.0:
                raise ValueError("v and omega both zero")
            return sh.area * v / speed, 0.0
        c = np.array([-v[1] / omega, v[0] / omega])
        if math.hypot(c[0], c[1]) > 10.0 * sh.R:
            integ = _bf._Integrand(v, omega, sh.R)
            d = integ.delta(self.gP, None)
            I1 = sh.area * integ.u0 + (self.gW[:, None] * d).sum(axis=0)
            I2 = float(np.sum(self.gW * (self.gP[:, 0] * d[:, 1] - self.gP[:, 1] * d[:, 0])))
            return I1, I2
        s = 1.0 if omega > 0 else -1.0
        Ac = self.A - c
        tau0 = np.einsum("ij,ij->i", Ac, self.e)
        tau1 = tau0 + self.L
        h = np.einsum("ij,ij->i", Ac, self.n)
        D = -self.L * h  # (A - c) x (B - A)
        r0 = np.hypot(tau0, h)
        r1 = np.hypot(tau1, h)
        ash = _asinh_ratio(tau1, h) - _asinh_ratio(tau0, h)
        # integral_0^1 w/|w| d eta and integral_0^1 |w| d eta
        What = (self.e * (r1 - r0)[:, None] + self.n * ash[:, None]) / self.L[:, None]
        Wabs = 0.5 * ((tau1 * r1 - tau0 * r0) + h * ash) / self.L
        S1 = np.sum((0.5 * D)[:, None] * What, axis=0)  # int over fan of w-hat
        I1 = s * np.array([-S1[1], S1[0]])
        I2 = s * float(np.sum(D * (0.5 * (What @ c) + Wabs / 3.0)))
        return I1, I2


class EllipseFriction:
    def __init__(self, shape: EllipseShape):
        self.shape = shape

    def __call__(self, v, omega):
        return _bf.friction_integrals_shape(self.shape, v, omega, method="A", tol=1e-13)


def make_friction(shape):
    if isinstance(shape, PolygonShape):
        return PolygonFriction(shape)
    return EllipseFriction(shape)
