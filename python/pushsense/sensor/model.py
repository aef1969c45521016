"""The measurement chain, from the force on the disk to the ADC's two
voltages (three with the torsion bridge), and the contact geometry that
turns a force direction, or a force and a moment, into a contact angle.

    force on disk f (N) ─ minus m_eff a (inertia) ─ first bending mode ─┐
    ┌─ strain at the gauges along each bridge's (misaligned) axis ──────┘
    ├─ half bridges: V_ex GF e / 2, gauge-factor error, offset, drift
    ├─ cross-talk on the card, noise (amplifier, Johnson), gain
    └─ ADC: clip to +-range, quantise

Everything is vectorised over samples (arrays of shape `(n, 2)`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from . import beam
from .params import SensorParams

BOLTZMANN = 1.380649e-23  # J/K


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi], the contract's range for `u`."""
    return math.pi - np.mod(math.pi - np.asarray(a, float), 2.0 * math.pi)


def gauge_axes(p: SensorParams) -> np.ndarray:
    """Rows: the unit vectors along which each bridge measures bending, the
    disk's x and y axes rotated by `axis_misalignment`."""
    dx, dy = p.axis_misalignment
    return np.array([[math.cos(dx), math.sin(dx)], [-math.sin(dy), math.cos(dy)]])


def noise_rms(p: SensorParams) -> float:
    """V rms per sample at the amplifier input: the white noise densities
    (amplifier; Johnson `sqrt(4 k T R)` of the bridge's source resistance, R
    for a half bridge and its completion half) over the band `fs / 2`."""
    density2 = p.amplifier_noise_density**2
    if p.thermal_noise:
        density2 += 4.0 * BOLTZMANN * p.temperature * p.gauge_resistance
    return math.sqrt(density2 * p.sample_rate / 2.0)


def tip_force(p: SensorParams, contact_force: np.ndarray, acceleration: np.ndarray | None) -> np.ndarray:
    """The force that bends the beam: the contact force on the finger and,
    if `inertia_bias`, the inertia `-m_eff a` of what hangs below the gauges
    (`beam.effective_mass`)."""
    f = np.array(contact_force, float, copy=True)
    if p.inertia_bias and acceleration is not None:
        f -= beam.effective_mass(p) * np.asarray(acceleration, float)
    return f


