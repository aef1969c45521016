"""Pushes through hand-overs (contract dicts) for the comparison and
self-check tests, and the mirror image of a scenario."""

from __future__ import annotations

import copy
import functools
import math

from .shapes import make_shape

HALF_PI = 0.5 * math.pi


def nonagon(R=0.03):
    """A slightly irregular 9-gon (CCW), about R in radius."""
    return [
        [
            R * (1 + 0.08 * math.sin(3 * k + 1)) * math.cos(2 * math.pi * k / 9),
            R * (1 + 0.08 * math.sin(3 * k + 1)) * math.sin(2 * math.pi * k / 9),
        ]
        for k in range(9)
    ]


NONAGON = nonagon()
BOX = [[0.0, 0.0], [0.04, 0.0], [0.04, 0.03], [0.0, 0.03]]
TRIANGLE = [[0.0, 0.0], [0.05, 0.0], [0.015, 0.035]]
# non-convex outlines (CCW): an L (reflex corner 3), a U (reflex corners
# 4 and 5) and a chevron (reflex corner 1)
L_SHAPE = [[0.0, 0.0], [0.06, 0.0], [0.06, 0.02], [0.02, 0.02], [0.02, 0.06], [0.0, 0.06]]
U_SHAPE = [[0, 0], [0.07, 0], [0.07, 0.04], [0.05, 0.04], [0.05, 0.015], [0.02, 0.015], [0.02, 0.04], [0, 0.04]]
CHEVRON = [[0.0, 0.0], [0.02, 0.01], [0.04, 0.0], [0.02, 0.03]]
DISK = {"type": "disk", "radius": 0.01}
ELLIPSE = {"type": "ellipse", "a": 0.014, "b": 0.008, "angle": 0.3}


def corner_theta(vertices, k, frac, u=HALF_PI):
    """Orientation that puts the finger's normal at u (disk: +y for u = pi/2)
    at the fraction frac of corner k's cone of outward normals."""
    sh = make_shape({"type": "polygon", "vertices": vertices})
    n0 = sh.edge((k - 1) % sh.n)[3]
    n1 = sh.edge(k)[3]
    a0 = math.atan2(n0[1], n0[0])
    d = (math.atan2(n1[1], n1[0]) - a0) % (2 * math.pi)
    return (u + math.pi) - (a0 + frac * d)


def _push(finger, vertices, contact, motion, duration, mu=0.0, rate=50, **extra):
    sc = {
        "finger": copy.deepcopy(finger),
        "object": {"type": "polygon", "vertices": copy.deepcopy(vertices), "mass": 0.2},
        "support_friction": mu,
        "contact_friction": 0.0,
        "gravity": 9.81,
        "contact": contact,
        "finger_motion": motion,
        "duration": duration,
        "sample_rate": rate,
    }
    sc.update(copy.deepcopy(extra))
    return sc


