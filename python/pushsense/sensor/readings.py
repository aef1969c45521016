"""What the fingertip sensor reports during a push: `sense`, its result, and
the static readings the paper's accuracy figures are about."""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Union

import numpy as np

from ..errors import field_error
from ..result import Result
from ..scenario import Scenario, load_scenario
from ..simulate import simulate
from ..trajectory import Trajectory
from . import beam, model
from .calibration import Calibration, CalibrationLike, load_calibration
from .contact_friction import friction_bias
from .params import ParamsLike, SensorParams, load_params, read_mapping

SourceLike = Union[Trajectory, Scenario, Mapping[str, Any], str, os.PathLike]
SeedLike = Union[int, np.random.SeedSequence, np.random.Generator, None]

#: The arrays of a result that `pushsense sense` writes (the contract's).
ARRAYS = ("t", "u", "valid", "u_true")
_MAX_FORCE = 1e9  # N; beyond this a trajectory is not a push
_MAX_SAMPLES = 1e7  # as the simulator's guard


class SenseResult(Result):
    """The sensor's readings over a push, one entry per sample.

    `t` (s), `u` (rad, in (-pi, pi]: the contact's polar angle as the sensor
    reports it; an invalid sample holds the last valid reading, or before
    the first, the angle of whatever force was measured), `valid` (bool: the
    measured force was above `params.force_threshold` and no channel
    saturated), `u_true` (rad: the true contact angle at `t`).

    `measurement` says what `u` is: `"force_direction"` with two bridges
    (the measured force's direction, off the contact by the friction angle),
    `"contact"` with three (the contact located from force and moment).
    `noise` is the stated standard deviation of `u` (rad), `force_noise`
    of each force component (N); `readings()` and `forces()` are the
    streams the observers take.

    Diagnostics: `force` (`(n, 2)`, N, the calibrated estimate of the force
    on the finger), `force_true` (the contact force on the finger),
    `voltage` (the ADC's two voltages; three with the torsion bridge),
    `friction_bias` (`atan2(T, N)`: the part of the two-bridge `u - u_true`
    that contact friction explains); with three bridges also `moment` and
    `moment_true` (N m, about the beam's axis) and `u_force` (the force's
    direction, what two bridges would report); `params`,
    `calibration`, `trajectory` (when the push was simulated or given),
    `status` and `message` (the push's: 0 reached the end, 1 stopped by an
    event, -1 failed; `success` is `status >= 0`).
    """

    def __init__(
        self,
        arrays: Mapping[str, np.ndarray],
        params: SensorParams,
        calibration: Calibration,
        trajectory: Trajectory | None = None,
        status: int = 0,
        message: str = "",
    ):
        self.t = np.asarray(arrays["t"], float)
        self.u = np.asarray(arrays["u"], float)
        self.valid = np.asarray(arrays["valid"], bool)
        self.u_true = np.asarray(arrays["u_true"], float)
        self.force = np.asarray(arrays["force"], float)
        self.force_true = np.asarray(arrays["force_true"], float)
        self.voltage = np.asarray(arrays["voltage"], float)
        self.friction_bias = np.asarray(arrays["friction_bias"], float)
        three = params.bridges == 3
        self.moment = np.asarray(arrays["moment"], float) if three else None
        self.moment_true = np.asarray(arrays["moment_true"], float) if three else None
        self.u_force = np.asarray(arrays["u_force"], float) if three else None
        self.radius = float(arrays.get("radius", params.disk_diameter / 2.0))
        self.finger = dict(arrays.get("finger", {"type": "disk"}))
        self.params = params
        self.calibration = calibration
        self.trajectory = trajectory
        self.status = int(status)
        self.message = str(message)

    @property
    def error(self) -> np.ndarray:
        """`u - u_true` (rad), wrapped to (-pi, pi]."""
        return model.wrap(self.u - self.u_true)

    @property
    def measurement(self) -> str:
        """What `u` is: `"contact"` (three bridges) or `"force_direction"` (two)."""
        return "contact" if self.params.bridges == 3 else "force_direction"

    def estimate_covariance(self) -> np.ndarray:
        """The covariance of the calibrated estimate (`(f_x, f_y)`, or
        `(f_x, f_y, M)` with three bridges) from the ADC's noise: each
        channel's white noise `noise_rms * gain` and, with quantisation, its
        step `q^2 / 12`, independent, mapped through the calibration
        `A C A^T`."""
        p = self.params
        var = (model.noise_rms(p) * model.channel_gains(p)) ** 2
        if p.quantize:
            var = var + p.adc_step**2 / 12.0
        a = self.calibration.matrix
        return a @ np.diag(var) @ a.T

    @property
    def force_noise(self) -> float:
        """N: the stated standard deviation of each force component
        (the mean of the two axes' variances, from `estimate_covariance`)."""
        c = self.estimate_covariance()
        return float(math.sqrt((c[0, 0] + c[1, 1]) / 2.0))

    def u_noise(self) -> np.ndarray:
        """rad, per sample: the standard deviation of `u` that the noise
        gives at that sample's measured force, `sqrt(g^T C g)` with `g` the
        gradient of `u` in the calibrated estimate (`estimate_covariance`).
        Two bridges: `g = (-f_y, f_x) / |f|^2` (times the ellipse's
        `du/dpsi`); three: that plus `(-m f / |f|, 1 / r) / (|f| cos)`
        through `asin(m)`, `m = M / (r |f|)`, `cos = sqrt(1 - m^2)`."""
        f = self.force
        mag2 = np.maximum(f[:, 0] ** 2 + f[:, 1] ** 2, self.params.force_threshold**2)
        mag = np.sqrt(mag2)
        g = np.c_[-f[:, 1], f[:, 0]] / mag2[:, None]
        if self.params.bridges == 3:
            m = np.clip(self.moment / (self.radius * mag), -0.999, 0.999)  # |m| -> 1: tangent, unbounded
            k = 1.0 / (np.sqrt(1.0 - m * m) * mag)
            g = np.c_[g - (k * m / mag)[:, None] * f, k / self.radius]
        elif self.finger.get("type") == "ellipse":
            a, b, phi = self.finger["a"], self.finger["b"], self.finger["angle"]
            pp = np.arctan2(-f[:, 1], -f[:, 0]) - phi
            g = g * (a * a * b * b / (a**4 * np.cos(pp) ** 2 + b**4 * np.sin(pp) ** 2))[:, None]
        c = self.estimate_covariance()
        return np.sqrt(np.einsum("ni,ij,nj->n", g, c, g))

    @property
    def noise(self) -> float:
        """rad: the stated standard deviation of `u`, the rms of `u_noise()`
        over the valid samples after `t = 0` (the stream's); with none
        valid, `force_noise / force_threshold` (the two-bridge value at the
        threshold). Noise only: biases (drift
        left untared, the finger's inertia, the bench's errors, and with
        two bridges the friction angle) are not in it."""
        keep = self.valid & (self.t > 0)
        s = self.u_noise()
        if np.any(keep):
            return float(np.sqrt(np.mean(s[keep] ** 2)))
        return float(self.force_noise / max(self.params.force_threshold, 1e-300))

    def readings(self) -> dict[str, Any]:
        """The stream the observers take, as plain JSON-able data:
        `{"t", "u", "valid", "noise", "measurement"}` over the samples after
        `t = 0` (the reading at `t = 0` is `contact.u`). `measurement` is
        `"contact"` (three bridges) or `"force_direction"` (two); `noise`
        the stated standard deviation of `u` (rad)."""
        keep = self.t > 0
        return {
            "t": self.t[keep].tolist(),
            "u": self.u[keep].tolist(),
            "valid": self.valid[keep].tolist(),
            "noise": self.noise,
            "measurement": self.measurement,
        }

    def forces(self) -> dict[str, Any]:
        """The calibrated force on the finger as a stream, in the finger's
        frame (the world's axes, the finger translates only):
        `{"t", "fx", "fy", "valid", "noise"}` after `t = 0`, `noise` the
        stated standard deviation of each component (N). The force points
        into the finger at the contact: `atan2(-fy, -fx)` is the two-bridge
        `u` on a disk."""
        keep = self.t > 0
        return {
            "t": self.t[keep].tolist(),
            "fx": self.force[keep, 0].tolist(),
            "fy": self.force[keep, 1].tolist(),
            "valid": self.valid[keep].tolist(),
            "noise": self.force_noise,
        }

    def stats(self) -> dict[str, Any]:
        """Error statistics over the valid samples (rad): `mean` (signed),
        `std` (sample), `mean_abs`, `max_abs`, `rms`, and the counts. The
        error figures are None when no sample is valid."""
        e = self.error[self.valid]
        out: dict[str, Any] = {"n": int(len(self.t)), "n_valid": int(e.size)}
        if e.size == 0:
            out.update(mean=None, std=None, mean_abs=None, max_abs=None, rms=None)
            return out
        out.update(
            mean=float(np.mean(e)),
            std=float(np.std(e, ddof=1)) if e.size > 1 else 0.0,
            mean_abs=float(np.mean(np.abs(e))),
            max_abs=float(np.max(np.abs(e))),
            rms=float(np.sqrt(np.mean(e**2))),
        )
        return out

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, key: str) -> Any:
        return getattr(self, key)

    def __repr__(self) -> str:
        return f"SenseResult({len(self)} samples at {self.params.sample_rate:g} Hz, {int(self.valid.sum())} valid)"

    def to_dict(self, full: bool = False) -> dict:
        """`{"t", "u", "valid", "u_true"}` as lists; `full` adds the
        diagnostics, the parameters, the calibration and the error stats."""
        d: dict[str, Any] = {k: getattr(self, k).tolist() for k in ARRAYS}
        d.update(measurement=self.measurement, noise=self.noise)
        if full:
            if self.params.bridges == 3:
                d.update(
                    moment=self.moment.tolist(), moment_true=self.moment_true.tolist(), u_force=self.u_force.tolist()
                )
            d.update(
                force=self.force.tolist(),
                force_true=self.force_true.tolist(),
                voltage=self.voltage.tolist(),
                friction_bias=self.friction_bias.tolist(),
                params=self.params.to_dict(),
                calibration=self.calibration.to_dict(),
                stats=self.stats(),
                status=self.status,
                message=self.message,
            )
        return d

    def to_json(self, full: bool = False) -> str:
        return json.dumps(self.to_dict(full), indent=1)

    def save(self, path: str | os.PathLike, full: bool = False) -> None:
        """Writes `.json` (`to_dict(full)`), `.csv` (the four columns) or
        `.npz` (every array), by the suffix."""
        p = Path(path)
        suffix = p.suffix.lower()
        if suffix == ".json":
            p.write_text(self.to_json(full) + "\n", encoding="utf-8")
        elif suffix == ".csv":
            buf = io.StringIO()
            w = csv.writer(buf, lineterminator="\n")
            w.writerow(ARRAYS)
            for t, u, ok, u_true in zip(self.t, self.u, self.valid, self.u_true):
                w.writerow([repr(float(t)), repr(float(u)), "true" if ok else "false", repr(float(u_true))])
            p.write_text(buf.getvalue(), encoding="utf-8")
        elif suffix == ".npz":
            extra = {}
            if self.params.bridges == 3:
                extra = {"moment": self.moment, "moment_true": self.moment_true, "u_force": self.u_force}
            np.savez(
                p,
                measurement=np.array(self.measurement),
                noise=np.array(self.noise),
                **extra,
                t=self.t,
                u=self.u,
                valid=self.valid,
                u_true=self.u_true,
                force=self.force,
                force_true=self.force_true,
                voltage=self.voltage,
                friction_bias=self.friction_bias,
            )
        else:
            raise ValueError(f"output: unknown suffix {suffix!r}; use .json, .csv or .npz")


