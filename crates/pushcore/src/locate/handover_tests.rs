//! Locate through hand-overs: pushes that cross corners, lose contact and
//! regain it; readings without contact (gaps) as evidence; the staging of
//! `observer.follow`; parallel against serial.

use super::*;
use crate::scenario::{Scenario, Value};
use crate::simulate::{simulate_at, EventKind, Feature};
use serde_json::json;
use std::f64::consts::FRAC_PI_2;

fn hexagon() -> serde_json::Value {
    let r = [0.03, 0.034, 0.028, 0.036, 0.03, 0.026];
    let v: Vec<[f64; 2]> = (0..6)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 6.0 + 0.2;
            [r[k] * a.cos(), r[k] * a.sin()]
        })
        .collect();
    json!({"type": "polygon", "vertices": v, "mass": 0.1})
}

/// Frictionless support, edge 1: a corner at 1.14 s, the next edge at
/// 1.33 s, the next corner at 1.475 s, in contact to the end (1.5 s).
fn two_corners() -> serde_json::Value {
    let a = 0.3;
    json!({
        "finger": {"type": "disk", "radius": 0.01}, "object": hexagon(), "support_friction": 0.0,
        "contact": {"edge": 1, "s": 0.006, "u": FRAC_PI_2 - 0.5},
        "finger_motion": [{"duration": 1.5, "acceleration": [a * 0.4f64.sin(), a * 0.4f64.cos()]}],
    })
}

/// Frictionless support, edge 2: a corner at 0.525 s, a break at 0.761 s,
/// contact again at 0.835 s (an impact), another break at 1.119 s.
fn lost_and_regained() -> serde_json::Value {
    json!({
        "finger": {"type": "disk", "radius": 0.01}, "object": hexagon(), "support_friction": 0.0,
        "contact": {"edge": 2, "s": 0.005, "u": FRAC_PI_2 - 0.3},
        "finger_motion": [{"duration": 1.2, "acceleration": [0.0, 0.25]}],
    })
}

/// The push simulated at `times`; the problem with its readings, a
/// reading without contact written `u: null`.
fn problem_of(mut sc: serde_json::Value, times: &[f64]) -> (Scenario, crate::simulate::Trajectory, serde_json::Value) {
    let scen = Scenario::from_value(&Value::from(&sc)).unwrap();
    let tr = simulate_at(&scen, times).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    let readings: Vec<serde_json::Value> = times
        .iter()
        .zip(&tr.u)
        .zip(&tr.feature)
        .map(|((t, u), f)| if *f == Feature::None { json!({"t": t, "u": null}) } else { json!({"t": t, "u": u}) })
        .collect();
    let u = sc["contact"]["u"].clone();
    sc["contact"] = json!({"u": u});
    sc["readings"] = json!(readings);
    (scen, tr, sc)
}

fn parse(p: &serde_json::Value) -> Problem {
    Problem::from_value(&Value::from(p)).unwrap()
}

fn true_pose(sc: &Scenario) -> Pose {
    candidates::initial_pose(sc, sc.contact.edge, sc.contact.s, sc.contact.u).unwrap()
}

fn kinds(tr: &crate::simulate::Trajectory) -> Vec<EventKind> {
    tr.events.iter().map(|e| e.kind).collect()
}

