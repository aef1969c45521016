//! The three-point contact's tests: the notch lock against an independent
//! solve, the lift-off instant, a disk in a pocket, finger friction, the solvers.

use super::*;
use serde_json::json;

/// A long ellipse finger slides along the U's notch floor (edge 4) to
/// its left wall (edge 5) and turns the block there until its far end
/// meets the right wall (edge 3): locked. `second`: a second piece's
/// acceleration (after 0.5 s). `mirror`: x -> -x.
fn notch(mirror: bool, second: Option<[f64; 2]>, mu_c: f64) -> Scenario {
    let m = if mirror { -1.0 } else { 1.0 };
    let mut v = vec![
        [0.0, 0.0],
        [0.07, 0.0],
        [0.07, 0.04],
        [0.05, 0.04],
        [0.05, 0.015],
        [0.02, 0.015],
        [0.02, 0.04],
        [0.0, 0.04],
    ];
    let (mut edge, mut u) = (4, -2.1214372411860545);
    if mirror {
        // Vertices reversed: edge i -> n - 2 - i; u -> pi - u.
        v = v.iter().rev().map(|p| [-p[0], p[1]]).collect();
        (edge, u) = (2, std::f64::consts::PI - u);
    }
    let mut motion = vec![json!({"duration": 0.5, "acceleration": [-0.3 * m, 0.0]})];
    let mut duration = 0.5;
    if let Some(a) = second {
        motion.push(json!({"duration": 0.3, "acceleration": [a[0] * m, a[1]]}));
        duration = 0.8;
    }
    let sc = json!({
        "finger": {"type": "ellipse", "a": 0.016, "b": 0.005, "angle": 1.1 * m},
        "object": {"type": "polygon", "mass": 0.2, "vertices": v},
        "support_friction": 0.3,
        "contact_friction": mu_c,
        "contact": {"edge": edge, "s": -0.012 * m, "u": u},
        "finger_velocity": [-0.02 * m, 0.0],
        "finger_motion": motion,
        "duration": duration,
        "sample_rate": 500
    });
    Scenario::from_json_str(&sc.to_string()).unwrap()
}

/// Least clearance of the whole outline from a disk (m) or an ellipse
/// (its unit-disk frame) finger at sample `k`, and the clearance of
/// each edge.
fn clearances(sc: &Scenario, tr: &Trajectory, k: usize) -> Vec<f64> {
    let ObjectShape::Polygon(p) = &sc.object.shape else { unreachable!() };
    let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
    let (a, b, angle, r) = match sc.finger {
        Finger::Ellipse { a, b, angle } => (a, b, angle, 1.0),
        Finger::Disk { radius } => (1.0, 1.0, 0.0, radius),
        _ => unreachable!(),
    };
    let to = |q: Vec2| {
        let l = rotate(-angle, q - pf);
        Vec2::new(l.x / a, l.y / b)
    };
    let c: Vec<Vec2> = p.vertices.iter().map(|v| to(Vec2::new(tr.x[k], tr.y[k]) + rotate(tr.theta[k], *v))).collect();
    let n = c.len();
    (0..n).map(|i| crate::geometry::finger::point_segment_distance(Vec2::zeros(), c[i], c[(i + 1) % n]) - r).collect()
}

/// An ellipse finger's point whose outward normal is the unit `m`
/// (world), from its centre: `R diag(a^2, b^2) R^T m / |diag(a, b) R^T m|`.
fn ellipse_point(a: f64, b: f64, angle: f64, m: Vec2) -> Vec2 {
    let l = rotate(-angle, m);
    rotate(angle, Vec2::new(a * a * l.x, b * b * l.y) / (a * a * l.x * l.x + b * b * l.y * l.y).sqrt())
}

