"""The torsion bridge (`bridges = 3`): the contact located from force and
moment, exact with every error source off and to the stated noise with the
defaults, under rolling and sliding with the paper's contact friction; the
two-bridge sensor unchanged bit for bit; the third channel's calibration;
the streams `readings()` and `forces()` and what the core makes of them."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from pushsense.sensor import SensorParams

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = ROOT / "tests" / "data" / "sensor_2bridge_reference.json"
MU_C = 0.213  # the paper's finger (Figure 13)


@pytest.fixture(scope="module")
def sensor(ps):
    import pushsense.sensor as sensor_module

    return sensor_module


def rolling_sliding(mu=MU_C, **changes):
    """examples/rolling_sliding.json with the paper's contact friction and a
    finger motion that rolls (to 0.11 s), slides, rolls (0.47 s) and slides
    again (0.61 s)."""
    sc = json.loads((ROOT / "examples" / "rolling_sliding.json").read_text())
    sc["contact_friction"] = mu
    sc["finger_motion"] = [
        {"duration": 0.3, "acceleration": [0.2, 0.25]},
        {"duration": 0.5, "acceleration": [-0.3, 0.1]},
    ]
    sc.update(changes)
    return sc


@pytest.fixture(scope="module")
def pushes(sensor):
    """The same push read by both sensors, tared, seeds 0-2."""
    sc = rolling_sliding()
    return {b: [sensor.sense(sc, {"bridges": b}, seed=s, tare=200) for s in range(3)] for b in (2, 3)}


# --- two bridges: as before --------------------------------------------------------


def test_two_bridges_read_as_before_bit_for_bit(sensor):
    """Readings recorded before the torsion bridge existed, recomputed."""
    ref = json.loads(REFERENCE.read_text())
    sc = rolling_sliding(duration=0.15)
    sc["finger_motion"] = json.loads((ROOT / "examples" / "rolling_sliding.json").read_text())["finger_motion"]
    for name, kw in {"seed3_tare200": {"seed": 3, "tare": 200}, "seed0": {"seed": 0}}.items():
        for params in (None, {"bridges": 2}):
            r = sensor.sense(sc, params, **kw)
            for key, want in ref[name].items():
                assert np.array_equal(np.asarray(getattr(r, key)), np.asarray(want)), (name, key)
    r = sensor.static_readings(0.7, 0.3, 200, seed=5)
    for key, want in ref["static"].items():
        assert np.array_equal(np.asarray(getattr(r, key)), np.asarray(want)), key
    assert sensor.calibrate(seed=2).to_dict() == ref["calibration"]


# --- the contact from force and moment -----------------------------------------------


def test_contact_from_force_and_moment_is_exact_and_its_degenerate_cases(sensor):
    from pushsense.sensor import model

    rng = np.random.default_rng(7)
    u = rng.uniform(-math.pi, math.pi, 500)
    normal = rng.uniform(0.01, 2.0, 500)
    tangential = normal * rng.uniform(-0.99, 0.99, 500) * 3.0  # well beyond any friction cone
    finger = {"type": "disk"}
    n_hat, t_hat = model.contact_frame(u, finger)
    f = -(normal[:, None] * n_hat + tangential[:, None] * t_hat)
    r = 0.01
    m = model.rim_moment(u, f, r)
    assert np.allclose(m, -r * tangential, atol=1e-15)  # M = -r T
    got = model.contact_from_wrench(f, m, r)
    assert np.max(np.abs(model.wrap(got - u))) < 1e-12
    # The force's direction alone is off by the friction angle atan2(T, N).
    off = model.wrap(model.contact_angle(f, finger) - u)
    assert np.allclose(off, np.arctan2(tangential, normal), atol=1e-12)
    # Through the axis (M = 0): the force's direction.
    assert np.allclose(model.contact_from_wrench(f, 0.0 * m, r), model.contact_angle(f, finger))
    # A line of action missing the rim (|M| > r |f|) is taken as tangent to it.
    f1 = np.array([[0.0, -1.0]])  # a push along -y on the finger
    assert model.contact_from_wrench(f1, np.array([-2 * r]), r)[0] == pytest.approx(0.0, abs=1e-15)
    assert model.contact_from_wrench(f1, np.array([2 * r]), r)[0] == pytest.approx(math.pi, abs=1e-15)
    # No force: no line of action; finite all the same.
    assert np.isfinite(model.contact_from_wrench(np.zeros((1, 2)), np.array([1e-3]), r)).all()


@pytest.mark.parametrize("mu", [0.0, MU_C, 0.4])
def test_ideal_three_bridge_sensor_reads_the_contact_whatever_the_friction(sensor, mu):
    sc = rolling_sliding(mu)
    r3 = sensor.sense(sc, SensorParams.ideal(bridges=3), seed=1)
    r2 = sensor.sense(sc, SensorParams.ideal(), seed=1)
    assert r3.valid.all() and r3.measurement == "contact" and r2.measurement == "force_direction"
    assert np.max(np.abs(r3.error)) < 1e-12
    # The two-bridge reading is the force's direction: off by exactly the friction angle.
    assert np.max(np.abs(r2.error - r2.friction_bias)) < 1e-12
    assert np.max(np.abs(r3.u_force - r2.u)) < 1e-12
    if mu > 0:
        assert np.max(np.abs(r2.error)) > 0.9 * math.atan(mu)


def test_three_bridges_locate_the_contact_to_the_noise_under_rolling_and_sliding(pushes):
    """Defaults, tared: the error has no friction bias and stays within a few
    stated sigmas; the two-bridge sensor on the same push is off by about
    the friction angle."""
    phi = math.atan(MU_C)
    for r3, r2 in zip(pushes[3], pushes[2]):
        mode = np.interp(r3.t, r3.trajectory.t, np.asarray(r3.trajectory.mode) == "sliding") > 0.5
        assert 0.2 < mode.mean() < 0.9  # it rolls and slides
        sigma = r3.readings()["noise"]
        assert math.radians(0.2) < sigma < math.radians(0.6)
        for part in (mode, ~mode):
            e3 = r3.error[r3.valid & part]
            e2 = r2.error[r2.valid & part]
            # No bias beyond a fraction of the noise; the spread within 2 sigma (the
            # noise, plus the bending and torsional modes' different lags at the
            # roll-slide switches and the finger's inertia).
            assert abs(e3.mean()) < 0.5 * sigma
            assert np.sqrt(np.mean(e3**2)) < 2.0 * sigma
            assert np.max(np.abs(e3)) < 10 * sigma
            # Two bridges on the same push: the friction bias, tens of sigmas.
            assert abs(e2.mean()) > 0.5 * phi and abs(e2.mean()) > 20 * sigma
        # Sliding: the force is on the cone's edge, so the two-bridge error is -+phi.
        e2s = r2.error[r2.valid & mode]
        assert np.median(np.abs(e2s)) == pytest.approx(phi, abs=math.radians(1.0))


@pytest.mark.parametrize("bridges", [2, 3])
def test_stated_noise_is_the_measured_noise(sensor, bridges):
    """Noise and quantisation the only error sources: the stated std of u
    matches the measured one (to 10%: 3 runs of 1600 readings, and the
    stated figure is an rms over the run's forces)."""
    p = SensorParams(bridges=bridges).without(
        "misalignment", "crosstalk", "gain_error", "offset", "drift", "bending_mode", "inertia", "bench"
    )
    for seed in range(3):
        r = sensor.sense(rolling_sliding(0.0 if bridges == 2 else MU_C), p, seed=seed)
        e = r.error[r.valid & (r.t > 0)]
        assert np.std(e) == pytest.approx(r.noise, rel=0.1)
        # Per axis, force noise against the calibrated force's error.
        df = (r.force - r.force_true)[r.valid]
        assert np.std(df) == pytest.approx(r.force_noise, rel=0.1)


# --- calibration of the third channel -------------------------------------------------


def test_three_channel_calibration_fits_saves_and_loads(sensor, tmp_path):
    p = SensorParams(bridges=3)
    cal = sensor.calibrate(p, seed=4)
    assert cal.channels == 3 and cal.matrix.shape == (3, 3)
    rep = cal.report
    assert rep["method"] == "bench" and rep["n_points"] == 24 * 4 * 3 + 4
    # The bench's own errors set the residuals: 0.2 degree on the point and on the direction.
    assert rep["rms_angle_residual"] < math.radians(0.4)
    assert rep["rms_moment_residual"] < 1e-4 and rep["rms_force_residual"] < 5e-3
    # The torsion channel's sensitivity, as built (gauge-factor error, gain).
    from pushsense.sensor import beam

    built = beam.torsion_bridge_sensitivity(p) * (1 + p.torsion_gauge_factor_error) * p.torsion_amplifier_gain
    assert cal.axes()["torsion_sensitivity"] == pytest.approx(built, rel=0.01)
    # Round trip, and the file says what it is.
    path = tmp_path / "cal3.json"
    cal.save(path)
    d = json.loads(path.read_text())
    assert d["version"] == 2 and d["channels"] == 3
    back = sensor.Calibration.load(path)
    assert np.array_equal(back.matrix, cal.matrix) and np.array_equal(back.offset, cal.offset)
    assert back.report == cal.report
    a = sensor.sense(rolling_sliding(duration=0.1), p, seed=2, calibration=path)
    b = sensor.sense(rolling_sliding(duration=0.1), p, seed=2, calibration=cal)
    assert np.array_equal(a.u, b.u)
    # A tare re-zeroes all three channels.
    t = cal.tared(np.tile(np.linalg.solve(cal.matrix, -cal.offset) + 1e-3, (5, 1)))
    assert np.allclose(t.apply(np.linalg.solve(cal.matrix, -cal.offset)[None] + 1e-3), 0.0, atol=1e-12)
    # A two-bridge file (version 1, no channels key) loads as before.
    old = json.loads(REFERENCE.read_text())["calibration"]
    assert "channels" not in old and old["version"] == 1
    two = sensor.Calibration.from_dict(old)
    assert two.channels == 2 and two.to_dict() == old


def test_fit_recovers_a_known_three_channel_map(sensor):
    rng = np.random.default_rng(3)
    a = np.array([[2.1, 0.05, 0.0], [-0.03, 1.9, 0.0], [0.004, -0.002, 0.0095]])
    b = np.array([0.01, -0.02, 3e-4])
    v = rng.normal(size=(40, 3))
    f = v @ a.T + b
    cal = sensor.fit_calibration(v, f, radius=0.01)
    assert np.allclose(cal.matrix, a, atol=1e-12) and np.allclose(cal.offset, b, atol=1e-12)
    assert cal.report["rms_moment_residual"] < 1e-12
    with pytest.raises(ValueError, match="voltages"):
        sensor.fit_calibration(v[:3], f[:3])
    with pytest.raises(ValueError, match="forces"):
        sensor.fit_calibration(v, f[:, :2])


def test_calibration_and_sensor_must_agree_on_the_bridges(ps, sensor):
    cal2 = sensor.calibrate(seed=0)
    cal3 = sensor.calibrate(SensorParams(bridges=3), seed=0)
    sc = rolling_sliding(duration=0.05)
    for params, cal in (({"bridges": 3}, cal2), (None, cal3)):
        with pytest.raises(ps.FieldError) as e:
            sensor.sense(sc, params, calibration=cal)
        assert e.value.field == "calibration"
    bad = cal3.to_dict()
    bad["version"] = 1
    with pytest.raises(ValueError, match="calibration.channels"):
        sensor.Calibration.from_dict(bad)
    bad["version"] = 7
    with pytest.raises(ValueError, match="calibration.version"):
        sensor.Calibration.from_dict(bad)
    with pytest.raises(ValueError, match="calibration.matrix"):
        sensor.Calibration(np.eye(4), np.zeros(4))
    nominal = sensor.sense(sc, {"bridges": 3}, calibration="nominal")
    assert nominal.calibration.channels == 3


# --- parameters ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name,value",
    [
        ("bridges", 1),
        ("bridges", 4),
        ("bridges", 2.5),
        ("bridges", True),
        ("bridges", "3"),
        ("beam_poisson_ratio", 0.6),
        ("torsion_gauge_diameter", -1e-3),
        ("torsion_amplifier_gain", 0.0),
        ("torsion_crosstalk", [0.3, 0.0]),
        ("torsion_gauge_factor_error", 0.7),
        ("torsion_mode", "yes"),
        ("torsion_span_drift", float("nan")),
    ],
)
def test_bad_torsion_parameters_name_the_field(ps, name, value):
    with pytest.raises(ps.FieldError) as e:
        SensorParams.from_dict({"bridges": 3, name: value})
    assert e.value.field == f"sensor.{name}"
    assert isinstance(e.value, ValueError)


