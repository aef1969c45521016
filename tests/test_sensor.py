"""The fingertip sensor (seed paper, Section 6.4): the paper's static figures
after calibration, exact readings with every error source off, calibration,
the beam's first mode and the finger's inertia against independent
formulas, the contact-friction bias and its correction, bad parameters,
determinism, no NaN."""

import dataclasses
import json
import math

import numpy as np
import pytest
from conftest import heptagon, scenario
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pushsense.sensor import SensorParams

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def sensor(ps):
    import pushsense.sensor as sensor_module

    return sensor_module


def push(**changes):
    """The base push with a heptagon: a disk finger (r = 1 cm) from rest, 0.8 s."""
    d = {
        "object": {"type": "polygon", "vertices": heptagon(), "mass": 0.1},
        "contact": {"edge": 0, "s": 0.004, "u": math.pi / 2},
    }
    d.update(changes)
    return scenario(**d)


def synthetic(t, u, normal, tangential=None, finger=None):
    """A trajectory as a dict of arrays (what `sense` accepts besides a Trajectory)."""
    n = len(t)
    d = {
        "t": np.asarray(t, float),
        "u": np.broadcast_to(u, n).astype(float),
        "normal_force": np.broadcast_to(normal, n).astype(float),
        "tangential_force": np.zeros(n) if tangential is None else np.broadcast_to(tangential, n).astype(float),
    }
    if finger is not None:
        d["finger_x"], d["finger_y"] = finger
    return d


