"""The GHO observer's world pose and velocity against the simulator, the
default bank on a long edge, and the paper-size protocol (`--radii`)."""

import numpy as np
import pushsense as ps
import pytest
from pushsense import _core
from pushsense.cli import main
from test_observe import HEXAGON, TIGHT, problem_of, push

POSE = ("x", "y", "theta", "vx", "vy", "omega")


def edge_height(vertices, i):
    """The distance of edge `i`'s line from the polygon's centroid."""
    v = np.asarray(vertices, float)
    w = np.roll(v, -1, axis=0)
    cross = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
    c = ((v + w) * cross[:, None]).sum(axis=0) / (3 * cross.sum())
    d, r = w[i] - v[i], c - v[i]
    return float(abs(d[0] * r[1] - d[1] * r[0]) / np.linalg.norm(d))


def true_v_t(tr, i):
    return float(-np.sin(tr.u[i]) * tr.vx[i] + np.cos(tr.u[i]) * tr.vy[i])


@pytest.mark.parametrize("mu_c", [0.0, 5.0])
def test_pose_is_the_simulators(mu_c):
    sc = push(mu_c=mu_c, rate=500, integrator=TIGHT)
    sc["finger_motion"][0]["acceleration"] = [0.01, 0.025]
    if mu_c:  # rolling: no slip, v_T = v_FT + omega h
        sc["object_velocity"] = {"omega": 0.3, "v_t": 0.05 * np.cos(1.5) + 0.3 * edge_height(HEXAGON, 3)}
    tr = ps.simulate(sc)
    assert tr.status == 0 and set(tr.mode) == {"rolling" if mu_c else "frictionless"}, tr.message
    start = {"s": float(tr.s[0]), "omega": float(tr.omega[0]), "v_t": true_v_t(tr, 0)}
    # Zero gain from the true state: the model's copy, pose and all.
    est = ps.observe(problem_of(sc, tr, edge=3, initial_estimate=start), zeta=0.0, restarts=1, h_max=2.5e-4)
    for k in POSE:
        assert np.abs(getattr(est, k) - getattr(tr, k)).max() < 1e-9, k
    assert set(est.feature) == {"edge"} and set(est.vertex) == {-1}
    # The gain on, from the default start: the pose converges.
    est = ps.observe(problem_of(sc, tr, edge=3))
    assert est.converged
    f = est.final
    assert abs(f["x"] - tr.x[-1]) < 1e-5 and abs(f["y"] - tr.y[-1]) < 1e-5 and abs(f["theta"] - tr.theta[-1]) < 1e-3
    assert abs(est.vx[-1] - tr.vx[-1]) < 1e-4 and abs(est.vy[-1] - tr.vy[-1]) < 1e-4
    d = est.to_dict()
    assert {"x", "y", "theta", "vx", "vy", "feature", "vertex"} <= set(d) and len(d["x"]) == len(tr.t)


def test_the_stream_gives_the_pose_as_the_batch():
    sc = push()
    tr = ps.simulate(sc)
    p = problem_of(sc, tr, edge=3)
    batch = ps.observe(p, restarts=1)
    obs = ps.GHOObserver(p)
    for i in range(1, len(tr.t)):
        e = obs.update(tr.t[i], tr.u[i])
    assert (e.x, e.y, e.theta, e.vx, e.vy) == (batch.x[-1], batch.y[-1], batch.theta[-1], batch.vx[-1], batch.vy[-1])
    st = obs.state
    assert (st["x"], st["theta"], st["feature"], st["vertex"]) == (e.x, e.theta, "edge", -1)
    many = ps.GHOObserver(p).update_many(tr.t[1:], tr.u[1:])
    assert np.array_equal(many["x"], batch.x[1:]) and np.array_equal(many["theta"], batch.theta[1:])