/// The locked block's three normal forces (N) by an independent solve:
/// the edges' normals from the outline and `theta`, the contact points
/// on the ellipse from those normals, support friction of a translating
/// block under uniform pressure (`-mu m g` along the velocity, no moment
/// about the centroid): `m a_F = sum l_i n_i + F`, `0 = sum r_i x l_i n_i`.
fn lock_forces(sc: &Scenario, edges: [usize; 3], theta: f64, pos: Vec2, pf: Vec2, vf: Vec2, af: Vec2) -> [f64; 3] {
    let (ObjectShape::Polygon(p), Finger::Ellipse { a, b, angle }) = (&sc.object.shape, &sc.finger) else {
        unreachable!()
    };
    let n = p.vertices.len();
    let m = sc.object.mass.mass;
    let mut cols = [Vector3::zeros(); 3];
    for (c, &i) in cols.iter_mut().zip(&edges) {
        let d = rotate(theta, p.vertices[(i + 1) % n] - p.vertices[i]).normalize();
        // The finger's outward normal: the edge's inward one.
        let nf = Vec2::new(-d.y, d.x);
        let r = pf + ellipse_point(*a, *b, *angle, nf) - pos;
        *c = Vector3::new(nf.x, nf.y, cross(r, nf));
    }
    let fric = -vf.normalize() * (sc.support_friction * sc.gravity * m);
    let g = Vector3::new(m * af.x - fric.x, m * af.y - fric.y, 0.0);
    let l = Matrix3::from_columns(&cols).try_inverse().unwrap() * g;
    [l[0], l[1], l[2]]
}

/// Every impact only dissipates the finger-frame kinetic energy, and
/// every normal force pushes.
fn check_dissipation(sc: &Scenario, tr: &Trajectory) {
    let setup = Setup::new(sc).unwrap();
    let rho2 = setup.rho2();
    for e in tr.events.iter().filter(|e| e.before.is_some()) {
        let (_, vf, _) = setup.motion.at(e.t);
        let b = e.before.unwrap();
        let ke = |vx: f64, vy: f64, w: f64| (vx - vf.x).powi(2) + (vy - vf.y).powi(2) + rho2 * w * w;
        assert!(ke(e.state[3], e.state[4], e.state[5]) <= ke(b[0], b[1], b[2]) * (1.0 + 1e-12) + 1e-24, "{}", e.t);
        let imp = e.impulse.unwrap();
        assert!(imp.normal >= -1e-15, "{}: {imp:?}", e.t);
        if sc.contact_friction > 0.0 {
            assert!(imp.tangential.abs() <= sc.contact_friction * imp.normal + 1e-15, "{}: {imp:?}", e.t);
        }
    }
    for k in 0..tr.len() {
        assert!(tr.normal_force[k] >= 0.0 && tr.second_normal_force[k] >= 0.0 && tr.third_normal_force[k] >= 0.0);
    }
}

#[test]
fn a_third_part_locks_the_block_in_the_notch_and_it_moves_with_the_finger() {
    let mut runs = Vec::new();
    for mirror in [false, true] {
        let sc = notch(mirror, None, 0.0);
        let setup = Setup::new(&sc).unwrap();
        let tr = simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, [EventKind::SecondContact, EventKind::SecondContact, EventKind::End]);
        let (e3, e4, e5) = if mirror { (8 - 2 - 3, 8 - 2 - 4, 8 - 2 - 5) } else { (3, 4, 5) };
        let third = &tr.events[1];
        assert_eq!(third.second, Some(FeatureRef::of(Feature::Edge(e3), true)));
        assert_eq!(third.feature, Some(e3));
        let k0 = tr.t.partition_point(|&t| t <= third.t);
        assert!(tr.len() - k0 > 40);
        for k in 0..tr.len() {
            let c = clearances(&sc, &tr, k);
            let least = c.iter().cloned().fold(f64::INFINITY, f64::min);
            // Nothing inside the finger (1e-9 m at its smaller semi-axis).
            assert!(least >= -1e-9 / 0.005, "sample {k}: {least}");
            if k < k0 {
                assert_eq!(tr.third_feature[k], Feature::None);
                assert!(tr.third_u[k].is_nan() && tr.third_normal_force[k] == 0.0);
                continue;
            }
            assert_eq!(
                (tr.feature[k], tr.second_feature[k], tr.third_feature[k]),
                (Feature::Edge(e4), Feature::Edge(e5), Feature::Edge(e3))
            );
            assert_eq!(tr.third_edge[k], e3 as i64);
            // All three gaps closed.
            for e in [e3, e4, e5] {
                assert!(c[e].abs() < 1e-9 / 0.005, "sample {k}, edge {e}: {}", c[e]);
            }
            // Locked: omega 0, the finger's velocity.
            let (pf, vf, af) = setup.motion.at(tr.t[k]);
            assert_eq!(tr.omega[k], 0.0);
            assert!((tr.vx[k] - vf.x).abs() < 1e-15 && (tr.vy[k] - vf.y).abs() < 1e-15, "sample {k}");
            // The forces against the independent solve.
            let l = lock_forces(&sc, [e4, e5, e3], tr.theta[k], Vec2::new(tr.x[k], tr.y[k]), pf, vf, af);
            let got = [tr.normal_force[k], tr.second_normal_force[k], tr.third_normal_force[k]];
            for i in 0..3 {
                assert!(got[i] > 0.0 && (got[i] - l[i]).abs() < 1e-7 * (1.0 + l[i].abs()), "sample {k}: {got:?} {l:?}");
            }
        }
        check_dissipation(&sc, &tr);
        runs.push(tr);
    }
    // Mirror symmetry: the same events at the same times, x mirrored.
    let (a, b) = (&runs[0], &runs[1]);
    assert_eq!(a.len(), b.len());
    for (p, q) in a.events.iter().zip(&b.events) {
        assert!((p.t - q.t).abs() < 1e-9, "{} {}", p.t, q.t);
    }
    for k in 0..a.len() {
        assert!((a.x[k] + b.x[k]).abs() < 1e-9 && (a.y[k] - b.y[k]).abs() < 1e-9, "sample {k}");
        assert!((a.theta[k] + b.theta[k]).abs() < 1e-8, "sample {k}");
        assert!((a.third_normal_force[k] - b.third_normal_force[k]).abs() < 1e-7, "sample {k}");
    }
}

