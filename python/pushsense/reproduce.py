"""Reruns of the seed paper's studies.

    pushsense reproduce table1|table2 [--tests N] [--seed S] [--restarts K] [--radii LO HI]
                                      [--all-pushes] [--noise DEG] [-o OUT.json]
    pushsense reproduce table3 [--tests N] [--seed S] [--noise DEG] [--all-pushes [--rate HZ]] [-o OUT.json]
    pushsense reproduce noise [--tests N] [--seed S] [--rate HZ] [-o OUT.json] [--plot FILE]

`table1`, `table2`: the GHO observer (Section 6.1), in `reproduce_gho`.

`table3`: the initial-pose observer on random shapes and pushes (Section
6.2): ellipse finger / ellipse object, line / ellipse and ellipse / polygon
on a frictionless plane (the paper's 1000, 1000 and 200 tests), and ellipse
/ polygon with support friction 0.3 (the paper's 105). The generators and
the verdict are documented in `pushcore::experiments::table3` and
docs/reproductions.md; the tests are generated and solved in Rust, in parallel, each from
its own random stream of the seed, so the figures do not depend on the
number of cores or on the chunking used for the progress bar. With
`--all-pushes` each row is run a second time keeping every push as drawn
(none redrawn for corners or breaks), read at `--rate` Hz (gaps as
`u: null`), with the pushes that cross a corner and those that lose
contact reported on their own.
"""

from __future__ import annotations

import math
import os
import platform
import time
from collections.abc import Iterable

from . import _core
from .reproduce_gho import Progress, check_noise_deg

#: finger, object per row key.
SHAPES = {
    "ellipse-ellipse": ("ellipse", "ellipse"),
    "line-ellipse": ("line", "ellipse"),
    "ellipse-polygon": ("ellipse", "polygon"),
    "polygon-friction": ("ellipse", "polygon"),
}


VERDICTS = ("success", "wrong", "ambiguous", "not_found")

#: Default reading rate of the all-pushes rows (Hz): the trajectories'
#: default sample rate; the paper's two readings (rate 0) leave most pushes
#: that lose contact with one contact reading or none.
ALL_PUSHES_RATE = 100.0


def run_table3_row(
    key: str,
    n: int,
    seed: int,
    parallel: bool = True,
    noise: float = 0.0,
    bias: float = 0.0,
    rate: float = 0.0,
    progress: Progress | None = None,
    protocol: str = "paper",
) -> list[dict]:
    """Tests `0 .. n` of the Table 3 row `key`, in chunks (for the progress
    bar); each test is its own random stream, so chunking changes nothing.
    `protocol`: `"paper"` (pushes that keep their edge) or `"all_pushes"`."""
    chunk = max(8, 4 * (os.cpu_count() or 1))
    results: list[dict] = []
    for start in range(0, n, chunk):
        count = min(chunk, n - start)
        results.extend(
            _core.table3_run(key, seed, start, count, parallel, float(noise), float(bias), float(rate), protocol)
        )
        if progress:
            progress.advance(count)
    return results


def verdict_counts(results: list[dict]) -> dict:
    """How many tests ended with each verdict. With noise the verdict judges
    the best candidate (1 mm, 1 degree); `strict_successes` adds the
    noise-free demands (explained, not ambiguous), and `flagged_ambiguous`
    counts the observer's own ambiguity flags."""
    c = {v: sum(r["verdict"] == v for r in results) for v in VERDICTS}
    c["strict_successes"] = sum(bool(r.get("strict", r["verdict"] == "success")) for r in results)
    c["flagged_ambiguous"] = sum(bool(r.get("ambiguous", r["verdict"] == "ambiguous")) for r in results)
    return c