def wrapped(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


# --- the paper's figures --------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_static_readings_after_calibration_meet_the_papers_figures(sensor, seed):
    # "After calibration, the sensed static contacts (in 1000 readings)
    # constantly have a mean within one degree away from the real contact and
    # a standard deviation of less than 0.5 degree" -- at 8 angles between
    # the calibration angles, at a push's force (0.3 N) and at 1 N.
    acc = sensor.static_accuracy(n=1000, seed=seed)
    assert len(acc["rows"]) == 16
    assert all(r["n_valid"] == 1000 for r in acc["rows"])
    assert acc["max_abs_mean"] < 1.0 * DEG
    assert acc["max_std"] < 0.5 * DEG
    # The error sources are really on: not a trivially perfect sensor.
    assert acc["max_abs_mean"] > 0.05 * DEG and acc["max_std"] > 0.05 * DEG


def test_the_defaults_are_the_papers_sensor(sensor):
    p = sensor.SensorParams()
    assert p.disk_diameter == 0.03 and p.gauge_resistance == 350.0 and p.sample_rate >= 2000.0
    # "Sensitive enough to detect force in microstrains": a 0.3 N push
    # strains the gauges by tens of microstrain, one ADC step is well under one.
    strain = 0.3 * sensor.strain_per_newton(p)
    assert 10e-6 < strain < 100e-6
    step_strain = p.adc_step / p.amplifier_gain / (p.excitation_voltage * p.gauge_factor / 2)
    assert step_strain < 1e-6


# --- every error source off: exact ---------------------------------------------


@pytest.mark.parametrize("calibration", [None, "nominal"])
def test_ideal_sensor_reads_the_simulators_contact_angle(ps, sensor, calibration):
    sc = push()
    r = sensor.sense(sc, sensor.SensorParams.ideal(), calibration=calibration)
    tr = ps.simulate(scenario(**{**sc, "sample_rate": 2000}))
    assert len(r) == len(tr) == 1601
    np.testing.assert_allclose(r.t, np.arange(1601) / 2000, atol=1e-15)
    np.testing.assert_allclose(r.u_true, tr.u, atol=1e-15)
    assert r.valid.all()
    assert np.max(np.abs(wrapped(r.u - tr.u))) < 1e-9


def test_ideal_sensor_on_a_given_trajectory_and_an_ellipse_finger(ps, sensor):
    ideal = sensor.SensorParams.ideal()
    tr = ps.simulate(push())  # 100 Hz: interpolated to 2000 Hz
    r = sensor.sense(tr, ideal)
    assert len(r) == 1601 and np.max(np.abs(r.error)) < 1e-9
    np.testing.assert_allclose(r.u_true[::20], tr.u, atol=1e-12)  # the trajectory's own samples
    # An ellipse finger: the force is along the normal, which is not the polar angle.
    ell = scenario(
        finger={"type": "ellipse", "a": 0.015, "b": 0.008, "angle": 0.3},
        object={"type": "polygon", "vertices": heptagon(), "mass": 0.1},
        contact={"edge": 0, "s": 0.004, "u": 1.2},
    )
    r = sensor.sense(ell, ideal)
    tr = ps.simulate(scenario(**{**ell, "sample_rate": 2000}))
    assert len(r) == len(tr) and np.max(np.abs(wrapped(r.u - tr.u))) < 1e-9
    assert np.max(np.abs(wrapped(np.arctan2(*(-r.force[:, ::-1]).T) - tr.u))) > 0.05  # normal != polar angle


def test_each_error_source_switches_off_alone_and_calibration_removes_the_linear_ones(sensor):
    sc = push(duration=0.3, finger_motion=[{"duration": 0.3, "acceleration": [0.1, 0.3]}])
    everything = list(sensor.ERROR_SOURCES)
    linear = {"misalignment", "crosstalk", "gain_error", "offset"}
    for source in everything:
        alone = sensor.SensorParams().without(*[s for s in everything if s != source])
        nominal = np.max(np.abs(sensor.sense(sc, alone, calibration="nominal").error))
        bench = np.max(np.abs(sensor.sense(sc, alone).error))
        if source == "bench":  # the bench's errors only matter on the bench
            assert nominal < 1e-9 < bench, source
        elif source in linear:  # the fitted 2x2 map and offsets absorb them
            assert bench < 1e-9 < nominal, source
        else:
            assert nominal > 1e-7 and bench > 1e-7, source


# --- calibration -----------------------------------------------------------------


def test_calibration_recovers_a_misalignment_it_was_given(sensor):
    p = sensor.SensorParams(axis_misalignment=(0.05, -0.03), crosstalk=(0.0, 0.0), bridge_offset=(0.0, 0.0))
    cal = sensor.calibrate(p, seed=4)  # noise, quantisation and the bench errors on
    axes = cal.axes()
    np.testing.assert_allclose(axes["axis_angle"], [0.05, -0.03], atol=1.5e-3)
    nominal_k = p.amplifier_gain * sensor.bridge_sensitivity(p)
    np.testing.assert_allclose(axes["sensitivity"], nominal_k * (1 + np.array(p.gauge_factor_error)), rtol=5e-3)
    np.testing.assert_allclose(axes["zero_voltage"], [0.0, 0.0], atol=2 * p.adc_step)
    assert cal.report["rms_angle_residual"] < 0.5 * DEG
    assert cal.report["nominal_max_angle_error"] > 2.5 * DEG  # what the misalignment does uncorrected
    # Noise-free: recovered to round-off.
    exact = sensor.calibrate(p.without("noise", "quantization", "bench"))
    np.testing.assert_allclose(exact.axes()["axis_angle"], [0.05, -0.03], atol=1e-12)
    assert exact.report["rms_force_residual"] < 1e-12
    # Readings: the nominal map is off by about the misalignment, the fitted one is not.
    at = 0.3  # rad
    biased = sensor.static_readings(at, 0.5, 500, p, "nominal", seed=1).stats()["mean"]
    fixed = sensor.static_readings(at, 0.5, 500, p, cal, seed=1).stats()["mean"]
    assert abs(biased) > 1.0 * DEG and abs(fixed) < 0.5 * DEG


def test_calibration_saves_and_loads(sensor, tmp_path):
    cal = sensor.calibrate(seed=2)
    path = tmp_path / "cal.json"
    cal.save(path)
    back = sensor.Calibration.load(path)
    np.testing.assert_array_equal(back.matrix, cal.matrix)
    np.testing.assert_array_equal(back.offset, cal.offset)
    assert back.report == json.loads(json.dumps(cal.report))
    a = sensor.sense(push(duration=0.2), seed=5, calibration=cal)
    b = sensor.sense(push(duration=0.2), seed=5, calibration=str(path))
    np.testing.assert_array_equal(a.u, b.u)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"matrix": [[1, 0]], "offset": [0, 0]}))
    with pytest.raises(ValueError, match="calibration.matrix"):
        sensor.Calibration.load(bad)


