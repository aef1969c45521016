"""`pushsense observe`: the GHO observer's estimates from dense contact readings."""

from __future__ import annotations

import argparse

from .common import (
    FAILED,
    JSON_SUFFIXES,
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
        "observe",
        help="the GHO observer: pose and motion from dense contact readings",
        description=(
            "Run the GHO observer over the problem's readings and write its estimates over time: the contact "
            "(feature, edge, vertex, s), the object's world pose (x, y, theta) and velocity (vx, vy, omega), "
            "and the final estimate; corners and lost contact are followed with the simulator's model. "
            "Without contact.edge every edge is tried."
        ),
        failed="the estimate did not converge (the estimates are still written)",
    )
    p.add_argument("problem", help="problem file (.json or .toml): a scenario without contact, with readings")
    p.add_argument("-o", "--output", help="output file (.json; stdout without it)")
    p.add_argument("--plot", metavar="FILE", help="also draw the estimates (and the truth, with --truth) over time")
    p.add_argument(
        "--truth", metavar="TRAJ", help="a trajectory (from pushsense simulate) to draw against the estimates"
    )
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_output(args.output, JSON_SUFFIXES)
    check_output(args.plot, PLOT_SUFFIXES, "plot")
    check_input(args.problem, "problem")
    check_input(args.truth, "truth")
    from ..observe import observe

    truth = None
    if args.truth and args.plot:
        from ..trajectory import Trajectory

        truth = Trajectory.load(args.truth)
    res = observe(args.problem)
    emit_json(res.to_dict(), args.output)
    if args.plot:
        from ..plot import plot_observation

        plot_observation(res, args.plot, truth)
    converged = bool(res.converged)
    f = res.final
    if not converged:
        message = getattr(res, "message", "") or ""
        print_error(f"the estimate did not converge{': ' + message if message else ''}")
    verdict = "converged" if converged else "did not converge"
    feature = f["feature"]
    where = {
        "edge": f"edge {f['edge']}" if f["edge"] >= 0 else "the ellipse's boundary",
        "vertex": f"vertex {f['vertex']}",
        "flush": f"flush on edge {f['edge']}",
    }.get(feature, "without contact")
    summary(
        args,
        f"{verdict}, final {where}, s {f['s']:.6g}, omega {f['omega']:.4g} rad/s, v_t {f['v_t']:.4g} m/s, "
        f"pose x {f['x']:.6g} m, y {f['y']:.6g} m, theta {f['theta']:.6g} rad, {len(res.t)} estimates",
        wrote(args.output, args.plot),
    )
    return OK if converged else FAILED
