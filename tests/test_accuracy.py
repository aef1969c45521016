"""The default integrator is accurate to 1e-8 in u and s over a one-second
push; the paper's RK4 converges at fourth order; the general system and the
disk-polygon fast path give the same trajectory."""

import math

import numpy as np
import pushsense as ps
import pytest
from conftest import heptagon, scenario

TIGHT = {"method": "dopri5", "rtol": 1e-13, "atol": 1e-16}

PAIRS = {
    "disk-polygon": {
        "object": {"type": "polygon", "vertices": heptagon(), "mass": 0.1},
        "contact": {"edge": 2, "s": 0.003, "u": math.pi / 2},
    },
    "ellipse-polygon": {
        "finger": {"type": "ellipse", "a": 0.015, "b": 0.009, "angle": 0.3},
        "object": {"type": "polygon", "vertices": heptagon(), "mass": 0.1},
        "contact": {"edge": 2, "s": 0.003, "u": 1.4},
    },
    "ellipse-ellipse": {
        "finger": {"type": "ellipse", "a": 0.012, "b": 0.008},
        "object": {"type": "ellipse", "a": 0.035, "b": 0.018, "mass": 0.15},
        "contact": {"s": -1.35, "u": 1.5},
    },
    "line-ellipse": {
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "ellipse", "a": 0.03, "b": 0.015, "mass": 0.1},
        "contact": {"s": -1.2, "u": 0.004},
    },
}


def one_second(pair, **extra):
    d = scenario(duration=1.0, finger_motion=[{"duration": 1.0, "acceleration": [0.0, 0.25]}])
    d.update(PAIRS[pair])
    d.update(extra)
    return d


@pytest.mark.parametrize("pair", list(PAIRS))
def test_default_accuracy_over_one_second(pair):
    d = one_second(pair)
    a, ref = ps.simulate(d), ps.simulate(dict(d, integrator=TIGHT))
    assert a.status == 0 and ref.status == 0
    assert np.abs(a.u - ref.u).max() < 1e-8
    assert np.abs(a.s - ref.s).max() < 1e-8


def test_rk4_converges_at_fourth_order():
    """Without support friction. (With it, the start from rest is stiff, rate
    ~ mu g / |v| ~ 1/t, and the friction integrals are only once continuously
    differentiable where the rotation centre crosses the boundary, so
    fixed-step RK4 loses its order: at the paper's 0.01 s steps its error in
    u is ~1e-3 rad; see README.)"""
    d = one_second("disk-polygon", support_friction=0.0)
    ref = ps.simulate(dict(d, integrator=TIGHT))
    errs = []
    for dt in (0.02, 0.01, 0.005):
        tr = ps.simulate(dict(d, integrator={"method": "rk4", "dt": dt}))
        errs.append(max(np.abs(tr.u - ref.u).max(), np.abs(tr.s - ref.s).max() / 0.01))
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert all(13 < r < 19 for r in ratios), (errs, ratios)


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_general_system_equals_disk_polygon_fast_path(mu):
    d = one_second(
        "disk-polygon",
        support_friction=mu,
        object={"type": "polygon", "vertices": heptagon(), "mass": 0.1},
        contact={"edge": 2, "s": 0.004, "u": math.pi / 2},
        integrator=TIGHT,
    )
    a, b = ps.simulate(d), ps.simulate(dict(d, dynamics="general"))
    for k in ("u", "s", "theta", "x", "y", "omega"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), atol=1e-11)
