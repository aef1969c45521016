//! A flat pusher on three or more corners on one line (an upside-down
//! table's four feet, a stool's): the two-point contact of the extreme two,
//! the corners between touching with no force of their own.

use super::*;
use serde_json::{json, Value};

/// A table 8 cm wide, upside down: legs 1.5 cm wide and 2 cm long, corners
/// 0, 1, 4 and 5 on its bottom line y = -0.02.
const TABLE: [[f64; 2]; 8] = [
    [-0.04, -0.02],
    [-0.025, -0.02],
    [-0.025, 0.0],
    [0.025, 0.0],
    [0.025, -0.02],
    [0.04, -0.02],
    [0.04, 0.02],
    [-0.04, 0.02],
];

/// A stool 3.2 cm wide and 10 cm tall (feet 0, 1, 4, 5 on y = 0): tall
/// enough for finger friction 0.3 to tip it off one foot.
const STOOL: [[f64; 2]; 12] = [
    [-0.016, 0.0],
    [-0.012, 0.0],
    [-0.012, 0.085],
    [0.012, 0.085],
    [0.012, 0.0],
    [0.016, 0.0],
    [0.016, 0.085],
    [0.02, 0.085],
    [0.02, 0.1],
    [-0.02, 0.1],
    [-0.02, 0.085],
    [-0.016, 0.085],
];

fn push(vertices: &[[f64; 2]], contact: Value, mu_c: f64, motion: Value) -> Value {
    let duration: f64 = motion.as_array().unwrap().iter().map(|p| p["duration"].as_f64().unwrap()).sum();
    json!({
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "mass": 0.2, "vertices": vertices},
        "support_friction": 0.3,
        "contact_friction": mu_c,
        "contact": contact,
        "finger_motion": motion,
        "duration": duration,
        "sample_rate": 200
    })
}

/// The table pivoting on corner 0 (turned 0.2 rad) until its four feet land.
fn table_pivot(mu_c: f64) -> Value {
    push(
        &TABLE,
        json!({"vertex": 0, "u": 0.0, "theta": 0.2}),
        mu_c,
        json!([{"duration": 0.6, "acceleration": [0.0, 0.3]}]),
    )
}

fn run(v: &Value) -> (Scenario, Trajectory) {
    let sc = Scenario::from_json_str(&v.to_string()).unwrap();
    let tr = simulate(&sc).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    (sc, tr)
}

/// Every corner's height above the line at each sample (the whole outline:
/// a polygon's nearest point to a line is a corner).
fn heights(sc: &Scenario, tr: &Trajectory) -> Vec<Vec<f64>> {
    let setup = Setup::new(sc).unwrap();
    (0..tr.len())
        .map(|k| {
            let pos = Vec2::new(tr.x[k] - tr.finger_x[k], tr.y[k] - tr.finger_y[k]);
            setup.geo.vertices.iter().map(|v| (pos + rotate(tr.theta[k], *v)).y).collect()
        })
        .collect()
}

fn kinds(tr: &Trajectory) -> Vec<EventKind> {
    tr.events.iter().map(|e| e.kind).collect()
}