def sense(
    source: SourceLike,
    params: ParamsLike = None,
    seed: SeedLike = 0,
    calibration: CalibrationLike = None,
    *,
    scenario: Scenario | Mapping[str, Any] | str | os.PathLike | None = None,
    settled: bool = True,
    tare: int = 0,
) -> SenseResult:
    """Simulates what the fingertip sensor reports during a push.

    `source` is a scenario (dict, JSON/TOML path, `Scenario`; it is simulated
    at the sensor's sampling rate) or a trajectory (a `Trajectory`, a dict of
    its arrays `t, u, normal_force, tangential_force` and optionally
    `finger_x, finger_y`, or a `.npz`/JSON file of one; it is interpolated
    to the sensor's sample times `t0 + k / sample_rate`). For a trajectory,
    `scenario` (optional) gives the finger's shape (a disk otherwise) and
    its acceleration (from `finger_motion`; otherwise from second
    differences of the finger's position; zero without it or with fewer
    than 3 samples).

    `params`: `SensorParams`, a dict, a JSON/TOML path, or None (a
    scenario's `sensor` key, else the defaults). `calibration`: a
    `Calibration`, its dict or JSON path, `"nominal"` (the datasheet map),
    or None (calibrate on the simulated bench, seeded from `seed`). `seed`:
    an int, a `SeedSequence` or a numpy `Generator`; the same seed gives
    the same readings. `settled`: the beam has settled under the first
    sample's load (else it starts unloaded and rings). `tare`: that many
    unloaded readings, at the run's temperature just before the push, re-zero
    the calibration (`Calibration.tared`): the zero drift since the bench
    (about 0.35 degree with the default 1 K) goes, a span drift stays; drawn
    from a stream of their own, so the run's noise is the same either way.
    """
    inp = _inputs(source, params, scenario)
    p = inp["params"]
    if isinstance(tare, bool) or not isinstance(tare, (int, np.integer)) or not 0 <= tare <= _MAX_SAMPLES:
        raise ValueError(f"tare: must be a number of readings from 0 to {_MAX_SAMPLES:.0e}, got {tare!r}")
    rng_cal, rng_run, rng_tare = _rngs(seed)
    cal = load_calibration(calibration, p, rng_cal)
    if tare:
        cal = cal.tared(_tare_voltages(p, int(tare), rng_tare))
    arrays = _read(
        p, cal, inp["finger"], inp["t"], inp["u"], inp["normal"], inp["tangential"], inp["acc"], rng_run, settled
    )
    arrays["friction_bias"] = friction_bias(inp["normal"], inp["tangential"])
    return SenseResult(arrays, p, cal, inp.get("trajectory"), inp.get("status", 0), inp.get("message", ""))


