"""Results share one shape (`pushsense.result.Result`); trajectories round-trip
through every file format; bad input raises `FieldError` naming the field."""

import json
import math

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario
from pushsense import _core
from pushsense.locate import Candidates
from pushsense.result import Result
from pushsense.trajectory import ARRAYS, KINDS, Trajectory

# ---------------------------------------------------------------------------
# One field list
# ---------------------------------------------------------------------------


def test_trajectory_arrays_come_from_the_core():
    assert ARRAYS == _core.TRAJECTORY_ARRAYS
    assert tuple(n for n, _ in _core.TRAJECTORY_COLUMNS) == _core.TRAJECTORY_ARRAYS
    tr = ps.simulate(scenario())
    d = _core.simulate(ps.Scenario(scenario())._core)
    assert [k for k in d if k in KINDS] == list(_core.TRAJECTORY_ARRAYS)
    assert set(Trajectory.__annotations__) == set(ARRAYS)
    for k in ARRAYS:
        a = getattr(tr, k)
        assert len(a) == len(tr)
        want = {"float": np.floating, "int": np.integer, "str": np.str_}[KINDS[k]]
        assert np.issubdtype(a.dtype, want), k


# ---------------------------------------------------------------------------
# One base for results
# ---------------------------------------------------------------------------


def test_trajectory_and_sense_result_are_results():
    tr = ps.simulate(scenario())
    assert isinstance(tr, Result) and tr.status == 0 and tr.success
    assert tr.summary().startswith("Trajectory: status 0 (ok)")
    r = ps.sense(scenario(), seed=1)
    assert isinstance(r, Result) and r.status == 0 and r.success and isinstance(r.message, str)
    assert r.summary().startswith("SenseResult: status 0")


def _located(success, ambiguous=False, message="m"):
    return {
        "candidates": [],
        "ambiguous": ambiguous,
        "success": success,
        "message": message,
        "accept": 1e-8,
        "method": "shooting",
        "stats": {},
    }


def test_candidates_status_success_message():
    ok = Candidates(_located(True, message="one pose"), {})
    assert isinstance(ok, Result) and isinstance(ok, list)
    assert ok.status == 0 and ok.success and ok.message == "one pose"
    none = Candidates(_located(False, message="no feasible initial contact"), {})
    assert none.status == 1 and not none.success
    assert none.summary() == "Candidates: status 1 (failed): no feasible initial contact"
    d = none.to_dict()
    assert d["status"] == 1 and d["success"] is False and d["message"] == "no feasible initial contact"
    assert Candidates(_located(True, ambiguous=True), {}).ambiguous


def test_located_candidates_carry_a_status():
    hexagon = [
        [r * math.cos(2 * math.pi * k / 6 + 0.2), r * math.sin(2 * math.pi * k / 6 + 0.2)]
        for k, r in enumerate([0.03, 0.034, 0.028, 0.036, 0.03, 0.026])
    ]
    prob = scenario(
        object={"type": "polygon", "vertices": hexagon, "mass": 0.1},
        contact={"u": math.pi / 2},
        finger_motion=[{"duration": 0.8, "acceleration": [0.0, -0.25]}],
        readings=[{"t": 0.4, "u": 1.6}],
    )
    cands = ps.locate(prob, parallel=False)
    assert cands.status == 1 and not cands.success and len(cands) == 0
    assert json.loads(cands.to_json())["status"] == 1


# ---------------------------------------------------------------------------
# FieldError names the field
# ---------------------------------------------------------------------------


def _field(excinfo):
    assert isinstance(excinfo.value, ps.FieldError) and isinstance(excinfo.value, ValueError)
    return excinfo.value.field


@pytest.mark.parametrize(
    "changes,field",
    [
        ({"finger": {"type": "disk", "radius": -0.01}}, "finger.radius"),
        ({"support_friction": "lots"}, "support_friction"),
        ({"contact": {"edge": 9, "s": 0.004, "u": 1.0}}, "contact.edge"),
        ({"colour": "red"}, "colour"),
        ({"finger_motion": [{"duration": 0.8, "acceleration": [0.0, None]}]}, "finger_motion[0].acceleration[1]"),
        ({"duration": object()}, "duration"),
        ({"finger": {1: "disk"}}, "finger"),
    ],
)
def test_bad_scenario_field(changes, field):
    with pytest.raises(ps.FieldError) as e:
        ps.simulate(scenario(**changes))
    assert _field(e) == field and str(e.value).startswith(field + ": ")


