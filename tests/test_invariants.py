"""Laws the simulator must obey whatever the scenario: contact kept,
u_dot = omega on a disk, rotation and mirror symmetry, independence of the
mass, and the energy balance."""

import copy
import math

import numpy as np
import pushsense as ps
import pytest
from conftest import scenario
from geom import finger_point, object_point, object_rho2, residuals, rot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def star_polygon(radii, phase):
    n = len(radii)
    return [
        [r * math.cos(2 * math.pi * k / n + phase), r * math.sin(2 * math.pi * k / n + phase)]
        for k, r in enumerate(radii)
    ]


@st.composite
def pushes(draw):
    """Random pushes of the four finger-object pairs, from rest or moving."""
    pair = draw(st.sampled_from(["disk-polygon", "ellipse-polygon", "ellipse-ellipse", "line-ellipse"]))
    if pair.endswith("polygon"):
        n = draw(st.integers(3, 9))
        radii = draw(st.lists(st.floats(0.02, 0.04), min_size=n, max_size=n))
        obj = {"type": "polygon", "vertices": star_polygon(radii, draw(st.floats(0, 6.28))), "mass": 0.1}
        # A convex star polygon only if all radii are equal-ish; non-convex is welcome.
        edge = draw(st.integers(0, n - 1))
        props = ps.object_properties(obj)
        verts = np.asarray(obj["vertices"]) - props["centroid"]
        a, b = verts[edge], verts[(edge + 1) % n]
        e = (b - a) / np.linalg.norm(b - a)
        lo, hi = a @ e, b @ e
        s = lo + (hi - lo) * draw(st.floats(0.35, 0.65))
        contact = {"edge": edge, "s": float(s)}
    else:
        obj = {"type": "ellipse", "a": draw(st.floats(0.02, 0.04)), "b": draw(st.floats(0.012, 0.02)), "mass": 0.1}
        contact = {"s": draw(st.floats(-math.pi, math.pi))}
    finger = {
        "disk": {"type": "disk", "radius": draw(st.floats(0.005, 0.015))},
        "ellipse": {"type": "ellipse", "a": 0.012, "b": draw(st.floats(0.006, 0.011)), "angle": draw(st.floats(-1, 1))},
        "line": {"type": "line", "normal": [draw(st.floats(-0.3, 0.3)), 1.0]},
    }[pair.split("-")[0]]
    if finger["type"] == "line":
        contact["u"] = draw(st.floats(-0.01, 0.01))
        push_dir = np.asarray(finger["normal"]) / np.linalg.norm(finger["normal"])
    else:
        contact["u"] = draw(st.floats(-math.pi, math.pi))
        push_dir = finger_point(finger, contact["u"])[2]
    acc = 0.3 * push_dir + draw(st.floats(-0.05, 0.05)) * np.array([-push_dir[1], push_dir[0]])
    d = scenario(
        finger=finger,
        object=obj,
        contact=contact,
        support_friction=draw(st.sampled_from([0.0, 0.3])),
        finger_motion=[{"duration": 0.4, "acceleration": acc.tolist()}],
        duration=0.4,
    )
    if draw(st.booleans()):
        d["finger_velocity"] = (0.05 * push_dir).tolist()
        d["object_velocity"] = {"omega": draw(st.floats(-0.5, 0.5)), "v_t": draw(st.floats(-0.01, 0.01))}
    return d


def run(d):
    # The invariants of one edge contact: the push ends where the contact
    # leaves its edge.
    d = dict(d, stop_on=["vertex", "contact_break", "second_contact"])
    try:
        return ps.simulate(d)
    except ValueError as e:  # a random shape overlapping the finger elsewhere
        assert "overlaps" in str(e)
        return None


