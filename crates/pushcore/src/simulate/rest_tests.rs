//! Pushes from rest, however gentle: the reproductions of a push far below
//! the support friction (the fixed point's tolerance, the spurious break at
//! t = 0, the mode chatter) and a seeded sweep over starting features,
//! fingers, objects, frictions and push directions.

use super::*;
use crate::mechanics::test_util::Lcg;
use serde_json::{json, Value};
use std::f64::consts::{FRAC_PI_2, PI};

fn run(v: &Value) -> (Scenario, Trajectory) {
    let sc = Scenario::from_json_str(&v.to_string()).unwrap();
    let tr = simulate(&sc).unwrap();
    (sc, tr)
}

fn disk_polygon(a: f64) -> Value {
    // examples/disk_polygon.json with a gentler push.
    json!({
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.05, 0.03], [0.01, 0.05]], "mass": 0.1},
        "support_friction": 0.3,
        "contact_friction": 0.0,
        "gravity": 9.81,
        "contact": {"edge": 0, "s": 0.004, "u": FRAC_PI_2},
        "finger_velocity": [0.0, 0.0],
        "finger_motion": [{"duration": 0.8, "acceleration": [0.0, a]}],
        "duration": 0.8,
        "sample_rate": 100
    })
}

fn kinds(tr: &Trajectory) -> Vec<EventKind> {
    tr.events.iter().map(|e| e.kind).collect()
}

/// The object's normal displacement at the contact follows the finger's
/// (the contact holds): the finger moves `a t^2 / 2` along +y into edge 0.
fn check_follows(sc: &Scenario, tr: &Trajectory, a: f64) {
    let k = tr.len() - 1;
    let t = tr.t[k];
    assert!((tr.finger_y[k] - tr.finger_y[0] - 0.5 * a * t * t).abs() <= 1e-12 * (1.0 + a));
    // The edge's line (edge 0, its normal -y turned by theta) stays at the
    // disk's radius from the finger's centre.
    let ObjectShape::Polygon(p) = &sc.object.shape else { unreachable!() };
    let (c0, c1) = (p.vertices[0], p.vertices[1]);
    let pos = Vec2::new(tr.x[k], tr.y[k]);
    let (a0, a1) = (pos + rotate(tr.theta[k], c0), pos + rotate(tr.theta[k], c1));
    let e = (a1 - a0).normalize();
    let d = cross(e, Vec2::new(tr.finger_x[k], tr.finger_y[k]) - a0);
    assert!((d.abs() - 0.01).abs() <= 1e-12, "the edge is {d} from the finger's centre");
}

#[test]
fn a_push_far_below_the_friction_starts_and_keeps_contact() {
    // Problem 1: 1e-9 .. 1e-6 failed at t = 0 (the fixed point's tolerance
    // on q's scale, below the friction terms' round-off); 1e-5 .. 1e-3
    // broke at t ~ 1e-9 s and touched again (the velocity's direction,
    // unresolved at such speeds, is stiff: an explicit step turned round-off
    // into a wrong friction direction).
    for a in [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 0.25] {
        let (sc, tr) = run(&disk_polygon(a));
        assert_eq!(tr.status, 0, "a = {a}: {}", tr.message);
        assert_eq!(kinds(&tr), [EventKind::End], "a = {a}");
        assert!(tr.feature.iter().all(|f| *f == Feature::Edge(0)));
        assert!(tr.normal_force.iter().all(|&f| f > 0.0));
        check_follows(&sc, &tr, a);
    }
}

#[test]
fn a_gentle_push_creeps_with_the_normal_force_of_the_fixed_point() {
    // At rest the contact's normal force is m (n . friction + n . a_object);
    // a creeping push keeps it: for 1e-9 the samples agree with t = 0 to
    // 1e-8 relative (the object turns by 7e-9 rad over the push, moving the
    // friction's moment arm), and the 1e-7 push's force exceeds the 1e-9
    // push's by less than m times the extra push.
    let (_, tr9) = run(&disk_polygon(1e-9));
    let (_, tr7) = run(&disk_polygon(1e-7));
    let f0 = tr9.normal_force[0];
    for k in 0..tr9.len() {
        assert!((tr9.normal_force[k] - f0).abs() <= 1e-8 * f0, "sample {k}: {} vs {f0}", tr9.normal_force[k]);
    }
    let d = tr7.normal_force[0] - f0;
    assert!(d > 0.0 && d < 2.0 * 0.1 * (1e-7 - 1e-9), "the 1e-7 push's extra force {d}");
}

