"""Brute-force support-friction integrals, by adaptive 2-D Gauss quadrature.

    I1 = integral over the object of vhat_p dA          (a 2-vector)
    I2 = integral over the object of p x vhat_p dA      (a scalar)

with v_p = v + omega x p, p measured from the centroid, everything in the
object's centroid frame.  This module is deliberately *not* the seed paper's
polar closed form: it integrates over two-dimensional patches (triangles
mapped from the unit square by the Duffy map, curved fans, polar rectangles,
an inscribed square plus a ring for the ellipse) with tensor Gauss-Legendre
rules and batch-adaptive bisection until two levels agree.

Numerical points:

* The integrand is written as vhat_p = u0 + delta_p with u0 = v/|v| (0 when
  v = 0).  The u0 part is integrated exactly (A u0 for I1; 0 for I2 because p
  is measured from the centroid), and delta_p is computed without
  cancellation, so that I2 keeps full relative accuracy when the
  instantaneous rotation centre c = (-v_y/omega, v_x/omega) is far away
  (|omega| R/|v| -> 0).
* The only singular point of the integrand is c, where the direction jumps.
  Patches that contain c, or lie close to it, are replaced by (signed) fans
  of triangles with apex c, and the Duffy collapse is put at c: in those
  coordinates the direction is smooth (constant along each ray).
* Two different decompositions are available (method "A" and "B"); the
  self-checks compare them.

Cost: ~5-100 ms per call.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from .shapes import EllipseShape, PolygonShape, make_shape

__all__ = ["brute_friction_integrals", "friction_integrals_shape", "irc"]


@cache
def _gl01(n):
    x, w = np.polynomial.legendre.leggauss(n)
    return (x + 1.0) / 2.0, w / 2.0


def _rot90(W):
    """J W, the counter-clockwise quarter turn of vectors in the last axis."""
    out = np.empty_like(W)
    out[..., 0] = -W[..., 1]
    out[..., 1] = W[..., 0]
    return out


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def irc(v, omega):
    """Instantaneous rotation centre (-v_y/omega, v_x/omega), or None if omega == 0."""
    if omega == 0:
        return None
    return np.array([-v[1] / omega, v[0] / omega])


class _Integrand:
    """delta_p = vhat_p - u0, evaluated robustly."""

    def __init__(self, v, omega, R=None):
        self.v = np.asarray(v, dtype=float).reshape(2)
        self.om = float(omega)
        self.R = R
        self.speed = math.hypot(self.v[0], self.v[1])
        self.u0 = self.v / self.speed if self.speed > 0 else np.zeros(2)
        self.sgn = 1.0 if self.om > 0 else (-1.0 if self.om < 0 else 0.0)
        self.c = irc(self.v, self.om)

    def delta(self, P, W):
        """P: points (..., 2) about the centroid.  W: p - c along the ray (any
        positive multiple) when known exactly, else None."""
        u0 = self.u0
        if W is not None and self.om != 0.0:
            n = np.hypot(W[..., 0], W[..., 1])
            n = np.where(n > 0, n, np.inf)
            vh = self.sgn * _rot90(W) / n[..., None]
            return vh - u0
        if self.speed == 0.0:
            if self.om == 0.0:
                return np.zeros_like(P)
            n = np.hypot(P[..., 0], P[..., 1])
            n = np.where(n > 0, n, np.inf)
            return self.sgn * _rot90(P) / n[..., None]
        if self.R is not None and abs(self.om) * self.R >= self.speed:
            # rotation centre within R of the centroid: no cancellation to fear,
            # and omega/|v| may be huge; normalise v + omega J p directly
            vp = self.v + self.om * _rot90(P)
            n = np.hypot(vp[..., 0], vp[..., 1])
            n = np.where(n > 0, n, np.inf)
            return vp / n[..., None] - u0
        # c far away: vhat = (u0 + e)/|u0 + e|, e = omega J p / |v|, without cancellation
        e = (self.om / self.speed) * _rot90(P)
        q = u0 + e
        nq = np.hypot(q[..., 0], q[..., 1])
        m1 = (2.0 * (e[..., 0] * u0[0] + e[..., 1] * u0[1]) + e[..., 0] ** 2 + e[..., 1] ** 2) / (
            nq + 1.0
        )  # |u0+e| - 1
        with np.errstate(invalid="ignore", divide="ignore"):
            d = (e - u0 * m1[..., None]) / nq[..., None]
        d = np.where((nq > 0)[..., None], d, -u0)
        return d


# ---------------------------------------------------------------------------
# patch families: map reference coords (X, Y) in a rectangle to body points
# ---------------------------------------------------------------------------


class _TriDuffy:
    """Triangle (P0, P1, P2), Duffy map collapsed at P0:
    p = P0 + X (P1 - P0) + X Y (P2 - P1), Jacobian X det(P1-P0, P2-P1).
    apex=True: P0 is the singular point c, the direction of p - c is that of
    (P1 - P0) + Y (P2 - P1), independent of X; the integrand is then a
    polynomial of degree <= 2 in X (3 Gauss points are exact) and only Y is
    refined."""

    def __init__(self, apex):
        self.apex = apex
        self.split = "y" if apex else "xy"
        self.rule = (3, 16) if apex else (10, 10)

    def map(self, prm, X, Y):
        P0, P1, P2 = prm[:, 0, None, :], prm[:, 1, None, :], prm[:, 2, None, :]
        D1 = P1 - P0
        D2 = P2 - P1
        dirn = D1 + Y[..., None] * D2
        P = P0 + X[..., None] * dirn
        det = _cross(D1[:, 0], D2[:, 0])[:, None]
        J = X * det
        return P, (dirn if self.apex else None), J


class _EllFanC:
    """Ellipse as the (signed) fan of curved triangles from the point c:
    p = c + X (beta(t) - c), t = Y; Jacobian X (beta - c) x beta'."""

    split = "y"
    rule = (3, 16)

    def __init__(self, a, b):
        self.a, self.b = a, b

    def map(self, prm, X, Y):
        c = prm[:, None, :]
        ct, st = np.cos(Y), np.sin(Y)
        beta = np.stack([self.a * ct, self.b * st], axis=-1)
        dbeta = np.stack([-self.a * st, self.b * ct], axis=-1)
        W = beta - c
        P = c + X[..., None] * W
        J = X * _cross(W, dbeta)
        return P, W, J