def test_fit_calibration_on_measured_pairs(sensor):
    rng = np.random.default_rng(0)
    a = np.array([[2.0, 0.1], [-0.05, 1.9]])
    b = np.array([0.01, -0.02])
    f = rng.normal(size=(30, 2))
    v = np.linalg.solve(a, (f - b).T).T
    cal = sensor.fit_calibration(v, f)
    np.testing.assert_allclose(cal.matrix, a, atol=1e-12)
    np.testing.assert_allclose(cal.offset, b, atol=1e-12)
    with pytest.raises(ValueError, match="voltages"):
        sensor.fit_calibration(v[:2], f[:2])


# --- the beam ----------------------------------------------------------------------


def _fem_first_mode(p, elements=40):
    """Lowest bending frequency (rad/s) of the clamped beam with the disk as a
    tip mass and rotary inertia: Hermite-cubic Euler-Bernoulli finite elements."""
    import scipy.linalg

    length = p.beam_length / elements
    ei = p.beam_youngs_modulus * math.pi * p.beam_diameter**4 / 64
    rho_a = p.beam_density * math.pi * p.beam_diameter**2 / 4
    l = length
    ke = (
        ei
        / l**3
        * np.array(
            [
                [12, 6 * l, -12, 6 * l],
                [6 * l, 4 * l * l, -6 * l, 2 * l * l],
                [-12, -6 * l, 12, -6 * l],
                [6 * l, 2 * l * l, -6 * l, 4 * l * l],
            ]
        )
    )
    me = (
        rho_a
        * l
        / 420
        * np.array(
            [
                [156, 22 * l, 54, -13 * l],
                [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                [54, 13 * l, 156, -22 * l],
                [-13 * l, -3 * l * l, -22 * l, 4 * l * l],
            ]
        )
    )
    k = np.zeros((2 * elements + 2,) * 2)
    m = np.zeros_like(k)
    for e in range(elements):
        k[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += ke
        m[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += me
    r = p.disk_diameter / 2
    md = p.disk_density * math.pi * r * r * p.disk_thickness
    m[-2, -2] += md
    m[-1, -1] += md * (r * r / 4 + p.disk_thickness**2 / 12)
    return math.sqrt(scipy.linalg.eigh(k[2:, 2:], m[2:, 2:], eigvals_only=True)[0])


def test_bending_mode_has_the_cantilevers_natural_frequency(sensor):
    p = sensor.SensorParams()
    ei = p.beam_youngs_modulus * math.pi * p.beam_diameter**4 / 64
    rho_a = p.beam_density * math.pi * p.beam_diameter**2 / 4
    # No disk: the textbook 1.8751^2 sqrt(EI / (rho A L^4)).
    bare = p.replace(disk_density=0.0)
    textbook = 1.8751040687**2 * math.sqrt(ei / (rho_a * p.beam_length**4))
    assert sensor.natural_frequency(bare) == pytest.approx(textbook, rel=1e-9)
    # With the disk, and with a big heavy disk: finite elements.
    for q in (p, p.replace(disk_diameter=0.08, disk_thickness=0.02)):
        assert sensor.natural_frequency(q) == pytest.approx(_fem_first_mode(q), rel=1e-6)
    # Rayleigh's estimate with a point tip mass, sqrt(3 EI / L^3 / (M + 33/140 m_beam)).
    m_tip = p.disk_density * math.pi * 0.015**2 * p.disk_thickness
    rayleigh = math.sqrt(3 * ei / p.beam_length**3 / (m_tip + 33 / 140 * rho_a * p.beam_length))
    assert sensor.natural_frequency(p) == pytest.approx(rayleigh, rel=0.01)


def test_bending_filter_poles_and_ringing(sensor):
    from pushsense.sensor import beam

    p = sensor.SensorParams()
    w, zeta = sensor.natural_frequency(p), p.beam_damping_ratio
    b, a = beam.bending_filter(p)
    s = np.log(np.roots(a).astype(complex)) * p.sample_rate  # back to the s plane
    np.testing.assert_allclose(np.abs(s), w, rtol=1e-9)
    np.testing.assert_allclose(-s.real / np.abs(s), zeta, rtol=1e-9)
    assert np.sum(b) / np.sum(a) == pytest.approx(1.0, abs=1e-14)
    # End to end: a load applied to the resting beam rings at the damped
    # frequency and decays at the damping ratio (read at 40 kHz).
    q = sensor.SensorParams.ideal(bending_mode=True, sample_rate=40000.0)
    t = np.arange(0, 0.1, 1 / 40000)
    r = sensor.sense(synthetic(t, 0.7, 0.5), q, settled=False)
    mag = np.hypot(*r.force.T)
    x = mag - 0.5
    peaks = [i for i in range(1, len(x) - 1) if x[i] > x[i - 1] and x[i] >= x[i + 1] and x[i] > 0]
    period = np.mean(np.diff(t[peaks[:8]]))
    assert 2 * math.pi / period == pytest.approx(w * math.sqrt(1 - zeta**2), rel=2e-3)
    decrement = np.log(x[peaks[0]] / x[peaks[5]]) / 5
    assert decrement == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta**2), rel=0.03)
    np.testing.assert_allclose(r.u[mag > 0.05], 0.7, atol=1e-9)  # ringing leaves the direction alone


def test_acceleration_bias_is_m_times_a(sensor):
    p = sensor.SensorParams.ideal(inertia_bias=True)
    # Independently: the disk plus half the beam below the gauges (its
    # centroid is half-way to the disk), as a tip load.
    d = p.beam_length - p.gauge_distance
    m_eff = (
        p.disk_density * math.pi * (p.disk_diameter / 2) ** 2 * p.disk_thickness
        + 0.5 * p.beam_density * math.pi * p.beam_diameter**2 / 4 * d
    )
    assert sensor.effective_mass(p) == pytest.approx(m_eff, rel=1e-12)
    a = np.array([0.3, -0.2])
    t = np.linspace(0, 0.5, 51)
    no_contact = synthetic(t, 0.0, 0.0, finger=(0.5 * a[0] * t**2, 0.5 * a[1] * t**2))
    r = sensor.sense(no_contact, p)
    # The disk lags: the beam reads a force -m a on the finger, as if pushed from ahead.
    np.testing.assert_allclose(r.force, np.tile(-m_eff * a, (len(r), 1)), rtol=1e-7, atol=1e-12)
    assert not r.valid.any()  # a few mN: below the contact threshold
    assert np.all(np.isfinite(r.u))
    # In a push, from the scenario's finger motion: reading - truth = -m a exactly.
    sc = push(
        finger_motion=[{"duration": 0.4, "acceleration": [0.2, 0.25]}, {"duration": 0.4, "acceleration": [-0.3, 0.0]}]
    )
    r = sensor.sense(sc, p)
    acc = np.where((r.t < 0.4)[:, None], [0.2, 0.25], [-0.3, 0.0]) * (r.t < 0.8)[:, None]  # none after the motion
    np.testing.assert_allclose(r.force - r.force_true, -m_eff * acc, atol=1e-12)
    # Its effect on the angle: the component of -m a across the contact force.
    n = r.force_true / np.hypot(*r.force_true.T)[:, None]
    g = -m_eff * acc
    predicted = np.arctan2(n[:, 0] * g[:, 1] - n[:, 1] * g[:, 0], np.hypot(*r.force_true.T) + np.sum(n * g, axis=1))
    np.testing.assert_allclose(r.error, predicted, atol=1e-12)
    assert 0.01 * DEG < np.max(np.abs(r.error)) < 1 * DEG


# --- contact friction ---------------------------------------------------------------


def test_sliding_bias_is_the_cone_edge_and_is_corrected_exactly(sensor):
    mu = 0.213  # the paper's measured contact friction (Figure 13)
    phi = math.atan(mu)
    assert math.degrees(phi) == pytest.approx(12.02, abs=0.01)
    rng = np.random.default_rng(1)
    t = np.arange(400) / 2000
    u = np.linspace(-3.0, 3.0, 400)
    normal = rng.uniform(0.05, 2.0, 400)
    sigma = np.where(rng.uniform(size=400) < 0.5, -1.0, 1.0)  # sign of T = -sign(slip)
    r = sensor.sense(synthetic(t, u, normal, sigma * mu * normal), sensor.SensorParams.ideal())
    np.testing.assert_allclose(r.error, sigma * phi, atol=1e-9)  # reading = u + sigma phi
    np.testing.assert_allclose(r.friction_bias, r.error, atol=1e-9)
    c = sensor.correct_friction_bias(r.u, mu, "sliding", tangential_sign=sigma)
    assert c.method == "sliding_edge" and c.max_error == 0.0
    assert np.max(np.abs(wrapped(c.u - u))) < 1e-9
    # With mu_c known only to 0.02, the error is at most that much.
    off = sensor.correct_friction_bias(r.u, mu + 0.02, "sliding", tangential_sign=sigma)
    assert np.max(np.abs(wrapped(off.u - u))) <= 0.02


@given(mu=st.floats(0.01, 1.0))
@settings(max_examples=25, deadline=None)
def test_rolling_bias_is_bounded_by_the_cone_and_the_corrections_work_as_claimed(mu):
    import pushsense.sensor as sensor

    phi = math.atan(mu)
    rng = np.random.default_rng(int(mu * 1e6))
    n = 2000
    u = rng.uniform(-math.pi, math.pi, n)
    normal = rng.uniform(0.05, 2.0, n)
    tangential = rng.uniform(-1, 1, n) * mu * normal  # anywhere inside the cone
    t = np.arange(n) / 2000
    r = sensor.sense(synthetic(t, u, normal, tangential), sensor.SensorParams.ideal(bending_mode=False))
    err = np.abs(r.error)
    assert err.max() <= phi + 1e-12 and err.max() > 0.95 * phi  # uncorrected: up to phi
    none = sensor.correct_friction_bias(r.u, mu, "rolling")
    assert none.max_error == phi and np.array_equal(none.u, r.u)
    half = sensor.correct_friction_bias(r.u, mu, "rolling", tangential_sign=np.sign(tangential))
    e_half = np.abs(wrapped(half.u - u))
    assert half.max_error == pytest.approx(phi / 2) and e_half.max() <= phi / 2 + 1e-12 and e_half.max() > 0.9 * phi / 2
    ratio = sensor.correct_friction_bias(r.u, mu, "rolling", tangential_ratio=tangential / normal)
    assert np.max(np.abs(wrapped(ratio.u - u))) < 1e-9
    # A predicted ratio off by up to 0.05 leaves at most that error.
    guess = tangential / normal + rng.uniform(-0.05, 0.05, n)
    rough = sensor.correct_friction_bias(r.u, mu, "rolling", tangential_ratio=guess)
    assert np.max(np.abs(wrapped(rough.u - u))) <= 0.05 + 1e-12


def test_friction_correction_rejects_what_it_cannot_use(sensor):
    with pytest.raises(ValueError, match="tangential_sign"):
        sensor.correct_friction_bias([0.1], 0.2, "sliding")
    with pytest.raises(ValueError, match="mode"):
        sensor.correct_friction_bias([0.1], 0.2, "stuck")
    with pytest.raises(ValueError, match="mu_c"):
        sensor.correct_friction_bias([0.1], -0.2, "rolling")
    assert sensor.correct_friction_bias([0.1], 0.2, "frictionless").max_error == 0.0


# --- parameters ---------------------------------------------------------------------

BAD = [
    ("beam_diameter", -0.004),
    ("beam_length", 0.0),
    ("beam_youngs_modulus", float("nan")),
    ("beam_damping_ratio", 0.0),
    ("disk_density", -1.0),
    ("gauge_factor", 0),
    ("gauge_resistance", float("inf")),
    ("excitation_voltage", -5),
    ("amplifier_gain", 0),
    ("amplifier_noise_density", -1e-9),
    ("adc_bits", 0),
    ("adc_bits", 40),
    ("adc_bits", 12.5),
    ("adc_range", 0),
    ("sample_rate", 0),
    ("sample_rate", 1e9),
    ("gauge_distance", 0.5),
    ("axis_misalignment", [1.0, 0.0]),
    ("crosstalk", [0.5, 0.0]),
    ("gauge_factor_error", [0.1, 0.2, 0.3]),
    ("bridge_offset", "zero"),
    ("thermal_noise", "yes"),
    ("quantize", 1),
    ("force_threshold", -0.1),
    ("temperature", 0),
    ("temperature_change", float("nan")),
    ("zero_drift", [float("inf"), 0]),
    ("bench_angle_error", -1.0),
    ("beam_lenght", 0.1),
]


@pytest.mark.parametrize("name,value", BAD)
def test_bad_parameters_name_the_field(sensor, name, value, tmp_path):
    with pytest.raises(ValueError, match=f"sensor.{name}"):
        sensor.SensorParams.from_dict({name: value})
    if name != "beam_lenght":
        with pytest.raises(ValueError, match=f"sensor.{name}"):
            sensor.SensorParams().replace(**{name: value})
    if isinstance(value, float) and not math.isfinite(value):
        return  # JSON has no NaN or infinity
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"sensor": {name: value}}))
    with pytest.raises(ValueError, match=f"sensor.{name}"):
        sensor.sense(push(duration=0.05), str(path))


