"""The `pushsense` command.

    pushsense simulate SCENARIO [-o OUT] [--plot FILE]
    pushsense sense SCENARIO [--sensor PARAMS] [-o OUT] [--plot FILE] [--seed N] [--calibration CAL] [--tare N]
    pushsense calibrate [--sensor PARAMS] [-o CAL.json] [--seed N]
    pushsense observe PROBLEM [-o OUT] [--plot FILE] [--truth TRAJ]
    pushsense locate PROBLEM [-o OUT] [--table FILE | --build-table FILE]
    pushsense reproduce table1|table2|table3|noise [--tests N] [--seed S] [-o OUT.json]

Bad input prints its message (naming the field) on stderr and exits with 2.
"""

from __future__ import annotations

import argparse
import sys

from .locate import add_parser as _add_locate
from .locate import run as _run_locate
from .reproduce import add_parser as _add_reproduce
from .reproduce import run as _run_reproduce
from .scenario import load_scenario
from .simulate import simulate


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # exit 2 with a one-line message
        self.print_usage(sys.stderr)
        print(f"pushsense: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="pushsense", description="Pose and motion of a pushed object from fingertip contact.")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="simulate a push and write its trajectory")
    s.add_argument("scenario", help="scenario file (.json or .toml)")
    s.add_argument("-o", "--output", help="output file: .json, .csv or .npz (JSON on stdout without it)")
    s.add_argument("--plot", metavar="FILE", help="also draw the scene and u, s, omega panels (PNG, PDF, SVG)")
    e = sub.add_parser("sense", help="simulate a push and what the fingertip sensor reports")
    e.add_argument("scenario", help="scenario file (.json or .toml)")
    e.add_argument("--sensor", metavar="PARAMS", help="sensor parameters (.json or .toml); defaults otherwise")
    e.add_argument("-o", "--output", help="output file: .json, .csv or .npz (JSON on stdout without it)")
    e.add_argument("--plot", metavar="FILE", help="also draw reported against true contact")
    e.add_argument("--seed", type=int, default=0, help="random seed of the sensor's noise (default 0)")
    e.add_argument(
        "--calibration",
        metavar="CAL",
        help="a saved calibration (.json) or 'nominal'; default: calibrate on the simulated bench",
    )
    e.add_argument(
        "--tare",
        type=int,
        default=0,
        metavar="N",
        help="re-zero on N unloaded readings just before the push (removes the zero drift); default 0",
    )
    ob = sub.add_parser("observe", help="the GHO observer: pose and motion from dense contact readings")
    ob.add_argument("problem", help="problem file (.json or .toml): a scenario without contact, with readings")
    ob.add_argument("-o", "--output", help="output file (.json; stdout without it)")
    ob.add_argument("--plot", metavar="FILE", help="also draw the estimates (and the truth, with --truth) over time")
    ob.add_argument(
        "--truth", metavar="TRAJ", help="a trajectory (from pushsense simulate) to draw against the estimates"
    )
    c = sub.add_parser("calibrate", help="calibrate the fingertip sensor on the simulated bench")
    c.add_argument("--sensor", metavar="PARAMS", help="sensor parameters (.json or .toml)")
    c.add_argument("-o", "--output", help="calibration file (.json; stdout without it)")
    c.add_argument("--seed", type=int, default=0)
    _add_locate(sub)
    _add_reproduce(sub)
    return p


def _simulate(args: argparse.Namespace) -> int:
    sc = load_scenario(args.scenario)
    traj = simulate(sc)
    if args.output:
        traj.save(args.output)
    else:
        sys.stdout.write(traj.to_json() + "\n")
    if args.plot:
        from .plot import plot_trajectory

        plot_trajectory(traj, sc, args.plot)
    for w in traj.warnings:
        print(f"pushsense: warning: {w}", file=sys.stderr)
    if not traj.success:
        print(f"pushsense: {traj.message}", file=sys.stderr)
        return 1
    return 0


def _observe(args: argparse.Namespace) -> int:
    import json

    from .observe import observe

    res = observe(args.problem)
    if args.output:
        res.save(args.output)
    else:
        sys.stdout.write(json.dumps(res.to_dict(), indent=1) + "\n")
    if args.plot:
        from .plot import plot_observation
        from .trajectory import Trajectory

        truth = Trajectory.load(args.truth) if args.truth else None
        plot_observation(res, args.plot, truth)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "simulate":
            return _simulate(args)
        if args.command == "observe":
            return _observe(args)
        if args.command == "sense":
            from .sensor import sense_command

            return sense_command(
                args.scenario, args.sensor, args.output, args.plot, args.seed, args.calibration, args.tare
            )
        if args.command == "calibrate":
            from .sensor import calibrate_command

            return calibrate_command(args.sensor, args.output, args.seed)
        if args.command == "locate":
            return _run_locate(args)
        if args.command == "reproduce":
            return _run_reproduce(args)
    except ValueError as e:
        print(f"pushsense: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"pushsense: {e}", file=sys.stderr)
        return 2
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
