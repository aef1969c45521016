"""Scenarios for the trajectory tests (contract dicts), one per pair, and the
checks that the contact stays on its feature and does not break."""

from __future__ import annotations

import copy

import numpy as np

from .shapes import PolygonShape, make_shape
from .simulator import Finger, _rot

PENTAGON = [[0.0, 0.0], [0.08, 0.0], [0.09, 0.03], [0.05, 0.06], [0.0, 0.04]]

BASE = {
    "disk_polygon": {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": PENTAGON, "mass": 0.2},
        "contact": {"edge": 0, "s": 0.004, "u": 1.5707963267948966},
        "finger_motion": [
            {"duration": 0.5, "acceleration": [0.02, 0.3]},
            {"duration": 0.3, "acceleration": [-0.05, 0.2]},
        ],
    },
    "ellipse_polygon": {
        "finger": {"type": "ellipse", "a": 0.015, "b": 0.008, "angle": 0.3},
        "object": {"type": "polygon", "vertices": PENTAGON, "mass": 0.2},
        "contact": {"edge": 0, "s": -0.003, "u": 1.7},
        "finger_motion": [{"duration": 0.8, "acceleration": [-0.03, 0.3]}],
    },
    "ellipse_ellipse": {
        "finger": {"type": "ellipse", "a": 0.015, "b": 0.006, "angle": 0.05},
        "object": {"type": "ellipse", "a": 0.04, "b": 0.025, "mass": 0.15},
        "contact": {"s": -1.5, "u": 1.6},
        "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.3]}],
    },
    "line_ellipse": {
        "finger": {"type": "line", "normal": [0.2, 1.0]},
        "object": {"type": "ellipse", "a": 0.04, "b": 0.025, "mass": 0.15},
        "contact": {"s": -1.2, "u": 0.004},
        "finger_motion": [{"duration": 0.8, "acceleration": [-0.05, 0.25]}],
    },
}

MOVING = {
    "disk_polygon": {"object_velocity": {"omega": 0.3, "v_t": 0.01}, "finger_velocity": [0.0, 0.05]},
    "ellipse_polygon": {"object_velocity": {"omega": -0.1, "v_t": 0.0}, "finger_velocity": [0.01, 0.04]},
    "ellipse_ellipse": {"object_velocity": {"omega": 0.1, "v_t": -0.005}, "finger_velocity": [0.0, 0.05]},
    "line_ellipse": {"object_velocity": {"omega": -0.3, "v_t": 0.01}, "finger_velocity": [0.0, 0.04]},
}

PAIRS = list(BASE)


def scenario(pair, mu, moving):
    sc = copy.deepcopy(BASE[pair])
    sc.update({"support_friction": mu, "contact_friction": 0.0, "gravity": 9.81, "duration": 0.8, "sample_rate": 100})
    if moving:
        sc.update(copy.deepcopy(MOVING[pair]))
    else:
        sc["object_velocity"] = {"omega": 0.0, "v_t": 0.0}
        sc["finger_velocity"] = [0.0, 0.0]
    return sc


def contact_report(sc, ref):
    """min normal force, contact-coordinate range, and (polygon) the margin to
    the edge's ends and to a second contact."""
    rep = {
        "min_normal_force": float(np.min(ref["normal_force"][1:])),
        "s_range": (float(np.min(ref["s"])), float(np.max(ref["s"]))),
    }
    shape = make_shape(sc["object"])
    if isinstance(shape, PolygonShape):
        e = sc["contact"]["edge"]
        p0, p1, t, n, foot = shape.edge(e)
        s0 = (p0 - foot) @ t
        s1 = (p1 - foot) @ t
        rep["edge_margin"] = float(min(np.min(ref["s"]) - s0, s1 - np.max(ref["s"])))
        fi = Finger(sc["finger"])
        us = np.linspace(-np.pi, np.pi, 1441)[:-1]
        pts = np.array([fi.point_normal(u)[0] for u in us])
        V = shape.vertices
        worst = np.inf
        for k in range(len(ref["t"])):
            f = np.array([ref["finger_x"][k], ref["finger_y"][k]])
            X = np.array([ref["x"][k], ref["y"][k]])
            Rm = _rot(ref["theta"][k])
            Q = (pts + f - X) @ Rm  # finger boundary in the body frame
            # distance of finger points to the other edges (segments)
            for i in range(len(V)):
                if i == e:
                    continue
                a, b = V[i], V[(i + 1) % len(V)]
                d = b - a
                tt = np.clip(((Q - a) @ d) / (d @ d), 0, 1)
                dist = np.hypot(*(Q - a - tt[:, None] * d).T)
                worst = min(worst, float(np.min(dist)))
        rep["second_contact_margin"] = worst
    return rep


