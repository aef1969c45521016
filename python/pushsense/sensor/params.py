"""The sensor's physical parameters (seed paper, Section 6.4 and Figure 15).

One dataclass, SI units, validated on construction: a bad value raises a
`ValueError` whose message names the field (`sensor.beam_diameter: ...`).
Loadable from a dict, a JSON or a TOML file, flat or under a `sensor` key
(the key a scenario file may carry).

The defaults are one plausible build of the paper's finger: what the paper
states (a 3 cm disk, a vertical stainless-steel beam, two pairs of 350 ohm
gauges near its top in two half bridges, over 2000 Hz) is kept, and the rest
(the beam's size, the electronics) is chosen so that the static readings
after calibration land where the paper reports them (mean error within one
degree, standard deviation under half a degree, over 1000 readings).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Union

from ..errors import field_error
from ..scenario import read_mapping

Pair = tuple[float, float]

#: The error sources and the parameter values that switch each one off
#: (`SensorParams.without(...)`, `SensorParams.ideal()`).
ERROR_SOURCES: dict[str, dict[str, Any]] = {
    "noise": {"amplifier_noise_density": 0.0, "thermal_noise": False},
    "quantization": {"quantize": False},
    "misalignment": {"axis_misalignment": (0.0, 0.0)},
    "crosstalk": {"crosstalk": (0.0, 0.0), "torsion_crosstalk": (0.0, 0.0)},
    "gain_error": {"gauge_factor_error": (0.0, 0.0), "torsion_gauge_factor_error": 0.0},
    "offset": {"bridge_offset": (0.0, 0.0), "torsion_offset": 0.0},
    "drift": {
        "temperature_change": 0.0,
        "temperature_rate": 0.0,
        "zero_drift": (0.0, 0.0),
        "span_drift": 0.0,
        "torsion_zero_drift": 0.0,
        "torsion_span_drift": 0.0,
    },
    "bending_mode": {"bending_mode": False, "torsion_mode": False},
    "inertia": {"inertia_bias": False},
    "bench": {"bench_angle_error": 0.0, "bench_load_error": 0.0},
}


@dataclass(frozen=True)
class SensorParams:
    """The fingertip force sensor, in SI units.

    Two-channel values are `(x, y)` pairs, one per half bridge; a scalar in
    a dict or file is taken for both channels.
    """

    # The disk (the finger proper), horizontal, at the beam's lower end.
    disk_diameter: float = 0.030
    """m; the paper's 3 cm."""
    disk_thickness: float = 0.004
    """m."""
    disk_density: float = 1410.0
    """kg/m^3 (acetal); 0 for a massless disk."""

    # The beam: a vertical cantilever, clamped at the top (the gripper).
    beam_length: float = 0.120
    """m, from the clamp to the disk's mid-plane, where the contact force acts."""
    beam_diameter: float = 0.004
    """m, circular cross-section."""
    beam_youngs_modulus: float = 193e9
    """Pa (AISI 304 stainless steel)."""
    beam_density: float = 8000.0
    """kg/m^3."""
    beam_damping_ratio: float = 0.02
    """Damping ratio of the first bending mode."""
    gauge_distance: float = 0.010
    """m, from the clamp down to the gauges' centre; the lever arm from the
    gauges to the disk plane is `beam_length - gauge_distance`."""

    # Strain gauges and the two half bridges.
    gauge_factor: float = 2.1
    """Nominal gauge factor (constantan foil)."""
    gauge_factor_error: Pair = (0.010, -0.008)
    """Relative deviation of each bridge's actual gauge factor from the nominal."""
    gauge_resistance: float = 350.0
    """ohm."""
    excitation_voltage: float = 5.0
    """V across each half bridge."""
    amplifier_gain: float = 1000.0
    """Voltage gain between the bridge and the ADC."""
    amplifier_noise_density: float = 20e-9
    """V/sqrt(Hz), white, referred to the amplifier input, over the ADC's
    Nyquist band (an anti-aliasing filter at half the sampling rate)."""
    thermal_noise: bool = True
    """Add the Johnson noise `sqrt(4 k T R)` of the bridge (`R` = one gauge)."""
    temperature: float = 293.15
    """K, the gauges' temperature (for the Johnson noise)."""
    bridge_offset: Pair = (25e-6, -15e-6)
    """V at the bridge output: the imbalance left after nulling."""

    # The ADC.
    adc_range: float = 10.0
    """V; the input span is -adc_range .. +adc_range."""
    adc_bits: int = 16
    """Resolution; the step is `2 adc_range / 2**adc_bits`."""
    sample_rate: float = 2000.0
    """Hz; the readings come at `t0 + k / sample_rate`."""
    quantize: bool = True
    """False: an ideal ADC (no quantisation, no clipping)."""

    # Alignment and cross-talk.
    axis_misalignment: Pair = (0.015, -0.010)
    """rad: each bridge's bending axis is rotated this much (counter-clockwise)
    from the disk's x (resp. y) axis."""
    crosstalk: Pair = (0.004, 0.004)
    """Fraction of the y bridge's signal that appears in the x channel, and of
    x in y (electrical cross-talk on the card)."""

    # Temperature drift (between calibration and use, and during a run).
    temperature_change: float = 1.0
    """K, the sensor's temperature at the run minus at calibration."""
    temperature_rate: float = 0.0
    """K/s, drift during a run (from its first sample)."""
    zero_drift: Pair = (1.0e-6, -0.7e-6)
    """V/K at each bridge output: apparent-strain mismatch of the gauge pair
    and amplifier offset drift."""
    span_drift: float = 1.0e-4
    """1/K, relative change of sensitivity (gauge factor and modulus)."""

    # Dynamics.
    bending_mode: bool = True
    """Filter the tip force through the beam's first bending mode (a
    second-order low-pass at its natural frequency)."""
    inertia_bias: bool = True
    """The finger's acceleration loads the beam with the inertia of the disk
    and of the beam below the gauges."""
    inertia_compensation: bool = False
    """Add the finger's inertia load back to the force estimate, `m_eff a_F`
    with the finger's known (commanded) acceleration `a_F`, before `u` is
    read from it: without it the load tilts the two-bridge direction by up
    to `m_eff |a_F| / |f|` (0.3 degree at 0.3 m/s^2 and 0.3 N)."""

    # The calibration bench's own errors (`calibrate`).
    bench_angle_error: float = math.radians(0.2)
    """rad, std of the error in each calibration load's angle."""
    bench_load_error: float = 0.002
    """Relative std of the error in each calibration load's magnitude."""

    # Readings.
    force_threshold: float = 0.02
    """N: a reading whose force magnitude is below this is not valid."""

    # The torsion bridge (`bridges = 3`): the moment about the beam's axis.
    bridges: int = 2
    """2: the paper's two bending half bridges (the force, whose direction
    is reported); 3: adds a torsion half bridge, and the contact follows
    from the force and the moment about the axis, whatever the friction."""
    beam_poisson_ratio: float = 0.29
    """AISI 304; the shear modulus is `E / (2 (1 + nu))`."""
    torsion_gauge_diameter: float = 0.0015
    """m, the beam's diameter at a short neck just above the disk, where
    the torsion gauges sit (the twist's strain grows as `1 / D^3`; near the
    disk the bending moment there is small)."""
    torsion_neck_length: float = 0.004
    """m, the neck's length (its torsional stiffness, with the beam's)."""
    torsion_gauge_factor_error: float = 0.005
    """Relative deviation of the torsion bridge's gauge factor."""
    torsion_amplifier_gain: float = 2000.0
    """Voltage gain of the torsion channel (its own amplifier)."""
    torsion_offset: float = 10e-6
    """V at the torsion bridge's output after nulling."""
    torsion_zero_drift: float = 0.5e-6
    """V/K at the torsion bridge's output."""
    torsion_span_drift: float = 1.0e-4
    """1/K, relative change of the torsion channel's sensitivity."""
    torsion_crosstalk: Pair = (0.003, -0.002)
    """Fractions of the x and y bending bridges' signals in the torsion
    channel (the +-45 degree gauges' placement errors, and the card)."""
    torsion_mode: bool = True
    """Filter the moment through the first torsional mode (the disk's
    polar inertia on the neck and the beam)."""

    def __post_init__(self) -> None:
        _validate(self)

    # --- construction -----------------------------------------------------

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SensorParams:
        """From a flat dict of fields, or one with the fields under `sensor`
        (the key a scenario file may carry). Unknown keys are an error."""
        if not isinstance(data, Mapping):
            raise ValueError(f"sensor: must be a mapping of parameters, got {type(data).__name__}")
        if "sensor" in data and isinstance(data["sensor"], Mapping):
            data = data["sensor"]
        names = {f.name: f for f in fields(cls)}
        kwargs: dict[str, Any] = {}
        for key, value in data.items():
            if key not in names:
                raise field_error(f"sensor.{key}", f"unknown parameter (known: {', '.join(names)})")
            kwargs[key] = _coerce(key, value)
        return cls(**kwargs)

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> SensorParams:
        """From a JSON (`.json`) or TOML (`.toml`) file."""
        return cls.from_dict(read_mapping(path, "sensor"))

    @classmethod
    def ideal(cls, **changes: Any) -> SensorParams:
        """The default sensor with every error source off: its readings are
        the contact angle of the force, exactly."""
        return cls().without(*ERROR_SOURCES).replace(**changes)

    def replace(self, **changes: Any) -> SensorParams:
        """A validated copy with fields replaced."""
        names = {f.name for f in fields(self)}
        for key in changes:
            if key not in names:
                raise field_error(f"sensor.{key}", "unknown parameter")
        return dataclasses.replace(self, **{k: _coerce(k, v) for k, v in changes.items()})

    def without(self, *sources: str) -> SensorParams:
        """A copy with the named error sources switched off; the names are
        the keys of `ERROR_SOURCES` (`noise`, `quantization`, `misalignment`,
        `crosstalk`, `gain_error`, `offset`, `drift`, `bending_mode`, `inertia`,
        `bench`)."""
        changes: dict[str, Any] = {}
        for s in sources:
            if s not in ERROR_SOURCES:
                raise ValueError(f"sensor: unknown error source {s!r} (known: {', '.join(ERROR_SOURCES)})")
            changes.update(ERROR_SOURCES[s])
        return self.replace(**changes)

    def to_dict(self) -> dict:
        """Plain JSON-able data (pairs as lists)."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    def save(self, path: str | os.PathLike) -> None:
        """Writes the parameters as JSON."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n", encoding="utf-8")

    # --- derived quantities ------------------------------------------------

    @property
    def lever_arm(self) -> float:
        """m, from the gauges' centre down to the disk plane."""
        return self.beam_length - self.gauge_distance

    @property
    def beam_area(self) -> float:
        return math.pi * self.beam_diameter**2 / 4.0

    @property
    def beam_second_moment(self) -> float:
        """m^4, `I = pi D^4 / 64`."""
        return math.pi * self.beam_diameter**4 / 64.0

    @property
    def beam_mass(self) -> float:
        return self.beam_density * self.beam_area * self.beam_length

    @property
    def disk_mass(self) -> float:
        return self.disk_density * math.pi * self.disk_diameter**2 / 4.0 * self.disk_thickness

    @property
    def disk_rotary_inertia(self) -> float:
        """kg m^2, about a horizontal diameter (it resists the tip's rotation)."""
        r = self.disk_diameter / 2.0
        return self.disk_mass * (r**2 / 4.0 + self.disk_thickness**2 / 12.0)

    @property
    def shear_modulus(self) -> float:
        """Pa, `G = E / (2 (1 + nu))`."""
        return self.beam_youngs_modulus / (2.0 * (1.0 + self.beam_poisson_ratio))

    @property
    def disk_polar_inertia(self) -> float:
        """kg m^2, about the beam's axis (it resists the twist)."""
        return self.disk_mass * (self.disk_diameter / 2.0) ** 2 / 2.0

    @property
    def adc_step(self) -> float:
        """V, one ADC code."""
        return 2.0 * self.adc_range / 2.0**self.adc_bits


