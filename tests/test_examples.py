"""Every shipped example runs, and the command draws it."""

import pathlib

import numpy as np
import pushsense as ps
import pytest
from test_contract import run_cli

EXAMPLES = sorted((pathlib.Path(__file__).parent.parent / "examples").glob("*.*"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs_to_its_end(path):
    tr = ps.simulate(path)
    assert tr.status == 0, tr.message
    assert np.all(np.isfinite(tr.u)) and tr.normal_force.min() > 0


def test_example_plot(tmp_path):
    png = tmp_path / "p.png"
    r = run_cli("simulate", str(EXAMPLES[0]), "-o", str(tmp_path / "o.csv"), "--plot", str(png))
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 10000
