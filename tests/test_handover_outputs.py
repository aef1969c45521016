"""What a push with hand-overs gives the user: the trajectory's `feature`
and `vertex` columns and NaN in `s`/`u` through every file format, the
events' new fields, the plot of `pushsense simulate`, and its summary line.

The round trips run on a hand-made trajectory with the contract's columns
(edge, corner, free, regained, flush; NaN where the contract puts it), so
they test the files, not the simulator; the rest simulates pushes through
hand-overs."""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario
from pushsense import trajectory as trajectory_module
from pushsense.cli.simulate import event_list, event_time
from test_contract import run_cli

ROOT = pathlib.Path(__file__).parent.parent
EXAMPLES = ROOT / "examples"

#: The contract's columns and kinds, in its order.
CONTRACT = (
    ("t", "float"),
    ("u", "float"),
    ("s", "float"),
    ("edge", "int"),
    ("vertex", "int"),
    ("feature", "str"),
    ("x", "float"),
    ("y", "float"),
    ("theta", "float"),
    ("vx", "float"),
    ("vy", "float"),
    ("omega", "float"),
    ("finger_x", "float"),
    ("finger_y", "float"),
    ("normal_force", "float"),
    ("tangential_force", "float"),
    ("mode", "str"),
)

#: Disk finger, square: the scene the hand-made trajectory is drawn in.
SQUARE = {
    "finger": {"type": "disk", "radius": 0.01},
    "object": {"type": "polygon", "vertices": [[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]]},
    "support_friction": 0.3,
    "contact": {"edge": 0, "s": 0.01, "u": math.pi / 2},
    "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.25]}],
}


def feature_after(feature: str, index: int) -> dict:
    return {
        "feature": feature,
        "edge": index if feature in ("edge", "flush") else -1,
        "vertex": index if feature == "vertex" else -1,
    }


def handmade() -> tuple[dict, list[dict]]:
    """Columns and events of a 1 s push at 100 Hz: edge 0, corner 1 from
    0.2 s, edge 1 from 0.3 s, free from 0.55 s, caught on edge 1 at 0.71 s,
    flush on edge 1 from 0.9 s."""
    t = np.round(np.arange(101) * 0.01, 12)
    plan = [
        (0.0, "edge", 0),
        (0.2, "vertex", 1),
        (0.3, "edge", 1),
        (0.55, "none", -1),
        (0.71, "edge", 1),
        (0.9, "flush", 1),
    ]
    feature = np.empty(len(t), dtype=object)
    index = np.full(len(t), -1)
    for t0, f, i in plan:
        feature[t >= t0 - 1e-12] = f
        index[t >= t0 - 1e-12] = i
    feature = feature.astype(str)
    cols = {
        "t": t,
        "u": np.where(feature == "none", np.nan, math.pi / 2 + 0.1 * t),
        "s": np.where(feature == "edge", 0.01 * (1 - t), np.nan),
        "edge": np.where(np.isin(feature, ["edge", "flush"]), index, -1),
        "vertex": np.where(feature == "vertex", index, -1),
        "feature": feature,
        "x": 0.001 * t,
        "y": 0.03 + 0.1 * t**2,
        "theta": 0.3 * t,
        "vx": 0.001 + 0 * t,
        "vy": 0.2 * t,
        "omega": 0.3 + 0 * t,
        "finger_x": 0 * t,
        "finger_y": 0.125 * t**2,
        "normal_force": np.where(feature == "none", 0.0, 0.05),
        "tangential_force": 0 * t,
        "mode": np.array(["frictionless"] * len(t)),
    }
    state = {"x": 0.001, "y": 0.04, "theta": 0.1, "vx": 0.0, "vy": 0.1, "omega": 0.2}
    events = []
    for (_, f0, i0), (t1, f1, i1) in zip(plan, plan[1:]):
        kind = {"vertex": "vertex", "edge": "edge", "none": "contact_break", "flush": "flush"}[f1]
        if f0 == "none":
            kind = "contact"
        ev = {"t": t1, "kind": kind, "from": feature_after(f0, i0), "to": feature_after(f1, i1), **state}
        ev["u"] = math.nan if f1 == "none" else 1.6
        ev["s"] = math.nan if f1 != "edge" else 0.004
        if kind in ("contact", "flush"):
            ev["before"] = {"vx": 0.0, "vy": 0.05, "omega": 0.4}
            ev["impulse"] = 0.0021
        events.append(ev)
    events.append({"t": 1.0, "kind": "end", "from": events[-1]["to"], "to": events[-1]["to"], **state})
    return cols, events


@pytest.fixture
def contract_columns(monkeypatch):
    """The trajectory module with the contract's columns, whatever the core
    in use declares."""
    monkeypatch.setattr(trajectory_module, "ARRAYS", tuple(k for k, _ in CONTRACT))
    monkeypatch.setattr(trajectory_module, "KINDS", dict(CONTRACT))
    cols, events = handmade()
    return ps.Trajectory(cols, events, 0, "the push reached its duration", {"n_rhs": 1}, [])