ParamsLike = Union[SensorParams, Mapping[str, Any], str, os.PathLike, None]


def load_params(x: ParamsLike) -> SensorParams:
    """`SensorParams` from params, a dict, a JSON/TOML path, or None (the defaults)."""
    if x is None:
        return SensorParams()
    if isinstance(x, SensorParams):
        return x
    if isinstance(x, Mapping):
        return SensorParams.from_dict(x)
    if isinstance(x, (str, os.PathLike)):
        return SensorParams.from_file(x)
    raise ValueError(f"sensor: expected SensorParams, a dict or a path, got {type(x).__name__}")


# --- validation ---------------------------------------------------------------

# Scalar fields and their allowed closed ranges (SI units); a lower bound
# above zero means "positive", and keeps the derived quantities finite.
_RANGES = {
    "disk_diameter": (1e-6, 100.0),
    "disk_thickness": (1e-6, 100.0),
    "disk_density": (0.0, 1e5),
    "beam_length": (1e-6, 100.0),
    "beam_diameter": (1e-6, 100.0),
    "beam_youngs_modulus": (1e3, 1e13),
    "beam_density": (1e-3, 1e5),
    "beam_damping_ratio": (1e-6, 100.0),
    "gauge_distance": (0.0, 100.0),
    "gauge_factor": (1e-3, 1e3),
    "gauge_resistance": (1e-3, 1e9),
    "excitation_voltage": (1e-6, 1e4),
    "amplifier_gain": (1e-6, 1e9),
    "amplifier_noise_density": (0.0, 1.0),
    "temperature": (1e-3, 1e4),
    "adc_range": (1e-9, 1e6),
    "sample_rate": (1e-3, 1e7),
    "temperature_change": (-1e3, 1e3),
    "temperature_rate": (-1e3, 1e3),
    "span_drift": (-1.0, 1.0),
    "bench_angle_error": (0.0, 1.0),
    "bench_load_error": (0.0, 0.5),
    "force_threshold": (0.0, 1e9),
    "beam_poisson_ratio": (0.0, 0.5),
    "torsion_gauge_diameter": (1e-6, 100.0),
    "torsion_neck_length": (1e-6, 100.0),
    "torsion_gauge_factor_error": (-0.49, 0.49),
    "torsion_amplifier_gain": (1e-6, 1e9),
    "torsion_offset": (-1e3, 1e3),
    "torsion_zero_drift": (-1e3, 1e3),
    "torsion_span_drift": (-1.0, 1.0),
}
_PAIRS = {
    # name: (bound on |value|, what the bound means)
    "gauge_factor_error": (0.5, "a relative error below 50%"),
    "bridge_offset": (None, ""),
    "axis_misalignment": (math.pi / 8, "below pi/8 rad (22.5 degrees)"),
    "crosstalk": (0.25, "a fraction below 0.25"),
    "zero_drift": (None, ""),
    "torsion_crosstalk": (0.25, "a fraction below 0.25"),
}
_BOOLS = ("thermal_noise", "quantize", "bending_mode", "inertia_bias", "inertia_compensation", "torsion_mode")
_INTS = ("adc_bits", "bridges")


