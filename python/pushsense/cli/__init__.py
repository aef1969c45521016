"""The `pushsense` command.

    pushsense simulate SCENARIO [-o OUT] [--plot FILE] [--quiet]
    pushsense sense SCENARIO [--sensor PARAMS] [-o OUT] [--plot FILE] [--seed N] [--calibration CAL] [--tare N]
    pushsense calibrate [--sensor PARAMS] [-o CAL.json] [--seed N]
    pushsense observe PROBLEM [-o OUT] [--plot FILE] [--truth TRAJ]
    pushsense locate PROBLEM [-o OUT] [--table FILE | --build-table FILE]
    pushsense reproduce table1|table2|table3|noise [--tests N] [--seed S] [-o OUT.json]
    pushsense --version

One module per subcommand (`register(subparsers)`, `run(args) -> int`),
the checks and output every command uses in `common`. Exit status: 0 success, 1 the
command ran but failed or found nothing (see each command's help), 2 bad
input (the message, naming the field, on stderr as `pushsense: <message>`).
Data goes to stdout (or `-o`); a one-line summary goes to stderr unless
`--quiet`.
"""

from __future__ import annotations

import argparse

from . import calibrate, common, locate, observe, reproduce, sense, simulate

#: The subcommands' modules, in the order of the help.
COMMANDS = (simulate, sense, calibrate, observe, locate, reproduce)


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    p = common.Parser(
        prog="pushsense",
        description="Pose and motion of a pushed object from fingertip contact.",
        epilog=common.exit_codes("the command ran but failed or found nothing (see the command's help)")
        + "\n\nSee pushsense COMMAND --help for each command's options.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"pushsense {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for m in COMMANDS:
        m.register(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Runs the command line `argv` (default `sys.argv[1:]`); returns the
    exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help, --version, or an argument error
        return e.code if isinstance(e.code, int) else (0 if e.code is None else common.BAD_INPUT)
    try:
        return int(args.run(args))
    except (ValueError, OverflowError, OSError) as e:
        common.error(_message(e))
        return common.BAD_INPUT
    except KeyboardInterrupt:
        common.error("interrupted")
        return 130


def _message(e: BaseException) -> str:
    if isinstance(e, OSError) and e.filename is not None and e.strerror:
        return f"{e.filename}: {e.strerror}"
    return str(e)


__all__ = ["COMMANDS", "build_parser", "main"]
