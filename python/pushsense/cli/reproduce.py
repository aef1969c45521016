"""`pushsense reproduce`: reruns of the seed paper's studies, printed beside
the paper's figures (stdout) and optionally written as JSON."""

from __future__ import annotations

import argparse
import json
import os
import sys

from .common import JSON_SUFFIXES, OK, PLOT_SUFFIXES, add_command, add_quiet, check_output, non_negative_int, summary
from .common import wrote as wrote_files

_NOISE_DESCRIPTION = """\
How the two observers fare as the fingertip sensor's contact angle gets worse.

The grid of sensor errors (the levels), in degrees on the contact angle u:

* noise sweep: Gaussian noise of standard deviation sigma in
  {0, 0.1, 0.25, 0.5, 1.0}, no bias;
* bias sweep: a constant bias in {0.25, 0.5, 1.0} added to every reading,
  at sigma 0.5 (the bias-0 point of that sweep is the noise sweep's 0.5).

At every level, --tests tests per row of each observer:

* gho: the GHO observer by the Table 1 protocol (known contact edge), the
  paper's four rows (frictionless and rolling, a_F 0 and 2.5 cm/s^2), 4
  observers per edge, the paper's duty cycle, readings at --rate Hz; gain
  zeta 3 on noisy readings (10, the paper's, on exact ones). With any error
  a test succeeds when s is within 1 mm and u within 1 degree for 0.2 s.
* locate: the initial-pose observer by the Table 3 protocol, its four rows,
  fitting a dense stream of readings at --rate Hz by least squares.

The same seed gives the same pushes at every level (the errors are drawn
from a stream of their own), so the curves compare like with like. The
targets, at sigma 0.5 degree, no bias, 2000 Hz: locate pooled over its rows
at least 90%, GHO (known edge) pooled at least 80%."""


_FRICTION_DESCRIPTION = """\
Both observers on the fingertip sensor's own stream as the finger's contact
friction grows.

locate: pushes by the Table 3 protocol with the sensor's 3 cm disk as the
finger and support friction 0.3. GHO: pushes by the Table 1 protocol (the
known edge) with the contact friction --mu-c (the rolling model; the
frictionless one at 0). Each push is read by the sensor model (ps.sense,
tared on 200 readings, 0.5 degree of noise at 0.3 N, at --rate Hz) and
observed from that stream. Variants:

* contact: the two-bridge sensor read as the contact (the old behaviour);
* force_direction: the same stream read as the force's direction, which
  each model predicts from its contact forces;
* three_bridge: the sensor with the torsion bridge, whose u is the contact.

Success: locate, the best candidate on the right edge, its centroid within
1 mm and its orientation within 1 degree; GHO, s within 1 mm and u within 1
degree for 0.2 s within 2 s. The targets, at mu_c 0.213: locate pooled at
least 90% with force_direction and three_bridge; GHO pooled over the
rolling rows at least 85%."""


