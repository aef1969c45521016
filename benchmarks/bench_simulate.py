"""pushsense benchmarks from Python, all figures in one run.

    python3 benchmarks/bench_simulate.py [--quick] [--out benchmarks/results.json]

(a) `ps.friction_integrals` for a 3-, 7- and 20-gon: time per call from
    Python, and how much of it is the Python call itself (argument
    conversion, parsing the object dict, building the polygon, the result
    array), estimated by the same call at omega = 0, where the integral is
    the trivial eq (16).
(b) The benchmark push (`benchmarks/push7.json`: disk r = 1 cm, 7-gon, from
    rest, 0.8 s, support friction 0.3) in process: RK4 dt = 0.01 (the
    paper's) and the default accuracy (its tolerances identified and
    printed), plus DOPRI5 rtol 1e-10, atol 1e-13 when that is not the
    default; each with its real-time factor (0.8 s / time) and its error
    against a tight reference (DOPRI5 rtol 1e-13, atol 1e-16), max over the
    81 samples.
(c) The numpy/scipy baseline (`benchmarks/baseline_numpy.py`) on the same
    push, its rtol tuned so that its error matches the default's, and the
    speed ratio.
(d) `ps.simulate_many` of 1,000 such pushes (s and the finger acceleration
    varied a little): pushes per second parallel and serial, the speed-up and
    the efficiency relative to linear speed-up on os.cpu_count() cores.

Times are medians over repeats (time.perf_counter, and time.process_time
for the CPU time of this process); each repeat runs the call enough times to
last 0.2 s (0.05 s with --quick), and the repeats of the things compared are
taken round-robin. The machine is shared and noisy: compare ratios taken in
the same run; where other jobs hold the cores, CPU time is the better guess
at an idle machine's wall time. Prints markdown tables and writes everything
to results.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

# Keep OpenBLAS (loaded with numpy/scipy) from spinning threads that would
# compete with rayon's in the simulate_many measurement.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import baseline_numpy  # noqa: E402
import pushsense as ps  # noqa: E402
from pushsense import _core  # noqa: E402

PUSH7 = HERE / "push7.json"
REF_INTEGRATOR = {"method": "dopri5", "rtol": 1e-13, "atol": 1e-16}
RK4 = {"method": "rk4", "dt": 0.01}


# ---------------------------------------------------------------------------
# timing
# ---------------------------------------------------------------------------


def timeit(fn, repeats, min_time):
    """Median (and min, max) seconds per call of `fn()` over `repeats`
    repeats, each of `number` calls lasting at least `min_time` s."""
    fn()  # warm up
    number = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        dt = time.perf_counter() - t0
        if dt >= min_time or number >= 1 << 24:
            break
        number = max(2 * number, int(number * 1.2 * min_time / max(dt, 1e-9)))
    per = [dt / number]
    for _ in range(repeats - 1):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        per.append((time.perf_counter() - t0) / number)
    return {
        "median_s": statistics.median(per),
        "min_s": min(per),
        "max_s": max(per),
        "repeats": repeats,
        "calls_per_repeat": number,
    }


def timeit_many(fns, repeats, min_time):
    """`timeit` for several functions, the repeats taken round-robin, so that
    a change of machine load hits all of them alike (ratios stay fair)."""
    numbers = {}
    for k, fn in fns.items():
        fn()
        number = 1
        while True:
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            dt = time.perf_counter() - t0
            if dt >= min_time or number >= 1 << 24:
                break
            number = max(2 * number, int(number * 1.2 * min_time / max(dt, 1e-9)))
        numbers[k] = number
    per = {k: [] for k in fns}
    cpu = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            n = numbers[k]
            c0, t0 = time.process_time(), time.perf_counter()
            for _ in range(n):
                fn()
            per[k].append((time.perf_counter() - t0) / n)
            cpu[k].append((time.process_time() - c0) / n)
    # cpu_median_s: CPU time of this process per call (time.process_time);
    # on a machine shared with other jobs it is the better estimate of the
    # wall time an idle machine would give (single-threaded calls only).
    return {
        k: {
            "median_s": statistics.median(v),
            "min_s": min(v),
            "max_s": max(v),
            "cpu_median_s": statistics.median(cpu[k]),
            "repeats": repeats,
            "calls_per_repeat": numbers[k],
        }
        for k, v in per.items()
    }


def machine():
    info = {
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pushsense": ps.__version__,
        "platform": platform.platform(),
    }
    try:
        import scipy

        info["scipy"] = scipy.__version__
    except ImportError:
        pass
    try:
        info["affinity"] = len(os.sched_getaffinity(0))
    except AttributeError:
        pass
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["cpu_model"] = line.split(":", 1)[1].strip()
                break
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                info["mem_total_gib"] = round(int(line.split()[1]) / 2**20, 1)
                break
    except OSError:
        pass
    info["loadavg_start"] = os.getloadavg()
    return info


def fmt_t(s):
    if s < 1e-6:
        return f"{s * 1e9:.0f} ns"
    if s < 1e-3:
        return f"{s * 1e6:.2f} us"
    if s < 1:
        return f"{s * 1e3:.3f} ms"
    return f"{s:.3f} s"


def table(headers, rows):
    out = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


# ---------------------------------------------------------------------------
# (a) friction integrals
# ---------------------------------------------------------------------------


def polygons():
    push = json.loads(PUSH7.read_text())["object"]
    k = np.arange(20)
    rng = np.random.default_rng(20)
    r20 = 0.03 * (1 + 0.1 * rng.uniform(-1, 1, 20))
    ang = 2 * np.pi * k / 20 + 0.05 * rng.uniform(-1, 1, 20)
    return {
        3: {"type": "polygon", "vertices": [[0.0, 0.0], [0.05, 0.0], [0.02, 0.04]], "mass": 0.1},
        7: push,
        20: {
            "type": "polygon",
            "vertices": np.stack([r20 * np.cos(ang), r20 * np.sin(ang)], 1).round(6).tolist(),
            "mass": 0.1,
        },
    }


def bench_friction(repeats, min_time):
    polys = polygons()
    rows, res = [], {}
    for n, obj in polys.items():
        props = ps.object_properties(obj)
        R = max(math.hypot(*p) for p in props["outline"])
        # Two states of the push: i.r.c. at 2 R (closed form about the i.r.c.)
        # and at 10 R (the far-field Gauss rule). v = 0.1 m/s.
        v = [0.06, 0.08]
        states = {"irc_2R": 0.1 / (2 * R), "irc_10R": 0.1 / (10 * R)}
        P = baseline_numpy.Polygon(obj["vertices"])
        ent = {"n": n, "R_m": R}
        for name, om in states.items():
            tm = timeit_many(
                {
                    "full": lambda: ps.friction_integrals(obj, v, om),
                    "core": lambda: _core.friction_integrals(obj, v, om),
                    "trans": lambda: _core.friction_integrals(obj, v, 0.0),
                    "base": lambda: P.friction_integrals(np.array(v), om),
                },
                repeats,
                min_time,
            )
            full, core, trans, base = tm["full"], tm["core"], tm["trans"], tm["base"]
            I1, I2 = ps.friction_integrals(obj, v, om)
            B1, B2 = P.friction_integrals(np.array(v), om)
            err = float(np.abs(np.asarray(I1) - B1).sum() / P.area + abs(I2 - B2) / (P.area * P.R))
            ent[name] = {
                "python_call_s": full["median_s"],
                "python_call_cpu_s": full["cpu_median_s"],
                "core_call_s": core["median_s"],
                "translation_call_s": trans["median_s"],
                "integral_est_s": max(core["median_s"] - trans["median_s"], 0.0),
                "baseline_numpy_s": base["median_s"],
                "baseline_vs_pushsense_err": err,
            }
            rows.append(
                [
                    f"{n}-gon",
                    name.replace("irc_", "i.r.c. at "),
                    fmt_t(full["median_s"]),
                    fmt_t(full["cpu_median_s"]),
                    fmt_t(core["median_s"]),
                    fmt_t(trans["median_s"]),
                    fmt_t(base["median_s"]),
                    f"{err:.0e}",
                ]
            )
        res[str(n)] = ent
    # A no-op call from Python into the extension, for scale: a bad argument
    # rejected at once is not representative; use a Python builtin instead.
    res["python_builtin_call_s"] = timeit(lambda: abs(1.0), repeats, min_time)["median_s"]
    md = table(
        [
            "object",
            "state",
            "ps.friction_integrals, wall",
            "CPU",
            "_core.friction_integrals",
            "same call at omega = 0",
            "numpy baseline (prebuilt polygon)",
            "baseline vs pushsense",
        ],
        rows,
    )
    return res, md


# ---------------------------------------------------------------------------
# (b), (c) one push
# ---------------------------------------------------------------------------


def errors(u, s, ref):
    return float(np.abs(np.asarray(u) - ref.u).max()), float(np.abs(np.asarray(s) - ref.s).max())


def wrapped(a, b):
    """max |a - b| for angles, modulo 2 pi (the reported branch of theta is
    pushsense's choice)."""
    d = np.asarray(a) - np.asarray(b)
    return float(np.abs((d + np.pi) % (2 * np.pi) - np.pi).max())


def identify_default(sc):
    """The default integrator's tolerances, found by matching the default
    trajectory bit for bit against explicit DOPRI5 settings (the binding does
    not expose them); None if none matches."""
    d = ps.simulate(sc)
    for rtol, atol in [(1e-9, 1e-9), (1e-9, 1e-12), (1e-10, 1e-13), (1e-8, 1e-11), (1e-11, 1e-14)]:
        e = ps.simulate(dict(sc, integrator={"method": "dopri5", "rtol": rtol, "atol": atol}))
        if np.array_equal(d.u, e.u) and np.array_equal(d.s, e.s) and d.stats == e.stats:
            return {"method": "dopri5", "rtol": rtol, "atol": atol}
    return None


def bench_push(repeats, min_time):
    sc = json.loads(PUSH7.read_text())
    dur = float(sc["duration"])
    ref = ps.simulate(dict(sc, integrator=REF_INTEGRATOR))
    assert ref.status == 0, ref.message
    out = {"reference": {"integrator": REF_INTEGRATOR, "stats": ref.stats}}
    default_tol = identify_default(sc)
    out["default_integrator"] = default_tol
    dlabel = (
        f"DOPRI5 rtol {default_tol['rtol']:g}, atol {default_tol['atol']:g}"
        if default_tol
        else "integrator not identified"
    )
    cases = [
        ("rk4_dt0.01", "pushsense, RK4 dt = 0.01 (paper's)", dict(sc, integrator=RK4)),
        ("default", f"pushsense, default ({dlabel})", dict(sc)),
        ("general_default", "pushsense, general path (7)-(10), default accuracy", dict(sc, dynamics="general")),
    ]
    if not (default_tol and default_tol["rtol"] == 1e-10):
        cases.append(
            (
                "dopri5_1e-10",
                "pushsense, DOPRI5 rtol 1e-10, atol 1e-13",
                dict(sc, integrator={"method": "dopri5", "rtol": 1e-10, "atol": 1e-13}),
            )
        )
    fns = {}
    for key, label, d in cases:
        scn = ps.Scenario(d)
        tr = ps.simulate(scn)
        assert tr.status == 0, tr.message
        eu, es = errors(tr.u, tr.s, ref)
        out[key] = {"label": label, "err_u": eu, "err_s": es, "stats": tr.stats}
        fns[key] = lambda scn=scn: ps.simulate(scn)
        fns[key + "/core_dict"] = lambda scn=scn: _core.simulate(scn._core)
        fns[key + "/from_dict"] = lambda d=d: ps.simulate(d)

    # (c) the baseline: agreement at its tightest, then tuned to the default's error.
    t, Y, nfev = baseline_numpy.simulate(sc, "DOP853", 1e-13, 1e-16)
    names = ["u", "s", "theta", "x", "y", "omega", "vx", "vy"]
    agree = {
        k: (wrapped(Y[i], ref.theta) if k == "theta" else float(np.abs(Y[i] - getattr(ref, k)).max()))
        for i, k in enumerate(names)
    }
    agree["nfev"] = nfev
    out["baseline_agreement_DOP853_1e-13_vs_reference"] = agree
    target_u, target_s = out["default"]["err_u"], out["default"]["err_s"]
    grid = [1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12, 3e-13, 1e-13]
    scan, chosen = {}, {}
    for method in ("RK45", "DOP853"):
        scan[method] = []
        for rt in grid:
            t0 = time.perf_counter()
            t, Y, nfev = baseline_numpy.simulate(sc, method, rt, rt * 1e-3)
            wall = time.perf_counter() - t0
            eu, es = errors(Y[0], Y[1], ref)
            scan[method].append(
                {"rtol": rt, "atol": rt * 1e-3, "nfev": nfev, "wall_single_s": wall, "err_u": eu, "err_s": es}
            )
            if eu <= target_u and es <= target_s:
                break
        chosen[method] = scan[method][-1]
        rt = chosen[method]["rtol"]
        fns["baseline/" + method] = lambda method=method, rt=rt: baseline_numpy.simulate(sc, method, rt, rt * 1e-3)
    out["baseline_scan"] = scan

    tm = timeit_many(fns, repeats, min_time)
    rows = []
    for key, label, d in cases:
        o = out[key]
        w = tm[key]["median_s"]
        n_rhs = o["stats"].get("n_rhs")
        c = tm[key]["cpu_median_s"]
        o.update(
            wall_s=w,
            cpu_s=c,
            wall_core_dict_s=tm[key + "/core_dict"]["median_s"],
            wall_from_dict_s=tm[key + "/from_dict"]["median_s"],
            realtime_factor=dur / w,
            realtime_factor_cpu=dur / c,
            us_per_rhs=w / n_rhs * 1e6 if n_rhs else None,
            timing=tm[key],
        )
        rows.append(
            [
                label,
                fmt_t(w),
                f"{dur / w:,.0f}x",
                fmt_t(c),
                f"{dur / c:,.0f}x",
                f"{o['err_u']:.1e}",
                f"{o['err_s']:.1e}",
                n_rhs,
                f"{w / n_rhs * 1e6:.2f} us" if n_rhs else "",
                fmt_t(o["wall_from_dict_s"]),
            ]
        )
    best = {}
    for method, c in chosen.items():
        w = tm["baseline/" + method]["median_s"]
        cp = tm["baseline/" + method]["cpu_median_s"]
        best[method] = dict(
            c,
            wall_s=w,
            cpu_s=cp,
            us_per_rhs=w / c["nfev"] * 1e6,
            realtime_factor=dur / w,
            matched=c["err_u"] <= target_u and c["err_s"] <= target_s,
            timing=tm["baseline/" + method],
        )
        rows.append(
            [
                f"numpy/scipy baseline, {method} rtol {c['rtol']:g} atol {c['atol']:g}",
                fmt_t(w),
                f"{dur / w:,.1f}x",
                fmt_t(cp),
                f"{dur / cp:,.1f}x",
                f"{c['err_u']:.1e}",
                f"{c['err_s']:.1e}",
                c["nfev"],
                f"{best[method]['us_per_rhs']:.1f} us",
                "",
            ]
        )
    out["baseline_matched"] = best
    fast_m = min(best, key=lambda m: best[m]["wall_s"])
    fast = best[fast_m]
    out["baseline_fastest_method"] = fast_m
    out["speed_ratio_baseline_over_default"] = fast["wall_s"] / out["default"]["wall_s"]
    out["speed_ratio_baseline_per_rhs_over_default"] = fast["us_per_rhs"] / out["default"]["us_per_rhs"]
    out["speed_ratio_baseline_over_default_cpu"] = fast["cpu_s"] / out["default"]["cpu_s"]
    md = table(
        [
            "run (0.8 s push, 7-gon)",
            "wall (median)",
            "real-time factor",
            "CPU time",
            "real-time factor (CPU)",
            "max err u (rad)",
            "max err s (m)",
            "RHS evals",
            "wall per RHS",
            "ps.simulate(dict), wall",
        ],
        rows,
    )
    md += (
        "\n\nErrors: max over the 81 samples against pushsense DOPRI5 rtol 1e-13, atol 1e-16 "
        f"({ref.stats.get('n_rhs')} RHS). Wall: `ps.simulate(Scenario)` on a pre-parsed scenario; the last column parses the dict too."
        f"\nBaseline at its tightest (DOP853 rtol 1e-13, {agree['nfev']} RHS) vs that reference: max |du| = {agree['u']:.1e} rad, "
        f"|ds| = {agree['s']:.1e} m, |dtheta| = {agree['theta']:.1e} rad (mod 2 pi), |dx| = {agree['x']:.1e} m, "
        f"|domega| = {agree['omega']:.1e} rad/s."
        f"\nSpeed ratio at equal accuracy: baseline ({fast_m}, rtol {fast['rtol']:g}) / pushsense default = "
        f"{out['speed_ratio_baseline_over_default']:.0f}x wall, {out['speed_ratio_baseline_over_default_cpu']:.0f}x CPU time "
        f"(per RHS evaluation: {out['speed_ratio_baseline_per_rhs_over_default']:.0f}x)."
        + (
            ""
            if fast["matched"]
            else " The baseline did not reach the default's error on the rtol grid: compare the errors."
        )
    )
    return out, md


# ---------------------------------------------------------------------------
# (e) contact friction: rolling and sliding against frictionless
# ---------------------------------------------------------------------------

CONTACT_CASES = [
    ("frictionless", "frictionless contact (mu_c = 0)", 0.0),
    ("rolling", "rolling throughout (mu_c = 0.5)", 0.5),
    ("sliding", "sliding, with a short roll (mu_c = 0.005)", 0.005),
]


def bench_contact_modes(repeats, min_time):
    """The benchmark push with finger friction: time and accuracy of the
    rolling and sliding runs as ratios to the frictionless one, same run."""
    sc = json.loads(PUSH7.read_text())
    dur = float(sc["duration"])
    out, fns, rows = {}, {}, []
    for key, label, mu in CONTACT_CASES:
        d = dict(sc, contact_friction=mu)
        ref = ps.simulate(dict(d, integrator=REF_INTEGRATOR))
        scn = ps.Scenario(d)
        tr = ps.simulate(scn)
        assert tr.status == 0 and ref.status == 0, (tr.message, ref.message)
        eu, es = errors(tr.u, tr.s, ref)
        changes = [e for e in tr.events if e["kind"] == "mode_change"]
        share = {m: float(np.mean(tr.mode == m)) for m in ("frictionless", "rolling", "sliding")}
        out[key] = {
            "label": label,
            "contact_friction": mu,
            "err_u": eu,
            "err_s": es,
            "stats": tr.stats,
            "mode_changes": [(e["t"], e["mode"]) for e in changes],
            "mode_share": share,
        }
        fns[key] = lambda scn=scn: ps.simulate(scn)
    tm = timeit_many(fns, repeats, min_time)
    base = tm["frictionless"]["median_s"]
    for key, label, mu in CONTACT_CASES:
        o = out[key]
        w = tm[key]["median_s"]
        o.update(wall_s=w, realtime_factor=dur / w, ratio_to_frictionless=w / base, timing=tm[key])
        modes = ", ".join(f"{m} {100 * f:.0f}%" for m, f in o["mode_share"].items() if f > 0)
        rows.append(
            [
                label,
                fmt_t(w),
                f"{dur / w:,.0f}x",
                f"{w / base:.2f}",
                f"{o['err_u']:.1e}",
                f"{o['err_s']:.1e}",
                o["stats"]["n_rhs"],
                len(o["mode_changes"]),
                modes,
            ]
        )
    md = table(
        [
            "run (0.8 s push, 7-gon)",
            "wall (median)",
            "real-time factor",
            "time / frictionless",
            "max err u (rad)",
            "max err s (m)",
            "RHS evals",
            "mode changes",
            "samples per mode",
        ],
        rows,
    )
    md += (
        "\n\nErrors against the same push at DOPRI5 rtol 1e-13, atol 1e-16. Rolling uses the disk-polygon "
        "closed form (42); sliding the general path with the cone-edge force."
    )
    return out, md


# ---------------------------------------------------------------------------
# (d) batches
# ---------------------------------------------------------------------------


def batch_scenarios(n, seed=0):
    """`n` variations of the benchmark push (s in [2, 4] mm, finger
    acceleration 0.22-0.28 m/s^2), drawn with a fixed seed. Draws that
    pushsense fails on are replaced by new draws and returned separately
    (a failure costs next to nothing and would flatter the figures)."""
    sc = json.loads(PUSH7.read_text())
    rng = np.random.default_rng(seed)
    good, failed = [], []
    while len(good) < n:
        cand = []
        for _ in range(n - len(good)):
            d = json.loads(json.dumps(sc))
            d["contact"]["s"] = float(rng.uniform(0.002, 0.004))
            d["finger_motion"][0]["acceleration"] = [0.0, float(rng.uniform(0.22, 0.28))]
            cand.append(ps.Scenario(d))
        for s, tr in zip(cand, ps.simulate_many(cand, parallel=True)):
            if tr.status == 0:
                good.append(s)
            else:
                failed.append(
                    {
                        "contact": s["contact"],
                        "finger_motion": s["finger_motion"],
                        "status": tr.status,
                        "message": tr.message,
                    }
                )
    return good, failed


def _cpu():
    """User + system CPU seconds of this process, all threads."""
    import resource

    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def bench_batch(n, repeats):
    t0 = time.perf_counter()
    scs, failed = batch_scenarios(n)
    t_prep = time.perf_counter() - t0
    # Sanity: parallel gives the serial loop's results, bit for bit.
    a = ps.simulate_many(scs[:50], parallel=True)
    b = ps.simulate_many(scs[:50], parallel=False)
    assert all(np.array_equal(x.u, y.u) and np.array_equal(x.s, y.s) for x, y in zip(a, b)), "parallel != serial"
    par, ser, cpu_par, cpu_ser = [], [], [], []
    for _ in range(repeats):  # interleaved, so drifting load hits both alike
        for parallel, wall, cpu in ((True, par, cpu_par), (False, ser, cpu_ser)):
            c0, t0 = _cpu(), time.perf_counter()
            ps.simulate_many(scs, parallel=parallel)
            wall.append(time.perf_counter() - t0)
            cpu.append(_cpu() - c0)
    tp, ts = statistics.median(par), statistics.median(ser)
    # CPU time (all threads of this process) tells contention from overhead:
    # cores_obtained = CPU / wall of the parallel run (at most cpu_count), and
    # work_inflation = parallel CPU / serial CPU (1 = no parallel overhead).
    cores = statistics.median(c / w for c, w in zip(cpu_par, par))
    inflation = statistics.median(cpu_par) / statistics.median(cpu_ser)
    ncpu = os.cpu_count() or 1
    speedup = ts / tp
    out = {
        "n": n,
        "repeats": repeats,
        "prepare_s": t_prep,
        "parallel_s": tp,
        "serial_s": ts,
        "parallel_per_s": n / tp,
        "serial_per_s": n / ts,
        "speedup": speedup,
        "cpu_count": ncpu,
        "efficiency": speedup / ncpu,
        "parallel_all_s": par,
        "serial_all_s": ser,
        "failed_draws": failed,
        "n_failed_draws": len(failed),
        "n_draws": n + len(failed),
        "speedup_min_over_min": min(ser) / min(par),
        "efficiency_min_over_min": min(ser) / min(par) / ncpu,
        "parallel_cpu_s": cpu_par,
        "serial_cpu_s": cpu_ser,
        "parallel_cores_obtained": cores,
        "parallel_work_inflation": inflation,
        "loadavg": os.getloadavg(),
    }
    md = table(
        ["batch", "wall (median)", "pushes / s", "per push"],
        [
            [f"simulate_many({n}, parallel=False)", fmt_t(ts), f"{n / ts:,.0f}", fmt_t(ts / n)],
            [f"simulate_many({n}, parallel=True)", fmt_t(tp), f"{n / tp:,.0f}", fmt_t(tp / n)],
        ],
    )
    md += (
        f"\n\nSpeed-up {speedup:.2f}x on os.cpu_count() = {ncpu}: efficiency {100 * speedup / ncpu:.0f}% of linear "
        f"(least-disturbed repeats, min/min: {min(ser) / min(par):.2f}x, {100 * min(ser) / min(par) / ncpu:.0f}%). "
        "Scenarios parsed beforehand; the times include turning the results into numpy trajectories."
        f"\nCPU time / wall time of the parallel runs: {cores:.2f} cores obtained of {ncpu}; parallel CPU time / serial CPU time "
        f"= {inflation:.2f} (1.00 = no parallel overhead). Load average {os.getloadavg()[0]:.2f}: with other jobs on the "
        "machine the speed-up measures the cores that were free, not pushsense."
    )
    if failed:
        md += (
            f"\n\n{len(failed)} of {n + len(failed)} draws failed in pushsense and were replaced by new draws; "
            f"first: s = {failed[0]['contact']['s']!r}, a = {failed[0]['finger_motion'][0]['acceleration']!r}: {failed[0]['message']}"
        )
    return out, md


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, shorter timings, a 200-push batch")
    ap.add_argument("--out", default=str(HERE / "results.json"))
    ap.add_argument(
        "--batch", type=int, default=None, help="pushes in the simulate_many batch (default 1000; 200 with --quick)"
    )
    ap.add_argument("--only", choices=["contact"], help="run one section only (contact: rolling and sliding pushes)")
    args = ap.parse_args(argv)
    repeats, min_time = (5, 0.05) if args.quick else (9, 0.2)
    n_batch = args.batch or (200 if args.quick else 1000)

    res = {"machine": machine(), "quick": args.quick, "scenario": str(PUSH7.relative_to(HERE.parent))}
    t_start = time.perf_counter()
    print(f"# pushsense benchmarks ({'quick' if args.quick else 'full'} run)\n")
    m = res["machine"]
    print(
        f"{m.get('cpu_model', '?')}, os.cpu_count() = {m['cpu_count']}, {m.get('mem_total_gib', '?')} GiB, "
        f"Python {m['python']}, numpy {m['numpy']}, scipy {m.get('scipy', '?')}, pushsense {m['pushsense']}, "
        f"load average at start {m['loadavg_start'][0]:.2f}\n",
        flush=True,
    )

    if args.only == "contact":
        res["contact_modes"], md = bench_contact_modes(repeats, min_time)
        print("## (e) contact friction: rolling and sliding pushes\n")
        print(md)
        return 0

    res["friction_integrals"], md = bench_friction(repeats, min_time)
    print("## (a) friction_integrals from Python (time per call)\n")
    print(md)
    print(
        f"\nA Python builtin call (abs(1.0)) costs {fmt_t(res['friction_integrals']['python_builtin_call_s'])} here. "
        "Each call parses the object dict and builds the polygon (with its far-field rule) in Rust; "
        "the omega = 0 column is that overhead plus the trivial eq (16), so the integral itself (0.1-10 us, see "
        "`cargo bench -p pushcore --bench friction`) is lost in the noise of the call. 'baseline vs pushsense' is "
        "|dI1|/A + |dI2|/(A R).\n",
        flush=True,
    )

    res["push"], md = bench_push(repeats, min_time)
    print("## (b), (c) one 0.8 s push in process (7-gon, from rest, support friction 0.3)\n")
    print(md + "\n", flush=True)

    res["batch"], md = bench_batch(n_batch, 3 if args.quick else 5)
    print("## (d) simulate_many\n")
    print(md + "\n")

    res["contact_modes"], md = bench_contact_modes(repeats, min_time)
    print("## (e) contact friction: rolling and sliding pushes\n")
    print(md + "\n", flush=True)

    p, b = res["push"], res["batch"]
    res["targets"] = {
        "default_push_realtime_factor_ge_1000": p["default"]["realtime_factor"] >= 1000,
        "default_push_realtime_factor_cpu_ge_1000": p["default"]["realtime_factor_cpu"] >= 1000,
        "default_push_ge_100x_faster_than_baseline": p["speed_ratio_baseline_over_default"] >= 100,
        "simulate_many_efficiency_ge_80pct": b["efficiency"] >= 0.8,
        "simulate_many_measurable": b["parallel_cores_obtained"] >= 0.9 * b["cpu_count"],
    }
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["total_run_s"] = time.perf_counter() - t_start
    print("## Targets (from this run)\n")
    print(
        table(
            ["target", "measured", "met"],
            [
                [
                    "default-accuracy push >= 1,000x real time",
                    f"{p['default']['realtime_factor']:,.0f}x wall, {p['default']['realtime_factor_cpu']:,.0f}x CPU time",
                    "met" if res["targets"]["default_push_realtime_factor_ge_1000"] else "not met",
                ],
                [
                    "default push >= 100x faster than numpy/scipy at equal accuracy",
                    f"{p['speed_ratio_baseline_over_default']:.0f}x wall, {p['speed_ratio_baseline_over_default_cpu']:.0f}x CPU time",
                    "met" if res["targets"]["default_push_ge_100x_faster_than_baseline"] else "not met",
                ],
                [
                    "simulate_many >= 80% of linear speed-up",
                    f"{100 * b['efficiency']:.0f}% ({b['speedup']:.2f}x on {b['cpu_count']}; "
                    f"{b['parallel_cores_obtained']:.2f} cores obtained)",
                    "met"
                    if res["targets"]["simulate_many_efficiency_ge_80pct"]
                    else (
                        "not met"
                        if b["parallel_cores_obtained"] >= 0.9 * b["cpu_count"]
                        else "not met as measured; not measurable while other jobs hold the cores"
                    ),
                ],
            ],
        )
    )
    print(
        f"\nload average at end {res['machine']['loadavg_end'][0]:.2f}; total {res['total_run_s']:.0f} s; figures in {args.out}"
    )
    Path(args.out).write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