#[test]
fn a_table_pivoting_on_a_foot_lands_on_all_four_and_is_pushed_on_its_outer_two() {
    for mu_c in [0.0, 0.2] {
        let (sc, tr) = run(&table_pivot(mu_c));
        let k = kinds(&tr);
        assert_eq!(k[0], EventKind::SecondContact, "{k:?}");
        assert_eq!(*k.last().unwrap(), EventKind::End);
        assert!(!k.contains(&EventKind::LiftOff) && !k.contains(&EventKind::ContactBreak), "{k:?}");
        let land = &tr.events[0];
        // One impact on the extremes (0 pivoting, 5 the far one).
        assert_eq!((land.from.feature, land.to.feature), (Feature::Vertex(0), Feature::Vertex(0)));
        assert_eq!(land.second.unwrap().feature, Feature::Vertex(5));
        assert_eq!(land.feature, Some(5));
        // Plastic: the object moves with the line after it, without turning,
        // and loses energy in the finger's frame.
        let setup = Setup::new(&sc).unwrap();
        let (_, vf, _) = setup.motion.at(land.t);
        assert!((land.state[4] - vf.y).abs() < 1e-12 && land.state[5].abs() < 1e-12, "{:?}", land.state);
        let b = land.before.unwrap();
        let ke = |vx: f64, vy: f64, w: f64| (vx - vf.x).powi(2) + (vy - vf.y).powi(2) + setup.rho2() * w * w;
        assert!(ke(land.state[3], land.state[4], land.state[5]) < ke(b[0], b[1], b[2]));
        // Nothing inside the finger, all four feet on it after the landing.
        let h = heights(&sc, &tr);
        let mut n_after = 0;
        for (i, hk) in h.iter().enumerate() {
            assert!(hk.iter().all(|&g| g >= -1e-9), "sample {i}: {hk:?}");
            if tr.t[i] > land.t {
                n_after += 1;
                for w in [0, 1, 4, 5] {
                    assert!(hk[w].abs() < 1e-9, "sample {i}, corner {w}: {}", hk[w]);
                }
                assert_eq!((tr.feature[i], tr.second_feature[i]), (Feature::Vertex(0), Feature::Vertex(5)));
                // The finger's force (N) carries the table's acceleration and
                // support friction (its share along the line's normal), without
                // finger friction half on each side (the centroid lies midway).
                let total = tr.normal_force[i] + tr.second_normal_force[i];
                let v = Vec2::new(tr.vx[i], tr.vy[i]);
                let want = 0.2 * (0.3 + 0.3 * 9.81 * v.y / v.norm());
                assert!((total - want).abs() < 1e-6 * want, "sample {i}: {total} {want}");
                assert!(tr.normal_force[i] > 0.0 && tr.second_normal_force[i] > 0.0);
                if mu_c == 0.0 {
                    assert!((tr.normal_force[i] - tr.second_normal_force[i]).abs() < 1e-9);
                }
                assert!(tr.tangential_force[i].abs() <= mu_c * tr.normal_force[i] + 1e-9);
            }
        }
        assert!(n_after > 50, "{n_after}");
    }
}

#[test]
fn the_table_push_is_mirror_symmetric() {
    let (_, a) = run(&table_pivot(0.2));
    // x -> -x: the vertices reversed (corner i -> 7 - i), theta -> -theta,
    // u -> -u (the finger's tangent is (-1, 0)).
    let mirrored: Vec<[f64; 2]> = TABLE.iter().rev().map(|p| [-p[0], p[1]]).collect();
    let mut v = table_pivot(0.2);
    v["object"]["vertices"] = json!(mirrored);
    v["contact"] = json!({"vertex": 7, "u": 0.0, "theta": -0.2});
    let (_, b) = run(&v);
    assert_eq!(kinds(&a), kinds(&b));
    for (p, q) in a.events.iter().zip(&b.events) {
        assert!((p.t - q.t).abs() < 1e-9, "{} {}", p.t, q.t);
    }
    for k in 0..a.len() {
        assert!((a.x[k] + b.x[k]).abs() < 1e-9 && (a.y[k] - b.y[k]).abs() < 1e-9, "sample {k}");
        assert!((a.theta[k] + b.theta[k]).abs() < 1e-9 && (a.omega[k] + b.omega[k]).abs() < 1e-9, "sample {k}");
        let same = |p: f64, q: f64| (p.is_nan() && q.is_nan()) || (p + q).abs() < 1e-9;
        assert!(same(a.u[k], b.u[k]) && same(a.second_u[k], b.second_u[k]), "sample {k}");
        assert!((a.normal_force[k] - b.normal_force[k]).abs() < 1e-9, "sample {k}");
    }
}

