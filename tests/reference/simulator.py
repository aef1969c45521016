"""Reference simulator: Newton-Euler with a Lagrange multiplier on a gap.

State q = (x, y, theta) of the object's centroid frame (world), qdot =
(vx, vy, omega).  The finger translates with known f(t), v_F(t), a_F(t).  The
finger contact force is lambda * grad(phi), with phi(X - f, theta) a signed
distance built from support functions (see :mod:`reference.gap`), imposed at
the acceleration level with Baumgarte terms,

    phi_ddot + 2 k phi_dot + k^2 phi = 0,   phi_ddot = grad phi . (d_ddot, alpha)
                                                     + zdot^T Hess(phi) zdot,

which on the exact solution (phi = phi_dot = 0) changes nothing and damps the
drift.  Support friction: force -mu (m/A) g R I1, torque -mu (m/A) g I2, with
I1, I2 at the body-frame velocity (:mod:`reference.fastfriction`, checked
against the brute force).  At rest the friction direction at each point is
that of its acceleration: the accelerations are then the fixed point
(A, alpha) = N(friction(R^T A, alpha)), solved by fsolve.  The contact
coordinates u, s are recovered from the pose (support points / projection on
the contact edge), never integrated.

Nothing here uses the seed paper's eqs 7-10.  Integration: DOP853 at rtol
1e-12, atol 1e-14 (configurable), restarted at every output time and at every
change of finger acceleration.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from . import gap as G
from .fastfriction import make_friction
from .shapes import EllipseShape, PolygonShape, make_shape

TWO_PI = 2.0 * math.pi


def _rot(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s], [s, c]])


def _J(v):
    return np.array([-v[1], v[0]])


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _wrap(a):
    """to (-pi, pi]"""
    a = np.asarray(a, float)
    w = np.mod(a + math.pi, TWO_PI) - math.pi
    return np.where(w == -math.pi, math.pi, w)


# ---------------------------------------------------------------------------
# fingers
# ---------------------------------------------------------------------------


class Finger:
    def __init__(self, spec):
        self.kind = spec["type"]
        if self.kind == "disk":
            self.r = float(spec["radius"])
        elif self.kind == "ellipse":
            self.a = float(spec["a"])
            self.b = float(spec["b"])
            self.angle = float(spec.get("angle", 0.0))
            self.Q = G.ellipse_Q(self.a, self.b, self.angle)
        elif self.kind == "line":
            n = np.asarray(spec["normal"], float)
            self.n = n / np.linalg.norm(n)
            self.t = _J(self.n)
        else:
            raise ValueError(f"finger type {self.kind!r}")

    def point_normal(self, u):
        """Contact point (relative to the finger reference) and outward unit
        normal, from the contract's coordinate u."""
        if self.kind == "disk":
            e = np.array([math.cos(u), math.sin(u)])
            return self.r * e, e
        if self.kind == "ellipse":
            e = np.array([math.cos(u), math.sin(u)])
            eb = _rot(-self.angle) @ e
            rad = 1.0 / math.sqrt((eb[0] / self.a) ** 2 + (eb[1] / self.b) ** 2)
            pb = rad * eb
            nb = np.array([pb[0] / self.a**2, pb[1] / self.b**2])
            n = _rot(self.angle) @ nb
            return rad * e, n / np.linalg.norm(n)
        return u * self.t, self.n.copy()

    def support_point(self, n):
        if self.kind == "disk":
            return self.r * n
        if self.kind == "ellipse":
            return G.support_grad(n, self.Q)
        raise ValueError("line finger has no unique support point")

    def u_of(self, p):
        if self.kind == "line":
            return float(p @ self.t)
        return float(math.atan2(p[1], p[0]))


# ---------------------------------------------------------------------------
# object contact features
# ---------------------------------------------------------------------------


def _obj_point_normal(shape, edge, s):
    if isinstance(shape, PolygonShape):
        p0, p1, t, n, foot = shape.edge(edge)
        return foot + s * t, n
    p = np.array([shape.a * math.cos(s), shape.b * math.sin(s)])
    n = np.array([math.cos(s) / shape.a, math.sin(s) / shape.b])
    return p, n / np.linalg.norm(n)


