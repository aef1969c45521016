"""Reference simulator with Coulomb friction at the finger contact.

Extends :mod:`reference.simulator` (Newton-Euler on the object, the finger
force imposed through a Lagrange multiplier on the support-function gap phi)
with a tangential force.  Nothing here follows pushsense or the seed paper's
closed forms (36)-(38), (45)-(46); (38) is used only as a self-check.

Contact frame (all cases)
-------------------------
n   = grad_d phi, the unit contact normal pointing from the finger into the
      object (the finger's outward normal);
t   = J n = (-n_y, n_x), the finger's counter-clockwise unit tangent, which is
      the direction in which the finger contact parameter u increases for
      every finger type (disk/ellipse: u is the polar angle of the contact
      about the finger centre, increasing counter-clockwise; line: u is the
      distance along (-n_y, n_x));
r   = p_c - X, the object's contact point (its support point in direction -n)
      relative to the centroid;
w   = V + omega J r - v_F, the velocity of the object's material point at the
      contact relative to the finger; slip w_t = t . w.

The finger force on the object is F = N n + T t (newtons) at p_c: N >= 0 the
normal force, T its component along t.  Per unit mass (L = N/m, tau = T/m):

    A     = A_f + L n + tau t
    alpha = alpha_f + (L g_theta + tau (r x t)) / rho^2        (g_theta = r x n)

with (A_f, alpha_f) the support friction.  Constraints at acceleration level:

    gap  : phi_ddot + 2 k phi_dot + k^2 phi = 0        (as in simulator.py)
    slip : d/dt w_t + k w_t = 0,
           d/dt w_t = t.(A - a_F) + alpha (r x t) - omega^2 (t.r) - (t.n_dot)(n.w)

(the body-frame motion of the contact point is along t, so it drops out of
t . d/dt w, and t_dot = -(t.n_dot) n).  Both are linear in (L, tau):

    M [L, tau]^T = -[q_n, q_t],   M = [[1 + gth^2/rho^2, gth bt/rho^2],
                                       [gth bt/rho^2,    1 + bt^2/rho^2]]

(gth = r x n, bt = r x t), the inverse effective mass at the contact.

Modes
-----
* frictionless (mu_c = 0): tau = 0.
* rolling: both constraints, (L, tau) from the 2x2 system.
* sliding on side sigma = +-1: tau = sigma mu_c L, the gap constraint alone:
  L (M_nn + sigma mu_c M_nt) = -q_n.  The coefficient
      D = 1 + gth (gth + sigma mu_c bt) / rho^2 = 1 + (a^2 - sigma mu_c a b)/rho^2
  (a = t.r, b = n.r) must be positive; D <= 0 is the Painleve case, where
  sliding has no consistent normal force: the reference raises PainleveError.
  With D > 0 and rolling infeasible at zero slip, d/dt w_t = S (tau - tau_r)
  (S > 0 the Schur complement of M) has the sign -sigma: the slip then grows
  against the force, as Coulomb's law asks.

Mode rule (the one pushsense implements):
* at zero slip (the start, or the slip reaching zero while sliding):
  solve rolling -> (N_r, T_r); rolling if N_r > 0 and |T_r| <= mu_c N_r, else
  sliding with sigma = sign(T_r);
* nonzero slip at the start (|w_t| > zero_slip_tol = 1e-12 m/s; a start "at
  the finger's velocity" has |w_t| ~ 1e-18 from rounding): sliding with
  sigma = -sign(w_t);
* rolling -> sliding (sigma = sign T) when |T| reaches mu_c N (event);
* sliding -> re-resolve at zero slip when w_t reaches 0 (event); this can
  give sliding on the other side (a slip reversal), kept in `mode_changes`
  but not a change of the mode string (`mode_change_times`);
* at a finger-acceleration switch the rolling force jumps: if it leaves the
  cone there, the contact starts sliding at the switch time;
* N reaching 0 (event) stops the trajectory (contact_break).
From rest (object and finger at rest) the support friction acts along each
point's acceleration, which depends on the mode's multipliers: the fixed point
(A, alpha) = NewtonEuler_mode(friction(A, alpha)) is solved for the rolling
hypothesis first and, if its force leaves the cone, for sliding.

Integration: DOP853 at rtol 1e-12, atol 1e-14, restarted at every sample, at
every finger-acceleration switch and at every mode change (solve_ivp terminal
events, located by scipy's root finder on the dense output).
"""

