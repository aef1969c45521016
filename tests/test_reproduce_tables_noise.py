"""`pushsense reproduce table1|table2|table3 --noise DEG`: the readings'
noise drawn after the pushes (the same pushes at every level), from the
seed (the same numbers twice), zero noise the exact-reading runs, and the
option's checks. Small runs (2 or 3 tests a row)."""

import io
import math

import pytest
from pushsense import _core
from pushsense.reproduce import table3
from pushsense.reproduce_gho import PAPER_DUTY, PAPER_TABLE1, gho_zeta, reproduce, run_row
from test_contract import run_cli

PUSH_KEYS = ("seed", "n_vertices", "edge", "redraws", "edge_length", "corner_time")


def gho(noise_deg, **kw):
    return reproduce("table1", tests=2, progress=False, stream=io.StringIO(), noise_deg=noise_deg, **kw)


def test_zero_noise_is_the_exact_reading_protocol():
    # run_row as the exact-reading rows were run (the paper's zeta 10, no
    # noise): the same outcome and time, test for test.
    res = gho(0.0)
    assert res["zeta"] == 10.0 and res["noise_rad"] == 0.0
    for k, row in enumerate(res["rows"]):
        model, a_f = PAPER_TABLE1[k][:2]
        old = run_row(model, a_f, False, 2, k, 10.0, PAPER_DUTY)
        assert [(t["outcome"], t["time"]) for t in row["tests"]] == [(t["outcome"], t["time"]) for t in old]


def test_noise_keeps_the_pushes_and_is_deterministic():
    a, b, c, exact = gho(0.5, all_pushes=True), gho(0.5, all_pushes=True), gho(0.25, all_pushes=True), gho(0.0)
    assert a["zeta"] == gho_zeta(math.radians(0.5)) == _core.OBSERVE_DEFAULTS["noisy_zeta"]
    assert a["noise_rad"] == math.radians(0.5)
    times = []
    for part in ("rows", "all_pushes"):
        for ra, rb, rc in zip(a[part], b[part], c[part]):
            assert ra["tests"] == rb["tests"]
            pushes = [[t[k] for k in PUSH_KEYS] for t in ra["tests"]]
            assert pushes == [[t[k] for k in PUSH_KEYS] for t in rc["tests"]]
            times += [(x["time"], y["time"]) for x, y in zip(ra["tests"], rc["tests"])]
    for ra, re in zip(a["rows"], exact["rows"]):
        assert [[t[k] for k in PUSH_KEYS] for t in ra["tests"]] == [[t[k] for k in PUSH_KEYS] for t in re["tests"]]
    # The noise reaches the observer: some convergence differs.
    assert any(x != y for x, y in times)


def test_table3_noise_in_degrees():
    kw = dict(tests=2, progress=False, rows=["ellipse-polygon"])
    exact, zero = table3(**kw), table3(noise_deg=0.0, **kw)
    assert [r["successes"] for r in zero["rows"]] == [r["successes"] for r in exact["rows"]]
    assert zero["failures"] == exact["failures"] and zero["noise"] == 0.0
    deg, rad = table3(noise_deg=0.5, **kw), table3(noise=math.radians(0.5), **kw)
    assert deg["noise_deg"] == 0.5 and deg["noise"] == math.radians(0.5)
    assert deg["rows"][0]["successes"] == rad["rows"][0]["successes"] and deg["failures"] == rad["failures"]
    with pytest.raises(ValueError, match="not both"):
        table3(noise=0.1, noise_deg=0.5, **kw)


@pytest.mark.parametrize("table", ["table1", "table2", "table3"])
@pytest.mark.parametrize("value", ["-0.5", "nan", "inf"])
def test_bad_noise_exits_2_naming_the_option(table, value):
    r = run_cli("reproduce", table, "--tests", "1", "--noise", value, "--quiet")
    assert r.returncode == 2 and "--noise" in r.stderr, r.stderr
    assert "| " not in r.stdout


@pytest.mark.parametrize("value", [-1.0, float("nan"), True, "0.5"])
def test_reproduce_refuses_bad_noise_deg(value):
    with pytest.raises(ValueError, match="--noise"):
        gho(value)