# name -> scenario; the comment says what the reference finds
HANDOVER = {
    # vertex 7 -> edge 7 -> vertex 8 -> edge 8 -> vertex 0 -> contact_break
    "disk-nonagon-rolling": _push(
        DISK,
        NONAGON,
        {"vertex": 7, "u": HALF_PI, "theta": corner_theta(NONAGON, 7, 0.5)},
        [{"duration": 1.0, "acceleration": [0.0, 0.5]}],
        1.0,
    ),
    "ellipse-nonagon-rolling": _push(
        ELLIPSE,
        NONAGON,
        {"vertex": 7, "u": HALF_PI, "theta": corner_theta(NONAGON, 7, 0.5)},
        [{"duration": 0.8, "acceleration": [0.0, 0.5]}],
        0.8,
    ),
    # support friction: vertex -> edge -> vertex -> contact_break at the corner
    "disk-nonagon-corner_break": _push(
        DISK,
        NONAGON,
        {"edge": 6, "s": 0.008, "u": HALF_PI},
        [{"duration": 0.8, "acceleration": [0.0, 0.5]}],
        0.8,
        mu=0.1,
    ),
    # a line finger pivoting on a corner until the edge lands flush
    "line-box-pivot": _push(
        {"type": "line", "normal": [0.0, 1.0]},
        BOX,
        {"vertex": 0, "u": 0.0, "theta": 0.3},
        [{"duration": 0.5, "acceleration": [0.0, 0.5]}],
        0.5,
        mu=0.3,
    ),
    "line-box-pivot-tilted": _push(
        {"type": "line", "normal": [0.3, 1.0]},
        BOX,
        {"vertex": 1, "u": 0.005, "theta": -0.35},
        [{"duration": 0.5, "acceleration": [0.05, 0.5]}],
        0.5,
        mu=0.3,
    ),
    "line-triangle-pivot": _push(
        {"type": "line", "normal": [0.0, 1.0]},
        TRIANGLE,
        {"vertex": 0, "u": 0.0, "theta": 0.25},
        [{"duration": 0.5, "acceleration": [0.0, 0.5]}],
        0.5,
        mu=0.3,
    ),
    "line-triangle-pivot-tilted": _push(
        {"type": "line", "normal": [-0.2, 1.0]},
        TRIANGLE,
        {"vertex": 1, "u": 0.0, "theta": -0.3},
        [{"duration": 0.5, "acceleration": [0.0, 0.5]}],
        0.5,
        mu=0.3,
    ),
    # the finger brakes harder than friction stops the object, then catches it
    "disk-nonagon-brake": _push(
        DISK,
        NONAGON,
        {"edge": 6, "s": 0.003, "u": HALF_PI},
        [
            {"duration": 0.1, "acceleration": [0.0, 1.0]},
            {"duration": 0.05, "acceleration": [0.0, -6.0]},
            {"duration": 0.35, "acceleration": [0.0, 2.0]},
        ],
        0.5,
        mu=0.3,
        finger_velocity=[0.0, 0.1],
    ),
    "line-box-brake": _push(
        {"type": "line", "normal": [0.0, 1.0]},
        BOX,
        {"edge": 0, "u": 0.004},
        [
            {"duration": 0.1, "acceleration": [0.0, 1.0]},
            {"duration": 0.05, "acceleration": [0.0, -6.0]},
            {"duration": 0.35, "acceleration": [0.0, 2.0]},
        ],
        0.5,
        mu=0.3,
        finger_velocity=[0.0, 0.1],
    ),
    # flush on an edge the centroid does not lie over: the far corner lifts
    # off at once (flush -> vertex), the triangle pivots on the near one until
    # its next edge lands flush
    "line-triangle-liftoff": _push(
        {"type": "line", "normal": [0.0, 1.0]},
        [[0.0, 0.0], [0.02, 0.0], [0.06, 0.035]],
        {"edge": 0, "u": 0.0},
        [{"duration": 0.4, "acceleration": [0.0, 0.5]}],
        0.4,
        mu=0.3,
    ),
    # finger friction: rolling on a corner (the object pivots about it), then
    # sliding on it when the force reaches the cone
    "disk-nonagon-corner-friction": _push(
        DISK,
        NONAGON,
        {"vertex": 7, "u": HALF_PI, "theta": corner_theta(NONAGON, 7, 0.5)},
        [{"duration": 1.0, "acceleration": [0.0, 0.5]}],
        1.0,
        contact_friction=0.15,
    ),
    # finger friction: the finger catches the object with a sliding (Coulomb) impact
    "disk-nonagon-brake-friction": _push(
        DISK,
        NONAGON,
        {"edge": 6, "s": 0.003, "u": HALF_PI},
        [
            {"duration": 0.1, "acceleration": [0.0, 1.0]},
            {"duration": 0.05, "acceleration": [0.0, -6.0]},
            {"duration": 0.35, "acceleration": [0.0, 2.0]},
        ],
        0.5,
        mu=0.3,
        finger_velocity=[0.0, 0.1],
        contact_friction=0.05,
    ),
    # the same, catching it sideways: regained contact at a corner, a break,
    # regained on an edge, a corner and a break there
    "disk-nonagon-brake-friction-sideways": _push(
        DISK,
        NONAGON,
        {"edge": 6, "s": 0.003, "u": HALF_PI},
        [
            {"duration": 0.1, "acceleration": [0.0, 1.0]},
            {"duration": 0.05, "acceleration": [0.0, -6.0]},
            {"duration": 0.35, "acceleration": [1.0, 2.0]},
        ],
        0.5,
        mu=0.3,
        finger_velocity=[0.0, 0.1],
        contact_friction=0.05,
    ),
    # two-point contact in a non-convex object's concave corner: a disk
    # finger sliding along edge 2 of an L into its corner touches edge 3
    # (second_contact, an impact) and stays wedged, from rest
    "disk-L-wedged": _push(
        {"type": "disk", "radius": 0.008},
        L_SHAPE,
        {"edge": 2, "s": -0.008, "u": -HALF_PI},
        [{"duration": 0.6, "acceleration": [-0.3, -0.3]}],
        0.6,
        mu=0.3,
    ),
    # ... and the finger turns away from edge 3 until it lets go (lift_off)
    "disk-L-liftoff": _push(
        {"type": "disk", "radius": 0.008},
        L_SHAPE,
        {"edge": 2, "s": -0.008, "u": -HALF_PI},
        [{"duration": 0.4, "acceleration": [0.0, 0.0]}, {"duration": 0.6, "acceleration": [0.4, 0.0]}],
        1.0,
        mu=0.3,
        finger_velocity=[-0.05, -0.05],
    ),
    # ... or away from edge 2, which lets go: edge 3 carries the contact on,
    # to its corner, where it breaks
    "disk-L-primary-liftoff": _push(
        {"type": "disk", "radius": 0.008},
        L_SHAPE,
        {"edge": 2, "s": -0.008, "u": -HALF_PI},
        [{"duration": 0.3, "acceleration": [0.0, 0.0]}, {"duration": 0.5, "acceleration": [-0.2, 0.5]}],
        0.8,
        mu=0.3,
        finger_velocity=[-0.05, -0.05],
    ),
    # an ellipse finger into the corner without support friction, lifting
    # off, breaking and catching the object again
    "ellipse-L-wedge": _push(
        {"type": "ellipse", "a": 0.012, "b": 0.007, "angle": 0.4},
        L_SHAPE,
        {"edge": 2, "s": -0.01, "u": -1.3},
        [{"duration": 0.5, "acceleration": [-0.4, -0.2]}, {"duration": 0.3, "acceleration": [0.6, 0.0]}],
        0.8,
        finger_velocity=[0.0, -0.02],
    ),
    # a disk wider than a U's notch: on corner 3, then corner 6 touches too
    # (two corners on the finger); the finger turns and corner 6 lets go
    "disk-U-corners": _push(
        {"type": "disk", "radius": 0.02},
        U_SHAPE,
        {"vertex": 3, "u": -1.2, "theta": 0.0},
        [{"duration": 0.3, "acceleration": [0.0, 0.0]}, {"duration": 0.5, "acceleration": [0.6, 0.0]}],
        0.8,
        mu=0.2,
        finger_velocity=[-0.02, -0.05],
    ),
    # finger friction (0.4) in the L's corner: the second contact's impact
    # leaves the first edge (it lifts off at once), the first edge touches
    # again, both slide, then both roll (the block wedged on the finger)
    "disk-L-wedged-friction": _push(
        {"type": "disk", "radius": 0.008},
        L_SHAPE,
        {"edge": 2, "s": -0.008, "u": -HALF_PI},
        [{"duration": 0.6, "acceleration": [-0.3, -0.3]}],
        0.6,
        mu=0.3,
        contact_friction=0.4,
    ),
    # ... turning away from edge 3 (rolling, then sliding on both, lift-off)
    "disk-L-liftoff-friction": _push(
        {"type": "disk", "radius": 0.008},
        L_SHAPE,
        {"edge": 2, "s": -0.008, "u": -HALF_PI},
        [{"duration": 0.4, "acceleration": [0.0, 0.0]}, {"duration": 0.6, "acceleration": [0.4, 0.0]}],
        1.0,
        mu=0.3,
        finger_velocity=[-0.05, -0.05],
        contact_friction=0.4,
    ),
    # an ellipse finger with grippy friction (1.0) wedged, then turned
    "ellipse-L-wedge-friction": _push(
        {"type": "ellipse", "a": 0.012, "b": 0.007, "angle": 0.4},
        L_SHAPE,
        {"edge": 2, "s": -0.01, "u": -1.3},
        [{"duration": 0.5, "acceleration": [-0.4, -0.2]}, {"duration": 0.3, "acceleration": [0.6, 0.0]}],
        0.8,
        finger_velocity=[0.0, -0.02],
        contact_friction=1.0,
    ),
    # the U's two notch corners on a finger with friction 0.4: rolling on
    # both, then sliding, corner 6 letting go
    "disk-U-corners-friction": _push(
        {"type": "disk", "radius": 0.02},
        U_SHAPE,
        {"vertex": 3, "u": -1.2, "theta": 0.0},
        [{"duration": 0.3, "acceleration": [0.0, 0.0]}, {"duration": 0.5, "acceleration": [0.6, 0.0]}],
        0.8,
        mu=0.2,
        finger_velocity=[-0.02, -0.05],
        contact_friction=0.4,
    ),
    # a line finger pivoting a chevron on one tip until the other lands
    # (two corners that are not an edge's)
    "line-chevron": _push(
        {"type": "line", "normal": [0.0, 1.0]},
        CHEVRON,
        {"vertex": 0, "u": 0.0, "theta": 0.2},
        [{"duration": 0.5, "acceleration": [0.0, 0.5]}],
        0.5,
        mu=0.3,
    ),
}