FIELDS = [f.name for f in dataclasses.fields(SensorParams)]


@given(
    name=st.sampled_from(FIELDS),
    value=st.one_of(
        st.none(),
        st.booleans(),
        st.text(max_size=3),
        st.integers(-(10**6), 10**6),
        st.floats(allow_nan=True, allow_infinity=True),
        st.lists(st.floats(), max_size=3),
    ),
)
@settings(max_examples=200, deadline=None)
def test_any_parameter_value_is_accepted_or_named(name, value):
    import pushsense.sensor as sensor

    try:
        sensor.SensorParams.from_dict({name: value})
    except ValueError as e:
        assert name in str(e) and str(e).startswith("sensor.")


@given(
    geometry=st.tuples(st.floats(1e-4, 1.0), st.floats(1e-4, 0.1), st.floats(1e6, 1e13)),
    electronics=st.tuples(st.floats(1e-3, 1e3), st.floats(1e-2, 1e7), st.floats(0.0, 1e-3), st.floats(1e-3, 1e4)),
    damping=st.floats(1e-4, 10.0),
    rate=st.floats(10.0, 1e5),
    seed=st.integers(0, 2**32 - 1),
)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_any_valid_parameters_read_finite_or_refuse_loudly(geometry, electronics, damping, rate, seed):
    import pushsense.sensor as sensor

    length, diameter, modulus = geometry
    excitation, gain, noise, adc_range = electronics
    try:
        p = sensor.SensorParams(
            beam_length=length,
            beam_diameter=diameter,
            beam_youngs_modulus=modulus,
            gauge_distance=0.1 * length,
            excitation_voltage=excitation,
            amplifier_gain=gain,
            amplifier_noise_density=noise,
            adc_range=adc_range,
            beam_damping_ratio=damping,
            sample_rate=rate,
        )
        t = np.linspace(0, 0.05, 40)
        r = sensor.sense(
            synthetic(t, np.linspace(0, 1, 40), 0.3, 0.01, (0 * t, 0.1 * t**2)), p, seed=seed, calibration="nominal"
        )
    except ValueError as e:
        assert str(e).startswith("sensor")
        return
    assert np.all(np.isfinite(r.u)) and np.all(np.isfinite(r.force))


