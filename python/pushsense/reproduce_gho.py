"""`pushsense reproduce table1` and `table2`: the seed paper's GHO
experiments (Section 6.1), run by the protocol in
`crates/pushcore/src/observe/tables.rs` (documented in docs/reproductions.md), printed
beside the paper's figures and written as JSON."""

from __future__ import annotations

import json
import math
import sys
import time

from . import _core

# The paper's rows: (type, a_F in m/s^2, tests, successes, ratio, avg time).
PAPER_TABLE1 = [
    ("frictionless", 0.0, 50, 42, 0.84, 0.776),
    ("frictionless", 0.025, 50, 44, 0.88, 0.738),
    ("rolling", 0.0, 500, 457, 0.914, 0.965),
    ("rolling", 0.025, 500, 456, 0.912, 0.939),
]
# Table 2 adds the failures: wrong point (right edge), wrong edge, divergence.
PAPER_TABLE2 = [
    ("frictionless", 0.0, 50, 26, 0.52, 0.733, 9, 8, 7),
    ("frictionless", 0.025, 50, 26, 0.52, 0.760, 9, 9, 6),
    ("rolling", 0.0, 500, 294, 0.588, 0.893, 32, 122, 52),
    ("rolling", 0.025, 500, 287, 0.574, 0.891, 35, 129, 49),
]
PAPER_DUTY = tuple(_core.OBSERVE_DEFAULTS["paper_duty"])


def gho_zeta(noise: float, bias: float = 0.0) -> float:
    """The gain on readings with a sensor error, as `ps.observe` takes it
    for readings of stated noise: `noisy_zeta` (3: a lower gain averages the
    noise over a longer window), else the paper's `zeta` (10)."""
    return _core.OBSERVE_DEFAULTS["noisy_zeta" if noise > 0 or bias != 0 else "zeta"]


def check_noise_deg(noise_deg, field: str = "--noise") -> float:
    """`noise_deg` as a float, or ValueError naming `field` unless it is a
    finite non-negative number (degrees)."""
    ok = not isinstance(noise_deg, bool) and isinstance(noise_deg, (int, float))
    if not (ok and math.isfinite(noise_deg) and noise_deg >= 0):
        raise ValueError(f"{field}: must be a finite non-negative number of degrees, got {noise_deg!r}")
    return float(noise_deg)


class Progress:
    """A one-line progress bar on `stream` (default: stderr at the time)."""

    def __init__(self, total: int, label: str, stream=None):
        stream = sys.stderr if stream is None else stream
        self.total, self.label, self.stream, self.done, self.t0 = total, label, stream, 0, time.perf_counter()

    def advance(self, n: int) -> None:
        self.done += n
        frac = self.done / max(self.total, 1)
        bar = "#" * int(30 * frac)
        el = time.perf_counter() - self.t0
        self.stream.write(f"\r{self.label} [{bar:<30}] {self.done}/{self.total} {el:6.1f} s")
        self.stream.flush()
        if self.done >= self.total:
            self.stream.write("\n")


def run_row(
    model: str,
    a_f: float,
    unknown: bool,
    tests: int,
    seed: int,
    zeta: float = 10.0,
    duty=PAPER_DUTY,
    progress: Progress | None = None,
    chunk: int = 16,
    restarts: int | None = None,
    rate: float = 100.0,
    noise: float = 0.0,
    bias: float = 0.0,
    radii: tuple[float, float] | None = None,
    all_pushes: bool = False,
) -> list[dict]:
    """`tests` tests of one row; seeds `seed * 1_000_003 + k` so rows differ.
    `restarts`: observers per edge (None: the default bank, sized by the
    edge). `rate` (Hz), `noise` and `bias` (rad): the readings (the paper's:
    exact, 100 Hz). `radii`: the paper-size polygons, the hull of 4-7 points
    at 0.7-1 times a radius drawn from `[lo, hi]` m (None: 4-9 points at
    2-5 cm). `all_pushes`: every push kept and followed to 2.2 s through
    corners and lost contact, success on the world pose (1 mm, 1 degree,
    to the end, for at least 0.2 s)."""
    seeds = [seed * 1_000_003 + k for k in range(tests)]
    out: list[dict] = []
    for i in range(0, tests, chunk):
        out.extend(
            _core.gho_table_tests(
                model,
                a_f,
                unknown,
                zeta,
                duty,
                seeds[i : i + chunk],
                True,
                True,
                restarts,
                rate,
                noise,
                bias,
                radii,
                all_pushes,
            )
        )
        if progress:
            progress.advance(len(seeds[i : i + chunk]))
    return out