def test_observe_covers_a_long_edge_by_default():
    # A 10 cm edge, the contact 3.5 cm from its middle (the default start):
    # the default bank converges (no duty cycle: the bank pauses its members
    # until pruning). One observer, or a bank of 4, stays centimetres off on
    # its own; its unconverged run is then re-seeded from the readings (a
    # second run, counted in n_steps), which converges.
    rect = [[0.05, -0.02], [0.05, 0.02], [-0.05, 0.02], [-0.05, -0.02]]
    sc = push(vertices=rect, edge=1, s=0.035, u=-np.pi / 2 + 0.1, omega=0.5, v_t=0.002, a=0.0, duration=1.5)
    sc["finger_velocity"] = [0.0, -0.05]
    tr = ps.simulate(sc)
    assert tr.status == 0, tr.message
    p = problem_of(sc, tr, edge=1)
    e = ps.observe(p)
    assert e.converged and abs(e.s[-1] - tr.s[-1]) < 1e-5
    for restarts in (1, 4):
        r = ps.observe(p, restarts=restarts)
        assert r.converged and abs(r.s[-1] - tr.s[-1]) < 1e-4
    assert abs(e.x[-1] - tr.x[-1]) < 1e-5 and abs(e.theta[-1] - tr.theta[-1]) < 1e-4


def table_tests(seeds, restarts, radii, model="frictionless"):
    return _core.gho_table_tests(model, 0.0, False, 10.0, (0.1, 0.04), seeds, True, True, restarts, 100.0, 0, 0, radii)


def test_the_default_bank_covers_a_long_edge():
    # A paper-size polygon whose 7.4 cm edge a bank of 4 does not cover.
    (old,) = table_tests([8], 4, (0.03, 0.06))
    (new,) = table_tests([8], None, (0.03, 0.06))
    assert old["edge_length"] > 0.07 and old["outcome"] == "failure"
    assert new["outcome"] == "success" and new["edge_length"] == old["edge_length"]


def test_radii_change_the_polygons_not_the_default_protocol():
    seeds = [0, 1, 2, 30]
    default = table_tests(seeds, 4, None)
    # The protocol's draws before the option (a bank of 4; seed 2 converged
    # at 0.24 s before the bank kept its reported member until another's
    # score is a tenth of its own; seed 1 at 0.42 s before an unconverged
    # run was re-seeded from the readings).
    assert [(r["outcome"], r["time"], r["n_vertices"], r["edge"], r["redraws"]) for r in default] == [
        ("success", 0.49, 4, 2, 0),
        ("success", 0.05, 4, 0, 1),
        ("success", 0.58, 3, 2, 1),
        ("success", 0.45, 5, 2, 0),
    ]
    small = table_tests(seeds, 4, (0.015, 0.03))
    big = table_tests(seeds, 4, (0.05, 0.1))
    assert max(r["edge_length"] for r in small) <= 0.06  # a chord of a 3 cm circle
    assert np.mean([r["edge_length"] for r in big]) > 2 * np.mean([r["edge_length"] for r in small])
    assert all(r["n_vertices"] <= 7 for r in small + big)


@pytest.mark.parametrize("radii", [["0.06", "0.03"], ["0.03", "0.03"], ["0", "0.03"], ["-0.01", "0.03"]])
def test_bad_radii_exit_2_naming_the_option(radii, capsys):
    assert main(["reproduce", "table1", "--tests", "1", "--quiet", "--radii", *radii]) == 2
    assert "--radii" in capsys.readouterr().err


def test_radii_in_the_reproduction(tmp_path):
    out = tmp_path / "t1.json"
    assert main(["reproduce", "table1", "--tests", "2", "--quiet", "--radii", "0.03", "0.06", "-o", str(out)]) == 0
    import json

    d = json.loads(out.read_text())
    assert d["radii"] == [0.03, 0.06] and d["restarts"] is None
    assert all(0.0 < t["edge_length"] < 0.12 for r in d["rows"] for t in r["tests"])