#[test]
fn the_lock_ends_where_a_normal_force_reaches_zero() {
    // After 0.5 s the finger accelerates along +y: the right wall's
    // force falls to zero and it lifts off; the floor and the left wall
    // go on as a two-point contact.
    for mirror in [false, true] {
        let sc = notch(mirror, Some([0.0, 0.6]), 0.0);
        let setup = Setup::new(&sc).unwrap();
        let tr = simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        let (e3, e4, e5) = if mirror { (3usize, 2usize, 1usize) } else { (3, 4, 5) };
        let lift = tr.events.iter().find(|e| e.kind == EventKind::LiftOff).unwrap();
        assert_eq!(lift.second, Some(FeatureRef::of(Feature::Edge(e3), true)));
        assert_eq!((lift.from.feature, lift.to.feature), (Feature::Edge(e4), Feature::Edge(e4)));
        let k = tr.t.partition_point(|&t| t <= lift.t);
        assert_eq!((tr.second_feature[k], tr.third_feature[k]), (Feature::Edge(e5), Feature::None));
        assert_eq!(tr.third_feature[k - 1], Feature::Edge(e3));
        // A brute-force scan of the independent third force from the
        // last locked sample (the block translates with the finger).
        let kl = k - 1;
        let (pf0, _, _) = setup.motion.at(tr.t[kl]);
        let pos0 = Vec2::new(tr.x[kl], tr.y[kl]);
        let h = 1e-6;
        let mut t = tr.t[kl];
        let mut scan = None;
        while t < 0.8 {
            let (pf, vf, af) = setup.motion.at(t);
            let l = lock_forces(&sc, [e4, e5, e3], tr.theta[kl], pos0 + (pf - pf0), pf, vf, af);
            if l[2] < 0.0 {
                scan = Some(t);
                break;
            }
            t += h;
        }
        let scan = scan.expect("the third force changes sign");
        assert!((scan - lift.t).abs() <= 2.0 * h, "{} {}", scan, lift.t);
        check_dissipation(&sc, &tr);
    }
}