def summarize(results: list[dict]) -> dict[str, float]:
    n = len(results)
    ok = [r for r in results if r["outcome"] == "success"]
    times = [r["time"] for r in ok]
    count = lambda k: sum(r["outcome"] == k for r in results)
    return {
        "tests": n,
        "successes": len(ok),
        "ratio": len(ok) / n if n else 0.0,
        "avg_time": sum(times) / len(times) if times else float("nan"),
        "wrong_point": count("wrong_point"),
        "wrong_edge": count("wrong_edge"),
        "divergence": count("divergence"),
        "failures": count("failure"),
        "redraws": sum(r["redraws"] for r in results),
        "corner_tests": sum(r.get("corner_time") is not None for r in results),
        "corner_successes": sum(r.get("corner_time") is not None and r["outcome"] == "success" for r in results),
    }


def reproduce(
    table: str,
    tests: int = 200,
    seed: int = 0,
    out: str | None = None,
    stream=None,
    zeta: float | None = None,
    duty=PAPER_DUTY,
    restarts: int | None = None,
    progress: bool = True,
    radii: tuple[float, float] | None = None,
    all_pushes: bool = False,
    noise_deg: float = 0.0,
) -> dict:
    """Runs Table 1 (known edge) or Table 2 (unknown edge) and prints it;
    `progress`: a progress bar per row on stderr; `stream`: where the
    table goes (default: stdout at the time of the call); `radii`: the
    paper-size protocol (see `run_row`); `all_pushes`: also the rows on
    every push, followed through corners and lost contact (see `run_row`),
    printed after the paper-protocol rows. `noise_deg`: Gaussian noise
    (degrees) on every reading's `u`, drawn from a stream of its own (the
    same pushes at every level) and stated to the observer as `ps.observe`
    takes stated noise (tracking tolerance 4 sigma, gain `gho_zeta`); the
    paper-protocol rows then judge the pose only (`s` within 1 mm, `u`
    within 1 degree, for 0.2 s). `zeta`: the gain (None: `gho_zeta`)."""
    noise_deg = check_noise_deg(noise_deg)
    noise = math.radians(noise_deg)
    zeta = gho_zeta(noise) if zeta is None else zeta
    if table not in ("table1", "table2"):
        raise ValueError(f"table: must be table1 or table2, got {table!r}")
    if tests < 1:
        raise ValueError(f"--tests: must be at least 1, got {tests}")
    if restarts is not None and restarts < 1:
        raise ValueError(f"--restarts: must be at least 1, got {restarts}")
    if radii is not None:
        lo, hi = (float(x) for x in radii)
        if not (0 < lo < hi < float("inf")):
            raise ValueError(f"--radii: needs 0 < LO < HI (m), got {lo:g} {hi:g}")
        radii = (lo, hi)
    unknown = table == "table2"
    paper = PAPER_TABLE2 if unknown else PAPER_TABLE1
    rows = []
    t0 = time.perf_counter()
    for k, row in enumerate(paper):
        model, a_f = row[0], row[1]
        prog = Progress(tests, f"{table} {model:>12} a_F {100 * a_f:.1f} cm/s^2") if progress else None
        res = run_row(
            model, a_f, unknown, tests, seed * 10 + k, zeta, duty, prog, restarts=restarts, noise=noise, radii=radii
        )
        rows.append({"model": model, "a_f": a_f, "paper": row, "ours": summarize(res), "tests": res})
    all_rows = []
    if all_pushes:
        for k, row in enumerate(paper):
            model, a_f = row[0], row[1]
            label = f"{table} all pushes {model:>12} a_F {100 * a_f:.1f} cm/s^2"
            prog = Progress(tests, label) if progress else None
            res = run_row(
                model,
                a_f,
                unknown,
                tests,
                seed * 10 + k,
                zeta,
                duty,
                prog,
                restarts=restarts,
                noise=noise,
                radii=radii,
                all_pushes=True,
            )
            all_rows.append({"model": model, "a_f": a_f, "ours": summarize(res), "tests": res})
    wall = time.perf_counter() - t0
    out_stream = sys.stdout if stream is None else stream
    _print(table, rows, out_stream, wall, radii, noise_deg)
    if all_pushes:
        _print_all(table, all_rows, out_stream, noise_deg)
    result = {
        "table": table,
        "tests_per_row": tests,
        "seed": seed,
        "zeta": zeta,
        "duty_cycle": duty,
        "restarts": restarts,
        "radii": radii,
        "noise_deg": noise_deg,
        "noise_rad": noise,
        "wall_s": wall,
        "rows": rows,
        "all_pushes": all_rows if all_pushes else None,
    }
    if out:
        with open(out, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1)
            f.write("\n")
    return result


