"""Benchmarks of the GHO observer from Python: cost per sensor sample, known
and unknown edge, and the real-time factor at 2000 Hz.

    python3 benchmarks/bench_observe.py [--quick]

The push: the hexagon of `examples/observe/` (a unit disk at 5 cm/s,
accelerating at 2.5 cm/s^2, support friction 0.3), 1.5 s, with readings at
100 Hz and at 2000 Hz taken from the simulator. Timings are medians of
repeats, interleaved in one run so that their ratios are comparable on a
noisy machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np
import pushsense as ps
from pushsense import _core

HEXAGON = [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03], [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]


def scenario(mu_c, rate, duration=1.5):
    sc = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": HEXAGON, "mass": 0.2},
        "support_friction": 0.3,
        "contact_friction": mu_c,
        "gravity": 9.81,
        "contact": {"edge": 3, "s": -0.004, "u": 1.5},
        "finger_velocity": [0.0, 0.05],
        "finger_motion": [{"duration": duration, "acceleration": [0.0, 0.025]}],
        "duration": duration,
        "sample_rate": rate,
    }
    if mu_c == 0:
        sc["object_velocity"] = {"omega": 0.3, "v_t": 0.004}
    else:  # rolling from rest
        sc["finger_velocity"] = [0.0, 0.0]
        sc["finger_motion"] = [{"duration": 0.9, "acceleration": [0.0, 0.25]}]
        sc["duration"] = 0.9
    return sc


def problem(sc, tr, edge=None):
    p = {k: v for k, v in sc.items() if k not in ("contact", "object_velocity", "sample_rate", "duration")}
    p["readings"] = {"t": tr.t.tolist(), "u": tr.u.tolist()}
    if edge is not None:
        p["contact"] = {"edge": edge}
    return p


def output_maps(rows, res, repeats):
    """The output maps' cost: one rolling observer started on the truth of
    the friction study's first three Table 1 pushes (mu_c 0.213, 2.2 s at
    2000 Hz), fed the contact `u` or the force's direction
    `u + atan2(T, N)` (as two bending bridges report it), both exact."""
    drop = ("contact", "object_velocity", "sample_rate", "duration", "stop_on")
    for index in range(3):
        sc = _core.friction_gho_push("a_F-0", 0, index, 0.213, 2000.0)["scenario"]
        tr = ps.simulate(sc)
        n, span = len(tr.t) - 1, tr.t[-1] - tr.t[0]
        base = {k: v for k, v in sc.items() if k not in drop}
        base["contact"] = {"edge": sc["contact"]["edge"]}
        base["initial_estimate"] = {"s": float(tr.s[0]), "omega": float(tr.omega[0]), "v_t": 0.0}
        force = tr.u + np.arctan2(tr.tangential_force, tr.normal_force)
        for measurement, u in (("contact", tr.u), ("force_direction", force)):
            readings = {"t": tr.t.tolist(), "u": u.tolist(), "measurement": measurement}
            p = {**base, "readings": readings}

            def fn(p=p):
                return ps.observe(p, restarts=1, model="rolling")

            est = fn()
            assert est.converged, (index, measurement)
            w = median_time(fn, repeats)
            label = f"push {index}, from the truth, {measurement} map"
            rows.append(("rolling mu_c 0.213", 2000, label, w / n, span / w))
            res.setdefault("output maps", {})[label] = {"wall_s": w, "per_sample_s": w / n, "realtime_factor": span / w}


def median_time(fn, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "results_observe.json"))
    args = ap.parse_args(argv)
    repeats = 3 if args.quick else 7
    rows, res = (
        [],
        {
            "machine": {
                "cpu_count": os.cpu_count(),
                "python": platform.python_version(),
                "loadavg_start": os.getloadavg(),
            }
        },
    )
    for model, mu_c in (("frictionless", 0.0), ("rolling", 1.0)):
        for rate in (100, 2000):
            sc = scenario(mu_c, rate)
            tr = ps.simulate(sc)
            assert tr.status == 0, tr.message
            n = len(tr.t) - 1
            span = tr.t[-1] - tr.t[0]
            p_known = problem(sc, tr, edge=3)

            def stream():
                obs = ps.GHOObserver(p_known)
                up = obs.update
                for t, u in zip(tr.t[1:], tr.u[1:]):
                    up(t, u)

            def stream_many():
                ps.GHOObserver(p_known).update_many(tr.t[1:], tr.u[1:])

            cases = [
                ("known edge, GHOObserver.update per sample (Python loop)", stream),
                ("known edge, GHOObserver.update_many", stream_many),
                ("known edge, observe(restarts=1)", lambda: ps.observe(p_known, restarts=1)),
                ("known edge, observe (default bank, parallel)", lambda: ps.observe(p_known)),
                ("known edge, observe(restarts=4) (parallel)", lambda: ps.observe(p_known, restarts=4)),
                ("unknown edge, observe (6 edges' default banks, parallel)", lambda: ps.observe(problem(sc, tr))),
                ("unknown edge, observe (serial)", lambda: ps.observe(problem(sc, tr), parallel=False)),
                (
                    "unknown edge, observe(restarts=4) (6 hypotheses, parallel)",
                    lambda: ps.observe(problem(sc, tr), restarts=4),
                ),
            ]
            for label, fn in cases:
                fn()  # warm up
                w = median_time(fn, repeats)
                per = w / n
                rows.append((model, rate, label, per, span / w))
                res.setdefault(f"{model}/{rate}", {})[label] = {
                    "wall_s": w,
                    "per_sample_s": per,
                    "realtime_factor": span / w,
                    "samples": n,
                }
    output_maps(rows, res, repeats)
    res["machine"]["loadavg_end"] = os.getloadavg()
    print(f"# GHO observer benchmarks ({'quick' if args.quick else 'full'})\n")
    print(
        f"os.cpu_count() = {os.cpu_count()}, Python {platform.python_version()}, load average "
        f"{res['machine']['loadavg_start'][0]:.2f} at start, {res['machine']['loadavg_end'][0]:.2f} at end\n"
    )
    print("| model | readings | call | per sample | real-time factor |")
    print("|---|---|---|---|---|")
    for model, rate, label, per, rtf in rows:
        print(f"| {model} | {rate} Hz | {label} | {per * 1e6:.1f} us | {rtf:,.0f}x |")
    with open(args.out, "w") as f:
        json.dump(res, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
