"""The GHO observer on a flat pusher: a line finger on a polygon.

Random pushes: convex polygons of 4-7 sides (the hull of random points at
0.7-1 times a radius of 2-6 cm; one in four a box of half-diagonal 2-6
cm), 100 g; a line finger whose normal points at a random angle; the push
starts from rest on a corner tilted by 5-85% of its range (so that it
turns and lands flush) or, one in three, flush on an edge; two pieces of
finger acceleration of 0.02-0.5 m/s^2 (log-uniform), 0.3-0.7 s then the
rest of the 1 s push, each within 60 degrees of the normal (into the
object; the turn between them lifts an edge off or pivots it); support
friction 0.03-0.3. The truth is `ps.simulate` at 2000 Hz; its `u`, with
`valid: false` where the contact is lost, is the readings, exact or with
0.5 degree-equivalent noise (sigma 0.5 degree times 1 cm on the line,
stated as `noise`). The observer (`ps.observe`) is told the edge facing
the finger (`contact: {"edge": i}`: the flush edge, or the edge of the
corner's nearer side), and nothing else. Success: the world pose within 1
mm and 1 degree over the last 0.2 s of the readings (a symmetric
polygon's twin poses, such as a box turned by pi, count as the same pose:
the readings cannot tell them apart).

    python3 benchmarks/study_gho_flat.py --tests 100 [--seed 0] [--rows all] [-o OUT.json]
"""

import argparse
import json
import sys
import time

import numpy as np
import pushsense as ps

RATE = 2000.0
DURATION = 1.0
NOISE = np.radians(0.5) * 0.01
ROWS = {
    "frictionless": (0.0, 0.0),
    "friction 0.2": (0.2, 0.0),
    "frictionless, 0.5 deg noise": (0.0, NOISE),
    "friction 0.2, 0.5 deg noise": (0.2, NOISE),
}


def polygon(rng):
    """A convex polygon, CCW, centred near the origin: a box or a hull."""
    radius = rng.uniform(0.02, 0.06)
    if rng.random() < 0.25:
        a = rng.uniform(np.radians(20), np.radians(70))
        w, h = radius * np.cos(a), radius * np.sin(a)
        return [[-w, -h], [w, -h], [w, h], [-w, h]]
    while True:
        m = int(rng.integers(4, 12))
        ang = rng.uniform(0, 2 * np.pi, m)
        r = radius * rng.uniform(0.7, 1.0, m)
        pts = np.c_[r * np.cos(ang), r * np.sin(ang)]
        hull = convex_hull(pts)
        e = np.roll(hull, -1, axis=0) - hull
        if 4 <= len(hull) <= 7 and np.linalg.norm(e, axis=1).min() >= 0.008:
            return hull.tolist()


def convex_hull(p):
    """Andrew's monotone chain, CCW."""
    p = p[np.lexsort((p[:, 1], p[:, 0]))]

    def half(q):
        h = []
        for x in q:
            while len(h) >= 2 and np.cross(h[-1] - h[-2], x - h[-2]) <= 0:
                h.pop()
            h.append(x)
        return h

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def unit(a):
    return [float(np.cos(a)), float(np.sin(a))]


def draw(rng, mu_c):
    """A push and its truth at 2000 Hz."""
    while True:
        verts = polygon(rng)
        n = len(verts)
        v = np.array(verts)
        alpha = rng.uniform(-np.pi, np.pi)  # the finger's normal
        normal = np.array(unit(alpha))
        tan = np.array([-normal[1], normal[0]])
        edges = np.roll(v, -1, axis=0) - v
        ang_e = np.arctan2(edges[:, 1], edges[:, 0])
        flush_theta = np.arctan2(tan[1], tan[0]) + np.pi - ang_e  # edge i flush
        if rng.random() < 1 / 3:
            edge = int(rng.integers(0, n))
            contact = {"edge": edge, "u": float(rng.uniform(-0.01, 0.01))}
        else:
            k = int(rng.integers(0, n))
            ext = (ang_e[k] - ang_e[k - 1]) % (2 * np.pi)
            f = rng.uniform(0.05, 0.85)
            theta = flush_theta[k] + f * ext
            # The edge facing the finger: the corner's nearer side.
            edge = k if f < 0.5 else (k - 1) % n
            contact = {"vertex": k, "u": float(rng.uniform(-0.01, 0.01)), "theta": float(theta)}
        finger = {"type": "line", "normal": normal.tolist()}
        obj = {"type": "polygon", "vertices": verts, "mass": 0.1}
        got = push_from(rng, finger, obj, contact, mu_c, alpha)
        if got:
            return (*got, edge)


def push_from(rng, finger, obj, contact, mu_c, alpha):
    """The push from `contact`: two pieces of finger acceleration within 60
    degrees of the direction `alpha`, a random support friction; the
    scenario and its truth, or None if it fails or loses contact for half
    the push."""
    t1 = rng.uniform(0.3, 0.7)
    pieces = []
    for dur in (t1, DURATION + 0.1 - t1):
        mag = float(np.exp(rng.uniform(np.log(0.02), np.log(0.5))))
        d = alpha + rng.uniform(-np.pi / 3, np.pi / 3)
        pieces.append({"duration": float(dur), "acceleration": [mag * c for c in unit(d)]})
    sc = {
        "finger": finger,
        "object": obj,
        "support_friction": float(rng.uniform(0.03, 0.3)),
        "contact_friction": mu_c,
        "contact": contact,
        "finger_velocity": [0.0, 0.0],
        "finger_motion": pieces,
        "duration": DURATION,
        "sample_rate": RATE,
    }
    try:
        tr = ps.simulate(sc)
    except ValueError:
        return None
    if tr.status == 0 and np.isfinite(tr.u).sum() > 0.5 * RATE * DURATION:
        return sc, tr
    return None


