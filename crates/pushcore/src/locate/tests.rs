//! Round trips (simulate, read the contact, locate, recover the pose),
//! infeasible starts, symmetric twins against true ambiguities, parallel
//! against serial, the table against shooting.

use super::*;
use crate::scenario::{Scenario, Value};
use crate::simulate::simulate_at;
use serde_json::json;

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

/// A push with its true contact, and the locate problem built from its
/// simulated readings at `times` (with `noise` added, deterministically).
fn round_trip(mut sc: serde_json::Value, times: &[f64], noise: &[f64]) -> (Scenario, Problem) {
    let scen = Scenario::from_value(&Value::from(&sc)).unwrap();
    let tr = simulate_at(&scen, times).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    let readings: Vec<serde_json::Value> = times
        .iter()
        .zip(&tr.u)
        .enumerate()
        .map(|(k, (t, u))| json!({"t": t, "u": u + noise.get(k).copied().unwrap_or(0.0)}))
        .collect();
    let u = sc["contact"]["u"].clone();
    sc["contact"] = json!({"u": u});
    sc["readings"] = json!(readings);
    let p = Problem::from_value(&Value::from(&sc)).unwrap();
    (scen, p)
}

fn true_pose(sc: &Scenario) -> Pose {
    candidates::initial_pose(sc, sc.contact.edge, sc.contact.s, sc.contact.u).unwrap()
}

fn hex_push() -> serde_json::Value {
    json!({
        "finger": {"type": "disk", "radius": 0.01}, "object": hexagon(), "support_friction": 0.3,
        "contact": {"edge": 2, "s": 0.003, "u": std::f64::consts::FRAC_PI_2},
        "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.25]}],
    })
}

#[test]
fn recovers_a_hexagon_pushed_with_support_friction() {
    let (sc, p) = round_trip(hex_push(), &[0.4, 0.8], &[]);
    let r = locate(&p).unwrap();
    assert!(r.success && !r.ambiguous, "{}", r.message);
    let best = &r.candidates[0];
    assert_eq!(best.edge, Some(2));
    assert!((best.s - 0.003).abs() < 1e-8, "s = {}", best.s);
    assert!(region_distance(&sc.object, best.pose, true_pose(&sc)) < 1e-8);
    assert!(best.residual < 1e-8);
    // The other edges each hold a root of the first reading that the second
    // reading rules out.
    assert!(r.candidates.len() >= 2 && r.candidates[1].residual > 1e-5 && !r.candidates[1].consistent);
}

#[test]
fn one_reading_leaves_different_poses_ambiguous() {
    let (_, p) = round_trip(hex_push(), &[0.4], &[]);
    let r = locate(&p).unwrap();
    assert!(r.success);
    assert!(r.ambiguous, "every edge reproduces a single reading: {}", r.message);
    assert!(r.candidates.iter().filter(|c| c.consistent).count() >= 2);
}

#[test]
fn an_ellipse_and_its_half_turn_twin_are_one_pose() {
    let sc = json!({
        "finger": {"type": "ellipse", "a": 0.012, "b": 0.008, "angle": 0.0},
        "object": {"type": "ellipse", "a": 0.035, "b": 0.018},
        "contact": {"s": -1.35, "u": 1.5},
        "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.3]}],
    });
    let (scen, p) = round_trip(sc, &[0.4, 0.8], &[]);
    let r = locate(&p).unwrap();
    assert!(r.success && !r.ambiguous, "{}", r.message);
    let best = &r.candidates[0];
    assert!(region_distance(&scen.object, best.pose, true_pose(&scen)) < 1e-7);
    assert_eq!(best.edge, None);
    // -1.35 and -1.35 + pi, one of them reported as the other's twin.
    assert_eq!(best.symmetric_to.len(), 1);
    let pair = [best.s, best.symmetric_to[0].s];
    assert!(pair.iter().any(|s| (s + 1.35).abs() < 1e-7), "{pair:?}");
    assert!(pair.iter().any(|s| (s - (std::f64::consts::PI - 1.35)).abs() < 1e-7), "{pair:?}");
    assert!(best.symmetric_to[0].residual < 1e-8);
}

