"""Object shapes for the reference: centroid frame, area, inertia, triangulation.

Written independently of pushsense.  Polygon vertices are given CCW in any
body frame; everything here is re-expressed about the centroid (same axes).
"""

from __future__ import annotations

import math

import numpy as np


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


class PolygonShape:
    kind = "polygon"

    def __init__(self, vertices):
        V = np.asarray(vertices, dtype=float)
        if V.ndim != 2 or V.shape[1] != 2 or len(V) < 3:
            raise ValueError("polygon needs >= 3 vertices")
        # shift first by the vertex mean to reduce rounding, then exact centroid
        o = V.mean(axis=0)
        W = V - o
        Wn = np.roll(W, -1, axis=0)
        cr = W[:, 0] * Wn[:, 1] - Wn[:, 0] * W[:, 1]
        A = 0.5 * math.fsum(cr)
        if A <= 0:
            raise ValueError("polygon must be counter-clockwise")
        cx = math.fsum((W[:, 0] + Wn[:, 0]) * cr) / (6 * A)
        cy = math.fsum((W[:, 1] + Wn[:, 1]) * cr) / (6 * A)
        self.input_vertices = V
        self.centroid_in_input = o + np.array([cx, cy])
        P = W - np.array([cx, cy])
        self.vertices = P
        Pn = np.roll(P, -1, axis=0)
        cr = P[:, 0] * Pn[:, 1] - Pn[:, 0] * P[:, 1]
        self.area = 0.5 * math.fsum(cr)
        J = (
            math.fsum(
                cr
                * (
                    P[:, 0] ** 2
                    + P[:, 0] * Pn[:, 0]
                    + Pn[:, 0] ** 2
                    + P[:, 1] ** 2
                    + P[:, 1] * Pn[:, 1]
                    + Pn[:, 1] ** 2
                )
            )
            / 12.0
        )
        self.rho2 = J / self.area  # radius of gyration squared
        self.R = float(np.max(np.hypot(P[:, 0], P[:, 1])))
        self.n = len(P)

    # ---- edges -------------------------------------------------------
    def edge(self, i):
        """(p_i, p_{i+1}, unit tangent, outward unit normal, foot of perpendicular)."""
        p0 = self.vertices[i % self.n]
        p1 = self.vertices[(i + 1) % self.n]
        d = p1 - p0
        L = math.hypot(d[0], d[1])
        t = d / L
        nrm = np.array([t[1], -t[0]])  # outward for CCW polygon
        foot = np.dot(p0, nrm) * nrm
        return p0, p1, t, nrm, foot

    def triangulate(self):
        return ear_clip(self.vertices)


class EllipseShape:
    kind = "ellipse"

    def __init__(self, a, b):
        self.a = float(a)
        self.b = float(b)
        if not (self.a > 0 and self.b > 0):
            raise ValueError("ellipse axes must be positive")
        self.area = math.pi * self.a * self.b
        self.rho2 = (self.a**2 + self.b**2) / 4.0
        self.R = max(self.a, self.b)


def make_shape(obj: dict):
    t = obj.get("type")
    if t == "polygon":
        return PolygonShape(obj["vertices"])
    if t == "ellipse":
        return EllipseShape(obj["a"], obj["b"])
    raise ValueError(f"unknown object type {t!r}")


def ear_clip(P):
    """Triangulate a simple CCW polygon; returns array (n-2, 3, 2) of CCW triangles."""
    P = np.asarray(P, float)
    idx = list(range(len(P)))
    tris = []
    scale = np.max(np.abs(P)) + 1e-300

    def orient(a, b, c):
        return (P[b, 0] - P[a, 0]) * (P[c, 1] - P[a, 1]) - (P[b, 1] - P[a, 1]) * (P[c, 0] - P[a, 0])

    guard = 0
    while len(idx) > 3:
        guard += 1
        if guard > 10 * len(P) ** 2:
            raise RuntimeError("ear clipping failed (polygon not simple?)")
        m = len(idx)
        best = None
        for k in range(m):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % m]
            o = orient(a, b, c)
            if o <= 1e-14 * scale**2:
                continue
            ok = True
            for j in idx:
                if j in (a, b, c):
                    continue
                # point in closed triangle?
                if orient(a, b, j) >= 0 and orient(b, c, j) >= 0 and orient(c, a, j) >= 0:
                    ok = False
                    break
            if ok:
                # prefer fat ears (better conditioned triangles)
                la = np.hypot(*(P[a] - P[b])) ** 2 + np.hypot(*(P[c] - P[b])) ** 2 + np.hypot(*(P[a] - P[c])) ** 2
                q = o / la
                if best is None or q > best[0]:
                    best = (q, k)
        if best is None:
            # only degenerate (collinear) ears left: drop a collinear vertex
            for k in range(m):
                a, b, c = idx[k - 1], idx[k], idx[(k + 1) % m]
                if abs(orient(a, b, c)) <= 1e-14 * scale**2:
                    idx.pop(k)
                    break
            else:
                raise RuntimeError("ear clipping failed")
            continue
        k = best[1]
        a, b, c = idx[k - 1], idx[k], idx[(k + 1) % m]
        tris.append([P[a], P[b], P[c]])
        idx.pop(k)
    a, b, c = idx
    if orient(a, b, c) > 0:
        tris.append([P[a], P[b], P[c]])
    return np.array(tris)
