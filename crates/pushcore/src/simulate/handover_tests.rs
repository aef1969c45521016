//! Physics checks of the hand-overs: no part of the outline inside the
//! finger, active gaps zero, pushing normal forces, continuity through
//! hand-overs that are not impacts, dissipative impacts, mirror symmetry,
//! `stop_on` reproducing the pushes that ended at the first event.

use super::*;
use crate::scenario::LEGACY_STOP_ON;
use serde_json::json;

fn run(v: serde_json::Value) -> (Scenario, Trajectory) {
    let sc = Scenario::from_json_str(&v.to_string()).unwrap();
    let tr = simulate(&sc).unwrap();
    (sc, tr)
}

/// The polygon's world corners at sample `k`.
fn corners(sc: &Scenario, tr: &Trajectory, k: usize) -> Vec<Vec2> {
    let ObjectShape::Polygon(p) = &sc.object.shape else { panic!("a polygon") };
    let pos = Vec2::new(tr.x[k], tr.y[k]);
    p.vertices.iter().map(|v| pos + rotate(tr.theta[k], *v)).collect()
}

/// Signed gap of a world point's edge `[a, b]` (or the point) from the finger.
fn outline_gap(sc: &Scenario, tr: &Trajectory, k: usize) -> f64 {
    let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
    let c = corners(sc, tr, k);
    let n = c.len();
    match sc.finger {
        Finger::Line { normal } => c.iter().map(|p| normal.dot(&(p - pf))).fold(f64::INFINITY, f64::min),
        Finger::Disk { radius } => (0..n)
            .map(|i| crate::geometry::finger::point_segment_distance(pf, c[i], c[(i + 1) % n]) - radius)
            .fold(f64::INFINITY, f64::min),
        Finger::Ellipse { .. } => unreachable!(),
    }
}

/// The gap at the active feature: zero while in contact.
fn active_gap(sc: &Scenario, tr: &Trajectory, k: usize) -> f64 {
    let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
    let c = corners(sc, tr, k);
    let n = c.len();
    match (tr.feature[k], &sc.finger) {
        (Feature::Vertex(j), Finger::Disk { radius }) => ((c[j] - pf).norm() - radius).abs(),
        (Feature::Vertex(j), Finger::Line { normal }) => normal.dot(&(c[j] - pf)).abs(),
        (Feature::Flush(i), Finger::Line { normal }) => {
            normal.dot(&(c[i] - pf)).abs().max(normal.dot(&(c[(i + 1) % n] - pf)).abs())
        }
        (Feature::Edge(i), Finger::Disk { radius }) => {
            let e = (c[(i + 1) % n] - c[i]).normalize();
            (cross(e, pf - c[i]).abs() - radius).abs()
        }
        _ => 0.0,
    }
}

fn check_physics(sc: &Scenario, tr: &Trajectory) {
    assert!(tr.status == 0, "{}", tr.message);
    for k in 0..tr.len() {
        let g = outline_gap(sc, tr, k);
        assert!(g >= -1e-9, "sample {k}: the outline is {g:e} m inside the finger");
        assert!(active_gap(sc, tr, k) <= 1e-9, "sample {k}: active gap {:e}", active_gap(sc, tr, k));
        assert!(tr.normal_force[k] >= -1e-9, "sample {k}: pulling force {}", tr.normal_force[k]);
    }
}

/// Kinetic energy per unit mass in the finger's frame (the finger is driven).
fn energy(v: [f64; 3], vf: Vec2, rho2: f64) -> f64 {
    0.5 * ((v[0] - vf.x).powi(2) + (v[1] - vf.y).powi(2) + rho2 * v[2] * v[2])
}

fn corner_push() -> serde_json::Value {
    json!({
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "mass": 0.1, "vertices": [[0, 0], [0.04, 0], [0.04, 0.03], [0, 0.03]]},
        "support_friction": 0.3,
        "contact": {"edge": 0, "s": 0.015, "u": std::f64::consts::FRAC_PI_2},
        "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.3]}],
        "duration": 0.8,
        "sample_rate": 2000
    })
}