class _EllFanO:
    """Ellipse as the fan from its centre: p = X beta(t), t = Y; Jacobian X a b."""

    split = "xy"
    rule = (12, 12)

    def __init__(self, a, b):
        self.a, self.b = a, b

    def map(self, prm, X, Y):
        P = np.stack([self.a * X * np.cos(Y), self.b * X * np.sin(Y)], axis=-1)
        J = X * (self.a * self.b)
        return P, None, J


class _PolarDuffy:
    """Ellipse in disk-polar parameters (rho, phi) -> (a rho cos phi, b rho sin phi),
    a parameter-space triangle (S, Q1, Q2) Duffy-collapsed at S (the preimage
    of c or a point next to it).  Genuinely 2-D: the direction is not constant
    along X in these coordinates."""

    split = "xy"
    rule = (12, 12)

    def __init__(self, a, b, c):
        self.a, self.b, self.c = a, b, c

    def map(self, prm, X, Y):
        S, Q1, Q2 = prm[:, 0, None, :], prm[:, 1, None, :], prm[:, 2, None, :]
        D1 = Q1 - S
        D2 = Q2 - Q1
        rp = S + X[..., None] * (D1 + Y[..., None] * D2)
        rho, phi = rp[..., 0], rp[..., 1]
        P = np.stack([self.a * rho * np.cos(phi), self.b * rho * np.sin(phi)], axis=-1)
        det = _cross(D1[:, 0], D2[:, 0])[:, None]
        J = X * det * (self.a * self.b) * rho
        W = None if self.c is None else P - self.c
        return P, W, J


