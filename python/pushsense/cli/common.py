"""What every subcommand shares: the parser class (bad arguments exit 2),
the exit-status epilog, output-path checks done before any computation,
input-file checks, writing data to stdout or a file, and the summary line."""

from __future__ import annotations

import argparse
import json
import os
import sys
import textwrap
from collections.abc import Iterable
from pathlib import Path
from typing import Any

#: Exit statuses.
OK, FAILED, BAD_INPUT = 0, 1, 2

DATA_SUFFIXES = (".json", ".csv", ".npz")
JSON_SUFFIXES = (".json",)
PLOT_SUFFIXES = (".png", ".pdf", ".svg")

_BAD_INPUT_TEXT = (
    "bad input: an invalid field or argument, a missing or unreadable input file, or a bad output path "
    "(the message, naming the field, on stderr)"
)


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors print the usage and
    `pushsense: <message>` on stderr and exit with status 2."""

    def error(self, message: str) -> None:
        self.print_usage(sys.stderr)
        print(f"pushsense: {message}", file=sys.stderr)
        raise SystemExit(BAD_INPUT)


_WIDTH = 79


def exit_codes(failed: str | None) -> str:
    """The epilog of a subcommand's help: its exit statuses."""
    lines = ["exit status:", "  0  success"]
    items = ([(1, failed)] if failed else []) + [(2, _BAD_INPUT_TEXT)]
    for code, text in items:
        lines.append(textwrap.fill(text, _WIDTH, initial_indent=f"  {code}  ", subsequent_indent="     "))
    return "\n".join(lines)


def fill(text: str) -> str:
    """`text`'s paragraphs (separated by blank lines) wrapped to the help's width."""
    return "\n\n".join(textwrap.fill(" ".join(par.split()), _WIDTH) for par in text.split("\n\n"))


def add_command(
    sub, name: str, help: str, description: str, failed: str | None, raw: bool = False
) -> argparse.ArgumentParser:
    """A subcommand with its description (wrapped unless `raw`) and its
    exit-status epilog."""
    return sub.add_parser(
        name,
        help=help,
        description=description if raw else fill(description),
        epilog=exit_codes(failed),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def add_quiet(p: argparse.ArgumentParser) -> None:
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output and no summary line on stderr")


def _suffix_list(suffixes: Iterable[str]) -> str:
    s = list(suffixes)
    return s[0] if len(s) == 1 else ", ".join(s[:-1]) + " or " + s[-1]


def check_output(path: str | os.PathLike | None, suffixes: Iterable[str], what: str = "output") -> None:
    """Raises ValueError (exit 2) unless `path` can be written as one of
    `suffixes`: a known suffix, an existing directory, not itself a
    directory. Called before any computation; None passes."""
    if path is None:
        return
    p = Path(path)
    suffixes = tuple(suffixes)
    if p.suffix.lower() not in suffixes:
        got = repr(p.suffix) if p.suffix else "none"
        raise ValueError(f"{what}: unknown suffix {got} in {os.fspath(path)}; use {_suffix_list(suffixes)}")
    if p.is_dir():
        raise ValueError(f"{what}: {os.fspath(path)} is a directory")
    parent = p.parent
    if not parent.is_dir():
        raise ValueError(f"{what}: directory {os.fspath(parent).rstrip('/')}/ does not exist")


def check_input(path: str | os.PathLike | None, what: str) -> None:
    """Raises ValueError (exit 2) unless `path` is a readable file; None passes."""
    if path is None:
        return
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{what}: no such file: {os.fspath(path)}")
    if not os.access(p, os.R_OK):
        raise ValueError(f"{what}: cannot read {os.fspath(path)}")


def emit_json(data: Any, output: str | os.PathLike | None) -> None:
    """`data` (a JSON-able object or a JSON text) to `output`, or to stdout
    without it."""
    text = data if isinstance(data, str) else json.dumps(data, indent=1)
    if output:
        Path(output).write_text(text + "\n", encoding="utf-8")
    else:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()


def wrote(*paths: str | os.PathLike | None) -> str:
    """The summary's tail: `wrote a, b` or `wrote stdout`."""
    given = [os.fspath(p) for p in paths if p]
    return "wrote " + ", ".join(given) if given else "wrote stdout"


def summary(args: argparse.Namespace, *parts: str) -> None:
    """The one-line summary on stderr, `pushsense <command>: <parts>`,
    unless --quiet."""
    if getattr(args, "quiet", False):
        return
    name = args.command if args.command != "reproduce" else f"reproduce {args.study}"
    print(f"pushsense {name}: " + "; ".join(p for p in parts if p), file=sys.stderr)


def error(message: str) -> None:
    """An error line on stderr (printed even with --quiet)."""
    print(f"pushsense: {message}", file=sys.stderr)


def warning(message: str) -> None:
    print(f"pushsense: warning: {message}", file=sys.stderr)


def non_negative_int(text: str) -> int:
    """An argparse type: a non-negative integer."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}")
    return n