fn box_pivot(normal: [f64; 2], theta: f64, mirror: bool) -> serde_json::Value {
    let mut vs = vec![[-0.02, -0.015], [0.02, -0.015], [0.02, 0.015], [-0.02, 0.015]];
    let (mut vertex, mut th, mut nx) = (0, theta, normal[0]);
    if mirror {
        // x -> -x, the order reversed to stay counter-clockwise: corner k
        // becomes corner 3 - k.
        vs = vs.iter().rev().map(|v| [-v[0], v[1]]).collect();
        vertex = 3;
        th = -theta;
        nx = -nx;
    }
    json!({
        "finger": {"type": "line", "normal": [nx, normal[1]]},
        "object": {"type": "polygon", "mass": 0.1, "vertices": vs},
        "support_friction": 0.3,
        "contact": {"vertex": vertex, "u": 0.0, "theta": th},
        "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.3]}],
        "duration": 1.0,
        "sample_rate": 1000
    })
}

#[test]
fn a_disk_rolls_round_a_corner_and_lets_go_keeping_contact_physical() {
    let (sc, tr) = run(corner_push());
    check_physics(&sc, &tr);
    let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
    assert_eq!(kinds[..2], [EventKind::Vertex, EventKind::ContactBreak]);
    assert!(tr.feature.contains(&Feature::Vertex(1)) && tr.feature.contains(&Feature::None));
    // Continuity through the non-impact hand-overs: no jump between samples
    // larger than the motion over a sample interval.
    for k in 1..tr.len() {
        let dt = tr.t[k] - tr.t[k - 1];
        let dp = ((tr.x[k] - tr.x[k - 1]).powi(2) + (tr.y[k] - tr.y[k - 1]).powi(2)).sqrt();
        let v = tr.vx[k].hypot(tr.vy[k]).max(tr.vx[k - 1].hypot(tr.vy[k - 1]));
        assert!(dp <= 1.5 * v * dt + 1e-12, "jump {dp:e} at sample {k}");
        assert!(
            (tr.theta[k] - tr.theta[k - 1]).abs() <= 1.5 * tr.omega[k].abs().max(tr.omega[k - 1].abs()) * dt + 1e-12
        );
    }
}

#[test]
fn a_line_finger_pivots_until_flush_with_a_dissipative_impact() {
    for normal in [[0.0, 1.0], [0.2, 1.0]] {
        let (sc, tr) = run(box_pivot(normal, 0.3, false));
        check_physics(&sc, &tr);
        let flush: Vec<_> = tr.events.iter().filter(|e| e.kind == EventKind::Flush).collect();
        assert_eq!(flush.len(), 1, "{:?}", tr.events);
        let e = flush[0];
        let (_, vf, _) = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration).at(e.t);
        let rho2 = sc.object.mass.rho.powi(2);
        let before = e.before.unwrap();
        let after = [e.state[3], e.state[4], e.state[5]];
        assert!(energy(after, vf, rho2) <= energy(before, vf, rho2));
        let j = e.impulse.unwrap();
        assert!(j.normal > 0.0 && j.tangential == 0.0);
        // The impulse is along the finger's normal (frictionless).
        let dv = Vec2::new(after[0] - before[0], after[1] - before[1]);
        let n = Vec2::new(normal[0], normal[1]).normalize();
        assert!(cross(n, dv).abs() <= 1e-12 * dv.norm());
        assert!(after[2].abs() < 1e-12);
        assert!(matches!(tr.feature.last(), Some(Feature::Flush(0))));
    }
}