def test_parameters_from_json_toml_and_the_scenario(sensor, tmp_path):
    p = sensor.SensorParams(sample_rate=1000.0, crosstalk=(0.01, 0.0), adc_bits=12)
    (tmp_path / "p.json").write_text(json.dumps(p.to_dict()))
    assert sensor.SensorParams.from_file(tmp_path / "p.json") == p
    (tmp_path / "p.toml").write_text("[sensor]\nsample_rate = 1000\ncrosstalk = [0.01, 0.0]\nadc_bits = 12\n")
    assert sensor.SensorParams.from_file(tmp_path / "p.toml") == p
    assert sensor.SensorParams.from_dict({"crosstalk": 0.01}).crosstalk == (0.01, 0.01)
    r = sensor.sense(push(duration=0.1, sensor={"sample_rate": 500}))  # a scenario's own `sensor` key
    assert r.params.sample_rate == 500 and len(r) == 51
    with pytest.raises(ValueError, match="sensor: unknown error source"):
        sensor.SensorParams().without("gremlins")
    with pytest.raises(ValueError, match="finger.type"):
        sensor.sense(
            scenario(
                finger={"type": "line", "normal": [0, 1]},
                object={"type": "ellipse", "a": 0.03, "b": 0.02, "mass": 0.1},
                contact={"s": -math.pi / 2, "u": 0.0},
            )
        )