def static_readings(
    angle: float,
    force: float = 0.3,
    n: int = 1000,
    params: ParamsLike = None,
    calibration: CalibrationLike = None,
    seed: SeedLike = 0,
) -> SenseResult:
    """`n` readings of a static load: a push of `force` (N) on the disk's rim
    at polar angle `angle` (rad), along the normal, the finger still, the
    beam settled, at the run's temperature (`params.temperature_change`
    from the calibration's)."""
    p = load_params(params)
    if not (isinstance(n, int) and 1 <= n <= _MAX_SAMPLES):
        raise ValueError(f"n: must be a positive integer up to {_MAX_SAMPLES:.0e}, got {n!r}")
    if not (isinstance(angle, (int, float)) and math.isfinite(angle)):
        raise ValueError(f"angle: must be a finite angle (rad), got {angle!r}")
    if not (isinstance(force, (int, float)) and 0 <= force <= _MAX_FORCE):
        raise ValueError(f"force: must be a force from 0 to {_MAX_FORCE:.0e} N, got {force!r}")
    rng_cal, rng_run, _ = _rngs(seed)
    cal = load_calibration(calibration, p, rng_cal)
    t = np.arange(n) / p.sample_rate
    u = np.full(n, float(angle))
    normal = np.full(n, float(force))
    zero = np.zeros(n)
    arrays = _read(p, cal, {"type": "disk"}, t, u, normal, zero, np.zeros((n, 2)), rng_run, True)
    arrays["friction_bias"] = zero
    return SenseResult(arrays, p, cal, message="static load")