#[test]
fn the_pivot_is_mirror_symmetric_through_the_flush_impact() {
    let (_, a) = run(box_pivot([0.2, 1.0], 0.3, false));
    let (_, b) = run(box_pivot([0.2, 1.0], 0.3, true));
    assert_eq!(a.events.len(), b.events.len());
    for (ea, eb) in a.events.iter().zip(&b.events) {
        assert_eq!(ea.kind, eb.kind);
        assert!((ea.t - eb.t).abs() < 1e-9, "{} vs {}", ea.t, eb.t);
    }
    for k in 0..a.len() {
        assert!((a.x[k] + b.x[k]).abs() < 1e-9 && (a.y[k] - b.y[k]).abs() < 1e-9, "sample {k}");
        assert!((a.theta[k] + b.theta[k]).abs() < 1e-8, "sample {k}");
        assert_eq!(a.feature[k].as_str(), b.feature[k].as_str());
    }
}

#[test]
fn stop_on_reproduces_the_push_that_ended_at_its_first_event() {
    let (sc, full) = run(corner_push());
    let mut legacy = sc.clone();
    legacy.stop_on = LEGACY_STOP_ON.to_vec();
    let stopped = simulate(&legacy).unwrap();
    assert_eq!(stopped.status, 1);
    let n = stopped.len();
    assert_eq!(stopped.t[..], full.t[..n]);
    assert_eq!(stopped.u[..], full.u[..n]);
    assert_eq!(stopped.x[..], full.x[..n]);
    assert_eq!(stopped.theta[..], full.theta[..n]);
    assert_eq!(stopped.events[0].t, full.events[0].t);
    assert_eq!(stopped.events[0].u, full.events[0].u);
}

#[test]
fn bad_corner_inputs_name_the_field() {
    let field = |v: serde_json::Value| match Scenario::from_json_str(&v.to_string()).and_then(|sc| simulate(&sc)) {
        Err(Error::Invalid { field, .. }) => field,
        other => panic!("not an input error: {other:?}"),
    };
    let mut v = corner_push();
    v["contact"] = json!({"vertex": 4, "u": 0.0, "theta": 0.0});
    assert_eq!(field(v.clone()), "contact.vertex");
    v["contact"] = json!({"vertex": 1, "u": std::f64::consts::FRAC_PI_2, "theta": 1.0});
    assert_eq!(field(v.clone()), "contact.theta");
    let mut v = corner_push();
    v["stop_on"] = json!(["corner"]);
    assert_eq!(field(v), "stop_on[0]");
    assert_eq!(field(box_pivot([0.0, 1.0], -0.3, false)), "contact.theta");
}

#[test]
fn a_disk_hands_a_nonagon_from_corner_to_edge_to_corner_with_and_without_friction() {
    let gon: Vec<[f64; 2]> = (0..9)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 9.0;
            [0.03 * a.cos(), 0.03 * a.sin()]
        })
        .collect();
    for (ay, mu_c) in [(0.05, 0.0), (0.05, 0.5), (0.15, 0.0), (0.15, 0.5)] {
        let (sc, tr) = run(json!({
            "finger": {"type": "disk", "radius": 0.01},
            "object": {"type": "polygon", "mass": 0.1, "vertices": gon},
            "support_friction": 0.3,
            "contact_friction": mu_c,
            "contact": {"vertex": 0, "u": std::f64::consts::PI, "theta": 0.1},
            "finger_motion": [{"duration": 2.0, "acceleration": [-0.3, ay]}],
            "duration": 2.0,
            "sample_rate": 1000
        }));
        check_physics(&sc, &tr);
        let kinds: Vec<_> = tr.events.iter().filter(|e| e.kind != EventKind::ModeChange).map(|e| e.kind).collect();
        assert_eq!(kinds[..3], [EventKind::Edge, EventKind::Vertex, EventKind::ContactBreak], "{ay} {mu_c}");
        // The contact mode obeys Coulomb on the corner as on the edges.
        for k in 0..tr.len() {
            if tr.feature[k] != Feature::None {
                assert!(tr.tangential_force[k].abs() <= mu_c * tr.normal_force[k] * (1.0 + 1e-9) + 1e-12);
            }
        }
    }
}

