"""The fingertip sensor's cost per sample: does it keep up with 2000 Hz?

    python3 benchmarks/bench_sensor.py [--quick] [--out FILE.json]

(a) `sense` on a given trajectory (arrays at the sensor's rate, a push-like
    contact sweeping the disk), 0.8 s, 10 s and 60 s of readings at 2000 Hz,
    with a ready calibration: time per sample and the real-time factor
    (seconds of readings per second of computing). Also with the bench
    calibration redone inside the call (`calibration=None`), its fixed cost.
(b) The stages on 60 s of samples: geometry and inertia, the bending mode
    (`scipy.signal.lfilter`), bridges / card / ADC with noise, calibration
    and angles.
(c) End to end on the benchmark push (`benchmarks/push7.json`, 0.8 s):
    `sense(scenario)` (the simulation at 2000 Hz, the bench calibration and
    the readings) against `simulate` alone at 2000 Hz.
(d) `calibrate()` (24 angles x 4 loads + 4 tares, 200 samples each) and the
    static test `static_accuracy()` (16 x 1000 readings).

Times are medians over repeats of `time.perf_counter`, the things compared
taken round-robin; the machine is shared, so compare ratios from one run.
Prints a markdown table; `--out` also writes the numbers as JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import pushsense as ps  # noqa: E402
from pushsense import sensor  # noqa: E402
from pushsense.sensor import beam, model  # noqa: E402
from pushsense.sensor.readings import _read  # noqa: E402

HERE = Path(__file__).resolve().parent
PUSH7 = HERE / "push7.json"
sys.path.insert(0, str(HERE))
from bench_simulate import fmt_t, timeit_many  # noqa: E402


def sweep(duration, rate):
    """A push-like trajectory as arrays at `rate`: the contact sweeps 40
    degrees, the force varies, the finger accelerates."""
    t = np.arange(int(round(duration * rate)) + 1) / rate
    return {
        "t": t,
        "u": math.pi / 2 + 0.7 * np.sin(2 * math.pi * t / max(duration, 1.0)),
        "normal_force": 0.3 + 0.05 * np.cos(7 * t),
        "tangential_force": np.zeros_like(t),
        "finger_x": 0.01 * np.sin(3 * t),
        "finger_y": 0.125 * t**2,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, shorter timings")
    ap.add_argument("--out", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    repeats, min_time = (3, 0.05) if args.quick else (7, 0.2)
    p = sensor.SensorParams()
    fs = p.sample_rate
    cal = sensor.calibrate(p)
    res = {
        "machine": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "cpu_count": os.cpu_count(),
            "platform": platform.platform(),
        },
        "quick": args.quick,
        "sample_rate": fs,
    }
    print(f"# pushsense sensor benchmarks ({'quick' if args.quick else 'full'} run)\n")
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, os.cpu_count() = {os.cpu_count()}, "
        f"load average {os.getloadavg()[0]:.2f}; sensor at {fs:g} Hz\n"
    )

    # (a) per sample on a given trajectory.
    durations = (0.8, 10.0, 60.0)
    trajs = {d: sweep(d, fs) for d in durations}
    fns = {f"{d:g} s": (lambda tr=trajs[d]: sensor.sense(tr, p, calibration=cal)) for d in durations}
    fns["0.8 s, calibrating"] = lambda: sensor.sense(trajs[0.8], p, calibration=None)
    a = timeit_many(fns, repeats, min_time)
    rows = []
    print("## (a) `sense` on a trajectory (2000 Hz readings)\n")
    print("| readings | samples | time per call | per sample | real-time factor |")
    print("|---|---:|---:|---:|---:|")
    for k, v in a.items():
        d = float(k.split()[0])
        n = len(trajs[d]["t"])
        per = v["median_s"] / n
        rt = d / v["median_s"]
        rows.append({"case": k, "samples": n, "median_s": v["median_s"], "per_sample_s": per, "realtime_factor": rt})
        print(f"| {k} | {n} | {fmt_t(v['median_s'])} | {fmt_t(per)} | {rt:,.0f}x |")
    res["trajectory"] = rows

    # (b) the stages, on 60 s of samples.
    tr = trajs[60.0]
    n = len(tr["t"])
    finger = {"type": "disk"}
    t, u, nf, tf = tr["t"], tr["u"], tr["normal_force"], tr["tangential_force"]
    acc = np.c_[np.zeros(n), np.full(n, 0.25)]
    n_hat, t_hat = model.contact_frame(u, finger)
    f_c = -(nf[:, None] * n_hat + tf[:, None] * t_hat)
    f_tip = model.tip_force(p, f_c, acc)
    y = beam.bend(p, f_tip)
    rng = np.random.default_rng(0)
    volts, _ = model.adc_voltages(p, y, t - t[0], rng)
    stages = {
        "geometry and inertia": lambda: model.tip_force(p, -(nf[:, None] * model.contact_frame(u, finger)[0]), acc),
        "bending mode (lfilter)": lambda: beam.bend(p, f_tip),
        "bridges, card, ADC, noise": lambda: model.adc_voltages(p, y, t - t[0], rng),
        "calibration and angles": lambda: model.contact_angle(cal.apply(volts), finger),
        "whole chain (_read)": lambda: _read(p, cal, finger, t, u, nf, tf, acc, rng, True),
    }
    b = timeit_many(stages, repeats, min_time)
    print(f"\n## (b) the stages, {n} samples (60 s)\n")
    print("| stage | per sample |")
    print("|---|---:|")
    for k, v in b.items():
        print(f"| {k} | {fmt_t(v['median_s'] / n)} |")
    res["stages_per_sample_s"] = {k: v["median_s"] / n for k, v in b.items()}

    # (c) end to end on the benchmark push.
    sc = ps.load_scenario(str(PUSH7))
    sc2000 = sc.replace(sample_rate=fs)
    c = timeit_many(
        {
            "simulate at 2000 Hz": lambda: ps.simulate(sc2000),
            "sense(scenario)": lambda: sensor.sense(sc, p),
            "sense(scenario), given calibration": lambda: sensor.sense(sc, p, calibration=cal),
        },
        repeats,
        min_time,
    )
    nsamp = len(ps.simulate(sc2000))
    print(f"\n## (c) end to end: `benchmarks/push7.json`, {sc.duration:g} s, {nsamp} readings\n")
    print("| call | time | real-time factor |")
    print("|---|---:|---:|")
    for k, v in c.items():
        print(f"| {k} | {fmt_t(v['median_s'])} | {sc.duration / v['median_s']:,.0f}x |")
    res["push7"] = {k: v["median_s"] for k, v in c.items()}

    # (d) calibration and the static test.
    d = timeit_many(
        {
            "calibrate()": lambda: sensor.calibrate(p),
            "static_accuracy() (16 x 1000 readings)": lambda: sensor.static_accuracy(p, calibration=cal),
        },
        repeats,
        min_time,
    )
    print("\n## (d) calibration and the static test\n")
    print("| call | time |")
    print("|---|---:|")
    for k, v in d.items():
        print(f"| {k} | {fmt_t(v['median_s'])} |")
    res["calibration"] = {k: v["median_s"] for k, v in d.items()}

    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