#[test]
fn a_square_reports_its_four_edges_as_one_pose() {
    let sc = json!({
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.04, 0.04], [0, 0.04]]},
        "support_friction": 0.3,
        "contact": {"edge": 1, "s": 0.006, "u": 1.2},
        "finger_motion": [{"duration": 0.6, "acceleration": [0.05, 0.3]}],
    });
    let (scen, p) = round_trip(sc, &[0.3, 0.6], &[]);
    let r = locate(&p).unwrap();
    assert!(r.success && !r.ambiguous, "{}", r.message);
    let best = &r.candidates[0];
    assert_eq!(best.symmetric_to.len(), 3, "{:?}", r.candidates);
    let mut edges: Vec<usize> =
        std::iter::once(best.edge).chain(best.symmetric_to.iter().map(|t| t.edge)).flatten().collect();
    edges.sort();
    assert_eq!(edges, vec![0, 1, 2, 3]);
    assert!(region_distance(&scen.object, best.pose, true_pose(&scen)) < 1e-8);
}

#[test]
fn infeasible_guesses_are_skipped_or_moved_not_errors() {
    // A triangle whose short edge 0 loses its contact at a vertex from every
    // guess, and whose true contact on edge 1 lies between a root Newton
    // prefers and an infeasible stretch.
    let sc = json!({
        "finger": {
            "type": "ellipse", "a": 0.014237172742352599, "angle": 2.246078299951651, "b": 0.008776970248649443
        },
        "object": {"type": "polygon", "mass": 0.1, "vertices": [
            [-0.01935223987814433, 0.000887460984676703],
            [-0.013300589855868896, -0.005568954483645326],
            [0.0194936342120842, 0.003580464313603421],
        ]},
        "support_friction": 0.3,
        "contact": {"edge": 1, "s": 0.0008842071421050583, "u": 2.240790525228367},
        "finger_motion": [{"acceleration": [-0.0784354724993837, 0.19811021259192504], "duration": 0.6411295658961313}],
    });
    let t = 0.6411295658961313;
    let (scen, p) = round_trip(sc, &[0.5 * t, t], &[]);
    let r = locate(&p).unwrap();
    assert!(r.stats.infeasible_starts.values().sum::<usize>() >= 3, "{:?}", r.stats);
    assert!(r.success && !r.ambiguous, "{} {:?}", r.message, r.stats);
    assert!(region_distance(&scen.object, r.candidates[0].pose, true_pose(&scen)) < 1e-7);
}

#[test]
fn nothing_feasible_is_an_answer_not_an_error() {
    // The finger pulls away: every start breaks contact at once.
    let mut sc = hex_push();
    sc["contact"] = json!({"u": std::f64::consts::FRAC_PI_2});
    sc["finger_motion"] = json!([{"duration": 0.8, "acceleration": [0.0, -0.25]}]);
    sc["readings"] = json!([{"t": 0.4, "u": 1.6}]);
    let p = Problem::from_value(&Value::from(&sc)).unwrap();
    let r = locate(&p).unwrap();
    assert!(!r.success && r.candidates.is_empty());
    assert_eq!(r.stats.infeasible_starts.get("contact_break"), Some(&18), "{:?}", r.stats);
    assert!(r.message.contains("no feasible initial contact"), "{}", r.message);
}

#[test]
fn parallel_and_serial_give_the_same_bits() {
    let (_, mut p) = round_trip(hex_push(), &[0.4, 0.8], &[]);
    p.options.parallel = true;
    let a = locate(&p).unwrap();
    p.options.parallel = false;
    let b = locate(&p).unwrap();
    assert_eq!(a, b);
    assert!(a.candidates.len() > 1);
}

