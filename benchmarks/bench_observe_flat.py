"""Benchmark of the GHO observer on a flat pusher from Python: the real-time
factor at 2000 Hz.

    python3 benchmarks/bench_observe_flat.py [--repeats 5]

The push: `examples/flat_pusher_box.json` (a 6 x 4 cm box tilted on its
corner, turned flush by a flat pusher accelerating at 0.3 m/s^2), 1 s,
frictionless and with finger friction 0.2, readings of the true contact at
2000 Hz, exact and with 0.5 degree-equivalent noise (8.7e-5 m, stated);
the seeds on both cores and serially. Each figure is the median of the
repeats' whole `ps.observe` calls; the real-time factor is the readings'
span over the call's time.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np
import pushsense as ps

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "examples", "flat_pusher_box.json")


def problem(mu_c, sigma):
    sc = json.load(open(EXAMPLE))
    sc.pop("description", None)
    sc.update(contact_friction=mu_c, sample_rate=2000.0)
    tr = ps.simulate(sc)
    p = {k: v for k, v in sc.items() if k not in ("contact", "duration", "sample_rate")}
    u = tr.u + (np.random.default_rng(0).normal(0.0, sigma, len(tr.u)) if sigma > 0 else 0.0)
    p["readings"] = {"t": tr.t.tolist(), "u": u.tolist()}
    if sigma > 0:
        p["readings"]["noise"] = sigma
    return p, tr.t[-1] - tr.t[0]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    load = os.getloadavg()[0]
    print(f"os.cpu_count() = {os.cpu_count()}, Python {platform.python_version()}, load average {load:.2f} at start")
    print()
    print("| contact friction | readings | seeds | call (median) | real-time factor |")
    print("|---|---|---|---:|---:|")
    for mu_c in (0.0, 0.2):
        for sigma, label in ((0.0, "exact"), (np.radians(0.5) * 0.01, "0.5 degree noise")):
            p, span = problem(mu_c, sigma)
            for parallel in (True, False):
                q = {**p, "observer": {"parallel": parallel}}
                times = []
                for _ in range(a.repeats):
                    t0 = time.perf_counter()
                    ps.observe(q)
                    times.append(time.perf_counter() - t0)
                m = float(np.median(times))
                seeds = "parallel" if parallel else "serial"
                print(f"| {mu_c} | 2000 Hz, {label} | {seeds} | {m * 1e3:.0f} ms | {span / m:.1f}x |", flush=True)
    print()
    print(f"load average {os.getloadavg()[0]:.2f} at end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