@SETTINGS
@given(pushes())
def test_contact_is_kept_along_the_trajectory(d):
    tr = run(d)
    if tr is None:
        return
    assert tr.success, tr.message
    gap, tan, dot = residuals(d, tr)
    assert gap.max() < 1e-12 and np.abs(tan).max() < 1e-12 and np.all(dot < 0)
    # The integrated pose and the one the contact implies stay together:
    # (7)-(8) are consistent with the rigid-body motion.
    assert tr.stats["max_drift"] < 1e-9
    # While in contact the finger pushes: the normal force is not negative.
    assert np.all(tr.normal_force >= -1e-9)


@SETTINGS
@given(pushes())
def test_disk_contact_moves_as_the_object_turns(d):
    """u_dot = omega r in the paper's arc length; here u is the polar angle."""
    if d["finger"]["type"] != "disk":
        return
    tr = run(d)
    if tr is None:
        return
    du = np.unwrap(tr.u) - tr.u[0]
    np.testing.assert_allclose(du, tr.theta - tr.theta[0], atol=1e-12)


def rotated(d, phi):
    d = copy.deepcopy(d)
    R = rot(phi)
    f = d["finger"]
    if f["type"] == "ellipse":
        f["angle"] = f.get("angle", 0.0) + phi
    elif f["type"] == "line":
        f["normal"] = (R @ f["normal"]).tolist()
    if f["type"] != "line":
        d["contact"]["u"] += phi
    d["finger_velocity"] = (R @ d.get("finger_velocity", [0, 0])).tolist()
    for m in d["finger_motion"]:
        m["acceleration"] = (R @ m["acceleration"]).tolist()
    return d


def mirrored(d):
    """The scene reflected in the y axis (x -> -x)."""
    d = copy.deepcopy(d)
    f = d["finger"]
    if f["type"] == "ellipse":
        f["angle"] = -f.get("angle", 0.0)
    elif f["type"] == "line":
        f["normal"] = [-f["normal"][0], f["normal"][1]]
    if f["type"] != "line":
        d["contact"]["u"] = math.pi - d["contact"]["u"]
    else:
        d["contact"]["u"] = -d["contact"]["u"]
    o = d["object"]
    if o["type"] == "polygon":
        n = len(o["vertices"])
        o["vertices"] = [[-x, y] for x, y in o["vertices"]][::-1]
        d["contact"]["edge"] = (n - 2 - d["contact"]["edge"]) % n
        d["contact"]["s"] = -d["contact"]["s"]
    else:
        d["contact"]["s"] = math.pi - d["contact"]["s"]
    fv = d.get("finger_velocity", [0, 0])
    d["finger_velocity"] = [-fv[0], fv[1]]
    for m in d["finger_motion"]:
        m["acceleration"] = [-m["acceleration"][0], m["acceleration"][1]]
    if "object_velocity" in d:
        ov = d["object_velocity"]
        # The counter-clockwise tangent mirrors to a clockwise one: v_t flips too.
        d["object_velocity"] = {"omega": -ov.get("omega", 0.0), "v_t": -ov.get("v_t", 0.0)}
    return d


def wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


@SETTINGS
@given(pushes(), st.floats(-math.pi, math.pi))
def test_rotating_the_scene_rotates_the_result(d, phi):
    a, b = run(d), run(rotated(d, phi))
    if a is None or b is None:
        return
    R = rot(phi)
    xy = (R @ np.vstack([a.x, a.y])).T
    # Both runs carry the default integration error (1e-8 by contract).
    np.testing.assert_allclose(np.c_[b.x, b.y], xy, atol=1e-8)
    np.testing.assert_allclose(wrap(b.theta - a.theta - phi), 0, atol=1e-8)
    np.testing.assert_allclose(b.s, a.s, atol=1e-8)
    np.testing.assert_allclose(b.omega, a.omega, rtol=1e-6, atol=1e-6)
    if d["finger"]["type"] != "line":
        np.testing.assert_allclose(wrap(b.u - a.u - phi), 0, atol=1e-8)
    np.testing.assert_allclose(b.normal_force, a.normal_force, atol=1e-8)


