//! Tests of the integrators: orders, tolerances, dense output, events,
//! errors, call counts.

use super::*;
use std::f64::consts::PI;

/// A system from closures: `f` the right-hand side, `g` the event functions.
struct FnSys<F, G> {
    f: F,
    g: G,
    n_ev: usize,
}

impl<const N: usize, F, G> OdeSystem<N> for FnSys<F, G>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<()>,
    G: FnMut(f64, &[f64; N], &mut [f64]),
{
    fn rhs(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Result<()> {
        (self.f)(t, y, dy)
    }
    fn n_events(&self) -> usize {
        self.n_ev
    }
    fn events(&mut self, t: f64, y: &[f64; N], out: &mut [f64]) {
        (self.g)(t, y, out)
    }
}

fn no_events<const N: usize>(_: f64, _: &[f64; N], _: &mut [f64]) {}

type NoEvents<const N: usize> = fn(f64, &[f64; N], &mut [f64]);

fn ode<const N: usize, F>(f: F) -> FnSys<F, NoEvents<N>>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<()>,
{
    FnSys { f, g: no_events::<N>, n_ev: 0 }
}

fn harmonic(_: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Result<()> {
    dy[0] = y[1];
    dy[1] = -y[0];
    Ok(())
}

const G: f64 = 9.81;

fn falling(_: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Result<()> {
    dy[0] = y[1];
    dy[1] = -G;
    Ok(())
}

fn max_abs_diff<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn dopri(rtol: f64, atol: f64) -> Integrator {
    Integrator::dopri5(rtol, atol)
}

// ---------------------------------------------------------------- RK4

#[test]
fn rk4_converges_with_order_four() {
    let t1 = 2.0;
    let ts = [1.2345];
    let mut errs = vec![];
    for &dt in &[0.1, 0.05, 0.025, 0.0125] {
        let mut s = ode(harmonic);
        let seg = integrate_segment(&mut s, &Integrator::rk4(dt), 0.0, [1.0, 0.0], t1, &ts).unwrap();
        let e_end = max_abs_diff(&seg.end.1, &[t1.cos(), -t1.sin()]);
        let e_smp = max_abs_diff(&seg.samples[0].1, &[ts[0].cos(), -ts[0].sin()]);
        errs.push((dt, e_end, e_smp));
    }
    for w in errs.windows(2) {
        let r_end = w[0].1 / w[1].1;
        let r_smp = w[0].2 / w[1].2;
        eprintln!(
            "rk4 dt {} -> {}: end error {:.3e} -> {:.3e} (ratio {r_end:.2}), off-grid sample ratio {r_smp:.2}",
            w[0].0, w[1].0, w[0].1, w[1].1
        );
        assert!((14.0..18.0).contains(&r_end), "end ratio {r_end}");
        assert!((13.0..19.0).contains(&r_smp), "sample ratio {r_smp}");
    }
}

#[test]
fn rk4_grid_samples_use_grid_state_and_last_step_lands_on_t1() {
    let mut s = ode(harmonic);
    let dt = 0.1;
    let grid3 = 3.0 * dt; // 0.30000000000000004, the grid point
    let seg = integrate_segment(&mut s, &Integrator::rk4(dt), 0.0, [1.0, 0.0], 1.05, &[0.0, 0.3, grid3, 1.05]).unwrap();
    assert_eq!(seg.samples.len(), 4);
    assert_eq!(seg.samples[0].1, [1.0, 0.0]);
    assert_eq!(seg.samples[1].0, 0.3);
    assert_eq!(seg.samples[1].1, seg.samples[2].1, "0.3 is within 1e-12 of the grid point");
    assert_eq!(seg.end.0, 1.05);
    assert_eq!(seg.samples[3].1, seg.end.1);
    assert_eq!(seg.n_steps, 11, "10 full steps and a half one");
    // Grid samples cost nothing extra.
    assert_eq!(seg.n_rhs, 4 * seg.n_steps);
}

#[test]
fn rk4_counts_rhs_calls() {
    let mut s = ode(harmonic);
    let ts = [0.05, 0.1, 0.15, 0.22, 0.3];
    let seg = integrate_segment(&mut s, &Integrator::rk4(0.1), 0.0, [1.0, 0.0], 0.3, &ts).unwrap();
    assert_eq!(seg.n_steps, 3);
    assert_eq!(seg.n_rejected, 0);
    // 3 off-grid samples (0.05, 0.15, 0.22) at 3 evaluations each.
    assert_eq!(seg.n_rhs, 4 * 3 + 3 * 3);
}

#[test]
fn rk4_partial_step_equals_a_shortened_last_step() {
    // The off-grid sample at 0.27 is the RK4 step 0.2 -> 0.27, which is also
    // the last step of an integration to 0.27.
    let mut s = ode(harmonic);
    let a = integrate_segment(&mut s, &Integrator::rk4(0.1), 0.0, [1.0, 0.0], 1.0, &[0.27]).unwrap();
    let b = integrate_segment(&mut s, &Integrator::rk4(0.1), 0.0, [1.0, 0.0], 0.27, &[]).unwrap();
    assert_eq!(a.samples[0].1, b.end.1);
}

// ---------------------------------------------------------------- DOPRI5

/// Error in Hairer's norm, scaled by `atol + rtol |y|`.
fn scaled_err<const N: usize>(y: &[f64; N], exact: &[f64; N], rtol: f64, atol: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        s += ((y[i] - exact[i]) / (atol + rtol * exact[i].abs())).powi(2);
    }
    (s / N as f64).sqrt()
}

#[test]
fn dopri5_decay_meets_tolerance() {
    let ts: Vec<f64> = (1..=100).map(|i| 0.1 * i as f64 + 0.0123).collect();
    for &tol in &[1e-4, 1e-6, 1e-8, 1e-10] {
        let mut s = ode(|_, y: &[f64; 1], dy: &mut [f64; 1]| {
            dy[0] = -y[0];
            Ok(())
        });
        let seg = integrate_segment(&mut s, &dopri(tol, tol), 0.0, [1.0], 10.1, &ts).unwrap();
        let e_end = scaled_err(&seg.end.1, &[(-10.1f64).exp()], tol, tol);
        let e_dense = seg.samples.iter().map(|(t, y)| scaled_err(y, &[(-t).exp()], tol, tol)).fold(0.0, f64::max);
        eprintln!(
            "dopri5 y'=-y tol {tol:e}: steps {} rejected {} n_rhs {}, scaled error end {e_end:.3}, \
             dense max {e_dense:.3}",
            seg.n_steps, seg.n_rejected, seg.n_rhs
        );
        assert!(e_end < 3.0, "end {e_end}");
        assert!(e_dense < 3.0, "dense {e_dense}");
    }
}

#[test]
fn dopri5_harmonic_meets_tolerance_and_dense_output_matches() {
    let t1 = 20.0;
    let ts: Vec<f64> = (0..=1000).map(|i| t1 * i as f64 / 1000.0).collect();
    for &tol in &[1e-5, 1e-7, 1e-9, 1e-11] {
        let mut s = ode(harmonic);
        let seg = integrate_segment(&mut s, &dopri(tol, tol), 0.0, [1.0, 0.0], t1, &ts).unwrap();
        assert_eq!(seg.samples.len(), ts.len());
        let e_end = max_abs_diff(&seg.end.1, &[t1.cos(), -t1.sin()]);
        let e_dense = seg.samples.iter().map(|(t, y)| max_abs_diff(y, &[t.cos(), -t.sin()])).fold(0.0, f64::max);
        eprintln!(
            "dopri5 harmonic tol {tol:e} over 20: steps {} rejected {}, |err| end {:.2e} ({:.2} tol), \
             dense max {:.2e} ({:.2} tol)",
            seg.n_steps,
            seg.n_rejected,
            e_end,
            e_end / tol,
            e_dense,
            e_dense / tol
        );
        // Global error over ~3 periods: a small multiple of the tolerance.
        assert!(e_end < 20.0 * tol, "end {e_end}");
        assert!(e_dense < 20.0 * tol, "dense {e_dense}");
    }
}

/// Kepler problem with mu = 1, a = 1 (period 2 pi), from perihelion.
fn kepler(_: f64, y: &[f64; 4], dy: &mut [f64; 4]) -> Result<()> {
    let r2 = y[0] * y[0] + y[1] * y[1];
    let r3 = r2 * r2.sqrt();
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = -y[0] / r3;
    dy[3] = -y[1] / r3;
    Ok(())
}

/// The exact Kepler state at time t (Kepler's equation by Newton).
fn kepler_exact(e: f64, t: f64) -> [f64; 4] {
    let m = t; // mean motion 1
    let mut ea = if e > 0.8 { PI } else { m };
    for _ in 0..50 {
        let d = (ea - e * ea.sin() - m) / (1.0 - e * ea.cos());
        ea -= d;
        if d.abs() < 1e-16 {
            break;
        }
    }
    let b = (1.0 - e * e).sqrt();
    let edot = 1.0 / (1.0 - e * ea.cos());
    [ea.cos() - e, b * ea.sin(), -ea.sin() * edot, b * ea.cos() * edot]
}

#[test]
fn dopri5_kepler_orbit_and_dense_output() {
    let e = 0.6;
    let y0 = kepler_exact(e, 0.0);
    assert!((y0[3] - ((1.0 + e) / (1.0 - e)).sqrt()).abs() < 1e-14);
    let t1 = 2.0 * PI;
    let ts: Vec<f64> = (0..=400).map(|i| t1 * i as f64 / 400.0).collect();
    // The tolerance bounds the local error; over an eccentric orbit the
    // global (mostly phase) error is a few hundred times it (scipy's RK45
    // gives 390-840 x tol on the same problem), and shrinks in proportion.
    let mut prev: Option<f64> = None;
    for &tol in &[1e-6, 1e-8, 1e-10] {
        let mut s = ode(kepler);
        let seg = integrate_segment(&mut s, &dopri(tol, tol), 0.0, y0, t1, &ts).unwrap();
        let e_end = max_abs_diff(&seg.end.1, &y0);
        let e_dense = seg.samples.iter().map(|(t, y)| max_abs_diff(y, &kepler_exact(e, *t))).fold(0.0, f64::max);
        eprintln!(
            "dopri5 kepler e=0.6 tol {tol:e}: steps {} rejected {}, one-period |err| {:.2e} ({:.1} tol), \
             dense max {:.2e} ({:.1} tol)",
            seg.n_steps,
            seg.n_rejected,
            e_end,
            e_end / tol,
            e_dense,
            e_dense / tol
        );
        assert!(e_end < 1000.0 * tol, "end {e_end}");
        assert!(e_dense < 1000.0 * tol, "dense {e_dense}");
        if let Some(p) = prev {
            assert!(p / e_dense > 30.0, "tolerance proportionality {}", p / e_dense);
        }
        prev = Some(e_dense);
    }
}

#[test]
fn dopri5_step_counts_match_hairers_code() {
    // Accepted / rejected steps as given, on the same problems, by the
    // ode_solvers 0.6.2 port of Hairer's dopri5.f (whose final states agree
    // with ours to 1e-13); it counts one more evaluation (f(t0) twice).
    let e = 0.6;
    let y0 = kepler_exact(e, 0.0);
    for (tol, acc, rej) in [(1e-4, 17, 4), (1e-6, 35, 9), (1e-8, 80, 1), (1e-10, 198, 0)] {
        let seg = integrate_segment(&mut ode(kepler), &dopri(tol, tol), 0.0, y0, 2.0 * PI, &[]).unwrap();
        assert_eq!((seg.n_steps, seg.n_rejected), (acc, rej), "kepler tol {tol:e}");
    }
    let vdp5 = |_: f64, y: &[f64; 4], dy: &mut [f64; 4]| -> Result<()> {
        dy[0] = y[1];
        dy[1] = 5.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
        dy[2] = y[3];
        dy[3] = -y[2];
        Ok(())
    };
    for (tol, acc, rej) in [(1e-4, 106, 19), (1e-6, 229, 25), (1e-8, 538, 9), (1e-10, 1326, 6)] {
        let seg = integrate_segment(&mut ode(vdp5), &dopri(tol, tol), 0.0, [2.0, 0.0, 1.0, 0.0], 20.0, &[]).unwrap();
        assert_eq!((seg.n_steps, seg.n_rejected), (acc, rej), "vdp tol {tol:e}");
        assert_eq!(seg.n_rhs, 2 + 6 * (acc + rej));
    }
}

fn vdp(_: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Result<()> {
    let mu = 2.0;
    dy[0] = y[1];
    dy[1] = mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    Ok(())
}

#[test]
fn dopri5_van_der_pol_against_tight_references() {
    let t1 = 10.0;
    let y0 = [2.0, 0.0];
    let ts: Vec<f64> = (1..=97).map(|i| 0.1 * i as f64 + 0.0321).collect();
    // Two independent references: RK4 with a tiny step and DOPRI5 at 1e-13.
    let mut s = ode(vdp);
    let r_rk4 = integrate_segment(&mut s, &Integrator::rk4(2e-4), 0.0, y0, t1, &ts).unwrap();
    let r_dp = integrate_segment(&mut s, &dopri(1e-13, 1e-13), 0.0, y0, t1, &ts).unwrap();
    let agree = max_abs_diff(&r_rk4.end.1, &r_dp.end.1);
    let agree_s = r_rk4.samples.iter().zip(&r_dp.samples).map(|(a, b)| max_abs_diff(&a.1, &b.1)).fold(0.0, f64::max);
    eprintln!("van der pol mu=2 references: RK4(2e-4) vs DOPRI5(1e-13): end {agree:.2e}, samples {agree_s:.2e}");
    assert!(agree < 1e-10 && agree_s < 1e-10);
    for &tol in &[1e-5, 1e-7, 1e-9] {
        let seg = integrate_segment(&mut s, &dopri(tol, tol), 0.0, y0, t1, &ts).unwrap();
        let e_end = max_abs_diff(&seg.end.1, &r_dp.end.1);
        let e_dense = seg.samples.iter().zip(&r_dp.samples).map(|(a, b)| max_abs_diff(&a.1, &b.1)).fold(0.0, f64::max);
        eprintln!(
            "dopri5 van der pol tol {tol:e}: steps {} rejected {}, |err| end {:.2e} ({:.1} tol), \
             dense max {:.2e} ({:.1} tol)",
            seg.n_steps,
            seg.n_rejected,
            e_end,
            e_end / tol,
            e_dense,
            e_dense / tol
        );
        assert!(e_end < 100.0 * tol && e_dense < 100.0 * tol);
    }
}

#[test]
fn dopri5_dense_output_is_fourth_order() {
    // Fixed steps (h0 = h_max = h and a loose tolerance), sample mid-step:
    // the dense error shrinks ~32x per halving locally (order 4 interpolant
    // gives an O(h^5) local error) on top of the O(h^5) global error.
    let mut prev: Option<f64> = None;
    for &h in &[0.2, 0.1, 0.05] {
        let m = Integrator::Dopri5 { rtol: 1.0, atol: 1.0, h0: Some(h), h_max: Some(h) };
        let ts: Vec<f64> = (0..10).map(|i| (i as f64 + 0.37) * h).collect();
        let mut s = ode(|_, y: &[f64; 1], dy: &mut [f64; 1]| {
            dy[0] = -y[0];
            Ok(())
        });
        let seg = integrate_segment(&mut s, &m, 0.0, [1.0], 10.0 * h, &ts).unwrap();
        assert_eq!(seg.n_steps, 10);
        let e = seg.samples.iter().map(|(t, y)| (y[0] - (-t).exp()).abs()).fold(0.0, f64::max);
        if let Some(p) = prev {
            let r = p / e;
            eprintln!("dopri5 dense error h {h}: {e:.3e}, ratio {r:.1}");
            assert!(r > 14.0, "ratio {r}");
        }
        prev = Some(e);
    }
}

#[test]
fn dopri5_fsal_costs_six_evaluations_per_step() {
    // Automatic h0: 1 initial evaluation + 1 in hinit + 6 per attempted step.
    let mut s = ode(kepler);
    let seg =
        integrate_segment(&mut s, &dopri(1e-8, 1e-8), 0.0, kepler_exact(0.6, 0.0), 2.0 * PI, &[1.0, 2.0, 3.0]).unwrap();
    eprintln!("dopri5 kepler counts: n_rhs {} n_steps {} n_rejected {}", seg.n_rhs, seg.n_steps, seg.n_rejected);
    assert_eq!(seg.n_rhs, 2 + 6 * (seg.n_steps + seg.n_rejected));
    // Given h0, with rejections (h0 far too big): 1 + 6 per attempt.
    let m = Integrator::Dopri5 { rtol: 1e-8, atol: 1e-8, h0: Some(1.0), h_max: None };
    let seg = integrate_segment(&mut s, &m, 0.0, kepler_exact(0.6, 0.0), 2.0 * PI, &[]).unwrap();
    eprintln!("dopri5 kepler h0=1 counts: n_rhs {} n_steps {} n_rejected {}", seg.n_rhs, seg.n_steps, seg.n_rejected);
    assert!(seg.n_rejected > 0);
    assert_eq!(seg.n_rhs, 1 + 6 * (seg.n_steps + seg.n_rejected));
    assert!(max_abs_diff(&seg.end.1, &kepler_exact(0.6, 0.0)) < 1e-4);
}

#[test]
fn dopri5_respects_h_max_and_lands_on_t1() {
    let mut s = ode(harmonic);
    let m = Integrator::Dopri5 { rtol: 1e-3, atol: 1e-3, h0: None, h_max: Some(0.01) };
    let seg = integrate_segment(&mut s, &m, 0.0, [1.0, 0.0], 1.0, &[1.0]).unwrap();
    assert!(seg.n_steps >= 100);
    assert_eq!(seg.end.0, 1.0);
    assert_eq!(seg.samples[0].1, seg.end.1);
}

// ---------------------------------------------------------------- events

fn falling_with<const K: usize>(levels: [f64; K]) -> impl OdeSystem<2> {
    FnSys {
        f: falling,
        g: move |_: f64, y: &[f64; 2], out: &mut [f64]| {
            for (o, l) in out.iter_mut().zip(levels) {
                *o = y[0] - l;
            }
        },
        n_ev: K,
    }
}

fn methods() -> Vec<(&'static str, Integrator)> {
    vec![
        ("rk4 dt=0.1", Integrator::rk4(0.1)),
        ("rk4 dt=0.37", Integrator::rk4(0.37)),
        ("dopri5 1e-6", dopri(1e-6, 1e-6)),
        ("dopri5 1e-3", dopri(1e-3, 1e-3)),
    ]
}

#[test]
fn falling_body_event_located_to_1e_12() {
    let h0 = 10.0;
    let exact = (2.0 * h0 / G).sqrt();
    let ts: Vec<f64> = (0..=30).map(|i| 0.1 * i as f64).collect();
    for (name, m) in methods() {
        let mut s = falling_with([0.0]);
        let seg = integrate_segment(&mut s, &m, 0.0, [h0, 0.0], 3.0, &ts).unwrap();
        let ev = seg.event.expect("event");
        let dt = ev.t - exact;
        eprintln!(
            "{name}: falling body event t = {:.15} (exact {exact:.15}), error {dt:.2e}, end y = {:.2e}, n_rhs {}",
            ev.t, seg.end.1[0], seg.n_rhs
        );
        assert_eq!(ev.index, 0);
        assert!(dt.abs() <= 1e-12, "{name}: {dt:e}");
        assert_eq!(seg.end.0, ev.t);
        assert!(seg.end.1[0] <= 0.0 && seg.end.1[0] > -1e-10);
        // Samples stop at the event.
        assert_eq!(seg.samples.len(), 15);
        assert!(seg.samples.iter().all(|(t, _)| *t <= ev.t));
        for (t, y) in &seg.samples {
            assert!((y[0] - (h0 - 0.5 * G * t * t)).abs() < 1e-12);
        }
    }
}

#[test]
fn event_located_to_1e_12_at_a_later_start_time() {
    let t0 = 100.0;
    let exact = t0 + (2.0 * 10.0 / G).sqrt();
    for (name, m) in methods() {
        let mut s = falling_with([0.0]);
        let seg = integrate_segment(&mut s, &m, t0, [10.0, 0.0], t0 + 3.0, &[]).unwrap();
        let err = seg.event.unwrap().t - exact;
        eprintln!("{name}: falling body from t0 = 100, event error {err:.2e}");
        assert!(err.abs() <= 1e-12, "{name}: {err:e}");
    }
}

#[test]
fn event_on_a_curved_solution() {
    // y' = -y, event y = 0.5 at ln 2.
    let mk = || FnSys {
        f: |_: f64, y: &[f64; 1], dy: &mut [f64; 1]| {
            dy[0] = -y[0];
            Ok(())
        },
        g: |_: f64, y: &[f64; 1], out: &mut [f64]| out[0] = y[0] - 0.5,
        n_ev: 1,
    };
    let exact = 2f64.ln();
    let seg = integrate_segment(&mut mk(), &dopri(1e-12, 1e-12), 0.0, [1.0], 2.0, &[]).unwrap();
    let e = seg.event.unwrap().t - exact;
    eprintln!("dopri5 1e-12: y'=-y event at ln 2, error {e:.2e}");
    assert!(e.abs() < 1e-11);
    // RK4: the located time is a sign change of the discrete map to 1e-12:
    // integrating (on the same grid) to t_e gives g <= 0, to t_e - 1e-12 gives g > 0.
    let m = Integrator::rk4(0.1);
    let seg = integrate_segment(&mut mk(), &m, 0.0, [1.0], 2.0, &[]).unwrap();
    let te = seg.event.unwrap().t;
    eprintln!("rk4 0.1: y'=-y event at {te:.15}, vs ln 2 {:.2e} (the method's own error)", te - exact);
    assert!((te - exact).abs() < 1e-6);
    let at = |t1: f64| integrate_segment(&mut mk(), &m, 0.0, [1.0], t1, &[]).unwrap();
    let a = at(te);
    assert_eq!(a.end.1, seg.end.1);
    assert!(a.end.1[0] - 0.5 <= 0.0);
    let b = at(te - 1e-12);
    assert!(b.event.is_none() && b.end.1[0] - 0.5 > 0.0);
}

#[test]
fn event_already_fired_at_t0() {
    for (_, m) in methods() {
        let mut s = falling_with([5.0, 20.0, 30.0]);
        let seg = integrate_segment(&mut s, &m, 1.0, [10.0, 0.0], 3.0, &[1.0, 1.5]).unwrap();
        assert_eq!(seg.event, Some(FiredEvent { index: 1, t: 1.0 }));
        assert_eq!(seg.end, (1.0, [10.0, 0.0]));
        assert_eq!(seg.n_rhs, 0);
        assert_eq!(seg.n_steps, 0);
        assert_eq!(seg.samples, vec![(1.0, [10.0, 0.0])]);
    }
}

#[test]
fn two_events_in_one_step_reports_the_earlier() {
    let h0 = 10.0;
    let t_of = |l: f64| (2.0 * (h0 - l) / G).sqrt();
    let ms = [Integrator::rk4(2.0), Integrator::Dopri5 { rtol: 1e-6, atol: 1e-6, h0: Some(2.0), h_max: None }];
    for m in ms {
        // Index 0 (y = 2) crosses after index 1 (y = 5); index 2 never.
        let mut s = falling_with([2.0, 5.0, -100.0]);
        let seg = integrate_segment(&mut s, &m, 0.0, [h0, 0.0], 2.0, &[]).unwrap();
        assert_eq!(seg.n_steps, 1, "both crossings in one step");
        let ev = seg.event.unwrap();
        assert_eq!(ev.index, 1);
        assert!((ev.t - t_of(5.0)).abs() <= 1e-12, "{:e}", ev.t - t_of(5.0));
        // Reverse order of the same two: still the y = 5 one.
        let mut s = falling_with([5.0, 2.0]);
        let ev = integrate_segment(&mut s, &m, 0.0, [h0, 0.0], 2.0, &[]).unwrap().event.unwrap();
        assert_eq!(ev.index, 0);
        assert!((ev.t - t_of(5.0)).abs() <= 1e-12);
        // A tie goes to the lowest index.
        let mut s = falling_with([2.0, 5.0, 5.0]);
        let ev = integrate_segment(&mut s, &m, 0.0, [h0, 0.0], 2.0, &[]).unwrap().event.unwrap();
        assert_eq!(ev.index, 1);
    }
}

#[test]
fn events_that_do_not_fire_let_the_segment_finish() {
    for (_, m) in methods() {
        let mut s = falling_with([-1000.0, -2000.0]);
        let seg = integrate_segment(&mut s, &m, 0.0, [10.0, 0.0], 3.0, &[3.0]).unwrap();
        assert!(seg.event.is_none());
        assert_eq!(seg.end.0, 3.0);
        assert!((seg.end.1[0] - (10.0 - 0.5 * G * 9.0)).abs() < 1e-10);
        assert_eq!(seg.samples.len(), 1);
    }
}

#[test]
fn brent_root_brackets() {
    let r = brent_root(|t| Ok(0.3 - t * t), 0.0, 0.3, 1.0, -0.7, 1e-12).unwrap();
    assert!(0.3 - r * r <= 0.0 && (r - 0.3f64.sqrt()).abs() <= 1e-12);
    // Exactly zero at the right end.
    assert_eq!(brent_root(|t| Ok(1.0 - t), 0.0, 1.0, 1.0, 0.0, 1e-12).unwrap(), 1.0);
    // A step function: the first t with f <= 0 to 1e-12.
    let r = brent_root(|t| Ok(if t < 0.123 { 1.0 } else { -1.0 }), 0.0, 1.0, 1.0, -1.0, 1e-12).unwrap();
    assert!(r >= 0.123 && r - 0.123 <= 1e-12);
    assert!(brent_root(Ok, 0.0, -1.0, 1.0, 1.0, 1e-12).is_err());
}

// ---------------------------------------------------------------- errors

#[test]
fn nan_rhs_is_an_error_not_a_panic() {
    for (name, m) in methods() {
        // y0' = -1 from 1; y1' = sqrt(y0) becomes NaN after t = 1.
        let mut s = ode(|_, y: &[f64; 2], dy: &mut [f64; 2]| {
            dy[0] = -1.0;
            dy[1] = y[0].sqrt();
            Ok(())
        });
        match integrate_segment(&mut s, &m, 0.0, [1.0, 0.0], 2.0, &[]) {
            Err(Error::Numerical(msg)) => {
                eprintln!("{name}: {msg}");
                assert!(msg.contains("t = "), "{msg}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn rhs_error_is_passed_through() {
    for (_, m) in methods() {
        let mut s = ode(|t, _: &[f64; 1], dy: &mut [f64; 1]| {
            if t > 0.5 {
                return Err(Error::invalid("contact", "lost"));
            }
            dy[0] = 1.0;
            Ok(())
        });
        let r = integrate_segment(&mut s, &m, 0.0, [0.0], 1.0, &[]);
        assert_eq!(r, Err(Error::invalid("contact", "lost")));
    }
}

#[test]
fn nan_event_function_is_an_error() {
    let mut s =
        FnSys { f: falling, g: |_: f64, y: &[f64; 2], out: &mut [f64]| out[0] = (y[0] - 5.0).sqrt() + 1.0, n_ev: 1 };
    let r = integrate_segment(&mut s, &Integrator::rk4(0.1), 0.0, [10.0, 0.0], 3.0, &[]);
    assert!(matches!(r, Err(Error::Numerical(ref m)) if m.contains("event")), "{r:?}");
}

#[test]
fn blow_up_gives_err() {
    // y' = y^2 from 1 blows up at t = 1.
    for (name, m) in methods() {
        let mut s = ode(|_, y: &[f64; 1], dy: &mut [f64; 1]| {
            dy[0] = y[0] * y[0];
            Ok(())
        });
        let r = integrate_segment(&mut s, &m, 0.0, [1.0], 2.0, &[]);
        match r {
            Err(Error::Numerical(msg)) => eprintln!("{name}: y'=y^2: {msg}"),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn step_size_underflow_is_an_error() {
    // A jump in the rhs that no step can resolve at this absolute tolerance
    // (the caller should have split the segment there).
    let mut s = ode(|t, _: &[f64; 1], dy: &mut [f64; 1]| {
        dy[0] = if t < 0.5 { 1e6 } else { -1e6 };
        Ok(())
    });
    let r = integrate_segment(&mut s, &dopri(0.0, 1e-12), 0.0, [0.0], 1.0, &[]);
    eprintln!("discontinuous rhs: {r:?}");
    assert!(matches!(r, Err(Error::Numerical(ref m)) if m.contains("underflow")), "{r:?}");
}

#[test]
fn invalid_arguments() {
    let mut s = ode(harmonic);
    let y0 = [1.0, 0.0];
    let inv = |r: Result<Segment<2>>| match r {
        Err(Error::Invalid { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let m = Integrator::rk4(0.1);
    assert_eq!(inv(integrate_segment(&mut s, &m, 1.0, y0, 0.5, &[])), "t1");
    assert_eq!(inv(integrate_segment(&mut s, &m, f64::NAN, y0, 0.5, &[])), "t0");
    assert_eq!(inv(integrate_segment(&mut s, &m, 0.0, [f64::NAN, 0.0], 0.5, &[])), "y0[0]");
    assert_eq!(inv(integrate_segment(&mut s, &m, 0.0, y0, 1.0, &[0.5, 0.2])), "sample_times[1]");
    assert_eq!(inv(integrate_segment(&mut s, &m, 0.0, y0, 1.0, &[1.5])), "sample_times[0]");
    assert_eq!(inv(integrate_segment(&mut s, &m, 0.0, y0, 1.0, &[-0.1])), "sample_times[0]");
    assert_eq!(inv(integrate_segment(&mut s, &Integrator::rk4(0.0), 0.0, y0, 1.0, &[])), "method.dt");
    assert_eq!(inv(integrate_segment(&mut s, &Integrator::rk4(1e-12), 0.0, y0, 1.0, &[])), "method.dt");
    assert_eq!(inv(integrate_segment(&mut s, &dopri(1e-6, 0.0), 0.0, y0, 1.0, &[])), "method.atol");
    assert_eq!(inv(integrate_segment(&mut s, &dopri(-1.0, 1e-6), 0.0, y0, 1.0, &[])), "method.rtol");
    let m = Integrator::Dopri5 { rtol: 1e-6, atol: 1e-6, h0: Some(-1.0), h_max: None };
    assert_eq!(inv(integrate_segment(&mut s, &m, 0.0, y0, 1.0, &[])), "method.h0");
    // A sample a hair past t1 is accepted and gets the state at t1.
    let seg = integrate_segment(&mut s, &dopri(1e-8, 1e-8), 0.0, y0, 1.0, &[1.0 + 1e-14]).unwrap();
    assert_eq!(seg.samples, vec![(1.0 + 1e-14, seg.end.1)]);
}

// ---------------------------------------------------------------- misc

#[test]
fn zero_length_segment() {
    for (_, m) in methods() {
        let mut s = ode(harmonic);
        let seg = integrate_segment(&mut s, &m, 2.0, [1.0, 0.0], 2.0, &[2.0, 2.0]).unwrap();
        assert_eq!(seg.end, (2.0, [1.0, 0.0]));
        assert_eq!(seg.samples.len(), 2);
        assert_eq!(seg.n_rhs, 0);
    }
}

#[test]
fn deterministic() {
    for (_, m) in methods() {
        let run = || {
            let mut s = falling_with([0.0]);
            integrate_segment(&mut s, &m, 0.0, [10.0, 1.0], 3.0, &[0.05, 0.5, 1.3]).unwrap()
        };
        let (a, b) = (run(), run());
        assert_eq!(a.end.0.to_bits(), b.end.0.to_bits());
        assert_eq!(a, b);
    }
}

#[test]
fn chained_segments_with_piecewise_constant_acceleration() {
    // x'' = a with a = 1 on [0, 1], a = -2 on [1, 3]; polynomial, so both
    // methods are exact up to rounding. Time enters through the segment.
    for (name, m) in methods() {
        let seg = |a: f64, t0: f64, y0: [f64; 2], t1: f64| {
            let mut s = ode(move |_, y: &[f64; 2], dy: &mut [f64; 2]| {
                dy[0] = y[1];
                dy[1] = a;
                Ok(())
            });
            integrate_segment(&mut s, &m, t0, y0, t1, &[]).unwrap()
        };
        let s1 = seg(1.0, 0.0, [0.0, 0.0], 1.0);
        let s2 = seg(-2.0, s1.end.0, s1.end.1, 3.0);
        // x(1) = 0.5, v(1) = 1; x(3) = 0.5 + 2 - 4 = -1.5, v(3) = 1 - 4 = -3.
        let e = max_abs_diff(&s2.end.1, &[-1.5, -3.0]);
        assert!(e < 1e-12, "{name}: {e:e}");
    }
}

/// `y' = 1` with the event `(y - 0.5)^2 - 1e-6`, which dips below zero for
/// 2 ms around t = 0.55 and comes back: between two step ends of a run
/// whose steps are 0.1 s, unless the system searches inside the steps.
struct Dip {
    search: bool,
}

impl OdeSystem<1> for Dip {
    fn rhs(&mut self, _t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) -> Result<()> {
        dy[0] = 1.0;
        Ok(())
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: &[f64; 1], out: &mut [f64]) {
        out[0] = (y[0] - 0.55).powi(2) - 1e-6;
    }
    fn checks_interior(&self) -> bool {
        self.search
    }
    fn interior_event(
        &mut self,
        ta: f64,
        _ya: &[f64; 1],
        tb: f64,
        _yb: &[f64; 1],
        state: &dyn Fn(f64) -> [f64; 1],
    ) -> Option<f64> {
        // A scan of the interpolant (the real systems bound the gap instead).
        (1..1000).map(|i| ta + (tb - ta) * i as f64 / 1000.0).find(|&s| (state(s)[0] - 0.55).powi(2) < 1e-6)
    }
}

#[test]
fn an_event_inside_a_step_is_located_when_the_system_finds_it() {
    let m = Integrator::Dopri5 { rtol: 1e-9, atol: 1e-9, h0: Some(0.1), h_max: Some(0.1) };
    let seg = integrate_segment(&mut Dip { search: false }, &m, 0.0, [0.0], 1.0, &[]).unwrap();
    assert!(seg.event.is_none(), "the step ends alone miss it");
    let seg = integrate_segment(&mut Dip { search: true }, &m, 0.0, [0.0], 1.0, &[1.0]).unwrap();
    let ev = seg.event.expect("found inside the step");
    assert!((ev.t - 0.549).abs() <= EVENT_TIME_TOL + 1e-15, "{}", ev.t);
    assert_eq!(seg.end.0, ev.t);
    assert!(seg.samples.is_empty());
}
