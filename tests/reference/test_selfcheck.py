"""Quick regression guard for the reference itself (no pushsense needed).
The full self-check is `cd tests && python -m reference.selfcheck all`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from .fastfriction import make_friction
from .friction import friction_integrals_shape as fis
from .scenarios import scenario
from .selfcheck import measure, random_star
from .shapes import make_shape
from .simulator import reference_simulate


def test_friction_analytic_pure_rotation():
    sq = make_shape({"type": "polygon", "vertices": [[-1, -1], [1, -1], [1, 1], [-1, 1]]})
    ex = 4 / 3 * (math.sqrt(2) + math.log(1 + math.sqrt(2)))
    disk = make_shape({"type": "ellipse", "a": 1, "b": 1})
    for m in "AB":
        I1, I2 = fis(sq, [0, 0], 1.0, method=m)
        assert np.abs(I1).max() < 1e-14 and abs(I2 - ex) < 1e-14
        I1, I2 = fis(disk, [0, 0], -1.0, method=m)
        assert np.abs(I1).max() < 1e-14 and abs(I2 + 2 * math.pi / 3) < 1e-14


@pytest.mark.parametrize("seed", range(3))
def test_friction_decompositions_agree(seed):
    rng = np.random.default_rng(seed)
    for trial in range(15):
        if trial % 3 == 0:
            sh = make_shape({"type": "ellipse", "a": rng.uniform(0.01, 0.1), "b": rng.uniform(0.01, 0.1)})
        else:
            sh = make_shape(
                {"type": "polygon", "vertices": random_star(rng, int(rng.integers(3, 13)), rng.uniform(0.01, 0.1))}
            )
        om = rng.choice([-1, 1]) * rng.uniform(0.1, 2)
        k = 10 ** rng.uniform(-9, 3)
        d = rng.normal(size=2)
        v = d / np.linalg.norm(d) * abs(om) * sh.R / k
        a, b = fis(sh, v, om, method="A"), fis(sh, v, om, method="B")
        assert measure(a, b, sh) < 1e-13
        if sh.kind == "polygon":
            assert measure(a, make_friction(sh)(v, om), sh) < 1e-13
            V = sh.vertices
            c = V[0] + 0.3 * (V[1] - V[0])  # rotation centre on an edge
            v = np.array([om * c[1], -om * c[0]])
            assert measure(fis(sh, v, om, method="A"), fis(sh, v, om, method="B"), sh) < 1e-13


def test_simulator_residuals_and_convergence():
    sc = scenario("disk_polygon", 0.3, False)
    ref = reference_simulate(sc)
    assert len(ref["t"]) == 81
    assert np.max(np.abs(ref["gap"])) < 1e-13
    assert np.max(np.abs(ref["tangency"])) < 1e-13
    E = ref["kinetic_energy"] - ref["kinetic_energy"][0] - ref["work_contact"] - ref["work_friction"]
    assert np.max(np.abs(E)) < 1e-12 * np.max(np.abs(ref["work_contact"]))
    assert np.ptp(ref["u"] - ref["theta"]) < 1e-13
    coarse = reference_simulate(sc, rtol=1e-10, atol=1e-12)
    for key in ("u", "s", "theta"):
        assert np.max(np.abs(coarse[key] - ref[key])) < 1e-9
