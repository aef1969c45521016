"""A plot of the reported contact against the true one."""

from __future__ import annotations

import math
import os

import numpy as np

from .readings import SenseResult


def plot_sensed(result: SenseResult, path: str | os.PathLike, title: str | None = None) -> None:
    """Writes two panels to `path` (PNG, PDF, SVG): the reported `u` (valid
    samples as dots, invalid ones as grey crosses) over the true contact,
    and the error `u - u_true` in degrees with the paper's 1-degree band
    and, if there is contact friction, its bias `atan2(T, N)`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = result
    deg = 180.0 / math.pi
    # Plot on the true contact's continuous branch (the readings are wrapped).
    u_true = np.unwrap(r.u_true)
    u = u_true + r.error
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    a1.plot(r.t, u_true * deg, "k-", lw=1.2, label="true contact $u$")
    v = r.valid
    a1.plot(r.t[v], u[v] * deg, ".", ms=2, color="tab:blue", label="sensor (valid)")
    if np.any(~v):
        a1.plot(r.t[~v], u[~v] * deg, "x", ms=3, color="0.6", label="sensor (invalid: held)")
    a1.set_ylabel("u (deg)")
    a1.legend(loc="best", fontsize=8)
    a1.grid(alpha=0.3)
    err = r.error * deg
    a2.plot(r.t[v], err[v], ".", ms=2, color="tab:blue", label="reading - true")
    if np.any(np.abs(r.friction_bias) > 0):
        a2.plot(r.t, r.friction_bias * deg, "-", color="tab:red", lw=1.0, label="contact-friction bias atan2(T, N)")
    a2.axhspan(-1.0, 1.0, color="tab:green", alpha=0.12, label="+-1 deg (the paper's static mean)")
    a2.set_ylabel("error (deg)")
    a2.set_xlabel("t (s)")
    a2.legend(loc="best", fontsize=8)
    a2.grid(alpha=0.3)
    s = r.stats()
    if title is None:
        title = f"{r.params.sample_rate:g} Hz, {s['n_valid']}/{s['n']} valid"
        if s["mean"] is not None:
            title += f", error mean {s['mean'] * deg:.3f} deg, std {s['std'] * deg:.3f} deg"
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
