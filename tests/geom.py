"""Contact geometry written independently of pushsense, from the contract's
definitions, for checking trajectories."""

import math

import numpy as np


def polygon_props(vertices):
    """Area, centroid and polar moment about the centroid (shoelace)."""
    p = np.asarray(vertices, float)
    q = np.roll(p, -1, axis=0)
    w = p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]
    area = w.sum() / 2
    c = ((p + q) * w[:, None]).sum(axis=0) / (6 * area)
    j = (w * ((p * p).sum(1) + (p * q).sum(1) + (q * q).sum(1))).sum() / 12
    return area, c, j - area * c @ c


def object_rho2(obj):
    if obj["type"] == "ellipse":
        return (obj["a"] ** 2 + obj["b"] ** 2) / 4
    area, _, jc = polygon_props(obj["vertices"])
    return jc / area


def object_point(obj, edge, s):
    """Contact point and unit tangent (CCW) in the centroid frame."""
    if obj["type"] == "ellipse":
        a, b = obj["a"], obj["b"]
        t = np.array([-a * math.sin(s), b * math.cos(s)])
        return np.array([a * math.cos(s), b * math.sin(s)]), t / np.linalg.norm(t)
    _, c, _ = polygon_props(obj["vertices"])
    v = np.asarray(obj["vertices"], float) - c
    a, b = v[edge], v[(edge + 1) % len(v)]
    e = (b - a) / np.linalg.norm(b - a)
    foot = a - e * (a @ e)
    return foot + s * e, e


def finger_point(finger, u):
    """Contact point (finger frame), unit CCW tangent and outward normal."""
    kind = finger["type"]
    if kind == "disk":
        r = finger["radius"]
        n = np.array([math.cos(u), math.sin(u)])
        return r * n, np.array([-n[1], n[0]]), n
    if kind == "ellipse":
        a, b, ang = finger["a"], finger["b"], finger.get("angle", 0.0)
        phi = u - ang
        t = math.atan2(a * math.sin(phi), b * math.cos(phi))
        rot = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
        p = rot @ [a * math.cos(t), b * math.sin(t)]
        tan = rot @ [-a * math.sin(t), b * math.cos(t)]
        tan /= np.linalg.norm(tan)
        return p, tan, np.array([tan[1], -tan[0]])
    n = np.asarray(finger["normal"], float)
    n = n / np.linalg.norm(n)
    tan = np.array([-n[1], n[0]])
    return u * tan, tan, n


def rot(th):
    return np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])


def residuals(sc, tr):
    """Per sample: gap between the two contact points, and the tangency sine
    (with the dot product of the two tangents, which must be -1)."""
    gaps, tans, dots = [], [], []
    for i in range(len(tr.t)):
        pf, tf, _ = finger_point(sc["finger"], tr.u[i])
        pb, tb = object_point(sc["object"], int(tr.edge[i]) if tr.edge[i] >= 0 else 0, tr.s[i])
        R = rot(tr.theta[i])
        world_f = np.array([tr.finger_x[i], tr.finger_y[i]]) + pf
        world_b = np.array([tr.x[i], tr.y[i]]) + R @ pb
        tbw = R @ tb
        gaps.append(np.linalg.norm(world_f - world_b))
        tans.append(tf[0] * tbw[1] - tf[1] * tbw[0])
        dots.append(tf @ tbw)
    return np.array(gaps), np.array(tans), np.array(dots)
