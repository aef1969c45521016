"""The beam: how a force on the disk strains the gauges, the first bending
mode, and the load the finger's own acceleration puts on the beam.

Frame: the beam hangs along -z from the clamp (the gripper) to the disk; the
disk's x, y axes are the world's (the finger translates only). A horizontal
force `f` on the disk, at the disk's mid-plane, bends the beam; at the
gauges, a lever arm `d = beam_length - gauge_distance` above the disk, the
bending moment is `d |f|` and the surface strain on the faces along `f` is
`+-32 d |f| / (pi D^3 E)` (`sigma = M c / I`, `c = D/2`, `I = pi D^4/64`).
Axial loads (gravity) do not bend the beam and torsion (from the tangential
force's offset at the rim) puts no axial strain on gauges aligned with the
beam, so the bending bridges measure neither.

The torsion bridge (`bridges = 3`): the moment about the beam's axis
`M = (p x f)_z` (`p` the contact point on the disk, `z` up, so `M > 0`
turns the disk counter-clockwise seen from above) twists the beam. On a
circular section of diameter `D_t` (a neck just above the disk) the
surface shear strain is `gamma = 16 M / (pi D_t^3 G)`, and two gauges at
+-45 degrees to the axis read the principal strains `+-gamma / 2`.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .params import SensorParams

#: First root of 1 + cos(x) cosh(x) = 0: the free cantilever's first mode.
LAMBDA_FREE = 1.8751040687119611


def strain_per_newton(p: SensorParams) -> float:
    """Surface bending strain at the gauges per newton of force on the disk."""
    return 32.0 * p.lever_arm / (math.pi * p.beam_diameter**3 * p.beam_youngs_modulus)


def bridge_sensitivity(p: SensorParams) -> float:
    """V at a half bridge's output per newton along its axis, nominal.

    A half bridge with two active gauges on opposite faces (strains `+e`,
    `-e`) in adjacent arms gives `V_ex (GF e) / 2`, exactly linear."""
    return p.excitation_voltage * p.gauge_factor / 2.0 * strain_per_newton(p)


def torsion_strain_per_newton_metre(p: SensorParams) -> float:
    """Principal strain of the +-45 degree gauges per N m of twisting moment:
    `gamma / 2 = 8 M / (pi D_t^3 G) = 16 (1 + nu) M / (pi D_t^3 E)`."""
    return 16.0 * (1.0 + p.beam_poisson_ratio) / (math.pi * p.torsion_gauge_diameter**3 * p.beam_youngs_modulus)


def torsion_bridge_sensitivity(p: SensorParams) -> float:
    """V at the torsion half bridge's output per N m, nominal: the +45 and
    -45 degree gauges (strains `+e`, `-e`) in adjacent arms, `V_ex GF e / 2`.
    A bending strain reads the same on both and cancels."""
    return p.excitation_voltage * p.gauge_factor / 2.0 * torsion_strain_per_newton_metre(p)


def torsional_frequency(p: SensorParams) -> float:
    """rad/s: the first torsional mode, the disk's polar inertia on the
    neck and the beam above it, springs in series:
    `k = G / ((L - l_n) / J_beam + l_n / J_neck)`, `J = pi D^4 / 32`,
    `w = sqrt(k / J_disk)` (the beam's own polar inertia, about 5% of
    the disk's by default, is neglected). Infinite for a massless disk."""
    j_beam = math.pi * p.beam_diameter**4 / 32.0
    j_neck = math.pi * p.torsion_gauge_diameter**4 / 32.0
    k = p.shear_modulus / ((p.beam_length - p.torsion_neck_length) / j_beam + p.torsion_neck_length / j_neck)
    jd = p.disk_polar_inertia
    return math.inf if jd <= 0.0 else math.sqrt(k / jd)


def effective_mass(p: SensorParams) -> float:
    """kg: the mass whose inertia the gauges feel when the finger accelerates.

    Quasi-statically, accelerating the finger by `a` takes a moment at the
    gauges of `a` times the first moment of the mass below them about the
    gauge section: the disk's `m_disk d` and the beam's `rho A d^2 / 2`. The
    gauges read it as a force `-m_eff a` on the disk, with
    `m_eff = m_disk + rho A d / 2`."""
    return p.disk_mass + p.beam_density * p.beam_area * p.lever_arm / 2.0


def frequency_determinant(lam: np.ndarray, mass_ratio: float, inertia_ratio: float) -> np.ndarray:
    """The Euler-Bernoulli cantilever's frequency equation with a tip body.

    Clamped at x = 0; at x = L a point mass `M` with rotary inertia `J`:
    `EI W''' = -M w^2 W`, `EI W'' = J w^2 W'`. With
    `W = A (cosh bx - cos bx) + B (sinh bx - sin bx)`, `lam = b L`,
    `mass_ratio = M / (rho A L)`, `inertia_ratio = J / (rho A L^3)`, the
    modes are the zeros of this 2x2 determinant. For a free tip it is
    `-2 (1 + cos lam cosh lam)`."""
    lam = np.asarray(lam, float)
    c, s, ch, sh = np.cos(lam), np.sin(lam), np.cosh(lam), np.sinh(lam)
    mu, j = mass_ratio, inertia_ratio * lam**3
    r1a = (sh - s) + lam * mu * (ch - c)
    r1b = (ch + c) + lam * mu * (sh - s)
    r2a = (ch + c) - j * (sh + s)
    r2b = (sh + s) - j * (ch - c)
    return r1a * r2b - r1b * r2a


def first_mode_lambda(mass_ratio: float, inertia_ratio: float) -> float:
    """The first root `lam = b L` of `frequency_determinant`: the first sign
    change on a grid (a tip body only lowers it below the free beam's), then
    Brent's method to machine precision."""
    from scipy.optimize import brentq

    grid = np.geomspace(1e-4, 1.01 * LAMBDA_FREE, 600)
    d = frequency_determinant(grid, mass_ratio, inertia_ratio)
    change = np.signbit(d[:-1]) != np.signbit(d[1:])
    if not change.any():
        raise ValueError(
            f"sensor.disk_density: the disk is too heavy for the beam (tip mass {mass_ratio:.3g} beam masses)"
        )
    k = int(np.argmax(change))

    def det(x: float) -> float:
        c, s, ch, sh = math.cos(x), math.sin(x), math.cosh(x), math.sinh(x)
        j = inertia_ratio * x**3
        return ((sh - s) + x * mass_ratio * (ch - c)) * ((sh + s) - j * (ch - c)) - (
            (ch + c) + x * mass_ratio * (sh - s)
        ) * ((ch + c) - j * (sh + s))

    return float(brentq(det, float(grid[k]), float(grid[k + 1]), xtol=1e-15, rtol=4 * np.finfo(float).eps))


@functools.lru_cache(maxsize=64)
def natural_frequency(p: SensorParams) -> float:
    """rad/s: the beam's first bending mode, the disk as a rigid tip body.

    `w = lam^2 sqrt(EI / (rho A L^4))`, `lam` from the frequency equation
    with the disk's mass and rotary inertia at the tip (Euler-Bernoulli: the
    beam's shear deformation and rotary inertia are neglected, fine for a
    slender beam, L/D = 30 by default)."""
    m_beam = p.beam_mass
    lam = first_mode_lambda(p.disk_mass / m_beam, p.disk_rotary_inertia / (m_beam * p.beam_length**2))
    ei = p.beam_youngs_modulus * p.beam_second_moment
    return lam**2 * math.sqrt(ei / (p.beam_density * p.beam_area * p.beam_length**4))


def bending_filter(p: SensorParams):
    """The first bending mode as a discrete filter `(b, a)` at the sensor's
    sampling rate: `y'' + 2 zeta w y' + w^2 y = w^2 x` (the strain-equivalent
    force `y` lags the force `x` on the disk), discretised with a first-order
    hold (exact for an input linear between samples). Its poles are
    `exp(s dt)` of the continuous ones and its DC gain is 1."""
    b, a = _bending_filter(p)
    return b.copy(), a.copy()


@functools.lru_cache(maxsize=64)
def _bending_filter(p: SensorParams):
    w, z = natural_frequency(p), p.beam_damping_ratio
    if w / p.sample_rate < 1e-5:  # the poles crowd z = 1 and the coefficients lose the mode
        raise ValueError(
            f"sensor.sample_rate: {p.sample_rate:g} Hz is over 1e5 times the beam's first bending mode "
            f"({w:.3g} rad/s); the bending filter would lose its precision (lower the rate or set bending_mode false)"
        )
    return _second_order(w, z, p.sample_rate)


@functools.lru_cache(maxsize=64)
def _torsion_filter(p: SensorParams):
    w = torsional_frequency(p)
    if w / p.sample_rate < 1e-5:
        raise ValueError(
            f"sensor.sample_rate: {p.sample_rate:g} Hz is over 1e5 times the beam's first torsional mode "
            f"({w:.3g} rad/s); the torsion filter would lose its precision (lower the rate or set torsion_mode false)"
        )
    return _second_order(w, p.beam_damping_ratio, p.sample_rate)


def _second_order(w: float, z: float, rate: float):
    """`y'' + 2 z w y' + w^2 y = w^2 x` at `rate` (first-order hold), DC gain 1."""
    from scipy import signal

    a_c = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
    b_c = np.array([[0.0], [w * w]])
    c_c = np.array([[1.0, 0.0]])
    d_c = np.array([[0.0]])
    ad, bd, cd, dd, _ = signal.cont2discrete((a_c, b_c, c_c, d_c), 1.0 / rate, method="foh")
    b, a = signal.ss2tf(ad, bd, cd, dd)
    b, a = np.atleast_1d(np.squeeze(b)), np.atleast_1d(np.squeeze(a))
    b = b * (np.sum(a) / np.sum(b))  # DC gain exactly 1
    return b, a


def bend(p: SensorParams, force: np.ndarray, settled: bool = True) -> np.ndarray:
    """The strain-equivalent force at the gauges for a force history on the
    disk (`(n, 2)`, one row per sample). `settled`: the beam had settled
    under the first sample's load before the first sample; otherwise it
    starts unloaded and at rest (and rings at the first bending mode)."""
    if not p.bending_mode or len(force) == 0:
        return np.array(force, float, copy=True)
    from scipy import signal

    b, a = _bending_filter(p)
    # lfilter's (transposed direct form) state for a constant input x with y = x (DC gain 1).
    zi0 = np.array([(b[1] - a[1]) + (b[2] - a[2]), b[2] - a[2]])
    zi = np.outer(zi0, force[0]) if settled else np.zeros((2, force.shape[1]))
    y, _ = signal.lfilter(b, a, force, axis=0, zi=zi)
    return y


def twist(p: SensorParams, moment: np.ndarray, settled: bool = True) -> np.ndarray:
    """The twisting moment the torsion gauges feel for a history of the
    moment about the axis on the disk (`(n,)`, N m): through the first
    torsional mode when `torsion_mode` (and the disk has mass), settled
    under the first sample's moment or starting at rest, as `bend`."""
    m = np.array(moment, float, copy=True).reshape(-1)
    if not p.torsion_mode or len(m) == 0 or not math.isfinite(torsional_frequency(p)):
        return m
    from scipy import signal

    b, a = _torsion_filter(p)
    zi0 = np.array([(b[1] - a[1]) + (b[2] - a[2]), b[2] - a[2]])
    zi = zi0 * m[0] if settled else np.zeros(2)
    y, _ = signal.lfilter(b, a, m, zi=zi)
    return y
