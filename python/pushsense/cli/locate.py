"""`pushsense locate`: the initial-pose observer, where the object started."""

from __future__ import annotations

import argparse

from .common import (
    FAILED,
    JSON_SUFFIXES,
    OK,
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
        "locate",
        help="the initial-pose observer: where the object started, from the readings",
        description=(
            "Find every initial contact (edge, s) and object pose consistent with the finger's initial "
            "contact contact.u and the readings taken during the push, best first, and write them as JSON. "
            "The result says whether two different poses explain the readings (ambiguous)."
        ),
        failed="no pose explains the readings (the candidates, if any, are still written)",
    )
    p.add_argument(
        "problem", help="problem file (.json or .toml): a scenario with contact.u and readings, no contact.s"
    )
    p.add_argument("-o", "--output", help="output JSON file (stdout without it)")
    p.add_argument("--table", metavar="FILE", help="locate from a precompiled table of this push")
    p.add_argument("--build-table", metavar="FILE", help="precompile this push's table to FILE, then locate from it")
    p.add_argument("--resolution", type=int, help="table points per edge (200) or on an ellipse (720)")
    p.add_argument("--guesses", type=int, help="starting guesses per edge (3) or on an ellipse (10)")
    p.add_argument("--tolerance", type=float, help="Newton's tolerance on u (1e-8)")
    p.add_argument("--noise", type=float, help="standard deviation of the reading noise (0)")
    p.add_argument(
        "--follow",
        choices=("auto", "edge", "all"),
        help="pushes the shooting follows: auto (default: those that keep their first edge, then every push "
        "through corners and gaps), edge, all",
    )
    p.add_argument("--serial", action="store_true", help="one core (same answer)")
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_output(args.output, JSON_SUFFIXES)
    check_output(args.build_table, JSON_SUFFIXES, "build-table")
    check_input(args.problem, "problem")
    check_input(args.table, "table")
    from ..locate import build_locate_table, locate

    table = args.table
    parallel = False if args.serial else None
    if args.build_table:
        build_locate_table(args.problem, args.build_table, resolution=args.resolution, parallel=parallel)
        table = args.build_table
    cands = locate(
        args.problem,
        guesses=args.guesses,
        tolerance=args.tolerance,
        noise=args.noise,
        table=table,
        parallel=parallel,
        follow=args.follow,
    )
    emit_json(cands.to_json(), args.output)
    if not cands.success:
        print_error(cands.message)
    summary(args, _describe(cands), wrote(args.output, args.build_table))
    return OK if cands.success else FAILED


def _describe(cands) -> str:
    n = len(cands)
    n_ok = sum(bool(c.get("consistent")) for c in cands)
    count = f"{n} candidate{'s' if n != 1 else ''}, {n_ok} consistent ({cands.method})"
    if not cands.success:
        return f"no pose explains the readings, {count}"
    best = cands[0]
    where = f"edge {best['edge']}, s {best['s']:.6g} m" if best["edge"] >= 0 else f"ellipse, s {best['s']:.6g}"
    amb = f"ambiguous: {cands.message}" if cands.ambiguous else "not ambiguous"
    return f"best {where}, residual {best['residual']:.3g}, {amb}, {count}"