fn box_push(mu_c: f64, a: f64, s: f64) -> Value {
    json!({
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "mass": 0.1, "vertices": [[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]]},
        "support_friction": 0.3,
        "contact_friction": mu_c,
        "contact": {"edge": 0, "s": s, "u": FRAC_PI_2},
        "finger_motion": [{"duration": 0.1, "acceleration": [0.0, a]}],
        "duration": 0.1,
        "sample_rate": 100
    })
}

#[test]
fn a_gentle_push_with_contact_friction_rolls_without_chatter() {
    // Problem 2: a disk finger on a box, contact friction 0.5, a 1e-4 m/s^2
    // normal push from rest chattered at t = 0 (rolling <-> sliding on the
    // wrong friction direction); a centred push translates.
    for mu_c in [0.2, 0.5, 1.0] {
        for a in [1e-9, 1e-6, 1e-4, 1e-2] {
            for s in [0.0, 0.007] {
                let (_, tr) = run(&box_push(mu_c, a, s));
                assert_eq!(tr.status, 0, "mu_c {mu_c}, a {a}, s {s}: {}", tr.message);
                assert_eq!(kinds(&tr), [EventKind::End], "mu_c {mu_c}, a {a}, s {s}");
                // One mode throughout (no mode_change); centred, it rolls.
                assert!(tr.mode.iter().all(|m| *m == tr.mode[0]));
                if s == 0.0 {
                    assert_eq!(tr.mode[0], Mode::Rolling);
                    let k = tr.len() - 1;
                    assert!(tr.theta[k].abs() < 1e-12 && tr.x[k].abs() < 1e-12, "{} {}", tr.theta[k], tr.x[k]);
                    let dy = tr.y[k] - tr.y[0];
                    assert!((dy - 0.5 * a * 0.01).abs() <= 1e-9 * 0.5 * a * 0.01 + 1e-18, "{dy}");
                }
            }
        }
    }
}

/// The sweep's objects: a box, a 7-gon, a triangle, an ellipse.
fn objects() -> Vec<Value> {
    let hept: Vec<[f64; 2]> = {
        let r = [0.03, 0.034, 0.028, 0.036, 0.03, 0.026, 0.033];
        (0..7)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / 7.0 + 0.2;
                [r[k] * a.cos(), r[k] * a.sin()]
            })
            .collect()
    };
    vec![
        json!({"type": "polygon", "mass": 0.1, "vertices": [[-0.02, -0.015], [0.02, -0.015], [0.02, 0.015], [-0.02, 0.015]]}),
        json!({"type": "polygon", "mass": 0.1, "vertices": hept}),
        json!({"type": "polygon", "mass": 0.1, "vertices": [[0.0, 0.0], [0.05, 0.0], [0.015, 0.04]]}),
        json!({"type": "ellipse", "mass": 0.1, "a": 0.03, "b": 0.015}),
    ]
}

fn fingers() -> Vec<Value> {
    vec![
        json!({"type": "disk", "radius": 0.01}),
        json!({"type": "ellipse", "a": 0.015, "b": 0.009, "angle": 0.3}),
        json!({"type": "line", "normal": [0.2, 1.0]}),
    ]
}

