"""Random pushes on fresh data: how many run to `duration`.

Draws scenarios far from the project's own protocols and counts the pushes
that `ps.simulate` does not follow to their end (status -1), by message.
Drawn starts that the input check rejects (a corner below the finger, a
reflex corner, a self-intersecting outline) are counted apart: they are not
pushes.

- objects: star-shaped polygons of 3-10 corners at radii 0.92-1 (convex-ish)
  or 0.3-1 (deep notches) of R = 1-6 cm, and ellipses;
- fingers: disks of 2-30 mm, ellipses at any angle, lines of any normal;
- starts: on an edge, on a corner at any orientation, flush; support
  friction 0-0.6, finger friction 0-1;
- motion: 1-4 pieces of 0.01-5 m/s^2 in any direction, half of them a push,
  a brake harder than friction and a push again; a moving finger at the
  start with probability `--moving`.

    python3 benchmarks/sweep_simulate.py --draws 6000 --seed 300000
"""

from __future__ import annotations

import argparse
import collections
import copy
import json
import math
import random
import sys
import time

import numpy as np
import pushsense as ps


def polygon(rng: random.Random, notched: bool) -> list[list[float]]:
    n = rng.randint(3, 10)
    radius = rng.uniform(0.01, 0.06)
    angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(n))
    lo = 0.3 if notched else 0.92
    return [[radius * rng.uniform(lo, 1.0) * math.cos(a), radius * rng.uniform(lo, 1.0) * math.sin(a)] for a in angles]


def edge_s(vertices: list[list[float]], edge: int, frac: float) -> float:
    """`s` at a fraction of the edge (measured from the centroid's foot)."""
    v = np.asarray(vertices)
    x, y = v[:, 0], v[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cr = x * y1 - x1 * y
    area = cr.sum() / 2
    c = np.array([((x + x1) * cr).sum(), ((y + y1) * cr).sum()]) / (6 * area)
    a, b = v[edge] - c, v[(edge + 1) % len(v)] - c
    e = (b - a) / np.linalg.norm(b - a)
    foot = a - e * (a @ e)
    lo, hi = (a - foot) @ e, (b - foot) @ e
    return float(lo + (hi - lo) * frac)


def scenario(rng: random.Random, moving: float) -> dict:
    if rng.random() < 0.15:
        a = rng.uniform(0.01, 0.05)
        obj = {"type": "ellipse", "a": a, "b": a * rng.uniform(0.3, 1.0), "mass": 0.2}
    else:
        obj = {"type": "polygon", "vertices": polygon(rng, rng.random() < 0.4), "mass": rng.uniform(0.05, 1.0)}
    kind = rng.choice(["disk", "ellipse", "line"])
    finger = {
        "disk": {"type": "disk", "radius": rng.uniform(0.002, 0.03)},
        "ellipse": {"type": "ellipse", "a": 0.015, "b": rng.uniform(0.004, 0.015), "angle": rng.uniform(-3, 3)},
        "line": {"type": "line", "normal": [rng.uniform(-1, 1), rng.uniform(-1, 1)]},
    }[kind]
    u = rng.uniform(-0.02, 0.02) if kind == "line" else rng.uniform(-math.pi, math.pi)
    r = rng.random()
    if obj["type"] == "ellipse":
        contact = {"edge": 0, "s": rng.uniform(-math.pi, math.pi), "u": u}
    else:
        n = len(obj["vertices"])
        if r < 0.4 and kind != "line":
            i = rng.randrange(n)
            contact = {"edge": i, "s": edge_s(obj["vertices"], i, rng.uniform(0.05, 0.95)), "u": u}
        elif r < 0.7 or kind != "line":
            contact = {"vertex": rng.randrange(n), "u": u, "theta": rng.uniform(-math.pi, math.pi)}
        else:
            contact = {"edge": rng.randrange(n), "u": u}
    pieces = []
    if rng.random() < 0.5:  # push, brake harder than friction, push again
        d, amp = rng.uniform(-math.pi, math.pi), 10 ** rng.uniform(-1, 0.5)
        for fac, dur in [(1, 0.1), (-rng.uniform(3, 10), rng.uniform(0.02, 0.08)), (rng.uniform(0.5, 3), 0.4)]:
            pieces.append({"duration": dur, "acceleration": [fac * amp * math.cos(d), fac * amp * math.sin(d)]})
    for _ in range(rng.randint(0 if pieces else 1, 3)):
        amp, a = 10 ** rng.uniform(-2, 0.7), rng.uniform(-math.pi, math.pi)
        pieces.append({"duration": rng.uniform(0.05, 0.5), "acceleration": [amp * math.cos(a), amp * math.sin(a)]})
    sc = {
        "finger": finger,
        "object": obj,
        "support_friction": rng.choice([0.0, 0.1, 0.3, 0.6]),
        "contact_friction": rng.choice([0.0, 0.0, 0.1, 0.213, 0.5, 1.0]),
        "contact": contact,
        "finger_velocity": [0.0, 0.0],
        "finger_motion": pieces,
        "duration": sum(p["duration"] for p in pieces) + rng.uniform(0, 0.3),
        "sample_rate": 100,
    }
    if rng.random() < moving:
        speed, a = 10 ** rng.uniform(-3, -0.5), rng.uniform(-math.pi, math.pi)
        sc["finger_velocity"] = [speed * math.cos(a), speed * math.sin(a)]
    return sc


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=300000, help="draw k uses random.Random(seed + k)")
    ap.add_argument("--moving", type=float, default=0.7, help="probability of a moving finger at the start")
    ap.add_argument("-o", "--output", help="write the failing scenarios (JSON) here")
    args = ap.parse_args(argv)
    tally: collections.Counter = collections.Counter()
    failed = []
    start = time.perf_counter()
    for k in range(args.draws):
        sc = scenario(random.Random(args.seed + k), args.moving)
        try:
            tr = ps.simulate(copy.deepcopy(sc))
        except ValueError as e:
            tally["rejected: " + str(e).split(":")[0]] += 1
            continue
        if tr.status == 0:
            tally["to duration"] += 1
        else:
            tally["failed"] += 1
            failed.append({"seed": args.seed + k, "message": tr.message, "scenario": sc})
    pushes = tally["to duration"] + tally["failed"]
    print(f"{tally['to duration']} of {pushes} pushes to duration ({time.perf_counter() - start:.0f} s)")
    for key, count in sorted(tally.items()):
        if key.startswith("rejected"):
            print(f"  {key}: {count}")
    for f in failed:
        print(f"  draw {f['seed']}: {f['message']}")
    if args.output:
        with open(args.output, "w") as fh:
            json.dump(failed, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