def test_torsion_geometry_is_checked_with_three_bridges_only(ps):
    thin = {"beam_diameter": 0.001}  # thinner than the default neck: fine without the torsion bridge
    assert SensorParams.from_dict(thin).bridges == 2
    with pytest.raises(ps.FieldError) as e:
        SensorParams.from_dict({**thin, "bridges": 3})
    assert e.value.field == "sensor.torsion_gauge_diameter"
    with pytest.raises(ps.FieldError) as e:
        SensorParams(bridges=3, torsion_neck_length=0.2)
    assert e.value.field == "sensor.torsion_neck_length"


def test_an_ellipse_finger_needs_two_bridges(ps, sensor):
    sc = json.loads((ROOT / "examples" / "ellipse_polygon.json").read_text())
    assert sensor.sense(sc, {"bridges": 2}).measurement == "force_direction"
    with pytest.raises(ps.FieldError) as e:
        sensor.sense(sc, {"bridges": 3})
    assert e.value.field == "sensor.bridges"


def test_the_three_bridge_example_file(sensor, tmp_path):
    from pushsense.cli import main

    p = SensorParams.from_file(ROOT / "examples" / "sensor_3bridge.toml")
    assert p.bridges == 3 and p.torsion_crosstalk == (0.003, -0.002)
    out = tmp_path / "r3.json"
    scenario = ROOT / "examples" / "rolling_sliding.json"
    args = ["sense", str(scenario), "--sensor", str(ROOT / "examples" / "sensor_3bridge.toml"), "-o", str(out), "-q"]
    assert main(args) == 0
    d = json.loads(out.read_text())
    assert {"t", "u", "valid", "u_true", "measurement", "noise"} <= set(d)
    assert d["measurement"] == "contact" and 0 < d["noise"] < 0.05
    assert main(["sense", str(scenario), "-o", str(tmp_path / "r2.json"), "-q"]) == 0
    assert json.loads((tmp_path / "r2.json").read_text())["measurement"] == "force_direction"
    npz = tmp_path / "r3.npz"
    assert main(args[:-3] + ["-o", str(npz), "-q"]) == 0
    with np.load(npz) as z:
        assert str(z["measurement"]) == "contact" and z["voltage"].shape[1] == 3 and "moment" in z