# an upside-down table (corners 0, 1, 4 and 5 on its bottom line): a line
# finger pivots it on corner 0 until all four land at once, one plastic
# impact on the outer two (0 and 5), then pushes it on those two; with
# finger friction 0.2 the finger then turns and drags it sideways
TABLE = [[-0.04, -0.02], [-0.025, -0.02], [-0.025, 0.0], [0.025, 0.0]]
TABLE += [[0.025, -0.02], [0.04, -0.02], [0.04, 0.02], [-0.04, 0.02]]
HANDOVER["line-table-pivot"] = _push(
    {"type": "line", "normal": [0.0, 1.0]},
    TABLE,
    {"vertex": 0, "u": 0.0, "theta": 0.2},
    [{"duration": 0.5, "acceleration": [0.0, 0.3]}],
    0.5,
    mu=0.3,
)
HANDOVER["line-table-pivot-friction"] = _push(
    {"type": "line", "normal": [0.0, 1.0]},
    TABLE,
    {"vertex": 0, "u": 0.0, "theta": 0.2},
    [{"duration": 0.35, "acceleration": [0.0, 0.3]}, {"duration": 0.3, "acceleration": [0.8, 0.3]}],
    0.65,
    mu=0.3,
    contact_friction=0.2,
)
# the table on corner 0 turned 1e-11 rad (its other feet 8e-13 m above the
# line): the finger brakes harder than support friction can stop it, lets
# go and catches it on all four feet at once (corner 0 first, within the
# touch's tolerance), one plastic impact on the outer two. The same push of
# a box with a notch in its bottom (corner 1 reflex: corners 0 and 2 end the
# hull edge across it, no edge of their own): caught on both corners at
# once, one plastic impact on the two, then their two-point contact.
NOTCHED = [[-0.03, -0.02], [0.0, -0.008], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]]
for _shape, _what in ((TABLE, "table"), (NOTCHED, "notched")):
    for _mu_c, _suffix in ((0.0, ""), (0.2, "-friction")):
        HANDOVER[f"line-{_what}-catch{_suffix}"] = _push(
            {"type": "line", "normal": [0.0, 1.0]},
            _shape,
            {"vertex": 0, "u": 0.0, "theta": 1e-11},
            [{"duration": 0.05, "acceleration": [0.0, -4.0]}, {"duration": 0.35, "acceleration": [0.3, 3.0]}],
            0.4,
            mu=0.3,
            finger_velocity=[0.0, 0.1],
            contact_friction=_mu_c,
        )