# --- readings ------------------------------------------------------------------------


def test_same_seed_same_readings(sensor):
    sc = push(duration=0.3)
    a, b, c = sensor.sense(sc, seed=11), sensor.sense(sc, seed=11), sensor.sense(sc, seed=12)
    np.testing.assert_array_equal(a.u, b.u)
    np.testing.assert_array_equal(a.voltage, b.voltage)
    np.testing.assert_array_equal(a.calibration.matrix, b.calibration.matrix)
    assert not np.array_equal(a.u, c.u)
    g1, g2 = sensor.sense(sc, seed=np.random.default_rng(3)), sensor.sense(sc, seed=np.random.default_rng(3))
    np.testing.assert_array_equal(g1.u, g2.u)
    with pytest.raises(ValueError, match="seed"):
        sensor.sense(sc, seed=-1)


def test_a_tare_removes_the_zero_drift_and_nothing_else(sensor):
    """Re-zeroing on unloaded readings at the run's temperature takes out
    the zero drift of the temperature change since the bench (its offset,
    exactly, up to the tare's own noise), not the span drift; the run's own
    noise is drawn as without a tare."""
    sc = push(duration=0.3)
    drift_only = SensorParams().without("noise", "quantization", "inertia", "bending_mode", "bench")
    p = dataclasses.replace(drift_only, span_drift=0.0)
    raw, tared = sensor.sense(sc, p, seed=4), sensor.sense(sc, p, seed=4, tare=50)
    assert np.max(np.abs(raw.error)) > math.radians(0.2), "1 K of zero drift is a visible error"
    assert np.max(np.abs(tared.error)) < 1e-9
    assert tared.calibration.report["tared_on"] == 50
    # A span drift stays (it scales the force, so the angle error is that of
    # unequal channel gains: small, and the same with or without a tare).
    q = dataclasses.replace(drift_only, zero_drift=(0.0, 0.0), span_drift=1e-3)
    a, b = sensor.sense(sc, q, seed=4), sensor.sense(sc, q, seed=4, tare=50)
    np.testing.assert_allclose(a.u, b.u, atol=1e-12)
    # With every error source on, the readings' noise is the same draw.
    full_a, full_b = sensor.sense(sc, seed=4), sensor.sense(sc, seed=4, tare=200)
    np.testing.assert_allclose(full_a.voltage, full_b.voltage, atol=0)
    assert abs(np.mean(full_b.error) - np.mean(full_a.error)) > math.radians(0.1)
    for bad in (-1, 1.5, True, "10"):
        with pytest.raises(ValueError, match="tare"):
            sensor.sense(sc, seed=4, tare=bad)


