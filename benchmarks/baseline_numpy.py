"""A plain numpy/scipy implementation of the disk-polygon push, as a user
would write it without pushsense: the baseline of benchmarks/bench_simulate.py.

It implements, independently of pushsense's code, the same equations:

* the disk-polygon system (24)-(25) of the seed paper
  (/work/shared/seed/pose-and-motion-from-contact.txt, Section 3.2), with
  `u` the polar angle of the contact on the disk (so `u_dot = omega`,
  `T = (-sin u, cos u)`, `N = -(cos u, sin u)`), `h` the height of the
  contact edge above the centroid, `rho` the radius of gyration, `A` the
  area, and `(mu g / (A s)) T.Gamma` evaluated as `(mu g / A) T.R I1`
  (since `T.Gamma = s T.R I1`, regular at `s = 0`);
* the support-friction integrals `I1 = ∫ vhat_p dA`, `I2 = ∫ p x vhat_p dA`
  of eq (18), body frame, `p` from the centroid;
* the start from rest (Section 2.3): at `t = 0` the friction on each element
  opposes that element's acceleration, so `I1`, `I2` are evaluated at the
  unknown accelerations `(v_dot, omega_dot)` (they are homogeneous of degree
  0); the fixed point `q = G(q)` is solved with `scipy.optimize.fsolve` from
  the frictionless accelerations;
* time integration with `scipy.integrate.solve_ivp` (RK45 or DOP853), one
  call per piece of constant finger acceleration, sampled at `k / sample_rate`.

State: `y = (u, s, theta, x, y, omega, v_x, v_y)` (world frame; `theta` and
the position only follow the velocities, they do not feed back).

Friction integrals, how and how accurate
----------------------------------------
Vectorised over the edges:

* i.r.c. near (`|c| <= KAPPA R`, `c = (-v_y/omega, v_x/omega)` the
  instantaneous rotation centre in the body frame, `R` the largest vertex
  distance from the centroid): the closed form of (18) about the i.r.c.
  With `q = p - c` and `vhat_p = sign(omega) perp(q)/|q|`,
  `I1 = sign perp(J1)`, `I2 = sign (J0 + c.J1)`, `J0 = ∫|q| dA`,
  `J1 = ∫ q/|q| dA`, summed over the signed triangles `(c, a, b)` of the
  edges `a -> b`: with `d = (a - c) x e` (edge unit direction `e`, normal
  `m = (e_y, -e_x)`), `t` the coordinate along the edge and
  `As = asinh(t_b/|d|) - asinh(t_a/|d|)`,
  `J0 += d/6 (t_b|b| - t_a|a| + d^2 As)`, `J1 += d/2 (e (|b| - |a|) + m d As)`.
  Exact up to rounding; rounding grows like `eps (|c|/R)^2` (the triangles
  about a far i.r.c. cancel), about 1e-14 relative at `KAPPA = 5`.
* i.r.c. far (`|c| > KAPPA R`, including pure translation): a fixed tensor
  Gauss-Legendre rule, `FAR_RULE = (8, 8)` points on each triangle
  (centroid, a, b) of the fan from the centroid (Duffy-collapsed at the
  centroid). The integrand is analytic on the body there; the error falls
  like `(2 KAPPA)^(-2n)`, about 1e-15 of `A` (checked against
  pushsense and against tests/reference's adaptive brute force in
  `check_friction` below).

Run `python3 benchmarks/baseline_numpy.py` for the self-checks: friction
integrals against `ps.friction_integrals` and the brute-force reference, and
the push against `ps.simulate`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

KAPPA = 5.0
FAR_RULE = (8, 8)

HERE = Path(__file__).resolve().parent
PUSH7 = HERE / "push7.json"


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _perp(a):
    return np.stack([-a[..., 1], a[..., 0]], axis=-1)


def _rot(theta, a):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * a[0] - s * a[1], s * a[0] + c * a[1]])


class Polygon:
    """A simple CCW polygon of uniform pressure, re-expressed about its
    centroid (same axes)."""

    def __init__(self, vertices):
        P = np.asarray(vertices, dtype=float)
        Q = np.roll(P, -1, axis=0)
        w = _cross(P, Q)
        A = 0.5 * w.sum()
        if A <= 0:
            raise ValueError("vertices must be counter-clockwise")
        cen = ((P + Q) * w[:, None]).sum(axis=0) / (6.0 * A)
        self.centroid = cen
        self.V = P - cen
        V, W = self.V, np.roll(self.V, -1, axis=0)
        w = _cross(V, W)
        # Polar moment about the centroid: sum over triangles (0, a, b).
        J = (w * ((V * V).sum(1) + (V * W).sum(1) + (W * W).sum(1))).sum() / 12.0
        self.area = A
        self.rho2 = J / A
        self.R = np.hypot(V[:, 0], V[:, 1]).max()
        D = W - V
        self.len = np.hypot(D[:, 0], D[:, 1])
        self.e = D / self.len[:, None]
        self.m = np.stack([self.e[:, 1], -self.e[:, 0]], axis=1)  # outward normal
        self.h = (self.m * V).sum(1)  # height of each edge above the centroid
        # Far rule: fan of triangles (0, a, b), p = s (a + t (b - a)),
        # dA = s (a x b) ds dt.
        ns, nt = FAR_RULE
        xs, ws = np.polynomial.legendre.leggauss(ns)
        xt, wt = np.polynomial.legendre.leggauss(nt)
        xs, ws, xt, wt = (xs + 1) / 2, ws / 2, (xt + 1) / 2, wt / 2
        S, T = np.meshgrid(xs, xt, indexing="ij")
        WS = np.outer(ws, wt)
        pts = (V[:, None, None, :] + T[None, :, :, None] * D[:, None, None, :]) * S[None, :, :, None]
        wts = WS[None] * S[None] * w[:, None, None]
        self.far_p = pts.reshape(-1, 2)
        self.far_w = wts.reshape(-1)

    # -- eq (18) -----------------------------------------------------------
    def friction_integrals(self, v, omega):
        """`(I1, I2)` for body-frame centroid velocity `v`, angular velocity
        `omega`; zeros at rest."""
        v = np.asarray(v, dtype=float)
        sp = math.hypot(v[0], v[1])
        if sp == 0.0 and omega == 0.0:
            return np.zeros(2), 0.0
        if omega == 0.0:
            return self.area * v / sp, 0.0  # eq (16)
        c = np.array([-v[1] / omega, v[0] / omega])
        sgn = 1.0 if omega > 0 else -1.0
        if math.hypot(c[0], c[1]) <= KAPPA * self.R:
            return self._about_irc(c, sgn)
        vp = v[None, :] + omega * _perp(self.far_p)
        vh = vp / np.hypot(vp[:, 0], vp[:, 1])[:, None]
        I1 = self.far_w @ vh
        I2 = self.far_w @ _cross(self.far_p, vh)
        return I1, float(I2)

    def _about_irc(self, c, sgn):
        a = self.V - c
        e, m, L = self.e, self.m, self.len
        d = _cross(a, e)
        ta = (a * e).sum(1)
        tb = ta + L
        na = np.hypot(ta, d)
        nb = np.hypot(tb, d)
        ok = np.abs(d) > 1e-300
        ad = np.where(ok, np.abs(d), 1.0)
        As = np.where(ok, np.arcsinh(tb / ad) - np.arcsinh(ta / ad), 0.0)
        J0 = (d / 6.0 * (tb * nb - ta * na + d * d * As)).sum()
        J1 = ((0.5 * d)[:, None] * (e * (nb - na)[:, None] + m * (d * As)[:, None])).sum(0)
        I1 = sgn * np.array([-J1[1], J1[0]])
        I2 = sgn * (J0 + c @ J1)
        return I1, float(I2)


class DiskPolygonPush:
    """The disk-polygon system (24)-(25) for one scenario dict (contract
    format: disk finger, polygon object, frictionless finger contact)."""

    def __init__(self, sc):
        if sc["finger"]["type"] != "disk" or sc["object"]["type"] != "polygon":
            raise ValueError("the baseline handles a disk finger and a polygon object only")
        if sc.get("contact_friction", 0.0) != 0.0:
            raise ValueError("the baseline handles frictionless finger contact only")
        self.r = float(sc["finger"]["radius"])
        self.poly = Polygon(sc["object"]["vertices"])
        self.mu = float(sc.get("support_friction", 0.0))
        self.g = float(sc.get("gravity", 9.81))
        self.k = self.mu * self.g / self.poly.area  # mu g / A
        ct = sc["contact"]
        self.edge = int(ct["edge"])
        self.h = float(self.poly.h[self.edge])
        self.vf0 = np.asarray(sc.get("finger_velocity", [0.0, 0.0]), dtype=float)
        self.pieces = [(float(p["duration"]), np.asarray(p["acceleration"], dtype=float)) for p in sc["finger_motion"]]
        self.duration = float(sc["duration"])
        self.rate = float(sc.get("sample_rate", 100))
        ov = sc.get("object_velocity") or {}
        self.y0 = self.initial_state(
            float(ct["s"]), float(ct["u"]), float(ov.get("omega", 0.0)), float(ov.get("v_t", 0.0))
        )
        self.nfev = 0
        self._rest = None

    def initial_state(self, s, u, omega, v_t):
        P = self.poly
        n_e = P.m[self.edge]
        # The edge's outward normal, turned by theta, is the finger's N.
        theta = u + math.pi - math.atan2(n_e[1], n_e[0])
        pc = self.h * n_e + s * P.e[self.edge]  # body-frame contact point
        contact = self.r * np.array([math.cos(u), math.sin(u)])  # finger centre at the origin
        x = contact - _rot(theta, pc)
        T = np.array([-math.sin(u), math.cos(u)])
        N = -np.array([math.cos(u), math.sin(u)])
        v_n = self.vf0 @ N + s * omega  # v_N = v_FN + s omega
        v = v_t * T + v_n * N
        return np.array([u, s, theta, x[0], x[1], omega, v[0], v[1]])

    # -- (24) with the friction terms given -----------------------------------
    def _accel(self, u, s, omega, v, vf, af, f1, i2):
        """`(omega_dot, v_dot)` of (24), `f1 = (mu g / A) R I1`,
        `i2 = (mu g / A) I2`."""
        T = np.array([-math.sin(u), math.cos(u)])
        N = np.array([-math.cos(u), -math.sin(u)])
        rh = self.r + self.h
        rho2 = self.poly.rho2
        D = s * s + rho2
        tv = T @ (v - vf)
        txa = T[0] * af[1] - T[1] * af[0]
        txf = T[0] * f1[1] - T[1] * f1[0]
        # T x Gamma = s T x R I1 + I2 (T x N = 1); N.Gamma = s N.R I1 + I2.
        wdot = s / D * (omega * omega * rh - 2.0 * omega * tv - txa) - (s * txf + i2) / D
        vdot = (
            (rho2 / D * (N @ af - omega * omega * rh + 2.0 * omega * tv)) * N
            - (T @ f1) * T
            - (s / D * (s * (N @ f1) + i2)) * N
        )
        return wdot, vdot

    def _friction(self, theta, v, omega):
        I1, I2 = self.poly.friction_integrals(_rot(-theta, v), omega)
        return self.k * _rot(theta, I1), self.k * I2

    def _rest_accel(self, y, vf, af):
        """Section 2.3: accelerations at the start from rest, the fixed point
        q = G(q), q = (v_dot, omega_dot R)."""
        u, s, theta = y[0], y[1], y[2]
        R = self.poly.R
        z = np.zeros(2)

        def G(q):
            vd, wd = q[:2], q[2] / R
            f1, i2 = self._friction(theta, vd, wd)
            wdot, vdot = self._accel(u, s, 0.0, z, vf, af, f1, i2)
            return np.array([vdot[0], vdot[1], wdot * R])

        q0 = G(np.zeros(3))  # frictionless start (the integrals are zero at q = 0)
        q, info, ier, msg = fsolve(lambda q: q - G(q), q0, xtol=1e-14, full_output=True)
        # fsolve may stop short of xtol ("no further improvement"): accept a
        # residual at rounding level.
        if np.abs(info["fvec"]).max() > 1e-12 * np.abs(q0).max():
            raise RuntimeError(f"initial motion: {msg}")
        return q[2] / R, q[:2]

    def rhs(self, t, y, vf0, af, t0):
        self.nfev += 1
        u, s, theta, _, _, omega, vx, vy = y
        v = np.array([vx, vy])
        vf = vf0 + af * (t - t0)
        if omega == 0.0 and vx == 0.0 and vy == 0.0:
            if self._rest is None or not np.array_equal(self._rest[0], y):
                self._rest = (y.copy(), self._rest_accel(y, vf, af))
            wdot, vdot = self._rest[1]
        else:
            f1, i2 = self._friction(theta, v, omega)
            wdot, vdot = self._accel(u, s, omega, v, vf, af, f1, i2)
        T = np.array([-math.sin(u), math.cos(u)])
        sdot = T @ (v - vf) - omega * (self.r + self.h)
        return np.array([omega, sdot, omega, vx, vy, wdot, vdot[0], vdot[1]])

    def simulate(self, method="DOP853", rtol=1e-10, atol=1e-13):
        """Samples `t, y` (rows: u, s, theta, x, y, omega, vx, vy) at
        k / sample_rate, 0 <= t <= duration, and the number of RHS calls."""
        self.nfev = 0
        n = int(math.floor(self.duration * self.rate * (1 + 1e-12))) + 1
        ts = np.arange(n) / self.rate
        out = np.empty((8, n))
        y, t0, vf0 = self.y0.copy(), 0.0, self.vf0.copy()
        pieces = list(self.pieces)
        if sum(d for d, _ in pieces) < self.duration:
            pieces.append((self.duration - sum(d for d, _ in pieces), np.zeros(2)))
        done = 0
        for dur, af in pieces:
            t1 = min(t0 + dur, self.duration)
            if t1 <= t0:
                break
            last = t1 >= self.duration
            rest = ts[done:]
            sel = rest[rest <= t1] if last else rest[rest < t1]
            # Always evaluate at t1 too: the next piece starts from there.
            te = sel if (len(sel) and sel[-1] == t1) else np.append(sel, t1)
            sol = solve_ivp(self.rhs, (t0, t1), y, method=method, rtol=rtol, atol=atol, t_eval=te, args=(vf0, af, t0))
            if not sol.success:
                raise RuntimeError(sol.message)
            out[:, done : done + len(sel)] = sol.y[:, : len(sel)]
            done += len(sel)
            y, vf0, t0 = sol.y[:, -1], vf0 + af * (t1 - t0), t1
        return ts[:done], out[:, :done], self.nfev


def simulate(sc, method="DOP853", rtol=1e-10, atol=1e-13):
    """Convenience: `(t, Y, nfev)` for a scenario dict or path; the rows of
    `Y` are u, s, theta, x, y, omega, v_x, v_y at the sample times `t`."""
    if not isinstance(sc, dict):
        sc = json.loads(Path(sc).read_text())
    p = DiskPolygonPush(sc)
    t, Y, nfev = p.simulate(method, rtol, atol)
    return t, Y, nfev


# ---------------------------------------------------------------------------
# self-checks
# ---------------------------------------------------------------------------


def check_friction(verbose=True):
    """Max error of the baseline's I1, I2 against ps.friction_integrals (and
    the adaptive brute force of tests/reference when importable), measured as
    |dI1|/A + |dI2|/(A R), over near and far i.r.c."""
    import pushsense as ps

    sc = json.loads(PUSH7.read_text())
    obj = sc["object"]
    P = Polygon(obj["vertices"])
    rng = np.random.default_rng(1)
    worst = 0.0
    worst_brute = None
    try:
        import sys

        sys.path.insert(0, str(HERE.parent))
        from tests.reference.friction import brute_friction_integrals  # type: ignore
    except Exception:  # pragma: no cover - optional
        brute_friction_integrals = None
    cases = []
    for ratio in [0.0, 0.3, 1.0, 3.0, 4.99, 5.01, 10.0, 1e2, 1e4, 1e8]:
        for _ in range(5):
            ang = rng.uniform(-np.pi, np.pi)
            v = np.array([math.cos(ang), math.sin(ang)])
            om = rng.choice([-1, 1]) / (ratio * P.R) if ratio > 0 else 0.0
            if ratio == 0.0:
                v, om = np.zeros(2), rng.choice([-1.0, 1.0])
            cases.append((v, om))
    for v, om in cases:
        I1, I2 = P.friction_integrals(v, om)
        J1, J2 = ps.friction_integrals(obj, list(v), float(om))
        err = np.abs(I1 - J1).sum() / P.area + abs(I2 - J2) / (P.area * P.R)
        worst = max(worst, err)
    if brute_friction_integrals is not None:
        worst_brute = 0.0
        for v, om in cases[::7]:
            I1, I2 = P.friction_integrals(v, om)
            B1, B2 = brute_friction_integrals(obj, v, om)
            worst_brute = max(worst_brute, np.abs(I1 - B1).sum() / P.area + abs(I2 - B2) / (P.area * P.R))
    if verbose:
        print(
            f"friction integrals, 7-gon, {len(cases)} states: max |dI1|/A + |dI2|/(A R) vs pushsense = {worst:.2e}"
            + (f", vs brute force = {worst_brute:.2e}" if worst_brute is not None else "")
        )
    return worst, worst_brute


def check_push(verbose=True):
    """The baseline at its tightest (DOP853, rtol 1e-13) against ps.simulate
    at its tightest (dopri5 rtol 1e-13): max abs difference over the samples,
    for the benchmark push and two of the examples (one starts moving, with
    two pieces of finger motion). theta is compared modulo 2 pi."""
    import pushsense as ps

    names = ["u", "s", "theta", "x", "y", "omega", "vx", "vy"]
    out = {}
    for path in [PUSH7, HERE.parent / "examples" / "disk_polygon.json", HERE.parent / "examples" / "midpush.json"]:
        sc = json.loads(path.read_text())
        ref = ps.simulate(dict(sc, integrator={"method": "dopri5", "rtol": 1e-13, "atol": 1e-16}))
        t, Y, nfev = simulate(sc, "DOP853", 1e-13, 1e-16)
        errs = {}
        for i, k in enumerate(names):
            d = Y[i] - getattr(ref, k)
            if k == "theta":
                d = (d + np.pi) % (2 * np.pi) - np.pi
            errs[k] = float(np.abs(d).max())
        out[path.name] = errs
        if verbose:
            print(
                f"{path.name}: baseline DOP853 rtol 1e-13 ({nfev} RHS) vs ps.simulate dopri5 rtol 1e-13, max |diff|: "
                + ", ".join(f"{k} {v:.1e}" for k, v in errs.items())
            )
    return out


if __name__ == "__main__":
    check_friction()
    check_push()
