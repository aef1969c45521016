"""`pushsense reproduce noise`: the structure, reproducibility and
consistency of the sensor-noise study, its CLI and its argument checks.
Small runs (2 or 3 tests per row, a few levels) to keep well under a minute."""

import json
import math

import pytest
from pushsense import _core
from pushsense import reproduce_noise as rn
from pushsense.reproduce_gho import PAPER_TABLE1, run_row, summarize
from test_contract import run_cli

HAS_LOCATE_RATE = "rate" in (getattr(_core.table3_run, "__text_signature__", None) or "")
needs_locate_rate = pytest.mark.skipif(not HAS_LOCATE_RATE, reason="_core.table3_run has no bias/rate yet")


def strip_times(res):
    """The result without its wall-clock figures (which differ run to run)."""
    res = json.loads(json.dumps(res))
    res.pop("wall_s")
    for o in res["observers"].values():
        for lv in o["levels"]:
            lv.pop("seconds")
            for r in lv["rows"].values():
                r.pop("ms_per_test", None)
    return res


def test_levels_grid_is_the_noise_sweep_then_the_bias_sweep():
    assert rn.levels() == [
        (0.0, 0.0),
        (0.1, 0.0),
        (0.25, 0.0),
        (0.5, 0.0),
        (1.0, 0.0),
        (0.5, 0.25),
        (0.5, 0.5),
        (0.5, 1.0),
    ]
    # bias 0 in the bias sweep is the noise sweep's sigma 0.5 point, not a repeat.
    assert rn.levels((0.5,), (0.0, 1.0)) == [(0.5, 0.0), (0.5, 1.0)]


def test_gho_study_structure_and_counts():
    rows = ["frictionless-0", "rolling-0.025"]
    res = rn.noise_study(
        tests=2, observers=("gho",), noises_deg=(0.0, 0.5), biases_deg=(1.0,), gho_rows=rows, progress=False
    )
    assert set(res["observers"]) == {"gho"}
    assert res["settings"]["levels_deg"] == [[0.0, 0.0], [0.5, 0.0], [0.5, 1.0]]
    assert {"platform", "cpu_count"} <= set(res["machine"]) and res["wall_s"] > 0
    o = res["observers"]["gho"]
    assert [r["key"] for r in o["rows"]] == rows
    assert [lv["zeta"] for lv in o["levels"]] == [10.0, 3.0, 3.0]  # 3 on noisy readings
    for lv in o["levels"]:
        assert set(lv["rows"]) == set(rows)
        assert lv["noise_rad"] == pytest.approx(math.radians(lv["noise_deg"]))
        for r in lv["rows"].values():
            assert r["tests"] == 2 and 0 <= r["successes"] <= 2 and r["ratio"] == r["successes"] / 2
            assert len(r["failed_seeds"]) == 2 - r["successes"]
        p = lv["pooled"]
        assert p["tests"] == 4 and p["successes"] == sum(r["successes"] for r in lv["rows"].values())
        assert p["ratio"] == p["successes"] / 4
    json.dumps(res, allow_nan=False)  # every figure is plain JSON
    # The targets: GHO's is judged (2000 Hz, sigma 0.5 run), locate's was not run.
    t = {t["observer"]: t for t in res["targets"]}
    assert t["gho"]["met"] is (o["levels"][1]["pooled"]["ratio"] >= 0.8)
    assert t["locate"]["met"] is None
    text = rn.format_noise(res)
    assert "| sigma (deg) | bias (deg) |" in text and ("target met" in text or "target missed" in text)


def test_same_seed_same_numbers():
    kw = dict(
        tests=2,
        seed=3,
        observers=("gho",),
        noises_deg=(0.5,),
        biases_deg=(0.5,),
        gho_rows=["rolling-0"],
        progress=False,
    )
    assert strip_times(rn.noise_study(**kw)) == strip_times(rn.noise_study(**kw))