#[test]
fn a_start_flush_on_a_leg_is_the_two_point_contact_of_the_outer_feet() {
    let motion = json!([{"duration": 0.3, "acceleration": [0.0, 0.3]}]);
    // Flush on edge 0 (the left leg's foot), on edge 4 (the right one's) and
    // on corner 1 (a foot's inner corner) with the table level: all the
    // same push on corners 0 and 5.
    let starts = [
        json!({"edge": 0, "u": 0.0325}),
        json!({"edge": 4, "u": -0.0325}),
        json!({"vertex": 1, "u": 0.025, "theta": 0.0}),
        json!({"vertex": 0, "u": 0.04, "theta": 0.0}),
    ];
    let runs: Vec<(Scenario, Trajectory)> =
        starts.iter().map(|c| run(&push(&TABLE, c.clone(), 0.0, motion.clone()))).collect();
    let (sc, first) = &runs[0];
    assert_eq!(kinds(first), [EventKind::End]);
    // u runs along -x on this finger (its tangent is (-1, 0)): corner 0 at
    // x = -0.04 is at u = 0.04.
    assert!((first.u[0] - 0.04).abs() < 1e-12 && (first.second_u[0] + 0.04).abs() < 1e-12);
    assert_eq!((first.feature[0], first.second_feature[0]), (Feature::Vertex(0), Feature::Vertex(5)));
    // From rest: the initial-motion problem gives the forces at once.
    assert!((first.normal_force[0] - 0.1 * (0.3 + 0.3 * 9.81)).abs() < 1e-9, "{}", first.normal_force[0]);
    for (i, (_, tr)) in runs.iter().enumerate().skip(1) {
        assert_eq!(kinds(tr), [EventKind::End], "start {i}");
        assert_eq!(tr.second_feature[0], Feature::Vertex(5), "start {i}");
        for k in 0..tr.len() {
            assert!((tr.y[k] - first.y[k]).abs() < 1e-12 && (tr.x[k] - first.x[k]).abs() < 1e-12, "start {i}");
            assert!(tr.theta[k].abs() < 1e-12);
        }
    }
    assert!(heights(sc, first).iter().flatten().all(|&g| g >= -1e-12));
    // A corner start with another corner below the line is still an error.
    let bad = push(&TABLE, json!({"vertex": 1, "u": 0.0, "theta": 0.1}), 0.0, motion);
    match Scenario::from_json_str(&bad.to_string()).and_then(|sc| simulate(&sc)) {
        Err(Error::Invalid { field, .. }) => assert_eq!(field, "contact.theta"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_stool_dragged_sideways_tips_off_a_foot_and_pivots_on_the_other() {
    // Flush on its feet, pushed up, then dragged along +x with finger
    // friction 0.3: the drag's moment about the centroid (its height times
    // the tangential force) outgrows the normal forces' (half the feet's
    // span times the force at the far foot), whose force falls to zero.
    let motion = json!([{"duration": 0.2, "acceleration": [0.0, 0.5]}, {"duration": 0.3, "acceleration": [0.5, 0.5]}]);
    let (sc, tr) = run(&push(&STOOL, json!({"edge": 0, "u": 0.014}), 0.3, motion));
    let k = kinds(&tr);
    let i = k.iter().position(|&e| e == EventKind::LiftOff).unwrap_or_else(|| panic!("{k:?}"));
    let lift = &tr.events[i];
    // A located event inside the second piece, not an impact.
    assert!(lift.t > 0.2 + 1e-6 && lift.before.is_none(), "{}", lift.t);
    assert_eq!((lift.from.feature, lift.to.feature), (Feature::Vertex(0), Feature::Vertex(0)));
    assert_eq!(lift.second.unwrap().feature, Feature::Vertex(5));
    // Its force reaches zero there: the sample before has it small, and
    // continuous (no jump of the state).
    let h = heights(&sc, &tr);
    for (j, hk) in h.iter().enumerate() {
        assert!(hk.iter().all(|&g| g >= -1e-9), "sample {j}: {hk:?}");
        if tr.t[j] > lift.t + 0.01 {
            // Pivoting on corner 0: the other feet (1, 4, 5) above the line,
            // higher the farther they are.
            assert_eq!((tr.feature[j], tr.second_feature[j]), (Feature::Vertex(0), Feature::None));
            assert!(hk[0].abs() < 1e-12 && 0.0 < hk[1] && hk[1] < hk[4] && hk[4] < hk[5], "sample {j}: {hk:?}");
        }
    }
    let j = tr.t.partition_point(|&t| t < lift.t);
    assert!(tr.second_normal_force[j - 1] < 0.05 * tr.normal_force[j - 1]);
    assert!((tr.omega[j] - tr.omega[j - 1]).abs() < 0.5, "{} {}", tr.omega[j - 1], tr.omega[j]);
}

#[test]
fn the_contacts_line_holds_the_corners_between_its_extremes_and_no_others() {
    // (A curved finger's third contact still stops the push: two_point.rs.)
    let setup_v = push(
        &TABLE,
        json!({"vertex": 0, "u": 0.0, "theta": 0.2}),
        0.0,
        json!([{"duration": 0.1, "acceleration": [0.0, 0.3]}]),
    );
    let sc = Scenario::from_json_str(&setup_v.to_string()).unwrap();
    let setup = Setup::new(&sc).unwrap();
    assert!(setup.on_contact_line(0, 5, 1) && setup.on_contact_line(0, 5, 4) && setup.on_contact_line(5, 0, 4));
    assert!(!setup.on_contact_line(0, 1, 4) && !setup.on_contact_line(0, 5, 2) && !setup.on_contact_line(0, 5, 7));
    assert_eq!(setup.line_group(0, 4), vec![0, 1, 4, 5]);
    assert_eq!(setup.line_group(5, 1), vec![0, 1, 4, 5]);
    assert_eq!(setup.line_extremes(0, 4), Some((0, 5)));
    assert_eq!(setup.line_extremes(5, 1), Some((5, 0)));
    assert_eq!(setup.line_extremes(1, 4), Some((0, 5)));
    assert_eq!(setup.line_extremes(4, 1), Some((5, 0)));
    assert_eq!(setup.line_extremes(6, 7), None);
}

#[test]
fn a_free_table_is_caught_on_all_four_feet_at_once() {
    // Flush on its feet, the finger brakes harder than support friction can
    // stop the table (it lets go), then comes back and catches it level: one
    // plastic impact on the outer feet, a `contact` event naming the far one.
    for mu_c in [0.0, 0.2] {
        let motion =
            json!([{"duration": 0.05, "acceleration": [0.0, -4.0]}, {"duration": 0.35, "acceleration": [0.0, 3.0]}]);
        let mut v = push(&TABLE, json!({"edge": 0, "u": 0.0325}), mu_c, motion);
        v["finger_velocity"] = json!([0.0, 0.1]);
        let (sc, tr) = run(&v);
        assert_eq!(kinds(&tr), [EventKind::ContactBreak, EventKind::Contact, EventKind::End]);
        let c = &tr.events[1];
        assert_eq!((c.from.feature, c.to.feature), (Feature::None, Feature::Vertex(0)));
        assert_eq!(c.second.unwrap().feature, Feature::Vertex(5));
        // The table slid straight (no turning): after the impact it moves
        // with the finger along the normal, and the impulse is the mass
        // times the closing speed.
        let setup = Setup::new(&sc).unwrap();
        let (_, vf, _) = setup.motion.at(c.t);
        let b = c.before.unwrap();
        assert!((c.state[4] - vf.y).abs() < 1e-12 && c.state[5].abs() < 1e-12 && (c.state[3] - b[0]).abs() < 1e-12);
        let imp = c.impulse.unwrap();
        assert!((imp.normal - 0.2 * (vf.y - b[1])).abs() < 1e-12 && imp.tangential.abs() < 1e-12, "{imp:?}");
        let h = heights(&sc, &tr);
        for (i, hk) in h.iter().enumerate() {
            assert!(hk.iter().all(|&g| g >= -1e-9), "sample {i}: {hk:?}");
            if tr.t[i] > c.t {
                assert!([0, 1, 4, 5].iter().all(|&w| hk[w].abs() < 1e-9), "sample {i}: {hk:?}");
                assert_eq!(tr.second_feature[i], Feature::Vertex(5));
            }
        }
    }
}

#[test]
fn a_corner_start_with_its_edge_level_on_the_line_starts_flush() {
    // A box on corner 0, not turned: corner 1 touches too, the push starts
    // flush on edge 0 and is the flush start's (u there is the edge's centre).
    let boxv = [[-0.03, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]];
    let motion = json!([{"duration": 0.3, "acceleration": [0.1, 0.3]}]);
    for mu_c in [0.0, 0.2] {
        let (_, a) = run(&push(&boxv, json!({"vertex": 0, "u": 0.03, "theta": 0.0}), mu_c, motion.clone()));
        let (_, b) = run(&push(&boxv, json!({"edge": 0, "u": 0.0}), mu_c, motion.clone()));
        assert_eq!(a.feature[0], Feature::Flush(0));
        assert_eq!(kinds(&a), kinds(&b));
        for k in 0..a.len() {
            assert_eq!(a.feature[k], b.feature[k]);
            assert!((a.x[k] - b.x[k]).abs() < 1e-12 && (a.y[k] - b.y[k]).abs() < 1e-12, "sample {k}");
            assert!((a.u[k] - b.u[k]).abs() < 1e-12 && (a.normal_force[k] - b.normal_force[k]).abs() < 1e-12);
        }
    }
}