from __future__ import annotations

import copy
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from . import gap as G
from .shapes import EllipseShape
from .simulator import _J, ReferenceModel, _cross, _wrap, sample_times

ROLLING = "rolling"
FRICTIONLESS = "frictionless"


class PainleveError(RuntimeError):
    """Sliding hypothesised where its normal-force coefficient D <= 0."""


def mode_name(mode):
    """internal mode -> contract string ('sliding+' / 'sliding-' -> 'sliding')"""
    return "sliding" if mode.startswith("sliding") else mode


def _side(mode):
    return 1.0 if mode == "sliding+" else -1.0


def _sliding(sigma):
    return "sliding+" if sigma > 0 else "sliding-"


class ContactFrictionModel(ReferenceModel):
    """ReferenceModel with finger-contact friction mu_c."""

    def __init__(self, scenario, baumgarte=20.0, slip_baumgarte=None, zero_slip_tol=1e-12):
        sc0 = copy.deepcopy(scenario)
        self.mu_c = float(sc0.get("contact_friction", 0.0))
        if self.mu_c < 0:
            raise ValueError("contact_friction must be >= 0")
        sc0["contact_friction"] = 0.0
        super().__init__(sc0, baumgarte=baumgarte)
        self.sc = scenario
        self.kt = baumgarte if slip_baumgarte is None else slip_baumgarte
        self.zero_slip_tol = zero_slip_tol
        self._cache_key = None
        self._cache_val = None
        self.min_D = math.inf  # smallest sliding coefficient D seen

    # -- contact geometry at a state ------------------------------------
    def geometry(self, t, y, k):
        X, th, V, om = y[0:2], y[2], y[3:5], y[5]
        f, vF, aF = self.motion.state(t, k)
        d = X - f
        phi, g, H = self.contact.eval(d, th)
        gd, gth = g[:2], g[2]
        n = gd / math.hypot(gd[0], gd[1])
        tan = _J(n)
        if self.contact.kind == "edge":
            pc = f + self.finger.support_point(n) + phi * n
        else:
            c, s = math.cos(th), math.sin(th)
            Rm = np.array([[c, -s], [s, c]])
            QO = Rm @ np.diag([self.shape.a**2, self.shape.b**2]) @ Rm.T
            pc = X - G.support_grad(n, QO)
        r = pc - X
        zdot = np.array([V[0] - vF[0], V[1] - vF[1], om])
        w = V + om * _J(r) - vF
        ndot = H[:2, :] @ zdot
        bt = _cross(r, tan)
        phid = g @ zdot
        cn = zdot @ H @ zdot + 2 * self.k * phid + self.k**2 * phi
        wt = float(tan @ w)
        ct = -om * om * (tan @ r) - (tan @ ndot) * (n @ w) + self.kt * wt
        rho2 = self.rho2
        M = np.array(
            [
                [gd @ gd + gth * gth / rho2, gd @ tan + gth * bt / rho2],
                [tan @ gd + bt * gth / rho2, 1.0 + bt * bt / rho2],
            ]
        )
        return dict(
            th=th,
            V=V,
            om=om,
            vF=vF,
            aF=aF,
            phi=phi,
            g=g,
            gd=gd,
            gth=gth,
            n=n,
            tan=tan,
            r=r,
            bt=bt,
            w=w,
            wt=wt,
            cn=cn,
            ct=ct,
            M=M,
            zdot=zdot,
        )

    # -- multipliers for a mode, given the support friction ---------------
    def newton_euler(self, geo, Af, alf, mode):
        gd, gth, tan, bt, aF = geo["gd"], geo["gth"], geo["tan"], geo["bt"], geo["aF"]
        qn = gd @ (Af - aF) + gth * alf + geo["cn"]
        M = geo["M"]
        if mode == FRICTIONLESS:
            L, tau = -qn / M[0, 0], 0.0
        elif mode == ROLLING:
            qt = tan @ (Af - aF) + bt * alf + geo["ct"]
            L, tau = np.linalg.solve(M, -np.array([qn, qt]))
        else:
            sig = _side(mode)
            D = M[0, 0] + sig * self.mu_c * M[0, 1]
            self.min_D = min(self.min_D, D)
            if not D > 0:
                raise PainleveError(f"sliding ({mode}) normal-force coefficient D = {D:.3e} <= 0")
            L = -qn / D
            tau = sig * self.mu_c * L
        A = Af + L * gd + tau * tan
        al = alf + (L * gth + tau * bt) / self.rho2
        return A, al, float(L), float(tau)

    def at_rest(self, y):
        return self.fric is not None and y[3] == 0.0 and y[4] == 0.0 and y[5] == 0.0

    def rest_fixed_point(self, geo, mode):
        """Support friction at the acceleration field (Section 2.3), solved
        jointly with the mode's multipliers."""
        th = geo["th"]
        A0, al0, _, _ = self.newton_euler(geo, np.zeros(2), 0.0, mode)
        sA = max(np.linalg.norm(A0), 1e-300)
        sal = max(abs(al0), sA / self.shape.R)

        def F(x):
            A, al = x[:2] * sA, x[2] * sal
            Af, alf = self.friction_acc(th, A, al)
            A1, al1, _, _ = self.newton_euler(geo, Af, alf, mode)
            return np.array([(A1[0] - A[0]) / sA, (A1[1] - A[1]) / sA, (al1 - al) / sal])

        x = np.array([A0[0] / sA, A0[1] / sA, al0 / sal])
        for _ in range(4):
            x, info, ier, msg = fsolve(F, x, xtol=1e-15, full_output=True)
        res = float(np.max(np.abs(F(x))))
        if res > 1e-12:
            raise RuntimeError(f"initial-motion fixed point ({mode}) not solved: residual {res:.2e}")
        return x[:2] * sA, float(x[2] * sal)

    def solve(self, t, y, k, mode):
        """(A, alpha, L, tau, Af, alpha_f, geo) at a state in a mode."""
        key = (t, y.tobytes(), k, mode)
        if key == self._cache_key:
            return self._cache_val
        geo = self.geometry(t, y, k)
        if self.at_rest(y):
            A, al = self.rest_fixed_point(geo, mode)
            Af, alf = self.friction_acc(geo["th"], A, al)
        else:
            Af, alf = self.friction_acc(geo["th"], geo["V"], geo["om"])
        A, al, L, tau = self.newton_euler(geo, Af, alf, mode)
        val = (A, al, L, tau, Af, alf, geo)
        self._cache_key, self._cache_val = key, val
        return val

    # -- mode rule ----------------------------------------------------------
    def resolve_zero_slip(self, t, y, k):
        """Mode at zero slip: rolling if its force is in the cone, else sliding
        on the side where the rolling force leaves it."""
        _, _, L, tau, *_ = self.solve(t, y, k, ROLLING)
        if L > 0 and abs(tau) <= self.mu_c * L:
            return ROLLING
        return _sliding(1.0 if tau > 0 else -1.0)

    def initial_mode(self, y):
        if self.mu_c == 0.0:
            return FRICTIONLESS
        geo = self.geometry(0.0, y, 0)
        if abs(geo["wt"]) <= self.zero_slip_tol:
            return self.resolve_zero_slip(0.0, y, 0)
        return _sliding(-1.0 if geo["wt"] > 0 else 1.0)

    # -- right-hand side and events -----------------------------------------
    def rhs(self, t, y, k, mode):
        A, al, L, tau, Af, alf, geo = self.solve(t, y, k, mode)
        V, om = y[3:5], y[5]
        gd, gth, tan, bt, vF = geo["gd"], geo["gth"], geo["tan"], geo["bt"], geo["vF"]
        Pc = L * (gd @ V + gth * om) + tau * (tan @ V + bt * om)  # contact power / m
        Pf = Af @ V + self.rho2 * alf * om  # support friction power / m
        PF = (L * gd + tau * tan) @ vF  # F . v_F / m
        Ps = tau * geo["wt"]  # slip power / m
        return np.array([V[0], V[1], om, A[0], A[1], al, Pc, Pf, PF, Ps])

    def events(self, mode):
        def brk(t, y, k, m):
            return self.solve(t, y, k, m)[2]

        brk.terminal, brk.direction = True, -1
        evs = [("contact_break", brk)]
        if mode == ROLLING:

            def up(t, y, k, m):
                _, _, L, tau, *_ = self.solve(t, y, k, m)
                return tau - self.mu_c * L

            def down(t, y, k, m):
                _, _, L, tau, *_ = self.solve(t, y, k, m)
                return tau + self.mu_c * L

            up.terminal, up.direction = True, 1
            down.terminal, down.direction = True, -1
            evs += [("cone+", up), ("cone-", down)]
        elif mode != FRICTIONLESS:
            sig = _side(mode)

            # sliding sigma has slip of sign -sigma; it ends when sigma*w_t rises through 0
            def stick(t, y, k, m):
                return sig * self.geometry(t, y, k)["wt"]

            stick.terminal, stick.direction = True, 1
            evs += [("zero_slip", stick)]
        return evs

    # -- run -------------------------------------------------------------------
    def run(self, t_eval, rtol=1e-12, atol=1e-14, method="DOP853"):
        t_eval = np.asarray(t_eval, float)
        y = np.concatenate([self.initial_state(), [0.0, 0.0]])
        T = self.motion.T
        nodes = np.unique(np.concatenate([t_eval, [tt for tt in T if 0 < tt < t_eval[-1]]]))
        if nodes[0] != 0.0:
            nodes = np.concatenate([[0.0], nodes])
        mode = mode0 = self.initial_mode(y)
        states = {0.0: y.copy()}
        psis = {0.0: getattr(self.contact, "psi", None)}
        switches = {float(tt) for tt in T[1:]}
        changes = []  # dicts t, frm, to (internal names), why, slip, forces
        nfev = 0
        stop = None
        for t0, t1 in zip(nodes[:-1], nodes[1:]):
            k = self.motion.segment(0.5 * (t0 + t1))
            # a finger-acceleration switch makes the rolling force jump
            if mode == ROLLING and float(t0) in switches:
                new = self.resolve_zero_slip(t0, y, k)
                if new != ROLLING:
                    kb = self.motion.segment(np.nextafter(t0, -np.inf))
                    before = self.solve(t0, y, kb, mode)
                    after = self.solve(t0, y, k, new)
                    changes.append(
                        dict(
                            t=float(t0),
                            frm=mode,
                            to=new,
                            why="finger_switch",
                            slip=before[6]["wt"],
                            force_before=(self.mass * before[2], self.mass * before[3]),
                            force_after=(self.mass * after[2], self.mass * after[3]),
                        )
                    )
                    mode = new
            tc = t0
            while tc < t1:
                if self.solve(tc, y, k, mode)[2] < 0:
                    # the (re)chosen mode would pull: the contact breaks here
                    stop = dict(t=float(tc), kind="contact_break")
                    break
                evs = self.events(mode)
                sol = solve_ivp(
                    self.rhs,
                    (tc, t1),
                    y,
                    method=method,
                    rtol=rtol,
                    atol=atol,
                    args=(k, mode),
                    events=[e for _, e in evs],
                )
                if not sol.success:
                    raise RuntimeError(f"integration failed at t={tc}: {sol.message}")
                nfev += sol.nfev
                if sol.status == 1:
                    hits = [(float(te[0]), i) for i, te in enumerate(sol.t_events) if len(te)]
                    te, i = min(hits)
                    ye = sol.y_events[i][0]
                    kind = evs[i][0]
                    y, tc = ye.copy(), te
                    if kind == "contact_break":
                        stop = dict(t=te, kind="contact_break")
                        break
                    if kind == "zero_slip":
                        new = self.resolve_zero_slip(te, y, k)
                        if new == mode:
                            raise RuntimeError(f"slip reached zero at t={te} but {mode} persists")
                    else:
                        new = "sliding+" if kind == "cone+" else "sliding-"
                    before = self.solve(te, y, k, mode)
                    after = self.solve(te, y, k, new)
                    changes.append(
                        dict(
                            t=te,
                            frm=mode,
                            to=new,
                            why=kind,
                            slip=before[6]["wt"],
                            force_before=(self.mass * before[2], self.mass * before[3]),
                            force_after=(self.mass * after[2], self.mass * after[3]),
                        )
                    )
                    mode = new
                else:
                    y, tc = sol.y[:, -1].copy(), t1
            if stop is not None:
                break
            states[float(t1)] = y.copy()
            psis[float(t1)] = getattr(self.contact, "psi", None)
        t_out = [float(t) for t in t_eval if float(t) in states]
        return self._output(t_out, states, psis, mode0, changes, stop, nfev)

    def _output(self, t_out, states, psis, mode0, changes, stop, nfev):
        keys = (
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
            "tangential_force",
            "slip",
            "gap",
            "finger_x",
            "finger_y",
            "work_contact",
            "work_friction",
            "work_finger",
            "work_slip",
            "kinetic_energy",
            "D_sliding",
            "ax",
            "ay",
            "omega_dot",
        )
        out = {key: [] for key in keys}
        mode_out = []
        m = self.mass
        last = t_out[-1]
        for t in t_out:
            yy = states[t]
            left = t == last and stop is None
            k = self.motion.segment(np.nextafter(t, -np.inf) if left and t > 0 else t)
            mode = mode0
            for c in changes:
                if c["t"] <= t:
                    mode = c["to"]
            if self.contact.kind == "ell_ell":
                self.contact.psi = psis[t]
            f, vF, aF = self.motion.state(t, k)
            X, th = yy[0:2], yy[2]
            u, s, phi, yF, yO = self.contact.recover(X, th, f)
            A, al, L, tau, Af, alf, geo = self.solve(t, yy, k, mode)
            M = geo["M"]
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
            out["tangential_force"].append(m * tau)
            out["slip"].append(geo["wt"])
            out["gap"].append(phi)
            out["finger_x"].append(f[0])
            out["finger_y"].append(f[1])
            out["work_contact"].append(m * yy[6])
            out["work_friction"].append(m * yy[7])
            out["work_finger"].append(m * yy[8])
            out["work_slip"].append(m * yy[9])
            out["kinetic_energy"].append(0.5 * m * (yy[3] ** 2 + yy[4] ** 2 + self.rho2 * yy[5] ** 2))
            out["D_sliding"].append([M[0, 0] + sg * self.mu_c * M[0, 1] for sg in (1.0, -1.0)])
            out["ax"].append(A[0])
            out["ay"].append(A[1])
            out["omega_dot"].append(al)
            mode_out.append(mode)
        res = {key: np.array(v) for key, v in out.items()}
        res["u"] = _wrap(res["u"]) if self.finger.kind != "line" else res["u"]
        if isinstance(self.shape, EllipseShape):
            res["s"] = np.unwrap(res["s"])
        res["mode_internal"] = np.array(mode_out)
        res["mode"] = np.array([mode_name(md) for md in mode_out])
        res["mode_changes"] = [
            dict(c, frm=mode_name(c["frm"]), to=mode_name(c["to"]), side_from=c["frm"], side_to=c["to"])
            for c in changes
        ]
        res["mode_change_times"] = np.array([c["t"] for c in changes if mode_name(c["frm"]) != mode_name(c["to"])])
        res["stop"] = stop
        res["status"] = 0 if stop is None else 1
        res["nfev"] = nfev
        res["nfric"] = self.nfric
        res["min_D"] = self.min_D
        return res


def reference_simulate_cf(scenario: dict, t_eval=None, **kw) -> dict:
    """Simulate a contract scenario with finger-contact friction.

    Returns arrays t, u, s, x, y, theta, vx, vy, omega, normal_force,
    tangential_force (component of the finger force on the object along the
    finger's CCW tangent, the direction of increasing u), slip (w_t), mode
    (contract strings), plus diagnostics; `mode_changes` (list of dicts t,
    frm, to, why) and `mode_change_times` (changes of the mode string);
    `stop` (None or the contact_break event) and `status`.
    """
    if t_eval is None:
        t_eval = sample_times(scenario)
    rtol = kw.pop("rtol", 1e-12)
    atol = kw.pop("atol", 1e-14)
    model = ContactFrictionModel(scenario, **kw)
    return model.run(t_eval, rtol=rtol, atol=atol)


def mode_sequence(modes):
    """run-length encoding of a per-sample mode array"""
    seq = []
    for md in modes:
        md = str(md)
        if not seq or seq[-1] != md:
            seq.append(md)
    return seq