def table3(
    tests: int | None = None,
    seed: int = 0,
    parallel: bool = True,
    progress: bool = True,
    rows: Iterable[str] | None = None,
    noise: float = 0.0,
    all_pushes: bool = False,
    rate: float = ALL_PUSHES_RATE,
    noise_deg: float | None = None,
) -> dict:
    """Runs the Table 3 protocol. `tests`: tests per row (default: the
    paper's counts). `rows`: a subset of the row keys `ellipse-ellipse`,
    `line-ellipse`, `ellipse-polygon`, `polygon-friction`. `noise`: standard
    deviation of Gaussian noise added to the readings, in rad (times 1 cm on
    the line finger), declared to the observer; 0 (the paper's setting)
    gives the simulator's exact readings; `noise_deg`: the same in degrees
    (`pushsense reproduce table3 --noise DEG`), instead of `noise`. The
    noise is drawn after the push, from the test's stream, so the pushes
    are the same at every level. `all_pushes`: also run every row
    keeping every push as drawn (followed through corners, breaks and
    regained contact), read at `rate` Hz (0: the paper's two readings at
    `T/2` and `T`), into `all_pushes_rows`, with the subsets of pushes that
    cross a corner and that lose contact. Returns a JSON-able
    dict with one summary per row (and the paper's figures) and every
    unsuccessful test's problem, so that it can be rerun with `ps.locate`."""
    if tests is not None and (isinstance(tests, bool) or not isinstance(tests, int) or tests < 1):
        raise ValueError(f"tests: must be a positive integer, got {tests!r}")
    if noise_deg is not None:
        if noise:
            raise ValueError("noise: give noise (rad) or noise_deg (degrees), not both")
        noise_deg = check_noise_deg(noise_deg)
        noise = math.radians(noise_deg)
    if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not (0 <= noise < float("inf")):
        raise ValueError(f"noise: must be a finite non-negative number, got {noise!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
        raise ValueError(f"seed: must be an integer in [0, 2**64), got {seed!r}")
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (0 <= rate <= 1e5):
        raise ValueError(f"rate: must be 0 (two readings) or a rate up to 1e5 Hz, got {rate!r}")
    all_rows = _core.table3_rows()
    keys = [r["key"] for r in all_rows]
    wanted = list(rows) if rows is not None else keys
    for k in wanted:
        if k not in keys:
            raise ValueError(f"rows: unknown row {k!r}; expected some of {', '.join(keys)}")
    out_rows: list[dict] = []
    all_pushes_rows: list[dict] = []
    failures: list[dict] = []
    t_all = time.perf_counter()
    for row in all_rows:
        if row["key"] not in wanted:
            continue
        n = tests if tests is not None else row["paper_tests"]
        t0 = time.perf_counter()
        results = run_table3_row(
            row["key"], n, seed, parallel, noise, progress=Progress(n, f"{row['key']:<16}") if progress else None
        )
        seconds = time.perf_counter() - t0
        counts = verdict_counts(results)
        paper_ratio = row["paper_successes"] / row["paper_tests"]
        ratio = counts["success"] / n
        finger, obj = SHAPES[row["key"]]
        out_rows.append(
            {
                "key": row["key"],
                "name": row["name"],
                "finger": finger,
                "object": obj,
                "support_friction": row["support_friction"],
                "tests": n,
                "successes": counts["success"],
                "ratio": ratio,
                "wrong": counts["wrong"],
                "ambiguous": counts["ambiguous"],
                "not_found": counts["not_found"],
                "strict_successes": counts["strict_successes"],
                "flagged_ambiguous": counts["flagged_ambiguous"],
                "paper": {"tests": row["paper_tests"], "successes": row["paper_successes"], "ratio": paper_ratio},
                "meets_paper": ratio >= paper_ratio,
                "seconds": seconds,
                "ms_per_test": 1e3 * seconds / n,
                "mean_simulations": sum(r["simulations"] for r in results) / n,
                "redraws": sum(r["redraws"] for r in results),
            }
        )
        for r in results:
            if r["verdict"] != "success":
                failures.append({"row": row["key"], **r})
        if all_pushes:
            t0 = time.perf_counter()
            label = f"{row['key'] + ' all':<16}"
            results = run_table3_row(
                row["key"],
                n,
                seed,
                parallel,
                noise,
                rate=rate,
                progress=Progress(n, label) if progress else None,
                protocol="all_pushes",
            )
            all_pushes_rows.append(_all_pushes_row(row, results, time.perf_counter() - t0))
            for r in results:
                if r["verdict"] != "success":
                    failures.append({"row": row["key"], "protocol": "all_pushes", **r})
    out = {
        "table": "Table 3 of Jia and Erdmann, 'Pose and Motion from Contact', Section 6.2",
        "seed": seed,
        "noise": noise,
        "noise_deg": noise_deg if noise_deg is not None else math.degrees(noise),
        "tests_per_row": tests if tests is not None else "the paper's",
        "criterion": {
            "pose_m": _core.POSE_CRITERION,
            "rule": (
                "the best candidate occupies the true pose's region to within pose_m (a symmetric twin counts) "
                "and no different pose explains the readings (not ambiguous)"
            )
            if not noise
            else (
                "with noise: the best candidate on the right edge (or a symmetric twin), its centroid within "
                "1 mm and orientation within 1 degree of the truth; strict: not ambiguous and explained as well"
            ),
        },
        "parallel": parallel,
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "pushsense": _core.__version__,
        "rows": out_rows,
        "failures": failures,
        "seconds": time.perf_counter() - t_all,
    }
    if all_pushes:
        out["all_pushes"] = {
            "rate": rate,
            "rule": (
                "every push as first drawn, run to T through corners, breaks and regained contact (only an "
                "integrator failure is redrawn); readings at t = k / rate (0: at T/2 and T), u: null where "
                "the finger touches nothing; success as in the paper protocol"
            ),
        }
        out["all_pushes_rows"] = all_pushes_rows
    return out


def _subset(results: list[dict]) -> dict:
    n = len(results)
    c = verdict_counts(results)
    return {"tests": n, "successes": c["success"], "ratio": c["success"] / n if n else None, **c}


def _all_pushes_row(row: dict, results: list[dict], seconds: float) -> dict:
    """A row of the all-pushes protocol: every test, those that cross a
    corner (a `vertex` event before `T`), those that lose contact."""
    finger, obj = SHAPES[row["key"]]
    n = len(results)
    return {
        "key": row["key"],
        "name": row["name"],
        "finger": finger,
        "object": obj,
        "support_friction": row["support_friction"],
        **_subset(results),
        "corners": _subset([r for r in results if r["corners"] > 0]),
        "breaks": _subset([r for r in results if r["breaks"] > 0]),
        "through": sum(bool(r["through"]) for r in results),
        "seconds": seconds,
        "ms_per_test": 1e3 * seconds / n,
        "mean_simulations": sum(r["simulations"] for r in results) / n,
    }


def format_table3(result: dict) -> str:
    """The rows side by side with the paper's, as a markdown table."""
    lines = [
        f"Table 3 (Jia and Erdmann, Section 6.2) reproduced: seed {result['seed']}, "
        f"{result['tests_per_row']} tests per row, "
        + (
            f"reading noise {result['noise_deg']:g} degree ({result['noise']:.3g} rad), "
            if result.get("noise")
            else "exact readings, "
        )
        + f"{result['seconds']:.1f} s",
        "",
        "| finger | object | support friction | paper: tests | successes | ratio "
        "| pushsense: tests | successes | ratio | wrong | ambiguous | not found | ms/test |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    noisy = bool(result.get("noise"))
    if noisy:
        lines[2] = lines[2].replace("| ms/test |", "| strict | flagged ambiguous | ms/test |")
        lines[3] += "---|---|"
    for r in result["rows"]:
        p = r["paper"]
        mark = "" if r["meets_paper"] else " (below)"
        lines.append(
            f"| {r['finger']} | {r['object']} | {r['support_friction']:g} | {p['tests']} | {p['successes']} | "
            f"{100 * p['ratio']:.1f}% | {r['tests']} | {r['successes']} | {100 * r['ratio']:.1f}%{mark} | "
            f"{r['wrong']} | {r['ambiguous']} | {r['not_found']} | "
            + (f"{r['strict_successes']} | {r['flagged_ambiguous']} | " if noisy else "")
            + f"{r['ms_per_test']:.1f} |"
        )
    if result.get("all_pushes_rows"):
        rate = result["all_pushes"]["rate"]
        reads = f"read at {rate:g} Hz" if rate else "read at T/2 and T"
        lines += [
            "",
            f"All pushes (none redrawn, followed through corners and lost contact, {reads}):",
            "",
            "| finger | object | support friction | tests | successes | ratio "
            "| crossing a corner: tests | successes | ratio | losing contact: tests | successes | ratio "
            "| wrong | ambiguous | not found | ms/test |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]

        def pct(x: dict) -> str:
            return f"{100 * x['ratio']:.1f}%" if x["tests"] else "-"

        for r in result["all_pushes_rows"]:
            c, b = r["corners"], r["breaks"]
            lines.append(
                f"| {r['finger']} | {r['object']} | {r['support_friction']:g} | {r['tests']} | {r['successes']} | "
                f"{pct(r)} | {c['tests']} | {c['successes']} | {pct(c)} | {b['tests']} | {b['successes']} | "
                f"{pct(b)} | {r['wrong']} | {r['ambiguous']} | {r['not_found']} | {r['ms_per_test']:.1f} |"
            )
    return "\n".join(lines)