def same(a: ps.Trajectory, b: ps.Trajectory) -> None:
    for k, _ in CONTRACT:
        x, y = getattr(a, k), getattr(b, k)
        assert x.dtype.kind == y.dtype.kind, k
        np.testing.assert_array_equal(x, y, err_msg=k)  # NaN equals NaN here
    assert a.events == b.events
    assert (a.status, a.message, a.warnings, a.stats) == (b.status, b.message, b.warnings, b.stats)


@pytest.mark.parametrize("suffix", ["json", "csv", "npz"])
def test_round_trip_with_nan_and_string_columns(tmp_path, contract_columns, suffix):
    tr = contract_columns
    assert np.isnan(tr.u).sum() == 16 and np.isnan(tr.s).sum() > 30
    p = tmp_path / f"push.{suffix}"
    tr.save(p)
    back = ps.Trajectory.load(p)
    same(back, tr)
    assert back.feature.dtype.kind == "U" and back.vertex.dtype.kind == "i"
    assert list(dict.fromkeys(back.feature)) == ["edge", "vertex", "none", "flush"]
    assert set(back.vertex[back.feature == "vertex"]) == {1} and (back.vertex[back.feature != "vertex"] == -1).all()
    # NaN in the events survives too, and the nested fields come back as they were.
    ev = back.events[2]
    assert ev["kind"] == "contact_break" and math.isnan(ev["u"]) and ev["to"]["feature"] == "none"
    assert back.events[3]["before"] == {"vx": 0.0, "vy": 0.05, "omega": 0.4} and back.events[3]["impulse"] == 0.0021


def test_csv_spells_nan_and_features_plainly(tmp_path, contract_columns):
    p = tmp_path / "push.csv"
    contract_columns.save(p)
    lines = p.read_text().splitlines()
    header = lines[0].split(",")
    assert header == [k for k, _ in CONTRACT]
    row = dict(zip(header, lines[1 + 60].split(",")))  # t = 0.6: free
    assert row["feature"] == "none" and row["u"] == "nan" and row["s"] == "nan" and row["vertex"] == "-1"
    z = np.genfromtxt(p, names=True, delimiter=",", dtype=None, encoding=None)
    np.testing.assert_array_equal(z["u"], contract_columns.u)
    assert list(z["feature"]) == list(contract_columns.feature)


def test_events_are_json_able_as_they_are(contract_columns):
    tr = contract_columns
    text = json.dumps(tr.events)
    assert ps.Trajectory(tr.to_dict(), json.loads(text), 0, "").events == tr.events
    d = json.loads(tr.to_json())
    assert d["feature"][60] == "none" and math.isnan(d["u"][60]) and d["vertex"][25] == 1
    # Tuples and numpy scalars from a caller become what a file gives back.
    ev = {"t": np.float64(0.5), "kind": "vertex", "from": ("a",), "s": np.float64("nan")}
    (got,) = ps.Trajectory(tr.to_dict(), [ev], 0, "").events
    assert got == {"t": 0.5, "kind": "vertex", "from": ["a"], "s": trajectory_module.NAN}
    assert type(got["t"]) is float


def test_file_of_the_earlier_layout_is_on_an_edge_throughout(tmp_path, contract_columns):
    d = contract_columns.to_dict()
    for k in ("feature", "vertex"):
        del d[k]
    p = tmp_path / "old.json"
    p.write_text(json.dumps(d))
    back = ps.Trajectory.load(p)
    assert (back.feature == "edge").all() and (back.vertex == -1).all()
    del d["edge"]
    p.write_text(json.dumps(d))
    with pytest.raises(ps.FieldError) as e:
        ps.Trajectory.load(p)
    assert e.value.field == "trajectory.edge"


def test_file_without_the_second_contact_columns_has_none(tmp_path):
    """A file written before two-point contacts were followed reads with no
    second contact anywhere; a file with only part of them is refused."""
    traj = ps.simulate(ROOT / "examples" / "wedge_corner.json")
    assert (traj.second_feature != "none").any()
    d = traj.to_dict()
    second = [k for k in d if k.startswith("second_")]
    assert len(second) == 7
    for k in second:
        del d[k]
    p = tmp_path / "old.json"
    p.write_text(json.dumps(d))
    back = ps.Trajectory.load(p)
    assert (back.second_feature == "none").all() and np.isnan(back.second_u).all()
    assert (back.second_normal_force == 0).all() and (back.second_mode == "frictionless").all()
    np.testing.assert_array_equal(back.u, traj.u)
    d = traj.to_dict()
    del d["second_u"]
    p.write_text(json.dumps(d))
    with pytest.raises(ps.FieldError) as e:
        ps.Trajectory.load(p)
    assert e.value.field == "trajectory.second_u"