class Contact:
    """phi, grad, Hessian in z = (d_x, d_y, theta), plus u, s recovery."""

    def __init__(self, finger: Finger, shape, edge):
        self.finger = finger
        self.shape = shape
        self.edge = edge
        if isinstance(shape, PolygonShape):
            if finger.kind == "line":
                raise ValueError("line finger / polygon not supported by the reference")
            self.kind = "edge"
            p0, p1, t, n, foot = shape.edge(edge)
            self.p0, self.tb, self.nb, self.foot = p0, t, n, foot
            self.f = G.polygon_edge_funcs(finger.kind)
            if finger.kind == "disk":
                self.fp = (finger.r,)
            else:
                self.fp = (finger.a, finger.b, finger.angle)
        else:
            if finger.kind == "line":
                self.kind = "line_ell"
                self.f = G.line_ellipse_funcs()
            elif finger.kind == "ellipse":
                self.kind = "ell_ell"
                self.f, self.fpsi = G.ellipse_ellipse_funcs()
                self.psi = None
            else:
                # a disk is an ellipse with equal axes
                self.kind = "ell_ell"
                self.f, self.fpsi = G.ellipse_ellipse_funcs()
                self.psi = None
                finger.a = finger.b = finger.r
                finger.angle = 0.0
                finger.Q = G.ellipse_Q(finger.r, finger.r, 0.0)

    def _eeargs(self, d, th, ps):
        sh, fi = self.shape, self.finger
        return (d[0], d[1], th, ps, sh.a, sh.b, fi.a, fi.b, fi.angle)

    def solve_psi(self, d, th, psi0=None):
        """The maximising separating direction psi*: Newton from the previous
        value while G_psipsi < 0, else a global scan over the circle first."""
        ps = self.psi if psi0 is None else psi0
        for attempt in range(2):
            if ps is None or attempt == 1:
                grid = np.linspace(-math.pi, math.pi, 721)
                vals = [self.f(*self._eeargs(d, th, q))[0] for q in grid]
                ps = float(grid[int(np.argmax(vals))])
            ok = False
            for _ in range(60):
                gp, gpp = self.fpsi(*self._eeargs(d, th, ps))
                if not gpp < 0:
                    break
                step = gp / gpp
                if abs(step) > 0.5:
                    step = math.copysign(0.5, step)
                ps -= step
                if abs(step) < 1e-15:
                    ok = True
                    break
            if ok:
                gp, gpp = self.fpsi(*self._eeargs(d, th, ps))
                if gpp < 0 and abs(gp) < 1e-13:
                    break
        else:
            raise RuntimeError("separating direction not found")
        self.psi = ps
        return ps

    def eval(self, d, th):
        if self.kind == "edge":
            phi, g, H = self.f(d[0], d[1], th, self.p0[0], self.p0[1], self.nb[0], self.nb[1], *self.fp)
            return phi, np.array(g), np.array(H)
        if self.kind == "line_ell":
            n = self.finger.n
            phi, g, H = self.f(d[0], d[1], th, n[0], n[1], self.shape.a, self.shape.b)
            return phi, np.array(g), np.array(H)
        ps = self.solve_psi(d, th)
        Gv, Gz, Gp, Gpp, Gzp, Gzz = self.f(*self._eeargs(d, th, ps))
        Gzp = np.array(Gzp)
        H = np.array(Gzz) - np.outer(Gzp, Gzp) / Gpp
        return Gv, np.array(Gz), H

    def normal(self, th):
        """unit contact normal, pointing from the finger into the object"""
        if self.kind == "edge":
            return -(_rot(th) @ self.nb)
        if self.kind == "line_ell":
            return self.finger.n.copy()
        return np.array([math.cos(self.psi), math.sin(self.psi)])

    def recover(self, X, th, f):
        """(u, s, phi, finger point, object point) from the pose."""
        d = X - f
        phi, g, H = self.eval(d, th)
        n = self.normal(th)
        Rm = _rot(th)
        if self.kind == "edge":
            yF = f + self.finger.support_point(n)
            yO = yF + phi * n
            pb = Rm.T @ (yO - X)
            s = float((pb - self.foot) @ self.tb)
            u = self.finger.u_of(yF - f)
        else:
            QO = Rm @ np.diag([self.shape.a**2, self.shape.b**2]) @ Rm.T
            yO = X - G.support_grad(n, QO)
            pb = Rm.T @ (yO - X)
            s = float(math.atan2(pb[1] / self.shape.b, pb[0] / self.shape.a))
            if self.finger.kind == "line":
                yF = f + ((yO - f) @ self.finger.t) * self.finger.t
            else:
                yF = f + self.finger.support_point(n)
            u = self.finger.u_of(yF - f)
        return u, s, phi, yF, yO