def test_exact_readings_at_100_hz_are_reproduce_gho_table1():
    # Noise 0 at the paper's 100 Hz: the same tests and outcomes as Table 1.
    tests, seed = 3, 2
    res = rn.noise_study(
        tests=tests, seed=seed, rate=100.0, observers=("gho",), noises_deg=(0.0,), biases_deg=(), progress=False
    )
    (lv,) = res["observers"]["gho"]["levels"]
    for k, row in enumerate(PAPER_TABLE1):
        model, a_f = row[0], row[1]
        ref = summarize(run_row(model, a_f, False, tests, seed * 10 + k, zeta=10.0, restarts=4))
        ours = lv["rows"][f"{model}-{a_f:g}"]
        for key in ("tests", "successes", "ratio", "wrong_point", "wrong_edge", "divergence", "failures", "redraws"):
            assert ours[key] == ref[key], (model, a_f, key)


@needs_locate_rate
def test_locate_study_structure_and_counts():
    res = rn.noise_study(
        tests=2,
        observers=("locate",),
        noises_deg=(0.5,),
        biases_deg=(),
        locate_rows=["line-ellipse", "ellipse-ellipse"],
        progress=False,
    )
    o = res["observers"]["locate"]
    assert [r["key"] for r in o["rows"]] == ["ellipse-ellipse", "line-ellipse"]  # the table's order
    (lv,) = o["levels"]
    for r in lv["rows"].values():
        assert r["tests"] == 2 and r["successes"] + r["wrong"] + r["ambiguous"] + r["not_found"] == 2
    assert lv["pooled"]["tests"] == 4
    t = {t["observer"]: t for t in res["targets"]}
    assert t["locate"]["met"] is (lv["pooled"]["ratio"] >= 0.9)


def test_targets_not_judged_away_from_2000_hz():
    res = rn.noise_study(
        tests=1,
        rate=100.0,
        observers=("gho",),
        noises_deg=(0.5,),
        biases_deg=(),
        gho_rows=["rolling-0"],
        progress=False,
    )
    t = {t["observer"]: t for t in res["targets"]}["gho"]
    assert t["met"] is None and "100 Hz" in t["note"] and t["ratio"] is not None
    assert "not evaluated" in rn.format_noise(res)


def test_cli_writes_json_and_plot(tmp_path):
    out, png = tmp_path / "noise.json", tmp_path / "noise.png"
    r = run_cli(
        "reproduce",
        "noise",
        "--tests",
        "1",
        "--observers",
        "gho",
        "--gho-rows",
        "rolling-0",
        "--noises",
        "0",
        "0.5",
        "--biases",
        "1",
        "--quiet",
        "-o",
        str(out),
        "--plot",
        str(png),
    )
    assert r.returncode == 0, r.stderr
    assert "target" in r.stdout
    d = json.loads(out.read_text())
    assert d["settings"]["tests_per_row"] == 1 and d["settings"]["rate_hz"] == 2000.0
    assert len(d["observers"]["gho"]["levels"]) == 3
    assert png.stat().st_size > 10000


def test_cli_bad_argument_exits_2():
    r = run_cli("reproduce", "noise", "--tests", "0", "--quiet")
    assert r.returncode == 2 and "tests" in r.stderr


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(tests=0), "tests"),
        (dict(tests=True), "tests"),
        (dict(tests=2.0), "tests"),
        (dict(seed=-1), "seed"),
        (dict(seed=2**40), "seed"),
        (dict(rate=0.0), "rate"),
        (dict(rate=float("nan")), "rate"),
        (dict(rate=float("inf")), "rate"),
        (dict(observers=("gho", "kalman")), "observers"),
        (dict(observers=()), "observers"),
        (dict(observers=("gho", "gho")), "observers"),
        (dict(noises_deg=(0.0, -0.1)), "noises_deg"),
        (dict(noises_deg=(float("nan"),)), "noises_deg"),
        (dict(noises_deg=0.5), "noises_deg"),
        (dict(biases_deg=(float("inf"),)), "biases_deg"),
        (dict(noises_deg=(), biases_deg=()), "noises_deg"),
        (dict(bias_noise_deg=-1.0), "bias_noise_deg"),
        (dict(gho_rows=("rolling-9",)), "gho_rows"),
        (dict(locate_rows=("disk-disk",)), "locate_rows"),
    ],
)
def test_bad_arguments_name_the_field(kw, field):
    with pytest.raises(ValueError, match=field):
        rn.noise_study(progress=False, **kw)