# a stool (feet 0, 1, 4, 5 on its bottom line, 10 cm tall) pivoting on foot
# 0 until its feet land (finger friction 0.2): too tall to stay on them,
# the landing lifts foot 0 (and 1 and 4 with it), the stool rocks onto
# foot 5 and back, lands on its feet again and lifts off foot 5
STOOL = [[-0.01, 0.0], [-0.007, 0.0], [-0.007, 0.085], [0.007, 0.085], [0.007, 0.0], [0.01, 0.0]]
STOOL += [[0.01, 0.085], [0.02, 0.085], [0.02, 0.1], [-0.02, 0.1], [-0.02, 0.085], [-0.01, 0.085]]
HANDOVER["line-stool-liftoff-friction"] = _push(
    {"type": "line", "normal": [0.0, 1.0]},
    STOOL,
    {"vertex": 0, "u": 0.0, "theta": 0.05},
    [{"duration": 0.3, "acceleration": [0.0, 2.0]}, {"duration": 0.2, "acceleration": [0.6, 2.0]}],
    0.5,
    mu=0.3,
    contact_friction=0.2,
)

# the stool started on its feet (flush on foot 0's edge, its line carrying
# feet 4 and 5: the outer corners 0 and 5 carry it), pushed up, then dragged
# along +x with finger friction 0.2: the drag's moment takes corner 5's
# force to zero, it lifts off (4 and 1 with it) and the stool pivots on 0
HANDOVER["line-stool-drag-friction"] = _push(
    {"type": "line", "normal": [0.0, 1.0]},
    STOOL,
    {"edge": 0, "u": 0.0085},
    [{"duration": 0.2, "acceleration": [0.0, 0.5]}, {"duration": 0.3, "acceleration": [0.3, 0.5]}],
    0.5,
    mu=0.3,
    contact_friction=0.2,
)
# an L whose concave corner's lower edge (4) is short, ending at a convex
# corner (4) above a step down: an ellipse finger wedged in the corner
# (edges 4 and 5) turns the object until its contact on edge 4 slides off
# the edge's end onto corner 4 (a hand-over within the two-point contact),
# and corner 4 later lets go (lift_off)
STEP_L = [[0.0, 0.0], [0.06, 0.0], [0.06, 0.015], [0.033, 0.015], [0.033, 0.02]]
STEP_L += [[0.02, 0.02], [0.02, 0.06], [0.0, 0.06]]
HANDOVER["ellipse-step-wedge"] = _push(
    {"type": "ellipse", "a": 0.012, "b": 0.007, "angle": 0.4},
    STEP_L,
    {"edge": 4, "s": -0.01177, "u": -1.3},
    [{"duration": 0.48, "acceleration": [-0.4, -0.2]}],
    0.48,
    finger_velocity=[0.0, -0.02],
)