@pytest.mark.parametrize(
    "obj,field",
    [
        ({"type": "polygon", "vertices": [[0, 0], [1, 0]]}, "object.vertices"),
        ({"type": "ellipse", "a": -1, "b": 1}, "object.a"),
        ({"type": "ellipse", "a": 1}, "object.b"),
        ({"type": "square"}, "object.type"),
        ({"type": "ellipse", "a": 1, "b": 1, "colour": 2}, "object.colour"),
        ([1, 2], "object"),
    ],
)
def test_bad_object_field(obj, field):
    with pytest.raises(ps.FieldError) as e:
        ps.object_properties(obj)
    assert _field(e) == field
    with pytest.raises(ps.FieldError) as e:
        ps.friction_integrals(obj, [1.0, 0.0], 0.0)
    assert _field(e) == field
    with pytest.raises(ps.FieldError) as e:
        ps.simulate(scenario(object=obj))
    assert _field(e) == field


@pytest.mark.parametrize(
    "v,omega,field",
    [
        ([1.0, 0.0, 0.0], 0.0, "v"),
        ([1.0], 0.0, "v"),
        ("fast", 0.0, "v"),
        ([1.0, float("nan")], 0.0, "v[1]"),
        ([1.0, 0.0], float("inf"), "omega"),
        ([1.0, 0.0], None, "omega"),
        ([1.0, 0.0], [1.0], "omega"),
        (np.array([1.0, 0.0, 2.0]), 0.0, "v"),
    ],
)
def test_bad_friction_integrals_inputs(v, omega, field):
    obj = {"type": "polygon", "vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]}
    with pytest.raises(ps.FieldError) as e:
        ps.friction_integrals(obj, v, omega)
    assert _field(e) == field


def test_friction_integrals_take_numpy_inputs():
    obj = {"type": "ellipse", "a": 0.05, "b": 0.03}
    i1, i2 = ps.friction_integrals(obj, np.array([0.1, 0.2]), np.float64(0.5))
    j1, j2 = ps.friction_integrals(obj, [0.1, 0.2], 0.5)
    np.testing.assert_array_equal(i1, j1)
    assert i2 == j2


# ---------------------------------------------------------------------------
# Files: save and load
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def traj():
    # A run that ends in an event, so that events, status and message matter.
    fm = [{"duration": 0.4, "acceleration": [0.0, 0.25]}, {"duration": 0.4, "acceleration": [0.0, -1.0]}]
    tr = ps.simulate(scenario(finger_motion=fm, contact_friction=0.3, stop_on=["contact_break"]))
    # The finger brakes to its turn at 0.5 s with the object against it: both
    # stop together and the contact lets go there.
    assert tr.status == 1 and [e["kind"] for e in tr.events] == ["contact_break"] and len(tr) > 10
    return tr


def assert_same(a, b):
    for k in ARRAYS:
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
        assert getattr(a, k).dtype.kind == getattr(b, k).dtype.kind, k
    assert (a.events, a.status, a.message, a.warnings, a.stats) == (b.events, b.status, b.message, b.warnings, b.stats)


@pytest.mark.parametrize("suffix", ["json", "csv", "npz"])
def test_round_trip(tmp_path, traj, suffix):
    p = tmp_path / f"x.{suffix}"
    traj.save(p)
    assert_same(Trajectory.load(p), traj)


def test_csv_is_plain_with_a_sidecar(tmp_path, traj):
    p = tmp_path / "x.csv"
    traj.save(p)
    lines = p.read_text().splitlines()
    assert lines[0].split(",") == list(ARRAYS) and len(lines) == len(traj) + 1
    meta = json.loads((tmp_path / "x.meta.json").read_text())
    assert meta == {
        "events": traj.events,
        "status": traj.status,
        "message": traj.message,
        "warnings": traj.warnings,
        "stats": traj.stats,
    }
    z = np.genfromtxt(p, names=True, delimiter=",", dtype=None, encoding=None)
    assert z.dtype.names == ARRAYS
    np.testing.assert_array_equal(z["t"], traj.t)
    np.testing.assert_array_equal(z["u"], traj.u)
    np.testing.assert_array_equal(z["edge"], traj.edge)
    assert list(z["mode"]) == list(traj.mode)


def test_csv_reads_with_pandas(tmp_path, traj):
    pd = pytest.importorskip("pandas")
    p = tmp_path / "x.csv"
    traj.save(p)
    df = pd.read_csv(p)
    assert tuple(df.columns) == ARRAYS and len(df) == len(traj)
    np.testing.assert_array_equal(df["u"].to_numpy(), traj.u)
    assert list(df["mode"]) == list(traj.mode)


def test_csv_without_its_sidecar(tmp_path, traj):
    p = tmp_path / "x.csv"
    traj.save(p)
    (tmp_path / "x.meta.json").unlink()
    back = Trajectory.load(p)
    for k in ARRAYS:
        np.testing.assert_array_equal(getattr(back, k), getattr(traj, k))
    assert back.events == [] and back.status == 0 and "x.meta.json" in back.warnings[0]


def test_csv_of_the_earlier_layout(tmp_path, traj):
    # A leading `# {json}` line carried the metadata.
    p = tmp_path / "x.csv"
    traj.save(p)
    (tmp_path / "x.meta.json").unlink()
    head = {"events": traj.events, "status": traj.status, "message": traj.message, "warnings": traj.warnings}
    p.write_text("# " + json.dumps(head) + "\n" + p.read_text())
    back = Trajectory.load(p)
    assert back.events == traj.events and back.status == traj.status and back.message == traj.message


BAD_FILES = [
    ("x.json", "{not json"),
    ("x.json", "[1, 2]"),
    ("x.json", '{"t": [0.0], "status": 0, "message": ""}'),
    ("x.json", b"\xff\xfe\x00garbage"),
    ("x.csv", ""),
    ("x.csv", "t,u\n0.0,1.0\n"),
    ("x.csv", ",".join(ARRAYS) + "\n1,2\n"),
    ("x.npz", b"not a zip at all"),
    ("x.npz", b"PK\x03\x04truncated"),
]


@pytest.mark.parametrize("name,content", BAD_FILES)
def test_bad_files_raise_field_error_naming_the_path(tmp_path, name, content):
    p = tmp_path / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content)
    with pytest.raises(ps.FieldError) as e:
        Trajectory.load(p)
    assert str(p) in str(e.value)


