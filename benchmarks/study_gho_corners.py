"""The GHO observer on pushes that cross two different corners.

A set beyond the Table 1 protocol's defaults: convex polygons of 5-10
sides at radii 2-6 cm, a disk finger (r = 1 cm) at 5 cm/s along +y
accelerating at a_F 0 or 2.5 cm/s^2, support friction 0.03-0.3, a
frictionless contact (moving start: omega in [-2, 2] rad/s) or a rolling
one (contact friction 1, from rest). Each push is drawn until the true
push (2.2 s at 200 Hz) reaches two different corners, the first after
0.35 s. The observer (`ps.observe`, the edge known, its defaults) is fed
the true contact; success: the world pose within 1 mm and 1 degree over
the last 0.2 s of the readings. With `--stream` the streaming observer
(`ps.GHOObserver`, one observer from mid-edge, no bank) is fed the
readings with contact one at a time instead, and judged over the last 0.2
s of those.

    python3 benchmarks/study_gho_corners.py --tests 50 [--seed 0] [--stream] [-o OUT.json]
"""

import argparse
import json
import sys
import time
from types import SimpleNamespace

import numpy as np
import pushsense as ps

FIRST_CORNER_AFTER = 0.35
DURATION = 2.2
RATE = 200.0


def polygon(rng):
    """A convex polygon of 5-10 sides, CCW, about R in radius (2-6 cm)."""
    while True:
        n = int(rng.integers(5, 11))
        big_r = rng.uniform(0.02, 0.06)
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = big_r * rng.uniform(0.85, 1.0, n)
        p = np.c_[r * np.cos(a), r * np.sin(a)]
        e = np.roll(p, -1, axis=0) - p
        cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
        if np.all(cross > 0) and np.linalg.norm(e, axis=1).min() >= 0.008:
            return p.tolist()


def draw(rng):
    """A scenario whose push reaches two different corners, and its truth."""
    while True:
        verts = polygon(rng)
        n = len(verts)
        rolling = bool(rng.integers(0, 2))
        a_f = [0.0, 0.025][int(rng.integers(0, 2))]
        edge = int(rng.integers(0, n))
        length = np.linalg.norm(np.subtract(verts[(edge + 1) % n], verts[edge]))
        sc = {
            "finger": {"type": "disk", "radius": 0.01},
            "object": {"type": "polygon", "vertices": verts, "mass": 0.1},
            "support_friction": float(rng.uniform(0.03, 0.3)),
            "contact_friction": 1.0 if rolling else 0.0,
            "contact": {
                "edge": edge,
                "s": float(rng.uniform(-0.4, 0.4) * length),
                "u": float(np.radians(rng.uniform(75, 105))),
            },
            "finger_velocity": [0.0, 0.05],
            "finger_motion": [{"duration": DURATION + 0.1, "acceleration": [0.0, a_f]}],
            "duration": DURATION,
            "sample_rate": RATE,
        }
        if not rolling:
            sc["object_velocity"] = {"omega": float(rng.uniform(-2, 2)), "v_t": float(rng.uniform(-0.004, 0.004))}
        try:
            tr = ps.simulate(sc)
        except ValueError:
            continue
        corners = [(e["t"], e["to"]["vertex"]) for e in tr.events if e["kind"] == "vertex"]
        if len({v for _, v in corners}) >= 2 and corners[0][0] >= FIRST_CORNER_AFTER:
            return sc, tr, corners, rolling, a_f


def problem(sc, tr):
    p = {k: v for k, v in sc.items() if k not in ("contact", "object_velocity", "sample_rate", "duration")}
    valid = np.isfinite(tr.u)
    p["readings"] = {"t": tr.t.tolist(), "u": np.where(valid, tr.u, 0.0).tolist(), "valid": valid.tolist()}
    p["contact"] = {"edge": sc["contact"]["edge"]}
    return p


def streamed(p):
    """The streaming observer over the readings with contact of `p`: the
    estimates' arrays (the first reading starts it)."""
    r = p["readings"]
    ok = np.asarray(r["valid"], bool)
    t, u = np.asarray(r["t"])[ok], np.asarray(r["u"])[ok]
    q = dict(p, readings={"t": [float(t[0])], "u": [float(u[0])]})
    g = ps.GHOObserver(q)
    out = g.update_many(t[1:], u[1:])
    out["hand_overs"] = g.state["hand_overs"]
    return SimpleNamespace(**out)


def errors(est, tr):
    i = np.searchsorted(tr.t, est.t - 1e-9)
    dp = np.hypot(est.x - tr.x[i], est.y - tr.y[i])
    dth = np.abs((est.theta - tr.theta[i] + np.pi) % (2 * np.pi) - np.pi)
    return dp, dth


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tests", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--stream", action="store_true", help="the streaming observer (GHOObserver) instead of ps.observe")
    ap.add_argument("-o", "--out")
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    rows, wall, sim_time = [], 0.0, 0.0
    for k in range(a.tests):
        sc, tr, corners, rolling, a_f = draw(rng)
        t0 = time.perf_counter()
        est = streamed(problem(sc, tr)) if a.stream else ps.observe(problem(sc, tr))
        wall += time.perf_counter() - t0
        sim_time += tr.t[-1]
        dp, dth = errors(est, tr)
        end = est.t >= est.t[-1] - 0.2
        after = est.t >= corners[0][0]
        ok = bool(dp[end].max() < 1e-3 and dth[end].max() < np.radians(1.0))
        rows.append(
            {
                "test": k,
                "n": len(sc["object"]["vertices"]),
                "rolling": rolling,
                "a_f": a_f,
                "support_friction": sc["support_friction"],
                "corners": corners,
                "success": ok,
                "end_dp": float(dp[end].max()),
                "end_dth": float(dth[end].max()),
                "after_first_corner_dp": float(dp[after].max()),
                "before_first_corner_dp": float(dp[~after][-20:].max()),
                "converged": None if a.stream else bool(est.final["converged"]),
            }
        )
        r = rows[-1]
        print(
            f"{k:3d} n={r['n']:2d} {'roll' if rolling else 'fric'} aF={a_f:.3f} mu={r['support_friction']:.2f} "
            f"corners={[v for _, v in corners]} t1={corners[0][0]:.2f} pre={r['before_first_corner_dp'] * 1e3:.2f}mm "
            f"end={r['end_dp'] * 1e3:.2f}mm/{np.degrees(r['end_dth']):.2f}deg {'ok' if ok else 'FAIL'}",
            flush=True,
        )
    n_ok = sum(r["success"] for r in rows)
    print(f"success {n_ok}/{len(rows)} = {100 * n_ok / len(rows):.1f}%  ({sim_time / wall:.0f}x real time)")
    if a.out:
        with open(a.out, "w") as f:
            json.dump(
                {"tests": a.tests, "seed": a.seed, "observer": "stream" if a.stream else "batch", "successes": n_ok}
                | {"real_time_factor": sim_time / wall, "rows": rows},
                f,
                indent=1,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