def register(sub) -> None:
    from ..reproduce import SHAPES
    from ..reproduce_friction import MU_C, VARIANTS
    from ..reproduce_noise import BIAS_NOISE_DEG, BIASES_DEG, GHO_ROWS, NOISES_DEG, OBSERVERS

    p = add_command(
        sub,
        "reproduce",
        help="rerun one of the seed paper's studies",
        description="Rerun one of the seed paper's studies and print it beside the paper's figures.",
        failed=None,
    )
    what = p.add_subparsers(dest="study", required=True, metavar="STUDY")
    for name, about, long in (
        (
            "table1",
            "the GHO observer, known contact edge (Section 6.1, Table 1)",
            "Rerun Table 1 of the seed paper (Section 6.1): the GHO observer on random pushes of random "
            "polygons, the contact edge known; frictionless and rolling contact, two finger accelerations.",
        ),
        (
            "table2",
            "the GHO observer, unknown contact edge (Section 6.1, Table 2)",
            "Rerun Table 2 of the seed paper (Section 6.1): the GHO observer on random pushes of random "
            "polygons, the contact edge unknown (one observer bank per edge); with the failures by kind.",
        ),
    ):
        g = add_command(what, name, help=about, description=long, failed=None)
        g.add_argument("--tests", type=int, default=200, help="tests per row (default 200)")
        g.add_argument("--seed", type=non_negative_int, default=0, help="seed of the random tests (default 0)")
        g.add_argument(
            "--restarts",
            type=int,
            default=None,
            help="observers per edge (default: the observer's bank, one per 2.5 mm of the edge; "
            "1 is the paper's single observer)",
        )
        g.add_argument(
            "--radii",
            nargs=2,
            type=float,
            metavar=("LO", "HI"),
            help="paper-size polygons: the hull of 4-7 points at 0.7-1 times a radius drawn from [LO, HI] m "
            "(the paper's: 0.03 0.06); default: 4-9 points at radii 0.02-0.05 m",
        )
        g.add_argument(
            "--all-pushes",
            action="store_true",
            help="also the rows on every random push, none redrawn for corners or breaks, followed to 2.2 s "
            "(success: the world pose within 1 mm and 1 degree to the end, for at least 0.2 s)",
        )
        g.add_argument(
            "--noise",
            type=float,
            default=0.0,
            metavar="DEG",
            help="Gaussian noise on every valid reading's u, standard deviation in degrees, stated to the "
            "observer (gain 3, tracking tolerance 4 sigma); the same pushes as without it; the paper-protocol "
            "rows then judge the pose (s within 1 mm, u within 1 degree); default 0, exact readings",
        )
        g.add_argument("-o", "--output", help="write every test's result as JSON")
        add_quiet(g)
        g.set_defaults(run=run)
    t = add_command(
        what,
        "table3",
        help="the initial-pose observer on random shapes and pushes (Section 6.2)",
        description=(
            "Rerun Table 3 of the seed paper (Section 6.2): the initial-pose observer on random shapes and "
            "pushes, ellipse finger / ellipse object, line / ellipse and ellipse / polygon on a frictionless "
            "plane, and ellipse / polygon with support friction 0.3. Each test draws from its own random "
            "stream of the seed, so the figures do not depend on the number of cores."
        ),
        failed=None,
    )
    t.add_argument("--tests", type=int, help="tests per row (default: the paper's 1000, 1000, 200, 105)")
    t.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    t.add_argument(
        "--noise",
        type=float,
        default=0.0,
        metavar="DEG",
        help="Gaussian noise on every reading's u, standard deviation in degrees (times 1 cm on the line "
        "finger), stated to the observer; the same pushes as without it; default 0, exact readings",
    )
    t.add_argument("--rows", nargs="+", metavar="ROW", help="only these rows: " + " ".join(SHAPES))
    t.add_argument(
        "--all-pushes",
        action="store_true",
        help="also run every row keeping every push (none redrawn for corners or breaks), followed through "
        "corners and lost contact; reports the pushes that cross a corner and those that lose contact",
    )
    t.add_argument(
        "--rate",
        type=float,
        default=None,
        help="readings per second of the --all-pushes rows (default 100; 0: the paper's two, at T/2 and T)",
    )
    t.add_argument("--serial", action="store_true", help="one core (same figures)")
    add_quiet(t)
    t.add_argument("-o", "--output", help="write every figure and each failure's problem as JSON")
    t.set_defaults(run=run)

    n = add_command(
        what,
        "noise",
        help="both observers' success against the sensor's angular noise and bias",
        description=_NOISE_DESCRIPTION,
        failed=None,
        raw=True,
    )
    n.add_argument("--tests", type=int, default=100, help="tests per row per level (default 100)")
    n.add_argument(
        "--seed", type=non_negative_int, default=0, help="random seed (default 0); the same pushes at every level"
    )
    n.add_argument("--rate", type=float, default=2000.0, help="readings per second, Hz (default 2000)")
    n.add_argument(
        "--observers", nargs="+", default=list(OBSERVERS), metavar="OBS", help="gho and/or locate (default both)"
    )
    n.add_argument("--gho-rows", nargs="+", metavar="ROW", help="GHO rows (default all): " + " ".join(GHO_ROWS))
    n.add_argument(
        "--locate-rows", nargs="+", metavar="ROW", help="initial-pose rows (default all): " + " ".join(SHAPES)
    )
    n.add_argument(
        "--noises",
        nargs="*",
        type=float,
        default=list(NOISES_DEG),
        metavar="DEG",
        help="noise sweep, sigma in degrees, no bias (default 0 0.1 0.25 0.5 1)",
    )
    n.add_argument(
        "--biases",
        nargs="*",
        type=float,
        default=list(BIASES_DEG),
        metavar="DEG",
        help=f"bias sweep, degrees, at sigma {BIAS_NOISE_DEG:g} degree (default 0.25 0.5 1)",
    )
    n.add_argument("-o", "--output", help="write every figure, the settings and the machine as JSON")
    n.add_argument("--plot", help="plot success against sigma and against bias (PNG, PDF, SVG)")
    add_quiet(n)
    n.set_defaults(run=run)

    f = add_command(
        what,
        "friction",
        help="both observers on the sensor's stream against contact friction: contact, force direction, three bridges",
        description=_FRICTION_DESCRIPTION,
        failed=None,
        raw=True,
    )
    f.add_argument("--tests", type=int, default=100, help="tests per row per cell (default 100)")
    f.add_argument(
        "--seed", type=non_negative_int, default=0, help="random seed (default 0); the same pushes in every variant"
    )
    f.add_argument("--rate", type=float, default=2000.0, help="sensor readings per second, Hz (default 2000)")
    f.add_argument(
        "--mu-c",
        nargs="+",
        type=float,
        default=list(MU_C),
        metavar="MU",
        help="contact frictions (default " + " ".join(f"{m:g}" for m in MU_C) + ")",
    )
    f.add_argument(
        "--variants", nargs="+", default=list(VARIANTS), metavar="VARIANT", help="some of " + " ".join(VARIANTS)
    )
    f.add_argument("--rows", nargs="+", metavar="ROW", help="rows (default all): disk-ellipse disk-polygon")
    f.add_argument(
        "--observers", nargs="+", default=["locate", "gho"], metavar="OBS", help="some of locate gho (default both)"
    )
    f.add_argument("--gho-rows", nargs="+", metavar="ROW", help="GHO rows (default all): a_F-0 a_F-2.5")
    f.add_argument("-o", "--output", help="write every figure, the settings and the machine as JSON")
    f.add_argument("--plot", help="plot success against mu_c per variant (PNG, PDF, SVG)")
    add_quiet(f)
    f.set_defaults(run=run)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_output(args.output, JSON_SUFFIXES)
    check_output(getattr(args, "plot", None), PLOT_SUFFIXES, "plot")
    if args.study in ("table1", "table2"):
        return _gho(args)
    if args.study == "table3":
        return _table3(args)
    if args.study == "friction":
        return _friction(args)
    return _noise(args)