# ---------------------------------------------------------------------------
# finger-contact friction (tests/test_contact_friction.py)
# ---------------------------------------------------------------------------
# Found with reference.contact_friction.  Pentagon edge 0 spans s in
# [-0.0423, 0.0377] m; its sliding normal-force coefficient can vanish
# (Painleve) only for mu_c >= 2 rho / h = 2.19, far above the values here.
# Each entry: pair, contact, contact_friction, finger_motion, optional
# finger_velocity / object_velocity; support friction 0.3, 0.8 s at 100 Hz.

HALF_PI = 1.5707963267948966

CF_CASES = {
    # |T/N| stays in [0.18, 0.38] < 0.6
    "disk_polygon-rolling": dict(
        pair="disk_polygon",
        contact={"edge": 0, "s": -0.01, "u": HALF_PI},
        contact_friction=0.6,
        finger_motion=[{"duration": 0.8, "acceleration": [0.1, 0.3]}],
    ),
    # slides on the T < 0 side from rest; slip >= 17 mm/s after the start
    "disk_polygon-sliding": dict(
        pair="disk_polygon",
        contact={"edge": 0, "s": -0.015, "u": HALF_PI},
        contact_friction=0.15,
        finger_motion=[{"duration": 0.8, "acceleration": [0.2, 0.3]}],
    ),
    # rolls until |T| = mu N, slides, the finger's x-acceleration reverses at
    # 0.4 s and the slip dies out: rolls again
    "disk_polygon-roll_slide_roll": dict(
        pair="disk_polygon",
        contact={"edge": 0, "s": 0.0, "u": HALF_PI},
        contact_friction=0.1,
        finger_motion=[{"duration": 0.4, "acceleration": [0.05, 0.3]}, {"duration": 0.4, "acceleration": [-0.2, 0.3]}],
    ),
    # the rolling force leaves the cone exactly at the finger switch (0.4 s)
    "disk_polygon-switch_slide": dict(
        pair="disk_polygon",
        contact={"edge": 0, "s": -0.01, "u": HALF_PI},
        contact_friction=0.4,
        finger_motion=[{"duration": 0.4, "acceleration": [0.1, 0.3]}, {"duration": 0.4, "acceleration": [0.5, 0.4]}],
    ),
    # slides with T < 0, sticks, then slides the other way (T > 0)
    "disk_polygon-slide_roll_slide": dict(
        pair="disk_polygon",
        contact={"edge": 0, "s": -0.025, "u": HALF_PI},
        contact_friction=0.1,
        finger_motion=[{"duration": 0.8, "acceleration": [0.15, 0.3]}],
    ),
    # moving start at 5 cm/s with zero slip (object moving with the finger)
    "disk_polygon-moving_rolling": dict(
        pair="disk_polygon",
        contact={"edge": 0, "s": -0.01, "u": HALF_PI},
        contact_friction=0.6,
        finger_velocity=[0.0, 0.05],
        object_velocity={"omega": 0.0, "v_t": 0.0},
        finger_motion=[{"duration": 0.8, "acceleration": [0.1, 0.2]}],
    ),
    # |T/N| in [0.13, 0.21] < 0.4
    "ellipse_polygon-rolling": dict(
        pair="ellipse_polygon",
        contact={"edge": 0, "s": -0.003, "u": 1.7},
        contact_friction=0.4,
        finger_motion=[{"duration": 0.8, "acceleration": [-0.03, 0.3]}],
    ),
    # slides from rest; slip >= 10 mm/s after the start
    "ellipse_polygon-sliding": dict(
        pair="ellipse_polygon",
        contact={"edge": 0, "s": -0.015, "u": 1.7},
        contact_friction=0.3,
        finger_motion=[{"duration": 0.8, "acceleration": [0.1, 0.3]}],
    ),
    # rolls, slides across the finger switch at 0.45 s, rolls again
    "ellipse_polygon-roll_slide_roll": dict(
        pair="ellipse_polygon",
        contact={"edge": 0, "s": -0.003, "u": 1.7},
        contact_friction=0.25,
        finger_motion=[
            {"duration": 0.45, "acceleration": [0.0, 0.3]},
            {"duration": 0.35, "acceleration": [-0.15, 0.3]},
        ],
    ),
}

CF_NAMES = list(CF_CASES)


def cf_scenario(name, **changes):
    """Contract scenario dict for a contact-friction case."""
    spec = copy.deepcopy(CF_CASES[name])
    pair = spec.pop("pair")
    sc = copy.deepcopy(BASE[pair])
    sc.update(
        {
            "support_friction": 0.3,
            "gravity": 9.81,
            "duration": 0.8,
            "sample_rate": 100,
            "finger_velocity": [0.0, 0.0],
            "object_velocity": {"omega": 0.0, "v_t": 0.0},
        }
    )
    sc.update(spec)
    sc.update(copy.deepcopy(changes))
    return sc
