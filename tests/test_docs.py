"""The documentation's snippets run as written.

Every fenced block of README.md and docs/*.md whose info string is
``python``, ``sh`` or ``bash`` is run from the repository root:

- ``python`` blocks in a fresh ``python3`` subprocess (this test's
  interpreter and environment), each block on its own, so a block must
  import what it uses;
- ``sh`` and ``bash`` blocks with ``bash -e``; ``pushsense`` on their PATH
  is this interpreter's ``python -m pushsense.cli``, so the command runs the
  package under test, not some other installed copy.

A block passes when it exits with status 0. Snippets read the files in
``examples/`` and write only under ``out/`` (created here) or a temporary
directory. Keep each block quick (the whole file runs in well under a
minute).

Conventions for writers:

- ``text`` blocks are never run: use them for command synopses, outputs and
  long runs (full reproductions, benchmarks).
- An HTML comment ``<!-- no-test -->`` on the line just before a fence
  skips that one block. It is used once, for the README's first command,
  which installs the project; ``test_readme_first_command`` runs that
  command without its install step instead.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pushsense as ps
import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
RUN = {"python", "sh", "bash"}
SKIP = "<!-- no-test -->"
FENCE = re.compile(r"^```([A-Za-z0-9_+-]*)\s*$")
TIMEOUT = 120


def blocks(path: Path) -> list[tuple[int, str, str, bool]]:
    """The fenced blocks of a markdown file: (line, language, code, skipped)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    out = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        lang, start = m.group(1).lower(), i
        skipped = i > 0 and lines[i - 1].strip() == SKIP
        j = i + 1
        while j < len(lines) and lines[j].rstrip() != "```":
            j += 1
        assert j < len(lines), f"{path.name}:{start + 1}: unclosed fence"
        out.append((start + 1, lang, "\n".join(lines[i + 1 : j]) + "\n", skipped))
        i = j + 1
    return out


CASES = [
    pytest.param(p, line, lang, code, id=f"{p.relative_to(ROOT)}:{line}")
    for p in DOCS
    for line, lang, code, skipped in blocks(p)
    if lang in RUN and not skipped
]


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    """The snippets' environment: this one, with `pushsense` bound to this
    interpreter and package, a headless matplotlib, and `out/` present."""
    (ROOT / "out").mkdir(exist_ok=True)
    bin_dir = tmp_path_factory.mktemp("bin")
    shim = bin_dir / "pushsense"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m pushsense.cli "$@"\n')
    shim.chmod(0o755)
    e = dict(os.environ)
    e["PATH"] = f"{bin_dir}{os.pathsep}{e.get('PATH', '')}"
    pkg_parent = str(Path(ps.__file__).resolve().parent.parent)
    e["PYTHONPATH"] = os.pathsep.join(x for x in (pkg_parent, e.get("PYTHONPATH")) if x)
    e["MPLBACKEND"] = "Agg"
    return e


def run_block(lang: str, code: str, env: dict) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-c", code] if lang == "python" else ["bash", "-e", "-c", code]
    return subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=TIMEOUT)


@pytest.mark.parametrize("path,line,lang,code", CASES)
def test_snippet_runs(path, line, lang, code, env):
    r = run_block(lang, code, env)
    assert r.returncode == 0, (
        f"{path.name}:{line} ({lang}) exited {r.returncode}\n--- code\n{code}--- stdout\n{r.stdout[-3000:]}"
        f"--- stderr\n{r.stderr[-3000:]}"
    )


def test_readme_first_command(env):
    """The README opens with the install-and-run command (skipped above, as
    it reinstalls); its run part must work."""
    first = blocks(ROOT / "README.md")[0]
    line, lang, code, skipped = first
    assert skipped and lang == "sh", "the README's first block is the install command, marked <!-- no-test -->"
    install = "python3 -m pip install -e "
    commands = [c for c in code.splitlines() if c.strip() and not c.lstrip().startswith("#")]
    assert commands[0].startswith(install), commands[0]
    rest = commands[0].split("&&", 1)[1]
    r = run_block("sh", rest, env)
    assert r.returncode == 0, r.stderr
    assert (ROOT / "out" / "disk_polygon.json").stat().st_size > 0


def test_only_the_install_block_is_skipped():
    skipped = [(p.name, line) for p in DOCS for line, _, _, s in blocks(p) if s]
    assert skipped == [("README.md", blocks(ROOT / "README.md")[0][0])], skipped


LINK = re.compile(r"\]\(([^)#\s]+)(#[^)\s]*)?\)")


@pytest.mark.parametrize("path", DOCS, ids=[str(p.relative_to(ROOT)) for p in DOCS])
def test_links_stay_inside_the_repository(path):
    """Relative links resolve to files of the repository; nothing points
    outside it."""
    text = path.read_text(encoding="utf-8")
    assert "../shared" not in text
    for m in LINK.finditer(text):
        target = m.group(1)
        if re.match(r"[a-z]+://", target) or target.startswith("mailto:"):
            continue
        resolved = (path.parent / target).resolve()
        assert resolved.is_relative_to(ROOT), f"{path.name}: {target} points outside the repository"
        assert resolved.exists(), f"{path.name}: {target} does not exist"