#[test]
fn noisy_readings_are_fitted_by_least_squares() {
    let times: Vec<f64> = (1..=6).map(|k| (0.8 * k as f64 / 6.0).min(0.8)).collect();
    let sigma = 2e-4;
    let mut rng = crate::experiments::rng::StreamRng::new(3);
    let noise: Vec<f64> = times.iter().map(|_| sigma * rng.normal()).collect();
    let (sc, mut p) = round_trip(hex_push(), &times, &noise);
    p.options.noise = sigma;
    let r = locate(&p).unwrap();
    assert!(r.success && !r.ambiguous, "{}", r.message);
    assert!(r.stats.refined >= 1);
    let best = &r.candidates[0];
    assert_eq!(best.edge, Some(2));
    // The residual is about the noise, and the fit beats the root of the
    // first reading alone.
    assert!(best.residual < 2.0 * sigma && best.residual > 0.2 * sigma, "{}", best.residual);
    let err = region_distance(&sc.object, best.pose, true_pose(&sc));
    assert!(err < 2e-4, "pose error {err}");
    let mut exact = p.clone();
    exact.readings.truncate(1);
    exact.options.noise = 0.0;
    let first_only = locate(&exact).unwrap();
    let e1 = first_only
        .candidates
        .iter()
        .find(|c| c.edge == Some(2))
        .map(|c| region_distance(&sc.object, c.pose, true_pose(&sc)));
    assert!(e1.is_some_and(|e1| err < e1), "{err} vs {e1:?}");
}

