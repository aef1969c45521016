"""`pushsense reproduce noise`: how the two observers fare as the fingertip
sensor's contact angle gets worse.

    pushsense reproduce noise [--tests N] [--seed S] [--rate HZ] [--observers gho locate]
                              [--gho-rows ROW ...] [--locate-rows ROW ...]
                              [--noises DEG ...] [--biases DEG ...]
                              [-o OUT.json] [--plot FILE] [--quiet]

The grid of sensor errors (the levels), in degrees on the contact angle u:

* noise sweep: Gaussian noise of standard deviation sigma in
  {0, 0.1, 0.25, 0.5, 1.0}, no bias;
* bias sweep: a constant bias in {0.25, 0.5, 1.0} added to every reading,
  at sigma 0.5 (the bias-0 point of that sweep is the noise sweep's 0.5).

At every level, `tests` tests per row (default 100) of each observer:

* `gho`: the GHO observer by the Table 1 protocol (known contact edge,
  `pushcore::observe::tables`), the paper's four rows (frictionless and
  rolling, a_F 0 and 2.5 cm/s^2), 4 observers per edge, the paper's duty
  cycle, readings at `rate` Hz; gain zeta 3 on noisy readings (10, the
  paper's, on exact ones). With any error the kernel's success is the
  pose: s within 1 mm and u within 1 degree, held for 0.2 s.
* `locate`: the initial-pose observer by the Table 3 protocol
  (`pushcore::experiments::table3`), its four rows, fitting a dense stream
  of readings at `rate` Hz by least squares.

The same seed gives the same pushes at every level (the errors are drawn
from a stream of their own), so the curves compare like with like. The
issue's targets, at sigma 0.5 degree, no bias, 2000 Hz: locate pooled over
its rows >= 90%, GHO (known edge) pooled >= 80%.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from collections.abc import Iterable, Sequence

from . import _core
from .reproduce import SHAPES, run_table3_row, verdict_counts
from .reproduce_gho import PAPER_DUTY, PAPER_TABLE1, Progress, gho_zeta, run_row, summarize

NOISES_DEG = (0.0, 0.1, 0.25, 0.5, 1.0)
BIASES_DEG = (0.25, 0.5, 1.0)
#: sigma (degrees) of the bias sweep.
BIAS_NOISE_DEG = 0.5
OBSERVERS = ("gho", "locate")
#: GHO rows: key -> (observer model, finger acceleration a_F in m/s^2), Table 1's.
GHO_ROWS = {f"{r[0]}-{r[1]:g}": (r[0], r[1]) for r in PAPER_TABLE1}
GHO_RESTARTS = 4
#: The issue's targets: (observer, sigma deg, bias deg, rate Hz, pooled ratio).
TARGETS = (("locate", 0.5, 0.0, 2000.0, 0.90), ("gho", 0.5, 0.0, 2000.0, 0.80))


def _numbers(field: str, values, finite_nonneg: bool) -> tuple[float, ...]:
    try:
        vals = tuple(values)
    except TypeError:
        raise ValueError(f"{field}: must be a sequence of numbers in degrees, got {values!r}") from None
    for v in vals:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (finite_nonneg and v < 0):
            what = "finite non-negative" if finite_nonneg else "finite"
            raise ValueError(f"{field}: each must be a {what} number of degrees, got {v!r}")
    return tuple(float(v) for v in vals)


def _choice(field: str, values, allowed: Sequence[str]) -> list[str]:
    vals = [values] if isinstance(values, str) else list(values)
    if not vals:
        raise ValueError(f"{field}: must name at least one of {', '.join(allowed)}")
    for v in vals:
        if v not in allowed:
            raise ValueError(f"{field}: unknown {v!r}; expected some of {', '.join(allowed)}")
    if len(set(vals)) != len(vals):
        raise ValueError(f"{field}: repeated entries in {vals!r}")
    return [a for a in allowed if a in vals]  # canonical order


def levels(
    noises_deg: Iterable[float] = NOISES_DEG,
    biases_deg: Iterable[float] = BIASES_DEG,
    bias_noise_deg: float = BIAS_NOISE_DEG,
) -> list[tuple[float, float]]:
    """The grid: `(sigma, bias)` in degrees, the noise sweep (bias 0) then
    the bias sweep at `bias_noise_deg`, without repeats."""
    out: list[tuple[float, float]] = []
    for lv in [(float(s), 0.0) for s in noises_deg] + [(float(bias_noise_deg), float(b)) for b in biases_deg]:
        if lv not in out:
            out.append(lv)
    return out


def noise_study(
    tests: int = 100,
    seed: int = 0,
    rate: float = 2000.0,
    observers: Sequence[str] = OBSERVERS,
    noises_deg: Sequence[float] = NOISES_DEG,
    biases_deg: Sequence[float] = BIASES_DEG,
    progress: bool = True,
    gho_rows: Sequence[str] | None = None,
    locate_rows: Sequence[str] | None = None,
    bias_noise_deg: float = BIAS_NOISE_DEG,
) -> dict:
    """Success ratios of the GHO (Table 1 protocol) and initial-pose (Table 3
    protocol) observers at each sensor error level (see the module's
    docstring for the grid and protocols). `tests`: tests per row per
    level; `rate`: readings per second (Hz); `noises_deg`, `biases_deg`,
    `bias_noise_deg`: the grid, degrees; `gho_rows`, `locate_rows`: subsets
    of `GHO_ROWS` and of `_core.table3_rows()` keys (default all). Returns
    a JSON-able dict: settings, machine, wall time, and per observer and
    level every row's figures and the pooled ones."""
    if isinstance(tests, bool) or not isinstance(tests, int) or tests < 1:
        raise ValueError(f"tests: must be a positive integer, got {tests!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        # 2**32: the GHO seeds (seed * 10 + k) * 1_000_003 + j stay within u64.
        raise ValueError(f"seed: must be an integer in [0, 2**32), got {seed!r}")
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (0 < rate < float("inf")):
        raise ValueError(f"rate: must be a finite positive number of Hz, got {rate!r}")
    obs = _choice("observers", observers, OBSERVERS)
    noises = _numbers("noises_deg", noises_deg, True)
    biases = _numbers("biases_deg", biases_deg, False)
    (bias_sigma,) = _numbers("bias_noise_deg", [bias_noise_deg], True)
    grid = levels(noises, biases, bias_sigma)
    if not grid:
        raise ValueError("noises_deg: no levels to run (noises_deg and biases_deg are both empty)")
    gho_keys = _choice("gho_rows", gho_rows if gho_rows is not None else list(GHO_ROWS), list(GHO_ROWS))
    t3_rows = {r["key"]: r for r in _core.table3_rows()}
    loc_keys = _choice("locate_rows", locate_rows if locate_rows is not None else list(t3_rows), list(t3_rows))

    rate = float(rate)
    chunk = max(8, 4 * (os.cpu_count() or 1))  # progress granularity; the figures do not depend on it
    t_all = time.perf_counter()
    out_obs: dict[str, dict] = {}
    for name in obs:
        keys = gho_keys if name == "gho" else loc_keys
        bar = Progress(len(grid) * len(keys) * tests, "", stream=sys.stderr) if progress else None
        per_level = []
        for sigma_deg, bias_deg in grid:
            noise, bias = math.radians(sigma_deg), math.radians(bias_deg)
            if bar:
                bar.label = f"noise {name:<6} sigma {sigma_deg:4.2f} bias {bias_deg:+5.2f} deg"
            t0 = time.perf_counter()
            rows = {}
            for key in keys:
                if name == "gho":
                    rows[key] = _gho_row(key, tests, seed, rate, noise, bias, chunk, bar)
                else:
                    rows[key] = _locate_row(t3_rows[key], tests, seed, rate, noise, bias, bar)
            n = sum(r["tests"] for r in rows.values())
            k = sum(r["successes"] for r in rows.values())
            pooled = {"tests": n, "successes": k, "ratio": k / n}
            if name == "locate":
                ks = sum(r["strict_successes"] for r in rows.values())
                pooled.update(strict_successes=ks, strict_ratio=ks / n)
            level = {
                "noise_deg": sigma_deg,
                "bias_deg": bias_deg,
                "noise_rad": noise,
                "bias_rad": bias,
                "rows": rows,
                "pooled": pooled,
                "seconds": time.perf_counter() - t0,
            }
            if name == "gho":
                level["zeta"] = gho_zeta(noise, bias)
            per_level.append(level)
        if name == "gho":
            row_info = [{"key": k, "model": GHO_ROWS[k][0], "a_f": GHO_ROWS[k][1]} for k in keys]
            protocol = {
                "table": 1,
                "unknown_edge": False,
                "restarts": GHO_RESTARTS,
                "duty_cycle": list(PAPER_DUTY),
                "zeta": "3 with noise or bias, 10 (the paper's) without",
                "success": "exact readings: the paper's; noisy: s within 1 mm and u within 1 degree for 0.2 s",
                "seeds": "row k (in GHO_ROWS order): (seed * 10 + k) * 1_000_003 + j, j < tests",
            }
        else:
            row_info = [
                {
                    "key": k,
                    "name": t3_rows[k]["name"],
                    "finger": SHAPES[k][0],
                    "object": SHAPES[k][1],
                    "support_friction": t3_rows[k]["support_friction"],
                }
                for k in keys
            ]
            protocol = {
                "table": 3,
                "readings": f"a dense stream at {rate:g} Hz, fitted by least squares",
                "success": "exact readings: the best candidate's region within the pose criterion of the "
                "truth, not ambiguous; with sensor errors: the best candidate on the right edge, "
                "its centroid within 1 mm and orientation within 1 degree of the truth",
                "strict": "the noise-free demands as well: explained within the stated noise, not ambiguous",
                "pose_criterion_m": _core.POSE_CRITERION,
                "seeds": "table3_run(row, seed, index): one stream per row and test",
            }
        out_obs[name] = {"rows": row_info, "protocol": protocol, "levels": per_level}
    result = {
        "study": "success ratio against the fingertip sensor's angular noise and bias",
        "settings": {
            "tests_per_row": tests,
            "seed": seed,
            "rate_hz": rate,
            "observers": obs,
            "noises_deg": list(noises),
            "biases_deg": list(biases),
            "bias_noise_deg": bias_sigma,
            "levels_deg": [list(lv) for lv in grid],
        },
        "machine": {"platform": platform.platform(), "cpu_count": os.cpu_count(), "python": platform.python_version()},
        "pushsense": getattr(_core, "__version__", None),
        "observers": out_obs,
    }
    result["targets"] = _targets(result)
    result["wall_s"] = time.perf_counter() - t_all
    return result


def _gho_row(
    key: str, tests: int, seed: int, rate: float, noise: float, bias: float, chunk: int, bar: Progress | None
) -> dict:
    model, a_f = GHO_ROWS[key]
    # Row k's seed as `reproduce table1` gives it: the same tests.
    res = run_row(
        model,
        a_f,
        False,
        tests,
        seed * 10 + list(GHO_ROWS).index(key),
        gho_zeta(noise, bias),
        PAPER_DUTY,
        bar,
        chunk,
        GHO_RESTARTS,
        rate,
        noise,
        bias,
    )
    s = summarize(res)
    s["avg_time"] = None if math.isnan(s["avg_time"]) else s["avg_time"]  # NaN is not JSON
    s["failed_seeds"] = [r["seed"] for r in res if r["outcome"] != "success"]
    return s


def _locate_row(row: dict, tests: int, seed: int, rate: float, noise: float, bias: float, bar: Progress | None) -> dict:
    t0 = time.perf_counter()
    res = run_table3_row(row["key"], tests, seed, True, noise, bias, rate, bar)
    c = verdict_counts(res)
    seconds = time.perf_counter() - t0
    return {
        "tests": tests,
        "successes": c["success"],
        "ratio": c["success"] / tests,
        "strict_successes": c["strict_successes"],
        "strict_ratio": c["strict_successes"] / tests,
        "flagged_ambiguous": c["flagged_ambiguous"],
        "wrong": c["wrong"],
        "ambiguous": c["ambiguous"],
        "not_found": c["not_found"],
        "mean_simulations": sum(r["simulations"] for r in res) / tests,
        "redraws": sum(r["redraws"] for r in res),
        "ms_per_test": 1e3 * seconds / tests,
        "failed_indices": [r["index"] for r in res if r["verdict"] != "success"],
    }


def _targets(result: dict) -> list[dict]:
    rate = result["settings"]["rate_hz"]
    out = []
    for name, sigma, bias, t_rate, need in TARGETS:
        t = {
            "observer": name,
            "noise_deg": sigma,
            "bias_deg": bias,
            "rate_hz": t_rate,
            "pooled_at_least": need,
            "ratio": None,
            "met": None,
        }
        lv = next(
            (
                lv
                for lv in result["observers"].get(name, {}).get("levels", [])
                if lv["noise_deg"] == sigma and lv["bias_deg"] == bias
            ),
            None,
        )
        if name not in result["observers"]:
            t["note"] = "observer not run"
        elif lv is None:
            t["note"] = f"level sigma {sigma:g} deg, bias {bias:g} deg not run"
        elif rate != t_rate:
            t["ratio"] = lv["pooled"]["ratio"]
            t["note"] = f"run at {rate:g} Hz; the target is at {t_rate:g} Hz"
        else:
            t["ratio"] = lv["pooled"]["ratio"]
            t["met"] = t["ratio"] >= need
        out.append(t)
    return out


def _cell(r: dict) -> str:
    out = f"{r['successes']}/{r['tests']} {100 * r['ratio']:.1f}%"
    if "strict_ratio" in r:
        out += f" (strict {100 * r['strict_ratio']:.0f}%)"
    return out


def format_noise(result: dict) -> str:
    """One markdown table per observer (a line per level, a column per row
    and the pooled figure), then the issue's targets."""
    st = result["settings"]
    lines = [
        f"Success against the sensor's angular error: {st['tests_per_row']} tests per row per level, "
        f"seed {st['seed']}, readings at {st['rate_hz']:g} Hz, {result['wall_s']:.1f} s"
    ]
    titles = {
        "gho": "GHO observer, known contact edge (Table 1 protocol)",
        "locate": "initial-pose observer (Table 3 protocol)",
    }
    for name, o in result["observers"].items():
        target = next((t for t in result["targets"] if t["observer"] == name and t["met"] is not None), None)
        if name == "gho":
            heads = [f"{r['model']} a_F {100 * r['a_f']:g}" for r in o["rows"]]
        else:
            heads = [r["key"] for r in o["rows"]]
        lines += [
            "",
            f"{titles[name]}:",
            "",
            "| sigma (deg) | bias (deg) | " + " | ".join(heads) + " | pooled |",
            "|---|---|" + "---|" * (len(heads) + 1),
        ]
        for lv in o["levels"]:
            pooled = f"**{_cell(lv['pooled'])}**"
            if target and lv["noise_deg"] == target["noise_deg"] and lv["bias_deg"] == target["bias_deg"]:
                pooled += f" (target {100 * target['pooled_at_least']:.0f}%: {'met' if target['met'] else 'missed'})"
            cells = [_cell(lv["rows"][r["key"]]) for r in o["rows"]]
            lines.append(f"| {lv['noise_deg']:g} | {lv['bias_deg']:g} | " + " | ".join(cells) + f" | {pooled} |")
    lines.append("")
    for t in result["targets"]:
        head = (
            f"Target: {t['observer']} pooled >= {100 * t['pooled_at_least']:.0f}% at sigma {t['noise_deg']:g} deg, "
            f"bias {t['bias_deg']:g}, {t['rate_hz']:g} Hz: "
        )
        if t["met"] is None:
            got = f"{100 * t['ratio']:.1f}%, " if t["ratio"] is not None else ""
            lines.append(head + got + f"not evaluated ({t['note']})")
        else:
            lines.append(head + f"{100 * t['ratio']:.1f}%, target {'met' if t['met'] else 'missed'}")
    return "\n".join(lines)


def plot_noise(result: dict, path) -> None:
    """Success ratio against sigma (bias 0) and against bias (at the bias
    sweep's sigma), pooled (thick) and per row (thin), both observers;
    dotted lines at the targets. PNG, PDF or SVG by the suffix."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    st = result["settings"]
    colours = {"gho": "tab:blue", "locate": "tab:red"}
    labels = {"gho": "GHO (known edge)", "locate": "initial pose"}
    fig, (a_n, a_b) = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for name, o in result["observers"].items():
        c = colours[name]
        sweeps = (
            (a_n, [lv for lv in o["levels"] if lv["bias_deg"] == 0.0], "noise_deg"),
            (a_b, [lv for lv in o["levels"] if lv["noise_deg"] == st["bias_noise_deg"]], "bias_deg"),
        )
        for ax, lvs, x_key in sweeps:
            lvs = sorted(lvs, key=lambda lv: lv[x_key])
            if not lvs:
                continue
            xs = [lv[x_key] for lv in lvs]
            for r in o["rows"]:
                ax.plot(xs, [lv["rows"][r["key"]]["ratio"] for lv in lvs], color=c, lw=0.7, alpha=0.45)
            ax.plot(
                xs,
                [lv["pooled"]["ratio"] for lv in lvs],
                color=c,
                lw=2.2,
                marker="o",
                label=f"{labels[name]}, pooled (thin: rows)",
            )
        for t in result["targets"]:
            if t["observer"] == name:
                a_n.axhline(t["pooled_at_least"], color=c, ls=":", lw=1.0)
                a_n.plot([t["noise_deg"]], [t["pooled_at_least"]], marker="x", color=c, ms=8)
    a_n.set_xlabel("noise sigma (deg), no bias")
    a_b.set_xlabel(f"bias (deg), sigma {st['bias_noise_deg']:g} deg")
    a_n.set_ylabel("success ratio")
    for ax in (a_n, a_b):
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    a_n.legend(loc="lower left", fontsize=8)
    fig.suptitle(
        f"{st['tests_per_row']} tests per row per level, readings at {st['rate_hz']:g} Hz, seed {st['seed']} "
        f"(x: the targets at {TARGETS[0][3]:g} Hz)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
