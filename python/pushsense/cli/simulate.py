"""`pushsense simulate`: a push's trajectory from a scenario."""

from __future__ import annotations

import argparse
import sys

from .common import DATA_SUFFIXES, FAILED, OK, PLOT_SUFFIXES, add_command, add_quiet, check_output, summary, wrote
from .common import error as print_error
from .common import warning as print_warning


def register(sub) -> None:
    p = add_command(
        sub,
        "simulate",
        help="simulate a push and write its trajectory",
        description=(
            "Simulate the finger pushing the object as the scenario describes and write the trajectory "
            "(time, contact and its feature, object pose and velocity, forces, events). The summary line on stderr "
            "gives the status, the events in order (kind@time) and the samples written."
        ),
        failed="the push's integration failed (the trajectory up to the failure is still written)",
    )
    p.add_argument("scenario", help="scenario file (.json or .toml)")
    p.add_argument("-o", "--output", help="output file: .json, .csv or .npz (JSON on stdout without it)")
    p.add_argument(
        "--plot",
        metavar="FILE",
        help="also draw the scene, the contact feature and the u, s, omega panels, events marked (PNG, PDF, SVG)",
    )
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_output(args.output, DATA_SUFFIXES)
    check_output(args.plot, PLOT_SUFFIXES, "plot")
    from ..scenario import load_scenario
    from ..simulate import simulate

    sc = load_scenario(args.scenario)
    traj = simulate(sc)
    if args.output:
        traj.save(args.output)
    else:
        sys.stdout.write(traj.to_json() + "\n")
        sys.stdout.flush()
    if args.plot:
        from ..plot import plot_trajectory

        plot_trajectory(traj, sc, args.plot)
    for w in traj.warnings:
        print_warning(w)
    if not traj.success:
        print_error(traj.message)
    summary(
        args,
        f"status {traj.status} ({traj.message})",
        f"events: {event_list(traj.events)}",
        f"{len(traj)} samples",
        wrote(args.output, args.plot),
    )
    return OK if traj.success else FAILED


def event_time(t: float) -> str:
    """`0.213`, `0.55`, `2.0`: a time to the millisecond, trailing zeros
    dropped; a time that would round to 0 keeps one significant digit."""
    t = float(t)
    text = f"{t:.3f}".rstrip("0")
    if text.endswith("."):
        text += "0"
    if t != 0 and float(text) == 0:
        text = f"{t:.1g}"
    return text


def event_list(events: list[dict], head: int = 8, tail: int = 3) -> str:
    """The events in order, each `kind@t`: `vertex@0.213, edge@0.301,
    contact_break@0.55, contact@0.71, end@2.0`. More than `head + tail + 1`
    of them: the first `head`, then what was left out counted by kind, then
    the last `tail`: `..., +12 more (vertex x6, edge x6), ...`. No events:
    `none`."""
    items = [f"{e.get('kind', '?')}@{event_time(e.get('t', float('nan')))}" for e in events]
    if len(items) <= head + tail + 1:
        return ", ".join(items) or "none"
    left = events[head : len(events) - tail]
    return ", ".join([*items[:head], f"+{len(left)} more ({event_kinds(left)})", *items[len(items) - tail :]])


def event_kinds(events: list[dict]) -> str:
    """`end` or `mode_change x3, end`: the events' kinds in order of first
    occurrence, with their counts."""
    counts: dict[str, int] = {}
    for e in events:
        counts[str(e["kind"])] = counts.get(str(e["kind"]), 0) + 1
    return ", ".join(k if n == 1 else f"{k} x{n}" for k, n in counts.items()) or "none"