def adc_voltages(
    p: SensorParams,
    bending_force: np.ndarray,
    elapsed: np.ndarray,
    rng: np.random.Generator | None,
    temperature_change: float | None = None,
    moment: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The ADC's voltages `(n, 2)` (`(n, 3)` with `bridges = 3`: x, y, torsion)
    and a per-sample saturation flag, for the strain-equivalent force at the
    gauges (`(n, 2)`, after the bending mode) and, with three bridges, the
    twisting moment at the torsion gauges (`(n,)`, N m, after the torsional
    mode; zero if not given).

    `elapsed` is the time since the run's first sample (for the drift rate);
    `temperature_change` defaults to the parameters' (0 on the bench). The
    bending channels' noise is drawn first, as with two bridges."""
    y = np.asarray(bending_force, float)
    n = len(y)
    dt0 = p.temperature_change if temperature_change is None else temperature_change
    d_temp = dt0 + p.temperature_rate * np.asarray(elapsed, float)  # (n,)
    # Half bridges: strain along each bridge's axis, V_ex GF e / 2.
    s = beam.bridge_sensitivity(p) * (1.0 + np.asarray(p.gauge_factor_error))  # V/N per channel
    along = y @ gauge_axes(p).T  # (n, 2): the force component on each axis
    v = along * s * (1.0 + p.span_drift * d_temp)[:, None]
    v += np.asarray(p.bridge_offset) + np.outer(d_temp, p.zero_drift)
    # The card: cross-talk, noise at its input, gain.
    if p.bridges == 3:
        m = np.zeros(n) if moment is None else np.asarray(moment, float).reshape(-1)
        st = beam.torsion_bridge_sensitivity(p) * (1.0 + p.torsion_gauge_factor_error)  # V/(N m)
        vt = m * st * (1.0 + p.torsion_span_drift * d_temp) + p.torsion_offset + d_temp * p.torsion_zero_drift
        vt = vt + v @ np.asarray(p.torsion_crosstalk)  # the bending bridges' signals leak in
    cx, cy = p.crosstalk
    v = v @ np.array([[1.0, cx], [cy, 1.0]]).T
    sigma = noise_rms(p)
    if sigma > 0.0 and n:
        if rng is None:
            raise ValueError("seed: a random generator is needed when the sensor has noise")
        v = v + sigma * rng.standard_normal((n, 2))
        if p.bridges == 3:
            vt = vt + sigma * rng.standard_normal(n)
    v *= p.amplifier_gain
    if p.bridges == 3:
        v = np.c_[v, vt * p.torsion_amplifier_gain]
    if not p.quantize:
        return v, np.zeros(n, bool)
    # A bipolar ADC, codes -2^(b-1) .. 2^(b-1) - 1, rounding to nearest.
    q = p.adc_step
    lo, hi = -(2.0 ** (p.adc_bits - 1)), 2.0 ** (p.adc_bits - 1) - 1.0
    code = np.rint(v / q)
    saturated = np.any((code < lo) | (code > hi), axis=1)
    return np.clip(code, lo, hi) * q, saturated


# --- contact geometry -----------------------------------------------------------


def channel_gains(p: SensorParams) -> np.ndarray:
    """The amplifier gain of each ADC channel (x, y; torsion with 3 bridges)."""
    g = [p.amplifier_gain, p.amplifier_gain]
    return np.array(g + [p.torsion_amplifier_gain] if p.bridges == 3 else g)


def check_finger(finger: Mapping | None) -> dict:
    """The finger dict (a disk when None, its radius if given); a line
    finger is refused: its contact force is always along its normal,
    whatever the contact."""
    if finger is None:
        return {"type": "disk"}
    kind = finger.get("type")
    if kind == "disk":
        return {"type": "disk", "radius": float(finger["radius"])} if "radius" in finger else {"type": "disk"}
    if kind == "ellipse":
        return {
            "type": "ellipse",
            "a": float(finger["a"]),
            "b": float(finger["b"]),
            "angle": float(finger.get("angle", 0.0)),
        }
    raise ValueError(
        f"finger.type: the force sensor reads a contact angle on a disk or ellipse finger, got {kind!r} "
        "(a line finger's contact force is always along its normal)"
    )


def contact_frame(u: np.ndarray, finger: Mapping) -> tuple[np.ndarray, np.ndarray]:
    """Unit normal `n` (out of the finger, into the object) and tangent `t`
    (the direction of increasing `u`, `n` turned by +90 degrees) at the
    contact with polar angle `u`, each `(n, 2)`."""
    u = np.asarray(u, float)
    if finger["type"] == "ellipse":
        a, b, phi = finger["a"], finger["b"], finger["angle"]
        up = u - phi
        psi = phi + np.arctan2(a * a * np.sin(up), b * b * np.cos(up))  # the normal's angle
    else:
        psi = u
    n = np.c_[np.cos(psi), np.sin(psi)]
    return n, np.c_[-n[:, 1], n[:, 0]]


def contact_angle(force_on_finger: np.ndarray, finger: Mapping) -> np.ndarray:
    """The contact's polar angle, in (-pi, pi], for a force on the finger
    along the contact normal (the object pushes along `-n`). On a disk the
    normal's angle is the polar angle; on an ellipse the point with normal
    angle `psi` is `(a^2 cos psi, b^2 sin psi)` in its axes."""
    f = np.asarray(force_on_finger, float)
    psi = np.arctan2(-f[:, 1], -f[:, 0])
    if finger["type"] == "ellipse":
        a, b, phi = finger["a"], finger["b"], finger["angle"]
        pp = psi - phi
        psi = phi + np.arctan2(b * b * np.sin(pp), a * a * np.cos(pp))
    return wrap(psi)


def rim_moment(u: np.ndarray, force_on_finger: np.ndarray, radius: float) -> np.ndarray:
    """`M = (p x f)_z` (N m) of a force on the disk at the rim point
    `p = r (cos u, sin u)`, about the beam's axis (the disk's centre), `z` up."""
    u = np.asarray(u, float)
    f = np.asarray(force_on_finger, float)
    return radius * (np.cos(u) * f[:, 1] - np.sin(u) * f[:, 0])


def contact_from_wrench(force_on_finger: np.ndarray, moment: np.ndarray, radius: float) -> np.ndarray:
    """The contact's polar angle on a disk of `radius` from the force on it
    and its moment about the axis, in (-pi, pi], whatever the friction.

    The force's line of action `{p : p x f = M}` crosses the rim where
    `sin(beta - u) = M / (r |f|)`, `beta` the force's angle: at
    `u = beta - asin(m)` (the force points out of the disk there) and at
    `u = beta + pi + asin(m)`, `m = M / (r |f|)`, where it points in, as a
    push's does: `u = atan2(-f_y, -f_x) + asin(m)`. With `f = -(N n + T t)`,
    `M = -r T` and `asin(m) = -atan2(T, N)`: the friction angle comes off.
    A force through the axis (`M = 0`) is along the normal. `|m| > 1` (a
    line of action missing the rim: noise on a force almost tangent to it)
    is taken as the tangent point, `|m| = 1`; a zero force has no line of
    action (its angle is then 0)."""
    f = np.asarray(force_on_finger, float)
    mag = np.hypot(f[:, 0], f[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        m = np.where(mag > 0.0, np.asarray(moment, float) / (radius * mag), 0.0)
    return wrap(np.arctan2(-f[:, 1], -f[:, 0]) + np.arcsin(np.clip(m, -1.0, 1.0)))
