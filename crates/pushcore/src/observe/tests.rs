use super::*;
use crate::mechanics::FingerMotion;
use crate::scenario::Scenario;
use crate::simulate::{simulate_at, Trajectory};

/// A disk (r = 1 cm) pushing a 6-gon from a moving state, with support
/// friction 0.3 and the given contact friction.
fn scenario(mu_c: f64, s: f64, omega: f64, v_t: f64, accel: [f64; 2]) -> Scenario {
    let text = format!(
        r#"{{"finger": {{"type": "disk", "radius": 0.01}},
            "object": {{"type": "polygon", "mass": 0.2, "vertices": [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03],
                                                               [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]}},
            "support_friction": 0.3, "contact_friction": {mu_c}, "gravity": 9.81,
            "contact": {{"edge": 3, "s": {s}, "u": 1.5}},
            "object_velocity": {{"omega": {omega}, "v_t": {v_t}}},
            "finger_velocity": [0.0, 0.05],
            "finger_motion": [{{"duration": 0.6, "acceleration": [{}, {}]}}],
            "duration": 0.6, "sample_rate": 1000,
            "integrator": {{"method": "dopri5", "rtol": 1e-12, "atol": 1e-14}}}}"#,
        accel[0], accel[1]
    );
    Scenario::from_json_str(&text).unwrap()
}

fn truth(sc: &Scenario) -> Trajectory {
    let tr = simulate_at(sc, &sc.sample_times()).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    tr
}

const H_MAX: f64 = 2.5e-4;

fn v_t(tr: &Trajectory, i: usize) -> f64 {
    let u = tr.u[i];
    -u.sin() * tr.vx[i] + u.cos() * tr.vy[i]
}

fn run(sc: &Scenario, tr: &Trajectory, cfg: GhoConfig, start: (f64, f64, f64)) -> Vec<Estimate> {
    let sys = DiskPolygon::new(
        &sc.finger,
        std::sync::Arc::new(sc.object.clone()),
        sc.contact.edge,
        sc.support_friction,
        sc.gravity,
    )
    .unwrap();
    let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
    let e0 = Estimate { t: tr.t[0], u: tr.u[0], s: start.0, omega: start.1, v_t: start.2 };
    let mut obs = Gho::new(sys, cfg, motion, e0).unwrap();
    let mut out = vec![obs.estimate()];
    for i in 1..tr.t.len() {
        out.push(obs.update(tr.t[i], tr.u[i]).unwrap());
    }
    out
}

/// Zero gain and the true initial state: the observer is a copy of the
/// system, so it reproduces the simulator (this catches sign errors in (32)
/// and (43)).
#[test]
fn zero_gain_copy_reproduces_the_simulator() {
    for (model, mu_c) in [(ObserverModel::Frictionless, 0.0), (ObserverModel::Rolling, 5.0)] {
        for accel in [[0.0, 0.0], [0.02, 0.025]] {
            let sc = scenario(mu_c, -0.004, 0.3, if mu_c > 0.0 { 0.0 } else { 0.004 }, accel);
            let mut sc = sc;
            if mu_c > 0.0 {
                // Rolling: the object's velocity must have no slip; v_T = v_FT + omega h.
                let sys = DiskPolygon::new(&sc.finger, std::sync::Arc::new(sc.object.clone()), 3, 0.3, 9.81).unwrap();
                let vft = -(1.5f64).sin() * 0.0 + (1.5f64).cos() * 0.05;
                sc.object_velocity = Some((0.3, vft + 0.3 * sys.h));
            }
            let tr = truth(&sc);
            if mu_c > 0.0 {
                assert!(tr.mode.iter().all(|m| m.as_str() == "rolling"));
            }
            let cfg = GhoConfig { model, zeta: 0.0, duty: None, h_max: H_MAX, guard: true };
            let est = run(&sc, &tr, cfg, (tr.s[0], tr.omega[0], v_t(&tr, 0)));
            let mut worst = [0.0f64; 4];
            for (i, e) in est.iter().enumerate() {
                worst[0] = worst[0].max((e.u - tr.u[i]).abs());
                worst[1] = worst[1].max((e.s - tr.s[i]).abs());
                worst[2] = worst[2].max((e.omega - tr.omega[i]).abs());
                worst[3] = worst[3].max((e.v_t - v_t(&tr, i)).abs());
            }
            assert!(
                worst[0] < 1e-9 && worst[1] < 1e-11 && worst[2] < 1e-8 && worst[3] < 1e-10,
                "{model:?} {accel:?}: {worst:?}"
            );
        }
    }
}

/// From a wrong estimate on the right edge the estimate converges.
#[test]
fn converges_from_a_perturbed_estimate() {
    for (model, mu_c) in [(ObserverModel::Frictionless, 0.0), (ObserverModel::Rolling, 5.0)] {
        let mut sc = scenario(mu_c, -0.004, 0.3, 0.004, [0.0, 0.025]);
        sc.duration = 0.6;
        if mu_c > 0.0 {
            let sys = DiskPolygon::new(&sc.finger, std::sync::Arc::new(sc.object.clone()), 3, 0.3, 9.81).unwrap();
            sc.object_velocity = Some((0.3, (1.5f64).cos() * 0.05 + 0.3 * sys.h));
        }
        let tr = truth(&sc);
        let cfg = GhoConfig { model, ..GhoConfig::default() };
        let est = run(&sc, &tr, cfg, (tr.s[0] + 0.006, tr.omega[0] - 0.4, v_t(&tr, 0) - 0.002));
        let n = tr.t.len() - 1;
        let e = est[n];
        assert!((e.s - tr.s[n]).abs() < 1e-4, "{model:?}: s {} vs {}", e.s, tr.s[n]);
        assert!((e.omega - tr.omega[n]).abs() < 1e-2, "{model:?}: omega {} vs {}", e.omega, tr.omega[n]);
    }
}