/// A random start from rest on `obj` with `finger`: an edge (s inside
/// it), a corner (the finger's normal inside its cone) or, for a line
/// finger on a polygon, a corner or flush; the contact's normal into the
/// object (world) and tangent.
fn start(rng: &mut Lcg, finger: &Value, obj: &Value) -> (Value, Vec2, Vec2) {
    let f = Scenario::from_json_str(
        &json!({"finger": finger, "object": obj, "contact": if finger["type"] == "line" && obj["type"] == "polygon" {
                    json!({"edge": 0, "u": 0.0})
                } else {
                    json!({"edge": 0, "s": 0.0, "u": 0.0})
                },
                "finger_motion": [{"duration": 0.1, "acceleration": [0.0, 0.0]}], "duration": 0.1})
        .to_string(),
    )
    .unwrap();
    let (fi, o) = (&f.finger, &f.object);
    let u = match fi {
        Finger::Line { .. } => rng.range(-0.01, 0.01),
        _ => rng.range(-PI, PI),
    };
    let fl = fi.local(fi.param_from_u(u));
    // Into the object: the finger's outward normal.
    let n = fl.outward_normal();
    let t = Vec2::new(-n.y, n.x);
    let ObjectShape::Polygon(p) = &o.shape else {
        let contact = if matches!(fi, Finger::Line { .. }) {
            json!({"edge": 0, "s": 0.0, "u": u})
        } else {
            json!({"edge": 0, "s": rng.range(-PI, PI), "u": u})
        };
        return (contact, n, t);
    };
    let nv = p.vertices.len();
    let line = matches!(fi, Finger::Line { .. });
    let pick = (rng.next() * 3.0) as usize;
    if line && pick == 0 {
        return (json!({"edge": (rng.next() * nv as f64) as usize % nv, "u": u}), n, t);
    }
    if !line && pick < 2 {
        let i = (rng.next() * nv as f64) as usize % nv;
        let (lo, hi) = o.feature(i).unwrap().range().unwrap();
        return (json!({"edge": i, "s": rng.range(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)), "u": u}), n, t);
    }
    // A corner: the object's outward normal at it (body frame) between its
    // edges' normals, turned to -n in the world.
    let k = (rng.next() * nv as f64) as usize % nv;
    let normal = |i: usize| {
        let e = p.vertices[(i + 1) % nv] - p.vertices[i];
        Vec2::new(e.y, -e.x).normalize()
    };
    let (na, nb) = (normal((k + nv - 1) % nv), normal(k));
    let (aa, mut ab) = (na.y.atan2(na.x), nb.y.atan2(nb.x));
    while ab < aa {
        ab += 2.0 * PI;
    }
    let m = aa + rng.range(0.1, 0.9) * (ab - aa);
    let theta = wrap_angle((-n).y.atan2((-n).x) - m);
    (json!({"vertex": k, "u": u, "theta": theta}), n, t)
}

/// The outline's smallest signed distance from the finger at sample `k`
/// (in the finger's unit frame times its smaller semi-axis for a disk or
/// ellipse, metres for a line): the polygon's edges, or 720 points of the
/// ellipse's boundary.
fn clearance(sc: &Scenario, tr: &Trajectory, k: usize) -> f64 {
    let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
    let pos = Vec2::new(tr.x[k], tr.y[k]);
    let pts: Vec<Vec2> = match &sc.object.shape {
        ObjectShape::Polygon(p) => p.vertices.iter().map(|v| pos + rotate(tr.theta[k], *v) - pf).collect(),
        ObjectShape::Ellipse { a, b } => (0..720)
            .map(|i| {
                let s = 2.0 * PI * i as f64 / 720.0;
                pos + rotate(tr.theta[k], Vec2::new(a * s.cos(), b * s.sin())) - pf
            })
            .collect(),
    };
    let closed = matches!(sc.object.shape, ObjectShape::Polygon(_));
    match sc.finger {
        Finger::Line { normal } => pts.iter().map(|p| normal.dot(p)).fold(f64::INFINITY, f64::min),
        Finger::Disk { radius: r } | Finger::Ellipse { b: r, .. } => {
            let scale = match sc.finger {
                Finger::Ellipse { a, b, .. } => a.min(b),
                _ => r,
            };
            let q: Vec<Vec2> = pts.iter().map(|p| sc.finger.to_unit(*p)).collect();
            let n = q.len();
            let segs = if closed { n } else { 0 };
            let d_seg = (0..segs)
                .map(|i| crate::geometry::finger::point_segment_distance(Vec2::zeros(), q[i], q[(i + 1) % n]))
                .fold(f64::INFINITY, f64::min);
            let d_pts = q.iter().map(|p| p.norm()).fold(f64::INFINITY, f64::min);
            (d_seg.min(d_pts) - 1.0) * scale
        }
    }
}

