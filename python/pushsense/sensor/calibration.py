"""Calibration as on the bench: known loads at known angles on the disk's
rim, a least-squares fit of the affine map from the two ADC voltages to the
force, `f = A v + b` (`A` 2x2, `b` 2: it absorbs the axes' misalignment, the
cross-talk, each channel's gain and the offsets), and a report of the
residual error. Saved and loaded as JSON."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Union

import numpy as np

from . import beam, model
from .params import ParamsLike, SensorParams, load_params

#: Bench loads (N) applied at each angle, and the angles (rad): every 15 degrees.
DEFAULT_LOADS = (0.1, 0.25, 0.5, 1.0)
DEFAULT_ANGLES = tuple(k * (2.0 * math.pi / 24) for k in range(24))

_KIND = "pushsense.sensor.calibration"


class Calibration:
    """The map from ADC voltages `v` (`(n, 2)`, V) to the force on the finger
    `f = v @ matrix.T + offset` (N), and how well it fitted (`report`)."""

    def __init__(self, matrix: Any, offset: Any, report: Mapping[str, Any] | None = None):
        self.matrix = _array("calibration.matrix", matrix, (2, 2))
        self.offset = _array("calibration.offset", offset, (2,))
        if abs(np.linalg.det(self.matrix)) < 1e-300:
            raise ValueError("calibration.matrix: is singular")
        self.report = dict(report or {})

    def apply(self, voltages: np.ndarray) -> np.ndarray:
        """Force on the finger (N) for ADC voltages, both `(n, 2)`."""
        return np.asarray(voltages, float) @ self.matrix.T + self.offset

    def tared(self, voltages: Any) -> Calibration:
        """The same map re-zeroed on unloaded readings (`(n, 2)` ADC
        voltages, the finger free just before a push): their mean maps to
        zero force. A tare removes whatever offset has drifted since the
        bench (the zero drift of a temperature change) but not a span
        drift."""
        v = _array("tare", voltages, (-1, 2))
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
        return {
            "sensitivity": [float(np.hypot(*fwd[0])), float(np.hypot(*fwd[1]))],
            "axis_angle": [float(math.atan2(fwd[0, 1], fwd[0, 0])), float(math.atan2(-fwd[1, 0], fwd[1, 1]))],
            "zero_voltage": (-(fwd @ self.offset)).tolist(),
        }

    @classmethod
    def nominal(cls, params: ParamsLike = None) -> Calibration:
        """The datasheet map: nominal gauge factor and gain, axes aligned, no
        offset. Exact for `SensorParams.ideal()`; otherwise what one would
        use without a bench."""
        p = load_params(params)
        k = p.amplifier_gain * beam.bridge_sensitivity(p)
        return cls(np.eye(2) / k, np.zeros(2), {"method": "nominal"})

    def to_dict(self) -> dict:
        return {
            "kind": _KIND,
            "version": 1,
            "matrix": self.matrix.tolist(),
            "offset": self.offset.tolist(),
            "report": self.report,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Calibration:
        if not isinstance(d, Mapping):
            raise ValueError(f"calibration: must be a mapping, got {type(d).__name__}")
        if d.get("kind", _KIND) != _KIND:
            raise ValueError(f"calibration.kind: expected {_KIND!r}, got {d.get('kind')!r}")
        for key in ("matrix", "offset"):
            if key not in d:
                raise ValueError(f"calibration.{key}: missing")
        return cls(d["matrix"], d["offset"], d.get("report"))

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
        return x
    if isinstance(x, str) and x == "nominal":
        return Calibration.nominal(params)
    if isinstance(x, Mapping):
        return Calibration.from_dict(x)
    if isinstance(x, (str, os.PathLike)):
        return Calibration.load(x)
    raise ValueError(f"calibration: expected a Calibration, a dict, a path or 'nominal', got {type(x).__name__}")


def fit_calibration(voltages: Any, forces: Any, angles: Any = None) -> Calibration:
    """Least-squares fit of `f = A v + b` to measured pairs.

    `voltages` and `forces` (force on the finger, N) are `(m, 2)`, `m >= 3`
    with the forces not all along one line. `angles` (rad, optional, one per
    row, NaN where no load) are the known contact angles, for the report's
    angle residuals; by default they are taken from the forces' direction."""
    v = _array("voltages", voltages, (-1, 2))
    f = _array("forces", forces, (-1, 2))
    if len(v) != len(f):
        raise ValueError(f"forces: {len(f)} rows for {len(v)} rows of voltages")
    design = np.c_[v, np.ones(len(v))]
    if len(v) < 3 or np.linalg.matrix_rank(design) < 3:
        raise ValueError("voltages: need at least 3 readings spanning both axes to fit a 2x2 map and offsets")
    x, *_ = np.linalg.lstsq(design, f, rcond=None)
    cal = Calibration(x[:2].T, x[2])
    fit = cal.apply(v)
    res = np.hypot(*(fit - f).T)
    loaded = np.hypot(*f.T) > 0
    if angles is None:
        ang = np.where(loaded, np.arctan2(-f[:, 1], -f[:, 0]), np.nan)
    else:
        ang = np.asarray(angles, float).reshape(-1)
        if len(ang) != len(v):
            raise ValueError(f"angles: {len(ang)} for {len(v)} readings")
    has = np.isfinite(ang)
    da = model.wrap(np.arctan2(-fit[has, 1], -fit[has, 0]) - ang[has]) if np.any(has) else np.zeros(1)
    cal.report = {
        "method": "least_squares",
        "n_points": int(len(v)),
        "rms_force_residual": float(np.sqrt(np.mean(res**2))),
        "max_force_residual": float(np.max(res)),
        "rms_angle_residual": float(np.sqrt(np.mean(da**2))),
        "max_angle_residual": float(np.max(np.abs(da))),
        "condition": float(np.linalg.cond(design)),
    }
    return cal


def calibrate(
    params: ParamsLike = None,
    *,
    angles: Sequence[float] = DEFAULT_ANGLES,
    loads: Sequence[float] = DEFAULT_LOADS,
    tare_points: int = 4,
    samples_per_point: int = 200,
    seed: Any = 0,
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
    int or a numpy Generator."""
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


def _array(name: str, x: Any, shape: tuple) -> np.ndarray:
    try:
        a = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be numbers, got {type(x).__name__}") from None
    if shape[0] == -1:
        if a.ndim != 2 or a.shape[1] != shape[1]:
            raise ValueError(f"{name}: must have shape (m, {shape[1]}), got {a.shape}")
    elif a.shape != shape:
        raise ValueError(f"{name}: must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: must be finite")
    return a