def problem(sc, tr, edge, sigma, rng):
    p = {k: v for k, v in sc.items() if k not in ("contact", "object_velocity", "sample_rate", "duration")}
    valid = np.isfinite(tr.u)
    u = np.where(valid, tr.u, 0.0)
    r = {"t": tr.t.tolist(), "u": u.tolist(), "valid": valid.tolist()}
    if sigma > 0:
        r["u"] = (u + rng.normal(0.0, sigma, len(u))).tolist()
        r["noise"] = sigma
    p["readings"] = r
    if edge is not None:
        p["contact"] = {"edge": edge}
    return p


def symmetries(verts):
    """Rotations about the centroid that map the polygon onto itself."""
    v = np.array(verts) - ps_centroid(verts)
    out = [0.0]
    for k in range(1, len(v)):
        a = np.arctan2(v[k, 1], v[k, 0]) - np.arctan2(v[0, 1], v[0, 0])
        c, s = np.cos(a), np.sin(a)
        rot = v @ np.array([[c, s], [-s, c]])
        if np.allclose(rot, np.roll(v, -k, axis=0), atol=1e-9):
            out.append(a)
    return out


def ps_centroid(verts):
    v = np.array(verts)
    w = np.roll(v, -1, axis=0)
    cr = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
    area = cr.sum() / 2
    return np.array([((v[:, 0] + w[:, 0]) * cr).sum(), ((v[:, 1] + w[:, 1]) * cr).sum()]) / (6 * area)


def errors(est, tr, sym):
    i = np.searchsorted(tr.t, est.t - 1e-9)
    dp = np.hypot(est.x - tr.x[i], est.y - tr.y[i])
    dth = np.min([np.abs((est.theta - tr.theta[i] - a + np.pi) % (2 * np.pi) - np.pi) for a in sym], axis=0)
    return dp, dth


def run_row(name, mu_c, sigma, tests, rng, draw_push, syms, verbose=False):
    """One row: `tests` pushes from `draw_push(rng, mu_c)` (scenario,
    truth, edge told or None), observed; `syms(sc)` the object's symmetric
    turns. Prints the misses (or every test) and the row's figure."""
    rows, wall, real = [], 0.0, 0.0
    for k in range(tests):
        sc, tr, edge = draw_push(rng, mu_c)
        p = problem(sc, tr, edge, sigma, rng)
        t0 = time.perf_counter()
        est = ps.observe(p)
        wall += time.perf_counter() - t0
        real += tr.t[-1]
        dp, dth = errors(est, tr, syms(sc))
        end = est.t >= est.t[-1] - 0.2
        ok = bool(dp[end].max() < 1e-3 and dth[end].max() < np.radians(1.0))
        kinds = [e["kind"] for e in tr.events if e["kind"] not in ("end", "mode_change")]
        obj = sc["object"]
        rows.append(
            {
                "test": k,
                "n": len(obj["vertices"]) if obj["type"] == "polygon" else 0,
                "start": "vertex" if "vertex" in sc["contact"] else "point" if "s" in sc["contact"] else "flush",
                "events": kinds,
                "success": ok,
                "converged": bool(est.final["converged"]),
                "end_dp": float(dp[end].max()),
                "end_dth": float(dth[end].max()),
                "wall": wall,
            }
        )
        if verbose or not ok:
            q = rows[-1]
            print(
                f"  {name} {k:3d} n={q['n']} {q['start']:6s} {kinds} end={q['end_dp'] * 1e3:.3f}mm/"
                f"{np.degrees(q['end_dth']):.3f}deg conv={q['converged']} {'ok' if ok else 'FAIL'}",
                flush=True,
            )
    n_ok = sum(q["success"] for q in rows)
    n_conv = sum(q["converged"] for q in rows)
    print(
        f"{name}: {n_ok}/{len(rows)} = {100 * n_ok / len(rows):.1f}% "
        f"(converged {n_conv}; {real / wall:.1f}x real time)",
        flush=True,
    )
    return {"successes": n_ok, "converged": n_conv, "real_time_factor": real / wall, "rows": rows}


def study_options(ap):
    """The options both studies take: tests a row, seed, rows, output, verbose."""
    ap.add_argument("--tests", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rows", default="all", help="all, or a comma-separated list of row numbers (0-3)")
    ap.add_argument("-o", "--out")
    ap.add_argument("-v", "--verbose", action="store_true")


def picked(rows):
    """The row numbers `--rows` names."""
    return range(len(ROWS)) if rows == "all" else [int(x) for x in rows.split(",")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    study_options(ap)
    a = ap.parse_args(argv)
    names = list(ROWS)
    pick = picked(a.rows)
    results = {}
    for r in pick:
        name = names[r]
        mu_c, sigma = ROWS[name]
        rng = np.random.default_rng([a.seed, r])
        syms = lambda sc: symmetries(sc["object"]["vertices"])  # noqa: E731
        results[name] = run_row(name, mu_c, sigma, a.tests, rng, draw, syms, a.verbose)
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"tests": a.tests, "seed": a.seed, "results": results}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
