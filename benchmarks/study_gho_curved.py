"""The GHO observer beyond the disk on a polygon: curved fingers and ellipse objects.

Random pushes like `study_gho_flat.py`'s (its helpers and its rows: contact
friction 0 and 0.2, exact readings and 0.5 degree noise), one `--pair`:

- `ellipse-polygon`: an ellipse finger (a 0.5-2 cm, b 0.3-1 of a, at a
  random angle) on a convex polygon of 4-7 sides 2-6 cm across (one in four
  a box), starting at rest on a corner tilted by 5-85% of its range or, one
  in three, at a point 10-90% along an edge;
- `disk-ellipse`: a disk finger (radius 0.5-1.5 cm) on an ellipse object
  (a 2-6 cm, b 0.3-0.9 of a), at a random point of its boundary;
- `line-ellipse`: a line finger (normal at a random angle) on an ellipse;
- `ellipse-ellipse`: an ellipse finger on an ellipse object.

The finger touches at a random `u` (a line: within 1 cm of its centre) and
accelerates in two pieces of 0.02-0.5 m/s^2 (log-uniform), each within 60
degrees of its normal there; support friction 0.03-0.3, 100 g. The truth
is `ps.simulate` at 2000 Hz; its `u`, with `valid: false` where the contact
is lost, is the readings, exact or with 0.5 degree noise (a line finger:
0.5 degree times 1 cm), stated as `noise`. On a polygon the observer is
told the edge facing the finger (the start's edge, or the corner's nearer
side); on an ellipse nothing. Success: the world pose within 1 mm and 1
degree over the last 0.2 s of the readings (an ellipse turned by pi, or a
symmetric polygon's twin, counts as the same pose).

    python3 benchmarks/study_gho_curved.py --pair ellipse-polygon --tests 100 [--seed 0] [--rows all] [-o OUT.json]
    python3 benchmarks/study_gho_curved.py --explain OUT.json   # the misses' truths: features, rolling, u's span
"""

import argparse
import json
import sys

import numpy as np
from study_gho_flat import ROWS, picked, polygon, problem, push_from, run_row, study_options, symmetries, unit

NOISE_ANGLE = np.radians(0.5)
PAIRS = ("ellipse-polygon", "disk-ellipse", "line-ellipse", "ellipse-ellipse")


def finger_at(rng, kind):
    """A finger of `kind`, a reading `u` on it, and its tangent and outward normal there."""
    if kind == "line":
        alpha = rng.uniform(-np.pi, np.pi)
        n = np.array(unit(alpha))
        return {"type": "line", "normal": n.tolist()}, float(rng.uniform(-0.01, 0.01)), np.array([-n[1], n[0]]), n
    u = float(rng.uniform(-np.pi, np.pi))
    if kind == "disk":
        f = {"type": "disk", "radius": float(rng.uniform(0.005, 0.015))}
        a = b = f["radius"]
        ang = 0.0
    else:
        a = float(rng.uniform(0.005, 0.02))
        b = float(a * rng.uniform(0.3, 1.0))
        ang = float(rng.uniform(-np.pi, np.pi))
        f = {"type": "ellipse", "a": a, "b": b, "angle": ang}
    phi = u - ang
    t = np.arctan2(a * np.sin(phi), b * np.cos(phi))  # parametric angle of the polar angle phi
    c, s = np.cos(ang), np.sin(ang)
    d1 = np.array([c * -a * np.sin(t) - s * b * np.cos(t), s * -a * np.sin(t) + c * b * np.cos(t)])
    tan = d1 / np.linalg.norm(d1)
    return f, u, tan, np.array([tan[1], -tan[0]])


