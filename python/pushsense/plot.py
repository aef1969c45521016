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
#: The colour of each contact feature, in the scene and the feature strip.
FEATURE_COLOURS = {"edge": "tab:blue", "vertex": "tab:red", "flush": "tab:purple", "none": "0.6"}
#: Events drawn on the plots (all but `end`; `mode_change` shows as shading).
_MARKED = ("end", "mode_change")
#: At most this many events are labelled in the scene (all are drawn).
_SCENE_LABELS = 12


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


def _features(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Per sample: the feature in contact and its index (the edge for `edge`
    and `flush`, the corner for `vertex`, -1 for `none`). A trajectory
    without the `feature` column is on an edge throughout."""
    n = len(traj)
    feature = np.asarray(getattr(traj, "feature", np.full(n, "edge")), dtype=str)
    vertex = np.asarray(getattr(traj, "vertex", np.full(n, -1)))
    index = np.where(feature == "vertex", vertex, np.asarray(traj.edge))
    return feature, index


def feature_spans(traj: Trajectory) -> list:
    """`(t0, t1, feature, index)` intervals of constant contact feature:
    from the first sample's feature and the events that switch it (their
    `to`), at the events' located times; from the samples (a switch halfway
    between two) when no event says where it went."""
    if len(traj) == 0:
        return []
    feature, index = _features(traj)
    t = np.asarray(traj.t, float)
    switches = [ev for ev in traj.events if isinstance(ev.get("to"), dict) and "feature" in ev["to"]]
    spans = []
    t0, cur = float(t[0]), (str(feature[0]), int(index[0]))
    if switches:
        for ev in switches:
            to = ev["to"]
            key = "vertex" if to["feature"] == "vertex" else "edge"
            nxt = (str(to["feature"]), int(to.get(key) if to.get(key) is not None else -1))
            if nxt != cur:
                spans.append((t0, float(ev["t"]), *cur))
                t0, cur = float(ev["t"]), nxt
    else:
        for i in range(1, len(t)):
            nxt = (str(feature[i]), int(index[i]))
            if nxt != cur:
                tm = 0.5 * (t[i - 1] + t[i])
                spans.append((t0, tm, *cur))
                t0, cur = tm, nxt
    spans.append((t0, float(t[-1]), *cur))
    return [sp for sp in spans if sp[1] > sp[0] or len(spans) == 1]


def second_spans(traj: Trajectory) -> list:
    """`(t0, t1, feature, index)` intervals of a two-point contact's second
    contact (from the samples: a switch halfway between two)."""
    if len(traj) == 0 or not hasattr(traj, "second_feature"):
        return []
    t = np.asarray(traj.t, float)
    feat = np.asarray(traj.second_feature, dtype=str)
    index = np.where(feat == "vertex", np.asarray(traj.second_vertex), np.asarray(traj.second_edge))
    spans, start = [], None
    for i in range(len(t) + 1):
        on = i < len(t) and feat[i] != "none"
        key = (str(feat[i]), int(index[i])) if on else None
        if start is not None and (not on or key != start[1]):
            t1 = float(t[-1]) if i == len(t) else 0.5 * (t[i - 1] + t[i])
            spans.append((start[0], t1, *start[1]))
            start = None
        if on and start is None:
            t0 = float(t[0]) if i == 0 else 0.5 * (t[i - 1] + t[i])
            start = (t0, key)
    return spans


def _event_pose(traj: Trajectory, ev: dict) -> tuple[float, float, float, float, float]:
    """`(x, y, theta, finger_x, finger_y)` at an event: the object's state
    the event carries (interpolated from the samples if it carries none)."""
    t = float(ev["t"])
    x, y, th = (
        float(ev[k]) if isinstance(ev.get(k), (int, float)) else float(np.interp(t, traj.t, getattr(traj, k)))
        for k in ("x", "y", "theta")
    )
    return x, y, th, float(np.interp(t, traj.t, traj.finger_x)), float(np.interp(t, traj.t, traj.finger_y))


def plot_trajectory(traj: Trajectory, scenario: Scenario, path: str | os.PathLike, every: float = 0.1) -> None:
    """Writes the scene and the u, s, omega panels to `path` (PNG, PDF, SVG).

    A strip above the panels shows which feature is in contact over time
    (edge, vertex, flush or none; colours `FEATURE_COLOURS`, the edge or
    corner index written in the band), and every event but `end` is a
    vertical line through the strip and the panels, its kind written in the
    strip. In the scene the centroid path is dotted in the colour of the
    feature in contact, and the object and finger are drawn at each event
    (dash-dotted, the event's kind beside it). NaN in `u` (no contact) and
    `s` (off an edge) leave gaps in the curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    sc = scenario.to_dict()
    outline = np.asarray(scenario._core.object_outline(128), float)
    size = float(np.max(np.linalg.norm(outline, axis=1)))
    fo = _finger_outline(sc["finger"], 1.5 * size)

    def body(x: float, y: float, th: float) -> np.ndarray:
        c, s = math.cos(th), math.sin(th)
        b = outline @ np.array([[c, s], [-s, c]]) + [x, y]
        return np.vstack([b, b[:1]])

    mu_c = float(sc.get("contact_friction", 0.0))
    panels = [
        ("u", "u (rad)" if sc["finger"]["type"] != "line" else "u (m)"),
        ("s", "s (rad)" if sc["object"]["type"] == "ellipse" else "s (m)"),
        ("omega", "omega (rad/s)"),
    ]
    if mu_c > 0:
        panels.append(("force", "contact force (N)"))
    fig = plt.figure(figsize=(11, 7.0 if mu_c == 0 else 8.5))
    gs = fig.add_gridspec(len(panels) + 1, 2, width_ratios=[1.25, 1.0], height_ratios=[0.4] + [1.0] * len(panels))
    ax = fig.add_subplot(gs[:, 0])
    n = len(traj)
    marked = [ev for ev in traj.events if ev.get("kind") not in _MARKED and "t" in ev]
    feature, _ = _features(traj)
    if n:
        step = max(1, int(round(every / max(traj.t[1] - traj.t[0], 1e-12)))) if n > 1 else 1
        idx = list(range(0, n, step))
        if idx[-1] != n - 1:
            idx.append(n - 1)
        cmap = plt.get_cmap("viridis")
        for j, i in enumerate(idx):
            col = cmap(j / max(len(idx) - 1, 1))
            b = body(traj.x[i], traj.y[i], traj.theta[i])
            ax.plot(b[:, 0] * 100, b[:, 1] * 100, color=col, lw=1.0)
            f = fo + [traj.finger_x[i], traj.finger_y[i]]
            ax.plot(f[:, 0] * 100, f[:, 1] * 100, color=col, lw=0.8, ls="--")
        ax.plot(traj.x * 100, traj.y * 100, "k:", lw=0.6)
        for feat, col in FEATURE_COLOURS.items():
            on = feature == feat
            if on.any():
                ax.plot(traj.x[on] * 100, traj.y[on] * 100, ".", color=col, ms=3, label=f"centroid; contact: {feat}")
        for k, ev in enumerate(marked):
            x, y, th, fx, fy = _event_pose(traj, ev)
            b = body(x, y, th)
            ax.plot(b[:, 0] * 100, b[:, 1] * 100, color="k", lw=0.9, ls="-.")
            f = fo + [fx, fy]
            ax.plot(f[:, 0] * 100, f[:, 1] * 100, color="k", lw=0.6, ls="-.")
            if k < _SCENE_LABELS:
                ax.annotate(
                    f"{ev['kind']} {float(ev['t']):.3g} s",
                    (x * 100, y * 100),
                    xytext=(4, 8 * (k % 4) - 12),
                    textcoords="offset points",
                    fontsize=6,
                    color="k",
                )
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    extra = "; at the events dash-dotted" if marked else ""
    ax.set_title(f"{sc['finger']['type']} finger, {sc['object']['type']} object, every {every:g} s{extra}", fontsize=9)
    ax.legend(loc="best", fontsize=7)

    # The feature strip: which feature is in contact, and the events.
    top = fig.add_subplot(gs[0, 1])
    fspans = feature_spans(traj)
    total = (float(traj.t[-1]) - float(traj.t[0])) if n else 0.0
    for t0, t1, feat, i in fspans:
        top.axvspan(t0, t1, color=FEATURE_COLOURS.get(feat, "k"), alpha=0.55, lw=0)
        if total > 0 and (t1 - t0) > 0.06 * total:
            top.text(0.5 * (t0 + t1), 0.5, feat if i < 0 else f"{feat} {i}", ha="center", va="center", fontsize=7)
    # A two-point contact's second contact: a band along the strip's foot.
    for t0, t1, feat, i in second_spans(traj):
        top.axvspan(t0, t1, ymin=0.0, ymax=0.28, color=FEATURE_COLOURS.get(feat, "k"), alpha=0.9, lw=0)
        if total > 0 and (t1 - t0) > 0.06 * total:
            top.text(0.5 * (t0 + t1), 0.14, f"+ {feat} {i}", ha="center", va="center", fontsize=6)
    for ev in marked:
        top.axvline(float(ev["t"]), color="k", lw=0.8)
        top.text(float(ev["t"]), 1.02, ev["kind"], rotation=60, fontsize=6, ha="left", va="bottom")
    top.set_yticks([])
    top.set_ylim(0, 1)
    top.set_ylabel("contact", fontsize=8)
    spans = mode_spans(traj)
    for k, (key, label) in enumerate(panels):
        a = fig.add_subplot(gs[k + 1, 1], sharex=top)
        if key == "force":
            a.plot(traj.t, traj.normal_force, lw=1.2, label="normal")
            a.plot(traj.t, traj.tangential_force, lw=1.2, label="tangential")
            a.plot(traj.t, mu_c * traj.normal_force, "k:", lw=0.8, label="cone edges")
            a.plot(traj.t, -mu_c * traj.normal_force, "k:", lw=0.8)
            a.legend(loc="best", fontsize=7)
        else:
            y = np.asarray(getattr(traj, key), float)
            a.plot(traj.t, y, lw=1.2)  # NaN (no contact, off an edge) leaves a gap
            if not np.isfinite(y).any():
                a.text(0.5, 0.5, f"no finite {key}", transform=a.transAxes, ha="center", fontsize=8)
        a.set_ylabel(label)
        for t0, t1, mode in spans:
            if mode in MODE_COLOURS:
                a.axvspan(t0, t1, color=MODE_COLOURS[mode], alpha=0.25, lw=0, label=None)
        for ev in marked:
            a.axvline(float(ev["t"]), color="k", lw=0.7, ls="--")
        if k == 0 and any(m in MODE_COLOURS for _, _, m in spans):
            seen_modes = sorted({m for _, _, m in spans if m in MODE_COLOURS})
            a.legend(
                handles=[Patch(color=MODE_COLOURS[m], alpha=0.4, label=m) for m in seen_modes],
                loc="best",
                fontsize=7,
            )
        if k == len(panels) - 1:
            a.set_xlabel("t (s)")
        else:
            a.tick_params(labelbottom=False)
        a.grid(alpha=0.3)
    top.tick_params(labelbottom=False)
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