# finger friction 0.4, an L with a shorter lower arm: the wedging impact
# sticks both contacts, and no mode pair is consistent with both pushing;
# edge 3 alone rolls on while edge 2 separates (lift_off at the impact)
HANDOVER["ellipse-L-stick-liftoff-friction"] = _push(
    {"type": "ellipse", "a": 0.012, "b": 0.007, "angle": 0.4},
    [[0.0, 0.0], [0.035, 0.0], [0.035, 0.02], [0.02, 0.02], [0.02, 0.06], [0.0, 0.06]],
    {"edge": 2, "s": -0.018, "u": -1.3},
    [{"duration": 0.5, "acceleration": [-0.4, -0.2]}, {"duration": 0.3, "acceleration": [0.6, 0.0]}],
    0.8,
    finger_velocity=[0.0, -0.02],
    contact_friction=0.4,
)

# an ellipse object (the contact point moves on the outline, no edges): the
# finger brakes harder than support friction stops it, loses it, catches it
# again while it still slides and spins, and loses it once more as it
# turns off sideways
HANDOVER["disk-ellipse-brake"] = {
    "finger": copy.deepcopy(DISK),
    "object": {"type": "ellipse", "a": 0.04, "b": 0.025, "mass": 0.2},
    "support_friction": 0.2,
    "contact_friction": 0.0,
    "gravity": 9.81,
    "contact": {"s": -1.2, "u": HALF_PI},
    "finger_motion": [
        {"duration": 0.1, "acceleration": [0.0, 1.0]},
        {"duration": 0.03, "acceleration": [0.0, -6.0]},
        {"duration": 0.37, "acceleration": [0.5, 3.0]},
    ],
    "duration": 0.5,
    "sample_rate": 50,
    "finger_velocity": [0.0, 0.1],
}

# ... with finger friction (0.3): rolling, lost, caught again with a
# Coulomb impact, rolling, then sliding on the ellipse
HANDOVER["disk-ellipse-brake-friction"] = dict(
    copy.deepcopy(HANDOVER["disk-ellipse-brake"]), contact_friction=0.3, duration=0.32
)
HANDOVER["disk-ellipse-brake-friction"]["finger_motion"][2]["duration"] = 0.19
# ... on to 0.5 s: sliding on the ellipse, it is lost again as it turns off
# sideways (the break leaves no closing normal velocity to touch again on)
HANDOVER["disk-ellipse-brake-friction-lost"] = dict(copy.deepcopy(HANDOVER["disk-ellipse-brake"]), contact_friction=0.3)

