"""The `pushsense` command: every subcommand's exit statuses (0 ok, 1 failed
or not found, 2 bad input), output paths checked before anything runs, the
summary line on stderr and `--quiet`, `--version` and the help texts.

Most tests call `pushsense.cli.main` in-process (fast); a few run
`python -m pushsense.cli` to check the module entry point."""

from __future__ import annotations

import copy
import importlib
import json
import subprocess
import sys
from pathlib import Path

import pushsense as ps
import pytest
from pushsense.cli import COMMANDS, build_parser, main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCENARIO = EXAMPLES / "disk_polygon.json"
OBSERVE = EXAMPLES / "observe" / "hexagon_rolling_known_edge.json"
OBSERVE_TRUTH = EXAMPLES / "observe" / "hexagon_rolling_known_edge_truth.json"


def cli(capsys, *args):
    """`(status, stdout, stderr)` of `pushsense args...` run in-process."""
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def summary_lines(err: str, name: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith(f"pushsense {name}: ")]


@pytest.fixture
def locate_problem(tmp_path):
    """A locate problem from the disk/polygon example: contact.u and two
    readings the simulator took exactly."""
    sc = json.loads(SCENARIO.read_text())
    t2 = 0.8
    tr = ps.simulate({**sc, "duration": t2, "sample_rate": 2.0 / t2})
    assert tr.success and len(tr.t) == 3
    prob = copy.deepcopy(sc)
    prob.pop("sample_rate")
    prob["contact"] = {"u": sc["contact"]["u"]}
    prob["readings"] = [{"t": float(tr.t[k]), "u": float(tr.u[k])} for k in (1, 2)]
    p = tmp_path / "problem.json"
    p.write_text(json.dumps(prob))
    return p


@pytest.fixture
def forbid(monkeypatch):
    """`forbid(module, name)`: calling `module.name` fails the test (the
    command must have stopped before any computation)."""

    def _forbid(module: str, name: str) -> None:
        def boom(*a, **k):
            raise AssertionError(f"{module}.{name} ran")

        monkeypatch.setattr(importlib.import_module(module), name, boom)

    return _forbid


def write(tmp_path, name, data) -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(data))
    return p