def static_accuracy(
    params: ParamsLike = None,
    *,
    angles: Sequence[float] = tuple(math.radians(7.5 + 45.0 * k) for k in range(8)),
    forces: Sequence[float] = (0.3, 1.0),
    n: int = 1000,
    calibration: CalibrationLike = None,
    seed: SeedLike = 0,
) -> dict[str, Any]:
    """The paper's static test: after calibration, `n` readings at each
    angle (rad; by default 8, none on a calibration angle) and load (N).
    Returns the worst `|mean error|` and worst `std` (rad) over them and one
    row per case (`angle`, `force`, `mean`, `std`, `n_valid`)."""
    p = load_params(params)
    rng_cal, rng_run, _ = _rngs(seed)
    cal = load_calibration(calibration, p, rng_cal)
    rows = []
    for f in forces:
        for a in angles:
            r = static_readings(a, f, n, p, cal, rng_run)
            s = r.stats()
            rows.append(
                {"angle": float(a), "force": float(f), "mean": s["mean"], "std": s["std"], "n_valid": s["n_valid"]}
            )
    means = [abs(r["mean"]) if r["mean"] is not None else math.inf for r in rows]
    stds = [r["std"] if r["std"] is not None else math.inf for r in rows]
    return {"max_abs_mean": max(means), "max_std": max(stds), "n": n, "rows": rows, "calibration": cal.report}


# --- internals ------------------------------------------------------------------


def _tare_voltages(p: SensorParams, n: int, rng: np.random.Generator) -> np.ndarray:
    """`n` ADC readings of the unloaded finger at the run's temperature (the
    moment before the push)."""
    volts, _ = model.adc_voltages(p, np.zeros((n, 2)), np.zeros(n), rng, moment=np.zeros(n))
    return volts