# --- the streams --------------------------------------------------------------------


def test_readings_and_forces_are_the_observers_streams(pushes):
    for b, meas in ((2, "force_direction"), (3, "contact")):
        r = pushes[b][0]
        s = r.readings()
        assert list(s) == ["t", "u", "valid", "noise", "measurement"]
        assert s["measurement"] == meas and isinstance(s["noise"], float) and s["noise"] > 0
        n = int(np.sum(r.t > 0))
        assert len(s["t"]) == len(s["u"]) == len(s["valid"]) == n == len(r) - 1 and min(s["t"]) > 0
        assert all(isinstance(x, bool) for x in s["valid"])
        f = r.forces()
        assert list(f) == ["t", "fx", "fy", "valid", "noise"]
        assert len(f["fx"]) == len(f["fy"]) == n and f["t"] == s["t"] and f["valid"] == s["valid"]
        assert 5e-4 < f["noise"] < 5e-3  # N, per axis
        json.dumps(s, allow_nan=False), json.dumps(f, allow_nan=False)
        # The force points into the finger: its direction is the two-bridge reading.
        u = np.arctan2(-np.asarray(f["fy"]), -np.asarray(f["fx"]))
        ok = np.asarray(f["valid"])
        want = np.asarray(s["u"]) if b == 2 else r.u_force[r.t > 0]
        assert np.allclose(u[ok], want[ok], atol=1e-12)
        d = r.to_dict()
        assert d["measurement"] == meas and d["noise"] == s["noise"]


