"""Calibration as on the bench: known loads at known angles on the disk's
rim, a least-squares fit of the affine map from the two ADC voltages to the
force, `f = A v + b` (`A` 2x2, `b` 2: it absorbs the axes' misalignment, the
cross-talk, each channel's gain and the offsets), and a report of the
residual error. Saved and loaded as JSON.

With the torsion bridge (`bridges = 3`) the map is 3x3, from the three
voltages to `(f_x, f_y, M)` (`M` the moment about the beam's axis, N m),
fitted on loads at known rim points in known directions, some off the
normal so that the moment is spanned. A two-bridge file (version 1) loads
as before; a three-channel one is version 2."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Union

import numpy as np

from ..errors import field_error
from . import beam, model
from .params import ParamsLike, SensorParams, load_params

#: Bench loads (N) applied at each angle, and the angles (rad): every 15 degrees.
DEFAULT_LOADS = (0.1, 0.25, 0.5, 1.0)
DEFAULT_ANGLES = tuple(k * (2.0 * math.pi / 24) for k in range(24))
#: With three bridges, each load is also applied tilted off the normal by
#: these angles (rad), beyond a 0.4 friction cone (21.8 degrees): the moment
#: `-r F sin(tilt)` is spanned.
DEFAULT_TILTS = (-0.4, 0.0, 0.4)

_KIND = "pushsense.sensor.calibration"


class Calibration:
    """The map from ADC voltages `v` (`(n, 2)`, V) to the force on the finger
    `f = v @ matrix.T + offset` (N), and how well it fitted (`report`).
    Three channels (`channels`, a 3x3 matrix): `(n, 3)` voltages to
    `(f_x, f_y, M)`, `M` the moment about the beam's axis (N m)."""

    def __init__(self, matrix: Any, offset: Any, report: Mapping[str, Any] | None = None):
        a = _array("calibration.matrix", matrix, None)
        if a.shape not in ((2, 2), (3, 3)):
            raise ValueError(f"calibration.matrix: must have shape (2, 2) or (3, 3), got {a.shape}")
        self.matrix = a
        self.offset = _array("calibration.offset", offset, (len(a),))
        if abs(np.linalg.det(self.matrix)) < 1e-300:
            raise ValueError("calibration.matrix: is singular")
        self.report = dict(report or {})

    @property
    def channels(self) -> int:
        """2 (the bending bridges) or 3 (with the torsion bridge)."""
        return len(self.matrix)

    def apply(self, voltages: np.ndarray) -> np.ndarray:
        """Force on the finger (N) for ADC voltages, both `(n, 2)`; with three
        channels `(f_x, f_y, M)` for `(n, 3)` voltages."""
        return np.asarray(voltages, float) @ self.matrix.T + self.offset

    def tared(self, voltages: Any) -> Calibration:
        """The same map re-zeroed on unloaded readings (`(n, 2)` ADC
        voltages, the finger free just before a push): their mean maps to
        zero force. A tare removes whatever offset has drifted since the
        bench (the zero drift of a temperature change) but not a span
        drift."""
        v = _array("tare", voltages, (-1, self.channels))
        if len(v) == 0:
            raise ValueError("tare: needs at least one unloaded reading")
        report = dict(self.report)
        report["tared_on"] = len(v)
        return Calibration(self.matrix, -(self.matrix @ v.mean(axis=0)), report)

    def axes(self) -> dict:
        """What the fit says about the sensor: the inverse map's rows are each
        channel's response, `sensitivity` (V/N at the ADC) along the axis at
        `axis_angle` (rad, counter-clockwise from the disk's x or y axis: the
        misalignment, with cross-talk folded in), and the zero-load voltages."""
        fwd = np.linalg.inv(self.matrix)
        out = {
            "sensitivity": [float(np.hypot(*fwd[0, :2])), float(np.hypot(*fwd[1, :2]))],
            "axis_angle": [float(math.atan2(fwd[0, 1], fwd[0, 0])), float(math.atan2(-fwd[1, 0], fwd[1, 1]))],
            "zero_voltage": (-(fwd @ self.offset)).tolist(),
        }
        if self.channels == 3:  # V per N m, and V per N of force in the torsion channel
            out["torsion_sensitivity"] = float(fwd[2, 2])
            out["torsion_force_crosstalk"] = fwd[2, :2].tolist()
        return out

    @classmethod
    def nominal(cls, params: ParamsLike = None) -> Calibration:
        """The datasheet map: nominal gauge factor and gain, axes aligned, no
        offset. Exact for `SensorParams.ideal()`; otherwise what one would
        use without a bench."""
        p = load_params(params)
        k = p.amplifier_gain * beam.bridge_sensitivity(p)
        if p.bridges == 3:
            kt = p.torsion_amplifier_gain * beam.torsion_bridge_sensitivity(p)
            return cls(np.diag([1.0 / k, 1.0 / k, 1.0 / kt]), np.zeros(3), {"method": "nominal"})
        return cls(np.eye(2) / k, np.zeros(2), {"method": "nominal"})

    def to_dict(self) -> dict:
        """Version 1 (two channels, as before the torsion bridge) or 2 (three)."""
        d = {
            "kind": _KIND,
            "version": 1 if self.channels == 2 else 2,
            "matrix": self.matrix.tolist(),
            "offset": self.offset.tolist(),
            "report": self.report,
        }
        if self.channels == 3:
            d["channels"] = 3
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Calibration:
        if not isinstance(d, Mapping):
            raise ValueError(f"calibration: must be a mapping, got {type(d).__name__}")
        if d.get("kind", _KIND) != _KIND:
            raise ValueError(f"calibration.kind: expected {_KIND!r}, got {d.get('kind')!r}")
        version = d.get("version", 1)
        if version not in (1, 2):
            raise ValueError(f"calibration.version: must be 1 (two bridges) or 2 (three), got {version!r}")
        for key in ("matrix", "offset"):
            if key not in d:
                raise ValueError(f"calibration.{key}: missing")
        cal = cls(d["matrix"], d["offset"], d.get("report"))
        channels = d.get("channels", cal.channels)
        if channels != cal.channels or (version == 1 and cal.channels != 2):
            raise ValueError(
                f"calibration.channels: version {version}, {channels} channels, but a {cal.shape_name()} matrix"
            )
        return cal

    def shape_name(self) -> str:
        return f"{self.channels}x{self.channels}"

    def save(self, path: str | os.PathLike) -> None:
        """Writes JSON."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n", encoding="utf-8")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Calibration:
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"calibration: no such file: {p}")
        try:
            d = json.loads(p.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ValueError(f"calibration: {p} is not valid JSON: {e}") from None
        return cls.from_dict(d)

    def __repr__(self) -> str:
        r = self.report
        if "rms_angle_residual" in r:
            return (
                f"Calibration({r.get('n_points')} points, rms force residual {r['rms_force_residual']:.2e} N, "
                f"rms angle residual {math.degrees(r['rms_angle_residual']):.3f} deg)"
            )
        return f"Calibration({r.get('method', 'fitted')})"


CalibrationLike = Union[Calibration, Mapping[str, Any], str, os.PathLike, None]


def load_calibration(x: CalibrationLike, params: SensorParams, seed: Any = 0) -> Calibration:
    """A `Calibration` from one, a dict, a JSON path, `"nominal"`, or None
    (calibrate `params` on the simulated bench with `seed`)."""
    if x is None:
        return calibrate(params, seed=seed)
    if isinstance(x, Calibration):
        cal = x
    elif isinstance(x, str) and x == "nominal":
        return Calibration.nominal(params)
    elif isinstance(x, Mapping):
        cal = Calibration.from_dict(x)
    elif isinstance(x, (str, os.PathLike)):
        cal = Calibration.load(x)
    else:
        raise ValueError(f"calibration: expected a Calibration, a dict, a path or 'nominal', got {type(x).__name__}")
    if cal.channels != params.bridges:
        raise field_error(
            "calibration",
            f"has {cal.channels} channels, but the sensor has {params.bridges} bridges (sensor.bridges)",
        )
    return cal


def fit_calibration(voltages: Any, forces: Any, angles: Any = None, radius: float | None = None) -> Calibration:
    """Least-squares fit of `f = A v + b` to measured pairs.

    `voltages` and `forces` (force on the finger, N) are `(m, 2)`, `m >= 3`
    with the forces not all along one line. `angles` (rad, optional, one per
    row, NaN where no load) are the known contact angles, for the report's
    angle residuals; by default they are taken from the forces' direction.

    Three channels: `(m, 3)` voltages and `(f_x, f_y, M)` rows (`M` the
    moment about the axis, N m), `m >= 4` spanning all three; with `radius`
    (m) the angle residuals are of the contact located from force and
    moment (`model.contact_from_wrench`), else of the force's direction."""
    v = _array("voltages", voltages, None)
    c = v.shape[1] if v.ndim == 2 and v.shape[1] in (2, 3) else 2
    v = _array("voltages", v, (-1, c))
    f = _array("forces", forces, (-1, c))
    if len(v) != len(f):
        raise ValueError(f"forces: {len(f)} rows for {len(v)} rows of voltages")
    design = np.c_[v, np.ones(len(v))]
    if len(v) < c + 1 or np.linalg.matrix_rank(design) < c + 1:
        if c == 2:
            raise ValueError("voltages: need at least 3 readings spanning both axes to fit a 2x2 map and offsets")
        raise ValueError("voltages: need at least 4 readings spanning force and moment to fit a 3x3 map and offsets")
    x, *_ = np.linalg.lstsq(design, f, rcond=None)
    cal = Calibration(x[:c].T, x[c])
    fit = cal.apply(v)
    res = np.hypot(*(fit[:, :2] - f[:, :2]).T)
    loaded = np.hypot(*f[:, :2].T) > 0
    if angles is None:
        ang = np.where(loaded, np.arctan2(-f[:, 1], -f[:, 0]), np.nan)
    else:
        ang = np.asarray(angles, float).reshape(-1)
        if len(ang) != len(v):
            raise ValueError(f"angles: {len(ang)} for {len(v)} readings")
    has = np.isfinite(ang)
    if c == 3 and radius is not None:
        located = model.contact_from_wrench(fit[has, :2], fit[has, 2], radius)
    else:
        located = np.arctan2(-fit[has, 1], -fit[has, 0])
    da = model.wrap(located - ang[has]) if np.any(has) else np.zeros(1)
    cal.report = {
        "method": "least_squares",
        "n_points": int(len(v)),
        "rms_force_residual": float(np.sqrt(np.mean(res**2))),
        "max_force_residual": float(np.max(res)),
        "rms_angle_residual": float(np.sqrt(np.mean(da**2))),
        "max_angle_residual": float(np.max(np.abs(da))),
        "condition": float(np.linalg.cond(design)),
    }
    if c == 3:
        dm = fit[:, 2] - f[:, 2]
        cal.report.update(
            rms_moment_residual=float(np.sqrt(np.mean(dm**2))), max_moment_residual=float(np.max(np.abs(dm)))
        )
    return cal


