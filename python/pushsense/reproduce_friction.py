"""`pushsense reproduce friction`: both observers on the fingertip sensor's
own stream as the finger's contact friction grows.

    pushsense reproduce friction [--tests N] [--seed S] [--rate HZ] [--mu-c MU ...]
                                 [--variants VARIANT ...] [--observers locate gho]
                                 [--rows ROW ...] [--gho-rows ROW ...]
                                 [-o OUT.json] [--plot FILE] [--quiet]

The pushes follow the Table 3 protocol with the sensor's 3 cm disk as the
finger and support friction 0.3 (`pushcore::experiments::friction`), at
contact friction `mu_c`. Each push is read by the real sensor model,
`ps.sense(scenario, params, seed=.., calibration=.., tare=200)` at `rate`
Hz (default 2000): the default sensor with its amplifier noise raised to
40 nV/sqrt(Hz), 0.5 degree on the force direction at 0.3 N, the finger's
known inertia load added back (`inertia_compensation`), calibrated on the
bench once per sensor and tared before every push. `ps.locate` fits the
stream it gives (`r.readings()`, with its stated noise) by least squares.
The variants:

* `contact`: the two-bridge sensor read as the contact
  (`observer.measurement: "contact"`), what the observers did before;
* `force_direction`: the same readings with the stream's own measurement,
  the force direction that each simulated push predicts from its contact
  forces;
* `three_bridge`: the sensor with the torsion bridge (`bridges = 3`), whose
  `u` is the contact.

`contact` and `force_direction` read the same stream (the same sensor draw).
Success is Table 3's sensor criterion: the best candidate on the right edge,
its centroid within 1 mm and its orientation within 1 degree of the truth.
The target at the paper's `mu_c = 0.213`: pooled over the rows >= 90% with
both `force_direction` and `three_bridge`.

`gho`: the GHO observer by the Table 1 protocol (`pushcore::observe::tables`,
the known edge; the unit disk at 5 cm/s, a_F 0 and 2.5 cm/s^2, support
friction 0.3) with the push's contact friction `mu_c`: the rolling model
(43) when `mu_c > 0` (a push that slides is redrawn), the frictionless one
(32) at 0; the same sensor reads it; the noise study's observer settings
(zeta 3, the paper's duty cycle, 4 observers); success is the pose
criterion, `s` within 1 mm and `u` within 1 degree for 0.2 s within 2 s.
The GHO target at `mu_c = 0.213`: pooled over the rolling rows >= 85%.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import _core
from .reproduce_gho import Progress
from .reproduce_noise import _choice, _numbers

MU_C = (0.0, 0.1, 0.213, 0.4)
VARIANTS = ("contact", "force_direction", "three_bridge")
#: variant -> (bridges, observer.measurement; None: the stream's).
SENSORS = {"contact": (2, "contact"), "force_direction": (2, None), "three_bridge": (3, None)}
#: The amplifier's noise density (V/sqrt(Hz)): 0.5 degree on the two-bridge
#: force direction at 0.3 N (the default 20 nV gives 0.26 degree).
NOISE_DENSITY = 40e-9
TARE = 200
#: The target: (mu_c, variants, pooled ratio at least).
TARGET = (0.213, ("force_direction", "three_bridge"), 0.90)
#: The GHO target: (mu_c, pooled ratio at least), over the rolling rows.
GHO_TARGET = (0.213, 0.85)
OBSERVERS = ("locate", "gho")


def _sensor(bridges: int):
    from .sensor import SensorParams

    return SensorParams(bridges=bridges, amplifier_noise_density=NOISE_DENSITY, inertia_compensation=True)


def friction_study(
    tests: int = 100,
    seed: int = 0,
    rate: float = 2000.0,
    mu_c: Sequence[float] = MU_C,
    variants: Sequence[str] = VARIANTS,
    rows: Sequence[str] | None = None,
    progress: bool = True,
    workers: int | None = None,
    observers: Sequence[str] = OBSERVERS,
    gho_rows: Sequence[str] | None = None,
) -> dict:
    """Success ratios of `ps.locate` and of the GHO observer on the sensor's
    stream per contact friction, variant and row (see the module's
    docstring). `tests`: tests per row per cell; `rate`: Hz; `mu_c`: the
    contact frictions; `variants`: some of `VARIANTS`; `observers`: some of
    `OBSERVERS`; `rows`, `gho_rows`: some of `_core.friction_rows()` and
    `_core.friction_gho_rows()` keys (default all). Returns a JSON-able
    dict: settings, machine, wall time, every cell's figures and the
    targets."""
    from .sensor import calibrate
    from .sensor.readings import sense

    if isinstance(tests, bool) or not isinstance(tests, int) or tests < 1:
        raise ValueError(f"tests: must be a positive integer, got {tests!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ValueError(f"seed: must be an integer in [0, 2**32), got {seed!r}")
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (0 < rate <= 1e5):
        raise ValueError(f"rate: must be a positive number of Hz up to 1e5, got {rate!r}")
    mus = _numbers("mu_c", mu_c, True)
    if not mus:
        raise ValueError("mu_c: must give at least one contact friction")
    if len(set(mus)) != len(mus):
        raise ValueError(f"mu_c: repeated entries in {list(mus)!r}")
    var = _choice("variants", variants, VARIANTS)
    obs = _choice("observers", observers, OBSERVERS)
    all_rows = {r["key"]: r for r in _core.friction_rows()}
    keys = _choice("rows", rows if rows is not None else list(all_rows), list(all_rows))
    all_gho = list(_core.friction_gho_rows())
    gho_keys = _choice("gho_rows", gho_rows if gho_rows is not None else all_gho, all_gho)
    if "locate" not in obs:
        keys = []
    if "gho" not in obs:
        gho_keys = []
    rate = float(rate)
    workers = workers or os.cpu_count() or 1

    bridges = sorted({SENSORS[v][0] for v in var})
    params = {b: _sensor(b) for b in bridges}
    cals = {b: calibrate(params[b], seed=seed) for b in bridges}

    def each_variant(scenario: dict, stream_key: int, index: int, judge) -> dict[str, dict]:
        """`judge(readings, measurement)` per variant, each sensor's stream
        sensed once from `scenario` (seeded by `stream_key` and `index`)."""
        out: dict[str, dict] = {}
        streams: dict[int, dict] = {}
        for v in var:
            b, measurement = SENSORS[v]
            if b not in streams:
                ss = np.random.SeedSequence([seed, stream_key, index])
                streams[b] = sense(scenario, params[b], seed=ss, calibration=cals[b], tare=TARE).readings()
            r = judge(streams[b], measurement)
            r["stated_noise_deg"] = math.degrees(streams[b]["noise"])
            out[v] = r
        return out

    def one(mu: float, key: str, index: int) -> dict[str, dict]:
        g = _core.friction_push(key, seed, index, mu, rate)
        return each_variant(
            g["scenario"],
            list(all_rows).index(key),
            index,
            lambda readings, m: _core.friction_locate(key, seed, index, mu, rate, readings, m),
        )

    def one_gho(mu: float, key: str, index: int) -> dict[str, dict]:
        g = _core.friction_gho_push(key, seed, index, mu, rate)
        return each_variant(
            g["scenario"],
            100 + all_gho.index(key),
            index,
            lambda readings, m: _core.friction_gho(key, seed, index, mu, rate, readings, m),
        )

    bar = Progress(len(mus) * (len(keys) + len(gho_keys)) * tests, "friction", stream=sys.stderr) if progress else None

    def run_rows(pool, row_keys, label, run, mu) -> dict[str, dict[str, list[dict]]]:
        """Runs `run(mu, key, i)` for each test `i` of each row `key` in
        `pool`, the progress bar labelled `label(key)`: the results by
        variant, then row."""
        per: dict[str, dict[str, list[dict]]] = {v: {} for v in var}
        for key in row_keys:
            if bar:
                bar.label = label(key)
            results = []
            for res in pool.map(lambda i, key=key: run(mu, key, i), range(tests)):
                results.append(res)
                if bar:
                    bar.advance(1)
            for v in var:
                per[v][key] = [r[v] for r in results]
        return per

    t_all = time.perf_counter()
    cells = []
    gho_cells: list[dict] = []
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for mu in mus:
            t0 = time.perf_counter()
            per_row = run_rows(pool, keys, lambda key, mu=mu: f"friction mu_c {mu:5.3f} {key:<13}", one, mu)
            for v in var:
                rows_out = {k: _summary(per_row[v][k]) for k in keys}
                n = sum(r["tests"] for r in rows_out.values())
                k = sum(r["successes"] for r in rows_out.values())
                if keys:
                    cells.append(
                        {
                            "mu_c": mu,
                            "variant": v,
                            "rows": rows_out,
                            "pooled": {"tests": n, "successes": k, "ratio": k / n},
                            "seconds": time.perf_counter() - t0,
                        }
                    )
            t0 = time.perf_counter()
            gper = run_rows(pool, gho_keys, lambda key, mu=mu: f"friction GHO mu_c {mu:5.3f} {key:<9}", one_gho, mu)
            for v in var:
                if not gho_keys:
                    continue
                rows_out = {k: _gho_summary(gper[v][k]) for k in gho_keys}
                n = sum(r["tests"] for r in rows_out.values())
                k = sum(r["successes"] for r in rows_out.values())
                gho_cells.append(
                    {
                        "mu_c": mu,
                        "variant": v,
                        "model": "rolling" if mu > 0 else "frictionless",
                        "rows": rows_out,
                        "pooled": {"tests": n, "successes": k, "ratio": k / n},
                        "seconds": time.perf_counter() - t0,
                    }
                )
    result = {
        "study": "initial-pose observer on the sensor's stream against contact friction",
        "settings": {
            "tests_per_row": tests,
            "seed": seed,
            "rate_hz": rate,
            "mu_c": list(mus),
            "variants": var,
            "observers": obs,
            "rows": keys,
            "gho_rows": gho_keys,
            "sensor": {
                "amplifier_noise_density": NOISE_DENSITY,
                "inertia_compensation": True,
                "tare": TARE,
                "calibration_seed": seed,
            },
        },
        "protocol": {
            "table": 3,
            "pushes": "Table 3's objects and pushes, the sensor's disk finger (radius "
            f"{_core.FRICTION_FINGER_RADIUS:g} m), support friction 0.3, contact friction mu_c",
            "readings": f"ps.sense at {rate:g} Hz, tared on {TARE} readings; the stream with its stated noise",
            "success": "the best candidate on the right edge, its centroid within 1 mm and orientation within "
            "1 degree of the truth",
            "strict": "as well: explained within the stated noise, not ambiguous",
            "seeds": "push: friction_push(row, seed, index, mu_c); sensor: SeedSequence([seed, row, index])",
        },
        "gho_protocol": {
            "table": 1,
            "pushes": "Table 1's polygons, state and finger (the unit disk at 5 cm/s along +y, a_F 0 or 2.5 "
            "cm/s^2), support friction 0.3, contact friction mu_c (a push that slides is redrawn)",
            "observer": "known edge; rolling model (43) when mu_c > 0, frictionless (32) at 0; zeta 3, the "
            "paper's duty cycle, 4 observers; observer.measurement as the variant says",
            "success": "s within 1 mm and u within 1 degree of the truth for 0.2 s, starting within 2 s",
            "seeds": "push: friction_gho_push(row, seed, index, mu_c); sensor: SeedSequence([seed, 100 + row, index])",
        },
        "machine": {"platform": platform.platform(), "cpu_count": os.cpu_count(), "python": platform.python_version()},
        "pushsense": getattr(_core, "__version__", None),
        "cells": cells,
        "gho_cells": gho_cells,
    }
    result["target"] = _target(result)
    result["gho_target"] = _gho_target(result)
    result["wall_s"] = time.perf_counter() - t_all
    return result


def _summary(res: list[dict]) -> dict:
    n = len(res)
    ok = sum(r["verdict"] == "success" for r in res)
    strict = sum(bool(r["strict"]) for r in res)
    return {
        "tests": n,
        "successes": ok,
        "ratio": ok / n,
        "strict_successes": strict,
        "strict_ratio": strict / n,
        "wrong": sum(r["verdict"] == "wrong" for r in res),
        "not_found": sum(r["verdict"] == "not_found" for r in res),
        "flagged_ambiguous": sum(bool(r["ambiguous"]) for r in res),
        "mean_stated_noise_deg": sum(r["stated_noise_deg"] for r in res) / n,
        "redraws": sum(r["redraws"] for r in res),
        "failed_indices": [r["index"] for r in res if r["verdict"] != "success"],
    }


def _gho_summary(res: list[dict]) -> dict:
    n = len(res)
    ok = [r for r in res if r["outcome"] == "success"]
    return {
        "tests": n,
        "successes": len(ok),
        "ratio": len(ok) / n,
        "mean_time_s": sum(r["time"] for r in ok) / len(ok) if ok else None,
        "mean_stated_noise_deg": sum(r["stated_noise_deg"] for r in res) / n,
        "redraws": sum(r["redraws"] for r in res),
        "failed_indices": [r["index"] for r in res if r["outcome"] != "success"],
    }


def _gho_target(result: dict) -> dict:
    mu, need = GHO_TARGET
    cells = [c for c in result["gho_cells"] if c["mu_c"] == mu]
    t = {"mu_c": mu, "rows": "rolling", "pooled_at_least": need, "by_variant": {}, "met_by": []}
    if not cells:
        t["note"] = f"GHO at mu_c {mu:g} not run"
        return t
    for c in cells:
        t["by_variant"][c["variant"]] = c["pooled"]["ratio"]
        if c["pooled"]["ratio"] >= need:
            t["met_by"].append(c["variant"])
    return t


def _target(result: dict) -> dict:
    mu, variants, need = TARGET
    cells = [c for c in result["cells"] if c["mu_c"] == mu and c["variant"] in variants]
    t = {"mu_c": mu, "variants": list(variants), "pooled_at_least": need, "ratio": None, "met": None}
    if {c["variant"] for c in cells} != set(variants):
        t["note"] = f"mu_c {mu:g} with {', '.join(variants)} not all run"
        return t
    n = sum(c["pooled"]["tests"] for c in cells)
    k = sum(c["pooled"]["successes"] for c in cells)
    t.update(tests=n, successes=k, ratio=k / n, met=k / n >= need)
    t["by_variant"] = {c["variant"]: c["pooled"]["ratio"] for c in cells}
    return t


def format_friction(result: dict) -> str:
    """A markdown table: a line per contact friction and variant, a column
    per row and the pooled figure; then the target."""
    st = result["settings"]
    rows = st["rows"]
    lines = [
        f"the observers on the sensor's stream against contact friction: {st['tests_per_row']} tests per row per "
        f"cell, seed {st['seed']}, {st['rate_hz']:g} Hz, tared, {result['wall_s']:.1f} s",
    ]
    if result["cells"]:
        lines += [
            "",
            "locate, dense stream (Table 3 protocol):",
            "",
            "| mu_c | variant | " + " | ".join(rows) + " | pooled |",
            "|---|---|" + "---|" * (len(rows) + 1),
        ]
    for c in result["cells"]:
        cells = [_cell(c["rows"][k]) if k in c["rows"] else "not run" for k in rows]
        p = c["pooled"]
        pooled = f"**{p['successes']}/{p['tests']} {100 * p['ratio']:.1f}%**"
        lines.append(f"| {c['mu_c']:g} | {c['variant']} | " + " | ".join(cells) + f" | {pooled} |")
    t = result["target"]
    head = (
        f"locate target: pooled >= {100 * t['pooled_at_least']:.0f}% at mu_c {t['mu_c']:g} with "
        f"{' and '.join(t['variants'])}: "
    )
    if result["cells"]:
        if t["met"] is None:
            lines += ["", head + f"not evaluated ({t['note']})"]
        else:
            lines += ["", head + f"{100 * t['ratio']:.1f}%, target {'met' if t['met'] else 'missed'}"]
    grows = st["gho_rows"]
    if result["gho_cells"]:
        lines += [
            "",
            "GHO, known edge (Table 1 protocol; rolling model, frictionless at mu_c 0):",
            "",
            "| mu_c | variant | " + " | ".join(grows) + " | pooled |",
            "|---|---|" + "---|" * (len(grows) + 1),
        ]
        for c in result["gho_cells"]:
            cells = [f"{r['successes']}/{r['tests']} {100 * r['ratio']:.0f}%" for r in (c["rows"][k] for k in grows)]
            p = c["pooled"]
            pooled = f"**{p['successes']}/{p['tests']} {100 * p['ratio']:.1f}%**"
            lines.append(f"| {c['mu_c']:g} | {c['variant']} | " + " | ".join(cells) + f" | {pooled} |")
        g = result["gho_target"]
        if g["by_variant"]:
            got = ", ".join(f"{v} {100 * r:.1f}%" for v, r in g["by_variant"].items())
            met = ", ".join(g["met_by"]) or "no variant"
            lines += [
                "",
                f"GHO target: pooled >= {100 * g['pooled_at_least']:.0f}% over the rolling rows at mu_c "
                f"{g['mu_c']:g}: {got}; met by {met}",
            ]
    return "\n".join(lines)


def _cell(r: dict) -> str:
    return f"{r['successes']}/{r['tests']} {100 * r['ratio']:.0f}% (strict {100 * r['strict_ratio']:.0f}%)"


def plot_friction(result: dict, path) -> None:
    """Success ratio against mu_c per variant, pooled (thick) and per row
    (thin), locate left and GHO right (the observers run); dotted lines at
    the targets. PNG, PDF or SVG by the suffix."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    st = result["settings"]
    colours = {"contact": "tab:grey", "force_direction": "tab:red", "three_bridge": "tab:blue"}
    panels = [
        (name, cells, rows, target)
        for name, cells, rows, target in (
            ("locate, dense stream (Table 3 protocol)", result["cells"], st["rows"], result["target"]),
            ("GHO, known edge (Table 1 protocol)", result["gho_cells"], st["gho_rows"], result["gho_target"]),
        )
        if cells
    ]
    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(6.0 * max(1, len(panels)), 4.5), squeeze=False)
    for ax, (name, cells, rows, target) in zip(axes[0], panels):
        for v in st["variants"]:
            cs = sorted((c for c in cells if c["variant"] == v), key=lambda c: c["mu_c"])
            for k in rows:
                rs = [c for c in cs if k in c["rows"]]
                ax.plot(
                    [c["mu_c"] for c in rs], [c["rows"][k]["ratio"] for c in rs], color=colours[v], lw=0.7, alpha=0.45
                )
            # pooled only where every row was run (a cell may hold some rows)
            full = [c for c in cs if all(k in c["rows"] for k in rows)]
            ax.plot(
                [c["mu_c"] for c in full],
                [c["pooled"]["ratio"] for c in full],
                color=colours[v],
                lw=2.2,
                marker="o",
                label=f"{v}, pooled",
            )
        ax.axhline(target["pooled_at_least"], color="k", ls=":", lw=1.0)
        ax.axvline(target["mu_c"], color="k", ls=":", lw=0.6)
        ax.set_xlabel("contact friction mu_c")
        ax.set_ylabel("success ratio (thin: rows)")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
        ax.set_title(name, fontsize=10)
    fig.suptitle(
        f"{st['tests_per_row']} tests per row per cell, {st['rate_hz']:g} Hz, tared sensor, seed {st['seed']}",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
