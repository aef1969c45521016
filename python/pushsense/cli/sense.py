"""`pushsense sense`: what the fingertip sensor reports during a push."""

from __future__ import annotations

import argparse

from .common import (
    DATA_SUFFIXES,
    FAILED,
    OK,
    PLOT_SUFFIXES,
    add_command,
    add_quiet,
    check_input,
    check_output,
    emit_json,
    summary,
    wrote,
)
from .common import error as print_error


def register(sub) -> None:
    p = add_command(
        sub,
        "sense",
        help="simulate a push and what the fingertip sensor reports",
        description=(
            "Simulate the push and the fingertip sensor's readings of it (beam, strain gauges, ADC, "
            "calibration) and write {t, u, valid, u_true, measurement, noise}: measurement is force_direction with "
            "the two bending bridges (the default), contact with bridges = 3 (the torsion bridge)."
        ),
        failed="the push's integration failed (the readings up to the failure are still written)",
    )
    p.add_argument("scenario", help="scenario file (.json or .toml)")
    p.add_argument("--sensor", metavar="PARAMS", help="sensor parameters (.json or .toml); defaults otherwise")
    p.add_argument("-o", "--output", help="output file: .json, .csv or .npz (JSON on stdout without it)")
    p.add_argument("--plot", metavar="FILE", help="also draw reported against true contact (PNG, PDF, SVG)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the sensor's noise (default 0)")
    p.add_argument(
        "--calibration",
        metavar="CAL",
        help="a saved calibration (.json) or 'nominal'; default: calibrate on the simulated bench",
    )
    p.add_argument(
        "--tare",
        type=int,
        default=0,
        metavar="N",
        help="re-zero on N unloaded readings just before the push (removes the zero drift); default 0",
    )
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_output(args.output, DATA_SUFFIXES)
    check_output(args.plot, PLOT_SUFFIXES, "plot")
    check_input(args.sensor, "sensor")
    if args.calibration is not None and args.calibration != "nominal":
        check_input(args.calibration, "calibration")
    from ..sensor import sense

    r = sense(args.scenario, args.sensor, seed=args.seed, calibration=args.calibration, tare=args.tare)
    if args.output:
        r.save(args.output)
    else:
        emit_json(r.to_json(), None)
    if args.plot:
        from ..sensor.plot import plot_sensed

        plot_sensed(r, args.plot)
    if not r.success:
        print_error(r.message)
    n, n_valid = len(r), int(r.valid.sum())
    frac = f"{n_valid / n:.1%}" if n else "none"
    summary(
        args,
        f"status {r.status} ({r.message}), {n} samples, {n_valid} valid ({frac})",
        wrote(args.output, args.plot),
    )
    return OK if r.success else FAILED