/// The push directions (angle from the contact normal into the object):
/// normal, oblique inside the cone, tangential, pulling.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Dir {
    Normal,
    Oblique,
    Tangential,
    Pulling,
}

#[test]
fn every_gentle_or_hard_push_from_rest_runs_to_its_duration() {
    let mut rng = Lcg(2026);
    let (objs, fings) = (objects(), fingers());
    let mut counts = std::collections::BTreeMap::new();
    let mut worst_clear = f64::INFINITY;
    for case in 0..320 {
        let fi = &fings[case % 3];
        let ob = &objs[(case / 3) % 4];
        let (contact, n, t) = start(&mut rng, fi, ob);
        let mu_c: f64 = [0.0, 0.2, 0.5, 1.0][(case / 12) % 4];
        let mu = [0.0, 0.3][(case / 48) % 2];
        let dir = [Dir::Normal, Dir::Oblique, Dir::Tangential, Dir::Pulling][(rng.next() * 4.0) as usize % 4];
        let mag = 10f64.powf(rng.range(-9.0, 1.0));
        let side = if rng.next() < 0.5 { 1.0 } else { -1.0 };
        let beta = match dir {
            Dir::Normal => 0.0,
            Dir::Oblique => side * if mu_c > 0.0 { 0.5 * mu_c.atan() } else { 0.4 },
            Dir::Tangential => side * FRAC_PI_2,
            Dir::Pulling => PI - side * 0.3,
        };
        // Every fifth push starts with the finger moving into the object
        // (2 cm/s) and a tiny acceleration.
        let moving = case % 5 == 4 && dir != Dir::Pulling;
        let (mag, vf) = if moving { (mag.min(1e-6), n * 0.02) } else { (mag, Vec2::zeros()) };
        let af = (n * beta.cos() + t * beta.sin()) * mag;
        let v = json!({
            "finger": fi, "object": ob, "support_friction": mu, "contact_friction": mu_c, "contact": contact,
            "finger_velocity": [vf.x, vf.y],
            "finger_motion": [{"duration": 0.05, "acceleration": [af.x, af.y]}],
            "duration": 0.05, "sample_rate": 200
        });
        let Ok(sc) = Scenario::from_json_str(&v.to_string()) else { panic!("case {case}: {v}") };
        let tr = match simulate(&sc) {
            Ok(tr) => tr,
            Err(e) => panic!("case {case}: {e}: {v}"),
        };
        assert_eq!(tr.status, 0, "case {case}: {}: {v}", tr.message);
        let ks = kinds(&tr);
        match dir {
            // Pulling: the contact breaks at once.
            Dir::Pulling => {
                assert_eq!(ks[0], EventKind::ContactBreak, "case {case}: {ks:?}: {v}");
                assert_eq!(tr.events[0].t, 0.0, "case {case}: {v}");
            }
            // Pushing into the object: no break with a touch again right
            // after the start.
            // Without support friction a finger moving with the object at
            // a steady speed does not push it (a zero normal force, which may
            // let go); with it, it must.
            _ if moving && mu == 0.0 => {}
            _ if moving => {
                let early = tr.events.iter().position(|e| e.kind == EventKind::ContactBreak && e.t < 1e-3);
                assert!(early.is_none(), "case {case}: a break at the start: {:?}: {v}", tr.events[0]);
            }
            Dir::Normal | Dir::Oblique => {
                let early = tr.events.iter().position(|e| e.kind == EventKind::ContactBreak && e.t < 1e-3);
                assert!(early.is_none(), "case {case}: a break at the start: {:?}: {v}", tr.events[0]);
                assert!(tr.normal_force[0] > 0.0, "case {case}: {v}");
            }
            Dir::Tangential => {}
        }
        for k in 0..tr.len() {
            let c = clearance(&sc, &tr, k);
            worst_clear = worst_clear.min(c);
            assert!(c >= -1e-9, "case {case}, sample {k}: {c:e} m inside the finger: {v}");
        }
        *counts.entry(format!("{dir:?}{}", if moving { " moving" } else { "" })).or_insert(0) += 1;
    }
    assert!(counts.len() == 7 && counts.values().all(|&c| c >= 10), "{counts:?}");
    eprintln!("{counts:?}, worst clearance {worst_clear:e} m");
}