#[test]
fn a_push_across_two_corners_is_located() {
    let times = [0.75, 1.2, 1.4, 1.5];
    let (sc, tr, p) = problem_of(two_corners(), &times);
    let k = kinds(&tr);
    assert_eq!(k.iter().filter(|&&e| e == EventKind::Vertex).count(), 2, "{k:?}");
    assert!(k.contains(&EventKind::Edge) && !k.contains(&EventKind::ContactBreak), "{k:?}");
    let r = locate(&parse(&p)).unwrap();
    assert!(r.success && !r.ambiguous && r.stats.through, "{}", r.message);
    let best = &r.candidates[0];
    assert_eq!(best.edge, Some(1));
    assert!((best.s - 0.006).abs() < 1e-8, "s = {}", best.s);
    assert!(region_distance(&sc.object, best.pose, true_pose(&sc)) < 1e-8);
    // Only pushes that keep their first edge: nothing explains the readings
    // after the first corner.
    let mut edge_only = p.clone();
    edge_only["observer"] = json!({"follow": "edge"});
    let r = locate(&parse(&edge_only)).unwrap();
    assert!(!r.success && !r.stats.through, "{}", r.message);
    // The readings before the first corner: the first-edge shooting alone,
    // as it always was.
    let (_, _, early) = problem_of(two_corners(), &[0.5, 1.0]);
    let auto = locate(&parse(&early)).unwrap();
    let mut legacy = early.clone();
    legacy["observer"] = json!({"follow": "edge"});
    assert_eq!(auto, locate(&parse(&legacy)).unwrap());
    assert!(auto.success && !auto.stats.through);
}

#[test]
fn a_push_that_loses_and_regains_contact_is_located_with_its_gaps() {
    let times = [0.4, 0.8, 1.0, 1.15];
    let (sc, tr, p) = problem_of(lost_and_regained(), &times);
    let k = kinds(&tr);
    assert!(k.contains(&EventKind::Contact) && k.contains(&EventKind::ContactBreak), "{k:?}");
    assert_eq!((tr.feature[1], tr.feature[3]), (Feature::None, Feature::None));
    assert_eq!(p["readings"][1]["u"], serde_json::Value::Null);
    let problem = parse(&p);
    assert_eq!((problem.readings.len(), problem.gaps.clone()), (2, vec![0.8, 1.15]));
    let r = locate(&problem).unwrap();
    assert!(r.success && !r.ambiguous && r.stats.through, "{}", r.message);
    let best = &r.candidates[0];
    assert_eq!(best.edge, Some(2));
    assert!(region_distance(&sc.object, best.pose, true_pose(&sc)) < 1e-8);
}

#[test]
fn a_gap_is_evidence_a_candidate_must_agree_with() {
    // One contact reading: nearly every edge has a contact that explains it.
    let (sc, _, one) = problem_of(lost_and_regained(), &[0.4]);
    let r1 = locate(&parse(&one)).unwrap();
    assert!(r1.ambiguous, "{}", r1.message);
    // With the gaps at 0.8 and 1.15 s (the contact at 1.0 s left out), read
    // exactly (no contact at all there): fewer poses explain them, the
    // truth among them. (The default gap_force, 0.02 N, lets the pushes that
    // still touch with 0.013 N at 0.8 s pass.)
    let (_, _, mut gaps) = problem_of(lost_and_regained(), &[0.4, 0.8, 1.15]);
    gaps["observer"] = json!({"gap_force": 0.0});
    let r2 = locate(&parse(&gaps)).unwrap();
    let n = |r: &Located| r.candidates.iter().filter(|c| c.consistent).count();
    assert!(n(&r2) < n(&r1), "{} vs {}", n(&r2), n(&r1));
    let truth = true_pose(&sc);
    assert!(r2.candidates.iter().any(|c| c.consistent && region_distance(&sc.object, c.pose, truth) < 1e-7));
    // A dense stream whose contact reading at 0.6 s (0.017 N) is flagged
    // invalid, for a sensor that reads down to 5 mN: no push agrees with
    // that, so the flag is read as a dropout.
    let times: Vec<f64> = (1..=115).map(|k| k as f64 / 100.0).collect();
    let (_, tr, dense) = problem_of(lost_and_regained(), &times);
    let valid: Vec<bool> = tr.feature.iter().enumerate().map(|(k, f)| *f != Feature::None && k != 59).collect();
    assert!(tr.normal_force[59] > 0.015, "{}", tr.normal_force[59]);
    let u: Vec<f64> = tr.u.iter().map(|u| if u.is_finite() { *u } else { 0.0 }).collect();
    let mut stream = dense.clone();
    stream["readings"] = json!({"t": times, "u": u, "valid": valid});
    stream["observer"] = json!({"gap_force": 0.005});
    let r = locate(&parse(&stream)).unwrap();
    assert!(r.success && !r.ambiguous && r.stats.dropouts, "{}", r.message);
    assert!(region_distance(&sc.object, r.candidates[0].pose, truth) < 1e-7);
    // Told that the sensor reads nothing below 1 N, the same stream fits
    // with the flag as a gap.
    stream["observer"] = json!({"gap_force": 1.0});
    let r = locate(&parse(&stream)).unwrap();
    assert!(r.success && !r.ambiguous && !r.stats.dropouts, "{}", r.message);
    assert!(region_distance(&sc.object, r.candidates[0].pose, truth) < 1e-7);
    // Without the flag, the truth's own gaps rule out pushes that touch
    // there: the through-stage's answer uses them.
    let mut stream2 = dense.clone();
    let valid2: Vec<bool> = tr.feature.iter().map(|f| *f != Feature::None).collect();
    stream2["readings"] = json!({"t": times, "u": u, "valid": valid2});
    stream2["observer"] = json!({"gap_force": 0.0});
    let r = locate(&parse(&stream2)).unwrap();
    assert!(r.success && !r.ambiguous && r.stats.through && !r.stats.dropouts, "{}", r.message);
}

