"""The GHO observer on a fingertip sensor's stream with contact friction: the
measurement follows the stream, the force direction is the contact's at
mu_c = 0, the finger's inertia load can be added back, and bad streams are
refused naming the field."""

import numpy as np
import pushsense as ps
import pytest
from pushsense import _core
from pushsense.sensor import SensorParams, calibrate
from pushsense.sensor.readings import sense

RATE = 500.0


def gho_problem(scenario: dict, readings: dict) -> dict:
    """The observe problem of a push: its scenario without the contact's
    point and state, the known edge, the readings."""
    drop = ("contact", "object_velocity", "sample_rate", "duration", "stop_on")
    p = {k: v for k, v in scenario.items() if k not in drop}
    return {**p, "contact": {"edge": scenario["contact"]["edge"]}, "readings": readings}


@pytest.fixture(scope="module")
def push():
    """A Table 1 push (known edge, rolling at the paper's mu_c 0.213)."""
    return _core.friction_gho_push("a_F-0", 0, 0, 0.213, RATE)["scenario"]


@pytest.fixture(scope="module")
def sensed(push):
    out = {}
    for b in (2, 3):
        p = SensorParams(bridges=b, sample_rate=RATE, inertia_compensation=True)
        out[b] = sense(push, p, seed=1, calibration=calibrate(p, seed=0), tare=200)
    return out


def test_the_measurement_follows_the_stream(push, sensed):
    two = ps.observe(gho_problem(push, sensed[2].readings()), restarts=2)
    three = ps.observe(gho_problem(push, sensed[3].readings()), restarts=2)
    assert (two.options["measurement"], three.options["measurement"]) == ("force_direction", "contact")
    assert (two.model, three.model) == ("rolling", "rolling")
    forced = ps.observe(gho_problem(push, sensed[2].readings()), restarts=2, measurement="contact")
    assert forced.options["measurement"] == "contact"
    # A force stream is a force-direction stream.
    f = ps.observe(gho_problem(push, sensed[2].forces()), restarts=2)
    assert f.options["measurement"] == "force_direction" and len(f.t) == len(two.t)
    # The three-bridge contact: on the truth to the sensor's noise by the end.
    tr = ps.simulate(push)
    k = np.searchsorted(tr.t, three.t[-1])
    assert abs(three.u[-1] - tr.u[k]) < np.radians(1.0)


def test_without_contact_friction_the_force_direction_is_the_contact(push, sensed):
    sc = {**push, "contact_friction": 0.0}
    r = sensed[2].readings()
    for model in ("frictionless", "rolling"):
        a = ps.observe(gho_problem(sc, {**r, "measurement": "contact"}), model=model, restarts=2)
        b = ps.observe(gho_problem(sc, {**r, "measurement": "force_direction"}), model=model, restarts=2)
        assert b.options["measurement"] == "force_direction"
        for name in ("u", "s", "omega", "v_t", "x", "y", "theta"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), (model, name)


def test_the_inertia_load_added_back_takes_the_bias_off():
    # The friction study's accelerating push: the finger's inertia load tilts
    # the two-bridge direction; added back, the error is the noise's.
    sc = _core.friction_push("disk-ellipse", 0, 41, 0.213, RATE)["scenario"]
    tr = ps.simulate({**sc, "sample_rate": RATE})
    exact = tr.u + np.arctan2(tr.tangential_force, tr.normal_force)
    means = {}
    for comp in (False, True):
        p = SensorParams(sample_rate=RATE, amplifier_noise_density=40e-9, inertia_compensation=comp)
        r = sense(sc, p, seed=3, calibration=calibrate(p, seed=0), tare=200)
        n = min(len(r.t), len(tr.t))
        e = np.angle(np.exp(1j * (r.u[:n] - exact[:n])))[r.valid[:n]]
        means[comp] = abs(e.mean())
        sem = e.std() / np.sqrt(e.size)
    assert means[False] > np.radians(0.25)
    assert means[True] < np.radians(0.1) and means[True] < 4 * sem + np.radians(0.05)


@pytest.mark.parametrize(
    "readings,options,field",
    [
        ({"t": [0.1, 0.2], "u": [1.5, 1.5], "measurement": "angle"}, {}, "readings.measurement"),
        ({"t": [0.1, 0.2], "u": [1.5, 1.5]}, {"measurement": "force"}, "observer.measurement"),
        ({"t": [0.1, 0.2], "u": [1.5, 1.5]}, {"measurement": 2}, "observer.measurement"),
        ({"t": [0.1, 0.2], "fx": [-0.1, 0.0], "fy": [-0.3, 0.0]}, {}, "readings.fx[1]"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1]}, {}, "readings.fy"),
        ({"t": [0.1, 0.2], "fx": [-0.1], "fy": [0.0, 0.0]}, {}, "readings.fx"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1], "fy": [0.0, 0.0], "measurement": "contact"}, {}, "readings.measurement"),
        ({"t": [0.2, 0.1], "fx": [-0.1, -0.1], "fy": [0.0, 0.0]}, {}, "readings.t[1]"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1], "fy": [0.0, 0.0], "noise": -1}, {}, "readings.noise"),
        ({"t": [0.1, 0.2], "fx": [-0.1, -0.1], "fy": [0.0, 0.0], "valid": [True]}, {}, "readings.valid"),
    ],
)
def test_bad_streams_name_the_field(push, readings, options, field):
    with pytest.raises(ps.FieldError) as e:
        ps.observe(gho_problem(push, readings), **options)
    assert e.value.field == field
    with pytest.raises(ps.FieldError) as e:
        ps.GHOObserver(gho_problem(push, readings), **options)
    assert e.value.field == field


@pytest.mark.parametrize("value", ["yes", 1, None])
def test_a_bad_inertia_compensation_names_the_field(value):
    with pytest.raises(ps.FieldError) as e:
        SensorParams.from_dict({"inertia_compensation": value})
    assert e.value.field == "sensor.inertia_compensation"


def test_a_force_direction_estimate_stays_in_the_cone_of_its_reading():
    # Rolling from rest at mu_c 1: the force leaves the normal by up to 41
    # degrees and the force-direction observer does not converge, but its
    # contact stays within the friction cone of the reading (atan(mu_c) plus
    # the guard's 0.05 rad), where the contact of any push lies.
    hexagon = [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03], [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]
    sc = {
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": hexagon, "mass": 0.2},
        "support_friction": 0.3,
        "contact_friction": 1.0,
        "contact": {"edge": 3, "s": -0.004, "u": 1.5},
        "finger_motion": [{"duration": 0.9, "acceleration": [0.0, 0.25]}],
        "sample_rate": 2000,
    }
    tr = ps.simulate(sc)
    y = tr.u + np.arctan2(tr.tangential_force, tr.normal_force)
    assert np.max(np.abs(y - tr.u)) > np.radians(30)
    p = gho_problem(sc, {"t": tr.t.tolist(), "u": y.tolist(), "measurement": "force_direction"})
    est = ps.observe(p, restarts=1, model="rolling")
    on_edge = est.feature == "edge"
    assert on_edge.sum() > 100
    k = np.searchsorted(tr.t, est.t[on_edge])
    off = np.abs((est.u[on_edge] - y[k] + np.pi) % (2 * np.pi) - np.pi)
    assert np.all(off <= np.arctan(1.0) + 0.05 + 1e-9)