def _rngs(seed: SeedLike) -> tuple[np.random.Generator, np.random.Generator, np.random.Generator]:
    """Independent streams: the bench calibration's, the run's and the
    tare's (children 0, 1, 2 of the seed's SeedSequence, so adding the tare's
    left the first two as they were); a Generator is used for all, in turn."""
    if isinstance(seed, np.random.Generator):
        return seed, seed, seed
    if isinstance(seed, bool) or not (seed is None or isinstance(seed, (int, np.integer, np.random.SeedSequence))):
        raise ValueError(f"seed: must be a non-negative integer, a SeedSequence or a Generator, got {seed!r}")
    try:
        ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    except (ValueError, TypeError) as e:
        raise ValueError(f"seed: {e}") from None
    return tuple(np.random.default_rng(c) for c in ss.spawn(3))  # type: ignore[return-value]


def _read(
    p: SensorParams,
    cal: Calibration,
    finger: Mapping,
    t: np.ndarray,
    u: np.ndarray,
    normal: np.ndarray,
    tangential: np.ndarray,
    acc: np.ndarray,
    rng: np.random.Generator,
    settled: bool,
) -> dict[str, np.ndarray]:
    """The measurement chain for one run of samples."""
    n_hat, t_hat = model.contact_frame(u, finger)
    f_contact = -(normal[:, None] * n_hat + tangential[:, None] * t_hat)  # on the finger
    f_tip = model.tip_force(p, f_contact, acc)
    y = beam.bend(p, f_tip, settled)
    three = p.bridges == 3
    if three:
        if finger["type"] != "disk":
            raise field_error(
                "sensor.bridges",
                f"3: the torsion bridge locates the contact on a disk finger, not a {finger['type']} (use 2)",
            )
        radius = finger.get("radius", p.disk_diameter / 2.0)
        m_true = model.rim_moment(u, f_contact, radius)  # the finger translates: no inertia moment
        volts, saturated = model.adc_voltages(p, y, t - t[0], rng, moment=beam.twist(p, m_true, settled))
    else:
        volts, saturated = model.adc_voltages(p, y, t - t[0], rng)
    est = cal.apply(volts)
    f_hat = est[:, :2]
    if p.inertia_compensation and acc is not None:
        # f_tip = f_contact - m_eff a_F (model.tip_force): the known load back.
        f_hat = f_hat + beam.effective_mass(p) * np.asarray(acc, float)
    if not (np.all(np.isfinite(volts)) and np.all(np.isfinite(est))):
        raise ValueError("sensor: these parameters overflow the measurement chain (non-finite voltages or forces)")
    u_force = model.contact_angle(f_hat, finger)
    u_raw = model.contact_from_wrench(f_hat, est[:, 2], radius) if three else u_force
    valid = (np.hypot(f_hat[:, 0], f_hat[:, 1]) >= p.force_threshold) & ~saturated
    # Hold the last valid reading; before the first, the raw angle.
    last = np.maximum.accumulate(np.where(valid, np.arange(len(valid)), -1))
    u_out = np.where(last >= 0, u_raw[np.maximum(last, 0)], u_raw)
    out = {
        "t": t,
        "u": u_out,
        "valid": valid,
        "u_true": model.wrap(u),
        "force": f_hat,
        "force_true": f_contact,
        "voltage": volts,
        "finger": finger,
    }
    if three:
        out.update(moment=est[:, 2], moment_true=m_true, u_force=u_force, radius=radius)
    return out


def _is_trajectory_mapping(d: Mapping[str, Any]) -> bool:
    return "t" in d and "u" in d and "finger" not in d


def _inputs(source: SourceLike, params: ParamsLike, scenario: Any) -> dict[str, Any]:
    if isinstance(source, Trajectory):
        return _from_trajectory(source, params, scenario)
    if isinstance(source, Mapping) and _is_trajectory_mapping(source):
        return _from_trajectory(source, params, scenario)
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        if path.suffix.lower() in (".npz", ".csv"):
            return _from_trajectory(Trajectory.load(path), params, scenario)
        d = read_mapping(path, "scenario")
        if _is_trajectory_mapping(d):
            return _from_trajectory(d, params, scenario)
        source = d
    if scenario is not None:
        raise ValueError("scenario: only for a trajectory source (a scenario source is its own scenario)")
    sc = load_scenario(source)
    sd = sc.to_dict()
    finger = model.check_finger(sd.get("finger"))
    p = load_params(params if params is not None else sd.get("sensor"))
    tr = simulate(sc.replace(sample_rate=p.sample_rate))
    if len(tr) == 0:
        raise ValueError(f"scenario: the push produced no samples ({tr.message})")
    acc = finger_acceleration(sd, tr.t)
    return {
        "params": p,
        "finger": finger,
        "t": tr.t,
        "u": np.unwrap(tr.u),
        "normal": tr.normal_force,
        "tangential": tr.tangential_force,
        "acc": acc,
        "trajectory": tr,
        "status": tr.status,
        "message": tr.message,
    }