#[test]
#[ignore]
fn probe_observer_cost() {
    let mut sc = scenario(0.0, -0.004, 0.3, 0.004, [0.0, 0.025]);
    sc.sample_rate = 2000.0;
    let tr = truth(&sc);
    let t = std::time::Instant::now();
    let n = 20;
    for _ in 0..n {
        let _ = run(&sc, &tr, GhoConfig::default(), (0.0, 0.0, 0.0));
    }
    eprintln!("{:.2} us per sample", t.elapsed().as_secs_f64() / (n * tr.t.len()) as f64 * 1e6);
}

/// The estimate's world pose and velocity: with zero gain from the true
/// state, the simulator's own (to the integrators' accuracy).
#[test]
fn object_state_is_the_simulators() {
    let sc = scenario(0.0, -0.004, 0.3, 0.004, [0.01, 0.025]);
    let tr = truth(&sc);
    let cfg = GhoConfig { zeta: 0.0, h_max: H_MAX, ..GhoConfig::default() };
    let sys = DiskPolygon::new(&sc.finger, std::sync::Arc::new(sc.object.clone()), 3, 0.3, 9.81).unwrap();
    let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
    let e0 = Estimate { t: 0.0, u: tr.u[0], s: tr.s[0], omega: tr.omega[0], v_t: v_t(&tr, 0) };
    let mut obs = Gho::new(sys, cfg, motion, e0).unwrap();
    let mut worst = [0.0f64; 6];
    for i in 0..tr.t.len() {
        let e = if i == 0 { obs.current() } else { obs.feed(tr.t[i], tr.u[i]).unwrap() };
        let o = obs.object_state(&e);
        let truth = [tr.x[i], tr.y[i], tr.theta[i], tr.vx[i], tr.vy[i], tr.omega[i]];
        for (w, (a, b)) in worst.iter_mut().zip([o.x, o.y, o.theta, o.vx, o.vy, o.omega].iter().zip(truth)) {
            *w = w.max((a - b).abs());
        }
    }
    assert!(worst.iter().all(|&w| w < 1e-9), "{worst:?}");
}

/// A paper-size polygon (radii 3-6 cm) whose 7.4 cm edge the old default
/// bank of 4 did not cover: the default bank converges.
#[test]
fn the_default_bank_covers_a_long_edge() {
    use super::tables::{run_test, GhoOutcome, TableConfig};
    let cfg = TableConfig {
        model: ObserverModel::Frictionless,
        a_f: 0.0,
        unknown_edge: false,
        zeta: 10.0,
        duty: Some(super::problem::PAPER_DUTY),
        guard: true,
        restarts: Some(4),
        rate: 100.0,
        noise: 0.0,
        bias: 0.0,
        radii: Some((0.03, 0.06)),
        all_pushes: false,
    };
    let old = run_test(&cfg, 8).unwrap();
    assert!(old.edge_length > 0.07 && old.outcome == GhoOutcome::Failure, "{old:?}");
    let new = run_test(&TableConfig { restarts: None, ..cfg }, 8).unwrap();
    assert_eq!(new.outcome, GhoOutcome::Success, "{new:?}");
    assert_eq!((new.edge, new.n_vertices, new.edge_length), (old.edge, old.n_vertices, old.edge_length));
}

/// `radii` draws other polygons; without it the protocol draws as before
/// (these seeds' results are those of the protocol before the option).
#[test]
fn radii_draw_other_polygons_and_the_default_is_unchanged() {
    use super::tables::{run_test, GhoOutcome, TableConfig};
    let cfg = TableConfig {
        model: ObserverModel::Frictionless,
        a_f: 0.0,
        unknown_edge: false,
        zeta: 10.0,
        duty: Some(super::problem::PAPER_DUTY),
        guard: true,
        restarts: Some(4),
        rate: 100.0,
        noise: 0.0,
        bias: 0.0,
        radii: None,
        all_pushes: false,
    };
    // (seed, time, n_vertices, edge, redraws, edge length in mm); seed 2
    // converged at 0.24 s before the bank's reported member changed only
    // for a score a tenth of its own; seed 1 at 0.42 s before an
    // unconverged run was re-seeded from the readings.
    let before =
        [(0, 0.49, 4, 2, 0, 41.7), (1, 0.05, 4, 0, 1, 37.1), (2, 0.58, 3, 2, 1, 94.2), (30, 0.45, 5, 2, 0, 54.1)];
    for (seed, time, nv, edge, redraws, len) in before {
        let r = run_test(&cfg, seed).unwrap();
        assert_eq!((r.outcome, r.n_vertices, r.edge, r.redraws), (GhoOutcome::Success, nv, edge, redraws));
        assert!((r.time.unwrap() - time).abs() < 1e-9 && (r.edge_length * 1e3 - len).abs() < 0.05, "{r:?}");
        let p = run_test(&TableConfig { radii: Some((0.03, 0.06)), ..cfg }, seed).unwrap();
        assert!((p.edge_length - r.edge_length).abs() > 1e-3 || p.n_vertices != r.n_vertices, "{p:?}");
        assert!(p.n_vertices <= 7);
    }
    for bad in [(0.06, 0.03), (0.0, 0.03), (-0.01, 0.03), (0.03, 0.03), (0.03, f64::NAN)] {
        let e = super::tables::run_tests(&TableConfig { radii: Some(bad), ..cfg }, &[0], false).unwrap_err();
        assert!(matches!(&e, crate::Error::Invalid { field, .. } if field == "radii"), "{e}");
    }
}
