"""Reference simulator through hand-overs: corners, flush contact, free sliding
and plastic impacts (polygon objects, and ellipse objects with any finger;
finger friction at single, flush and two-point contacts; an ellipse finger's
frictionless three-point contact).

Formulation (independent of pushsense and of the paper's closed forms)
---------------------------------------------------------------------
State z = (x, y, theta) of the object's centroid frame, zeta = (vx, vy,
omega); per unit mass the generalised inverse mass is W = diag(1, 1,
1/rho^2).  Every active contact j is a scalar gap constraint phi_j(z, t) = 0
with a generalised gradient G_j (3-vector) and the force lambda_j G_j
(lambda_j >= 0, per unit mass):

* corner k on the finger: the corner is a material point, its world position
  q = X + R(theta) p_k - f(t) relative to the finger; phi = F(q) with F the
  finger's implicit function (> 0 outside): disk |q| - r, ellipse
  sqrt(q^T Q^-1 q) - 1, line n . q.  G = (grad F, grad F . J R p_k), and
      phi_ddot = G . (A, alpha) - grad F . a_F - omega^2 grad F . R p_k
                 + qdot^T Hess(F) qdot;
* a curved finger on the interior of edge i: the support-function signed
  distance of :mod:`reference.gap` (its gradient and Hessian in (X - f,
  theta) from sympy);
* flush on edge i (line finger): the two corner constraints of its ends;
* a finger on an ellipse object (no edges, no corners: feature edge,
  edge -1): a disk or ellipse finger by the separating-direction gap
  phi = max_psi n . (X - f) - h_O(n) - h_F(n) of :mod:`reference.gap` (the
  signed distance), its envelope Hessian; a line finger by phi = n . (X -
  f) - h_O(n); the contact point moves on the outline (s its parametric
  angle; on a line, u is the object's support point dropped onto it).
  Its events: contact_break, and in free sliding the touch (phi reaching
  zero, psi by Newton from its last value, a global scan when that fails).

Active constraints are imposed at the acceleration level with Baumgarte
terms (phi_ddot + 2 k phi_dot + k^2 phi = 0, k = 20/s), the multipliers from
the |active| x |active| system G W G^T lambda = rhs; support friction as in
:mod:`reference.simulator` (the fixed point at rest).  Free sliding: no
constraint; the object comes to rest when sqrt(v^2 + rho^2 omega^2) falls
to 1e-10 m/s, and then stays at rest.

Events (solve_ivp terminal events on the dense output, rtol 1e-12):
* edge -> vertex: s reaches an end of the edge (s from the pose);
* vertex -> edge (curved finger): the finger's normal at the corner leaves
  the corner's cone of outward normals (a cross product reaches zero);
* vertex -> flush (line finger): an adjacent corner's gap reaches zero;
* flush -> vertex: one multiplier reaches zero (that corner lifts off);
* contact_break: the multiplier of a single contact reaches zero;
* none -> contact: the signed distance between the finger and the whole
  outline reaches zero (disk: segment distances; ellipse: the same in the
  frame that maps the finger to the unit disk; line: the corners).
Impacts (vertex -> flush, none -> contact) are plastic: impulses Lambda_j
>= 0 along G_j with G_j . zeta+ = grad F_j . v_F at every active contact; a
contact whose impulse would pull is dropped (the others take it).  A new
contact whose multiplier is negative at once breaks at the same instant.

Finger friction (contact_friction > 0, one contact): a tangential row G_t =
(t, r x t), t = J n, on the contact's material point; rolling imposes zero
slip at the acceleration level, sliding uses the force column G_n + sigma
mu_c |grad F| G_t; events |T| = mu_c N (rolling) and the slip through zero
(sliding), re-resolved as rolling-if-in-the-cone.  Impacts with friction are
Coulomb: the sticking impulse if it is in the cone, else on its edge.  Flush
with finger friction: the two corners' normal rows and one tangential row
(both corners on the line slip alike and a force along the line has the
same moment anywhere on it), so they roll or slide together, the cone on
the total force (_accel_flush); the landing impact likewise
(coulomb_impact_flush).
"""

from __future__ import annotations

import copy
import itertools
import math
import warnings

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from . import gap as G
from .fastfriction import make_friction
from .shapes import EllipseShape, PolygonShape, make_shape
from .simulator import _J, Contact, Finger, FingerMotion, _cross, _obj_point_normal, _rot, _wrap, sample_times

EVENT_KINDS = ("vertex", "edge", "flush", "contact_break", "contact", "second_contact", "mode_change", "end")
REST_SPEED = 1e-10


def feat(kind, edge=-1, vertex=-1, mode="frictionless"):
    """A feature with its finger-friction mode (frictionless, rolling,
    sliding+ / sliding-: the sign of the tangential force)."""
    return {"feature": kind, "edge": int(edge), "vertex": int(vertex), "mode": mode}


def public(fe):
    return {"feature": fe["feature"], "edge": fe["edge"], "vertex": fe["vertex"]}


def mode_name(mode):
    return "sliding" if mode.startswith("sliding") else mode


def cone_interval(x0, z, mu_c):
    """The range `[lo, hi]` of `a` for which the forces `x0 + a z` of two
    rolling contacts, `x = (N0, N1, T0, T1)`, push (`N >= 0`) and lie in
    both friction cones (`|T| <= mu_c N`); `bad` when a constraint fails
    for every `a`."""
    lo, hi, bad = -math.inf, math.inf, False
    # a condition the unit z leaves unchanged to roundoff (a cone's edge
    # along the line through both contacts) holds for all a or none
    c_tol = 1e-12 * float(np.linalg.norm(x0))
    for i in range(2):
        for c, d in (
            (x0[i], z[i]),
            (mu_c * x0[i] - x0[2 + i], mu_c * z[i] - z[2 + i]),
            (mu_c * x0[i] + x0[2 + i], mu_c * z[i] + z[2 + i]),
        ):
            if d > 1e-9:
                lo = max(lo, -c / d)
            elif d < -1e-9:
                hi = min(hi, -c / d)
            elif c < -c_tol:
                bad = True
    return lo, hi, bad


def solve_regular(M, rhs):
    """Solves M x = rhs, raising LinAlgError for a matrix whose rows are
    dependent to roundoff (|det M| / prod |row| < 1e-10): forces along a
    direction that moves nothing are not determined."""
    if abs(np.linalg.det(M)) <= 1e-10 * float(np.prod(np.linalg.norm(M, axis=1))):
        raise np.linalg.LinAlgError("singular contact rows")
    return np.linalg.solve(M, rhs)


