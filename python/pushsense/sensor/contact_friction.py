"""The contact-friction bias of a force-direction sensor (seed paper,
Sections 5 and 6.4).

The finger's force on the object is `F = N n + T t` (`n` the contact normal
into the object, `t` the tangent towards increasing `u`), with `|T| <= mu_c N`
(the friction cone, half angle `phi = atan(mu_c)`). The sensor sees the
force's direction, so its reading leaves the true contact by

    delta = atan2(T, N),  |delta| <= phi             (reading = u + delta)

on a disk (on an ellipse the same angle applies to the normal's direction,
and the polar angle follows through the ellipse's geometry). Only with
`mu_c` small is the reading the contact, as the paper says. What can be
undone:

- sliding (44): the force is on the cone's edge, `T = sigma mu_c N` with
  `sigma = -sign(slip)` (friction opposes the slip `t . w` of the object's
  contact point relative to the finger): `delta = sigma phi` exactly. Known
  `mu_c` and slip direction correct it exactly; an error in `mu_c` leaves
  `|atan(mu_c) - atan(mu_c')| <= |mu_c - mu_c'|`.
- rolling (33): the force is anywhere inside the cone; `delta` is unknown in
  `[-phi, phi]`. Without more information no correction beats leaving the
  reading alone (worst case `phi`). Knowing the sign of `T` (for example
  from the motion: friction holds the object against the slip it would have
  without it) halves the worst case: subtract `sign(T) phi / 2`, error at
  most `phi / 2`. A model's prediction of `T / N` (the simulator's, along an
  estimated trajectory) corrects it up to the prediction's error,
  `|atan(r) - atan(r')| <= |r - r'|`.

With the paper's measured `mu_c = 0.213` (Figure 13) `phi` is 12.0 degrees:
twelve times the sensor's static error budget, so friction dominates
whenever the contact rolls with the force off the normal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .model import wrap

MODES = ("frictionless", "rolling", "sliding")


def friction_angle(mu_c: float) -> float:
    """`phi = atan(mu_c)`, the friction cone's half angle: the largest
    possible bias (rad)."""
    mu = _mu(mu_c)
    return math.atan(mu)


def friction_bias(normal_force: Any, tangential_force: Any) -> np.ndarray:
    """`atan2(T, N)`: how far (rad) the force direction, and so the reading,
    leaves the true contact angle; positive towards increasing `u`."""
    return np.arctan2(np.asarray(tangential_force, float), np.asarray(normal_force, float))


@dataclass(frozen=True)
class FrictionCorrection:
    """A corrected reading and what is known about its remaining error."""

    u: np.ndarray
    """The corrected contact angle (rad), in (-pi, pi]."""
    max_error: float
    """The worst-case remaining error (rad) given the information used (the
    friction model exact; add the error of `mu_c` or of the predicted ratio)."""
    method: str
    """`none`, `sliding_edge`, `half_angle` or `predicted_ratio`."""


def correct_friction_bias(
    u: Any,
    mu_c: float,
    mode: str,
    *,
    tangential_sign: Any = None,
    tangential_ratio: Any = None,
) -> FrictionCorrection:
    """Corrects force-direction readings `u` (rad) for contact friction.

    `mode` is the contact mode (`frictionless`, `rolling`, `sliding`, as in a
    trajectory's `mode`). `tangential_sign` is the sign of `T` (+1 or -1, a
    scalar or one per reading): for sliding, `-sign(slip)`; for rolling, if
    known, it buys the half-angle correction. `tangential_ratio` is a
    predicted `T / N` (rolling, or any mode), which takes precedence.
    Disk fingers: on an ellipse apply it to the normal's angle."""
    phi = friction_angle(mu_c)
    u = np.asarray(u, float)
    if mode not in MODES:
        raise ValueError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
    if tangential_ratio is not None:
        r = np.asarray(tangential_ratio, float)
        if not np.all(np.isfinite(r)):
            raise ValueError("tangential_ratio: must be finite")
        return FrictionCorrection(wrap(u - np.arctan(r)), 0.0, "predicted_ratio")
    if mode == "frictionless" or phi == 0.0:
        return FrictionCorrection(wrap(u), 0.0 if mode == "frictionless" else phi, "none")
    sign = None if tangential_sign is None else _sign(tangential_sign)
    if mode == "sliding":
        if sign is None:
            raise ValueError("tangential_sign: sliding needs the sign of the tangential force (-sign of the slip)")
        return FrictionCorrection(wrap(u - sign * phi), 0.0, "sliding_edge")
    if sign is None:
        return FrictionCorrection(wrap(u), phi, "none")
    return FrictionCorrection(wrap(u - sign * phi / 2.0), phi / 2.0, "half_angle")


def _mu(mu_c: Any) -> float:
    if isinstance(mu_c, bool) or not isinstance(mu_c, (int, float)) or not math.isfinite(mu_c) or mu_c < 0:
        raise ValueError(f"mu_c: must be a non-negative number, got {mu_c!r}")
    return float(mu_c)


def _sign(x: Any) -> np.ndarray:
    s = np.asarray(x, float)
    if not np.all((s == 1.0) | (s == -1.0)):
        raise ValueError("tangential_sign: must be +1 or -1")
    return s