def test_invalid_below_the_force_threshold_holds_the_last_valid_reading(sensor):
    t = np.arange(200) / 2000
    normal = np.r_[np.full(50, 0.3), np.zeros(100), np.full(50, 0.3)]  # contact lost and regained
    u = np.linspace(0.2, 0.6, 200)
    # Without the bending mode: a sudden release would make the beam ring
    # above the threshold (as a real one does) for ~0.1 s.
    r = sensor.sense(synthetic(t, u, normal), sensor.SensorParams(bending_mode=False), seed=0)
    assert r.valid[:50].all() and not r.valid[55:145].any() and r.valid[155:].all()
    gap = ~r.valid
    first_gap = int(np.argmax(gap))
    assert np.all(r.u[first_gap : first_gap + 90] == r.u[first_gap - 1])
    assert np.all(np.isfinite(r.u))


@given(
    n=st.integers(1, 300),
    rate=st.floats(50.0, 5000.0),
    scale=st.sampled_from([0.0, 1e-4, 0.3, 30.0, 1e6]),
    bits=st.integers(1, 24),
    bench=st.booleans(),
    quantize=st.booleans(),
    threshold=st.floats(0.0, 1.0),
    settled=st.booleans(),
    seed=st.integers(0, 2**32 - 1),
)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_no_nan_ever(n, rate, scale, bits, quantize, threshold, settled, bench, seed):
    import pushsense.sensor as sensor

    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(1e-4, 0.01, n))
    u = rng.uniform(-10, 10, n)
    normal = scale * rng.uniform(-0.2, 1.0, n)
    tangential = scale * rng.uniform(-1.0, 1.0, n)
    pos = (np.cumsum(rng.normal(0, 1e-3, n)), np.cumsum(rng.normal(0, 1e-3, n)))
    p = sensor.SensorParams(sample_rate=rate, adc_bits=bits, quantize=quantize, force_threshold=threshold)
    cal = None if bench and bits >= 8 else "nominal"  # too coarse an ADC cannot be calibrated
    r = sensor.sense(synthetic(t, u, normal, tangential, pos), p, seed=seed, calibration=cal, settled=settled)
    for k in ("t", "u", "u_true", "force", "voltage", "friction_bias"):
        assert np.all(np.isfinite(getattr(r, k))), k
    assert r.valid.dtype == bool and len(r.u) == len(r.t) == len(r.valid) == len(r.u_true)
    assert np.all(r.u > -math.pi) and np.all(r.u <= math.pi)