# the same brake and catch with an ellipse finger and with a flat pusher
# (normal tilted), frictionless and with finger friction (0.3)
for _name, _finger, _u in (
    ("ellipse-ellipse-brake", ELLIPSE, HALF_PI),
    ("line-ellipse-brake", {"type": "line", "normal": [-0.2, 1.0]}, 0.0),
):
    HANDOVER[_name] = dict(copy.deepcopy(HANDOVER["disk-ellipse-brake"]), finger=copy.deepcopy(_finger))
    HANDOVER[_name]["contact"]["u"] = _u
    HANDOVER[_name + "-friction"] = dict(copy.deepcopy(HANDOVER[_name]), contact_friction=0.3)

# flush contact with finger friction (0.3): the corner slides on the line
# until the edge lands flush (a sticking impact), then the finger's
# acceleration along the line makes the flush edge slide, roll again when
# its slip stops and slide the other way
HANDOVER["line-box-pivot-friction"] = _push(
    {"type": "line", "normal": [0.0, 1.0]},
    BOX,
    {"vertex": 0, "u": 0.0, "theta": 0.3},
    [
        {"duration": 0.25, "acceleration": [0.0, 0.5]},
        {"duration": 0.15, "acceleration": [0.8, 0.5]},
        {"duration": 0.2, "acceleration": [-0.8, 0.5]},
    ],
    0.6,
    mu=0.3,
    contact_friction=0.3,
)
# ... the finger moving along the line: the landing's impulse is on the
# cone's edge (a sliding impact) and the flush edge slides on
HANDOVER["line-box-pivot-friction-sliding"] = _push(
    {"type": "line", "normal": [0.0, 1.0]},
    BOX,
    {"vertex": 0, "u": 0.0, "theta": 0.3},
    [{"duration": 0.5, "acceleration": [0.0, 0.5]}],
    0.5,
    mu=0.3,
    contact_friction=0.3,
    finger_velocity=[0.15, 0.0],
)
# ... flush at the start, lifting off one corner at once, which rolls,
# slides, and lands the next edge flush
HANDOVER["line-triangle-liftoff-friction"] = dict(
    copy.deepcopy(HANDOVER["line-triangle-liftoff"]), contact_friction=0.3
)
# ... the finger moving along the line: the flush edge slides, and the
# corner it keeps slides on
HANDOVER["line-triangle-liftoff-friction-sliding"] = dict(
    copy.deepcopy(HANDOVER["line-triangle-liftoff-friction"]), finger_velocity=[0.1, 0.0]
)
# ... lost flush and regained flush
HANDOVER["line-box-brake-friction"] = dict(copy.deepcopy(HANDOVER["line-box-brake"]), contact_friction=0.3)

# the wedge (finger friction, both contacts sticking): a disk pushed into
# the L's reflex corner (friction 0.4) touches edge 3, lets go of edge 2,
# touches it again and slides into the corner until both contacts stick;
# wedged, the block moves with the finger until the finger turns away and
# both contacts let go (contact_break)
HANDOVER["disk-L-wedge-friction"] = {
    "finger": {"type": "disk", "radius": 0.005071248665809453},
    "object": {"type": "polygon", "vertices": copy.deepcopy(L_SHAPE), "mass": 0.1},
    "support_friction": 0.0,
    "contact_friction": 0.4,
    "gravity": 9.81,
    "contact": {"edge": 2, "s": -0.006646302096776766 + 0.00140842767555966, "u": -HALF_PI},
    "finger_velocity": [0.0, -0.02],
    "finger_motion": [
        {"duration": 0.3, "acceleration": [-0.7146014511000479, -0.5409292766718752]},
        {"duration": 0.3, "acceleration": [0.8, 0.0]},
    ],
    "duration": 0.6,
    "sample_rate": 100,
}
# ... an ellipse finger (friction 1.0) whose impact at edge 3 sticks both
# contacts at once; wedged, it carries the block through the finger's
# turn until no force within both cones holds it: both slide, and edge 3
# lets go (lift_off)
HANDOVER["ellipse-L-wedge-impact-friction"] = {
    "finger": {"type": "ellipse", "a": 0.012, "b": 0.0078125, "angle": 1.0},
    "object": {
        "type": "polygon",
        "vertices": [
            [0.0, 0.0],
            [0.06, 0.0],
            [0.06, 0.0234375],
            [0.0234375, 0.0234375],
            [0.0234375, 0.06],
            [0.0, 0.06],
        ],
        "mass": 0.1,
    },
    "support_friction": 0.3,
    "contact_friction": 1.0,
    "gravity": 9.81,
    "contact": {"edge": 2, "s": -0.016265776699029125, "u": -HALF_PI},
    "finger_velocity": [0.00809209501350934, -0.01828983319476526],
    "finger_motion": [
        {"duration": 0.3, "acceleration": [-0.4835663694659638, -0.7606993928757317]},
        {"duration": 0.3, "acceleration": [0.8, 0.0]},
    ],
    "duration": 0.6,
    "sample_rate": 100,
}

