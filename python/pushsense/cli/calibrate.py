"""`pushsense calibrate`: the fingertip sensor's calibration on the simulated bench."""

from __future__ import annotations

import argparse
import math

from .common import JSON_SUFFIXES, OK, add_command, add_quiet, check_input, check_output, emit_json, summary, wrote


def register(sub) -> None:
    p = add_command(
        sub,
        "calibrate",
        help="calibrate the fingertip sensor on the simulated bench",
        description=(
            "Load the simulated finger with known forces at known angles, fit the map from the ADC's "
            "voltages to force, and write it (for pushsense sense --calibration CAL.json)."
        ),
        failed=None,
    )
    p.add_argument("--sensor", metavar="PARAMS", help="sensor parameters (.json or .toml); defaults otherwise")
    p.add_argument("-o", "--output", help="calibration file (.json; stdout without it)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the bench's noise (default 0)")
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_output(args.output, JSON_SUFFIXES)
    check_input(args.sensor, "sensor")
    from ..sensor import calibrate, load_params

    cal = calibrate(load_params(args.sensor), seed=args.seed)
    d = cal.to_dict()
    emit_json(d, args.output)
    summary(args, _report(d), wrote(args.output))
    return OK


def _report(d: dict) -> str:
    rep = d.get("report") if isinstance(d.get("report"), dict) else {}
    parts = ["calibrated" + (f" on {rep['n_points']} bench points" if "n_points" in rep else "")]
    rms, worst = rep.get("rms_angle_residual"), rep.get("max_angle_residual")
    if isinstance(rms, (int, float)) and isinstance(worst, (int, float)):
        parts.append(f"angle residual rms {math.degrees(rms):.3g} deg, max {math.degrees(worst):.3g} deg")
    return ", ".join(parts)