def _bad(name: str, what: str, value: Any) -> ValueError:
    return field_error(f"sensor.{name}", f"{what}, got {value!r}")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _coerce(name: str, value: Any) -> Any:
    """JSON/TOML shapes to field types: lists to pairs, a scalar to both
    channels of a pair, ints to floats. Types are checked in `_validate`."""
    if name in _PAIRS:
        if _is_number(value):
            return (float(value), float(value))
        if isinstance(value, (list, tuple)):
            if len(value) != 2:
                raise _bad(name, "must be a number or an (x, y) pair", value)
            return tuple(float(v) if _is_number(v) else v for v in value)
        return value
    if name in _BOOLS or name in _INTS:
        return value
    return float(value) if _is_number(value) else value


def _validate(p: SensorParams) -> None:
    for name in _BOOLS:
        v = getattr(p, name)
        if not isinstance(v, bool):
            raise _bad(name, "must be true or false", v)
    for name, (lo, hi) in _RANGES.items():
        v = getattr(p, name)
        if not _is_number(v) or not math.isfinite(v):
            raise _bad(name, "must be a finite number", v)
        if lo > 0 and not v > 0:
            raise _bad(name, "must be positive", v)
        if lo == 0 and v < 0:
            raise _bad(name, "must not be negative", v)
        if not lo <= v <= hi:
            raise _bad(name, f"must be from {lo:g} to {hi:g}", v)
    for name, (bound, meaning) in _PAIRS.items():
        v = getattr(p, name)
        if not (isinstance(v, tuple) and len(v) == 2 and all(_is_number(c) and math.isfinite(c) for c in v)):
            raise _bad(name, "must be an (x, y) pair of finite numbers", v)
        if bound is not None and any(abs(c) >= bound for c in v):
            raise _bad(name, f"must be {meaning}", v)
    b = p.adc_bits
    if not (isinstance(b, int) and not isinstance(b, bool)) or not 1 <= b <= 32:
        raise _bad("adc_bits", "must be an integer from 1 to 32", b)
    nb = p.bridges
    if not (isinstance(nb, int) and not isinstance(nb, bool)) or nb not in (2, 3):
        raise _bad("bridges", "must be 2 (the two bending bridges) or 3 (with the torsion bridge)", nb)
    if p.gauge_distance >= p.beam_length:
        raise _bad("gauge_distance", f"must be less than beam_length ({p.beam_length} m)", p.gauge_distance)
    try:  # V at the ADC per newton: must be a usable number
        k = (
            32.0
            * (p.beam_length - p.gauge_distance)
            / (math.pi * p.beam_diameter**3 * p.beam_youngs_modulus)
            * p.excitation_voltage
            * p.gauge_factor
            / 2.0
            * p.amplifier_gain
        )
    except (ZeroDivisionError, OverflowError):
        k = math.inf
    if not (math.isfinite(k) and k > 0):
        raise _bad(
            "beam_diameter",
            "with beam_youngs_modulus, excitation_voltage, gauge_factor and amplifier_gain "
            f"gives a sensitivity of {k!r} V/N, not a finite positive number",
            p.beam_diameter,
        )
    if p.bridges == 3:  # the torsion bridge's own geometry: only checked when it is there
        if p.torsion_gauge_diameter > p.beam_diameter:
            raise _bad(
                "torsion_gauge_diameter",
                f"must be at most beam_diameter ({p.beam_diameter} m): it is a neck",
                p.torsion_gauge_diameter,
            )
        if p.torsion_neck_length >= p.beam_length - p.gauge_distance:
            raise _bad(
                "torsion_neck_length", "must be shorter than the beam below the bending gauges", p.torsion_neck_length
            )
        if abs(p.torsion_span_drift * p.temperature_change) >= 0.5:
            raise _bad(
                "torsion_span_drift",
                "times temperature_change must stay below 0.5 (a sensitivity change under 50%)",
                p.torsion_span_drift,
            )
        try:  # V at the torsion channel's ADC per N m
            kt = (
                16.0
                * (1.0 + p.beam_poisson_ratio)
                / (math.pi * p.torsion_gauge_diameter**3 * p.beam_youngs_modulus)
                * p.excitation_voltage
                * p.gauge_factor
                / 2.0
                * p.torsion_amplifier_gain
            )
        except (ZeroDivisionError, OverflowError):
            kt = math.inf
        if not (math.isfinite(kt) and kt > 0):
            raise _bad(
                "torsion_gauge_diameter",
                f"with torsion_amplifier_gain gives a sensitivity of {kt!r} V/(N m), not a finite positive number",
                p.torsion_gauge_diameter,
            )
    if not (math.isfinite(p.adc_step) and p.adc_step > 0):
        raise _bad("adc_range", f"gives an ADC step of {p.adc_step!r} V with {p.adc_bits} bits", p.adc_range)
    if abs(p.span_drift * p.temperature_change) >= 0.5:
        raise _bad(
            "span_drift", "times temperature_change must stay below 0.5 (a sensitivity change under 50%)", p.span_drift
        )