@SETTINGS
@given(pushes())
def test_mirroring_the_scene_mirrors_the_result(d):
    a, b = run(d), run(mirrored(d))
    if a is None or b is None:
        return
    # Two independent integrations, each accurate to about 1e-8 (the default
    # tolerance), need not mirror each other closer than their sum.
    np.testing.assert_allclose(b.x, -a.x, atol=5e-8)
    np.testing.assert_allclose(b.y, a.y, atol=5e-8)
    np.testing.assert_allclose(b.omega, -a.omega, rtol=1e-6, atol=1e-6)
    if d["object"]["type"] == "polygon":
        np.testing.assert_allclose(b.s, -a.s, atol=5e-8)
    else:
        np.testing.assert_allclose(wrap(b.s - (math.pi - a.s)), 0, atol=5e-8)
    # Orientation: the mirrored body frame is the reflected one, so theta -> -theta
    # up to the constant the reflection of the vertex axes adds.
    np.testing.assert_allclose(wrap((b.theta - b.theta[0]) + (a.theta - a.theta[0])), 0, atol=5e-8)


@pytest.mark.parametrize("pair", ["disk-polygon", "ellipse-ellipse"])
def test_motion_does_not_depend_on_the_mass(pair):
    d = scenario()
    if pair == "ellipse-ellipse":
        d.update(
            finger={"type": "ellipse", "a": 0.012, "b": 0.008},
            object={"type": "ellipse", "a": 0.035, "b": 0.018},
            contact={"s": -1.35, "u": 1.5},
        )
    light, heavy = copy.deepcopy(d), copy.deepcopy(d)
    light["object"]["mass"], heavy["object"]["mass"] = 0.01, 10.0
    a, b = ps.simulate(light), ps.simulate(heavy)
    for k in ("u", "s", "x", "y", "theta", "omega"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    np.testing.assert_allclose(b.normal_force, 1000 * a.normal_force, rtol=1e-12)


def energy_balance(d):
    """Work of the contact force minus the kinetic energy gained: the
    support friction's dissipation, by Simpson's rule on dense samples."""
    d = dict(d, sample_rate=4000)
    tr = ps.simulate(d)
    assert tr.success
    m = d["object"].get("mass", 1.0)
    rho2 = object_rho2(d["object"])
    ke = 0.5 * m * (tr.vx**2 + tr.vy**2 + rho2 * tr.omega**2)
    power = np.empty(len(tr))
    for i in range(len(tr)):
        _, _, n = finger_point(d["finger"], tr.u[i])
        pb, _ = object_point(d["object"], int(max(tr.edge[i], 0)), tr.s[i])
        r = rot(tr.theta[i]) @ pb
        vc = np.array([tr.vx[i] - tr.omega[i] * r[1], tr.vy[i] + tr.omega[i] * r[0]])
        power[i] = tr.normal_force[i] * (n @ vc)
    from scipy.integrate import cumulative_simpson

    work = np.r_[0.0, cumulative_simpson(power, x=tr.t)]
    return work - (ke - ke[0]), ke


@pytest.mark.parametrize("pair", ["disk-polygon", "ellipse-ellipse"])
def test_energy_change_is_work_minus_nonnegative_dissipation(pair):
    d = scenario(duration=0.5, finger_motion=[{"duration": 0.5, "acceleration": [0.0, 0.25]}])
    if pair == "ellipse-ellipse":
        d.update(
            finger={"type": "ellipse", "a": 0.012, "b": 0.008},
            object={"type": "ellipse", "a": 0.035, "b": 0.018, "mass": 0.1},
            contact={"s": -1.35, "u": 1.5},
        )
    diss0, ke0 = energy_balance(dict(d, support_friction=0.0))
    assert np.abs(diss0).max() < 1e-9 * ke0.max() + 1e-13
    diss, ke = energy_balance(dict(d, support_friction=0.3))
    assert diss[-1] > 0.1 * ke.max()
    assert np.all(np.diff(diss) > -1e-12)