def test_the_core_takes_the_streams(ps, sensor):
    """locate accepts `measurement` and the force form; it still reads `u`
    as the contact, so the label alone changes nothing."""
    problem = json.loads((ROOT / "examples" / "locate_hexagon.json").read_text())
    push = {**problem, "contact": {**problem["contact"], "edge": 2, "s": 0.003}}
    del push["readings"]
    r2 = sensor.sense(push, seed=1, tare=200)
    r3 = sensor.sense(push, {"bridges": 3}, seed=1, tare=200)
    for r in (r2, r3):
        c = ps.locate({**problem, "readings": r.readings()})
        assert len(c) > 0 and any(k["edge"] == 2 and abs(k["s"] - 0.003) < 5e-4 for k in c)
    s = r2.readings()
    unlabelled = {k: v for k, v in s.items() if k != "measurement"}
    a = ps.locate({**problem, "readings": s})
    b = ps.locate({**problem, "readings": unlabelled})
    assert [(k["edge"], k["s"]) for k in a] == [(k["edge"], k["s"]) for k in b]
    f = ps.locate({**problem, "readings": r2.forces()})
    assert [k["edge"] for k in f] == [k["edge"] for k in a]
    assert all(abs(x["s"] - y["s"]) < 1e-4 for x, y in zip(f, a))
    # The observe problem's parser is the same one.
    gho = {k: v for k, v in problem.items() if k not in ("contact", "readings")}
    short = {k: v[:200] if isinstance(v, list) else v for k, v in r3.readings().items()}
    est = ps.observe({**gho, "readings": short, "contact": {"edge": 2}})
    assert len(est.t) > 0