# ---------------------------------------------------------------------------
# --version, help, argparse errors
# ---------------------------------------------------------------------------


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        build_parser().parse_args(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"pushsense {ps.__version__}"
    code, out, _ = cli(capsys, "--version")
    assert code == 0 and out.strip() == f"pushsense {ps.__version__}"


def test_module_entry_point_version_and_usage_error():
    r = subprocess.run([sys.executable, "-m", "pushsense.cli", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == f"pushsense {ps.__version__}"
    r = subprocess.run([sys.executable, "-m", "pushsense.cli", "frobnicate"], capture_output=True, text=True)
    assert r.returncode == 2 and "pushsense: " in r.stderr and "Traceback" not in r.stderr


def test_pyproject_entry_point_is_main():
    text = (Path(__file__).resolve().parent.parent / "pyproject.toml").read_text()
    assert 'pushsense = "pushsense.cli:main"' in text


def _helps():
    p = build_parser()
    sub = next(a for a in p._actions if a.dest == "command")
    out = {"pushsense": p.format_help()}
    for name, sp in sub.choices.items():
        out[name] = sp.format_help()
        nested = [a for a in sp._actions if a.dest == "study"]
        for a in nested:
            for study, ssp in a.choices.items():
                out[f"{name} {study}"] = ssp.format_help()
    return out


def test_help_says_what_each_command_does_and_its_exit_statuses():
    helps = _helps()
    assert set(helps) >= {
        "pushsense",
        "simulate",
        "sense",
        "calibrate",
        "observe",
        "locate",
        "reproduce",
        "reproduce table1",
        "reproduce table2",
        "reproduce table3",
        "reproduce noise",
    }
    assert len(COMMANDS) == 6
    for name, text in helps.items():
        assert "exit status:" in text and "  0  " in text and "  2  bad input" in text, name
        for internal in ("issue", "pushcore", "::", ".rs", "crates/", "shared"):
            assert internal not in text.lower(), (name, internal)
    for name in ("simulate", "sense", "observe", "locate"):
        assert "  1  " in helps[name], name
    for name in helps:
        if name not in ("pushsense", "reproduce", "calibrate"):
            assert "--quiet" in helps[name], name


def test_argparse_errors_exit_2(capsys):
    for args in (["frobnicate"], [], ["simulate"], ["reproduce"], ["sense", str(SCENARIO), "--seed", "x"]):
        code, _, err = cli(capsys, *args)
        assert code == 2 and "pushsense: " in err, args


def test_missing_input_files_exit_2(capsys, tmp_path, locate_problem):
    missing = tmp_path / "missing.json"
    for args, field in (
        (["simulate", missing], "scenario"),
        (["sense", missing], "scenario"),
        (["sense", SCENARIO, "--sensor", missing], "sensor"),
        (["sense", SCENARIO, "--calibration", missing], "calibration"),
        (["calibrate", "--sensor", missing], "sensor"),
        (["observe", missing], "problem"),
        (["observe", OBSERVE, "--truth", missing, "--plot", tmp_path / "o.png"], "truth"),
        (["locate", missing], "problem"),
        (["locate", locate_problem, "--table", missing], "table"),
    ):
        code, out, err = cli(capsys, *args)
        assert code == 2 and err.startswith(f"pushsense: {field}: no such file"), (args, err)
        assert out == ""
    assert not (tmp_path / "o.png").exists()


# ---------------------------------------------------------------------------
# Output paths: checked before anything runs
# ---------------------------------------------------------------------------

# command, arguments before the output options, the function that must not run
RUNS = {
    "simulate": (lambda lp: ["simulate", SCENARIO], ("pushsense.simulate", "simulate")),
    "sense": (lambda lp: ["sense", SCENARIO], ("pushsense.sensor", "sense")),
    "calibrate": (lambda lp: ["calibrate"], ("pushsense.sensor", "calibrate")),
    "observe": (lambda lp: ["observe", OBSERVE], ("pushsense.observe", "observe")),
    "locate": (lambda lp: ["locate", lp], ("pushsense.locate", "locate")),
    "reproduce table1": (lambda lp: ["reproduce", "table1", "--tests", "1"], ("pushsense.reproduce_gho", "reproduce")),
    "reproduce table2": (lambda lp: ["reproduce", "table2", "--tests", "1"], ("pushsense.reproduce_gho", "reproduce")),
    "reproduce table3": (lambda lp: ["reproduce", "table3", "--tests", "1"], ("pushsense.reproduce", "table3")),
    "reproduce noise": (
        lambda lp: ["reproduce", "noise", "--tests", "1"],
        ("pushsense.reproduce_noise", "noise_study"),
    ),
}
DATA = {"simulate": ".csv", "sense": ".npz"}  # the others write JSON only
HAS_PLOT = ("simulate", "sense", "observe", "reproduce noise")


@pytest.mark.parametrize("name", list(RUNS))
def test_bad_output_suffix_exits_2_before_running(name, capsys, tmp_path, locate_problem, forbid):
    base, target = RUNS[name]
    forbid(*target)
    bad = tmp_path / "out.txt"
    code, out, err = cli(capsys, *base(locate_problem), "-o", bad)
    assert code == 2 and err.startswith("pushsense: output: unknown suffix '.txt'"), err
    assert ".json" in err and out == "" and not bad.exists()
    if name in DATA:  # the other data formats are accepted by the check
        assert ".csv" in err and ".npz" in err
    else:
        assert ".csv" not in err
        code, _, err = cli(capsys, *base(locate_problem), "-o", tmp_path / "out.csv")
        assert code == 2 and "unknown suffix '.csv'" in err
    if name in HAS_PLOT:
        plot = tmp_path / "plot.jpg"
        code, out, err = cli(capsys, *base(locate_problem), "-o", tmp_path / "o.json", "--plot", plot)
        assert code == 2 and err.startswith("pushsense: plot: unknown suffix '.jpg'") and ".png" in err
        assert not (tmp_path / "o.json").exists() and not plot.exists()


@pytest.mark.parametrize("name", list(RUNS))
def test_missing_output_directory_exits_2_before_running(name, capsys, tmp_path, locate_problem, forbid):
    base, target = RUNS[name]
    forbid(*target)
    missing = tmp_path / "out"
    code, out, err = cli(capsys, *base(locate_problem), "-o", missing / "x.json")
    assert code == 2 and err.strip() == f"pushsense: output: directory {missing}/ does not exist", err
    assert out == "" and not missing.exists()
    if name in HAS_PLOT:
        ok = tmp_path / "o.json"
        code, out, err = cli(capsys, *base(locate_problem), "-o", ok, "--plot", missing / "p.png")
        assert code == 2 and err.strip() == f"pushsense: plot: directory {missing}/ does not exist"
        assert not ok.exists()


def test_output_that_is_a_directory_exits_2(capsys, tmp_path, forbid):
    forbid("pushsense.simulate", "simulate")
    d = tmp_path / "d.json"
    d.mkdir()
    code, _, err = cli(capsys, "simulate", SCENARIO, "-o", d)
    assert code == 2 and "is a directory" in err


def test_locate_build_table_path_checked_before_running(capsys, tmp_path, locate_problem, forbid):
    forbid("pushsense.locate", "build_locate_table")
    forbid("pushsense.locate", "locate")
    code, _, err = cli(capsys, "locate", locate_problem, "--build-table", tmp_path / "t.toml")
    assert code == 2 and err.startswith("pushsense: build-table: unknown suffix '.toml'")
    code, _, err = cli(capsys, "locate", locate_problem, "--build-table", tmp_path / "no" / "t.json")
    assert code == 2 and err.strip() == f"pushsense: build-table: directory {tmp_path / 'no'}/ does not exist"


# ---------------------------------------------------------------------------
# simulate
# ---------------------------------------------------------------------------


def test_simulate_ok_summary_and_quiet(capsys, tmp_path):
    code, out, err = cli(capsys, "simulate", SCENARIO)
    assert code == 0 and len(json.loads(out)["t"]) == 81
    (line,) = summary_lines(err, "simulate")
    assert line.startswith("pushsense simulate: status 0 (") and line.endswith(
        "; events: end@0.8; 81 samples; wrote stdout"
    )
    o, png = tmp_path / "push.json", tmp_path / "push.png"
    code, out, err = cli(capsys, "simulate", SCENARIO, "-o", o, "--plot", png)
    assert code == 0 and out == "" and o.is_file() and png.stat().st_size > 1000
    assert err.strip().endswith(f"wrote {o}, {png}")
    code, out, err = cli(capsys, "simulate", SCENARIO, "--quiet")
    assert code == 0 and err == "" and json.loads(out)["status"] == 0


def test_simulate_bad_input_names_the_field(capsys, tmp_path):
    sc = json.loads(SCENARIO.read_text())
    sc["finger"]["radius"] = -1
    code, out, err = cli(capsys, "simulate", write(tmp_path, "bad.json", sc), "-q")
    assert code == 2 and err.startswith("pushsense: finger.radius: ") and out == ""
    (tmp_path / "broken.json").write_text("{not json")
    code, _, err = cli(capsys, "simulate", tmp_path / "broken.json")
    assert code == 2 and "JSON" in err


def test_simulate_failed_integration_exits_1(capsys, monkeypatch):
    """The push's integration failing (status -1) is exit 1, the trajectory
    still written and the message on stderr, even with --quiet."""
    mod = sys.modules["pushsense.simulate"]
    real = mod.simulate

    def failing(sc, *a, **k):
        tr = real(sc, *a, **k)
        tr.status, tr.message = -1, "the integration failed (for the test)"
        return tr

    monkeypatch.setattr(mod, "simulate", failing)
    code, out, err = cli(capsys, "simulate", SCENARIO, "--quiet")
    assert code == 1 and json.loads(out)["status"] == -1
    assert err.strip() == "pushsense: the integration failed (for the test)"


# ---------------------------------------------------------------------------
# sense, calibrate
# ---------------------------------------------------------------------------


def test_sense_ok_summary_and_quiet(capsys, tmp_path):
    code, out, err = cli(capsys, "sense", SCENARIO)
    d = json.loads(out)
    assert code == 0 and set(d) == {"t", "u", "valid", "u_true", "measurement", "noise"}
    (line,) = summary_lines(err, "sense")
    n, n_valid = len(d["t"]), sum(d["valid"])
    assert f"{n} samples, {n_valid} valid (" in line and "%)" in line
    csv = tmp_path / "r.csv"
    code, out, err = cli(capsys, "sense", SCENARIO, "--calibration", "nominal", "-o", csv, "--quiet")
    assert code == 0 and out == "" and err == "" and csv.read_text().startswith("t,u,valid,u_true")


def test_sense_bad_input_names_the_field(capsys, tmp_path):
    code, _, err = cli(capsys, "sense", SCENARIO, "--tare", "-1")
    assert code == 2 and err.startswith("pushsense: tare: ")
    params = write(tmp_path, "p.json", {"sample_rate": -1})
    code, _, err = cli(capsys, "sense", SCENARIO, "--sensor", params)
    assert code == 2 and err.startswith("pushsense: sensor.sample_rate: ")


def test_sense_failed_integration_exits_1(capsys, monkeypatch):
    import pushsense.sensor.readings as readings

    real = readings.simulate

    def failing(sc, *a, **k):
        tr = real(sc, *a, **k)
        tr.status, tr.message = -1, "the integration failed (for the test)"
        return tr

    monkeypatch.setattr(readings, "simulate", failing)
    code, out, err = cli(capsys, "sense", SCENARIO, "--calibration", "nominal")
    assert code == 1 and json.loads(out)["t"]
    assert "pushsense: the integration failed (for the test)" in err.splitlines()
    (line,) = summary_lines(err, "sense")
    assert "status -1" in line


def test_calibrate_ok_then_used_by_sense(capsys, tmp_path):
    cal = tmp_path / "cal.json"
    code, out, err = cli(capsys, "calibrate", "--seed", "1", "-o", cal)
    assert code == 0 and out == "" and json.loads(cal.read_text())["matrix"]
    (line,) = summary_lines(err, "calibrate")
    assert "calibrated" in line and line.endswith(f"wrote {cal}")
    code, out, err = cli(capsys, "calibrate", "--quiet")
    assert code == 0 and err == "" and "matrix" in json.loads(out)
    code, _, err = cli(capsys, "sense", SCENARIO, "--calibration", cal, "-q")
    assert code == 0 and err == ""


def test_calibrate_bad_input_names_the_field(capsys, tmp_path):
    code, out, err = cli(capsys, "calibrate", "--sensor", write(tmp_path, "p.json", {"sample_rate": -1}))
    assert code == 2 and err.startswith("pushsense: sensor.sample_rate: ") and out == ""


# ---------------------------------------------------------------------------
# observe
# ---------------------------------------------------------------------------


def test_observe_ok_summary_and_quiet(capsys, tmp_path):
    code, out, err = cli(capsys, "observe", OBSERVE)
    d = json.loads(out)
    assert code == 0 and d["final"]["converged"]
    (line,) = summary_lines(err, "observe")
    assert line.startswith(f"pushsense observe: converged, final edge {d['final']['edge']}, s ")
    o, png = tmp_path / "o.json", tmp_path / "o.png"
    code, out, err = cli(capsys, "observe", OBSERVE, "-o", o, "--plot", png, "--truth", OBSERVE_TRUTH, "--quiet")
    assert code == 0 and out == "" and err == "" and o.is_file() and png.stat().st_size > 1000


def test_observe_not_converged_exits_1(capsys, tmp_path):
    """0.3 s of readings, no correction (zeta 0) from a wrong initial
    estimate: the estimate does not converge."""
    prob = json.loads(OBSERVE.read_text())
    keep = [i for i, t in enumerate(prob["readings"]["t"]) if t <= 0.3]
    prob["readings"] = {k: [prob["readings"][k][i] for i in keep] for k in ("t", "u")}
    prob["observer"] = {"zeta": 0}
    prob["initial_estimate"] = {"s": 0.01, "omega": 0.0, "v_t": 0.0}
    p = write(tmp_path, "nc.json", prob)
    assert not ps.observe(p).converged
    o = tmp_path / "o.json"
    code, out, err = cli(capsys, "observe", p, "-o", o)
    assert code == 1 and not json.loads(o.read_text())["final"]["converged"]
    assert err.splitlines()[0].startswith("pushsense: the estimate did not converge")
    (line,) = summary_lines(err, "observe")
    assert line.startswith("pushsense observe: did not converge, final edge 3")
    code, _, err = cli(capsys, "observe", p, "--quiet")
    assert code == 1 and err.startswith("pushsense: the estimate did not converge")
    assert not summary_lines(err, "observe")


def test_observe_bad_input_names_the_field(capsys, tmp_path):
    prob = json.loads(OBSERVE.read_text())
    prob["readings"]["u"] = prob["readings"]["u"][:-1]
    code, out, err = cli(capsys, "observe", write(tmp_path, "bad.json", prob))
    assert code == 2 and err.startswith("pushsense: readings") and out == ""
    prob = json.loads(OBSERVE.read_text())
    prob["observer"] = {"zeta": -1}
    code, _, err = cli(capsys, "observe", write(tmp_path, "bad2.json", prob))
    assert code == 2 and "zeta" in err


# ---------------------------------------------------------------------------
# locate
# ---------------------------------------------------------------------------


def test_locate_ok_summary_and_quiet(capsys, tmp_path, locate_problem):
    code, out, err = cli(capsys, "locate", locate_problem)
    d = json.loads(out)
    assert code == 0 and d["success"] and d["candidates"][0]["edge"] == 0
    (line,) = summary_lines(err, "locate")
    assert line.startswith("pushsense locate: best edge 0, s 0.004 m") and "not ambiguous" in line
    o, table = tmp_path / "o.json", tmp_path / "t.json"
    code, out, err = cli(capsys, "locate", locate_problem, "--build-table", table, "--resolution", "30", "-o", o, "-q")
    assert code == 0 and out == "" and err == "" and table.is_file()
    assert json.loads(o.read_text())["method"] == "table"


def test_locate_nothing_explains_the_readings_exits_1(capsys, tmp_path, locate_problem):
    """The finger pulling away: no initial contact reproduces the readings."""
    prob = json.loads(locate_problem.read_text())
    prob["finger_motion"] = [{"duration": 0.8, "acceleration": [0.0, -0.25]}]
    p = write(tmp_path, "away.json", prob)
    code, out, err = cli(capsys, "locate", p)
    assert code == 1 and json.loads(out)["candidates"] == []
    assert err.splitlines()[0].startswith("pushsense: no feasible initial contact")
    (line,) = summary_lines(err, "locate")
    assert "no pose explains the readings" in line
    code, _, err = cli(capsys, "locate", p, "--quiet")
    assert code == 1 and err.startswith("pushsense: no feasible") and not summary_lines(err, "locate")


def test_locate_bad_input_names_the_field(capsys, tmp_path, locate_problem):
    prob = json.loads(locate_problem.read_text())
    prob["readings"][0]["t"] = -1
    code, out, err = cli(capsys, "locate", write(tmp_path, "bad.json", prob))
    assert code == 2 and err.startswith("pushsense: readings[0].t") and out == ""
    code, _, err = cli(capsys, "locate", locate_problem, "--guesses", "0")
    assert code == 2 and "guesses" in err


# ---------------------------------------------------------------------------
# reproduce
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("study", ["table1", "table2"])
def test_reproduce_gho_tables(study, capsys, tmp_path):
    o = tmp_path / "t.json"
    code, out, err = cli(capsys, "reproduce", study, "--tests", "1", "-o", o)
    assert code == 0 and "| type |" in out and json.loads(o.read_text())["tests_per_row"] == 1
    (line,) = summary_lines(err, f"reproduce {study}")
    assert line.count("/1 (") == 4 and line.endswith(f"wrote {o}")
    assert "[###" in err  # the progress bars
    code, out, err = cli(capsys, "reproduce", study, "--tests", "1", "--quiet")
    assert code == 0 and "| type |" in out and err == ""


def test_reproduce_table3(capsys, tmp_path):
    o = tmp_path / "t3.json"
    code, out, err = cli(capsys, "reproduce", "table3", "--tests", "2", "--rows", "ellipse-ellipse", "-o", o)
    assert code == 0 and "ellipse" in out and json.loads(o.read_text())["rows"][0]["tests"] == 2
    (line,) = summary_lines(err, "reproduce table3")
    assert "ellipse-ellipse " in line and "/2 (" in line
    code, out, err = cli(capsys, "reproduce", "table3", "--tests", "1", "--rows", "line-ellipse", "-q")
    assert code == 0 and "line" in out and err == ""


def test_reproduce_noise(capsys, tmp_path):
    args = ["reproduce", "noise", "--tests", "1", "--observers", "gho", "--gho-rows", "rolling-0"]
    args += ["--noises", "0", "--biases"]
    o = tmp_path / "n.json"
    code, out, err = cli(capsys, *args, "-o", o)
    assert code == 0 and "Target" in out and o.is_file()
    (line,) = summary_lines(err, "reproduce noise")
    assert "gho pooled: sigma 0 bias 0 deg " in line
    code, out, err = cli(capsys, *args, "--quiet")
    assert code == 0 and err == ""


@pytest.mark.parametrize(
    "args, field",
    [
        (["table1", "--tests", "0"], "tests"),
        (["table2", "--seed", "-1"], "seed"),
        (["table3", "--tests", "0"], "tests"),
        (["table3", "--tests", "1", "--rows", "nope"], "rows"),
        (["table3", "--tests", "1", "--noise", "-1"], "noise"),
        (["noise", "--tests", "0"], "tests"),
        (["noise", "--tests", "1", "--observers", "nope"], "observers"),
    ],
)
def test_reproduce_bad_input_names_the_field(args, field, capsys):
    code, out, err = cli(capsys, "reproduce", *args, "--quiet")
    assert code == 2 and field in err and "pushsense: " in err, err
    assert "| " not in out