def test_result_output_and_the_command_helper(sensor, tmp_path, capsys):
    sc = push(duration=0.2)
    path = tmp_path / "sc.json"
    path.write_text(json.dumps(sc))
    out = tmp_path / "readings.json"
    from pushsense.cli import main

    assert main(["sense", str(path), "-o", str(out), "--plot", str(tmp_path / "r.png")]) == 0
    d = json.loads(out.read_text())
    assert set(d) == {"t", "u", "valid", "u_true", "measurement", "noise"} and len(d["t"]) == 401
    assert all(isinstance(v, bool) for v in d["valid"])
    assert (tmp_path / "r.png").stat().st_size > 10_000
    params = tmp_path / "p.toml"
    params.write_text("sample_rate = 1000\n")
    assert main(["sense", str(path), "--sensor", str(params), "--quiet"]) == 0
    assert len(json.loads(capsys.readouterr().out)["t"]) == 201
    r = sensor.sense(sc)
    for suffix in ("csv", "npz"):
        r.save(tmp_path / f"r.{suffix}")
    assert (tmp_path / "r.csv").read_text().splitlines()[0] == "t,u,valid,u_true"
    assert np.array_equal(np.load(tmp_path / "r.npz")["u"], r.u)
    full = r.to_dict(full=True)
    assert full["params"] == r.params.to_dict() and full["stats"]["n"] == 401
    with pytest.raises(ValueError, match="output"):
        r.save(tmp_path / "r.txt")