#[test]
fn through_hand_overs_parallel_and_serial_give_the_same_bits() {
    let (_, _, p) = problem_of(lost_and_regained(), &[0.4, 0.8, 1.0, 1.15]);
    let mut serial = p.clone();
    serial["observer"] = json!({"parallel": false});
    assert_eq!(locate(&parse(&p)).unwrap(), locate(&parse(&serial)).unwrap());
    let (_, _, p) = problem_of(two_corners(), &[0.75, 1.2, 1.4, 1.5]);
    let mut serial = p.clone();
    serial["observer"] = json!({"parallel": false});
    assert_eq!(locate(&parse(&p)).unwrap(), locate(&parse(&serial)).unwrap());
}

#[test]
fn bad_gaps_and_options_name_the_field() {
    let (_, _, p) = problem_of(lost_and_regained(), &[0.4, 0.8]);
    let err = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut q = p.clone();
        f(&mut q);
        Problem::from_value(&Value::from(&q)).unwrap_err().to_string()
    };
    assert!(err(&|q| q["readings"][1]["t"] = json!(2.0)).starts_with("readings[1].t:"));
    assert!(err(&|q| q["readings"][1]["t"] = json!(-0.1)).starts_with("readings[1].t:"));
    assert!(err(&|q| q["readings"][1]["t"] = json!(0.3)).starts_with("readings[1].t:"));
    assert!(err(&|q| q["readings"][0]["u"] = json!(null)).starts_with("readings:"));
    assert!(err(&|q| q["readings"][1]["u"] = json!("none")).starts_with("readings[1].u:"));
    assert!(err(&|q| q["observer"] = json!({"follow": "corners"})).starts_with("observer.follow:"));
    assert!(err(&|q| q["observer"] = json!({"follow": 1})).starts_with("observer.follow:"));
    assert!(err(&|q| q["observer"] = json!({"gap_force": -1})).starts_with("observer.gap_force:"));
    assert!(err(&|q| q["observer"] = json!({"gap_force": "x"})).starts_with("observer.gap_force:"));
    let cols = |valid: serde_json::Value, t1: f64| {
        let mut q = p.clone();
        q["readings"] = json!({"t": [0.4, t1], "u": [1.0, 0.0], "valid": valid});
        Problem::from_value(&Value::from(&q)).map_err(|e| e.to_string())
    };
    assert!(cols(json!([true, false]), 2.0).unwrap_err().starts_with("readings.t[1]:"));
    assert_eq!(cols(json!([true, false]), 0.8).unwrap().gaps, vec![0.8]);
    // A table holds first-edge pushes only.
    let mut q = p.clone();
    q["observer"] = json!({"follow": "all", "table": "x.json"});
    assert!(locate(&parse(&q)).unwrap_err().to_string().starts_with("observer.table:"));
}

