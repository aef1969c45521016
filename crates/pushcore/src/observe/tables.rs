//! The paper's GHO experiments (Section 6.1, Tables 1 and 2) as a protocol.
//!
//! One test, from a seed:
//! - a random convex polygon: the hull of 4-9 points at radii 2-5 cm (or,
//!   paper-size, [`TableConfig::radii`]), redrawn until it has >= 3 edges,
//!   all of >= 1 cm, and one of its edges at random;
//! - the unit disk (r = 1 cm) at 5 cm/s along +y, accelerating along +y at
//!   `a_F` (0 or 2.5 cm/s^2), support friction 0.3;
//! - the state: `u` uniform in [80, 100] degrees, `s` uniform on the middle
//!   80% of the edge, `omega` in [-1, 1] rad/s, `v_T` in [-0.4, 0.4] cm/s
//!   (frictionless); rolling: contact friction 10 and `v_T = v_FT + omega h`
//!   (no slip);
//! - the estimate drawn over the same ranges (independently);
//! - the true push simulated at 100 Hz (the paper's rate) for up to 2.2 s; a
//!   push that ends (vertex, contact break, second contact) before 1 s, or
//!   that slides in the rolling group, is redrawn from the same seed stream,
//!   and the redraws are counted; a push that ends later is observed until
//!   it ends, and counts as a failure if the observer has not succeeded by
//!   then;
//! - the observer (zeta 10, the paper's duty cycle) fed the true contact.
//!
//! Success: from some time on, for 0.2 s, every estimate is negligibly far
//! from the truth (|du| <= 1e-3 rad, |ds| <= 0.5 mm, |domega| <= 0.01 rad/s,
//! |dv_T| <= 0.2 mm/s); its convergence time is the start of that window.
//! Failure: no success by 2 s, or an estimate leaving its range (s off the
//! edge, |omega| > 2 rad/s, |v_T| > 2 cm/s) three times.
//!
//! Unknown edge (Table 2): [`batch::observe`] with one hypothesis per edge
//! and a convergence period of 0.9 s (the order of Table 1's times); success
//! as above for the chosen edge's estimate; failures split into wrong point
//! (right edge), wrong edge, and divergence (every hypothesis out of range).

use super::batch::{self, Fate, ObserveSpec};
use super::gho::GhoConfig;
use super::measurement::OutputMap;
use super::model::{DiskPolygon, ObserverModel};
use super::problem::{CONVERGENCE_PERIOD, NOISE_TRACK_FACTOR, TRACK_TOL};
use crate::experiments::{convex_hull, rng::StreamRng};
use crate::geometry::finger::wrap_angle;
use crate::geometry::{Curve, Finger, Object};
use crate::mechanics::FingerMotion;
use crate::readings::Readings;
use crate::scenario::{MotionPiece, Scenario};
use crate::simulate::{simulate_at, Feature, Mode, Trajectory};
use crate::{Result, Vec2};
use rayon::prelude::*;
use std::sync::Arc;

