"""`locate` with the force-direction measurement: what it predicts is what
the two-bridge sensor reports, it finds the contact under contact friction,
and without contact friction it is the contact measurement exactly."""

import copy
import json
from pathlib import Path

import numpy as np
import pushsense as ps
import pytest
from pushsense.sensor import SensorParams

ROOT = Path(__file__).resolve().parents[1]


def push(mu_c: float) -> dict:
    sc = json.loads((ROOT / "examples" / "rolling_sliding.json").read_text())
    sc["contact_friction"] = mu_c
    sc["sample_rate"] = 2000
    return sc


def problem(sc: dict, stream: dict, every: int = 40) -> dict:
    """The locate problem of a push from a sensor stream, every `every`-th
    reading kept (a sparse stream keeps the test fast)."""
    p = {k: copy.deepcopy(v) for k, v in sc.items() if k not in ("contact", "sample_rate", "description")}
    p["contact"] = {"u": sc["contact"]["u"]}
    keep = slice(every - 1, None, every)
    p["readings"] = {k: (v[keep] if isinstance(v, list) else v) for k, v in stream.items()}
    return p


def test_the_predicted_force_direction_is_the_ideal_two_bridge_sensors_u():
    sc = push(0.15)
    r = ps.sense(sc, SensorParams.ideal(), seed=0)
    stream = r.readings()
    assert stream["measurement"] == "force_direction"
    # The sensor's u leaves the contact by the friction angle (up to 8.5 degrees here) ...
    tr = ps.simulate(sc)
    bias = np.arctan2(tr.tangential_force, tr.normal_force)
    assert np.abs(bias).max() > 0.8 * np.arctan(0.15)
    # ... and the simulator's forces predict it: atan2(T, N) off the contact normal.
    pred = np.angle(np.exp(1j * (np.asarray(tr.u) + bias)))
    diff = np.angle(np.exp(1j * (np.asarray(r.u) - np.interp(r.t, tr.t, pred))))
    assert np.abs(diff).max() < 1e-9
    # locate's own prediction: at the true contact it explains the ideal
    # readings to the simulator's accuracy, so the fit lands on the truth.
    c = ps.locate(problem(sc, stream))
    assert c.success and not c.ambiguous, c.message
    best = c[0]
    assert best["edge"] == 0 and abs(best["s"] - 0.004) < 1e-7
    assert best["residual"] < 1e-8
    # Read as the contact, the same readings miss by about the friction angle.
    wrong = ps.locate(problem(sc, stream), measurement="contact")
    assert not wrong.success


def test_the_three_bridge_stream_is_the_contact():
    sc = push(0.15)
    stream = ps.sense(sc, SensorParams.ideal(bridges=3), seed=0).readings()
    assert stream["measurement"] == "contact"
    c = ps.locate(problem(sc, stream))
    assert c.success and not c.ambiguous, c.message
    assert c[0]["edge"] == 0 and abs(c[0]["s"] - 0.004) < 1e-6


def test_without_contact_friction_both_measurements_give_the_same_answer():
    sc = push(0.0)
    stream = ps.sense(sc, SensorParams.ideal(), seed=0).readings()
    a = ps.locate(problem(sc, stream), measurement="contact")
    b = ps.locate(problem(sc, stream))  # the stream's force_direction
    assert a.success and not a.ambiguous
    assert list(a) == list(b) and a.message == b.message


@pytest.mark.parametrize(
    "observer, field",
    [({"measurement": "angle"}, "observer.measurement"), ({"measurement": 3}, "observer.measurement")],
)
def test_bad_measurements_name_the_field(observer, field):
    sc = push(0.15)
    stream = ps.sense(sc, SensorParams.ideal(), seed=0).readings()
    with pytest.raises(ps.FieldError) as e:
        ps.locate({**problem(sc, stream), "observer": observer})
    assert e.value.field == field
    line = {
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "ellipse", "a": 0.03, "b": 0.02},
        "finger_motion": [{"duration": 0.5, "acceleration": [0.0, 0.2]}],
        "contact": {"u": 0.0},
        "readings": {"t": [0.5], "u": [0.001], "measurement": "force_direction"},
    }
    with pytest.raises(ps.FieldError) as e:
        ps.locate(line)
    assert e.value.field == "readings.measurement"
    with pytest.raises(ps.FieldError) as e:
        ps.locate({**line, "readings": {"t": [0.5], "u": [0.001]}}, measurement="force_direction")
    assert e.value.field == "observer.measurement"