def test_bad_sidecar_and_bad_values(tmp_path, traj):
    p = tmp_path / "x.csv"
    traj.save(p)
    (tmp_path / "x.meta.json").write_text("{broken")
    with pytest.raises(ps.FieldError, match="x.meta.json"):
        Trajectory.load(p)
    traj.save(p)
    p.write_text(p.read_text().replace("\n0.0,", "\nzero,", 1))
    with pytest.raises(ps.FieldError, match=str(p)):
        Trajectory.load(p)
    d = traj.to_dict()
    d["u"] = d["u"][:-1]
    j = tmp_path / "y.json"
    j.write_text(json.dumps(d))
    with pytest.raises(ps.FieldError) as e:
        Trajectory.load(j)
    assert e.value.field == "trajectory.u"
    np.save(tmp_path / "a.npy", np.zeros(3))
    (tmp_path / "a.npy").rename(tmp_path / "a.npz")
    with pytest.raises(ps.FieldError, match="a.npz"):
        Trajectory.load(tmp_path / "a.npz")
    with pytest.raises(ps.FieldError, match="no such file"):
        Trajectory.load(tmp_path / "missing.json")
    with pytest.raises(ps.FieldError) as e:
        traj.save(tmp_path / "x.txt")
    assert e.value.field == "output"


def test_batch_setup_failure_names_the_scenario_and_field():
    bad = scenario(finger={"type": "disk", "radius": 0.04})
    bad["object"]["vertices"] = [
        [0, 0],
        [0.08, 0],
        [0.08, 0.06],
        [0.07, 0.06],
        [0.07, 0.01],
        [0.01, 0.01],
        [0.01, 0.06],
    ]
    bad["object"]["vertices"].append([0, 0.06])
    bad["contact"] = {"edge": 4, "s": 0.0, "u": -math.pi / 2}
    with pytest.raises(ps.FieldError) as e:
        ps.simulate(bad)
    field = e.value.field
    with pytest.raises(ps.FieldError) as e:
        ps.simulate_many([scenario(), bad], parallel=False)
    assert e.value.field == f"scenarios[1].{field}"


def test_bad_problem_field():
    with pytest.raises(ps.FieldError) as e:
        ps.locate(42)
    assert e.value.field == "problem"
    with pytest.raises(ps.FieldError) as e:
        ps.locate(scenario(contact={"u": 1.0}))
    assert e.value.field == "readings"