#[test]
fn a_table_finds_what_shooting_finds_and_refuses_another_push() {
    let (sc, p) = round_trip(hex_push(), &[0.4, 0.8], &[]);
    let t = table::Table::build(&p, Some(40)).unwrap();
    assert_eq!(t.len(), 6 * 40);
    let mut serial = p.clone();
    serial.options.parallel = false;
    assert_eq!(table::Table::build(&serial, Some(40)).unwrap(), t);
    let dir = std::env::temp_dir().join(format!("pushcore-locate-table-{}.json", std::process::id()));
    let path = dir.to_string_lossy().to_string();
    t.save(&path).unwrap();
    let loaded = table::Table::load(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(loaded, t);
    let by_table = table::locate_with_table(&p, &loaded).unwrap();
    let by_shooting = locate(&p).unwrap();
    assert_eq!(by_table.method, LocateMethod::Table);
    assert!(by_table.success && !by_table.ambiguous);
    let (a, b) = (&by_table.candidates[0], &by_shooting.candidates[0]);
    assert_eq!(a.edge, b.edge);
    assert!((a.s - b.s).abs() < 1e-9);
    assert!(region_distance(&sc.object, a.pose, true_pose(&sc)) < 1e-8);
    assert!(by_table.stats.simulations < by_shooting.stats.simulations / 2, "{:?}", by_table.stats);
    // Other readings of the same push: fine. Another push: refused.
    let mut other = p.clone();
    other.readings[0].u += 0.01;
    assert!(table::locate_with_table(&other, &loaded).is_ok());
    other.scenario.contact.u += 0.01;
    let e = table::locate_with_table(&other, &loaded).unwrap_err().to_string();
    assert!(e.starts_with("observer.table:"), "{e}");
    assert!(table::Table::from_json("{}", "x.json").unwrap_err().to_string().starts_with("observer.table:"));
}

/// A sensor's stream: a push of the hexagon read at 2000 Hz with `sigma` of
/// Gaussian noise, as `{"t": [...], "u": [...]}`. The push is oblique (the
/// object turns by a radian): a push straight at a near-regular hexagon
/// says little about which edge it touches, and at 0.5 degree of noise
/// several edges explain it (a real ambiguity).
fn noisy_stream(sigma: f64, seed: u64) -> (Scenario, serde_json::Value, Vec<f64>) {
    let mut sc = hex_push();
    sc["contact"]["u"] = json!(1.2);
    sc["finger_motion"][0]["acceleration"] = json!([0.15, 0.25]);
    let scen = Scenario::from_value(&Value::from(&sc)).unwrap();
    let times: Vec<f64> = (1..=1600).map(|k| k as f64 / 2000.0).collect();
    let tr = simulate_at(&scen, &times).unwrap();
    assert_eq!(tr.status, 0);
    let mut rng = crate::experiments::rng::StreamRng::stream(seed, 0, 0);
    let u: Vec<f64> = tr.u.iter().map(|u| u + sigma * rng.normal()).collect();
    sc["contact"] = json!({"u": scen.contact.u});
    sc["readings"] = json!({"t": times, "u": u, "noise": sigma});
    (scen, sc, tr.u)
}

#[test]
fn a_dense_noisy_stream_gives_the_pose_within_the_noise() {
    let sigma = 0.5f64.to_radians();
    let (scen, sc, truth) = noisy_stream(sigma, 7);
    let p = Problem::from_value(&Value::from(&sc)).unwrap();
    assert_eq!(p.readings.len(), 1600);
    assert_eq!(p.options.noise, sigma, "the stream's stated noise is the observer's");
    // Shooting aims at the middle and the end, at a local fit: far closer to
    // the truth than a single reading's noise.
    let [mid, last] = p.shooting_targets();
    assert_eq!((mid, last), (799, 1599));
    for j in [mid, last] {
        let e = (p.target_u(j) - truth[j]).abs();
        assert!(e < 0.3 * sigma, "target {j}: error {e:.2e} against a reading's {sigma:.2e}");
    }
    let r = locate(&p).unwrap();
    assert!(r.success && !r.ambiguous, "{}", r.message);
    let best = &r.candidates[0];
    assert_eq!(best.edge, Some(2));
    let t = true_pose(&scen);
    assert!((best.pose.x - t.x).hypot(best.pose.y - t.y) < 1e-4, "{:?} against {:?}", best.pose, t);
    assert!((best.pose.theta - t.theta).abs() < 0.1f64.to_radians());
    // The least squares used every reading: the residual is the noise's.
    assert!((best.residual / sigma - 1.0).abs() < 0.1, "residual {:.3} sigma", best.residual / sigma);
    assert_eq!(best.misfits.len(), 1600);
}

#[test]
fn a_stream_drops_invalid_readings_and_observer_noise_wins() {
    let (_, mut sc, _) = noisy_stream(0.01, 1);
    let n = 1600;
    let valid: Vec<bool> = (0..n).map(|k| k % 4 != 0).collect();
    sc["readings"]["valid"] = json!(valid);
    let p = Problem::from_value(&Value::from(&sc)).unwrap();
    assert_eq!(p.readings.len(), 1200);
    assert!(p.readings.iter().all(|r| !((r.t * 2000.0).round() as usize - 1).is_multiple_of(4)));
    sc["observer"] = json!({"noise": 0.02});
    assert_eq!(Problem::from_value(&Value::from(&sc)).unwrap().options.noise, 0.02);
    sc["readings"]["valid"] = json!([true]);
    let e = Problem::from_value(&Value::from(&sc)).unwrap_err().to_string();
    assert!(e.starts_with("readings.valid"), "{e}");
    sc["readings"]["valid"] = json!(valid);
    sc["readings"]["noise"] = json!(-1.0);
    let e = Problem::from_value(&Value::from(&sc)).unwrap_err().to_string();
    assert!(e.starts_with("readings.noise"), "{e}");
}

#[test]
fn exact_dense_readings_are_not_smoothed() {
    let (_, sc, _) = noisy_stream(0.0, 1);
    let p = Problem::from_value(&Value::from(&sc)).unwrap();
    let [mid, _] = p.shooting_targets();
    assert_eq!(p.target_u(mid), p.readings[mid].u);
    let r = locate(&p).unwrap();
    assert!(r.success && !r.ambiguous && r.candidates[0].residual < 1e-8, "{}", r.message);
}

/// The likelihood-ratio rule, directly: two different poses (two edges of
/// the hexagon) with made-up misfits over K readings; ambiguous exactly when
/// both are consistent and `K (r2^2 - r1^2) <= 10.83 sigma^2`.
#[test]
fn ambiguity_with_noise_is_the_likelihood_ratio_bound() {
    let sigma = 0.01;
    let (_, mut p) = round_trip(hex_push(), &(1..=100).map(|k| k as f64 * 0.008).collect::<Vec<_>>(), &[]);
    p.options.noise = sigma;
    let k = p.readings.len() as f64;
    let found = |f: usize, r: f64| candidates::Found { feature: f, s: 0.0, misfits: vec![r; p.readings.len()] };
    let r1 = sigma;
    for (gap, want) in [(10.0, true), (11.7, false)] {
        // K (r2^2 - r1^2) = gap sigma^2.
        let r2 = (r1 * r1 + gap * sigma * sigma / k).sqrt();
        let (cands, ambiguous) = candidates::assemble(&p, vec![found(1, r1), found(4, r2)]);
        assert!(cands.iter().all(|c| c.consistent), "both within the consistency bound");
        assert_eq!(ambiguous, want, "gap {gap} sigma^2");
    }
    // Without stated noise, any two consistent different poses are ambiguous.
    p.options.noise = 0.0;
    let (_, ambiguous) = candidates::assemble(&p, vec![found(1, 1e-9), found(4, 2e-9)]);
    assert!(ambiguous);
}

/// The rolling-and-sliding push of `examples/rolling_sliding.json` (contact
/// friction 0.15) with contact friction `mu_c`, on a disk or ellipse finger.
fn friction_push(mu_c: f64, finger: serde_json::Value) -> serde_json::Value {
    json!({
        "finger": finger,
        "object": {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.05, 0.03], [0.01, 0.05]], "mass": 0.1},
        "support_friction": 0.3, "contact_friction": mu_c,
        "contact": {"edge": 0, "s": 0.004, "u": std::f64::consts::FRAC_PI_2},
        "finger_motion": [
            {"duration": 0.3, "acceleration": [0.1, 0.25]}, {"duration": 0.5, "acceleration": [-0.2, 0.1]}
        ],
    })
}

