"""The `pushsense` command.

    pushsense simulate SCENARIO [-o OUT] [--plot FILE]
    pushsense locate PROBLEM [-o OUT] [--table FILE | --build-table FILE]
    pushsense reproduce table3 [--tests N] [--seed S] [-o OUT.json]

Bad input prints its message (naming the field) on stderr and exits with 2.
"""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional

from .locate import add_parser as _add_locate, run as _run_locate
from .reproduce import add_parser as _add_reproduce, run as _run_reproduce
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
    if not traj.success:
        print(f"pushsense: {traj.message}", file=sys.stderr)
        return 1
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "simulate":
            return _simulate(args)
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
