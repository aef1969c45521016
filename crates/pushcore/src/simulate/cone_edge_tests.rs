//! Pushes whose rolling force lies exactly on the friction cone's edge (a
//! flat pusher accelerating at a tangential/normal ratio of exactly
//! `contact_friction`, no support friction): rolling and sliding without
//! slip acceleration are both consistent there, and the contact rolls,
//! without flipping between the two on roundoff.

use super::*;
use serde_json::json;

/// A chevron (reflex corner 1) on a line finger along +y, on its two tips
/// (corners 0 and 2, `theta` 0) or pivoting on tip 0 (`theta` 0.2), the
/// finger moving at 0.05 m/s and accelerating at `(ax, 0.5)`.
fn chevron(ax: f64, theta: f64) -> Scenario {
    let v = json!({
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "mass": 0.2, "vertices": [[0.0, 0.0], [0.02, 0.01], [0.04, 0.0], [0.02, 0.03]]},
        "support_friction": 0.0,
        "contact_friction": 0.2,
        "contact": {"vertex": 0, "u": 0.0, "theta": theta},
        "finger_velocity": [0.0, 0.05],
        "finger_motion": [{"duration": 0.5, "acceleration": [ax, 0.5]}],
        "duration": 0.5,
        "sample_rate": 50
    });
    Scenario::from_json_str(&v.to_string()).unwrap()
}

/// A 4 x 3 cm box flush on a line finger along +y, pushed from rest (or
/// moving at `v0`) at `(ax, 0.5)`.
fn flush_box(ax: f64, v0: [f64; 2]) -> Scenario {
    let v = json!({
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "mass": 0.2, "vertices": [[0.0, 0.0], [0.04, 0.0], [0.04, 0.03], [0.0, 0.03]]},
        "support_friction": 0.0,
        "contact_friction": 0.2,
        "contact": {"edge": 0, "u": 0.0},
        "finger_velocity": v0,
        "finger_motion": [{"duration": 0.5, "acceleration": [ax, 0.5]}],
        "duration": 0.5,
        "sample_rate": 50
    });
    Scenario::from_json_str(&v.to_string()).unwrap()
}

/// Rolling at every sample from `from` on, the object moving with the
/// finger, and the finger's force (per unit mass the finger's
/// acceleration, no support friction) on the cone's edge: normal 0.5 and
/// tangential 0.2 times that. No corner below the finger's line at any
/// sample, and every impact dissipates (the finger's frame).
fn rolls_with_the_finger(sc: &Scenario, tr: &Trajectory, from: f64) {
    let m = sc.object.mass.mass;
    let setup = Setup::new(sc).unwrap();
    let ObjectShape::Polygon(p) = &sc.object.shape else { panic!("a polygon") };
    for k in 0..tr.len() {
        let rel = Vec2::new(tr.x[k] - tr.finger_x[k], tr.y[k] - tr.finger_y[k]);
        let low = p.vertices.iter().map(|v| (rel + rotate(tr.theta[k], *v)).y).fold(f64::INFINITY, f64::min);
        assert!(low >= -1e-9, "sample {k}: a corner {low:e} m below the line");
    }
    let rho2 = sc.object.mass.rho * sc.object.mass.rho;
    for e in tr.events.iter().filter(|e| e.before.is_some()) {
        let (b, a) = (e.before.unwrap(), &e.state[3..]);
        let (_, vf, _) = setup.motion.at(e.t);
        let ke = |v: &[f64]| (v[0] - vf.x).powi(2) + (v[1] - vf.y).powi(2) + rho2 * v[2] * v[2];
        assert!(ke(a) <= ke(&b), "{}: {b:?} -> {a:?}", e.t);
        let j = e.impulse.unwrap();
        assert!(j.normal >= 0.0 && j.tangential.abs() <= 0.2 * j.normal + 1e-12, "{j:?}");
    }
    let mut n = 0;
    for k in (0..tr.len()).filter(|&k| tr.t[k] > from) {
        assert_eq!(tr.mode[k], Mode::Rolling, "sample {k}");
        if tr.second_feature[k] != Feature::None {
            assert_eq!(tr.second_mode[k], Mode::Rolling, "sample {k}");
        }
        // (The second corner's gap, closed at an impact to its event's
        // accuracy, is held by its stabilisation: a turning of some 1e-9
        // rad/s that dies out at 20/s.)
        let (_, vf, _) = setup.motion.at(tr.t[k]);
        assert!((Vec2::new(tr.vx[k], tr.vy[k]) - vf).norm() < 1e-9 && tr.omega[k].abs() < 1e-8, "sample {k}");
        let total = tr.normal_force[k] + tr.second_normal_force[k];
        assert!((total - 0.5 * m).abs() < 1e-9, "sample {k}: {total}");
        assert!(tr.normal_force[k] >= 0.0 && tr.second_normal_force[k] >= 0.0);
        n += 1;
    }
    assert!(n > 10);
}

#[test]
fn a_flat_pusher_on_two_corners_at_the_cone_edge_ratio_rolls_without_flipping() {
    for ax in [0.1, -0.1] {
        let sc = chevron(ax, 0.0);
        let tr = simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{ax}: {}", tr.message);
        let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, [EventKind::End], "{ax}");
        assert!(tr.second_feature.iter().all(|&f| f == Feature::Vertex(2)));
        rolls_with_the_finger(&sc, &tr, -1.0);
    }
    // Pivoting on one tip until the other lands: the impact sticks it, and
    // from there it rolls on both.
    let sc = chevron(0.1, 0.2);
    let tr = simulate(&sc).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    let land = tr.events.iter().find(|e| e.kind == EventKind::SecondContact).expect("a landing");
    assert!(tr.events.iter().filter(|e| e.t > land.t).all(|e| e.kind == EventKind::End), "{:?}", tr.events);
    rolls_with_the_finger(&sc, &tr, land.t);
}

#[test]
fn a_flush_box_pushed_at_the_cone_edge_ratio_rolls_without_flipping() {
    let m = 0.2;
    for ax in [0.1, -0.1] {
        for v0 in [[0.0, 0.0], [0.0, 0.05]] {
            let sc = flush_box(ax, v0);
            let tr = simulate(&sc).unwrap();
            assert_eq!(tr.status, 0, "{}", tr.message);
            let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
            assert_eq!(kinds, [EventKind::End], "{ax} {v0:?}");
            rolls_with_the_finger(&sc, &tr, -1.0);
            // On the cone's edge: |tau| = mu_c lambda.
            for k in 0..tr.len() {
                assert!((tr.tangential_force[k].abs() - 0.2 * tr.normal_force[k]).abs() < 1e-9 * m, "sample {k}");
            }
        }
    }
    // Just outside the cone it slides from the start, just inside it rolls.
    for (ax, mode) in [(0.1 * (1.0 + 1e-3), Mode::Sliding), (0.1 * (1.0 - 1e-3), Mode::Rolling)] {
        let tr = simulate(&flush_box(ax, [0.0, 0.0])).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        assert!(tr.mode.iter().all(|&md| md == mode), "{ax}");
        assert!(tr.events.iter().all(|e| e.kind != EventKind::ModeChange), "{ax}");
    }
}