class _PolarRect:
    """Ellipse in disk-polar parameters, rho = X, phi = Y; Jacobian a b rho."""

    split = "xy"
    rule = (12, 12)

    def __init__(self, a, b):
        self.a, self.b = a, b

    def map(self, prm, X, Y):
        P = np.stack([self.a * X * np.cos(Y), self.b * X * np.sin(Y)], axis=-1)
        return P, None, (self.a * self.b) * X


class _Ring:
    """Unit disk minus the square [-1/2, 1/2]^2, mapped to the ellipse.
    phi = X (within one side of the square), lambda = Y in [0, 1]:
    r = (1 - lambda) sigma(phi) + lambda, sigma = 1/(2 max(|cos|, |sin|))."""

    split = "xy"
    rule = (12, 12)

    def __init__(self, a, b):
        self.a, self.b = a, b

    def map(self, prm, X, Y):
        ct, st = np.cos(X), np.sin(X)
        sig = 0.5 / np.maximum(np.abs(ct), np.abs(st))
        r = (1.0 - Y) * sig + Y
        P = np.stack([self.a * r * ct, self.b * r * st], axis=-1)
        J = (self.a * self.b) * r * (1.0 - sig)
        return P, None, J


# ---------------------------------------------------------------------------
# batch-adaptive driver
# ---------------------------------------------------------------------------


def _eval(fam, prm, rect, integ, nx, ny):
    gx, wx = _gl01(nx)
    gy, wy = _gl01(ny)
    x0, x1, y0, y1 = rect[:, 0:1], rect[:, 1:2], rect[:, 2:3], rect[:, 3:4]
    GX = np.repeat(gx, ny)[None, :]
    GY = np.tile(gy, nx)[None, :]
    WW = (np.repeat(wx, ny) * np.tile(wy, nx))[None, :]
    X = x0 + (x1 - x0) * GX
    Y = y0 + (y1 - y0) * GY
    w = WW * (x1 - x0) * (y1 - y0)
    P, W, J = fam.map(prm, X, Y)
    d = integ.delta(P, W)
    jw = J * w
    out = np.empty((len(rect), 3))
    out[:, 0] = np.sum(jw * d[..., 0], axis=1)
    out[:, 1] = np.sum(jw * d[..., 1], axis=1)
    out[:, 2] = np.sum(jw * _cross(P, d), axis=1)
    area = np.abs(np.sum(jw, axis=1))
    return out, area


