"""The public contract: names, shapes, units, errors, the command."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario

ARRAYS = [
    "t",
    "u",
    "s",
    "edge",
    "vertex",
    "feature",
    "x",
    "y",
    "theta",
    "vx",
    "vy",
    "omega",
    "finger_x",
    "finger_y",
    "normal_force",
    "tangential_force",
    "mode",
]


def test_trajectory_has_every_array_and_the_sample_grid(base):
    tr = ps.simulate(base)
    for k in ARRAYS:
        assert len(getattr(tr, k)) == 81, k
    np.testing.assert_allclose(tr.t, np.arange(81) / 100, atol=1e-15)
    assert tr.status == 0 and tr.success and tr.events[-1]["kind"] == "end"
    assert set(tr.mode) == {"frictionless"}
    assert np.all(tr.edge == 0)
    assert np.all(np.isfinite(np.c_[tr.u, tr.s, tr.x, tr.y, tr.theta, tr.vx, tr.vy, tr.omega, tr.normal_force]))
    # The finger starts at the origin and follows its prescribed motion.
    np.testing.assert_allclose(tr.finger_y, 0.5 * 0.25 * tr.t**2, atol=1e-15)
    assert tr.u[0] == pytest.approx(math.pi / 2) and tr.s[0] == pytest.approx(0.004)


def test_accepts_dict_path_toml_and_scenario(tmp_path, base):
    p = tmp_path / "sc.json"
    p.write_text(json.dumps(base))
    a = ps.simulate(base)
    b = ps.simulate(str(p))
    c = ps.simulate(ps.Scenario(base))
    toml = ps.simulate(os.path.join(os.path.dirname(__file__), "..", "examples", "line_ellipse.toml"))
    assert toml.success
    for k in ("u", "s", "theta"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
        np.testing.assert_array_equal(getattr(a, k), getattr(c, k))


def test_sample_count_follows_rate_and_duration():
    tr = ps.simulate(scenario(duration=0.5, sample_rate=40))
    assert len(tr) == 21 and tr.t[-1] == pytest.approx(0.5)


def test_finger_keeps_velocity_after_the_last_motion_piece():
    tr = ps.simulate(scenario(duration=0.6, finger_motion=[{"duration": 0.2, "acceleration": [0.0, 0.3]}]))
    assert tr.success
    late = tr.t > 0.2
    np.testing.assert_allclose(np.diff(tr.finger_y[late]) / np.diff(tr.t[late]), 0.06, rtol=1e-12)


BAD = [
    (lambda d: d["finger"].update(radius=-1.0), "finger.radius"),
    (lambda d: d["finger"].update(radius="big"), "finger.radius"),
    (lambda d: d["finger"].update(radius=float("nan")), "finger.radius"),
    (lambda d: d["finger"].update(type="star"), "finger.type"),
    (lambda d: d["object"].update(type="blob"), "object.type"),
    (lambda d: d["object"].update(vertices=[[0, 0], [0, 0.05], [0.05, 0.05], [0.05, 0]]), "object.vertices"),
    (lambda d: d["object"].update(vertices=[[0, 0], [0.05, 0.05], [0.05, 0], [0, 0.05]]), "object.vertices"),
    (lambda d: d["object"].update(vertices=[[0, 0], [0.05, 0]]), "object.vertices"),
    (lambda d: d["object"]["vertices"][1].__setitem__(0, float("inf")), "object.vertices[1][0]"),
    (lambda d: d["object"].update(mass=0.0), "object.mass"),
    (lambda d: d.update(support_friction=-0.1), "support_friction"),
    (lambda d: d.update(support_friction=True), "support_friction"),
    (lambda d: d.update(contact_friction=-1.0), "contact_friction"),
    (lambda d: d.update(gravity=float("nan")), "gravity"),
    (lambda d: d["contact"].update(s=0.5), "contact.s"),
    (lambda d: d["contact"].update(edge=9), "contact.edge"),
    (lambda d: d["contact"].update(edge=1.5), "contact.edge"),
    (lambda d: d["contact"].pop("u"), "contact.u"),
    (lambda d: d.pop("contact"), "contact"),
    (lambda d: d.update(finger_motion=[]), "finger_motion"),
    (lambda d: d.update(finger_motion=[{"duration": -1, "acceleration": [0, 1]}]), "finger_motion[0].duration"),
    (lambda d: d.update(finger_motion=[{"duration": 1, "acceleration": [0, 1, 2]}]), "finger_motion[0].acceleration"),
    (lambda d: d.update(finger_velocity="fast"), "finger_velocity"),
    (lambda d: d.update(duration=0), "duration"),
    (lambda d: d.update(sample_rate=-5), "sample_rate"),
    (lambda d: d.update(sample_rate=1e12), "sample_rate"),
    (lambda d: d.update(duration=1e9), "sample_rate"),
    (lambda d: d.update(integrator={"method": "euler"}), "integrator.method"),
    (lambda d: d.update(integrator={"method": "rk4"}), "integrator.dt"),
    (lambda d: d.update(integrator={"method": "rk4", "dt": 1e-12}), "integrator.dt"),
    (lambda d: d.update(object_velocity={"omega": "x"}), "object_velocity.omega"),
    # A line finger lies flush along a whole edge: s has no meaning.
    (lambda d: d.update(finger={"type": "line", "normal": [0, 1]}), "contact.s"),
    (lambda d: d.update(contact={"vertex": 4, "u": 1.0, "theta": 0.0}), "contact.vertex"),
    (lambda d: d.update(contact={"vertex": 1, "u": math.pi / 2, "theta": 1.0}), "contact.theta"),
    (lambda d: d.update(stop_on=["vertex", "corner"]), "stop_on[1]"),
    (lambda d: d.update(finger={"type": "line", "normal": [0, 0]}), "finger.normal"),
    (lambda d: d.update(colour="red"), "colour"),
]


@pytest.mark.parametrize("mutate,field", BAD, ids=[f for _, f in BAD])
def test_bad_input_gives_value_error_naming_the_field(mutate, field):
    d = scenario()
    mutate(d)
    with pytest.raises(ValueError) as e:
        ps.simulate(d)
    assert field in str(e.value)


def test_clockwise_polygon_is_reported_not_flipped():
    d = scenario()
    d["object"]["vertices"] = d["object"]["vertices"][::-1]
    with pytest.raises(ValueError, match="clockwise"):
        ps.simulate(d)


def test_overlap_elsewhere_is_rejected():
    # A U-shape whose arms reach around a large disk.
    d = scenario(finger={"type": "disk", "radius": 0.03})
    d["object"]["vertices"] = [
        [0, 0],
        [0.08, 0],
        [0.08, 0.06],
        [0.07, 0.06],
        [0.07, 0.01],
        [0.01, 0.01],
        [0.01, 0.06],
        [0, 0.06],
    ]
    d["contact"] = {"edge": 4, "s": 0.0, "u": -math.pi / 2}
    d["finger"]["radius"] = 0.04
    with pytest.raises(ValueError, match="contact"):
        ps.simulate(d)


def test_friction_integrals_contract():
    obj = scenario()["object"]
    I1, I2 = ps.friction_integrals(obj, [0.01, 0.0], 0.3)
    assert np.shape(I1) == (2,) and np.ndim(I2) == 0
    with pytest.raises(ValueError, match="object.vertices"):
        ps.friction_integrals({"type": "polygon", "vertices": [[0, 0], [1, 0]]}, [1, 0], 0)
    with pytest.raises(ValueError, match="omega"):
        ps.friction_integrals(obj, [1, 0], float("nan"))
    with pytest.raises(ValueError, match="v"):
        ps.friction_integrals(obj, [1, 0, 0], 1.0)


def run_cli(*args):
    exe = os.path.join(os.path.dirname(sys.executable), "pushsense")
    cmd = [exe] if os.path.exists(exe) else [sys.executable, "-m", "pushsense.cli"]
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=120)


def test_command_writes_json_csv_npz_and_plot(tmp_path, base):
    p = tmp_path / "sc.json"
    p.write_text(json.dumps(base))
    for suffix in ("json", "csv", "npz"):
        out = tmp_path / f"out.{suffix}"
        r = run_cli("simulate", str(p), "-o", str(out))
        assert r.returncode == 0, r.stderr
        assert out.stat().st_size > 0
    d = json.loads((tmp_path / "out.json").read_text())
    assert len(d["t"]) == 81 and d["status"] == 0
    z = np.load(tmp_path / "out.npz")
    np.testing.assert_array_equal(z["u"], d["u"])
    back = ps.Trajectory.load(tmp_path / "out.npz")
    assert back.events == d["events"]
    rows = (tmp_path / "out.csv").read_text().splitlines()
    # The contract's columns first (the second contact's may follow).
    assert rows[0].split(",")[: len(ARRAYS)] == ARRAYS and len(rows) == 82
    assert json.loads((tmp_path / "out.meta.json").read_text())["events"] == d["events"]
    r = run_cli("simulate", str(p))
    assert r.returncode == 0 and json.loads(r.stdout)["message"]
    png = tmp_path / "scene.png"
    r = run_cli("simulate", str(p), "-o", str(tmp_path / "o.json"), "--plot", str(png))
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_command_exits_2_on_bad_input_without_traceback(tmp_path, base):
    base["finger"]["radius"] = -1
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(base))
    r = run_cli("simulate", str(p))
    assert r.returncode == 2 and "finger.radius" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("simulate", str(tmp_path / "missing.json"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    (tmp_path / "broken.json").write_text("{not json")
    r = run_cli("simulate", str(tmp_path / "broken.json"))
    assert r.returncode == 2 and "JSON" in r.stderr
    r = run_cli("simulate", str(p.with_suffix(".json")), "-o", str(tmp_path / "x.txt"))
    assert r.returncode == 2
    r = run_cli("frobnicate")
    assert r.returncode == 2


def test_scenario_pickles_as_plain_data(base):
    import pickle

    sc = ps.Scenario(base)
    sc2 = pickle.loads(pickle.dumps(sc))
    assert sc2 == sc and sc2.to_dict() == base
    np.testing.assert_array_equal(ps.simulate(sc2).u, ps.simulate(sc).u)
