"""Benchmarks of the initial-pose observer (`ps.locate`), all in one run.

    python3 benchmarks/bench_locate.py [--quick] [--out benchmarks/locate_results.json]

(a) One `ps.locate` call, from Python, on the two benchmark problems:
    `benchmarks/locate_hex6.json` (disk finger, 6-gon, support friction 0.3,
    18 guesses) and `benchmarks/locate_ellipse.json` (ellipse finger and
    object on a frictionless plane, Table 3's setting, 10 guesses); by
    shooting on all cores, shooting on one core, and from a precompiled table
    (default resolution), the three timed round-robin.
(b) Building those tables (all cores and one core), and how many queries
    it takes for the table to pay for itself against shooting.
(c) The parallel speed-up of a batch of observer calls: 64 Table 3 tests
    (ellipse-polygon), generated and located in Rust, parallel and serial.
(d) Unless --quick: the ellipse problem with support friction 0.3, where
    the friction integral of an ellipse (a quadrature) dominates.
(e) A sensor's dense stream: the first tests of three Table 3 rows read at
    2000 Hz with 0.5 degree of noise, each `ps.locate` call on one
    core and on all; medians over the tests.

Times are medians over repeats (time.perf_counter; time.process_time is the
CPU time of the whole process, all threads). The machine is shared: compare
ratios from the same run. Prints markdown tables and writes every number to
the output JSON.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import pushsense as ps  # noqa: E402
from bench_simulate import fmt_t, machine, table, timeit_many  # noqa: E402
from pushsense import _core  # noqa: E402

PROBLEMS = {"hex6_mu0.3": HERE / "locate_hex6.json", "ellipse": HERE / "locate_ellipse.json"}


def once(fn, repeats):
    """Median wall and CPU seconds of `fn()` over `repeats` single calls."""
    wall, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return {
        "median_s": statistics.median(wall),
        "min_s": min(wall),
        "cpu_median_s": statistics.median(cpu),
        "repeats": repeats,
    }


def bench_problem(name, path, tmp, repeats, min_time):
    prob = json.loads(path.read_text())
    tpath = Path(tmp) / f"{name}.table.json"
    build = {
        "parallel": once(lambda: ps.build_locate_table(prob, tpath), max(2, repeats // 3)),
        "serial": once(lambda: ps.build_locate_table(prob, tpath, parallel=False), max(2, repeats // 3)),
    }
    info = ps.build_locate_table(prob, tpath)
    shoot = ps.locate(prob)
    by_table = ps.locate(prob, table=tpath)
    assert shoot.success and not shoot.ambiguous, shoot.message
    assert ps.locate(prob, parallel=False).to_dict() == shoot.to_dict()
    assert abs(by_table[0]["s"] - shoot[0]["s"]) < 1e-8
    tm = timeit_many(
        {
            "shooting_parallel": lambda: ps.locate(prob),
            "shooting_serial": lambda: ps.locate(prob, parallel=False),
            "table": lambda: ps.locate(prob, table=tpath),
        },
        repeats,
        min_time,
    )
    gain = tm["shooting_parallel"]["median_s"] - tm["table"]["median_s"]
    return {
        "problem": str(path.name),
        "times": tm,
        "speedup_parallel": tm["shooting_serial"]["median_s"] / tm["shooting_parallel"]["median_s"],
        "table_build": build,
        "table_build_speedup": build["serial"]["median_s"] / build["parallel"]["median_s"],
        "table_points": info["points"],
        "table_file_bytes": tpath.stat().st_size,
        "break_even_queries": build["parallel"]["median_s"] / gain if gain > 0 else None,
        "shooting_stats": shoot.stats,
        "table_stats": by_table.stats,
        "best": {"edge": shoot[0]["edge"], "s": shoot[0]["s"], "residual": shoot[0]["residual"]},
    }


def bench_batch(n, repeats):
    out = {}
    for par in (True, False):
        out["parallel" if par else "serial"] = once(lambda: _core.table3_run("ellipse-polygon", 0, 0, n, par), repeats)
    out["speedup"] = out["serial"]["median_s"] / out["parallel"]["median_s"]
    out["tests"] = n
    return out


def bench_dense(n, rows=("polygon-friction", "ellipse-polygon", "ellipse-ellipse")):
    out = {}
    for row in rows:
        tests = _core.table3_run(row, 0, 0, n, True, noise=0.5 * 3.141592653589793 / 180, bias=0.0, rate=2000.0)
        serial, parallel = [], []
        for t in tests:
            prob = t["problem"]
            serial.append(once(lambda: ps.locate(prob, parallel=False), 1)["median_s"])
            parallel.append(once(lambda: ps.locate(prob), 1)["median_s"])
        out[row] = {
            "tests": n,
            "readings_median": statistics.median(t["readings"] for t in tests),
            "serial_median_s": statistics.median(serial),
            "serial_max_s": max(serial),
            "parallel_median_s": statistics.median(parallel),
        }
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, no ellipse-with-friction case (~30 s)")
    ap.add_argument("--out", default=str(HERE / "locate_results.json"))
    args = ap.parse_args(argv)
    repeats, min_time = (5, 0.1) if args.quick else (11, 0.3)
    t_start = time.perf_counter()
    m = machine()
    print(
        f"# bench_locate: {m.get('cpu_model', '?')}, {m['cpu_count']} CPUs, load average at start "
        f"{m['loadavg_start'][0]:.2f}\n",
        flush=True,
    )
    res = {"machine": m, "problems": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for name, path in PROBLEMS.items():
            res["problems"][name] = bench_problem(name, path, tmp, repeats, min_time)
        if not args.quick:
            prob = json.loads(PROBLEMS["ellipse"].read_text())
            prob = copy.deepcopy(prob)
            prob["support_friction"] = 0.3
            # The readings of the frictionless push do not fit this one; only
            # the cost is of interest here.
            c = ps.locate(prob)
            res["ellipse_mu0.3"] = {
                "parallel": once(lambda: ps.locate(prob), 2),
                "serial": once(lambda: ps.locate(prob, parallel=False), 2),
                "stats": c.stats,
            }
    res["batch"] = bench_batch(32 if args.quick else 64, 2 if args.quick else 3)
    res["dense"] = bench_dense(3 if args.quick else 8)

    rows = []
    for name, r in res["problems"].items():
        t = r["times"]
        rows.append(
            [
                name,
                f"{fmt_t(t['shooting_parallel']['median_s'])} ({r['shooting_stats']['simulations']} sims)",
                fmt_t(t["shooting_serial"]["median_s"]),
                f"{r['speedup_parallel']:.2f}x",
                f"{fmt_t(t['table']['median_s'])} ({r['table_stats']['simulations']} sims)",
                f"{fmt_t(r['table_build']['parallel']['median_s'])} ({r['table_points']} points; "
                f"{r['table_build_speedup']:.2f}x parallel)",
                f"{r['break_even_queries']:.0f}" if r["break_even_queries"] else "never",
            ]
        )
    print("## One locate call (Python, medians)\n")
    print(
        table(
            [
                "problem",
                "shooting, all cores",
                "shooting, 1 core",
                "parallel speed-up",
                "table query",
                "table build",
                "queries to pay for the table",
            ],
            rows,
        )
    )
    b = res["batch"]
    print(f"\n## A batch of {b['tests']} Table 3 tests (ellipse-polygon, generated and located in Rust)\n")
    print(
        table(
            ["parallel", "serial", "speed-up"],
            [[fmt_t(b["parallel"]["median_s"]), fmt_t(b["serial"]["median_s"]), f"{b['speedup']:.2f}x"]],
        )
    )
    print("\n## A sensor's stream: 2000 Hz, 0.5 degree of noise (Table 3 tests, medians)\n")
    print(
        table(
            ["row", "readings", "one core", "one core, worst", "all cores"],
            [
                [
                    k,
                    f"{d['readings_median']:.0f}",
                    fmt_t(d["serial_median_s"]),
                    fmt_t(d["serial_max_s"]),
                    fmt_t(d["parallel_median_s"]),
                ]
                for k, d in res["dense"].items()
            ],
        )
    )
    if "ellipse_mu0.3" in res:
        e = res["ellipse_mu0.3"]
        print(
            f"\nEllipse with support friction 0.3: {fmt_t(e['parallel']['median_s'])} all cores, "
            f"{fmt_t(e['serial']['median_s'])} one core ({e['stats']['simulations']} simulations, "
            f"{e['stats']['rhs_evaluations']} RHS evaluations)"
        )
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["total_run_s"] = time.perf_counter() - t_start
    Path(args.out).write_text(json.dumps(res, indent=1) + "\n")
    print(
        f"\nload average at end {res['machine']['loadavg_end'][0]:.2f}; total {res['total_run_s']:.0f} s; "
        f"figures in {args.out}"
    )


if __name__ == "__main__":
    main()