/// The direction two bending bridges read, from the trajectory's forces
/// directly: the force on the finger `-(N n + T t)` (`n` the finger's
/// outward normal at the contact, `t` it turned by +90 degrees), its angle
/// `atan2(-f_y, -f_x)` and, on an ellipse, the polar angle of the rim point
/// with that normal (found by bisection on the rim, not by formula).
fn bridges_read(finger: &crate::geometry::Finger, u: f64, normal: f64, tangential: f64) -> f64 {
    use crate::geometry::Curve;
    let fl = finger.local(finger.param_from_u(u));
    let n = fl.outward_normal();
    let t = crate::Vec2::new(-n.y, n.x);
    let f = -(n * normal + t * tangential);
    let psi = (-f.y).atan2(-f.x);
    match *finger {
        crate::geometry::Finger::Ellipse { .. } => {
            // The rim point whose normal has angle psi, near u.
            let normal_angle = |v: f64| {
                let m = finger.local(finger.param_from_u(v)).outward_normal();
                crate::geometry::finger::wrap_angle(m.y.atan2(m.x) - psi)
            };
            let (mut a, mut b) = (u - 0.5, u + 0.5);
            assert!(normal_angle(a) < 0.0 && normal_angle(b) > 0.0);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if normal_angle(m) < 0.0 {
                    a = m;
                } else {
                    b = m;
                }
            }
            crate::geometry::finger::wrap_angle(0.5 * (a + b))
        }
        _ => psi,
    }
}

#[test]
fn the_force_direction_prediction_is_the_simulated_forces_direction() {
    use crate::readings::Measurement;
    let times: Vec<f64> = (1..=80).map(|k| 0.01 * k as f64).collect();
    let fingers =
        [json!({"type": "disk", "radius": 0.01}), json!({"type": "ellipse", "a": 0.012, "b": 0.008, "angle": 0.3})];
    for finger in fingers {
        let sc = Scenario::from_value(&Value::from(&friction_push(0.15, finger.clone()))).unwrap();
        let tr = simulate_at(&sc, &times).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        let (mut worst, mut biggest) = (0.0f64, 0.0f64);
        for k in 0..tr.u.len() {
            let (n, t) = (tr.normal_force[k], tr.tangential_force[k]);
            let want = bridges_read(&sc.finger, tr.u[k], n, t);
            let got = Measurement::ForceDirection.predict(&sc.finger, tr.u[k], n, t);
            worst = worst.max(crate::geometry::finger::wrap_angle(got - want).abs());
            biggest = biggest.max(crate::geometry::finger::wrap_angle(got - tr.u[k]).abs());
            assert_eq!(Measurement::Contact.predict(&sc.finger, tr.u[k], n, t), tr.u[k]);
        }
        assert!(worst < 1e-9, "{finger}: worst error {worst}");
        // The push rolls and slides: on the disk the force leaves the normal
        // by up to atan(0.15); on the ellipse the polar angle moves more.
        let phi = 0.15f64.atan();
        let disk = matches!(sc.finger, crate::geometry::Finger::Disk { .. });
        assert!(biggest > 0.8 * phi && (!disk || biggest < phi + 1e-9), "{finger}: largest bias {biggest}");
    }
}