def calibrate(
    params: ParamsLike = None,
    *,
    angles: Sequence[float] = DEFAULT_ANGLES,
    loads: Sequence[float] = DEFAULT_LOADS,
    tare_points: int = 4,
    samples_per_point: int = 200,
    seed: Any = 0,
    tilts: Sequence[float] = DEFAULT_TILTS,
) -> Calibration:
    """Calibrates the sensor on a simulated bench and fits the map.

    Every load in `loads` (N) is hung at every angle in `angles` (rad: the
    force on the finger is `-F (cos a, sin a)`, a push on the rim at polar
    angle `a` towards the centre), plus `tare_points` readings with no load;
    each point averages `samples_per_point` static samples at the
    calibration temperature (the drift is relative to it). The bench's own
    errors: each angle is off by a normal error of std
    `params.bench_angle_error` (rad) and each load by a relative one of std
    `params.bench_load_error`; the fit uses the nominal values. `seed`: an
    int or a numpy Generator.

    Three bridges: every load at every angle is applied at the rim point
    `r (cos a, sin a)` (`r` half the disk's diameter) in each direction of
    `tilts` off the normal (rad, |tilt| < pi/2): the force on the finger is
    `-F (cos(a + tilt), sin(a + tilt))` and its moment about the axis
    `-r F sin(tilt)`. The bench's angle error applies to the direction and,
    drawn apart, to the point; the fit is 3x3."""
    p = load_params(params)
    ang = np.asarray(angles, float).reshape(-1)
    mag = np.asarray(loads, float).reshape(-1)
    if ang.size == 0 or not np.all(np.isfinite(ang)):
        raise ValueError("angles: must be a non-empty list of finite angles (rad)")
    if mag.size == 0 or not np.all(np.isfinite(mag)) or np.any(mag <= 0):
        raise ValueError("loads: must be a non-empty list of positive forces (N)")
    if not isinstance(tare_points, int) or tare_points < 0:
        raise ValueError(f"tare_points: must be a non-negative integer, got {tare_points!r}")
    if not isinstance(samples_per_point, int) or samples_per_point < 1:
        raise ValueError(f"samples_per_point: must be a positive integer, got {samples_per_point!r}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    if p.bridges == 3:
        return _calibrate3(p, ang, mag, np.asarray(tilts, float).reshape(-1), tare_points, samples_per_point, rng)

    a_nom, f_nom = np.meshgrid(ang, mag, indexing="ij")
    a_nom, f_nom = np.r_[a_nom.ravel(), np.full(tare_points, np.nan)], np.r_[f_nom.ravel(), np.zeros(tare_points)]
    m = len(a_nom)
    a_act = np.where(np.isnan(a_nom), 0.0, a_nom) + p.bench_angle_error * rng.standard_normal(m)
    f_act = f_nom * (1.0 + p.bench_load_error * rng.standard_normal(m))
    true_force = -f_act[:, None] * np.c_[np.cos(a_act), np.sin(a_act)]
    # Static points: the bending mode has settled and the finger is still.
    k = samples_per_point
    y = np.repeat(true_force, k, axis=0)
    elapsed = np.zeros(m * k)
    volts, _ = model.adc_voltages(p, y, elapsed, rng, temperature_change=0.0)
    v_mean = volts.reshape(m, k, 2).mean(axis=1)
    known = -f_nom[:, None] * np.c_[np.cos(np.nan_to_num(a_nom)), np.sin(np.nan_to_num(a_nom))]
    try:
        cal = fit_calibration(v_mean, known, angles=a_nom)
    except ValueError:
        raise ValueError(
            f"sensor.adc_bits: the bench's readings do not span both axes (one ADC step, {p.adc_step:.3g} V, "
            f"against {p.amplifier_gain * beam.bridge_sensitivity(p) * mag.max():.3g} V for the largest load)"
        ) from None
    # What the calibration buys: the datasheet map's angle error on the same points.
    nom = Calibration.nominal(p).apply(v_mean)
    has = ~np.isnan(a_nom)
    dn = model.wrap(np.arctan2(-nom[has, 1], -nom[has, 0]) - a_nom[has])
    cal.report.update(
        method="bench",
        samples_per_point=k,
        loads=mag.tolist(),
        n_angles=int(ang.size),
        tare_points=tare_points,
        nominal_rms_angle_error=float(np.sqrt(np.mean(dn**2))),
        nominal_max_angle_error=float(np.max(np.abs(dn))),
    )
    return cal


def _calibrate3(
    p: SensorParams,
    ang: np.ndarray,
    mag: np.ndarray,
    tilt: np.ndarray,
    tare_points: int,
    k: int,
    rng: np.random.Generator,
) -> Calibration:
    """The three-bridge bench (see `calibrate`)."""
    if tilt.size == 0 or not np.all(np.isfinite(tilt)) or np.any(np.abs(tilt) >= math.pi / 2):
        raise ValueError("tilts: must be a non-empty list of angles (rad) off the normal, each below pi/2")
    if np.ptp(tilt) == 0.0:
        raise ValueError("tilts: need two different tilts at least, to span the moment")
    r = p.disk_diameter / 2.0
    a_nom, f_nom, d_nom = (g.ravel() for g in np.meshgrid(ang, mag, tilt, indexing="ij"))
    a_nom = np.r_[a_nom, np.full(tare_points, np.nan)]
    f_nom = np.r_[f_nom, np.zeros(tare_points)]
    d_nom = np.r_[d_nom, np.zeros(tare_points)]
    m = len(a_nom)
    a0 = np.nan_to_num(a_nom)
    point = a0 + p.bench_angle_error * rng.standard_normal(m)  # where the load sits
    direction = a0 + d_nom + p.bench_angle_error * rng.standard_normal(m)  # the way it pulls
    f_act = f_nom * (1.0 + p.bench_load_error * rng.standard_normal(m))
    true_force = -f_act[:, None] * np.c_[np.cos(direction), np.sin(direction)]
    true_moment = model.rim_moment(point, true_force, r)
    y = np.repeat(true_force, k, axis=0)
    volts, _ = model.adc_voltages(p, y, np.zeros(m * k), rng, temperature_change=0.0, moment=np.repeat(true_moment, k))
    v_mean = volts.reshape(m, k, 3).mean(axis=1)
    known_f = -f_nom[:, None] * np.c_[np.cos(a0 + d_nom), np.sin(a0 + d_nom)]
    known = np.c_[known_f, model.rim_moment(a0, known_f, r)]
    try:
        cal = fit_calibration(v_mean, known, angles=a_nom, radius=r)
    except ValueError:
        raise ValueError(
            f"sensor.adc_bits: the bench's readings do not span force and moment (one ADC step, {p.adc_step:.3g} V)"
        ) from None
    nom = Calibration.nominal(p).apply(v_mean)
    has = ~np.isnan(a_nom)
    dn = model.wrap(model.contact_from_wrench(nom[has, :2], nom[has, 2], r) - a_nom[has])
    cal.report.update(
        method="bench",
        samples_per_point=k,
        loads=mag.tolist(),
        n_angles=int(ang.size),
        tilts=tilt.tolist(),
        radius=r,
        tare_points=tare_points,
        nominal_rms_angle_error=float(np.sqrt(np.mean(dn**2))),
        nominal_max_angle_error=float(np.max(np.abs(dn))),
    )
    return cal


def _array(name: str, x: Any, shape: tuple | None) -> np.ndarray:
    try:
        a = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be numbers, got {type(x).__name__}") from None
    if shape is None:
        pass
    elif shape[0] == -1:
        if a.ndim != 2 or a.shape[1] != shape[1]:
            raise ValueError(f"{name}: must have shape (m, {shape[1]}), got {a.shape}")
    elif a.shape != shape:
        raise ValueError(f"{name}: must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: must be finite")
    return a