def test_plot_of_a_handmade_push_with_every_feature(tmp_path, contract_columns):
    from pushsense.plot import feature_spans, plot_trajectory

    spans = feature_spans(contract_columns)
    assert [(round(a, 3), f, i) for a, _, f, i in spans] == [
        (0.0, "edge", 0),
        (0.2, "vertex", 1),
        (0.3, "edge", 1),
        (0.55, "none", -1),
        (0.71, "edge", 1),
        (0.9, "flush", 1),
    ]
    png = tmp_path / "p.png"
    plot_trajectory(contract_columns, ps.Scenario(SQUARE), png)
    assert png.stat().st_size > 20000


def test_event_list_in_order_with_times():
    evs = [
        {"t": 0.2134, "kind": "vertex"},
        {"t": 0.301, "kind": "edge"},
        {"t": 0.55, "kind": "contact_break"},
        {"t": 0.71, "kind": "contact"},
        {"t": 2.0, "kind": "end"},
    ]
    assert event_list(evs) == "vertex@0.213, edge@0.301, contact_break@0.55, contact@0.71, end@2.0"
    assert event_list([]) == "none"
    assert [event_time(t) for t in (0.0, 0.0004, 1.0, 0.1)] == ["0.0", "0.0004", "1.0", "0.1"]
    many = [{"t": 0.1 * i, "kind": "vertex" if i % 2 else "edge"} for i in range(1, 21)] + [{"t": 2.5, "kind": "end"}]
    text = event_list(many)
    assert text.startswith("vertex@0.1, edge@0.2, ") and text.endswith(", vertex@1.9, edge@2.0, end@2.5")
    assert "+10 more (vertex x5, edge x5)" in text and text.count("@") == 11


# ---------------------------------------------------------------------------
# Pushes through hand-overs (the simulator that follows them)
# ---------------------------------------------------------------------------

FLAT_BOX = EXAMPLES / "flat_pusher_box.json"
ROLLING = EXAMPLES / "corner_roll.json"


@pytest.mark.parametrize("path", [FLAT_BOX, ROLLING], ids=lambda p: p.name)
def test_simulate_summary_lists_the_events_in_order(tmp_path, path):
    out, png = tmp_path / "push.npz", tmp_path / "push.png"
    r = run_cli("simulate", str(path), "-o", str(out), "--plot", str(png))
    assert r.returncode == 0, r.stderr
    tr = ps.Trajectory.load(out)
    kinds = [e["kind"] for e in tr.events]
    assert len({"vertex", "edge", "flush"} & set(kinds)) >= 1 and kinds[-1] == "end"
    (line,) = [ln for ln in r.stderr.splitlines() if ln.startswith("pushsense simulate: ")]
    listed = line.split("; events: ", 1)[1].split("; ")[0]
    assert listed == event_list(tr.events)
    assert [item.split("@")[0] for item in listed.split(", ")] == kinds
    assert line.endswith(f"; {len(tr)} samples; wrote {out}, {png}")
    assert png.stat().st_size > 20000
    # The hand-overs are in the columns: more than one feature, NaN where the contract puts it.
    assert len(set(tr.feature)) >= 2
    assert np.isnan(tr.s[tr.feature != "edge"]).all() and np.isfinite(tr.s[tr.feature == "edge"]).all()
    assert np.isfinite(tr.u[tr.feature != "none"]).all()


def test_flat_pusher_lands_flush_and_rolling_turns_a_corner():
    box = ps.simulate(FLAT_BOX)
    assert box.status == 0 and box.feature[0] == "vertex" and box.feature[-1] == "flush", box.message
    assert "flush" in [e["kind"] for e in box.events]
    roll = ps.simulate(ROLLING)
    assert roll.status == 0, roll.message
    runs = [f for i, f in enumerate(roll.feature) if i == 0 or f != roll.feature[i - 1]]
    assert runs[:3] == ["edge", "vertex", "edge"] and "rolling" in set(roll.mode)


#: A push that brakes harder than friction can stop the object (the
#: quadrilateral of conftest, finger friction 0.3): contact lost at 0.5 s.
BRAKING = scenario(
    contact_friction=0.3,
    finger_motion=[
        {"duration": 0.4, "acceleration": [0.0, 0.25]},
        {"duration": 0.4, "acceleration": [0.0, -1.0]},
    ],
)


@pytest.mark.parametrize("push", [ROLLING, BRAKING], ids=["corner_roll", "braking"])
def test_round_trip_of_a_simulated_push_with_hand_overs(tmp_path, push):
    tr = ps.simulate(push)
    assert tr.status == 0 and len(set(tr.feature)) >= 2, tr.message
    if push is BRAKING:
        assert "contact_break" in [e["kind"] for e in tr.events] and np.isnan(tr.u).any()
        assert (tr.feature[np.isnan(tr.u)] == "none").all() and (tr.normal_force[tr.feature == "none"] == 0).all()
    for suffix in ("json", "csv", "npz"):
        p = tmp_path / f"push.{suffix}"
        tr.save(p)
        same(ps.Trajectory.load(p), tr)