def _write_json(data: dict, output: str | os.PathLike | None) -> None:
    if output:
        with open(output, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=1)
            fh.write("\n")


def _ratio(successes: int, tests: int) -> str:
    return f"{successes}/{tests} ({100 * successes / tests:.1f}%)" if tests else "no tests"


def _gho(args: argparse.Namespace) -> int:
    from ..reproduce_gho import reproduce

    res = reproduce(
        args.study,
        tests=args.tests,
        seed=args.seed,
        out=args.output,
        restarts=args.restarts,
        progress=not args.quiet,
        radii=args.radii,
        all_pushes=args.all_pushes,
        noise_deg=args.noise,
    )
    sys.stdout.flush()
    rows = [
        f"{r['model']} a_F {100 * r['a_f']:g} cm/s^2 {_ratio(r['ours']['successes'], r['ours']['tests'])}"
        for r in res["rows"]
    ]
    if res.get("all_pushes"):
        ratio = lambda o: _ratio(o["successes"], o["tests"])  # noqa: E731
        rows += [f"all pushes {r['model']} a_F {100 * r['a_f']:g} cm/s^2 {ratio(r['ours'])}" for r in res["all_pushes"]]
    summary(args, "successes: " + ", ".join(rows), wrote_files(args.output) if args.output else "")
    return OK


