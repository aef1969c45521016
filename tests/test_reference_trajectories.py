"""pushsense.simulate against an independent reference simulator.

The reference (tests/reference/simulator.py) integrates Newton-Euler for the
object pose with a Lagrange multiplier on a support-function gap constraint
(DOP853, rtol 1e-12), friction by its own quadrature, the initial-motion
fixed point solved by fsolve, and recovers u, s from the pose.  Its own
accuracy on these scenarios is ~1e-11 in u, s, theta (rtol, Baumgarte and
quadrature variations; `python -m reference.selfcheck sim`).

Four finger/object pairs x support friction 0 / 0.3 x from rest / moving; in
every scenario the contact stays on its edge and does not break within the
0.8 s push (test_reference_scenarios_are_valid checks that with the
reference).  Demanded: max |du|, |ds|, |dtheta| < 1e-7 at the 81 samples.
"""

from __future__ import annotations

import copy
import functools
import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from reference.scenarios import PAIRS, contact_report, scenario  # noqa: E402
from reference.simulator import reference_simulate  # noqa: E402

ANGLE_TOL = 1e-7  # u (angles), theta, ellipse s
LENGTH_TOL = 1e-7  # polygon s and line-finger u are lengths in metres (a few cm)

CASES = [(pair, mu, moving) for pair in PAIRS for mu in (0.0, 0.3) for moving in (False, True)]
IDS = [f"{p}-mu{mu}-{'moving' if mv else 'rest'}" for p, mu, mv in CASES]


@functools.cache
def _reference(pair, mu, moving):
    return reference_simulate(scenario(pair, mu, moving))


@functools.cache
def _library(ps, pair, mu, moving):
    return ps.simulate(copy.deepcopy(scenario(pair, mu, moving)))


def _arr(traj, name):
    val = getattr(traj, name, None)
    if val is None and isinstance(traj, dict):
        val = traj[name]
    assert val is not None, f"trajectory has no {name!r}"
    return np.asarray(val, dtype=float)


def _angle_diff(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def _report(name, d, t):
    k = int(np.argmax(d))
    return f"max |d{name}| = {d[k]:.3e} at t = {t[k]:.2f}"


@pytest.mark.parametrize("pair,mu,moving", CASES, ids=IDS)
def test_reference_scenarios_are_valid(pair, mu, moving):
    """The reference says the contact neither breaks nor leaves its feature."""
    sc = scenario(pair, mu, moving)
    ref = _reference(pair, mu, moving)
    rep = contact_report(sc, ref)
    assert len(ref["t"]) == 81
    assert rep["min_normal_force"] > 0.01 * 9.81 * sc["object"]["mass"] * 0.01
    assert np.max(np.abs(ref["gap"])) < 1e-12
    assert np.max(np.abs(ref["tangency"])) < 1e-12
    if "edge_margin" in rep:
        assert rep["edge_margin"] > 0.005
        assert rep["second_contact_margin"] > 0.005


@pytest.mark.parametrize("pair,mu,moving", CASES, ids=IDS)
def test_contact_coordinates_match_reference(ps, pair, mu, moving):
    sc = scenario(pair, mu, moving)
    ref = _reference(pair, mu, moving)
    traj = _library(ps, pair, mu, moving)
    t = _arr(traj, "t")
    assert t.shape == ref["t"].shape, f"expected {len(ref['t'])} samples, got {t.shape}"
    assert np.allclose(t, ref["t"], rtol=0, atol=1e-12)
    status = getattr(traj, "status", 0)
    assert status == 0, f"status {status}: {getattr(traj, 'message', '')}"
    assert bool(getattr(traj, "success", True))

    u, s, th = _arr(traj, "u"), _arr(traj, "s"), _arr(traj, "theta")
    if sc["finger"]["type"] == "line":
        du = np.abs(u - ref["u"])
        utol = LENGTH_TOL
    else:
        du = _angle_diff(u, ref["u"])
        utol = ANGLE_TOL
        assert np.all(u > -math.pi - 1e-12) and np.all(u <= math.pi + 1e-12), "u outside (-pi, pi]"
    if sc["object"]["type"] == "ellipse":
        ds = _angle_diff(s, ref["s"])  # parametric angle, any branch
        stol = ANGLE_TOL
    else:
        ds = np.abs(s - ref["s"])
        stol = LENGTH_TOL
    dth = _angle_diff(th, ref["theta"])
    msg = "; ".join([_report("u", du, ref["t"]), _report("s", ds, ref["t"]), _report("theta", dth, ref["t"])])
    assert du.max() < utol and ds.max() < stol and dth.max() < ANGLE_TOL, msg


@pytest.mark.parametrize("pair,mu,moving", CASES, ids=IDS)
def test_pose_velocity_and_force_match_reference(ps, pair, mu, moving):
    """Positions to 1e-8 m, velocities to 1e-7 m/s, omega to 1e-6 rad/s, normal
    force to 1e-6 relative
    (away from the instants where the finger acceleration jumps, where the
    force is discontinuous and either one-sided value is right)."""
    sc = scenario(pair, mu, moving)
    ref = _reference(pair, mu, moving)
    traj = _library(ps, pair, mu, moving)
    x, y = _arr(traj, "x"), _arr(traj, "y")
    assert x.shape == ref["x"].shape
    assert np.max(np.abs(x - ref["x"])) < 1e-8, _report("x", np.abs(x - ref["x"]), ref["t"])
    assert np.max(np.abs(y - ref["y"])) < 1e-8, _report("y", np.abs(y - ref["y"]), ref["t"])
    om = _arr(traj, "omega")
    assert np.max(np.abs(om - ref["omega"])) < 1e-6, _report("omega", np.abs(om - ref["omega"]), ref["t"])
    for name in ("vx", "vy"):
        val = _arr(traj, name)
        assert np.max(np.abs(val - ref[name])) < 1e-7, _report(name, np.abs(val - ref[name]), ref["t"])
    fx, fy = _arr(traj, "finger_x"), _arr(traj, "finger_y")
    assert np.max(np.abs(fx - ref["finger_x"])) < 1e-12
    assert np.max(np.abs(fy - ref["finger_y"])) < 1e-12
    fn = _arr(traj, "normal_force")
    switches = np.cumsum([seg["duration"] for seg in sc["finger_motion"]])
    keep = np.ones(len(ref["t"]), bool)
    for ts in switches:
        keep &= np.abs(ref["t"] - ts) > 1e-9
    scale = np.max(np.abs(ref["normal_force"]))
    dfn = np.abs(fn - ref["normal_force"])[keep]
    assert dfn.max() < 1e-6 * scale, _report("normal_force", dfn, ref["t"][keep])