@pytest.mark.parametrize(
    "readings,field",
    [
        ({"t": [0.1], "u": [1.0], "measurement": "angle"}, "readings.measurement"),
        ({"t": [0.1], "u": [1.0], "measurement": 3}, "readings.measurement"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1], "fy": [0.0, 0.0], "measurement": "contact"}, "readings.measurement"),
        ({"t": [0.1, 0.2], "fx": [-0.1, 0.0], "fy": [0.0, 0.0]}, "readings.fx[1]"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1]}, "readings.fy"),
        ({"t": [0.1, 0.2], "fx": [-0.1], "fy": [0.0, 0.0]}, "readings.fx"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1], "fy": [0.0, 0.0], "u": [1, 1]}, "readings.u"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1], "fy": [0.0, 0.0], "noise": -1}, "readings.noise"),
    ],
)
def test_bad_streams_name_the_field(ps, readings, field):
    problem = json.loads((ROOT / "examples" / "locate_hexagon.json").read_text())
    with pytest.raises(ps.FieldError) as e:
        ps.locate({**problem, "readings": readings})
    assert e.value.field == field


def test_a_stream_with_no_valid_reading_still_states_its_noise(sensor):
    r = sensor.sense(rolling_sliding(duration=0.05), {"force_threshold": 1e6}, seed=0)
    assert not r.valid.any()
    s = r.readings()
    assert s["noise"] == pytest.approx(r.force_noise / 1e6) and not any(s["valid"])
    json.dumps(s, allow_nan=False)