/// The locate problem of a push whose readings are what the bridges read
/// (`force`) or the contact itself, at `times`.
fn sensed_problem(sc: &serde_json::Value, times: &[f64], force: bool, measurement: Option<&str>) -> Problem {
    let scen = Scenario::from_value(&Value::from(sc)).unwrap();
    let tr = simulate_at(&scen, times).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    let u: Vec<f64> = (0..tr.u.len())
        .map(|k| {
            if force {
                bridges_read(&scen.finger, tr.u[k], tr.normal_force[k], tr.tangential_force[k])
            } else {
                tr.u[k]
            }
        })
        .collect();
    let mut p = sc.clone();
    p["contact"] = json!({"u": sc["contact"]["u"]});
    p["readings"] = json!({"t": times, "u": u});
    if let Some(m) = measurement {
        p["readings"]["measurement"] = json!(m);
    }
    Problem::from_value(&Value::from(&p)).unwrap()
}

#[test]
fn locate_fits_force_directions_under_contact_friction() {
    let sc = friction_push(0.15, json!({"type": "disk", "radius": 0.01}));
    let times = [0.2, 0.4, 0.6, 0.8];
    // The stream says what it measures; the observer follows it.
    let p = sensed_problem(&sc, &times, true, Some("force_direction"));
    assert_eq!(p.measurement, crate::readings::Measurement::ForceDirection);
    let r = locate(&p).unwrap();
    assert!(r.success && !r.ambiguous, "{}", r.message);
    let best = &r.candidates[0];
    assert_eq!(best.edge, Some(0));
    assert!((best.s - 0.004).abs() < 1e-7, "s = {}", best.s);
    // The same readings taken as the contact explain nothing.
    let mut as_contact = p.clone();
    as_contact.measurement = crate::readings::Measurement::Contact;
    let wrong = locate(&as_contact).unwrap();
    assert!(!wrong.success || (wrong.candidates[0].s - 0.004).abs() > 1e-4, "{}", wrong.message);
    // observer.measurement overrides the stream's.
    let mut v = sc.clone();
    v["contact"] = json!({"u": sc["contact"]["u"]});
    v["readings"] = json!({"t": [0.4], "u": [1.6], "measurement": "force_direction"});
    v["observer"] = json!({"measurement": "contact"});
    assert_eq!(Problem::from_value(&Value::from(&v)).unwrap().measurement, crate::readings::Measurement::Contact);
}

#[test]
fn without_contact_friction_the_force_direction_is_the_contact() {
    // mu_c = 0: T = 0 throughout, so the two measurements give the same
    // answer, bit for bit.
    for finger in [json!({"type": "disk", "radius": 0.01}), json!({"type": "ellipse", "a": 0.012, "b": 0.008})] {
        let sc = friction_push(0.0, finger);
        let times = [0.2, 0.4, 0.6, 0.8];
        let a = locate(&sensed_problem(&sc, &times, false, None)).unwrap();
        let b = locate(&sensed_problem(&sc, &times, false, Some("force_direction"))).unwrap();
        assert!(a.success);
        assert_eq!(a, b);
    }
}

#[test]
fn the_force_direction_needs_a_round_finger() {
    let mut v = hex_push();
    v["object"] = json!({"type": "ellipse", "a": 0.03, "b": 0.02});
    v["finger"] = json!({"type": "line", "normal": [0.0, 1.0]});
    v["contact"] = json!({"u": 0.0});
    v["readings"] = json!({"t": [0.4], "u": [0.001], "measurement": "force_direction"});
    let e = Problem::from_value(&Value::from(&v)).unwrap_err().to_string();
    assert!(e.starts_with("readings.measurement:"), "{e}");
    v["readings"] = json!({"t": [0.4], "u": [0.001]});
    v["observer"] = json!({"measurement": "force_direction"});
    let e = Problem::from_value(&Value::from(&v)).unwrap_err().to_string();
    assert!(e.starts_with("observer.measurement:"), "{e}");
    v["observer"] = json!({"measurement": "angle"});
    let e = Problem::from_value(&Value::from(&v)).unwrap_err().to_string();
    assert!(e.starts_with("observer.measurement:"), "{e}");
}
