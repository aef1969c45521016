"""A push through hand-overs against a push without, from Python.

    python3 benchmarks/bench_handover.py [--quick] [--out benchmarks/handover_results.json]

The benchmark object (`benchmarks/push7.json`: disk r = 1 cm, 7-gon, from
rest, support friction 0.3, frictionless finger contact), pushed for 2 s:

- `benchmarks/push7_handover.json`: push7.json's finger and acceleration
  (0.25 m/s^2) for 2 s instead of 0.8 s, from s = -4 mm on edge 5: the
  contact reaches a corner, breaks, is regained (an impact), reaches a
  corner again and breaks, and the object slides free: at least two
  hand-overs (checked before timing; the script stops if the push crosses
  fewer);
- `benchmarks/push7_2s.json`: push7.json's start (s = 3 mm) pushed more
  gently (0.05 m/s^2), so that the contact stays on edge 5 for the whole
  2 s (checked: one feature throughout, no hand-over event).

For each: wall and CPU time per push (`ps.simulate` on a parsed scenario,
medians, timed round-robin as in `bench_simulate.py`), the real-time factor
(2 s / time), RHS evaluations and steps, and the events. Then the cost per
simulated second of the push with hand-overs over that of the push without
(both 2 s, so the ratio of their times), and the same ratio against
`benchmarks/push7.json` itself (0.8 s, no hand-over). The targets: >= 1,000x real time,
ratio <= 1.5. Prints a markdown table; writes everything to the --out JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import pushsense as ps  # noqa: E402
from bench_simulate import fmt_t, machine, table, timeit_many  # noqa: E402

HANDOVER = HERE / "push7_handover.json"
PLAIN = HERE / "push7_2s.json"
PUSH7 = HERE / "push7.json"
#: Events that switch the contact's feature.
HANDOVER_KINDS = ("vertex", "edge", "flush", "contact_break", "contact", "second_contact")


def handovers(tr) -> list[dict]:
    return [e for e in tr.events if e["kind"] in HANDOVER_KINDS]


def event_text(tr) -> str:
    return ", ".join(f"{e['kind']}@{e['t']:.3f}" for e in tr.events)


def check(name: str, tr, want_handovers: bool) -> None:
    if tr.status != 0:
        raise SystemExit(f"{name}: status {tr.status} ({tr.message}); the simulator must follow the push to 2 s")
    n = len(handovers(tr))
    features = sorted(set(str(f) for f in getattr(tr, "feature", ["edge"])))
    if want_handovers and n < 2:
        raise SystemExit(f"{name}: {n} hand-over(s) ({event_text(tr)}); the benchmark needs at least two")
    if not want_handovers and (n or features != ["edge"]):
        raise SystemExit(f"{name}: hand-overs in the push without them ({event_text(tr)}; features {features})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, shorter timings")
    ap.add_argument("--out", default=str(HERE / "handover_results.json"))
    args = ap.parse_args(argv)
    repeats, min_time = (5, 0.05) if args.quick else (9, 0.2)

    cases = {"handover": (HANDOVER, True), "plain": (PLAIN, False), "push7": (PUSH7, False)}
    scs, trs = {}, {}
    for key, (path, want) in cases.items():
        scs[key] = ps.Scenario(json.loads(path.read_text()))
        trs[key] = ps.simulate(scs[key])
        check(path.name, trs[key], want)
    res = {"machine": machine(), "quick": args.quick}
    m = res["machine"]
    print(f"# A push through hand-overs ({'quick' if args.quick else 'full'} run)\n")
    print(
        f"{m.get('cpu_model', '?')}, os.cpu_count() = {m['cpu_count']}, Python {m['python']}, "
        f"pushsense {m['pushsense']}, load average at start {m['loadavg_start'][0]:.2f}\n",
        flush=True,
    )
    tm = timeit_many({k: (lambda s=s: ps.simulate(s)) for k, s in scs.items()}, repeats, min_time)
    rows = []
    for key, (path, _) in cases.items():
        tr, t = trs[key], tm[key]
        dur = float(tr.t[-1])
        res[key] = {
            "scenario": str(path.relative_to(HERE.parent)),
            "duration_s": dur,
            "wall_s": t["median_s"],
            "cpu_s": t["cpu_median_s"],
            "realtime_factor": dur / t["median_s"],
            "realtime_factor_cpu": dur / t["cpu_median_s"],
            "wall_per_simulated_s": t["median_s"] / dur,
            "stats": tr.stats,
            "events": [{"t": e["t"], "kind": e["kind"]} for e in tr.events],
            "handovers": len(handovers(tr)),
            "features": sorted(set(str(f) for f in tr.feature)),
            "timing": t,
        }
        r = res[key]
        rows.append(
            [
                f"`{r['scenario']}`",
                fmt_t(r["wall_s"]),
                f"{r['realtime_factor']:,.0f}x",
                f"{r['realtime_factor_cpu']:,.0f}x",
                fmt_t(r["wall_per_simulated_s"]),
                tr.stats.get("n_rhs"),
                tr.stats.get("n_steps"),
                r["handovers"],
                event_text(tr),
            ]
        )
    h, p = res["handover"], res["plain"]
    res["cost_ratio_wall"] = h["wall_per_simulated_s"] / p["wall_per_simulated_s"]
    res["cost_ratio_cpu"] = (h["cpu_s"] / h["duration_s"]) / (p["cpu_s"] / p["duration_s"])
    q = res["push7"]
    res["cost_ratio_vs_push7_wall"] = h["wall_per_simulated_s"] / q["wall_per_simulated_s"]
    res["cost_ratio_vs_push7_cpu"] = (h["cpu_s"] / h["duration_s"]) / (q["cpu_s"] / q["duration_s"])
    res["targets"] = {
        "handover_realtime_factor_ge_1000": h["realtime_factor"] >= 1000,
        "handover_realtime_factor_cpu_ge_1000": h["realtime_factor_cpu"] >= 1000,
        "cost_ratio_le_1.5": res["cost_ratio_wall"] <= 1.5,
        "cost_ratio_cpu_le_1.5": res["cost_ratio_cpu"] <= 1.5,
    }
    print(
        table(
            [
                "push (7-gon)",
                "wall (median)",
                "real-time factor",
                "real-time factor (CPU)",
                "per simulated second",
                "RHS evals",
                "steps",
                "hand-overs",
                "events",
            ],
            rows,
        )
    )
    tg = res["targets"]

    def met(ok: bool) -> str:
        return "met" if ok else "not met"

    print(
        f"\nCost per simulated second, with hand-overs / without: {res['cost_ratio_wall']:.2f} (wall), "
        f"{res['cost_ratio_cpu']:.2f} (CPU time). Targets: >= 1,000x real time: "
        f"{met(tg['handover_realtime_factor_ge_1000'])} (wall), {met(tg['handover_realtime_factor_cpu_ge_1000'])} "
        f"(CPU time); ratio <= 1.5: {met(tg['cost_ratio_le_1.5'])} (wall), {met(tg['cost_ratio_cpu_le_1.5'])} "
        "(CPU time). On a loaded machine CPU time is the better guess at an idle machine's wall time."
        f"\nAgainst the 0.8 s benchmark push (push7.json, on its edge throughout) the ratio is "
        f"{res['cost_ratio_vs_push7_wall']:.2f} (wall), {res['cost_ratio_vs_push7_cpu']:.2f} (CPU time)."
    )
    res["machine"]["loadavg_end"] = os.getloadavg()
    print(f"load average at end {res['machine']['loadavg_end'][0]:.2f}; figures in {args.out}")
    Path(args.out).write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
