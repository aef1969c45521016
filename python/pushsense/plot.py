"""Plots of a push: the scene (finger and object outlines every 0.1 s, as in
the seed paper's Figures 9 and 11) and panels of u, s and omega over time."""

from __future__ import annotations

import math
import os

import numpy as np

from .scenario import Scenario
from .trajectory import Trajectory


def _finger_outline(finger: dict, size: float) -> np.ndarray:
    kind = finger["type"]
    t = np.linspace(0.0, 2.0 * math.pi, 97)
    if kind == "disk":
        r = finger["radius"]
        return np.c_[r * np.cos(t), r * np.sin(t)]
    if kind == "ellipse":
        a, b, ang = finger["a"], finger["b"], finger.get("angle", 0.0)
        p = np.c_[a * np.cos(t), b * np.sin(t)]
        c, s = math.cos(ang), math.sin(ang)
        return p @ np.array([[c, s], [-s, c]])
    n = np.asarray(finger["normal"], float)
    n = n / np.linalg.norm(n)
    tan = np.array([-n[1], n[0]])
    return np.array([-size * tan, size * tan])


MODE_COLOURS = {"rolling": "tab:green", "sliding": "tab:orange"}


def mode_spans(traj: Trajectory) -> list:
    """`(t0, t1, mode)` intervals of constant contact mode, from the first
    sample's mode and the `mode_change` events."""
    if len(traj) == 0:
        return []
    spans, t0, mode = [], float(traj.t[0]), str(traj.mode[0])
    for ev in traj.events:
        if ev["kind"] == "mode_change":
            spans.append((t0, float(ev["t"]), mode))
            t0, mode = float(ev["t"]), str(ev["mode"])
    spans.append((t0, float(traj.t[-1]), mode))
    return [sp for sp in spans if sp[1] > sp[0] or len(spans) == 1]


def plot_trajectory(traj: Trajectory, scenario: Scenario, path: str | os.PathLike, every: float = 0.1) -> None:
    """Writes the scene and the u, s, omega panels to `path` (PNG, PDF, SVG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = scenario.to_dict()
    outline = np.asarray(scenario._core.object_outline(128), float)
    size = float(np.max(np.linalg.norm(outline, axis=1)))
    fo = _finger_outline(sc["finger"], 1.5 * size)

    mu_c = float(sc.get("contact_friction", 0.0))
    panels = [
        ("u", "u (rad)" if sc["finger"]["type"] != "line" else "u (m)"),
        ("s", "s (rad)" if sc["object"]["type"] == "ellipse" else "s (m)"),
        ("omega", "omega (rad/s)"),
    ]
    if mu_c > 0:
        panels.append(("force", "contact force (N)"))
    fig = plt.figure(figsize=(11, 6.5 if mu_c == 0 else 8.0))
    gs = fig.add_gridspec(len(panels), 2, width_ratios=[1.25, 1.0])
    ax = fig.add_subplot(gs[:, 0])
    n = len(traj)
    if n:
        step = max(1, int(round(every / max(traj.t[1] - traj.t[0], 1e-12)))) if n > 1 else 1
        idx = list(range(0, n, step))
        if idx[-1] != n - 1:
            idx.append(n - 1)
        cmap = plt.get_cmap("viridis")
        for j, i in enumerate(idx):
            col = cmap(j / max(len(idx) - 1, 1))
            c, s = math.cos(traj.theta[i]), math.sin(traj.theta[i])
            body = outline @ np.array([[c, s], [-s, c]]) + [traj.x[i], traj.y[i]]
            body = np.vstack([body, body[:1]])
            ax.plot(body[:, 0] * 100, body[:, 1] * 100, color=col, lw=1.0)
            f = fo + [traj.finger_x[i], traj.finger_y[i]]
            ax.plot(f[:, 0] * 100, f[:, 1] * 100, color=col, lw=0.8, ls="--")
        ax.plot(traj.x * 100, traj.y * 100, "k:", lw=0.8, label="centroid path")
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_title(f"{sc['finger']['type']} finger, {sc['object']['type']} object, every {every:g} s")
    ax.legend(loc="best", fontsize=8)

    spans = mode_spans(traj)
    for k, (key, label) in enumerate(panels):
        a = fig.add_subplot(gs[k, 1])
        if key == "force":
            a.plot(traj.t, traj.normal_force, lw=1.2, label="normal")
            a.plot(traj.t, traj.tangential_force, lw=1.2, label="tangential")
            a.plot(traj.t, mu_c * traj.normal_force, "k:", lw=0.8, label="cone edges")
            a.plot(traj.t, -mu_c * traj.normal_force, "k:", lw=0.8)
            a.legend(loc="best", fontsize=7)
        else:
            a.plot(traj.t, getattr(traj, key), lw=1.2)
        a.set_ylabel(label)
        for t0, t1, mode in spans:
            if mode in MODE_COLOURS:
                a.axvspan(t0, t1, color=MODE_COLOURS[mode], alpha=0.25, lw=0, label=None)
        for ev in traj.events:
            if ev["kind"] not in ("end", "mode_change"):
                a.axvline(ev["t"], color="r", lw=0.8, ls="--")
                if k == 0:
                    a.annotate(ev["kind"], (ev["t"], a.get_ylim()[1]), fontsize=7, color="r", ha="right", va="top")
        if k == 0 and any(m in MODE_COLOURS for _, _, m in spans):
            from matplotlib.patches import Patch

            seen = sorted({m for _, _, m in spans if m in MODE_COLOURS})
            a.legend(handles=[Patch(color=MODE_COLOURS[m], alpha=0.4, label=m) for m in seen], loc="best", fontsize=7)
        if k == len(panels) - 1:
            a.set_xlabel("t (s)")
        a.grid(alpha=0.3)
    fig.suptitle(traj.message, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_observation(res, path: str | os.PathLike, truth: Trajectory | None = None) -> None:
    """Estimates against the state over time, as the paper's Figures 10 and
    12: u (with the readings), s, omega and v_t; the truth drawn when a
    trajectory of the same push is given."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = [("u", "u (rad)"), ("s", "s (m)"), ("omega", "omega (rad/s)"), ("v_t", "v_T (m/s)")]
    fig, axes = plt.subplots(len(keys), 1, figsize=(8, 8.5), sharex=True)
    for a, (key, label) in zip(axes, keys):
        a.plot(res.t, getattr(res, key), lw=1.4, label="estimate")
        if key == "u":
            a.plot(res.t, res.readings_u, "k.", ms=2, label="readings")
        if truth is not None and len(truth):
            if key == "v_t":
                y = -np.sin(truth.u) * truth.vx + np.cos(truth.u) * truth.vy
            else:
                y = getattr(truth, key)
            a.plot(truth.t, y, "k--", lw=1.0, label="state")
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    f = res.final
    fig.suptitle(
        f"GHO observer ({res.model}), edge {f['edge']}: s = {f['s']:.4g} m, converged = {f['converged']}", fontsize=9
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