#[test]
fn a_disk_that_fits_a_pocket_touches_its_three_edges_and_turns_about_its_centre() {
    // A trapezoidal pocket (walls edges 1 and 3, floor edge 2) whose
    // three edges are tangent to one circle: the disk finger of that
    // radius slides up the left wall into it. Three normals through the
    // disk's centre leave the block free to turn about it.
    let (p, q) = (Vec2::new(0.025, 0.0), Vec2::new(0.035, 0.02));
    let d = (q - p).normalize();
    // The radius: the circle about (0.04, 0.02 - r) tangent to the wall.
    let (mut lo, mut hi) = (1e-4, 0.0099);
    for _ in 0..200 {
        let r = 0.5 * (lo + hi);
        let c = Vec2::new(0.04, 0.02 - r);
        if cross(d, c - p).abs() > r {
            lo = r;
        } else {
            hi = r;
        }
    }
    let r = 0.5 * (lo + hi);
    for mirror in [false, true] {
        let m = if mirror { -1.0 } else { 1.0 };
        let mut v = vec![
            [0.0, 0.0],
            [0.025, 0.0],
            [0.035, 0.02],
            [0.045, 0.02],
            [0.055, 0.0],
            [0.08, 0.0],
            [0.08, 0.05],
            [0.0, 0.05],
        ];
        let (mut edge, mut u) = (1, 2.677945044588987);
        if mirror {
            v = v.iter().rev().map(|p| [-p[0], p[1]]).collect();
            (edge, u) = (8 - 2 - 1, std::f64::consts::PI - u);
        }
        let sc = json!({
            "finger": {"type": "disk", "radius": r},
            "object": {"type": "polygon", "mass": 0.2, "vertices": v},
            "support_friction": 0.3,
            "contact": {"edge": edge, "s": -0.015 * m, "u": u},
            "finger_velocity": [0.0, 0.03],
            "finger_motion": [{"duration": 0.5, "acceleration": [0.0, 0.3]}],
            "duration": 0.5,
            "sample_rate": 200
        });
        let sc = Scenario::from_json_str(&sc.to_string()).unwrap();
        let tr = simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        let three: Vec<usize> = (0..tr.len()).filter(|&k| tr.third_feature[k] != Feature::None).collect();
        assert!(three.len() > 50, "{}", three.len());
        let ObjectShape::Polygon(poly) = &sc.object.shape else { unreachable!() };
        for k in 0..tr.len() {
            let c = clearances(&sc, &tr, k);
            assert!(c.iter().all(|&x| x >= -1e-9), "sample {k}: {c:?}");
            if tr.third_feature[k] == Feature::None {
                continue;
            }
            let (w1, w2, fl) = if mirror { (5, 3, 4) } else { (1, 3, 2) };
            for e in [w1, w2, fl] {
                assert!(c[e].abs() < 1e-9, "sample {k}, edge {e}: {}", c[e]);
            }
            // The disk's centre stays at one point of the block (the
            // pocket's incircle centre).
            let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
            let body = rotate(-tr.theta[k], pf - Vec2::new(tr.x[k], tr.y[k]));
            let want = Vec2::new(0.04 * m, 0.02 - r) - poly.centroid;
            assert!((body - want).norm() < 1e-9, "sample {k}: {body:?} {want:?}");
        }
        // It turns (frictionless: nothing stops the turning about the centre).
        assert!(three.iter().any(|&k| tr.omega[k].abs() > 1e-3));
        check_dissipation(&sc, &tr);
    }
}

#[test]
fn with_finger_friction_the_lock_holds_inside_the_cones() {
    // mu_c 0.2: the far end's impact sticks all three contacts; the lock
    // holds to the duration (the finger turning at 0.5 s).
    let sc = notch(false, Some([0.0, 0.6]), 0.2);
    let setup = Setup::new(&sc).unwrap();
    let tr = simulate(&sc).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    let touch = tr.events.iter().find(|e| e.second == Some(FeatureRef::of(Feature::Edge(3), true))).unwrap();
    let (_, vf, _) = setup.motion.at(touch.t);
    assert!((touch.state[3] - vf.x).abs() < 1e-15 && touch.state[5] == 0.0);
    let mut n = 0;
    for k in 0..tr.len() {
        assert!(clearances(&sc, &tr, k).iter().all(|&x| x >= -1e-9 / 0.005), "sample {k}");
        if tr.third_feature[k] == Feature::None {
            continue;
        }
        n += 1;
        assert_eq!(tr.mode[k], Mode::Rolling);
        let (_, vf, _) = setup.motion.at(tr.t[k]);
        assert!(tr.omega[k] == 0.0 && (tr.vx[k] - vf.x).abs() < 1e-15 && (tr.vy[k] - vf.y).abs() < 1e-15);
        assert!(tr.tangential_force[k].abs() <= 0.2 * tr.normal_force[k] + 1e-12);
    }
    assert!(n > 100, "{n}");
    check_dissipation(&sc, &tr);
    // mu_c 1.0: the push runs to its duration.
    let sc = notch(false, Some([0.0, 0.6]), 1.0);
    let tr = simulate(&sc).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    check_dissipation(&sc, &tr);
}

