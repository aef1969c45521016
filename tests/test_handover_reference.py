"""pushsense.simulate through hand-overs, against the independent reference.

The reference (tests/reference/handover.py) imposes gap constraints of the
object's material points (corners) and of its edges on the finger through
Lagrange multipliers, with the active set switched by solve_ivp events
(DOP853, rtol 1e-12) and plastic impacts solved as a small complementarity
problem; its own accuracy here is ~1e-10 (tests/reference/
test_handover_selfcheck.py).

Demanded at every sample and through every hand-over: the same event kinds
at the same times (1e-6 s), the same feature at every sample away from the
event instants, u and theta within 2e-5 rad, x and y (and a line finger's
u) within 5e-7 m, s on an edge within 5e-7 m (on an ellipse object, its
parametric angle, within 2e-5 rad); at impacts the velocities before and
the impulse.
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

from reference.handover import reference_simulate_handover  # noqa: E402
from reference.handover_scenarios import (  # noqa: E402
    HANDOVER,
    HANDOVER_NAMES,
    THIRD,
    THIRD_NAMES,
    mirrored,
    reference,
)

pytestmark = pytest.mark.handover

EVENT_TOL = 1e-6  # s
ANGLE_TOL = 2e-5  # rad
LENGTH_TOL = 5e-7  # m
IGNORED_KINDS = ("mode_change", "end")


def _reference(name):
    return reference(name)


@functools.cache
def _library(ps, name):
    return ps.simulate(copy.deepcopy(HANDOVER[name]))


def _events(evs):
    return [e for e in evs if e["kind"] not in IGNORED_KINDS]


def _arr(traj, name):
    return np.asarray(getattr(traj, name), dtype=float)


def _angle_diff(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a, float) - np.asarray(b, float)))))


def _away_from_events(t, evs, margin=2 * EVENT_TOL):
    keep = np.ones(len(t), bool)
    for e in evs:
        keep &= np.abs(t - e["t"]) > margin
    return keep


def _index(d, key):
    v = d.get(key)
    return -1 if v is None else int(v)


def _feature_of(d):
    return (d["feature"], _index(d, "edge"), _index(d, "vertex"))


def _impulse(imp):
    """An impulse as its components: a number, [Px, Py], or a mapping of
    components (e.g. normal and tangential)."""
    if isinstance(imp, dict):
        return np.array([float(v) for v in imp.values()])
    return np.atleast_1d(np.asarray(imp, float))


@pytest.mark.parametrize("name", HANDOVER_NAMES)
def test_events_match_reference(ps, name):
    ref, traj = _reference(name), _library(ps, name)
    assert traj.status == 0, traj.message
    got, want = _events(traj.events), _events(ref["events"])
    assert [e["kind"] for e in got] == [e["kind"] for e in want], (got, want)
    for g, w in zip(got, want):
        assert abs(g["t"] - w["t"]) < EVENT_TOL, (g["kind"], g["t"], w["t"])
        assert _feature_of(g["from"]) == _feature_of(w["from"]), (g, w)
        assert _feature_of(g["to"]) == _feature_of(w["to"]), (g, w)
        # second_contact, lift_off: the part that touched or let go
        assert ("second" in g) == ("second" in w), (g, w)
        if "second" in w:
            assert _feature_of(g["second"]) == _feature_of(w["second"]), (g, w)
        for key in ("x", "y"):
            assert abs(g[key] - w[key]) < LENGTH_TOL, (g["kind"], key)
        assert _angle_diff(g["theta"], w["theta"]) < ANGLE_TOL


@pytest.mark.parametrize("name", HANDOVER_NAMES)
def test_impacts_match_reference(ps, name):
    """At every impact (flush landing, regained contact, second contact): the
    velocities just before it and the impulse (N s) agree."""
    ref, traj = _reference(name), _library(ps, name)
    impacts = ("contact", "flush", "second_contact")
    got = [e for e in traj.events if e["kind"] in impacts]
    want = [e for e in ref["events"] if e["kind"] in impacts]
    assert len(got) == len(want)
    for g, w in zip(got, want):
        for key in ("vx", "vy", "omega"):
            assert abs(g["before"][key] - w["before"][key]) < 1e-5, (key, g["before"], w["before"])
            assert abs(g[key] - w[key]) < 1e-5, (key, g, w)
        gi = _impulse(g["impulse"])
        wi = np.asarray(w["impulse"], float)
        assert abs(np.linalg.norm(gi) - np.linalg.norm(wi)) < 1e-4 * np.linalg.norm(wi) + 1e-9
        if isinstance(g["impulse"], (list, tuple, np.ndarray)) and gi.size == 2:
            np.testing.assert_allclose(gi, wi, rtol=1e-4, atol=1e-9)


@pytest.mark.parametrize("name", HANDOVER_NAMES)
def test_samples_match_reference(ps, name):
    sc = HANDOVER[name]
    ref, traj = _reference(name), _library(ps, name)
    t = _arr(traj, "t")
    assert t.shape == ref["t"].shape and np.allclose(t, ref["t"], atol=1e-12)
    keep = _away_from_events(t, ref["events"])
    feature = np.asarray(traj.feature).astype(str)
    bad = np.flatnonzero(keep & (feature != ref["feature"]))
    assert bad.size == 0, f"feature differs at t = {t[bad][:5]}: {feature[bad][:5]} vs {ref['feature'][bad][:5]}"
    for key in ("edge", "vertex"):
        got = np.asarray(getattr(traj, key), dtype=int)
        assert np.array_equal(got[keep], ref[key][keep].astype(int)), key
    dx = np.abs(_arr(traj, "x") - ref["x"])
    dy = np.abs(_arr(traj, "y") - ref["y"])
    dth = _angle_diff(_arr(traj, "theta"), ref["theta"])
    u, ru = _arr(traj, "u"), ref["u"].astype(float)
    assert np.array_equal(np.isnan(u)[keep], np.isnan(ru)[keep]), "u is NaN exactly where there is no contact"
    both = ~np.isnan(u) & ~np.isnan(ru) & keep
    if sc["finger"]["type"] == "line":
        du, utol = np.abs(u - ru)[both], LENGTH_TOL
    else:
        du, utol = _angle_diff(u[both], ru[both]), ANGLE_TOL
    k = int(np.argmax(dx + dy))
    msg = f"max |dx|+|dy| = {dx[k] + dy[k]:.2e} at t = {t[k]:.3f}; max |dtheta| = {dth.max():.2e}"
    assert dx.max() < LENGTH_TOL and dy.max() < LENGTH_TOL, msg
    assert dth.max() < ANGLE_TOL, msg
    assert du.size == 0 or du.max() < utol, f"max |du| = {du.max():.2e}"
    if sc.get("contact_friction", 0.0) > 0:
        touching = keep & (ref["feature"] != "none")
        mode = np.asarray(traj.mode).astype(str)
        assert np.array_equal(mode[touching], ref["mode"][touching]), "mode differs"
        two = keep & (ref["second_feature"] != "none")
        mode2 = np.asarray(traj.second_mode).astype(str)
        assert np.array_equal(mode2[two], ref["second_mode"][two]), "second contact's mode differs"
    # s on an edge (NaN elsewhere)
    s, rs = _arr(traj, "s"), ref["s"].astype(float)
    edge = keep & (ref["feature"] == "edge")
    assert np.all(np.isnan(s[keep & ~edge]))
    if sc["object"]["type"] == "ellipse":
        assert np.all(_angle_diff(s[edge], rs[edge]) < ANGLE_TOL)  # parametric angle, any branch
    else:
        assert np.all(np.abs(s[edge] - rs[edge]) < LENGTH_TOL)
    # the second contact of a two-point contact: the same part, u and s
    second = np.asarray(traj.second_feature).astype(str)
    assert np.array_equal(second[keep], ref["second_feature"][keep])
    for key in ("second_edge", "second_vertex"):
        assert np.array_equal(np.asarray(getattr(traj, key), int)[keep], ref[key][keep].astype(int)), key
    two = keep & (ref["second_feature"] != "none")
    u2, ru2 = _arr(traj, "second_u"), ref["second_u"].astype(float)
    assert np.all(np.isnan(u2[keep & ~two]))
    du2 = np.abs(u2 - ru2)[two] if sc["finger"]["type"] == "line" else _angle_diff(u2[two], ru2[two])
    assert du2.size == 0 or du2.max() < utol, f"max |du2| = {du2.max():.2e}"
    s2, rs2 = _arr(traj, "second_s"), ref["second_s"].astype(float)
    on2 = two & (ref["second_feature"] == "edge")
    assert np.all(np.abs(s2[on2] - rs2[on2]) < LENGTH_TOL)
    # forces (N): 1e-6 of the largest, the reference's own accuracy being ~1e-9
    for key in ("normal_force", "second_normal_force"):
        got, want = _arr(traj, key)[keep], ref[key][keep].astype(float)
        assert np.abs(got - want).max() <= 1e-6 * max(1.0, np.abs(want).max()), key


def test_pushes_cover_the_hand_overs():
    """The comparison covers every kind of hand-over (by the reference)."""
    seen = {}
    for name in HANDOVER_NAMES:
        for e in _reference(name)["events"]:
            seen.setdefault((e["from"]["feature"], e["to"]["feature"]), []).append(name)
    for pair in [("edge", "vertex"), ("vertex", "edge"), ("vertex", "flush"), ("edge", "none"), ("none", "edge")]:
        assert pair in seen, pair
    assert ("flush", "none") in seen and ("none", "flush") in seen
    assert ("vertex", "none") in seen  # a contact that breaks at a corner
    assert ("flush", "vertex") in seen  # a flush edge lifting off one corner
    # several edge -> corner -> edge hand-overs with a disk and an ellipse finger
    for name in ("disk-nonagon-rolling", "ellipse-nonagon-rolling"):
        ks = [e["kind"] for e in _reference(name)["events"]]
        assert ks.count("vertex") >= 2 and ks.count("edge") >= 2
    assert math.isfinite(_reference("line-box-brake")["events"][1]["impulse"][1])
    # finger friction: rolling and sliding on a corner, a Coulomb impact
    assert set(_reference("disk-nonagon-corner-friction")["mode"][1:]) == {"rolling", "sliding"}
    assert "contact" in [e["kind"] for e in _reference("disk-nonagon-brake-friction")["events"]]
    # two-point contacts of non-convex objects: edge + edge (disk, ellipse),
    # corner + corner (disk, line), staying wedged and either contact lifting off
    two = {}
    for name in HANDOVER_NAMES:
        for e in _reference(name)["events"]:
            if e["kind"] in ("second_contact", "lift_off"):
                two.setdefault((e["kind"], e["to"]["feature"], e["second"]["feature"]), []).append(name)
    assert ("second_contact", "edge", "edge") in two and ("second_contact", "vertex", "vertex") in two
    assert ("lift_off", "edge", "edge") in two and ("lift_off", "vertex", "vertex") in two
    assert set(_reference("disk-L-wedged")["second_feature"][-20:]) == {"edge"}
    lifts = [e for e in _reference("disk-L-primary-liftoff")["events"] if e["kind"] == "lift_off"]
    assert lifts[0]["from"]["edge"] == lifts[0]["second"]["edge"] != lifts[0]["to"]["edge"]
    # with finger friction: both contacts rolling (wedged), and sliding
    for name in ("disk-L-wedged-friction", "disk-U-corners-friction"):
        r = _reference(name)
        both = (r["second_feature"] != "none") & (r["mode"] == "rolling") & (r["second_mode"] == "rolling")
        assert both.any(), name
    r = _reference("disk-L-liftoff-friction")
    assert ((r["second_feature"] != "none") & (r["second_mode"] == "sliding")).any()
    # flush with finger friction: rolling and sliding along the line after a
    # sticking landing; sliding on after a landing on the cone's edge
    r = _reference("line-box-pivot-friction")
    assert set(r["mode"][r["feature"] == "flush"]) == {"rolling", "sliding"}
    r = _reference("line-box-pivot-friction-sliding")
    assert set(r["mode"][r["feature"] == "flush"]) == {"sliding"}
    # an ellipse object lost and regained while it still slides and spins
    evs = _reference("disk-ellipse-brake")["events"]
    (hit,) = [e for e in evs if e["kind"] == "contact"]
    assert [e["kind"] for e in evs].count("contact_break") == 2
    assert abs(hit["before"]["vy"]) > 0.01 and abs(hit["before"]["omega"]) > 0.5
    # a hand-over within a two-point contact: the wedged contact on edge 4
    # slides off its end onto corner 4 while edge 5 stays on
    r = _reference("ellipse-step-wedge")
    (h,) = [e for e in r["events"] if e["kind"] == "vertex"]
    assert (h["from"]["edge"], h["to"]["vertex"]) == (4, 4) and "second" not in h
    after = r["t"] > h["t"] + 2 * EVENT_TOL
    two = after & (r["feature"] == "vertex") & (r["second_feature"] == "edge")
    assert two.any() and set(r["second_edge"][two]) == {5}


@pytest.mark.parametrize("mirror", [False, True])
@pytest.mark.parametrize("name", THIRD_NAMES)
def test_a_third_contact_locks_the_block_where_the_reference_finds_it(ps, name, mirror):
    """A third part touching an elliptical finger's two-point contact locks
    the block in the notch: both go on to the duration, the touch at the same
    instant on the same part; the samples agree, the third contact's too."""
    sc = mirrored(THIRD[name]) if mirror else THIRD[name]
    ref, traj = reference_simulate_handover(sc), ps.simulate(copy.deepcopy(sc))
    assert ref["status"] == 0 and traj.status == 0, traj.message
    assert np.array_equal(np.asarray(traj.third_feature).astype(str), ref["third_feature"])
    assert (ref["third_feature"] == "edge").any()
    got, want = _events(traj.events), _events(ref["events"])
    assert [e["kind"] for e in got] == [e["kind"] for e in want]
    for g, w in zip(got, want):
        assert abs(g["t"] - w["t"]) < EVENT_TOL, (g["kind"], g["t"], w["t"])
        assert _feature_of(g["second"]) == _feature_of(w["second"]), (g, w)
    t = _arr(traj, "t")
    assert t.shape == ref["t"].shape and np.allclose(t, ref["t"], atol=1e-12)
    assert np.array_equal(np.asarray(traj.feature).astype(str), ref["feature"])
    assert np.abs(_arr(traj, "x") - ref["x"]).max() < LENGTH_TOL
    assert np.abs(_arr(traj, "y") - ref["y"]).max() < LENGTH_TOL
    assert _angle_diff(_arr(traj, "theta"), ref["theta"]).max() < ANGLE_TOL