def _adapt(fam, prm, rect, integ, R, tol, floor, stats, maxlev=64):
    """Batch-adaptive tensor Gauss.  Each rectangle is integrated with an
    (n, n) rule and with the rule refined in x alone and in y alone; the two
    differences estimate the error in each direction separately (so that a
    patch under-resolved across its width cannot pass by being bisected along
    its length).  Accepted: Q_x + Q_y - Q_lo.  Otherwise the rectangle is
    bisected along the direction(s) with the larger error."""
    total = np.zeros(3)
    prm = np.asarray(prm, float)
    rect = np.asarray(rect, float)
    nx, ny = fam.rule
    nx2, ny2 = (nx if fam.split == "y" else nx + nx // 2), ny + ny // 2
    lev = 0
    while len(rect):
        Qlo, area = _eval(fam, prm, rect, integ, nx, ny)
        Qy, _ = _eval(fam, prm, rect, integ, nx, ny2)
        ey = np.abs(Qy[:, 0] - Qlo[:, 0]) + np.abs(Qy[:, 1] - Qlo[:, 1]) + np.abs(Qy[:, 2] - Qlo[:, 2]) / R
        if fam.split == "y":
            Qx, ex = Qlo, np.zeros_like(ey)
        else:
            Qx, _ = _eval(fam, prm, rect, integ, nx2, ny)
            ex = np.abs(Qx[:, 0] - Qlo[:, 0]) + np.abs(Qx[:, 1] - Qlo[:, 1]) + np.abs(Qx[:, 2] - Qlo[:, 2]) / R
        err = ex + ey
        ok = err <= tol * area + floor
        lev += 1
        if lev >= maxlev:
            stats["unconverged"] += int(np.sum(~ok))
            ok[:] = True
        total += (Qx[ok] + Qy[ok] - Qlo[ok]).sum(axis=0)
        stats["elements"] += len(rect)
        stats["maxlev"] = max(stats["maxlev"], lev)
        stats["errsum"] += float(np.sum(err[ok]))
        bad = ~ok
        sx = (ex > 0.2 * err) & bad
        sy = (ey > 0.2 * err) & bad
        x0, x1, y0, y1 = rect.T
        xm, ym = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        ch, cp = [], []
        for sel, parts in (
            (sx & ~sy, ((x0, xm, y0, y1), (xm, x1, y0, y1))),
            (sy & ~sx, ((x0, x1, y0, ym), (x0, x1, ym, y1))),
            (sx & sy, ((x0, xm, y0, ym), (xm, x1, y0, ym), (x0, xm, ym, y1), (xm, x1, ym, y1))),
        ):
            if not np.any(sel):
                continue
            for q in parts:
                ch.append(np.stack([z[sel] for z in q], 1))
                cp.append(prm[sel])
        if not ch:
            break
        rect = np.concatenate(ch)
        prm = np.concatenate(cp)
    return total


# ---------------------------------------------------------------------------
# decompositions
# ---------------------------------------------------------------------------


def _apex_rects(c, A, B):
    """Initial rects for the apex triangle (c, A, B), split at the foot of the
    perpendicular from c onto AB (where the direction turns fastest)."""
    d = B - A
    L2 = d @ d
    eta0 = ((c - A) @ d) / L2 if L2 > 0 else 0.0
    if 1e-12 < eta0 < 1 - 1e-12:
        return [[0.0, 1.0, 0.0, eta0], [0.0, 1.0, eta0, 1.0]]
    return [[0.0, 1.0, 0.0, 1.0]]


def _seg_dist(c, A, B):
    d = B - A
    t = np.clip(((c - A) @ d) / (d @ d), 0.0, 1.0)
    q = A + t * d - c
    return math.hypot(q[0], q[1])


def _classify_triangles(tris, c, kappa=1.0):
    """Split triangle list into smooth ones and apex-fan triangles (c, Pi, Pj),
    signed, for those containing or near c."""
    smooth, apex, apex_rects = [], [], []
    for T in tris:
        if c is None:
            smooth.append(T)
            continue
        P0, P1, P2 = T
        area2 = _cross(P1 - P0, P2 - P0)
        sc = max(np.max(np.abs(T - c)), 1e-300)
        o = [_cross(T[(i + 1) % 3] - T[i], c - T[i]) * np.sign(area2) for i in range(3)]
        inside = all(oi >= -1e-13 * sc * sc for oi in o)
        near = inside
        if not inside:
            diam = max(np.hypot(*(P1 - P0)), np.hypot(*(P2 - P1)), np.hypot(*(P0 - P2)))
            dist = min(_seg_dist(c, T[i], T[(i + 1) % 3]) for i in range(3))
            near = dist <= kappa * diam
        if near:
            for i in range(3):
                A, B = T[i], T[(i + 1) % 3]
                if _cross(A - c, B - A) == 0.0:
                    continue
                for r in _apex_rects(c, A, B):
                    apex.append([c, A, B])
                    apex_rects.append(r)
        else:
            smooth.append(T)
    return smooth, apex, apex_rects


def _poly_parts(shape: PolygonShape, c, method):
    V = shape.vertices
    n = len(V)
    if method == "A":
        tris = list(shape.triangulate())
        return _classify_triangles(tris, c)
    # method B
    if c is not None and math.hypot(*c) <= 20.0 * shape.R:
        apex, rects = [], []
        for i in range(n):
            A, B = V[i], V[(i + 1) % n]
            if _cross(A - c, B - A) == 0.0:
                continue
            for r in _apex_rects(c, A, B):
                apex.append([c, A, B])
                rects.append(r)
        return [], apex, rects
    O = np.zeros(2)
    tris = [np.array([O, V[i], V[(i + 1) % n]]) for i in range(n) if _cross(V[i], V[(i + 1) % n]) != 0.0]
    return _classify_triangles(tris, c)


def _poly_integral(shape, integ, method, tol, floor, stats):
    c = integ.c
    smooth, apex, arects = _poly_parts(shape, c, method)
    tot = np.zeros(3)
    if smooth:
        sm = np.array(smooth)
        tot += _adapt(
            _TriDuffy(False), sm, np.tile([0.0, 1.0, 0.0, 1.0], (len(sm), 1)), integ, shape.R, tol, floor, stats
        )
    if apex:
        tot += _adapt(_TriDuffy(True), np.array(apex), np.array(arects), integ, shape.R, tol, floor, stats)
    return tot


def _closest_t(shape: EllipseShape, c):
    a, b = shape.a, shape.b
    t = np.linspace(0, 2 * np.pi, 721)
    d2 = (a * np.cos(t) - c[0]) ** 2 + (b * np.sin(t) - c[1]) ** 2
    t0 = t[np.argmin(d2)]
    for _ in range(30):  # Newton on d/dt |beta - c|^2 / 2
        ct, st = math.cos(t0), math.sin(t0)
        g = (a * ct - c[0]) * (-a * st) + (b * st - c[1]) * (b * ct)
        h = (a * st) ** 2 + (b * ct) ** 2 + (a * ct - c[0]) * (-a * ct) + (b * st - c[1]) * (-b * st)
        if h <= 0:
            break
        dt = g / h
        t0 -= dt
        if abs(dt) < 1e-16:
            break
    return t0


def _ell_integral(shape: EllipseShape, integ, method, tol, floor, stats):
    a, b, R = shape.a, shape.b, shape.R
    c = integ.c
    if method == "A":
        if c is not None and math.hypot(*c) <= 4.0 * R:
            t0 = _closest_t(shape, c)
            brk = t0 + np.linspace(0, 2 * np.pi, 9)
            rect = np.array([[0.0, 1.0, brk[i], brk[i + 1]] for i in range(8)])
            prm = np.tile(c, (8, 1))
            return _adapt(_EllFanC(a, b), prm, rect, integ, R, tol, floor, stats)
        brk = np.linspace(0, 2 * np.pi, 9)
        rect = np.array([[0.0, 1.0, brk[i], brk[i + 1]] for i in range(8)])
        return _adapt(_EllFanO(a, b), np.zeros((8, 1)), rect, integ, R, tol, floor, stats)
    # method B: disk-polar parameters with the Duffy collapse at c's preimage,
    # or an inscribed square plus a ring when c is near the centre
    if c is None:
        rho_c = np.inf
    else:
        cd = np.array([c[0] / a, c[1] / b])
        rho_c = math.hypot(cd[0], cd[1])
    if rho_c > 1.0:
        # c outside: no singular point in the domain; the quadtree refines
        # towards c's nearest boundary point (a point, not a line)
        phi0 = 0.0 if c is None else math.atan2(cd[1], cd[0])
        brk = phi0 + np.linspace(0, 2 * np.pi, 5)
        rect = np.array([[x0, x1, brk[i], brk[i + 1]] for i in range(4) for (x0, x1) in ((0, 0.5), (0.5, 1))])
        return _adapt(_PolarRect(a, b), np.zeros((len(rect), 1)), rect, integ, R, tol, floor, stats)
    if rho_c >= 0.25:
        # a small box around c' (touching the rim when c' is close to it),
        # Duffy-collapsed at c'; the rest as a grid of polar rectangles
        phi_c = math.atan2(cd[1], cd[0])
        rs = min(rho_c, 1.0)
        h = min(1.0 - rs, 0.2)
        if h <= 0.0:
            h = 0.1
        hp = h / rs
        r_lo, r_hi = rs - h, min(rs + h, 1.0)
        box = [np.array(q) for q in ((r_lo, phi_c - hp), (r_hi, phi_c - hp), (r_hi, phi_c + hp), (r_lo, phi_c + hp))]
        S = np.array([rs, phi_c])
        tris = []
        for i in range(4):
            C1, C2 = box[i], box[(i + 1) % 4]
            if _cross(C1 - S, C2 - C1) > 1e-15:
                tris.append([S, C1, C2])
        tot = _adapt(
            _PolarDuffy(a, b, c),
            np.array(tris),
            np.tile([0.0, 1.0, 0.0, 1.0], (len(tris), 1)),
            integ,
            R,
            tol,
            floor,
            stats,
        )
        rb = [0.0, r_lo, r_hi, 1.0]
        pb = [phi_c - np.pi, phi_c - hp, phi_c + hp, phi_c + np.pi]
        rect = [
            [rb[i], rb[i + 1], pb[j], pb[j + 1]]
            for i in range(3)
            for j in range(3)
            if rb[i + 1] > rb[i] and not (i == 1 and j == 1)
        ]
        tot += _adapt(_PolarRect(a, b), np.zeros((len(rect), 1)), np.array(rect), integ, R, tol, floor, stats)
        return tot
    # c' well inside: square [-1/2,1/2]^2 (a parallelogram -> polygon engine) + ring
    sq = PolygonShape.__new__(PolygonShape)
    sq.vertices = np.array([[0.5 * a, -0.5 * b], [0.5 * a, 0.5 * b], [-0.5 * a, 0.5 * b], [-0.5 * a, -0.5 * b]])
    sq.R = R
    sq.n = 4
    sq.triangulate = lambda: np.array([sq.vertices[[0, 1, 2]], sq.vertices[[0, 2, 3]]])
    tot = _poly_integral(sq, integ, "A", tol, floor, stats)
    q = np.pi / 4
    rect = []
    for k in range(4):
        lo, hi = -q + k * np.pi / 2, q + k * np.pi / 2
        mid = 0.5 * (lo + hi)
        rect += [[lo, mid, 0.0, 1.0], [mid, hi, 0.0, 1.0]]
    rect = np.array(rect)
    tot += _adapt(_Ring(a, b), np.zeros((len(rect), 1)), rect, integ, R, tol, floor, stats)
    return tot


def friction_integrals_shape(shape, v, omega, *, method="A", tol=1e-14, return_stats=False):
    integ = _Integrand(v, omega, shape.R)
    stats = {"elements": 0, "maxlev": 0, "unconverged": 0, "errsum": 0.0}
    floor = 1e-19 * shape.area
    if integ.speed == 0.0 and integ.om == 0.0:
        raise ValueError("v and omega both zero: direction field undefined")
    if isinstance(shape, PolygonShape):
        tot = _poly_integral(shape, integ, method, tol, floor, stats)
    else:
        tot = _ell_integral(shape, integ, method, tol, floor, stats)
    I1 = shape.area * integ.u0 + tot[:2]
    I2 = float(tot[2])
    if return_stats:
        return I1, I2, stats
    return I1, I2


def brute_friction_integrals(obj: dict, v, omega, *, method="A", tol=1e-14):
    """I1 (shape (2,)), I2 for a contract `object` dict, centroid-frame v, omega."""
    shape = make_shape(obj)
    return friction_integrals_shape(shape, v, omega, method=method, tol=tol)