# ---------------------------------------------------------------------------
# finger motion
# ---------------------------------------------------------------------------


class FingerMotion:
    def __init__(self, v0, segments):
        self.T = [0.0]
        self.P = [np.zeros(2)]
        self.V = [np.asarray(v0, float).reshape(2)]
        self.A = []
        for seg in segments:
            dur = float(seg["duration"])
            a = np.asarray(seg["acceleration"], float).reshape(2)
            self.A.append(a)
            p, v = self.P[-1], self.V[-1]
            self.P.append(p + v * dur + 0.5 * a * dur * dur)
            self.V.append(v + a * dur)
            self.T.append(self.T[-1] + dur)
        self.A.append(np.zeros(2))

    def segment(self, t):
        k = int(np.searchsorted(self.T, t, side="right")) - 1
        return min(max(k, 0), len(self.A) - 1)

    def state(self, t, k=None):
        if k is None:
            k = self.segment(t)
        tau = t - self.T[k]
        a = self.A[k]
        return (self.P[k] + self.V[k] * tau + 0.5 * a * tau * tau, self.V[k] + a * tau, a)


# ---------------------------------------------------------------------------
# the simulator
# ---------------------------------------------------------------------------


class ReferenceModel:
    def __init__(self, scenario, baumgarte=20.0):
        self.sc = scenario
        self.finger = Finger(scenario["finger"])
        obj = scenario["object"]
        self.shape = make_shape(obj)
        self.mass = float(obj.get("mass", 1.0))
        self.mu = float(scenario.get("support_friction", 0.0))
        if float(scenario.get("contact_friction", 0.0)) != 0.0:
            raise ValueError("reference covers frictionless finger contact only")
        self.g = float(scenario.get("gravity", 9.81))
        con = scenario["contact"]
        self.edge = int(con.get("edge", 0))
        self.contact = Contact(self.finger, self.shape, self.edge)
        self.fric = make_friction(self.shape) if self.mu > 0 else None
        self.k = baumgarte
        self.motion = FingerMotion(scenario.get("finger_velocity", [0.0, 0.0]), scenario.get("finger_motion", []))
        self.rho2 = self.shape.rho2
        self.area = self.shape.area
        self.nfric = 0
        self.rest_solution = None

    # -- initial state from the contact coordinates ----------------------
    def initial_state(self):
        con = self.sc["contact"]
        u = float(con["u"])
        s = float(con.get("s", 0.0))
        yF, nF = self.finger.point_normal(u)
        pb, nb = _obj_point_normal(self.shape, self.edge, s)
        th = math.atan2(-nF[1], -nF[0]) - math.atan2(nb[1], nb[0])
        th = float(_wrap(th))
        Rm = _rot(th)
        X = yF - Rm @ pb
        ov = self.sc.get("object_velocity") or {}
        om = float(ov.get("omega", 0.0))
        vt = float(ov.get("v_t", 0.0))
        vF = self.motion.V[0]
        tF = _J(nF)
        rc = Rm @ pb
        vn = nF @ vF - _cross(rc, nF) * om
        V = vt * tF + vn * nF
        if self.contact.kind == "ell_ell":
            self.contact.psi = math.atan2(nF[1], nF[0])
            self.contact.solve_psi(X, th)
        return np.array([X[0], X[1], th, V[0], V[1], om, 0.0, 0.0])

    # -- friction --------------------------------------------------------
    def friction_acc(self, th, V, om):
        """(A_f world 2-vector, alpha_f): friction force / m, torque / I."""
        if self.fric is None:
            return np.zeros(2), 0.0
        Rm = _rot(th)
        I1, I2 = self.fric(Rm.T @ V, om)
        self.nfric += 1
        c = self.mu * self.g / self.area
        return -c * (Rm @ I1), -c * I2 / self.rho2

    def _lam(self, phi, g, H, zdot, aF, Af, alf):
        gd, gt = g[:2], g[2]
        phid = g @ zdot
        quad = zdot @ H @ zdot
        k = self.k
        num = -2 * k * phid - k * k * phi - quad + gd @ aF - gd @ Af - gt * alf
        return num / (gd @ gd + gt * gt / self.rho2)

    def rest_accel(self, th, phi, g, H, zdot, aF):
        """Initial-motion problem: friction at the acceleration field."""
        gd, gt = g[:2], g[2]

        def newton_euler(Af, alf):
            L = self._lam(phi, g, H, zdot, aF, Af, alf)
            return Af + L * gd, alf + L * gt / self.rho2, L

        A0, al0, _ = newton_euler(np.zeros(2), 0.0)
        if self.fric is None:
            return A0, al0
        sA = max(np.linalg.norm(A0), 1e-300)
        sal = max(abs(al0), sA / self.shape.R)

        def F(x):
            A = x[:2] * sA
            al = x[2] * sal
            Af, alf = self.friction_acc(th, A, al)
            A1, al1, _ = newton_euler(Af, alf)
            return np.array([(A1[0] - A[0]) / sA, (A1[1] - A[1]) / sA, (al1 - al) / sal])

        x0 = np.array([A0[0] / sA, A0[1] / sA, al0 / sal])
        x, info, ier, msg = fsolve(F, x0, xtol=1e-15, full_output=True)
        # polish with a few more Newton steps
        for _ in range(3):
            x, info, ier, msg = fsolve(F, x, xtol=1e-15, full_output=True)
        res = np.max(np.abs(F(x)))
        if res > 1e-12:
            raise RuntimeError(f"initial-motion fixed point not solved: residual {res:.2e} ({msg})")
        self.rest_solution = dict(A=x[:2] * sA, alpha=x[2] * sal, residual=res)
        return x[:2] * sA, x[2] * sal

    # -- right-hand side ---------------------------------------------------
    def accelerations(self, t, y, k=None):
        X, th, V, om = y[0:2], y[2], y[3:5], y[5]
        f, vF, aF = self.motion.state(t, k)
        d = X - f
        phi, g, H = self.contact.eval(d, th)
        zdot = np.array([V[0] - vF[0], V[1] - vF[1], om])
        if self.fric is not None and V[0] == 0.0 and V[1] == 0.0 and om == 0.0:
            A, al = self.rest_accel(th, phi, g, H, zdot, aF)
            Af, alf = self.friction_acc(th, A, al)
        else:
            Af, alf = self.friction_acc(th, V, om)
        L = self._lam(phi, g, H, zdot, aF, Af, alf)
        A = Af + L * g[:2]
        al = alf + L * g[2] / self.rho2
        return A, al, L, Af, alf, phi, g

    def rhs(self, t, y, k):
        A, al, L, Af, alf, phi, g = self.accelerations(t, y, k)
        V, om = y[3:5], y[5]
        m = self.mass
        Pc = m * L * (g[:2] @ V + g[2] * om)  # contact power
        Pf = m * (Af @ V + self.rho2 * alf * om)  # friction power
        return np.array([V[0], V[1], om, A[0], A[1], al, Pc, Pf])

    # -- run ---------------------------------------------------------------
    def run(self, t_eval, rtol=1e-12, atol=1e-14, method="DOP853"):
        t_eval = np.asarray(t_eval, float)
        y = self.initial_state()
        T = self.motion.T
        # integration nodes: output times plus finger acceleration switches
        nodes = np.unique(np.concatenate([t_eval, [tt for tt in T if 0 < tt < t_eval[-1]]]))
        if nodes[0] != 0.0:
            nodes = np.concatenate([[0.0], nodes])
        states = {0.0: y.copy()}
        psis = {0.0: getattr(self.contact, "psi", None)}
        nfev = 0
        for t0, t1 in zip(nodes[:-1], nodes[1:]):
            k = self.motion.segment(0.5 * (t0 + t1))
            sol = solve_ivp(self.rhs, (t0, t1), y, method=method, rtol=rtol, atol=atol, args=(k,))
            if not sol.success:
                raise RuntimeError(f"integration failed at t={t0}: {sol.message}")
            nfev += sol.nfev
            y = sol.y[:, -1]
            states[t1] = y.copy()
            psis[t1] = getattr(self.contact, "psi", None)
        out = {
            key: []
            for key in (
                "t",
                "u",
                "s",
                "x",
                "y",
                "theta",
                "vx",
                "vy",
                "omega",
                "normal_force",
                "gap",
                "tangency",
                "mismatch",
                "finger_x",
                "finger_y",
                "work_contact",
                "work_friction",
                "kinetic_energy",
            )
        }
        m = self.mass
        for t in t_eval:
            yy = states[float(t)]
            # at the last output time use the left limit of the finger motion
            k = self.motion.segment(t if t < t_eval[-1] else np.nextafter(t, -np.inf))
            if self.contact.kind == "ell_ell":
                self.contact.psi = psis[float(t)]
            f, vF, aF = self.motion.state(t, k)
            X, th = yy[0:2], yy[2]
            u, s, phi, yF, yO = self.contact.recover(X, th, f)
            A, al, L, *_ = self.accelerations(t, yy, k)
            # residuals from u, s alone (independent point/normal formulas)
            pF, nF = self.finger.point_normal(u)
            pb, nb = _obj_point_normal(self.shape, self.edge, s)
            Rm = _rot(th)
            tang = _cross(nF, Rm @ nb)
            mism = np.linalg.norm((f + pF) - (X + Rm @ pb))
            out["t"].append(t)
            out["u"].append(u)
            out["s"].append(s)
            out["x"].append(X[0])
            out["y"].append(X[1])
            out["theta"].append(th)
            out["vx"].append(yy[3])
            out["vy"].append(yy[4])
            out["omega"].append(yy[5])
            out["normal_force"].append(m * L)
            out["gap"].append(phi)
            out["tangency"].append(tang)
            out["mismatch"].append(mism)
            out["finger_x"].append(f[0])
            out["finger_y"].append(f[1])
            out["work_contact"].append(yy[6])
            out["work_friction"].append(yy[7])
            out["kinetic_energy"].append(0.5 * m * (yy[3] ** 2 + yy[4] ** 2 + self.rho2 * yy[5] ** 2))
        res = {k: np.array(v) for k, v in out.items()}
        res["u"] = _wrap(res["u"]) if self.finger.kind != "line" else res["u"]
        if isinstance(self.shape, EllipseShape):
            res["s"] = np.unwrap(res["s"])
        res["nfev"] = nfev
        res["nfric"] = self.nfric
        return res


def sample_times(scenario):
    dur = float(scenario.get("duration", 0.8))
    rate = float(scenario.get("sample_rate", 100))
    n = int(math.floor(dur * rate + 1e-9))
    return np.arange(n + 1) / rate


def reference_simulate(scenario: dict, t_eval=None, **kw) -> dict:
    """Simulate a contract scenario; arrays t, u, s, x, y, theta, vx, vy,
    omega, normal_force, gap, tangency (plus diagnostics)."""
    if t_eval is None:
        t_eval = sample_times(scenario)
    rtol = kw.pop("rtol", 1e-12)
    atol = kw.pop("atol", 1e-14)
    model = ReferenceModel(scenario, **kw)
    return model.run(t_eval, rtol=rtol, atol=atol)