def _from_trajectory(tr: Any, params: ParamsLike, scenario: Any) -> dict[str, Any]:
    sd = load_scenario(scenario).to_dict() if scenario is not None else None
    finger = model.check_finger(sd.get("finger") if sd else None)
    p = load_params(params if params is not None or sd is None else sd.get("sensor"))

    def column(key: str, required: bool = True) -> np.ndarray | None:
        try:
            v = tr[key]
        except (KeyError, AttributeError, TypeError):
            if required:
                raise ValueError(f"trajectory.{key}: missing") from None
            return None
        try:
            a = np.asarray(v, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"trajectory.{key}: must be an array of numbers") from None
        if not np.all(np.isfinite(a)):
            raise ValueError(f"trajectory.{key}: must be finite")
        return a

    t = column("t")
    cols = {k: column(k) for k in ("u", "normal_force", "tangential_force")}
    fx, fy = column("finger_x", False), column("finger_y", False)
    if len(t) == 0:
        raise ValueError("trajectory.t: no samples")
    for k, a in list(cols.items()) + [("finger_x", fx), ("finger_y", fy)]:
        if a is not None and len(a) != len(t):
            raise ValueError(f"trajectory.{k}: {len(a)} samples for {len(t)} times")
    if np.any(np.diff(t) <= 0):
        raise ValueError("trajectory.t: must be strictly increasing")
    for k in ("normal_force", "tangential_force"):
        if np.any(np.abs(cols[k]) > _MAX_FORCE):
            raise ValueError(f"trajectory.{k}: beyond {_MAX_FORCE:.0e} N")
    span = (t[-1] - t[0]) * p.sample_rate
    if span > _MAX_SAMPLES:
        raise ValueError(
            f"sensor.sample_rate: {p.sample_rate:g} Hz over {t[-1] - t[0]:g} s asks for more than "
            f"{_MAX_SAMPLES:.0e} samples"
        )
    n = int(math.floor(span * (1.0 + 1e-12))) + 1
    ts = t[0] + np.arange(n) / p.sample_rate
    ts[-1] = min(ts[-1], t[-1])
    u = np.interp(ts, t, np.unwrap(cols["u"]))
    normal = np.interp(ts, t, cols["normal_force"])
    tangential = np.interp(ts, t, cols["tangential_force"])
    if sd is not None:
        acc = finger_acceleration(sd, ts)
    elif fx is not None and fy is not None and len(t) >= 3:
        # Second differences, exact for the piecewise-quadratic motion away from the pieces' ends.
        a = np.c_[[np.gradient(np.gradient(x, t, edge_order=2), t, edge_order=2) for x in (fx, fy)]].T
        acc = np.c_[np.interp(ts, t, a[:, 0]), np.interp(ts, t, a[:, 1])]
    else:
        acc = np.zeros((n, 2))
    if not np.all(np.isfinite(acc)):
        raise ValueError("trajectory.finger_x: its second differences (the finger's acceleration) are not finite")
    out: dict[str, Any] = {
        "params": p,
        "finger": finger,
        "t": ts,
        "u": u,
        "normal": normal,
        "tangential": tangential,
        "acc": acc,
    }
    if isinstance(tr, Trajectory):
        out.update(trajectory=tr, status=tr.status, message=tr.message)
    return out


def finger_acceleration(scenario: Mapping[str, Any], t: np.ndarray) -> np.ndarray:
    """The finger's acceleration `(n, 2)` at times `t` from a scenario's
    `finger_motion` (piecewise constant from t = 0, zero after the last
    piece; at a boundary, the next piece's)."""
    pieces = scenario.get("finger_motion") or []
    if not pieces:
        return np.zeros((len(t), 2))
    ends = np.cumsum([float(m["duration"]) for m in pieces])
    acc = np.array([[float(c) for c in m["acceleration"]] for m in pieces] + [[0.0, 0.0]])
    return acc[np.searchsorted(ends, np.asarray(t, float), side="right")]