#[test]
fn a_braking_finger_catches_the_object_again_disk_on_an_edge_and_line_flush() {
    // The finger brakes harder than friction stops the object, then catches
    // it at rest: the free run's step must not carry the finger through it,
    // and a line finger flush on a box breaks and lands flush directly.
    let box_ = [[0.02, -0.015], [0.02, 0.015], [-0.02, 0.015], [-0.02, -0.015]];
    for (finger, contact) in [
        (json!({"type": "disk", "radius": 0.01}), json!({"edge": 0, "s": 0.0, "u": std::f64::consts::PI})),
        (json!({"type": "line", "normal": [-1.0, 0.0]}), json!({"edge": 0, "u": 0.0})),
    ] {
        let (sc, tr) = run(json!({
            "finger": finger,
            "object": {"type": "polygon", "mass": 0.2, "vertices": box_},
            "support_friction": 0.3,
            "contact": contact,
            "finger_velocity": [-0.1, 0.0],
            "finger_motion": [
                {"duration": 0.1, "acceleration": [-1.0, 0.0]},
                {"duration": 0.05, "acceleration": [6.0, 0.0]},
                {"duration": 0.35, "acceleration": [-2.0, 0.0]}
            ],
            "duration": 0.5,
            "sample_rate": 200
        }));
        assert_eq!(tr.status, 0, "{}", tr.message);
        check_physics(&sc, &tr);
        let kinds: Vec<_> = tr.events.iter().filter(|e| e.kind != EventKind::ModeChange).map(|e| e.kind).collect();
        assert_eq!(kinds, [EventKind::ContactBreak, EventKind::Contact, EventKind::End], "{:?}", sc.finger);
        assert!(matches!(tr.events[1].to.feature, Feature::Edge(0) | Feature::Flush(0)), "{:?}", tr.events[1]);
    }
}

/// A disk finger sliding along the inner edge 2 of an L into its corner.
fn wedge_push(mu_c: f64, turn: [f64; 2]) -> serde_json::Value {
    json!({
        "finger": {"type": "disk", "radius": 0.008},
        "object": {"type": "polygon", "mass": 0.1,
                   "vertices": [[0, 0], [0.06, 0], [0.06, 0.02], [0.02, 0.02], [0.02, 0.06], [0, 0.06]]},
        "support_friction": 0.3,
        "contact_friction": mu_c,
        "contact": {"edge": 2, "s": -0.008, "u": -std::f64::consts::FRAC_PI_2},
        "finger_velocity": [-0.05, -0.05],
        "finger_motion": [{"duration": 0.4, "acceleration": [0.0, 0.0]}, {"duration": 0.4, "acceleration": turn}],
        "duration": 0.8,
        "sample_rate": 500
    })
}

/// The second contact's gap (m): the disk's distance to its edge's line, or
/// to its corner, less the radius.
fn second_gap(sc: &Scenario, tr: &Trajectory, k: usize) -> f64 {
    let Finger::Disk { radius } = sc.finger else { unreachable!() };
    let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
    let c = corners(sc, tr, k);
    let n = c.len();
    match tr.second_feature[k] {
        Feature::Edge(j) => {
            let e = (c[(j + 1) % n] - c[j]).normalize();
            cross(e, pf - c[j]).abs() - radius
        }
        Feature::Vertex(j) => (c[j] - pf).norm() - radius,
        _ => 0.0,
    }
}

#[test]
fn a_disk_wedged_in_a_concave_corner_pushes_on_both_edges_until_one_lets_go() {
    let (sc, tr) = run(wedge_push(0.0, [0.4, 0.0]));
    check_physics(&sc, &tr);
    let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
    assert_eq!(kinds, [EventKind::SecondContact, EventKind::LiftOff, EventKind::End]);
    let touch = &tr.events[0];
    assert_eq!(touch.second.map(|f| f.feature), Some(Feature::Edge(3)));
    assert!(touch.impulse.is_some_and(|j| j.normal > 0.0));
    let lift = &tr.events[1];
    assert_eq!((lift.to.feature, lift.second.map(|f| f.feature)), (Feature::Edge(2), Some(Feature::Edge(3))));
    let mut two = 0;
    for k in 0..tr.len() {
        if tr.second_feature[k] == Feature::None {
            assert!(tr.second_u[k].is_nan() && tr.second_normal_force[k] == 0.0);
            continue;
        }
        two += 1;
        assert!(second_gap(&sc, &tr, k).abs() < 1e-9, "sample {k}: second gap {:e}", second_gap(&sc, &tr, k));
        assert!(tr.second_normal_force[k] >= 0.0 && tr.normal_force[k] >= 0.0);
        let t = tr.t[k];
        assert!(t > touch.t && t < lift.t + 1e-9);
    }
    assert!(two > 100);
}