#[test]
fn the_locked_block_rests_with_the_finger_and_starts_again_with_it() {
    // The finger brakes to rest at 0.7 s (gentler than support friction:
    // the contacts keep pushing), waits 0.1 s and pushes on.
    for mu_c in [0.0, 0.2] {
        let mut sc = notch(false, None, mu_c);
        sc.finger_motion = [(0.5, [-0.3, 0.0]), (0.2, [0.85, 0.0]), (0.1, [0.0, 0.0]), (0.2, [-0.3, 0.0])]
            .map(|(d, a)| crate::scenario::MotionPiece { duration: d, acceleration: Vec2::new(a[0], a[1]) })
            .to_vec();
        sc.duration = 1.0;
        let setup = Setup::new(&sc).unwrap();
        let tr = simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        // (with finger friction: mode changes before the lock)
        let ev: Vec<_> = tr.events.iter().filter(|e| e.kind != EventKind::ModeChange).collect();
        let kinds: Vec<_> = ev.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, [EventKind::SecondContact, EventKind::SecondContact, EventKind::End], "{mu_c}");
        assert!(tr.events.iter().all(|e| e.t <= ev[1].t || e.kind == EventKind::End), "{mu_c}");
        let k0 = tr.t.partition_point(|&t| t <= ev[1].t);
        for k in k0..tr.len() {
            assert_eq!(tr.third_feature[k], Feature::Edge(3), "sample {k}");
            let (_, vf, _) = setup.motion.at(tr.t[k]);
            assert!(tr.omega[k] == 0.0 && (tr.vx[k] - vf.x).abs() < 1e-15 && (tr.vy[k] - vf.y).abs() < 1e-15);
            let f = [tr.normal_force[k], tr.second_normal_force[k], tr.third_normal_force[k]];
            if (tr.t[k] - 0.7).abs() < 1e-9 {
                // Piece 2's end: the finger stopped to roundoff, still braking.
                continue;
            }
            if tr.t[k] > 0.7 && tr.t[k] <= 0.8 + 1e-9 {
                // At rest with the finger: no push, no force.
                assert!(tr.vx[k] == 0.0 && tr.vy[k] == 0.0 && f.iter().all(|&x| x == 0.0), "sample {k}: {f:?}");
            } else {
                assert!(f.iter().all(|&x| x >= 0.0) && f.iter().sum::<f64>() > 0.1, "sample {k}: {f:?}");
            }
        }
    }
}

#[test]
fn the_least_norm_and_margin_solvers_agree_with_brute_force() {
    // Random 3 x 6 systems: a nonnegative solution exists exactly where
    // the margin is >= 0; for a right-hand side made from a random
    // nonnegative `c`, the least-norm solution is no longer than it.
    let mut st = 7u64;
    let mut rnd = || {
        st = st.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (st >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut feasible = 0;
    for _ in 0..300 {
        let cols: [Vector3<f64>; 6] = std::array::from_fn(|_| Vector3::new(rnd(), rnd(), rnd()));
        let g = Vector3::new(rnd(), rnd(), rnd());
        let c = nonneg_least_norm(&cols, g, 1e-12);
        let m = lp_margin(&cols, g);
        assert_eq!(c.is_some(), m >= -1e-12, "{m}");
        if let Some(c) = c {
            feasible += 1;
            assert!(c.iter().all(|&x| x >= 0.0));
            let r: Vector3<f64> = cols.iter().zip(&c).map(|(a, &x)| a * x).sum();
            assert!((r - g).norm() < 1e-9);
        }
    }
    assert!(feasible > 30 && feasible < 290, "{feasible}");
    for _ in 0..300 {
        let cols: [Vector3<f64>; 6] = std::array::from_fn(|_| Vector3::new(rnd(), rnd(), rnd()));
        let c0: [f64; 6] = std::array::from_fn(|_| rnd().abs());
        let g: Vector3<f64> = cols.iter().zip(&c0).map(|(a, &x)| a * x).sum();
        let c = nonneg_least_norm(&cols, g, 1e-12).unwrap();
        let norm = |c: &[f64; 6]| c.iter().map(|x| x * x).sum::<f64>();
        assert!(norm(&c) <= norm(&c0) * (1.0 + 1e-12));
        assert!(lp_margin(&cols, g) >= c0.iter().cloned().fold(f64::INFINITY, f64::min).min(g.norm()) - 1e-12);
    }
}
