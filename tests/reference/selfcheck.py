"""Self-checks of the reference (run: cd tests && python -m reference.selfcheck [friction|sim|extras|contact|all]).

Friction: analytic values (pure rotation of a square and a disk, eq 16),
decomposition A vs B, tolerance refinement, symmetries, homogeneity, the
fast evaluator vs the brute force, and an independent 1-D polar quadrature
(scipy.quad) for convex polygons.
Simulator: residuals (gap, tangency, point mismatch), rtol convergence,
Baumgarte independence, Radau vs DOP853, brute-force vs fast friction,
energy balance, mass independence, u - theta = const for the disk.
Contact friction: the same sensitivities for the rolling / sliding cases,
with the mode-change times, and the from-rest fixed point against V(h).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from .fastfriction import make_friction
from .friction import friction_integrals_shape as fis
from .friction import irc
from .shapes import make_shape


def measure(a, b, sh):
    return float(np.abs(np.asarray(a[0]) - np.asarray(b[0])).sum() / sh.area + abs(a[1] - b[1]) / (sh.area * sh.R))


def random_star(rng, n, size):
    while True:
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        g = np.diff(np.r_[ang, ang[0] + 2 * np.pi])
        if g.min() > 0.15 and g.max() < 0.9 * np.pi:
            break
    r = size * rng.uniform(0.3, 1.0, n)
    return np.c_[r * np.cos(ang), r * np.sin(ang)] + rng.normal(size=2) * size


def polar_quad(sh, v, om):
    """The paper's (18) by scipy.quad over the ray angle, for a convex polygon
    with c strictly inside: a third, 1-D, formulation."""
    from scipy.integrate import quad

    c = irc(v, om)
    V = sh.vertices - c
    ang = np.sort(np.arctan2(V[:, 1], V[:, 0]))
    n = len(V)

    def r2(phi):
        e = np.array([math.cos(phi), math.sin(phi)])
        best = np.inf
        for i in range(n):
            a, b = V[i], V[(i + 1) % n]
            d = b - a
            den = e[0] * d[1] - e[1] * d[0]
            if abs(den) < 1e-300:
                continue
            t = (a[0] * d[1] - a[1] * d[0]) / den
            sgm = (e[0] * a[1] - e[1] * a[0]) / den * -1
            if t > 0 and -1e-12 <= sgm <= 1 + 1e-12:
                best = min(best, t)
        return best

    s = 1.0 if om > 0 else -1.0
    brk = list(ang) + [ang[0] + 2 * np.pi]
    I1 = np.zeros(2)
    I2 = 0.0
    for a0, a1 in zip(brk[:-1], brk[1:]):
        kw = dict(epsabs=1e-17, epsrel=1e-14, limit=200)
        I1[0] += quad(lambda p: -math.sin(p) * r2(p) ** 2 / 2, a0, a1, **kw)[0]
        I1[1] += quad(lambda p: math.cos(p) * r2(p) ** 2 / 2, a0, a1, **kw)[0]
        I2 += quad(lambda p: (c[0] * math.cos(p) + c[1] * math.sin(p)) * r2(p) ** 2 / 2 + r2(p) ** 3 / 3, a0, a1, **kw)[
            0
        ]
    return s * I1, s * I2


def check_friction(n_random=300, seed=7):
    rng = np.random.default_rng(seed)
    out = {}
    sq = make_shape({"type": "polygon", "vertices": [[-1, -1], [1, -1], [1, 1], [-1, 1]]})
    ex = 4 / 3 * (math.sqrt(2) + math.log(1 + math.sqrt(2)))
    disk = make_shape({"type": "ellipse", "a": 1, "b": 1})
    e = []
    for m in "AB":
        I1, I2 = fis(sq, [0, 0], 1.0, method=m)
        e.append(np.abs(I1).sum() / 4 + abs(I2 - ex) / (4 * math.sqrt(2)))
        I1, I2 = fis(disk, [0, 0], -2.0, method=m)
        e.append(np.abs(I1).sum() / math.pi + abs(I2 + 2 * math.pi / 3) / math.pi)
    out["analytic pure rotation (square, disk)"] = max(e)
    worst_ab = worst_tol = worst_fast = worst_sym = worst_eq16 = worst_polar = 0.0
    tmax = 0.0
    for trial in range(n_random):
        ell = trial % 3 == 0
        if ell:
            sh = make_shape({"type": "ellipse", "a": rng.uniform(0.01, 0.1), "b": rng.uniform(0.01, 0.1)})
        else:
            sh = make_shape(
                {"type": "polygon", "vertices": random_star(rng, int(rng.integers(3, 13)), rng.uniform(0.01, 0.1))}
            )
        om = rng.choice([-1, 1]) * rng.uniform(0.1, 2)
        mode = trial % 5
        if mode == 0:
            k = 10 ** rng.uniform(-9, 3)
            d = rng.normal(size=2)
            d /= np.linalg.norm(d)
            v = d * abs(om) * sh.R / k
        else:
            if not ell:
                V = sh.vertices
                i = rng.integers(len(V))
                j = (i + 1) % len(V)
                c = {
                    1: V[i],
                    2: V[i] + rng.uniform() * (V[j] - V[i]),
                    3: rng.uniform(-1.5, 1.5, 2) * sh.R,
                    4: V[i] + rng.uniform() * (V[j] - V[i]) + rng.normal(size=2) * sh.R * 10 ** rng.uniform(-12, -3),
                }[mode]
            else:
                t = rng.uniform(0, 2 * np.pi)
                bp = np.array([sh.a * np.cos(t), sh.b * np.sin(t)])
                c = {
                    1: bp,
                    2: bp,
                    3: rng.uniform(-1.5, 1.5, 2) * sh.R,
                    4: bp * (1 + rng.choice([-1, 1]) * 10 ** rng.uniform(-12, -3)),
                }[mode]
            v = np.array([om * c[1], -om * c[0]])
        if rng.uniform() < 0.1:
            v = np.zeros(2)
        t0 = time.time()
        rA = fis(sh, v, om, method="A")
        tmax = max(tmax, time.time() - t0)
        rB = fis(sh, v, om, method="B")
        rB2 = fis(sh, v, om, method="B", tol=1e-16)
        worst_ab = max(worst_ab, measure(rA, rB, sh))
        worst_tol = max(worst_tol, measure(rA, rB2, sh))
        if not ell:
            worst_fast = max(worst_fast, measure(rA, make_friction(sh)(v, om), sh))
        # symmetries: reversal (v, om) -> (-v, -om) negates; positive scaling invariant;
        # rotation of the body by 90 deg (ellipse: swap a, b) rotates I1, keeps I2
        rn = fis(sh, -v, -om)
        rs = fis(sh, 3.7 * v, 3.7 * om)
        worst_sym = max(worst_sym, measure(rA, (-rn[0], -rn[1]), sh), measure(rA, rs, sh))
        if ell:
            sh2 = make_shape({"type": "ellipse", "a": sh.b, "b": sh.a})
        else:
            sh2 = make_shape({"type": "polygon", "vertices": sh.vertices @ np.array([[0, 1], [-1, 0]])})
        rr = fis(sh2, np.array([-v[1], v[0]]), om)
        worst_sym = max(worst_sym, measure((np.array([-rA[0][1], rA[0][0]]), rA[1]), rr, sh))
        # eq 16
        if np.any(v != 0):
            r0 = fis(sh, v, 0.0)
            worst_eq16 = max(worst_eq16, measure(r0, (sh.area * v / np.linalg.norm(v), 0.0), sh))
    # third formulation: the paper's polar (18) by scipy.quad, convex polygons, c inside
    for _trial in range(20):
        n = int(rng.integers(3, 9))
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        if np.diff(np.r_[ang, ang[0] + 2 * np.pi]).max() > 0.9 * np.pi:
            continue
        sz = rng.uniform(0.01, 0.1)
        sh = make_shape({"type": "polygon", "vertices": np.c_[np.cos(ang), np.sin(ang)] * sz})
        tri = sh.triangulate()[0]
        w = rng.dirichlet([1, 1, 1])
        c = w @ tri
        om = rng.choice([-1, 1]) * rng.uniform(0.1, 2)
        v = np.array([om * c[1], -om * c[0]])
        worst_polar = max(worst_polar, measure(fis(sh, v, om), polar_quad(sh, v, om), sh))
    out["A vs B (random polygons, ellipses; c anywhere/on edge/vertex/near)"] = worst_ab
    out["A vs B at tol 1e-16"] = worst_tol
    out["fast (closed-form fan / fixed Gauss) vs brute, polygons"] = worst_fast
    out["symmetries (reversal, scaling, 90-deg rotation)"] = worst_sym
    out["eq 16 (omega = 0)"] = worst_eq16
    out["vs 1-D polar quad of (18), convex, c inside"] = worst_polar
    out["max time of one brute-force call (s)"] = tmax
    return out


def check_sim(pairs=None):
    from . import friction as bf
    from .scenarios import PAIRS, contact_report, scenario
    from .simulator import ReferenceModel, reference_simulate, sample_times

    rows = []
    for pair in pairs or PAIRS:
        for mu in (0.0, 0.3):
            for mv in (False, True):
                sc = scenario(pair, mu, mv)
                t0 = time.time()
                ref = reference_simulate(sc)
                dt = time.time() - t0

                def dmax(r):
                    return max(
                        np.max(np.abs(np.angle(np.exp(1j * (r["u"] - ref["u"])))))
                        if sc["finger"]["type"] != "line"
                        else np.max(np.abs(r["u"] - ref["u"])),
                        np.max(np.abs(r["s"] - ref["s"])),
                        np.max(np.abs(r["theta"] - ref["theta"])),
                    )

                row = {
                    "case": f"{pair} mu={mu} {'moving' if mv else 'rest'}",
                    "time": dt,
                    "nfev": ref["nfev"],
                    "gap": np.max(np.abs(ref["gap"])),
                    "tangency": np.max(np.abs(ref["tangency"])),
                    "mismatch": np.max(ref["mismatch"]),
                }
                row["rtol1e-10"] = dmax(reference_simulate(sc, rtol=1e-10, atol=1e-12))
                row["rtol1e-13"] = dmax(reference_simulate(sc, rtol=1e-13, atol=1e-15))
                row["baumgarte0"] = dmax(reference_simulate(sc, baumgarte=0.0))
                row["baumgarte80"] = dmax(reference_simulate(sc, baumgarte=80.0))
                m2 = dict(sc)
                m2["object"] = dict(sc["object"], mass=10 * sc["object"].get("mass", 1.0))
                rm = reference_simulate(m2)
                row["mass x10"] = dmax(rm)
                row["force scale"] = float(np.max(np.abs(rm["normal_force"] - 10 * ref["normal_force"])))
                E = ref["kinetic_energy"] - ref["kinetic_energy"][0] - ref["work_contact"] - ref["work_friction"]
                row["energy"] = float(np.max(np.abs(E)) / max(np.max(np.abs(ref["work_contact"])), 1e-300))
                if pair == "disk_polygon":
                    row["u-theta const"] = float(np.ptp(np.angle(np.exp(1j * (ref["u"] - ref["theta"])))))
                if mu > 0 and sc["object"]["type"] == "polygon":
                    # the simulation with the brute-force quadrature instead of the fast one
                    model = ReferenceModel(sc)
                    shape = model.shape
                    model.fric = lambda vb, om: bf.friction_integrals_shape(shape, vb, om, tol=1e-14)
                    rb = model.run(sample_times(sc))
                    row["brute friction"] = dmax(rb)
                    if not mv:
                        row["rest fixed point residual"] = model.rest_solution["residual"]
                rep = contact_report(sc, ref)
                row.update({k: v for k, v in rep.items()})
                rows.append(row)
                print(row, flush=True)
    return rows


def check_extras():
    """Radau instead of DOP853; the ellipse friction by decomposition B instead
    of A inside the simulation; the from-rest fixed point against V(h)/h."""
    from . import friction as bf
    from .scenarios import scenario
    from .simulator import ReferenceModel, reference_simulate, sample_times

    out = {}

    def dmax(a, b, line=False):
        du = np.abs(a["u"] - b["u"]) if line else np.abs(np.angle(np.exp(1j * (a["u"] - b["u"]))))
        return float(max(du.max(), np.max(np.abs(a["s"] - b["s"])), np.max(np.abs(a["theta"] - b["theta"]))))

    for pair, mu, mv in (("disk_polygon", 0.3, False), ("ellipse_ellipse", 0.0, True)):
        sc = scenario(pair, mu, mv)
        ref = reference_simulate(sc)
        model = ReferenceModel(sc)
        rr = model.run(sample_times(sc), rtol=1e-12, atol=1e-14, method="Radau")
        out[f"Radau vs DOP853, {pair} mu={mu}"] = dmax(ref, rr)
    sc = scenario("line_ellipse", 0.3, True)
    ref = reference_simulate(sc)
    model = ReferenceModel(sc)
    shape = model.shape
    model.fric = lambda vb, om: bf.friction_integrals_shape(shape, vb, om, method="B", tol=1e-14)
    out["ellipse friction by decomposition B in the simulation, line_ellipse mu=0.3"] = dmax(
        ref, model.run(sample_times(sc)), line=True
    )
    for pair in ("disk_polygon", "ellipse_ellipse", "line_ellipse"):
        for h in (1e-4, 1e-5):
            sc = scenario(pair, 0.3, False)
            model = ReferenceModel(sc)
            r = model.run(np.array([0.0, h, 2 * h]), rtol=1e-13, atol=1e-22)
            ex = np.array([*model.rest_solution["A"], model.rest_solution["alpha"]])
            # second-order estimate of the initial accelerations from V(h), V(2h):
            # its error must fall as h^2 if the fixed point is the t -> 0+ limit
            a_est = (
                4 * np.array([r["vx"][1], r["vy"][1], r["omega"][1]])
                - np.array([r["vx"][2], r["vy"][2], r["omega"][2]])
            ) / (2 * h)
            out[f"rest fixed point vs (4V(h) - V(2h))/2h, {pair}, h={h:g}"] = float(
                np.max(np.abs(a_est - ex)) / np.abs(ex).max()
            )
    return out


def check_contact(names=None):
    """Finger-contact friction cases: sensitivity of u, s, theta and of the
    mode-change times (max |du|, |ds|, |dtheta| / max |dt_change|) to rtol,
    the Baumgarte gains and the friction quadrature; the from-rest fixed point
    against the second-order estimate (4 V(h) - V(2h)) / 2h."""
    from . import friction as bf
    from .contact_friction import ContactFrictionModel, reference_simulate_cf
    from .scenarios import CF_NAMES, cf_scenario
    from .simulator import sample_times

    rows = []
    for name in names or CF_NAMES:
        sc = cf_scenario(name)
        t0 = time.time()
        ref = reference_simulate_cf(sc)
        row = {
            "case": name,
            "time": round(time.time() - t0, 2),
            "nfev": ref["nfev"],
            "modes": [c["side_to"] for c in ref["mode_changes"]],
            "changes": [round(c["t"], 12) for c in ref["mode_changes"]],
        }

        def dmax(r):
            d = max(float(np.max(np.abs(r[k] - ref[k]))) for k in ("u", "s", "theta"))
            a, b = r["mode_change_times"], ref["mode_change_times"]
            dt = float(np.max(np.abs(a - b), initial=0.0)) if len(a) == len(b) else np.inf
            return f"{d:.1e}/{dt:.1e}"

        row["rtol1e-10"] = dmax(reference_simulate_cf(sc, rtol=1e-10, atol=1e-12))
        row["rtol1e-13"] = dmax(reference_simulate_cf(sc, rtol=1e-13, atol=1e-15))
        row["baumgarte5"] = dmax(reference_simulate_cf(sc, baumgarte=5.0))
        row["baumgarte80"] = dmax(reference_simulate_cf(sc, baumgarte=80.0))
        row["slip baumgarte0"] = dmax(reference_simulate_cf(sc, slip_baumgarte=0.0))
        model = ContactFrictionModel(sc)
        shape = model.shape
        model.fric = lambda vb, om: bf.friction_integrals_shape(shape, vb, om, method="B", tol=1e-14)
        row["brute friction"] = dmax(model.run(sample_times(sc)))
        if not any(sc["finger_velocity"]):
            for h in (1e-4, 1e-5):
                r = reference_simulate_cf(sc, t_eval=np.array([0.0, h, 2 * h]), rtol=1e-13, atol=1e-22)
                ex = np.array([r["ax"][0], r["ay"][0], r["omega_dot"][0]])
                est = (
                    4 * np.array([r["vx"][1], r["vy"][1], r["omega"][1]])
                    - np.array([r["vx"][2], r["vy"][2], r["omega"][2]])
                ) / (2 * h)
                row[f"rest accel h={h:g}"] = f"{np.max(np.abs(est - ex)) / np.abs(ex).max():.1e}"
        rows.append(row)
        print(row, flush=True)
    return rows


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "all"
    if what in ("friction", "all"):
        for k, v in check_friction().items():
            print(f"{k:70s} {v:.2e}")
    if what in ("sim", "all"):
        check_sim(sys.argv[2:] or None)
    if what in ("extras", "all"):
        for k, v in check_extras().items():
            print(f"{k:80s} {v:.2e}")
    if what in ("contact", "all"):
        check_contact(sys.argv[2:] or None)