#[test]
fn wedged_with_finger_friction_both_contacts_roll_and_the_block_moves_with_the_finger() {
    let (sc, tr) = run(wedge_push(0.4, [-0.3, -0.3]));
    check_physics(&sc, &tr);
    let mu_c = sc.contact_friction;
    let mut jammed = 0;
    for k in 0..tr.len() {
        let two = tr.second_feature[k] != Feature::None;
        if two && tr.mode[k] == Mode::Rolling && tr.second_mode[k] == Mode::Rolling {
            jammed += 1;
            // Both rolling: the object's velocity is the finger's (no slip at
            // two points of a translating finger), forces inside both cones.
            let vf = Vec2::new(tr.finger_x[k] - tr.finger_x[k - 1], tr.finger_y[k] - tr.finger_y[k - 1]) * 500.0;
            assert!((Vec2::new(tr.vx[k], tr.vy[k]) - vf).norm() < 2e-3 * 0.3 + 1e-9, "sample {k}");
            assert!(tr.omega[k].abs() < 1e-9, "sample {k}: omega {}", tr.omega[k]);
            assert!(tr.tangential_force[k].abs() <= mu_c * tr.normal_force[k] + 1e-12);
            assert!(tr.second_normal_force[k] >= 0.0);
        }
    }
    assert!(jammed > 50, "{jammed} samples with both contacts rolling");
}

#[test]
fn a_scenario_built_with_zero_duration_gives_its_start_without_panicking() {
    // The parser refuses `duration: 0`; a Scenario built in Rust may still carry it.
    let mut sc = Scenario::from_json_str(&corner_push().to_string()).unwrap();
    sc.duration = 0.0;
    let tr = simulate_at(&sc, &[0.0]).unwrap();
    assert_eq!(tr.status, 0);
    assert_eq!(tr.t, vec![0.0]);
}

#[test]
fn a_finger_moving_along_the_contact_edge_from_rest_lets_go_and_leaves_the_object() {
    // The finger's acceleration along the edge's tangent: no push, so the
    // contact breaks at once and the object stays at rest (the initial-motion
    // problem's normal force is round-off, not a push).
    for (verts, mu_c) in
        [(json!([[0, 0], [0.04, 0], [0.04, 0.03], [0, 0.03]]), 0.0), (json!([[0, 0], [0.05, 0], [0.03, 0.03]]), 0.3)]
    {
        let mut v = corner_push();
        v["object"]["vertices"] = verts;
        v["contact_friction"] = json!(mu_c);
        v["finger_motion"] = json!([{"duration": 0.8, "acceleration": [0.3, 0.0]}]);
        let (sc, tr) = run(v);
        assert_eq!(tr.status, 0, "{}", tr.message);
        let kinds: Vec<EventKind> = tr.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, vec![EventKind::ContactBreak, EventKind::End]);
        let k = tr.len() - 1;
        let moved = (tr.x[k] - tr.x[0]).abs().max((tr.y[k] - tr.y[0]).abs()).max((tr.theta[k] - tr.theta[0]).abs());
        assert!(moved < 1e-15, "the object moved by {moved}");
        // The finger slides along the edge, then past its corner: never inside.
        assert!((0..tr.len()).all(|k| outline_gap(&sc, &tr, k) >= -1e-9));
    }
}
