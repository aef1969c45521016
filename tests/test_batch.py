"""simulate_many: parallel equals serial, bit for bit, in order."""

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario


def batch(n=40):
    out = []
    for k in range(n):
        out.append(
            scenario(
                contact={"edge": 0, "s": 0.002 + 0.0002 * k, "u": 1.5707963267948966},
                finger_motion=[{"duration": 0.8, "acceleration": [0.01 * (k % 5), 0.2 + 0.005 * k]}],
            )
        )
    return out


def test_parallel_equals_serial_and_single_calls():
    scs = batch()
    par = ps.simulate_many(scs)
    ser = ps.simulate_many(scs, parallel=False)
    assert len(par) == len(scs)
    for k, (a, b) in enumerate(zip(par, ser)):
        c = ps.simulate(scs[k])
        for key in ("t", "u", "s", "x", "y", "theta", "omega", "normal_force"):
            np.testing.assert_array_equal(getattr(a, key), getattr(b, key))
            np.testing.assert_array_equal(getattr(a, key), getattr(c, key))
        assert a.events == b.events == c.events


def test_same_input_same_numbers():
    d = scenario()
    a, b = ps.simulate(d), ps.simulate(d)
    np.testing.assert_array_equal(a.u, b.u)


def test_bad_scenario_in_a_batch_names_it():
    scs = batch(3)
    scs[1]["finger"]["radius"] = -1
    with pytest.raises(ValueError, match="finger.radius"):
        ps.simulate_many(scs)