/// A line finger pushes a 6 x 4 cm box from its corner 0 at 0.3 rad: the
/// box pivots until its edge 0 lands flush (0.258 s) and is pushed flat.
fn flat_pusher_on_a_box() -> serde_json::Value {
    json!({
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "mass": 0.1,
                   "vertices": [[-0.03, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]]},
        "support_friction": 0.3,
        "contact": {"vertex": 0, "u": 0.004, "theta": 0.3},
        "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.4]}],
    })
}

#[test]
fn a_flat_pusher_on_a_box_that_lands_flush_is_located() {
    let times = [0.2, 0.4, 0.6, 0.8];
    let (sc, tr, p) = problem_of(flat_pusher_on_a_box(), &times);
    let tr0 = simulate_at(&sc, &[0.0, 0.2]).unwrap();
    assert!(kinds(&tr).contains(&EventKind::Flush), "{:?}", kinds(&tr));
    assert_eq!((tr.feature[0], tr.feature[1]), (Feature::Vertex(0), Feature::Flush(0)));
    let problem = parse(&p);
    assert!(problem.corners && problem.through);
    // Corner k touches alone for orientations over its exterior angle.
    let (lo, hi) = problem::corner_range(&problem.scenario, 0).unwrap();
    assert!(lo.abs() < 1e-15 && (hi - std::f64::consts::FRAC_PI_2).abs() < 1e-15, "{lo} {hi}");
    let r = locate(&problem).unwrap();
    assert!(r.success && !r.ambiguous, "{}", r.message);
    let best = &r.candidates[0];
    // Corner 0 at 0.3 rad, or its twin under the box's half-turn (corner 2).
    let right = |v: Option<usize>| v == Some(0) || v == Some(2);
    assert!(right(best.vertex) && best.edge.is_none() && !best.flush, "{best:?}");
    assert!(best.symmetric_to.iter().all(|t| right(t.vertex)));
    let truth = Pose { x: tr0.x[0], y: tr0.y[0], theta: tr0.theta[0] };
    assert_eq!(truth.theta, 0.3);
    assert!(region_distance(&sc.object, best.pose, truth) < 1e-8, "{:?} vs {truth:?}", best.pose);
    // The flush starts are candidates too; none explains the pivot.
    assert!(r.candidates.iter().any(|c| c.flush && !c.consistent));
    // A push that starts flush is among the candidates, but a box pushed
    // flat reads the same centre of pressure on either face: ambiguous.
    let mut flush = flat_pusher_on_a_box();
    flush["contact"] = json!({"edge": 0, "u": 0.004});
    let (fsc, _, p) = problem_of(flush, &times);
    let f0 = simulate_at(&fsc, &[0.0]).unwrap();
    let ftruth = Pose { x: f0.x[0], y: f0.y[0], theta: f0.theta[0] };
    let r = locate(&parse(&p)).unwrap();
    assert!(r.success && r.ambiguous, "{}", r.message);
    let c = r.candidates.iter().find(|c| region_distance(&sc.object, c.pose, ftruth) < 1e-9).unwrap();
    assert!(c.consistent && c.flush && matches!(c.edge, Some(0) | Some(2)), "{c:?}");
    // A line finger on a polygon searches every corner and edge.
    let mut q = p.clone();
    q["contact"] = json!({"u": 0.004, "edge": 1});
    assert!(Problem::from_value(&Value::from(&q)).unwrap_err().to_string().starts_with("contact.edge:"));
}