class HandoverModel:
    def __init__(self, scenario, baumgarte=20.0):
        self.sc = scenario
        self.finger = Finger(scenario["finger"])
        self.shape = make_shape(scenario["object"])
        # an ellipse object (any finger): one edge-free contact, feature
        # "edge" with edge -1
        self.ell = isinstance(self.shape, EllipseShape)
        if not self.ell and not isinstance(self.shape, PolygonShape):
            raise ValueError("the hand-over reference covers polygon and ellipse objects")
        self.mu_c = float(scenario.get("contact_friction", 0.0))
        self.mass = float(scenario["object"].get("mass", 1.0))
        self.mu = float(scenario.get("support_friction", 0.0))
        self.g = float(scenario.get("gravity", 9.81))
        self.fric = make_friction(self.shape) if self.mu > 0 else None
        self.k = baumgarte
        self.motion = FingerMotion(scenario.get("finger_velocity", [0.0, 0.0]), scenario.get("finger_motion", []))
        self.rho2 = self.shape.rho2
        self.W = np.array([1.0, 1.0, 1.0 / self.rho2])
        fi = self.finger
        if self.ell:
            self.P = np.zeros((0, 2))
            self.edges = []
            # the separating-direction gap of reference.gap (disk = ellipse
            # with equal axes; psi by Newton from its last value), or a line
            # finger's n . d - h_O(n)
            self.ec = Contact(Finger(scenario["finger"]), self.shape, 0)
        else:
            self.P = self.shape.vertices
            self.edges = [self.shape.edge(i) for i in range(len(self.P))]
        self.nv = len(self.P)
        if fi.kind == "ellipse":
            self.Qinv = np.linalg.inv(fi.Q)
            ca, sa = math.cos(fi.angle), math.sin(fi.angle)
            # x' = S x maps the finger onto the unit disk
            self.S = np.diag([1 / fi.a, 1 / fi.b]) @ np.array([[ca, sa], [-sa, ca]])
        if fi.kind != "line":
            self.edge_f = G.polygon_edge_funcs(fi.kind)
            self.fp = (fi.r,) if fi.kind == "disk" else (fi.a, fi.b, fi.angle)
        self._akey = None
        self._fkey = None
        self.stop_on = set(scenario.get("stop_on", []))
        bad = self.stop_on - set(EVENT_KINDS)
        if bad:
            raise ValueError(f"stop_on: unknown event kind {sorted(bad)}")

    # ------------------------------------------------------------------
    # finger implicit function
    # ------------------------------------------------------------------
    def F(self, q):
        """(F, grad F, Hess F) of the finger's implicit function at q (relative
        to the finger reference point)."""
        fi = self.finger
        if fi.kind == "disk":
            d = math.hypot(q[0], q[1])
            n = q / d
            return d - fi.r, n, (np.eye(2) - np.outer(n, n)) / d
        if fi.kind == "ellipse":
            Pq = self.Qinv @ q
            sg = math.sqrt(q @ Pq)
            return sg - 1.0, Pq / sg, self.Qinv / sg - np.outer(Pq, Pq) / sg**3
        return float(fi.n @ q), fi.n.copy(), np.zeros((2, 2))

    # ------------------------------------------------------------------
    # contact rows
    # ------------------------------------------------------------------
    def rows(self, feature, t, y, k):
        """Constraint rows of the feature's active contacts: list of dicts
        (G, b: bias incl. Baumgarte, phi, n unit, r contact point - X, u)."""
        X, th, V, om = y[0:2], y[2], y[3:5], y[5]
        f, vF, aF = self.motion.state(t, k)
        Rm = _rot(th)
        kind = feature["feature"]
        out = []
        if kind == "edge" and self.ell:
            out.append(self.ellipse_row(X, th, V, om, f, vF, aF, Rm))
        elif kind == "edge":
            out.append(self.edge_row(feature["edge"], X, th, V, om, f, vF, aF, Rm))
        elif kind == "vertex":
            out.append(self.corner_row(feature["vertex"], X, th, V, om, f, vF, aF, Rm))
        elif kind == "flush":
            for v in (feature["edge"], (feature["edge"] + 1) % self.nv):
                out.append(self.corner_row(v, X, th, V, om, f, vF, aF, Rm))
        sec = feature.get("second")
        if sec is not None:
            if sec["feature"] == "edge":
                out.append(self.edge_row(sec["edge"], X, th, V, om, f, vF, aF, Rm))
            else:
                out.append(self.corner_row(sec["vertex"], X, th, V, om, f, vF, aF, Rm))
        third = feature.get("third")
        if third is not None:
            out.append(self.edge_row(third["edge"], X, th, V, om, f, vF, aF, Rm))
        return out

    def edge_row(self, i, X, th, V, om, f, vF, aF, Rm):
        """The row of a curved finger on the interior of edge i."""
        p0, p1, tb, nb, foot = self.edges[i]
        d = X - f
        phi, g, H = self.edge_f(d[0], d[1], th, p0[0], p0[1], nb[0], nb[1], *self.fp)
        g, H = np.array(g), np.array(H)
        zd = np.array([V[0] - vF[0], V[1] - vF[1], om])
        phid = g @ zd
        b = zd @ H @ zd - g[:2] @ aF + 2 * self.k * phid + self.k**2 * phi
        n = g[:2] / math.hypot(g[0], g[1])
        yF = f + self.finger.support_point(n)
        yO = yF + phi * n
        s = float((Rm.T @ (yO - X) - foot) @ tb)
        r = yO - X
        row = dict(G=g, b=b, phi=phi, n=n, r=r, u=self.finger.u_of(yF - f), s=s, scale=1.0, edge=i)
        return self.with_slip(row, V, om, vF, aF, H, zd)

    def ellipse_row(self, X, th, V, om, f, vF, aF, Rm):
        """The row of the finger on an ellipse object: phi = max_psi G (the
        signed distance), its gradient and envelope Hessian in (X - f,
        theta); the contact point the object's support point along -n; s
        its parametric angle, atan2(y_b / b, x_b / a)."""
        phi, g, H = self.ec.eval(X - f, th)
        zd = np.array([V[0] - vF[0], V[1] - vF[1], om])
        phid = g @ zd
        b = zd @ H @ zd - g[:2] @ aF + 2 * self.k * phid + self.k**2 * phi
        n = self.ec.normal(th)
        QO = Rm @ np.diag([self.shape.a**2, self.shape.b**2]) @ Rm.T
        r = -G.support_grad(n, QO)
        pb = Rm.T @ r
        s = float(math.atan2(pb[1] / self.shape.b, pb[0] / self.shape.a))
        # a line has no support point: the object's, dropped onto the line
        yF = X + r - phi * n if self.finger.kind == "line" else f + self.finger.support_point(n)
        row = dict(G=g, b=b, phi=phi, n=n, r=r, u=self.finger.u_of(yF - f), s=s, scale=1.0, edge=-1)
        return self.with_slip(row, V, om, vF, aF, H, zd)

    def with_slip(self, row, V, om, vF, aF, H, zd):
        """`row` of a contact whose normal n turns with the gap's Hessian H,
        with finger friction its tangential row: the slip w_t = t . w and its
        rate's bias (Baumgarte k), t . w_dot = Gt . (A, alpha) + bt."""
        if self.mu_c > 0:
            n, r = row["n"], row["r"]
            tn = _J(n)
            w = V + om * _J(r) - vF
            ndot = H[:2, :] @ zd
            wt = float(tn @ w)
            bt = -tn @ aF - om * om * (tn @ r) - (tn @ ndot) * (n @ w) + self.k * wt
            row.update(Gt=np.array([tn[0], tn[1], _cross(r, tn)]), bt=bt, wt=wt)
        return row

    def corner_row(self, v, X, th, V, om, f, vF, aF, Rm):
        rp = Rm @ self.P[v]
        q = X + rp - f
        Fv, gF, HF = self.F(q)
        qd = V + om * _J(rp) - vF
        G3 = np.array([gF[0], gF[1], gF @ _J(rp)])
        Fd = gF @ qd
        b = -gF @ aF - om * om * (gF @ rp) + qd @ HF @ qd + 2 * self.k * Fd + self.k**2 * Fv
        sc = math.hypot(gF[0], gF[1])
        n = gF / sc
        row = dict(G=G3, b=b, phi=Fv, n=n, r=rp, u=self.finger.u_of(q), s=math.nan, scale=sc, vertex=v)
        if self.mu_c > 0:
            tn = _J(n)
            ndot = (HF @ qd - n * (n @ (HF @ qd))) / sc
            wt = float(tn @ qd)
            bt = -tn @ aF - om * om * (tn @ rp) + _J(ndot) @ qd + self.k * wt
            row.update(Gt=np.array([tn[0], tn[1], _cross(rp, tn)]), bt=bt, wt=wt)
        return row

    # ------------------------------------------------------------------
    # support friction and accelerations
    # ------------------------------------------------------------------
    def friction_acc(self, th, V, om):
        if self.fric is None:
            return np.zeros(2), 0.0
        key = (th, V[0], V[1], om)
        if key == self._fkey:
            return self._fval
        Rm = _rot(th)
        I1, I2 = self.fric(Rm.T @ V, om)
        c = self.mu * self.g / self.shape.area
        self._fkey, self._fval = key, (-c * (Rm @ I1), -c * I2 / self.rho2)
        return self._fval

    def _solve_rows(self, rows, Af, alf):
        if not rows:
            return np.zeros(0)
        Gm = np.array([r["G"] for r in rows])
        M = Gm @ (self.W[:, None] * Gm.T)
        rhs = -np.array([r["b"] for r in rows]) - Gm[:, :2] @ Af - Gm[:, 2] * alf
        return np.linalg.solve(M, rhs)

    def _accel(self, rows, Af, alf, mode="frictionless"):
        """(A, alpha, lambda); with finger friction (one contact) the
        tangential force per unit mass goes to rows[0]["T"] (along t)."""
        if len(rows) == 2 and mode != "frictionless":
            return self._accel_flush(rows, Af, alf, mode)
        if mode == "frictionless" or not rows:
            lam = self._solve_rows(rows, Af, alf)
            A = Af.copy()
            al = alf
            for L, r in zip(lam, rows):
                A = A + L * r["G"][:2]
                al = al + L * r["G"][2] / self.rho2
            return A, al, lam
        (r,) = rows
        Gn, Gt = r["G"], r["Gt"]
        qn = r["b"] + Gn[:2] @ Af + Gn[2] * alf
        if mode == "rolling":
            qt = r["bt"] + Gt[:2] @ Af + Gt[2] * alf
            M = np.array([[Gn @ (self.W * Gn), Gn @ (self.W * Gt)], [Gt @ (self.W * Gn), Gt @ (self.W * Gt)]])
            L, tau = np.linalg.solve(M, -np.array([qn, qt]))
        else:
            sig = 1.0 if mode == "sliding+" else -1.0
            col = Gn + sig * self.mu_c * r["scale"] * Gt
            L = -qn / (Gn @ (self.W * col))
            tau = sig * self.mu_c * r["scale"] * L
        r["T"] = float(tau)
        A = Af + L * Gn[:2] + tau * Gt[:2]
        al = alf + (L * Gn[2] + tau * Gt[2]) / self.rho2
        return A, al, np.array([L])

    def _accel_flush(self, rows, Af, alf, mode):
        """Flush on a line finger with finger friction: the two corners'
        normal rows and one tangential row.  Both corners lie on the line,
        so their slips t . w are equal (t . perp(r) = r . n, the same for
        both) and a force along the line has the same moment at either:
        only the total tangential force T counts, the corners roll or slide
        together, and per-corner cones |T_j| <= mu_c N_j admit a split iff
        |T| <= mu_c (N_0 + N_1).  Rolling: unknowns (N_0, N_1, T), zero
        slip acceleration; sliding: T = sigma mu_c (N_0 + N_1).  T goes to
        rows[0]["T"] (along t, per unit mass)."""
        Gn = [r["G"] for r in rows]
        qd = np.array([Af[0], Af[1], alf])
        Gt, bt = rows[0]["Gt"], rows[0]["bt"]
        if mode == "rolling":
            C = np.array([Gn[0], Gn[1], Gt])
            rhs = -np.array([rows[0]["b"] + Gn[0] @ qd, rows[1]["b"] + Gn[1] @ qd, bt + Gt @ qd])
            L0, L1, tau = np.linalg.solve(C @ (self.W[:, None] * C.T), rhs)
        else:
            sig = 1.0 if mode == "sliding+" else -1.0
            cols = np.array([g + sig * self.mu_c * Gt for g in Gn])
            Rw = np.array(Gn)
            rhs = -np.array([rows[0]["b"] + Gn[0] @ qd, rows[1]["b"] + Gn[1] @ qd])
            L0, L1 = np.linalg.solve(Rw @ (self.W[:, None] * cols.T), rhs)
            tau = sig * self.mu_c * (L0 + L1)
        rows[0]["T"] = float(tau)
        rows[1]["T"] = 0.0
        acc = qd + self.W * (L0 * Gn[0] + L1 * Gn[1] + tau * Gt)
        return acc[:2], float(acc[2]), np.array([L0, L1])

    def accelerations(self, feature, t, y, k, rest=None):
        """(A, alpha, lambda, rows); at rest (zero velocity), friction at the
        acceleration field (fixed point)."""
        sec = feature.get("second")
        sec = None if sec is None else (sec["feature"], sec["edge"], sec["vertex"])
        third = feature.get("third")
        third = None if third is None else third["edge"]
        key = (t, y.tobytes(), feature["feature"], feature["edge"], feature["vertex"], feature["mode"], sec, third, k)
        if key == self._akey:
            return self._aval
        self._akey = key
        self._aval = self._accelerations(feature, t, y, k)
        return self._aval

    def _accel_two(self, rows, Af, alf, modes):
        """Two contacts with finger friction in `modes` (rolling, sliding+,
        sliding-: the sign of the tangential force): unit-normal rows, the
        unknowns (N_0, N_1, T_0, T_1) per unit mass.  Both rolling: the
        object moves with the finger and the forces are indeterminate along
        the null direction z of the system; of x0 + alpha z (x0 least-norm)
        the feasible ones (N >= 0, |T| <= mu_c N) are an interval, and the
        one nearest x0 is taken.  Returns (A, alpha, N, T, slack), slack the
        interval's width (inf unless both roll; < 0: none feasible)."""
        Gn = [r["G"] / r["scale"] for r in rows]
        bn = [r["b"] / r["scale"] for r in rows]
        Gt = [r["Gt"] for r in rows]
        bt = [r["bt"] for r in rows]
        qd = np.array([Af[0], Af[1], alf])
        cols, rws, rhs, names = [], [], [], []
        for i, md in enumerate(modes):
            sig = 0.0 if md == "rolling" else (1.0 if md == "sliding+" else -1.0)
            cols.append(Gn[i] + sig * self.mu_c * Gt[i])
            rws.append(Gn[i])
            rhs.append(-(bn[i] + Gn[i] @ qd))
            names.append(("N", i, sig))
        for i, md in enumerate(modes):
            if md == "rolling":
                cols.append(Gt[i])
                rws.append(Gt[i])
                rhs.append(-(bt[i] + Gt[i] @ qd))
                names.append(("T", i, 0.0))
        C, Rw = np.array(cols), np.array(rws)
        M = Rw @ (self.W[:, None] * C.T)
        rhs = np.array(rhs)
        slack = math.inf
        if len(cols) == 4:
            x0 = np.linalg.lstsq(M, rhs, rcond=1e-12)[0]
            z = np.linalg.svd(M)[2][-1]
            lo, hi, bad = cone_interval(x0, z, self.mu_c)
            slack = -1.0 if bad else min(hi - lo, 1e12)
            x = x0 + (min(max(0.0, lo), hi) if slack >= 0 else 0.0) * z
        else:
            x = solve_regular(M, rhs)
        N, T = np.zeros(2), np.zeros(2)
        for val, (kind, i, sig) in zip(x, names):
            if kind == "N":
                N[i] = val
                T[i] += sig * self.mu_c * val
            else:
                T[i] = val
        acc = qd + self.W * (C.T @ x)
        return acc[:2], float(acc[2]), N, T, slack

    def _accelerations(self, feature, t, y, k):
        rows = self.rows(feature, t, y, k)
        if feature.get("second") is not None and self.mu_c > 0:
            return self._accel_two_fric(feature, rows, y)
        md = feature["mode"] if len(rows) == 1 or feature["feature"] == "flush" else "frictionless"
        th, V, om = y[2], y[3:5], y[5]
        rest = V[0] == 0.0 and V[1] == 0.0 and om == 0.0
        if self.fric is None:
            A, al, lam = self._accel(rows, np.zeros(2), 0.0, md)
            return A, al, lam, rows
        if not rest:
            Af, alf = self.friction_acc(th, V, om)
            A, al, lam = self._accel(rows, Af, alf, md)
            return A, al, lam, rows
        if not rows:
            return np.zeros(2), 0.0, np.zeros(0), rows
        A0, al0, _ = self._accel(rows, np.zeros(2), 0.0, md)
        sA = max(np.linalg.norm(A0), 1e-300)
        sal = max(abs(al0), sA / self.shape.R)

        def Fx(x):
            A, al = x[:2] * sA, x[2] * sal
            Af, alf = self.friction_acc(th, A, al)
            A1, al1, _ = self._accel(rows, Af, alf, md)
            return np.array([(A1[0] - A[0]) / sA, (A1[1] - A[1]) / sA, (al1 - al) / sal])

        x = np.array([A0[0] / sA, A0[1] / sA, al0 / sal])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            for _ in range(4):
                x = fsolve(Fx, x, xtol=1e-15)
        res = float(np.max(np.abs(Fx(x))))
        if res > 1e-11:
            raise RuntimeError(f"initial-motion fixed point not solved: residual {res:.2e}")
        A, al = x[:2] * sA, float(x[2] * sal)
        Af, alf = self.friction_acc(th, A, al)
        A, al, lam = self._accel(rows, Af, alf, md)
        return A, al, lam, rows

    def _accel_two_fric(self, feature, rows, y):
        """Two-point contact with finger friction (support friction at the
        acceleration field at rest, as for one contact)."""
        modes = (feature["mode"], feature["mode2"])
        th, V, om = y[2], y[3:5], y[5]
        rest = V[0] == 0.0 and V[1] == 0.0 and om == 0.0
        if self.fric is None or not rest:
            Af, alf = (np.zeros(2), 0.0) if self.fric is None else self.friction_acc(th, V, om)
            A, al, N, T, slack = self._accel_two(rows, Af, alf, modes)
        else:
            A0, al0, *_ = self._accel_two(rows, np.zeros(2), 0.0, modes)
            sA = max(np.linalg.norm(A0), 1e-300)
            sal = max(abs(al0), sA / self.shape.R)

            def Fx(x):
                A, al = x[:2] * sA, x[2] * sal
                Af, alf = self.friction_acc(th, A, al)
                A1, al1, *_ = self._accel_two(rows, Af, alf, modes)
                return np.array([(A1[0] - A[0]) / sA, (A1[1] - A[1]) / sA, (al1 - al) / sal])

            x = np.array([A0[0] / sA, A0[1] / sA, al0 / sal])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                for _ in range(4):
                    x = fsolve(Fx, x, xtol=1e-15)
            Af, alf = self.friction_acc(th, x[:2] * sA, float(x[2] * sal))
            A, al, N, T, slack = self._accel_two(rows, Af, alf, modes)
        for r, Ti in zip(rows, T):
            r["T"] = float(Ti)
            r["slack"] = slack
        return A, al, N / np.array([r["scale"] for r in rows]), rows

    def slip_rate(self, row, A, al, aF, om):
        """d/dt of the slip t . w at zero slip: t . (A + alpha perp(r)) - t . a_F
        - omega^2 t . r (a material corner and a contact point rolling on an
        edge alike)."""
        tn, r = row["Gt"][:2], row["r"]
        return float(tn @ (A + al * _J(r)) - tn @ aF - om * om * (tn @ r))

    def mode_cands(self, row):
        wt = row["wt"]
        if abs(wt) > 1e-10:
            return ["sliding-" if wt > 0 else "sliding+"]
        return ["rolling", "sliding+", "sliding-"]

    def choose_two(self, feature, t, y, k, cands, exclude=None):
        """The first consistent (mode, mode2) of cands: both normal forces
        pushing, rolling inside the cone, sliding from zero slip slipping
        against its force; None if there is none."""
        f, vF, aF = self.motion.state(t, k)
        # both slips zero: one rolling contact stops the one degree of
        # freedom two closed gaps leave, so rolling with sliding is the
        # wedge with a force on its cone's edge (held by both rolling)
        rows0 = self.rows(feature, t, y, k)
        stuck = all(abs(r["wt"]) <= 1e-10 for r in rows0)
        for m0 in cands[0]:
            for m1 in cands[1]:
                if exclude == (m0, m1) or (stuck and (m0 == "rolling") != (m1 == "rolling")):
                    continue
                fe = dict(feature, mode=m0, mode2=m1)
                try:
                    A, al, lam, rows = self._accelerations(fe, t, y, k)
                except np.linalg.LinAlgError:
                    continue
                if rows[0]["slack"] < 0:
                    continue
                N = [L * r["scale"] for L, r in zip(lam, rows)]
                tol = 1e-12 * (1 + abs(N[0]) + abs(N[1]))
                ok = True
                for j, md in enumerate((m0, m1)):
                    r = rows[j]
                    ok &= N[j] >= -tol
                    if md == "rolling":
                        ok &= abs(r["T"]) <= self.mu_c * N[j] + tol
                    elif abs(r["wt"]) <= 1e-10:
                        sig = 1.0 if md == "sliding+" else -1.0
                        # (the slip rate starts at zero where the wedge
                        # ends; its event's location leaves ~1e-7 m/s^2)
                        ok &= sig * self.slip_rate(r, A, al, aF, y[5]) <= 1e-6
                if ok:
                    return fe
        return None

    def alone_consistent(self, feature, t, y, k, j):
        """Two-point contact: whether contact j alone (finger friction, its
        mode by the one-contact rule: rolling if the force is in the cone,
        else sliding) pushes while the other contact's gap opens (its
        constraint row's acceleration G . zeta_dot + b >= 0)."""
        rows = self.rows(feature, t, y, k)
        part = {kk: v for kk, v in feature.items() if kk not in ("second", "mode2")} if j == 0 else feature["second"]
        one = feat(part["feature"], edge=part["edge"], vertex=part["vertex"])
        wt = rows[j]["wt"]
        if abs(wt) > 1e-10:
            md = "sliding-" if wt > 0 else "sliding+"
        else:
            A, al, lam, rr = self._accelerations(dict(one, mode="rolling"), t, y, k)
            N, T = lam[0] * rr[0]["scale"], rr[0]["T"]
            md = "rolling" if N > 0 and abs(T) <= self.mu_c * N else ("sliding+" if T > 0 else "sliding-")
        A, al, lam, _ = self._accelerations(dict(one, mode=md), t, y, k)
        if lam[0] < -1e-12 * (1 + abs(lam[0])):
            return False
        r = rows[1 - j]
        acc = r["G"][:2] @ A + r["G"][2] * al + r["b"]
        return bool(acc >= -1e-12 * (1 + abs(r["b"])))

    def settle_two(self, t, y, feature, rest, k, cands=None, exclude=None):
        """A two-point contact with finger friction at an instant: its modes,
        or a lift-off / break (the contact that would pull harder without
        finger friction).  Returns (y, feature, rest, stop, settled)."""
        rows = self.rows(feature, t, y, k)
        if cands is None:
            cands = [self.mode_cands(r) for r in rows]
        fe = self.choose_two(feature, t, y, k, cands, exclude)
        prim = {kk: v for kk, v in feature.items() if kk not in ("second", "mode2")}
        sec = feature["second"]
        if fe is None:
            mu = self.mu_c
            self.mu_c = 0.0
            try:
                lam = self._accelerations(dict(feature, mode="frictionless"), t, y, k)[2]
            finally:
                self.mu_c = mu
            if lam.max() < 0:
                new = feat("none")
                return (y, new, rest, self.emit(self.event_record("contact_break", t, y, prim, new, second=sec)), False)
            alone = [self.alone_consistent(feature, t, y, k, j) for j in (0, 1)]
            if alone[0] != alone[1]:
                # one contact alone pushes consistently, the other separating
                j = 0 if alone[0] else 1
                gone, keep = (sec, prim) if j == 0 else (prim, sec)
            elif lam.min() >= 0:
                raise RuntimeError(f"no consistent modes for the two contacts at t = {t}")
            elif lam[0] < lam[1]:
                gone, keep, j = prim, sec, 1
            else:
                gone, keep, j = sec, prim, 0
            keep = dict(keep, mode=("resolve" if abs(rows[j]["wt"]) <= 1e-10 else self.mode_cands(rows[j])[0]))
            keep.pop("mode2", None)
            ev = self.event_record("lift_off", t, y, prim, keep, second=gone)
            return y, keep, rest, self.emit(ev), False
        if mode_name(fe["mode"]) != self.cur_mode:
            ev = self.event_record("mode_change", t, y, prim, prim)
            ev["mode"] = self.cur_mode = mode_name(fe["mode"])
            if self.emit(ev):
                return y, fe, rest, True, True
        if not self.second_new and mode_name(fe["mode2"]) != self.cur_mode2:
            ev = self.event_record("mode_change", t, y, prim, prim, second=sec)
            ev["mode"] = mode_name(fe["mode2"])
            self.cur_mode2 = ev["mode"]
            if self.emit(ev):
                return y, fe, rest, True, True
        self.second_new = False
        self.cur_mode2 = mode_name(fe["mode2"])
        if (fe["mode"], fe["mode2"]) == ("rolling", "rolling") and not rest:
            # wedged: the block moves with the finger (its velocity the
            # finger's to the slips' tolerance; set exactly)
            f, vF, aF = self.motion.state(t, k)
            y = y.copy()
            y[3:5], y[5] = vF, 0.0
        return y, fe, rest, False, True

    # ------------------------------------------------------------------
    # geometry: outline distance, cones
    # ------------------------------------------------------------------
    def outline_distance(self, X, th, f):
        """Signed distance (finger frame scaled to the unit disk for an
        ellipse) from the finger to the whole outline; and per corner / edge
        the closest parameters."""
        if self.ell:
            return float(self.ec.eval(X - f, th)[0]), None
        Wp = X + (_rot(th) @ self.P.T).T - f
        fi = self.finger
        if fi.kind == "line":
            g = Wp @ fi.n
            return float(g.min()), g
        if fi.kind == "ellipse":
            Wp = Wp @ self.S.T
            rad = 1.0
        else:
            rad = fi.r
        A, B = Wp, np.roll(Wp, -1, axis=0)
        D = B - A
        tt = np.clip(-(A * D).sum(1) / (D * D).sum(1), 0.0, 1.0)
        C = A + tt[:, None] * D
        dist = np.hypot(C[:, 0], C[:, 1]) - rad
        return float(dist.min()), (dist, tt)

    def reflex(self, v):
        """Corner v is reflex (the outline turns clockwise there)."""
        e0 = self.P[v] - self.P[(v - 1) % self.nv]
        e1 = self.P[(v + 1) % self.nv] - self.P[v]
        return _cross(e0, e1) < 0

    def others(self, feature):
        """Edges that can touch a convex finger besides the contact's own
        feature: all but the contact edge (or the corner's two edges) and an
        edge that meets the contact edge at a convex corner (it can reach the
        finger only through that corner).  None on an ellipse (convex)."""
        if self.ell:
            return []
        if feature["feature"] == "edge":
            i = feature["edge"]
            skip = {i}
            if not self.reflex(i):
                skip.add((i - 1) % self.nv)
            if not self.reflex((i + 1) % self.nv):
                skip.add((i + 1) % self.nv)
        else:
            v = feature["vertex"]
            skip = {(v - 1) % self.nv, v}
        return [j for j in range(self.nv) if j not in skip]

    def other_distance(self, X, th, f, feature):
        """Smallest outline distance over the other edges that can touch, and
        what touches there: ("edge", j) or ("vertex", v)."""
        dist, tt = self.outline_distance(X, th, f)[1]
        js = self.others(feature)
        j = min(js, key=lambda j: dist[j])
        if tt[j] <= 1e-9:
            what = feat("vertex", vertex=j)
        elif tt[j] >= 1 - 1e-9:
            what = feat("vertex", vertex=(j + 1) % self.nv)
        else:
            what = feat("edge", edge=j)
        return float(dist[j]), what

    def penetration(self, X, th, f):
        """Depth of the outline inside the finger, metres (an upper bound for
        the ellipse); <= 0 when nothing penetrates."""
        d, _ = self.outline_distance(X, th, f)
        if self.finger.kind == "ellipse" and not self.ell:
            return -d * max(self.finger.a, self.finger.b)
        return -d

    def cone(self, v, th, n):
        """(c_prev, c_next): -n inside corner v's cone of outward normals iff
        both >= 0."""
        Rm = _rot(th)
        n_prev = Rm @ self.edges[(v - 1) % self.nv][3]
        n_next = Rm @ self.edges[v][3]
        return _cross(n_prev, -n), _cross(-n, n_next)

    # ------------------------------------------------------------------
    # initial state
    # ------------------------------------------------------------------
    def initial(self):
        con = self.sc["contact"]
        fi = self.finger
        u = float(con["u"])
        yF, nF = fi.point_normal(u)
        if self.ell:
            s = float(con["s"])
            pb, nb = _obj_point_normal(self.shape, -1, s)
            th = float(_wrap(math.atan2(-nF[1], -nF[0]) - math.atan2(nb[1], nb[0])))
            X = yF - _rot(th) @ pb
            if self.ec.kind == "ell_ell":
                self.ec.psi = math.atan2(nF[1], nF[0])
                self.ec.solve_psi(X, th)
            feature = feat("edge", edge=-1)
        elif "vertex" in con:
            v = int(con["vertex"])
            if not 0 <= v < self.nv:
                raise ValueError("contact.vertex out of range")
            th = float(con["theta"])
            X = yF - _rot(th) @ self.P[v]
            feature = feat("vertex", vertex=v)
        else:
            i = int(con.get("edge", 0))
            p0, p1, tb, nb, foot = self.edges[i]
            th = float(_wrap(math.atan2(-nF[1], -nF[0]) - math.atan2(nb[1], nb[0])))
            if fi.kind == "line":
                X = yF - _rot(th) @ (0.5 * (p0 + p1))
                feature = feat("flush", edge=i)
            else:
                X = yF - _rot(th) @ (foot + float(con["s"]) * tb)
                feature = feat("edge", edge=i)
        if fi.kind == "line" and not self.ell:
            # other corners on the line: the outer two of all those on it
            # (the named corner first if it is one of them, else the one
            # at the larger u; an edge's two corners alone: flush on it)
            on = self.on_line(np.array([X[0], X[1], th]), np.zeros(2), 1e-12)
            if len(on) == 2 and feature["feature"] == "vertex":
                a, b = on
                feature = feat("flush", edge=a if b == (a + 1) % self.nv else b)
                if (a - b) % self.nv not in (1, self.nv - 1):
                    feature = dict(feat("vertex", vertex=on[-1]), second=feat("vertex", vertex=on[0]))
            elif len(on) > 2:
                a, b = on[-1], on[0]
                if feature["feature"] == "vertex" and feature["vertex"] == on[0]:
                    a, b = b, a
                feature = dict(feat("vertex", vertex=a), second=feat("vertex", vertex=b))
        ov = self.sc.get("object_velocity") or {}
        om = float(ov.get("omega", 0.0))
        vt = float(ov.get("v_t", 0.0))
        vF = self.motion.V[0]
        y = np.array([X[0], X[1], th, 0.0, 0.0, om])
        rows = self.rows(feature, 0.0, y, 0)
        r0 = rows[0]
        tF = _J(nF)
        # normal velocity so that the first contact's gap rate is zero
        Gv = r0["G"]
        base = vt * tF
        vn = (Gv[:2] @ vF - Gv[:2] @ base - Gv[2] * om) / (Gv[:2] @ nF)
        V = base + vn * nF
        y[3:5] = V
        if self.mu_c > 0:
            wt = self.rows(feature, 0.0, y, 0)[0]["wt"]
            mode = "resolve" if abs(wt) <= 1e-12 else ("sliding-" if wt > 0 else "sliding+")
            feature = dict(feature, mode=mode)
            if feature.get("second") is not None:
                feature["mode2"] = mode
        if self.penetration(X, th, np.zeros(2)) > 1e-12:
            raise ValueError("contact: another part of the object lies inside the finger")
        return y, feature

    # ------------------------------------------------------------------
    # impacts
    # ------------------------------------------------------------------
    def impact(self, rows, zeta, vF):
        """Plastic impact: the subset of contacts with impulses >= 0 and
        non-negative normal velocity after.  Returns (zeta+, Lambda, active)."""
        nr = len(rows)
        Gm = np.array([r["G"] for r in rows])
        target = Gm[:, :2] @ vF
        for size in range(nr, 0, -1):
            for act in itertools.combinations(range(nr), size):
                Ga = Gm[list(act)]
                M = Ga @ (self.W[:, None] * Ga.T)
                Lam = np.linalg.solve(M, target[list(act)] - Ga @ zeta)
                if np.any(Lam < -1e-15):
                    continue
                zp = zeta + self.W * (Ga.T @ Lam)
                if np.all(Gm @ zp - target >= -1e-12):
                    full = np.zeros(nr)
                    full[list(act)] = Lam
                    return zp, full, act
        return zeta.copy(), np.zeros(nr), ()

    def coulomb_impact(self, r, zeta, vF):
        """Plastic impact with finger friction at one contact: sticking if the
        impulse lies in the cone, else on the cone's edge.  Returns (zeta+,
        impulse on the object (N s), the mode after)."""
        Gn, Gt, sc = r["G"], r["Gt"], r["scale"]
        tn = Gt[:2]
        M = np.array([[Gn @ (self.W * Gn), Gn @ (self.W * Gt)], [Gt @ (self.W * Gn), Gt @ (self.W * Gt)]])
        Ln, Lt = np.linalg.solve(M, np.array([Gn[:2] @ vF - Gn @ zeta, tn @ vF - Gt @ zeta]))
        if Ln >= 0 and abs(Lt) <= self.mu_c * sc * Ln:
            md = "resolve"
        else:
            sig = 1.0 if Lt > 0 else -1.0
            col = Gn + sig * self.mu_c * sc * Gt
            Ln = (Gn[:2] @ vF - Gn @ zeta) / (Gn @ (self.W * col))
            Lt = sig * self.mu_c * sc * Ln
            md = "sliding+" if sig > 0 else "sliding-"
        zp = zeta + self.W * (Ln * Gn + Lt * Gt)
        return zp, self.mass * (Ln * Gn[:2] + Lt * tn), md

    def coulomb_impact_flush(self, rows, zeta, vF):
        """A flush landing with finger friction: plastic at both corners
        (their normal velocities the finger's) with one tangential impulse
        (see _accel_flush): sticking (zero slip after) if Lambda_0, Lambda_1
        >= 0 and |Lambda_t| <= mu_c (Lambda_0 + Lambda_1), else on the
        cone's edge, Lambda_t = sigma mu_c (Lambda_0 + Lambda_1) with sigma
        the sticking impulse's sign.  If a corner's impulse would pull: the
        other corner alone (coulomb_impact), when the dropped corner does
        not approach.  Returns (zeta+, impulse N s, mode after, active)."""
        Gn = [r["G"] for r in rows]
        Gt = rows[0]["Gt"]
        tgt = [g[:2] @ vF - g @ zeta for g in Gn]
        C = np.array([Gn[0], Gn[1], Gt])
        L0, L1, Lt = np.linalg.solve(C @ (self.W[:, None] * C.T), np.array(tgt + [Gt[:2] @ vF - Gt @ zeta]))
        md = "resolve"
        if not (min(L0, L1) >= 0 and abs(Lt) <= self.mu_c * (L0 + L1)):
            sig = 1.0 if Lt > 0 else -1.0
            cols = np.array([g + sig * self.mu_c * Gt for g in Gn])
            L0, L1 = np.linalg.solve(np.array(Gn) @ (self.W[:, None] * cols.T), np.array(tgt))
            Lt = sig * self.mu_c * (L0 + L1)
            md = "sliding+" if sig > 0 else "sliding-"
        if min(L0, L1) >= 0:
            zp = zeta + self.W * (L0 * Gn[0] + L1 * Gn[1] + Lt * Gt)
            return zp, self.mass * (L0 * Gn[0][:2] + L1 * Gn[1][:2] + Lt * Gt[:2]), md, (0, 1)
        for j in (0, 1) if L0 >= L1 else (1, 0):
            zp, imp, md = self.coulomb_impact(rows[j], zeta, vF)
            o = Gn[1 - j]
            if o @ zp - o[:2] @ vF >= -1e-12 * (1 + np.linalg.norm(zeta[:2] - vF)):
                return zp, imp, md, (j,)
        raise RuntimeError("flush impact: no consistent Coulomb impulse")

    def coulomb_impact_two(self, rows, zeta, vF):
        """Plastic impact with finger friction at two contacts: the first of
        the contact sets (both, the first, the second) and impulse laws
        (sticking, sliding+, sliding- per contact) whose impulses push, stick
        inside the cone or slide against the remaining slip, and after which
        a contact left out does not approach.  (zeta+, impulse N s)."""
        Gn = [r["G"] / r["scale"] for r in rows]
        Gt = [r["Gt"] for r in rows]
        tol = 1e-12 * (1 + np.linalg.norm(zeta[:2] - vF) + abs(zeta[2]) * math.sqrt(self.rho2))
        laws = ["rolling", "sliding+", "sliding-"]
        for act in ((0, 1), (0,), (1,)):
            for combo in itertools.product(laws, repeat=len(act)):
                cols, rws, rhs, names = [], [], [], []
                for i, md in zip(act, combo):
                    sig = 0.0 if md == "rolling" else (1.0 if md == "sliding+" else -1.0)
                    cols.append(Gn[i] + sig * self.mu_c * Gt[i])
                    rws.append(Gn[i])
                    rhs.append(Gn[i][:2] @ vF - Gn[i] @ zeta)
                    names.append(("N", i, sig))
                for i, md in zip(act, combo):
                    if md == "rolling":
                        cols.append(Gt[i])
                        rws.append(Gt[i])
                        rhs.append(Gt[i][:2] @ vF - Gt[i] @ zeta)
                        names.append(("T", i, 0.0))
                C, Rw = np.array(cols), np.array(rws)
                M = Rw @ (self.W[:, None] * C.T)
                rhs = np.array(rhs)
                if len(cols) == 4:
                    x0 = np.linalg.lstsq(M, rhs, rcond=1e-12)[0]
                    z = np.linalg.svd(M)[2][-1]
                    lo, hi, bad = cone_interval(x0, z, self.mu_c)
                    if bad or hi < lo:
                        continue
                    x = x0 + min(max(0.0, lo), hi) * z
                else:
                    try:
                        x = solve_regular(M, rhs) if self.mu_c > 0 else np.linalg.solve(M, rhs)
                    except np.linalg.LinAlgError:
                        continue
                N, T = {}, {}
                for val, (kd, i, sig) in zip(x, names):
                    if kd == "N":
                        N[i] = val
                        T[i] = T.get(i, 0.0) + sig * self.mu_c * val
                    else:
                        T[i] = val
                zp = zeta + self.W * (C.T @ x)
                ok = True
                for i, md in zip(act, combo):
                    wt = Gt[i] @ zp - Gt[i][:2] @ vF
                    ok &= N[i] >= -tol
                    if md == "rolling":
                        ok &= abs(T[i]) <= self.mu_c * N[i] + tol
                    else:
                        ok &= (1.0 if md == "sliding+" else -1.0) * wt <= tol
                for i in set((0, 1)) - set(act):
                    ok &= Gn[i] @ zp - Gn[i][:2] @ vF >= -tol
                if ok:
                    imp = self.mass * sum(N[i] * Gn[i][:2] + T[i] * Gt[i][:2] for i in act)
                    return zp, imp, act
        raise RuntimeError("two-point impact: no consistent Coulomb impulse")

    def land_both(self, rows, act, zp, vF, tol):
        """A contact left out of a second contact's impact that would leave
        slower than 1e-7 m/s (an accumulation of touches and lift-offs has
        come down to it) lands with the other: normal impulses zero both
        normal velocities (the nearest velocities in kinetic energy).
        Returns (zeta+, its impulse per unit mass, active)."""
        Gn = np.array([r["G"] / r["scale"] for r in rows])
        leave = Gn @ zp - Gn[:, :2] @ vF
        sep = [i not in act and leave[i] > tol for i in (0, 1)]
        if not any(sep) or np.any(leave > 1e-7):
            return zp, np.zeros(2), act
        M = Gn @ (self.W[:, None] * Gn.T)
        Lam = np.linalg.solve(M, -leave)
        return zp + self.W * (Gn.T @ Lam), Gn[:, :2].T @ Lam, (0, 1)

    def after_second_impact(self, te, y, cand, rows, act, zp, vF, k):
        """After a second contact's impact: a contact that took no impulse and
        separates leaves at once (the second: the contact stays single; the
        primary: it lifts off), else the two-point contact settles."""
        tol = 1e-12 * (1 + np.linalg.norm(zp[:2] - vF) + abs(zp[2]) * self.shape.R)
        sep = [i not in act and (rows[i]["G"] @ zp - rows[i]["G"][:2] @ vF) / rows[i]["scale"] > tol for i in (0, 1)]
        prim = {kk: v for kk, v in cand.items() if kk not in ("second", "mode2")}
        if sep[1]:
            self.second_new = False
            return self.settle(te, y, prim, False, k)
        if sep[0]:
            keep = dict(cand["second"], mode=prim["mode"] if self.mu_c == 0 else "resolve")
            if self.mu_c > 0 and abs(rows[1]["wt"]) > 1e-10:
                keep["mode"] = self.mode_cands(rows[1])[0]
            self.second_new = False
            if self.emit(self.event_record("lift_off", te, y, prim, keep, second=prim)):
                return y, keep, False, True
            return self.settle(te, y, keep, False, k)
        return self.settle(te, y, cand, False, k)

    def after_flush(self, row):
        """The mode of the corner a flush edge keeps: re-resolved if it does
        not slip, else sliding against its slip."""
        if self.mu_c == 0:
            return "frictionless"
        return "resolve" if abs(row["wt"]) <= 1e-10 else self.mode_cands(row)[0]

    # ------------------------------------------------------------------
    # run
    # ------------------------------------------------------------------
    def run(self, t_eval, rtol=1e-12, atol=1e-14):
        t_eval = np.asarray(t_eval, float)
        y, feature = self.initial()
        rest = bool(y[3] == 0 and y[4] == 0 and y[5] == 0 and self.fric is not None)
        T = self.motion.T
        nodes = np.unique(np.concatenate([t_eval, [tt for tt in T if 0 < tt < t_eval[-1]]]))
        self.events = []
        self.samples = []
        self.status = 0
        self.nfev = 0
        self.work = np.zeros(2)  # contact work, friction work (per unit mass)
        self.dissipated_impacts = []
        self.cur_mode = None
        self.cur_mode2 = "frictionless"
        # a start on two corners: its second contact's mode is new
        self.second_new = feature.get("second") is not None
        if self.mu_c > 0 and feature["mode"] != "resolve":
            self.cur_mode = mode_name(feature["mode"])
        elif self.mu_c > 0:
            self.cur_mode = mode_name(self.settle(0.0, y, feature, rest, 0)[1]["mode"])
            self.events = []
        else:
            self.cur_mode = "frictionless"
        y, feature, rest, stop = self.settle(0.0, y, feature, rest, 0)
        self.record(0.0, y, feature, rest, 0)
        if stop:
            return self.output()
        for t0, t1 in zip(nodes[:-1], nodes[1:]):
            k = self.motion.segment(0.5 * (t0 + t1))
            if t0 > 0 and t0 in T:
                y, feature, rest, stop = self.settle(t0, y, feature, rest, k)
                if stop:
                    return self.output()
            tc = t0
            while tc < t1:
                if feature["feature"] == "none" and not rest and self.fric is not None:
                    if math.sqrt(y[3] ** 2 + y[4] ** 2 + self.rho2 * y[5] ** 2) <= REST_SPEED:
                        y = y.copy()
                        y[3:6] = 0.0
                        rest = True
                fun, evs = self.system(feature, rest, k)
                yy = np.concatenate([y, self.work])
                sol = solve_ivp(fun, (tc, t1), yy, method="DOP853", rtol=rtol, atol=atol, events=[e for _, e in evs])
                if not sol.success:
                    raise RuntimeError(f"integration failed at t={tc}: {sol.message}")
                self.nfev += sol.nfev
                if sol.status == 1:
                    hits = [(float(te[0]), i) for i, te in enumerate(sol.t_events) if len(te)]
                    te, i = min(hits)
                    ye = sol.y_events[i][0]
                    y, self.work, tc = ye[:6].copy(), ye[6:].copy(), te
                    y, feature, rest, stop = self.transition(evs[i][0], te, y, feature, rest, k)
                    if stop:
                        return self.output()
                else:
                    y, self.work, tc = sol.y[:6, -1].copy(), sol.y[6:, -1].copy(), t1
            if t1 in t_eval:
                kk = self.motion.segment(np.nextafter(t1, -np.inf)) if t1 == t_eval[-1] else k
                self.record(t1, y, feature, rest, kk)
        self.events.append(self.event_record("end", t_eval[-1], y, feature, feature))
        return self.output()

    def system(self, feature, rest, k):
        kind = feature["feature"]
        if kind == "none" and rest:
            return (lambda t, y: np.zeros(8)), self.free_events(k, rest=True)

        def fun(t, yy):
            y = yy[:6]
            A, al, lam, rows = self.accelerations(feature, t, y, k)
            V, om = y[3:5], y[5]
            Pc = sum(L * (r["G"][:2] @ V + r["G"][2] * om) for L, r in zip(lam, rows))
            for r in rows:
                if "T" in r:
                    Pc += r["T"] * (r["Gt"][:2] @ V + r["Gt"][2] * om)
            Af, alf = np.zeros(2), 0.0
            if self.fric is not None and (V[0] != 0 or V[1] != 0 or om != 0):
                Af, alf = self.friction_acc(y[2], V, om)
            Pf = Af @ V + self.rho2 * alf * om
            return np.array([V[0], V[1], om, A[0], A[1], al, Pc, Pf])

        if kind == "none":
            return fun, self.free_events(k, rest=False)
        evs = []
        two = feature.get("second") is not None
        nrows = 2 if kind == "flush" or two else 1
        if feature.get("third") is not None:
            # three contacts (frictionless): their three forces, nothing else
            # (the block keeps its pose relative to the finger)
            for j in range(3):

                def lam3(t, yy, j=j):
                    return self.accelerations(feature, t, yy[:6], k)[2][j]

                lam3.terminal, lam3.direction = True, -1
                evs.append((("lambda", j), lam3))
            return fun, evs
        for j in range(nrows):

            def lam_j(t, yy, j=j):
                return self.accelerations(feature, t, yy[:6], k)[2][j]

            lam_j.terminal, lam_j.direction = True, -1
            evs.append((("lambda", j), lam_j))
        if two and self.mu_c > 0:
            m0, m1 = feature["mode"], feature["mode2"]
            if m0 == m1 == "rolling":
                # both rolling: the feasible forces' interval closing
                def jam(t, yy):
                    return self.accelerations(feature, t, yy[:6], k)[3][0]["slack"]

                jam.terminal, jam.direction = True, -1
                return fun, [("jam", jam)] + self.two_point_end_events(feature, k)
            for j, md in enumerate((m0, m1)):
                if md == "rolling":

                    def up(t, yy, j=j):
                        A, al, lam, rows = self.accelerations(feature, t, yy[:6], k)
                        return rows[j]["T"] - self.mu_c * lam[j] * rows[j]["scale"]

                    def down(t, yy, j=j):
                        A, al, lam, rows = self.accelerations(feature, t, yy[:6], k)
                        return rows[j]["T"] + self.mu_c * lam[j] * rows[j]["scale"]

                    up.terminal, up.direction = True, 1
                    down.terminal, down.direction = True, -1
                    evs += [(("cone2", j, 1), up), (("cone2", j, -1), down)]
                else:
                    sig = 1.0 if md == "sliding+" else -1.0

                    def stick(t, yy, j=j, sig=sig):
                        return sig * self.rows(feature, t, yy[:6], k)[j]["wt"]

                    stick.terminal, stick.direction = True, 1
                    evs.append((("slip2", j), stick))
            return fun, evs + self.two_point_end_events(feature, k)
        if two:
            return fun, evs + self.two_point_end_events(feature, k)
        if self.finger.kind != "line" and kind in ("edge", "vertex") and self.others(feature):

            def other(t, yy):
                # (a part that just let go starts at zero distance: it must
                # come within 1e-13 m, a shift of the touch's time ~1e-11 s)
                f = self.motion.state(t, k)[0]
                return self.other_distance(yy[:2], yy[2], f, feature)[0] + 1e-13

            other.terminal, other.direction = True, -1
            evs.append(("second", other))
        md = feature["mode"]
        if self.mu_c > 0 and kind in ("edge", "vertex", "flush"):
            if md == "rolling":
                # (flush: the total normal force; a line's rows have scale 1)

                def up(t, yy):
                    A, al, lam, rows = self.accelerations(feature, t, yy[:6], k)
                    return rows[0]["T"] - self.mu_c * lam.sum() * rows[0]["scale"]

                def down(t, yy):
                    A, al, lam, rows = self.accelerations(feature, t, yy[:6], k)
                    return rows[0]["T"] + self.mu_c * lam.sum() * rows[0]["scale"]

                up.terminal, up.direction = True, 1
                down.terminal, down.direction = True, -1
                evs += [("cone+", up), ("cone-", down)]
            else:
                sig = 1.0 if md == "sliding+" else -1.0

                def stick(t, yy):
                    return sig * self.rows(feature, t, yy[:6], k)[0]["wt"]

                stick.terminal, stick.direction = True, 1
                evs.append(("zero_slip", stick))
        if kind == "edge" and not self.ell:
            p0, p1, tb, nb, foot = self.edges[feature["edge"]]
            s0, s1 = (p0 - foot) @ tb, (p1 - foot) @ tb

            def s_lo(t, yy):
                return self.rows(feature, t, yy[:6], k)[0]["s"] - s0

            def s_hi(t, yy):
                return s1 - self.rows(feature, t, yy[:6], k)[0]["s"]

            for e in (s_lo, s_hi):
                e.terminal, e.direction = True, -1
            evs += [("s_lo", s_lo), ("s_hi", s_hi)]
        elif kind == "vertex":
            v = feature["vertex"]
            if self.finger.kind == "line":
                # a non-convex outline: any other corner can land
                near = ((v - 1) % self.nv, (v + 1) % self.nv)
                if any(self.reflex(w) for w in range(self.nv)):
                    near = [w for w in range(self.nv) if w != v]
                for w in near:

                    def gap_w(t, yy, w=w):
                        f = self.motion.state(t, k)[0]
                        return float(self.finger.n @ (yy[:2] + _rot(yy[2]) @ self.P[w] - f))

                    gap_w.terminal, gap_w.direction = True, -1
                    evs.append((("land", w), gap_w))
            else:
                for side in (0, 1):

                    def cone_s(t, yy, side=side):
                        r = self.rows(feature, t, yy[:6], k)[0]
                        return self.cone(v, yy[2], r["n"])[side]

                    cone_s.terminal, cone_s.direction = True, -1
                    evs.append((("cone", side), cone_s))
        return fun, evs

    # ------------------------------------------------------------------
    # two-point contact: a contact reaching its edge's end or leaving its
    # corner's cone hands over within the two-point contact
    # ------------------------------------------------------------------
    def two_point_end_events(self, feature, k):
        """Events of a two-point contact's contacts j (0: primary, 1:
        second) reaching their ends: an edge's s at either end of the edge, a
        corner's finger normal at either side of its cone (curved finger)."""
        evs = []
        parts = [feature, feature["second"]]
        for j, part in enumerate(parts):
            if part["feature"] == "edge":
                p0, p1, tb, nb, foot = self.edges[part["edge"]]
                ends = ((p0 - foot) @ tb, (p1 - foot) @ tb)
                for side in (0, 1):

                    def s_end(t, yy, j=j, side=side, ends=ends):
                        s = self.rows(feature, t, yy[:6], k)[j]["s"]
                        return s - ends[0] if side == 0 else ends[1] - s

                    s_end.terminal, s_end.direction = True, -1
                    evs.append((("end2", j, side), s_end))
            elif part["feature"] == "vertex" and self.finger.kind != "line":
                v = part["vertex"]
                for side in (0, 1):

                    def cone_end(t, yy, j=j, side=side, v=v):
                        r = self.rows(feature, t, yy[:6], k)[j]
                        return self.cone(v, yy[2], r["n"])[side]

                    cone_end.terminal, cone_end.direction = True, -1
                    evs.append((("end2", j, side), cone_end))
        if self.finger.kind != "line" and self.third_edges(feature):

            def third(t, yy):
                f = self.motion.state(t, k)[0]
                return self.third_distance(yy[:2], yy[2], f, feature)[0]

            third.terminal, third.direction = True, -1
            evs.append(("third", third))
        return evs

    def third_edges(self, feature):
        """Edges that can touch besides both contacts of a two-point contact."""
        sec = self.others(feature["second"])
        return [j for j in self.others(feature) if j in sec]

    def third_distance(self, X, th, f, feature):
        """Smallest outline distance over third_edges, and the edge."""
        dist = self.outline_distance(X, th, f)[1][0]
        j = min(self.third_edges(feature), key=lambda j: dist[j])
        return float(dist[j]), j

    def two_point_hand_over(self, j, side, te, y, feature, rest, k):
        """Contact j of a two-point contact hands over: edge i to corner i
        (side 0) or i + 1 (side 1); corner v to edge v - 1 (side 0) or edge v
        (side 1).  The event names the primary before and after in from/to;
        the second's hand-over names its new part in `second`."""
        part = feature if j == 0 else feature["second"]
        if part["feature"] == "edge":
            i = part["edge"]
            v = i if side == 0 else (i + 1) % self.nv
            if self.reflex(v):
                raise RuntimeError(f"a two-point contact reached reflex corner {v}")
            new, kind = feat("vertex", vertex=v), "vertex"
        else:
            v = part["vertex"]
            new, kind = feat("edge", edge=(v - 1) % self.nv if side == 0 else v), "edge"
        prim = {kk: val for kk, val in feature.items() if kk not in ("second", "mode2")}
        if j == 0:
            to = dict(feature, feature=new["feature"], edge=new["edge"], vertex=new["vertex"])
            new_prim = {kk: val for kk, val in to.items() if kk not in ("second", "mode2")}
            ev = self.event_record(kind, te, y, prim, new_prim)
        else:
            to = dict(feature, second=dict(new, mode=feature["second"].get("mode", "frictionless")))
            ev = self.event_record(kind, te, y, prim, prim, second=new)
        if self.emit(ev):
            return y, to, rest, True
        return self.settle(te, y, to, rest, k)

    def free_events(self, k, rest):
        def touch(t, yy):
            f = self.motion.state(t, k)[0]
            return self.outline_distance(yy[:2], yy[2], f)[0]

        touch.terminal, touch.direction = True, -1
        evs = [("touch", touch)]
        if not rest and self.fric is not None:

            def stops(t, yy):
                return math.sqrt(yy[3] ** 2 + yy[4] ** 2 + self.rho2 * yy[5] ** 2) - REST_SPEED

            stops.terminal, stops.direction = True, -1
            evs.append(("rest", stops))
        return evs

    # ------------------------------------------------------------------
    def event_record(self, kind, t, y, frm, to, before=None, impulse=None, second=None):
        ev = dict(t=float(t), kind=kind, **{"from": public(frm), "to": public(to)})
        if second is not None:
            ev["second"] = public(second)
        ev.update(x=y[0], y=y[1], theta=y[2], vx=y[3], vy=y[4], omega=y[5])
        if before is not None:
            ev["before"] = dict(vx=before[0], vy=before[1], omega=before[2])
            ev["impulse"] = impulse
        return ev

    def emit(self, ev):
        self.events.append(ev)
        if len(self.events) > 400:
            raise RuntimeError(f"more than 400 events by t = {ev['t']} (an accumulation of impacts?)")
        if ev["kind"] in self.stop_on:
            self.status = 1
            return True
        return False

    def settle(self, t, y, feature, rest, k):
        """Resolve a feature at an instant: drop contacts that would pull
        (lift-off or break at the same instant).  Returns (..., stop)."""
        while feature["feature"] != "none":
            if self.mu_c > 0 and feature.get("second") is not None:
                y, feature, rest, stop, settled = self.settle_two(t, y, feature, rest, k)
                if stop or settled:
                    return y, feature, rest, stop
                continue
            if self.mu_c > 0 and feature["mode"] in ("rolling", "resolve"):
                A, al, lam, rows = self.accelerations(dict(feature, mode="rolling"), t, y, k)
                N, T = lam.sum() * rows[0]["scale"], rows[0]["T"]
                md = "rolling" if N > 0 and abs(T) <= self.mu_c * N else ("sliding+" if T > 0 else "sliding-")
                feature = dict(feature, mode=md)
            A, al, lam, rows = self.accelerations(feature, t, y, k)
            if np.all(lam >= 0):
                if self.mu_c > 0 and mode_name(feature["mode"]) != self.cur_mode:
                    ev = self.event_record("mode_change", t, y, feature, feature)
                    ev["mode"] = self.cur_mode = mode_name(feature["mode"])
                    if self.emit(ev):
                        return y, feature, rest, True
                break
            if feature.get("third") is not None:
                if lam.max() < 0:
                    new = feat("none")
                    if self.emit(self.event_record("contact_break", t, y, feature, new)):
                        return y, new, rest, True
                    feature = new
                    continue
                # the contact that pulls hardest lets go
                y, feature, rest, stop = self.three_point_lift(
                    t, y, feature, int(np.argmin(lam)), rest, k, settle=False
                )
                if stop:
                    return y, feature, rest, True
                continue
            if feature.get("second") is not None:
                prim = {k: v for k, v in feature.items() if k != "second"}
                sec = feature["second"]
                if lam.max() < 0:
                    new = feat("none")
                    if self.emit(self.event_record("contact_break", t, y, prim, new, second=sec)):
                        return y, new, rest, True
                    feature = new
                    continue
                # the contact that pulls harder lets go
                gone, keep = (prim, sec) if lam[0] < lam[1] else (sec, prim)
                keep = dict(keep, mode="frictionless")
                if self.emit(self.event_record("lift_off", t, y, prim, keep, second=gone)):
                    return y, keep, rest, True
                feature = keep
                continue
            if feature["feature"] == "flush" and len(lam) == 2 and lam.max() >= 0:
                keep = int(np.argmax(lam))
                new = feat("vertex", vertex=rows[keep]["vertex"], mode=self.after_flush(rows[keep]))
                if self.emit(self.event_record("vertex", t, y, feature, new)):
                    return y, new, rest, True
                feature = new
                continue
            new = feat("none", mode=feature["mode"])
            if self.emit(self.event_record("contact_break", t, y, feature, new)):
                return y, new, rest, True
            feature = new
        return y, feature, rest, False

    def transition(self, what, te, y, feature, rest, k):
        f, vF, aF = self.motion.state(te, k)
        kind = feature["feature"]
        if what == "rest":
            y = y.copy()
            y[3:6] = 0.0
            return y, feature, True, False
        if what in ("cone+", "cone-"):
            return self.settle(te, y, dict(feature, mode="sliding+" if what == "cone+" else "sliding-"), rest, k)
        if what == "zero_slip":
            return self.settle(te, y, dict(feature, mode="resolve"), rest, k)
        if isinstance(what, tuple) and what[0] == "lambda" and feature.get("third") is not None:
            return self.three_point_lift(te, y, feature, what[1], rest, k)
        if isinstance(what, tuple) and what[0] == "lambda" and feature.get("second") is not None:
            prim = {k: v for k, v in feature.items() if k != "second"}
            sec = feature["second"]
            lam = self.accelerations(feature, te, y, k)[2]
            if lam[1 - what[1]] <= 0:
                new = feat("none")
                if self.emit(self.event_record("contact_break", te, y, prim, new, second=sec)):
                    return y, new, rest, True
                return self.settle(te, y, new, False, k)
            gone, keep = (prim, sec) if what[1] == 0 else (sec, prim)
            keep = dict(keep, mode="frictionless")
            if self.mu_c > 0:
                r = self.rows(feature, te, y, k)[1 - what[1]]
                keep["mode"] = "resolve" if abs(r["wt"]) <= 1e-10 else self.mode_cands(r)[0]
            prim.pop("mode2", None)
            keep.pop("mode2", None)
            if self.emit(self.event_record("lift_off", te, y, prim, keep, second=gone)):
                return y, keep, rest, True
            return self.settle(te, y, keep, rest, k)
        if what == "jam" or (isinstance(what, tuple) and what[0] in ("cone2", "slip2")):
            rows = self.rows(feature, te, y, k)
            cands = [self.mode_cands(r) for r in rows]
            modes = (feature["mode"], feature["mode2"])
            exclude = None
            if what == "jam":
                cands = [["rolling", "sliding+", "sliding-"]] * 2
                exclude = ("rolling", "rolling")
            else:
                j = what[1]
                o = 1 - j
                if what[0] == "slip2" and abs(rows[o]["wt"]) <= 1e-7 and not rest:
                    # one slip stopped, the other's (nearly) too: the one
                    # degree of freedom of two closed gaps has stopped, the
                    # block moves with the finger (exactly)
                    y = y.copy()
                    y[3:5], y[5] = vF, 0.0
                    rows = self.rows(feature, te, y, k)
                    cands = [self.mode_cands(r) for r in rows]
                if abs(rows[o]["wt"]) > 1e-10:
                    cands[o] = [modes[o]] + [m for m in cands[o] if m != modes[o]]
                if what[0] == "cone2":
                    cands[j] = ["sliding+" if what[2] > 0 else "sliding-"]
                else:
                    cands[j] = ["rolling", "sliding-" if modes[j] == "sliding+" else "sliding+"]
            y, fe, rest, stop, settled = self.settle_two(te, y, feature, rest, k, cands, exclude)
            if stop or settled:
                return y, fe, rest, stop
            return self.settle(te, y, fe, rest, k)
        if isinstance(what, tuple) and what[0] == "end2":
            return self.two_point_hand_over(what[1], what[2], te, y, feature, rest, k)
        if what == "third" and self.mu_c == 0 and self.finger.kind == "ellipse":
            j = self.third_distance(y[:2], y[2], f, feature)[1]
            return self.third_impact(te, y, feature, feat("edge", edge=j), k)
        if what == "third":
            # a third contact: not covered here, the push stops there (status -1)
            j = self.third_distance(y[:2], y[2], f, feature)[1]
            prim = {kk: v for kk, v in feature.items() if kk not in ("second", "mode2")}
            self.emit(self.event_record("second_contact", te, y, prim, prim, second=feat("edge", edge=j)))
            self.status = -1
            return y, feature, rest, True
        if what == "second":
            touched = self.other_distance(y[:2], y[2], f, feature)[1]
            cand = dict(feature, second=touched)
            return self.impact_to(te, y, feature, cand, "second_contact", k)
        if isinstance(what, tuple) and what[0] == "lambda":
            if kind == "flush":
                rows = self.rows(feature, te, y, k)
                new = feat("vertex", vertex=rows[1 - what[1]]["vertex"], mode=self.after_flush(rows[1 - what[1]]))
                ev = "vertex"
            else:
                new, ev = feat("none", mode=feature["mode"]), "contact_break"
            if self.emit(self.event_record(ev, te, y, feature, new)):
                return y, new, rest, True
            return self.settle(te, y, new, False, k)
        if what in ("s_lo", "s_hi"):
            i = feature["edge"]
            v = i if what == "s_lo" else (i + 1) % self.nv
            new = feat("vertex", vertex=v, mode=feature["mode"])
            if self.emit(self.event_record("vertex", te, y, feature, new)):
                return y, new, rest, True
            return self.settle(te, y, new, rest, k)
        if isinstance(what, tuple) and what[0] == "cone":
            v = feature["vertex"]
            e = (v - 1) % self.nv if what[1] == 0 else v
            new = feat("edge", edge=e, mode=feature["mode"])
            if self.emit(self.event_record("edge", te, y, feature, new)):
                return y, new, rest, True
            return self.settle(te, y, new, rest, k)
        if isinstance(what, tuple) and what[0] == "land":
            v, w = feature["vertex"], what[1]
            on = self.on_line(y, f)
            if len(on) > 2:
                # three or more corners on the line at once: the line's
                # forces on them are those of two non-negative forces at the
                # outer two, the plastic impact theirs (the pivot, an outer
                # one, stays the primary)
                a, b = (on[-1], on[0]) if v == on[-1] else (on[0], on[-1])
                cand = dict(feat("vertex", vertex=a, mode=feature["mode"]), second=feat("vertex", vertex=b))
                return self.impact_to(te, y, feature, cand, "second_contact", k)
            if w not in ((v - 1) % self.nv, (v + 1) % self.nv):
                if self.mu_c > 0:
                    raise ValueError("two-point contact with finger friction is not covered by the reference")
                cand = dict(feature, second=feat("vertex", vertex=w))
                return self.impact_to(te, y, feature, cand, "second_contact", k)
            e = v if w == (v + 1) % self.nv else w
            cand = feat("flush", edge=e)
            return self.impact_to(te, y, feature, cand, "flush", k)
        if what == "touch":
            cand = self.touch_feature(y, f)
            return self.impact_to(te, y, feature, cand, "contact", k)
        raise RuntimeError(what)

    def on_line(self, y, f, tol=1e-9):
        """A line finger: the corners within tol * R of the line at pose y,
        in the order of their positions along the line's tangent."""
        R = _rot(y[2])
        pts = [y[:2] + R @ self.P[w] - f for w in range(self.nv)]
        on = [w for w in range(self.nv) if self.finger.n @ pts[w] < tol * self.shape.R]
        tl = np.array([-self.finger.n[1], self.finger.n[0]])
        return sorted(on, key=lambda w: tl @ pts[w])

    def touch_feature(self, y, f, tol=1e-9):
        if self.ell:
            return feat("edge", edge=-1)
        d, info = self.outline_distance(y[:2], y[2], f)
        if self.finger.kind == "line":
            g = info
            close = [v for v in range(self.nv) if g[v] - d < tol * self.shape.R]
            if len(close) > 2:
                # caught on three or more corners on the line at once: the
                # outer two's two-point contact, the primary the outer one
                # nearest the corner that touches first
                tl = np.array([-self.finger.n[1], self.finger.n[0]])
                R = _rot(y[2])
                x = {w: tl @ (R @ self.P[w]) for w in close}
                on = sorted(close, key=x.get)
                first = int(np.argmin(g))
                a, b = on[0], on[-1]
                if abs(x[b] - x[first]) < abs(x[a] - x[first]):
                    a, b = b, a
                return dict(feat("vertex", vertex=a), second=feat("vertex", vertex=b))
            if len(close) == 2:
                a, b = close
                if b == (a + 1) % self.nv or a == (b + 1) % self.nv:
                    return feat("flush", edge=a if b == (a + 1) % self.nv else b)
                # two corners of no edge (a hull edge across a notch): their
                # two-point contact, the primary the one that touches first
                first = int(np.argmin(g))
                return dict(feat("vertex", vertex=first), second=feat("vertex", vertex=b if first == a else a))
            return feat("vertex", vertex=int(np.argmin(g)))
        dist, tt = info
        i = int(np.argmin(dist))
        if tt[i] <= 1e-9:
            return feat("vertex", vertex=i)
        if tt[i] >= 1 - 1e-9:
            return feat("vertex", vertex=(i + 1) % self.nv)
        return feat("edge", edge=i)

    def finger_frame_ke(self, z, vF):
        """Kinetic energy per unit mass of z = (vx, vy, omega) in the finger's frame."""
        return 0.5 * ((z[0] - vF[0]) ** 2 + (z[1] - vF[1]) ** 2 + self.rho2 * z[2] ** 2)

    def two_point_landed(self, kind, te, y, frm, cand, to, rows, act, zeta, zp, imp, vF, k, impulses=None):
        """After a two-point impact (velocity zp, impulse imp, contacts act
        taking it): an accumulation that has died down lands on both, the
        event is recorded (`second` the part that touched), and the
        two-point contact `to` goes on."""
        tol = 1e-12 * (1 + np.linalg.norm(zp[:2] - vF) + abs(zp[2]) * self.shape.R)
        zp, dimp, act = self.land_both(rows, act, zp, vF, tol)
        imp = imp + self.mass * dimp
        self.dissipated_impacts.append(self.mass * (self.finger_frame_ke(zeta, vF) - self.finger_frame_ke(zp, vF)))
        prim = {kk: v for kk, v in cand.items() if kk != "second"}
        y = y.copy()
        y[3:6] = zp
        ev = self.event_record(
            kind,
            te,
            y,
            prim if kind == "second_contact" else frm,
            prim,
            before=zeta,
            impulse=[float(imp[0]), float(imp[1])],
        )
        ev["second"] = public(cand["second"])
        if impulses is not None:
            ev["impulses"] = impulses
        self.second_new = True
        if self.emit(ev):
            return y, to, False, True
        return self.after_second_impact(te, y, to, rows, act, zp, vF, k)

    def impact_to(self, te, y, frm, cand, kind, k):
        f, vF, aF = self.motion.state(te, k)
        rows = self.rows(cand, te, y, k)
        zeta = y[3:6].copy()
        two = cand.get("second") is not None  # a second contact, or caught on two corners
        if self.mu_c > 0 and two:
            zp, imp, act = self.coulomb_impact_two(rows, zeta, vF)
            to = dict(cand, mode2="resolve")
            return self.two_point_landed(kind, te, y, frm, cand, to, rows, act, zeta, zp, imp, vF, k)
        if self.mu_c > 0:
            if len(rows) == 2:
                zp, imp, md, act = self.coulomb_impact_flush(rows, zeta, vF)
                to = dict(cand, mode=md) if len(act) == 2 else feat("vertex", vertex=rows[act[0]]["vertex"], mode=md)
            else:
                zp, imp, md = self.coulomb_impact(rows[0], zeta, vF)
                to = dict(cand, mode=md)
            self.dissipated_impacts.append(self.mass * (self.finger_frame_ke(zeta, vF) - self.finger_frame_ke(zp, vF)))
            y = y.copy()
            y[3:6] = zp
            ev = self.event_record(kind, te, y, frm, to, before=zeta, impulse=[float(imp[0]), float(imp[1])])
            if self.emit(ev):
                return y, to, False, True
            return self.settle(te, y, to, False, k)
        zp, Lam, act = self.impact(rows, zeta, vF)
        if two:
            imp = sum(self.mass * L * r["G"][:2] for L, r in zip(Lam, rows))
            impulses = [float(self.mass * L * r["scale"]) for L, r in zip(Lam, rows)]
            return self.two_point_landed(kind, te, y, frm, cand, cand, rows, act, zeta, zp, imp, vF, k, impulses)
        if cand["feature"] == "flush" and len(act) == 1:
            to = feat("vertex", vertex=rows[act[0]]["vertex"])
        elif not act:
            to = frm if frm["feature"] != "none" else cand
        else:
            to = cand
        imp = sum(self.mass * L * r["G"][:2] for L, r in zip(Lam, rows))
        self.dissipated_impacts.append(self.mass * (self.finger_frame_ke(zeta, vF) - self.finger_frame_ke(zp, vF)))
        y = y.copy()
        y[3:6] = zp
        ev = self.event_record(kind, te, y, frm, to, before=zeta, impulse=[float(imp[0]), float(imp[1])])
        ev["impulses"] = [float(self.mass * L * r["scale"]) for L, r in zip(Lam, rows)]
        if self.emit(ev):
            return y, to, False, True
        return self.settle(te, y, to, False, k)

    # ------------------------------------------------------------------
    # three-point contact (an ellipse finger, frictionless): the block is
    # held by three gap rows (rank 3); the same unit-normal rows and
    # Delassus solve as two points, a plastic impact over all three
    # ------------------------------------------------------------------
    def third_impact(self, te, y, feature, third, k):
        f, vF, aF = self.motion.state(te, k)
        cand = dict(feature, third=third)
        rows = self.rows(cand, te, y, k)
        zeta = y[3:6].copy()
        zp, Lam, act = self.impact(rows, zeta, vF)
        imp = sum(self.mass * L * r["G"][:2] for L, r in zip(Lam, rows))
        self.dissipated_impacts.append(self.mass * (self.finger_frame_ke(zeta, vF) - self.finger_frame_ke(zp, vF)))
        y = y.copy()
        y[3:6] = zp
        prim = {kk: v for kk, v in feature.items() if kk not in ("second", "third", "mode2")}
        ev = self.event_record("second_contact", te, y, prim, prim, before=zeta, impulse=[float(imp[0]), float(imp[1])])
        ev["second"] = public(third)
        ev["impulses"] = [float(self.mass * L * r["scale"]) for L, r in zip(Lam, rows)]
        if self.emit(ev):
            return y, cand, False, True
        if len(act) != 3:
            raise ValueError("a three-point impact that leaves a contact is not covered by the reference")
        return self.settle(te, y, cand, False, k)

    def three_point_lift(self, te, y, feature, j, rest, k, settle=True):
        """Contact j (0 primary, 1 second, 2 third) of a three-point contact
        lets go; the other two go on as a two-point contact."""
        parts = [{kk: v for kk, v in feature.items() if kk not in ("second", "third", "mode2")}]
        parts += [feature["second"], feature["third"]]
        keep = [parts[i] for i in range(3) if i != j]
        new = dict(keep[0], mode="frictionless", second=keep[1])
        ev = self.event_record("lift_off", te, y, parts[0], keep[0], second=parts[j])
        if self.emit(ev):
            return y, new, rest, True
        if not settle:
            return y, new, rest, False
        return self.settle(te, y, new, rest, k)

    # ------------------------------------------------------------------
    def record(self, t, y, feature, rest, k):
        f = self.motion.state(t, k)[0]
        kind = feature["feature"]
        rec = dict(t=float(t), feature=kind, edge=feature["edge"], vertex=feature["vertex"])
        rec.update(x=y[0], y=y[1], theta=y[2], vx=y[3], vy=y[4], omega=y[5], finger_x=f[0], finger_y=f[1])
        rec["mode"] = self.cur_mode
        rec["tangential_force"] = 0.0
        rec["slip"] = math.nan
        if kind == "none":
            rec.update(u=math.nan, s=math.nan, normal_force=0.0, gap=0.0, forces=[])
        else:
            A, al, lam, rows = self.accelerations(feature, t, y, k)
            if "T" in rows[0] and (len(rows) == 1 or feature.get("second") is not None or kind == "flush"):
                rec["tangential_force"] = self.mass * rows[0]["T"]
                rec["slip"] = rows[0]["wt"]
            N = [self.mass * L * r["scale"] for L, r in zip(lam, rows)]
            rec["forces"] = N
            rec["normal_force"] = float(sum(N)) if kind == "flush" else float(N[0])
            rec["gap"] = float(max(abs(r["phi"]) for r in rows))
            if kind == "flush":
                us = [r["u"] for r in rows]
                rec["u"] = float((N[0] * us[0] + N[1] * us[1]) / (N[0] + N[1])) if sum(N) > 0 else 0.5 * sum(us)
            else:
                rec["u"] = rows[0]["u"]
            rec["s"] = rows[0]["s"] if kind == "edge" else math.nan
        sec = feature.get("second")
        if sec is None:
            rec.update(second_feature="none", second_edge=-1, second_vertex=-1, second_u=math.nan, second_s=math.nan)
            rec["second_normal_force"] = 0.0
            rec["second_mode"] = "frictionless"
        else:
            r2 = rows[1]
            rec.update(second_feature=sec["feature"], second_edge=sec["edge"], second_vertex=sec["vertex"])
            rec.update(second_u=r2["u"], second_s=r2["s"], second_normal_force=float(N[1]))
            rec["second_mode"] = mode_name(feature.get("mode2", "frictionless"))
        third = feature.get("third")
        if third is None:
            rec.update(third_feature="none", third_edge=-1, third_normal_force=0.0)
        else:
            rec.update(third_feature=third["feature"], third_edge=third["edge"], third_normal_force=float(N[2]))
        rec["penetration"] = self.penetration(y[:2], y[2], f)
        rec["kinetic_energy"] = 0.5 * self.mass * (y[3] ** 2 + y[4] ** 2 + self.rho2 * y[5] ** 2)
        rec["work_contact"] = self.mass * self.work[0]
        rec["work_friction"] = self.mass * self.work[1]
        self.samples.append(rec)

    def output(self):
        keys = [k for k in self.samples[0] if k not in ("forces",)]
        res = {}
        for key in keys:
            vals = [r[key] for r in self.samples]
            res[key] = np.array(
                vals,
                dtype=object if key in ("feature", "mode", "second_feature", "second_mode", "third_feature") else None,
            )
        res["feature"] = np.array([str(v) for v in res["feature"]])
        res["second_feature"] = np.array([str(v) for v in res["second_feature"]])
        res["second_mode"] = np.array([str(v) for v in res["second_mode"]])
        res["third_feature"] = np.array([str(v) for v in res["third_feature"]])
        res["mode"] = np.array([str(v) for v in res["mode"]])
        if self.finger.kind != "line":
            for key in ("u", "second_u"):
                u = res[key]
                ok = ~np.isnan(u)
                u[ok] = _wrap(u[ok])
        res["forces"] = [r["forces"] for r in self.samples]
        res["events"] = self.events
        res["status"] = self.status
        res["nfev"] = self.nfev
        res["impact_dissipation"] = self.dissipated_impacts
        return res


def reference_simulate_handover(scenario: dict, t_eval=None, **kw) -> dict:
    """Simulate a scenario through every hand-over.  Arrays t, u, s, edge,
    vertex, feature, x, y, theta, vx, vy, omega, finger_x, finger_y,
    normal_force, gap (largest active |phi|), penetration (of the whole
    outline into the finger, m), kinetic_energy, work_contact, work_friction;
    events (dicts t, kind, from, to, state after; impacts: before, impulse
    [Px, Py] in N s, impulses per contact); status."""
    sc = copy.deepcopy(scenario)
    if t_eval is None:
        t_eval = sample_times(sc)
    rtol = kw.pop("rtol", 1e-12)
    atol = kw.pop("atol", 1e-14)
    return HandoverModel(sc, **kw).run(t_eval, rtol=rtol, atol=atol)