def _table3(args: argparse.Namespace) -> int:
    from ..reproduce import format_table3, table3

    res = table3(
        tests=args.tests,
        seed=args.seed,
        parallel=not args.serial,
        progress=not args.quiet,
        rows=args.rows,
        noise_deg=args.noise,
        all_pushes=args.all_pushes,
        **({} if args.rate is None else {"rate": args.rate}),
    )
    print(format_table3(res))
    sys.stdout.flush()
    _write_json(res, args.output)
    rows = [f"{r['key']} {_ratio(r['successes'], r['tests'])}" for r in res["rows"]]
    rows += [
        f"{r['key']} all pushes {_ratio(r['successes'], r['tests'])} "
        f"(crossing a corner {_ratio(r['corners']['successes'], r['corners']['tests'])})"
        for r in res.get("all_pushes_rows", [])
    ]
    summary(args, "successes: " + ", ".join(rows), wrote_files(args.output) if args.output else "")
    return OK


def _report(args: argparse.Namespace, res: dict, text: str, plot) -> None:
    """Prints a study's table `text`, writes `res` to `--output` and plots
    it with `plot` to `--plot` (each if asked)."""
    print(text)
    sys.stdout.flush()
    _write_json(res, args.output)
    if args.plot:
        plot(res, args.plot)


def _summarise(args: argparse.Namespace, parts: list[str]) -> None:
    """The closing summary: `parts`, then the files written (if any)."""
    written = wrote_files(args.output, args.plot) if (args.output or args.plot) else ""
    summary(args, *parts, written)


def _noise(args: argparse.Namespace) -> int:
    from ..reproduce_noise import format_noise, noise_study, plot_noise

    res = noise_study(
        tests=args.tests,
        seed=args.seed,
        rate=args.rate,
        observers=args.observers,
        noises_deg=args.noises,
        biases_deg=args.biases,
        progress=not args.quiet,
        gho_rows=args.gho_rows,
        locate_rows=args.locate_rows,
    )
    _report(args, res, format_noise(res), plot_noise)
    parts = []
    for name, o in res["observers"].items():
        levels = [
            f"sigma {lv['noise_deg']:g} bias {lv['bias_deg']:g} deg {100 * lv['pooled']['ratio']:.1f}%"
            for lv in o["levels"]
        ]
        parts.append(f"{name} pooled: " + ", ".join(levels))
    _summarise(args, parts)
    return OK


def _friction(args: argparse.Namespace) -> int:
    from ..reproduce_friction import format_friction, friction_study, plot_friction

    res = friction_study(
        tests=args.tests,
        seed=args.seed,
        rate=args.rate,
        mu_c=args.mu_c,
        variants=args.variants,
        rows=args.rows,
        progress=not args.quiet,
        observers=args.observers,
        gho_rows=args.gho_rows,
    )
    _report(args, res, format_friction(res), plot_friction)
    parts = []
    for name, key in (("locate", "cells"), ("GHO", "gho_cells")):
        cells = [f"mu_c {c['mu_c']:g} {c['variant']} {100 * c['pooled']['ratio']:.1f}%" for c in res[key]]
        if cells:
            parts.append(f"{name} pooled: " + ", ".join(cells))
    _summarise(args, parts)
    return OK