def polygon_start(rng, verts, tan):
    """A corner tilted into its range, or a point along an edge; the edge facing the finger."""
    v = np.array(verts)
    n = len(v)
    edges = np.roll(v, -1, axis=0) - v
    ang_e = np.arctan2(edges[:, 1], edges[:, 0])
    flush_theta = np.arctan2(tan[1], tan[0]) + np.pi - ang_e  # edge i tangent to the finger
    if rng.random() < 1 / 3:
        i = int(rng.integers(0, n))
        w = np.roll(v, -1, axis=0)
        area2 = v[:, 0] * w[:, 1] - v[:, 1] * w[:, 0]
        c = ((v + np.roll(v, -1, axis=0)) * area2[:, None]).sum(0) / (3 * area2.sum())
        e = edges[i] / np.linalg.norm(edges[i])
        lo, hi = (v[i] - c) @ e, (v[(i + 1) % n] - c) @ e  # s at the edge's corners
        return {"edge": i, "s": float(lo + (hi - lo) * rng.uniform(0.1, 0.9))}, i
    k = int(rng.integers(0, n))
    ext = (ang_e[k] - ang_e[k - 1]) % (2 * np.pi)
    f = rng.uniform(0.05, 0.85)
    return {"vertex": k, "theta": float(flush_theta[k] + f * ext)}, (k if f < 0.5 else (k - 1) % n)


def drawer(pair):
    fkind, okind = pair.split("-")

    def draw(rng, mu_c):
        while True:
            finger, u, tan, normal = finger_at(rng, fkind)
            if okind == "polygon":
                verts = polygon(rng)
                obj = {"type": "polygon", "vertices": verts, "mass": 0.1}
                contact, edge = polygon_start(rng, verts, tan)
            else:
                a = float(rng.uniform(0.02, 0.06))
                obj = {"type": "ellipse", "a": a, "b": float(a * rng.uniform(0.3, 0.9)), "mass": 0.1}
                contact, edge = {"s": float(rng.uniform(-np.pi, np.pi))}, None
            contact["u"] = u
            alpha = np.arctan2(normal[1], normal[0])
            got = push_from(rng, finger, obj, contact, mu_c, alpha)
            if got:
                return (*got, edge)

    return draw


def syms(sc):
    o = sc["object"]
    return [0.0, np.pi] if o["type"] == "ellipse" else symmetries(o["vertices"])


def traits(tr):
    """What a push's truth shows: its features in order, the share of the
    time in contact that the contact rolls, and how far `u` moves (the
    readings' span)."""
    feats = [f for k, f in enumerate(tr.feature) if k == 0 or f != tr.feature[k - 1]]
    on = np.isfinite(tr.u)
    rolling = float(np.mean(np.asarray(tr.mode)[on] == "rolling")) if on.any() else 0.0
    u = tr.u[on]
    span = float(np.ptp(np.unwrap(u))) if len(u) else 0.0
    return {"features": feats, "rolling": rolling, "u_span": span}


def explain(path):
    """The traits of the misses of a results file, its pushes drawn again."""
    d = json.load(open(path))
    names = list(ROWS)
    scale = 1.0 if d["pair"].startswith("line") else NOISE_ANGLE / ROWS[names[2]][1]
    draw = drawer(d["pair"])
    for name, res in d["results"].items():
        r = names.index(name)
        mu_c, sigma = ROWS[name]
        rng = np.random.default_rng([d["seed"], r, PAIRS.index(d["pair"])])
        for q in res["rows"]:
            sc, tr, edge = draw(rng, mu_c)
            problem(sc, tr, edge, sigma * scale, rng)
            if not q["success"]:
                t = traits(tr)
                print(
                    f"{name} {q['test']:3d} {q['start']:6s} {'->'.join(t['features'])} rolling {t['rolling']:.2f} "
                    f"u span {t['u_span']:.3g} end {q['end_dp'] * 1e3:.2f} mm/{np.degrees(q['end_dth']):.2f} deg "
                    f"conv={q['converged']}"
                )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    if argv is None and len(sys.argv) == 3 and sys.argv[1] == "--explain":
        explain(sys.argv[2])
        return 0
    ap.add_argument("--pair", choices=PAIRS, required=True)
    study_options(ap)
    a = ap.parse_args(argv)
    names = list(ROWS)
    pick = picked(a.rows)
    # (a curved finger's readings are angles: the noise is 0.5 degree itself)
    scale = 1.0 if a.pair.startswith("line") else NOISE_ANGLE / ROWS[names[2]][1]
    draw = drawer(a.pair)
    results = {}
    for r in pick:
        name = names[r]
        mu_c, sigma = ROWS[name]
        rng = np.random.default_rng([a.seed, r, PAIRS.index(a.pair)])
        results[name] = run_row(f"{a.pair} {name}", mu_c, sigma * scale, a.tests, rng, draw, syms, a.verbose)
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"pair": a.pair, "tests": a.tests, "seed": a.seed, "results": results}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