/// A standard normal draw for the readings' noise (Box-Muller, `u1` in
/// `[MIN_POSITIVE, 1)`): this protocol's own, kept so that a seed gives the
/// published figures.
fn gauss(rng: &mut StreamRng) -> f64 {
    let u1 = rng.range(f64::MIN_POSITIVE, 1.0);
    let u2 = rng.uniform();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableConfig {
    pub model: ObserverModel,
    /// Finger acceleration along its velocity (m/s^2).
    pub a_f: f64,
    pub unknown_edge: bool,
    pub zeta: f64,
    pub duty: Option<(f64, f64)>,
    pub guard: bool,
    /// Observers per edge ([`ObserveSpec::restarts`]; `None`, the default
    /// bank); 1 is the paper's.
    pub restarts: Option<usize>,
    /// Reading rate (Hz): the paper's 100; a strain-gauge finger's 2000.
    pub rate: f64,
    /// The sensor's angular error: Gaussian noise (std, rad) and a constant
    /// bias (rad) added to the true contact angle. With either above zero,
    /// success asks for the pose only: `s` within 1 mm and the orientation
    /// (`u`) within 1 degree, for 0.2 s.
    pub noise: f64,
    pub bias: f64,
    /// `Some((lo, hi))`: the paper-size polygons, the hull of 4-7 points at
    /// 0.7-1 times a radius drawn from `[lo, hi]` (m); `None`: 4-9 points at
    /// radii 2-5 cm.
    pub radii: Option<(f64, f64)>,
    /// Every push kept (none redrawn; the push followed through corners,
    /// breaks and regained contact to 2.2 s), and success judged on the
    /// world pose: within 1 mm and 1 degree from some time on to the end
    /// of the readings, for at least 0.2 s.
    pub all_pushes: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GhoOutcome {
    Success,
    /// No success by the horizon, or a variable out of range repeatedly.
    Failure,
    /// Unknown edge: the right edge, a wrong contact point.
    WrongPoint,
    WrongEdge,
    /// Unknown edge: every hypothesis left its range.
    Divergence,
}

impl GhoOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            GhoOutcome::Success => "success",
            GhoOutcome::Failure => "failure",
            GhoOutcome::WrongPoint => "wrong_point",
            GhoOutcome::WrongEdge => "wrong_edge",
            GhoOutcome::Divergence => "divergence",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct GhoTestResult {
    pub seed: u64,
    pub outcome: GhoOutcome,
    /// Convergence time (s) of a success.
    pub time: Option<f64>,
    pub n_vertices: usize,
    pub edge: usize,
    pub chosen_edge: Option<usize>,
    /// Redrawn pushes before this one (ended early or slid).
    pub redraws: usize,
    /// Length (m) of the contact edge.
    pub edge_length: f64,
    /// When the true contact first reached a corner (all pushes only).
    pub corner_time: Option<f64>,
}

const HORIZON: f64 = 2.0;
const WINDOW: f64 = 0.2;
/// Pushes that end sooner are redrawn (s).
const MIN_PUSH: f64 = 1.0;

/// A drawn push: the scenario, the observer's starting estimate `(s,
/// omega, v_T)`, the polygon's size and the contact edge's length.
pub struct Drawn {
    pub sc: Scenario,
    pub est: (f64, f64, f64),
    pub n_vertices: usize,
    pub edge_length: f64,
}

fn random_polygon(rng: &mut StreamRng, radii: Option<(f64, f64)>) -> Vec<Vec2> {
    loop {
        let (n, r_lo, r_hi) = match radii {
            None => (4 + rng.int(0, 5), 0.02, 0.05),
            Some((lo, hi)) => {
                let n = 4 + rng.int(0, 3);
                let r = rng.range(lo, hi);
                (n, 0.7 * r, r)
            }
        };
        let pts: Vec<Vec2> = (0..n)
            .map(|_| {
                let (a, r) = (rng.range(0.0, std::f64::consts::TAU), rng.range(r_lo, r_hi));
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let hull = convex_hull(&pts, 1e-12);
        let ok = hull.len() >= 3 && (0..hull.len()).all(|i| (hull[(i + 1) % hull.len()] - hull[i]).norm() >= 0.01);
        if ok {
            return hull;
        }
    }
}

fn draw(cfg: &TableConfig, rng: &mut StreamRng, contact_friction: Option<f64>) -> Result<Drawn> {
    let mut d = draw_paper(cfg, rng, contact_friction)?;
    if cfg.all_pushes {
        d.sc.stop_on.clear();
    }
    Ok(d)
}

fn draw_paper(cfg: &TableConfig, rng: &mut StreamRng, contact_friction: Option<f64>) -> Result<Drawn> {
    let verts = random_polygon(rng, cfg.radii);
    let n = verts.len();
    let edge = rng.int(0, n - 1);
    let object = Object::polygon(&verts, 0.1)?;
    let finger = Finger::disk(0.01)?;
    let (lo, hi) = object.feature(edge)?.range().unwrap_or((-0.01, 0.01));
    let m = 0.1 * (hi - lo);
    let u = rng.range(80f64.to_radians(), 100f64.to_radians());
    let s = rng.range(lo + m, hi - m);
    let w = rng.range(-1.0, 1.0);
    let vf = Vec2::new(0.0, 0.05);
    let sys = DiskPolygon::new(&finger, Arc::new(object.clone()), edge, 0.3, 9.81)?;
    let vft = -u.sin() * vf.x + u.cos() * vf.y;
    let (mu_c, vt) = match cfg.model {
        ObserverModel::Frictionless => (0.0, rng.range(-0.004, 0.004)),
        ObserverModel::Rolling => (10.0, vft + w * sys.h),
    };
    let mu_c = contact_friction.unwrap_or(mu_c);
    let est_s = rng.range(lo + m, hi - m);
    let est_w = rng.range(-1.0, 1.0);
    let est_vt = rng.range(-0.004, 0.004);
    let sc = Scenario {
        finger,
        object,
        support_friction: 0.3,
        contact_friction: mu_c,
        gravity: 9.81,
        contact: crate::scenario::ContactSpec::edge(edge, s, u),
        object_velocity: Some((w, vt)),
        finger_velocity: vf,
        finger_motion: vec![MotionPiece { duration: HORIZON + WINDOW, acceleration: Vec2::new(0.0, cfg.a_f) }],
        duration: HORIZON + WINDOW,
        sample_rate: cfg.rate,
        method: crate::scenario::default_method(),
        dynamics: crate::scenario::DynamicsPath::Auto,
        // The protocol's definition: a push that reaches a corner, lets go
        // or touches elsewhere ends there.
        stop_on: crate::scenario::LEGACY_STOP_ON.to_vec(),
    };
    Ok(Drawn { sc, est: (est_s, est_w, est_vt), n_vertices: n, edge_length: hi - lo })
}

/// The push of test `seed`: drawn until it lasts 1 s (and, in
/// the rolling group, never slides), with its true trajectory at the
/// protocol's rate and the redraws it took. `contact_friction`: the
/// contact's `mu_c` instead of the protocol's (0 frictionless, 10 rolling),
/// with at most `max_redraws` redraws.
pub fn push(
    cfg: &TableConfig,
    seed: u64,
    contact_friction: Option<f64>,
    max_redraws: usize,
) -> Result<(Drawn, Trajectory, usize)> {
    let mut rng = StreamRng::new(seed.wrapping_mul(0x2545F4914F6CDD1D) ^ 0x5851F42D4C957F2D);
    let mut redraws = 0;
    loop {
        let d = draw(cfg, &mut rng, contact_friction)?;
        let tr = simulate_at(&d.sc, &d.sc.sample_times())?;
        let slid = tr.mode.contains(&Mode::Sliding);
        let lasted = tr.t.last().copied().unwrap_or(0.0);
        if cfg.all_pushes {
            // Every push is kept, but for one that slides on its first edge
            // in a rolling row (the rolling model (43) does not slide).
            let first = tr.feature.iter().position(|&f| f != Feature::Edge(d.sc.contact.edge)).unwrap_or(tr.len());
            if tr.len() >= 2 && !tr.mode[..first].contains(&Mode::Sliding) {
                return Ok((d, tr, redraws));
            }
            redraws += 1;
            if redraws > max_redraws {
                return Err(crate::Error::Numerical(format!("test {seed}: no feasible push in {max_redraws} redraws")));
            }
            continue;
        }
        if tr.status >= 0 && lasted >= MIN_PUSH && !slid {
            return Ok((d, tr, redraws));
        }
        redraws += 1;
        if redraws > max_redraws {
            return Err(crate::Error::Numerical(format!("test {seed}: no feasible push in {max_redraws} redraws")));
        }
    }
}

/// Runs one test.
pub fn run_test(cfg: &TableConfig, seed: u64) -> Result<GhoTestResult> {
    let (d, tr, redraws) = push(cfg, seed, None, usize::MAX)?;
    // The readings: the true contact plus the sensor's error, from a stream
    // of its own (the same pushes at every noise level).
    let mut nrng = StreamRng::new(seed ^ 0xA0761D6478BD642F);
    let u_meas: Vec<f64> = tr.u.iter().map(|&u| u + cfg.bias + cfg.noise * gauss(&mut nrng)).collect();
    let noisy = cfg.noise > 0.0 || cfg.bias != 0.0;
    let kept: Vec<usize> = (0..tr.len()).filter(|&i| u_meas[i].is_finite()).collect();
    let track_tol = TRACK_TOL.max(NOISE_TRACK_FACTOR * cfg.noise + cfg.bias.abs());
    // Without contact the sensor reads nothing (`valid: false`): those
    // readings are dropped.
    let readings =
        Readings::new(kept.iter().map(|&i| tr.t[i]).collect(), kept.iter().map(|&i| u_meas[i]).collect(), 2)?;
    observe_and_judge(cfg, seed, &d, &tr, redraws, readings, track_tol, noisy, Default::default())
}

/// Observes the push `d` (true trajectory `tr` at the readings' times)
/// from `readings` read through `output`, and judges it: with `noisy`,
/// the pose criterion (`s` within 1 mm, `u` within 1 degree).
#[allow(clippy::too_many_arguments)]
pub fn observe_and_judge(
    cfg: &TableConfig,
    seed: u64,
    d: &Drawn,
    tr: &Trajectory,
    redraws: usize,
    readings: Readings,
    track_tol: f64,
    noisy: bool,
    output: OutputMap,
) -> Result<GhoTestResult> {
    let sc = &d.sc;
    // The true trajectory's sample at each kept reading (readings are taken
    // at the trajectory's times; invalid ones were dropped).
    let kept: Vec<usize> =
        readings.t().iter().map(|&t| tr.t.partition_point(|&x| x < t).min(tr.len().saturating_sub(1))).collect();
    let object = Arc::new(sc.object.clone());
    let edge = sc.contact.edge;
    let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
    let gcfg = GhoConfig { model: cfg.model, zeta: cfg.zeta, duty: cfg.duty, guard: cfg.guard, ..GhoConfig::default() };
    let truth_vt: Vec<f64> = (0..tr.t.len()).map(|i| -tr.u[i].sin() * tr.vx[i] + tr.u[i].cos() * tr.vy[i]).collect();
    let base = GhoTestResult {
        seed,
        outcome: GhoOutcome::Failure,
        time: None,
        n_vertices: d.n_vertices,
        edge,
        chosen_edge: None,
        redraws,
        edge_length: d.edge_length,
        corner_time: tr.feature.iter().position(|f| matches!(f, Feature::Vertex(_))).map(|i| tr.t[i]),
    };

    let spec = ObserveSpec {
        finger: sc.finger.clone(),
        object: object.clone(),
        support_friction: sc.support_friction,
        contact_friction: sc.contact_friction,
        gravity: sc.gravity,
        motion,
        readings,
        edge: (!cfg.unknown_edge).then_some(edge),
        estimate: Some(d.est),
        cfg: gcfg,
        convergence_period: CONVERGENCE_PERIOD,
        track_tol,
        window: WINDOW,
        parallel: false,
        restarts: cfg.restarts,
        output,
        seed_prior: 0.0,
    };
    let out = batch::observe(&spec)?;
    let chosen = if cfg.unknown_edge {
        if out.hypotheses.iter().all(|h| h.fate == Fate::OutOfRange) {
            return Ok(GhoTestResult { outcome: GhoOutcome::Divergence, chosen_edge: Some(out.edge), ..base });
        }
        if out.edge != edge {
            return Ok(GhoTestResult { outcome: GhoOutcome::WrongEdge, chosen_edge: Some(out.edge), ..base });
        }
        Some(out.edge)
    } else {
        None
    };
    if cfg.all_pushes {
        // The world pose within 1 mm and 1 degree over a final stretch of
        // at least 0.2 s that lasts to the last reading.
        let n = kept.len();
        let close = |k: usize| {
            let (st, i) = (&out.states[k], kept[k]);
            let dp = ((st.x - tr.x[i]).powi(2) + (st.y - tr.y[i]).powi(2)).sqrt();
            dp <= 1e-3 && wrap_angle(st.theta - tr.theta[i]).abs() <= 1f64.to_radians()
        };
        let first = (0..n).rev().take_while(|&i| close(i)).last();
        if let Some(k0) = first {
            let (t0, t1) = (tr.t[kept[k0]], tr.t[kept[n - 1]]);
            if t1 - t0 >= WINDOW - 1e-9 {
                return Ok(GhoTestResult { outcome: GhoOutcome::Success, time: Some(t0), chosen_edge: chosen, ..base });
            }
        }
        let outcome = if cfg.unknown_edge { GhoOutcome::WrongPoint } else { GhoOutcome::Failure };
        return Ok(GhoTestResult { outcome, chosen_edge: chosen, ..base });
    }
    let estimates = out.estimates;
    // Success window and range exits.
    let (lo, hi) = object.feature(edge)?.range().unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let mut run_start: Option<f64> = None;
    let mut exits = 0;
    let mut outside = false;
    for (i, e) in estimates.iter().enumerate() {
        let t = tr.t[i];
        let out = !(e.s >= lo && e.s <= hi) || e.omega.abs() > 2.0 || e.v_t.abs() > 0.02;
        if out && !outside {
            exits += 1;
        }
        outside = out;
        if exits >= 3 {
            break;
        }
        let close = if noisy {
            (e.s - tr.s[i]).abs() <= 1e-3 && (e.u - tr.u[i]).abs() <= 1f64.to_radians()
        } else {
            (e.u - tr.u[i]).abs() <= 1e-3
                && (e.s - tr.s[i]).abs() <= 5e-4
                && (e.omega - tr.omega[i]).abs() <= 0.01
                && (e.v_t - truth_vt[i]).abs() <= 2e-4
        };
        if close {
            let t0 = *run_start.get_or_insert(t);
            if t - t0 >= WINDOW - 1e-9 && t0 <= HORIZON {
                return Ok(GhoTestResult { outcome: GhoOutcome::Success, time: Some(t0), chosen_edge: chosen, ..base });
            }
        } else {
            run_start = None;
        }
        if t > HORIZON + WINDOW {
            break;
        }
    }
    let outcome = if cfg.unknown_edge { GhoOutcome::WrongPoint } else { GhoOutcome::Failure };
    Ok(GhoTestResult { outcome, chosen_edge: chosen, ..base })
}

impl TableConfig {
    /// The reading rate, noise and bias are finite; rate and noise positive.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [("rate", self.rate), ("noise", self.noise), ("bias", self.bias)] {
            if !v.is_finite() || (name != "bias" && v < 0.0) || (name == "rate" && v <= 0.0) {
                let more = if name == "bias" { "" } else { " and positive" };
                return Err(crate::Error::invalid(name, format!("must be finite{more}, got {v}")));
            }
        }
        if let Some((lo, hi)) = self.radii {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
                return Err(crate::Error::invalid("radii", format!("needs 0 < LO < HI (m), got {lo} {hi}")));
            }
        }
        Ok(())
    }
}

/// Runs tests `seeds` (in parallel when asked); results in seed order.
pub fn run_tests(cfg: &TableConfig, seeds: &[u64], parallel: bool) -> Result<Vec<GhoTestResult>> {
    cfg.check()?;
    let r: Vec<Result<GhoTestResult>> = if parallel {
        seeds.par_iter().map(|&s| run_test(cfg, s)).collect()
    } else {
        seeds.iter().map(|&s| run_test(cfg, s)).collect()
    };
    r.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tests_are_the_same_serial_or_parallel_and_noise_keeps_the_pushes() {
        let cfg = TableConfig {
            model: ObserverModel::Rolling,
            a_f: 0.025,
            unknown_edge: false,
            zeta: 10.0,
            duty: Some((0.1, 0.04)),
            guard: true,
            restarts: Some(1),
            rate: 100.0,
            noise: 0.0,
            bias: 0.0,
            radii: None,
            all_pushes: false,
        };
        let seeds = [0, 1, 2];
        let a = run_tests(&cfg, &seeds, true).unwrap();
        let b = run_tests(&cfg, &seeds, false).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(
                (x.outcome, x.time.map(f64::to_bits), x.edge, x.redraws),
                (y.outcome, y.time.map(f64::to_bits), y.edge, y.redraws)
            );
        }
        // Followed through corners: the same, serial or parallel.
        let all = TableConfig { all_pushes: true, restarts: None, ..cfg };
        let a = run_tests(&all, &seeds, true).unwrap();
        let b = run_tests(&all, &seeds, false).unwrap();
        assert_eq!(a, b);
        let a = run_tests(&cfg, &seeds, true).unwrap();
        let noisy = run_tests(&TableConfig { noise: 0.5f64.to_radians(), zeta: 3.0, ..cfg }, &seeds, true).unwrap();
        for (x, y) in a.iter().zip(&noisy) {
            assert_eq!((x.edge, x.n_vertices, x.redraws), (y.edge, y.n_vertices, y.redraws));
        }
    }

    #[test]
    fn a_noisy_push_through_a_corner_is_held_to_the_end() {
        // Test 1 of Table 1's frictionless a_F 0 row, all pushes, 0.5 degree
        // of noise: the contact reaches corner 4 at 0.45 s, lands back on
        // edge 3 and reaches corner 3 at 1.2 s, where the readings end. The
        // bank alone wandered 4-6 mm off after the corner and came back
        // within 1 mm less than 0.2 s before the end (a failure); held, the
        // prediction stays with the object.
        let cfg = TableConfig {
            model: ObserverModel::Frictionless,
            a_f: 0.0,
            unknown_edge: false,
            zeta: super::super::problem::NOISY_ZETA,
            duty: Some((0.1, 0.04)),
            guard: true,
            restarts: None,
            rate: 100.0,
            noise: 0.5f64.to_radians(),
            bias: 0.0,
            radii: None,
            all_pushes: true,
        };
        let r = run_test(&cfg, 1).unwrap();
        assert!(r.corner_time.is_some_and(|t| (t - 0.45).abs() < 0.011), "{:?}", r.corner_time);
        assert_eq!(r.outcome, GhoOutcome::Success, "{r:?}");
        // The same push exact: a success too (nothing of the hold is used).
        let exact = run_test(&TableConfig { noise: 0.0, zeta: 10.0, ..cfg }, 1).unwrap();
        assert_eq!(exact.outcome, GhoOutcome::Success, "{exact:?}");
    }
}