def _print(table: str, rows: list[dict], stream, wall: float, radii=None, noise_deg: float = 0.0) -> None:
    unknown = table == "table2"
    title = "Table 2: unknown contact edge" if unknown else "Table 1: known contact edge"
    if radii:
        title += f", polygon radii {100 * radii[0]:g}-{100 * radii[1]:g} cm"
    if noise_deg:
        title += f", reading noise {noise_deg:g} degree (success: s within 1 mm, u within 1 degree)"
    stream.write(f"\n{title} (paper | pushsense), {wall:.1f} s\n\n")
    head = "| type | a_F (cm/s^2) | tests | successes | ratio | avg time (s) |"
    if unknown:
        head += " wrong point | wrong edge | divergence |"
    stream.write(head + "\n|" + "---|" * (head.count("|") - 1) + "\n")
    for r in rows:
        p, o = r["paper"], r["ours"]
        line = (
            f"| {r['model']} | {100 * r['a_f']:.1f} | {p[2]} \\| {o['tests']} | {p[3]} \\| {o['successes']} | "
            f"{100 * p[4]:.1f}% \\| **{100 * o['ratio']:.1f}%** | {p[5]:.3f} \\| {o['avg_time']:.3f} |"
        )
        if unknown:
            line += f" {p[6]} \\| {o['wrong_point']} | {p[7]} \\| {o['wrong_edge']} | {p[8]} \\| {o['divergence']} |"
        stream.write(line + "\n")
    redraws = sum(r["ours"]["redraws"] for r in rows)
    stream.write(
        f"\nPushes redrawn because they ended (vertex, contact break) within 1 s or slid (rolling rows): {redraws}.\n"
    )


def _print_all(table: str, rows: list[dict], stream, noise_deg: float = 0.0) -> None:
    """The rows on every push (no redraws for corners or breaks; rolling
    rows redraw a push that slides on its first edge, as the paper's)."""
    noisy = f", reading noise {noise_deg:g} degree" if noise_deg else ""
    stream.write(
        f"\n{'Table 2' if table == 'table2' else 'Table 1'}, all pushes{noisy}: every push followed to 2.2 s "
        "through corners and lost contact; success: the world pose within 1 mm and 1 degree from some time on "
        "to the end, for at least 0.2 s\n\n"
    )
    head = "| type | a_F (cm/s^2) | tests | successes | ratio | reach a corner | successes there | ratio there |"
    stream.write(head + "\n|" + "---|" * (head.count("|") - 1) + "\n")
    for r in rows:
        o = r["ours"]
        ct, cs = o["corner_tests"], o["corner_successes"]
        there = f"**{100 * cs / ct:.1f}%**" if ct else "-"
        stream.write(
            f"| {r['model']} | {100 * r['a_f']:.1f} | {o['tests']} | {o['successes']} | **{100 * o['ratio']:.1f}%** | "
            f"{ct} | {cs} | {there} |\n"
        )
    redraws = sum(r["ours"]["redraws"] for r in rows)
    stream.write(f"\nPushes redrawn because they slid on their first edge (rolling rows): {redraws}.\n")