HANDOVER_NAMES = list(HANDOVER)


def mirrored(sc):
    """The scene reflected in the y axis (x -> -x): vertices reversed, so
    vertex k -> n - 1 - k and edge i -> n - 2 - i (mod n); an ellipse
    object's parameter s -> pi - s."""
    d = copy.deepcopy(sc)
    f = d["finger"]
    if f["type"] == "ellipse":
        f["angle"] = -f.get("angle", 0.0)
    elif f["type"] == "line":
        f["normal"] = [-f["normal"][0], f["normal"][1]]
    c = d["contact"]
    c["u"] = -c["u"] if f["type"] == "line" else math.pi - c["u"]
    if d["object"]["type"] == "ellipse":
        # symmetric in its own y axis: (a cos s, b sin s) -> (a cos(pi - s), b sin(pi - s))
        c["s"] = math.pi - c["s"]
    elif "vertex" in c:
        n = len(d["object"]["vertices"])
        d["object"]["vertices"] = [[-x, y] for x, y in d["object"]["vertices"]][::-1]
        c["vertex"] = n - 1 - c["vertex"]
        # body x axis reflected: R(theta) diag(-1, 1) = diag(-1, 1) R(-theta)
        c["theta"] = -c["theta"]
    else:
        n = len(d["object"]["vertices"])
        d["object"]["vertices"] = [[-x, y] for x, y in d["object"]["vertices"]][::-1]
        c["edge"] = (n - 2 - c["edge"]) % n
        if "s" in c:
            c["s"] = -c["s"]
    fv = d.get("finger_velocity", [0.0, 0.0])
    d["finger_velocity"] = [-fv[0], fv[1]]
    for m in d["finger_motion"]:
        m["acceleration"] = [-m["acceleration"][0], m["acceleration"][1]]
    if "object_velocity" in d:
        ov = d["object_velocity"]
        d["object_velocity"] = {"omega": -ov.get("omega", 0.0), "v_t": -ov.get("v_t", 0.0)}
    return d


def mirror_vertex(n, k):
    return -1 if k < 0 else n - 1 - k


def mirror_edge(n, i):
    return -1 if i < 0 else (n - 2 - i) % n


@functools.cache
def reference(name):
    """The reference's result for HANDOVER[name] (computed once per process)."""
    from .handover import reference_simulate_handover

    return reference_simulate_handover(HANDOVER[name])


# third contacts (the block locked in the notch from the instant the
# reference finds the touch): a long ellipse finger in the U's notch slides
# along its floor (edge 4) to the left wall (edge 5), wedges there and turns
# the block until its far end reaches the right wall (edge 3)
THIRD = {
    "ellipse-U-third": _push(
        {"type": "ellipse", "a": 0.016, "b": 0.005, "angle": 1.1},
        U_SHAPE,
        {"edge": 4, "s": -0.012, "u": -2.1214372411860545},
        [{"duration": 0.6, "acceleration": [-0.3, 0.0]}],
        0.6,
        mu=0.3,
        finger_velocity=[-0.02, 0.0],
    ),
}
THIRD_NAMES = list(THIRD)


@functools.cache
def third_reference(name):
    from .handover import reference_simulate_handover

    return reference_simulate_handover(THIRD[name])
