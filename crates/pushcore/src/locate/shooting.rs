//! Shooting (Section 4.2): the finger contact `u(t; s0)` as a function of the
//! initial object contact `s0`, from one simulation per evaluation, and
//! Newton's method on `u(t1; s0) - u1`.
//!
//! # Derivatives
//!
//! `du(t1; s0)/ds0` is a forward difference with step `h = 1e-6 L`, where `L`
//! is the length of the edge (or 1 rad on an ellipse), taken towards the
//! inside of the edge. The simulated `u` is a smooth function of `s0` up to
//! the integrator's error (about 1e-10 in `u` at the default tolerances, the
//! step sequence changing with `s0`), so the difference quotient carries a
//! relative error of about `1e-10 / (h |du/ds0|)`: below 1e-3 for any
//! sensitivity above 1e-1 rad per unit of `s0`, which leaves Newton's
//! quadratic convergence intact down to the tolerance.
//!
//! # Infeasible starts
//!
//! A start whose push breaks contact, reaches a vertex or touches the finger
//! with another feature before the reading is *infeasible*: it is a fact
//! about that start, not an error. Newton's steps stay inside the edge
//! (a step that would leave it goes half-way to its end) and a step that
//! lands on an infeasible start, or does not reduce the misfit, is halved
//! (up to [`MAX_HALVINGS`] times) back towards the last feasible iterate.
//!
//! # Through hand-overs
//!
//! When the problem follows every push ([`Problem::through`]), a start is
//! infeasible only when its push is out of contact at a contact reading,
//! touches the finger at a reading without contact (a gap) with more than
//! `gap_force`, or fails. `u(t1; s0)` is then smooth only while the
//! sequence of events before `t1` (hand-overs, breaks, impacts, mode
//! changes: the *signature*, [`Shooter::signature`]) stays the same. Newton
//! and the bracketed iteration are *pinned* to their start's signature
//! ([`Shooter::pin`]): a point with another one counts as infeasible, so
//! every iteration works on one smooth piece.

use super::problem::Problem;
use crate::geometry::{Curve, ObjectShape};
use crate::integrate::Integrator;
use crate::scenario::Scenario;
use crate::simulate::{simulate_at, Trajectory};
use std::f64::consts::PI;

/// Halvings of a Newton step before the iteration gives up.
pub const MAX_HALVINGS: usize = 12;
/// Forward-difference step, relative to the feature's parameter length.
pub const FD_STEP: f64 = 1e-6;

/// The parameter domain of one boundary feature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Domain {
    /// A polygon edge, `s` strictly inside `(lo, hi)` (m).
    Interval { lo: f64, hi: f64 },
    /// The ellipse, `s` an angle, periodic with period `2 pi`.
    Periodic,
}

impl Domain {
    pub fn of(problem: &Problem, feature: usize) -> Domain {
        if problem.corners {
            // A corner's orientations; a flush start (feature n + i) is a
            // single point, s = 0.
            return match super::problem::corner_range(&problem.scenario, feature) {
                Some((lo, hi)) if feature < problem.scenario.object.n_features() => Domain::Interval { lo, hi },
                _ => Domain::Interval { lo: -1.0, hi: 1.0 },
            };
        }
        match problem.scenario.object.feature(feature).ok().and_then(|f| f.range()) {
            Some((lo, hi)) => Domain::Interval { lo, hi },
            None => Domain::Periodic,
        }
    }

    /// Length of the parameter range (the edge length, or 1 rad on an
    /// ellipse: the unit in which steps are measured).
    pub fn scale(&self) -> f64 {
        match *self {
            Domain::Interval { lo, hi } => hi - lo,
            Domain::Periodic => 1.0,
        }
    }

    /// `s` brought back into the domain's canonical range ((-pi, pi] on an ellipse).
    pub fn normalize(&self, s: f64) -> f64 {
        match self {
            Domain::Interval { .. } => s,
            Domain::Periodic => crate::geometry::finger::wrap_angle(s),
        }
    }

    /// Signed distance `b - a` in the parameter (the short way round on an ellipse).
    pub fn diff(&self, a: f64, b: f64) -> f64 {
        match self {
            Domain::Interval { .. } => b - a,
            Domain::Periodic => crate::geometry::finger::wrap_angle(b - a),
        }
    }

    /// `n` evenly spread starting guesses: cell midpoints.
    pub fn guesses(&self, n: usize) -> Vec<f64> {
        let n = n.max(1);
        match *self {
            Domain::Interval { lo, hi } => (0..n).map(|k| lo + (hi - lo) * (k as f64 + 0.5) / n as f64).collect(),
            Domain::Periodic => (0..n).map(|k| -PI + 2.0 * PI * (k as f64 + 0.5) / n as f64).collect(),
        }
    }

    /// Limits a step from `s`: at most half the range (an ellipse: pi/2),
    /// and inside the edge (half-way to its end at most).
    pub fn limit_step(&self, s: f64, step: f64) -> f64 {
        match *self {
            Domain::Interval { lo, hi } => {
                let step = step.clamp(-0.5 * (hi - lo), 0.5 * (hi - lo));
                if s + step >= hi {
                    0.5 * (hi - s)
                } else if s + step <= lo {
                    0.5 * (lo - s)
                } else {
                    step
                }
            }
            Domain::Periodic => step.clamp(-0.5 * PI, 0.5 * PI),
        }
    }

    /// A finite-difference step at `s`, towards the inside of the edge.
    pub fn fd_step(&self, s: f64) -> f64 {
        let h = FD_STEP * self.scale();
        match *self {
            Domain::Interval { lo, hi } if s + h >= hi - h || s - lo > hi - s => -h,
            _ => h,
        }
    }

    /// Whether `s` lies strictly inside the feature.
    pub fn contains(&self, s: f64) -> bool {
        match *self {
            Domain::Interval { lo, hi } => s > lo && s < hi,
            Domain::Periodic => s.is_finite(),
        }
    }
}

/// The problem's measurement ([`Problem::measurement`]) predicted at each
/// sample of a simulated push: the contact `u`, or the direction of the
/// contact force as two bending bridges report it
/// ([`crate::readings::Measurement::predict`]).
pub fn predicted(problem: &Problem, tr: &Trajectory) -> Vec<f64> {
    let m = problem.measurement;
    if m == crate::readings::Measurement::Contact {
        return tr.u.clone();
    }
    let finger = &problem.scenario.finger;
    (0..tr.u.len()).map(|k| m.predict(finger, tr.u[k], tr.normal_force[k], tr.tangential_force[k])).collect()
}

/// What one simulation from a start `(feature, s0)` gave.
#[derive(Clone, Debug, PartialEq)]
pub enum Shot {
    /// The push reached every reading asked for: the predicted reading
    /// ([`predicted`]) at each.
    Feasible(Vec<f64>),
    /// It did not: why (`contact_break`, `vertex`, `second_contact`,
    /// `failed`, `invalid`), at which time when an event stopped it, and the
    /// predicted `u` at the readings before the stop.
    Infeasible { reason: &'static str, t: Option<f64>, reached: Vec<f64> },
}

impl Shot {
    pub fn predicted(&self) -> Option<&[f64]> {
        match self {
            Shot::Feasible(u) => Some(u),
            Shot::Infeasible { .. } => None,
        }
    }

    /// `u` at the readings reached, all or some.
    pub fn reached(self) -> Vec<f64> {
        match self {
            Shot::Feasible(u) => u,
            Shot::Infeasible { reached, .. } => reached,
        }
    }
}

/// How far a simulation runs, and how accurately.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Horizon {
    /// To the reading shot at (the first, unless a fallback chose another),
    /// at the problem's accuracy.
    Target,
    /// To that reading at the coarse accuracy [`COARSE_TOL`] (the first
    /// phase of Newton's method).
    TargetCoarse,
    /// Through every reading, at the problem's accuracy.
    All,
    /// Through every reading at the coarse accuracy (screening roots).
    AllCoarse,
}

/// Tolerances (`rtol = atol`) of the coarse phase: errors of about 1e-7 in
/// `u` at 0.4 s and 1e-6 at 0.8 s on the benchmark push, at a quarter of the
/// right-hand-side evaluations of the default 1e-9. Only used when the
/// problem integrates with DOPRI5; a fixed-step RK4 problem has no coarse phase.
pub const COARSE_TOL: f64 = 1e-5;

/// Simulates pushes of one problem from chosen starts, counting simulations.
/// Shooting aims at one reading, the *target* (the first by default).
pub struct Shooter<'a> {
    pub problem: &'a Problem,
    /// Index of the reading shot at, and the value aimed at there
    /// ([`Problem::target_u`], computed once).
    pub target: usize,
    target_u: f64,
    first: Scenario,
    first_coarse: Scenario,
    all: Scenario,
    all_coarse: Scenario,
    times: Vec<f64>,
    /// Simulations run so far, how many of them coarse, and the
    /// right-hand-side evaluations they took.
    pub sims: usize,
    pub coarse_sims: usize,
    pub rhs: usize,
    /// The signature of the last simulation: a hash of the events before the
    /// target reading (kind, feature after, mode), 0 without any and always 0
    /// unless the problem follows hand-overs.
    pub signature: u64,
    /// When set, a target shot ([`Shooter::misfit1`]) with another
    /// signature is infeasible (`"another event sequence"`).
    pub pin: Option<u64>,
}

/// The signature of the events of `tr` up to time `t_end`: FNV-1a over each
/// event's kind, the feature after it and the new mode.
fn signature(tr: &Trajectory, t_end: f64) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        h ^= x;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    };
    for e in tr.events.iter().filter(|e| e.t <= t_end && e.kind != crate::simulate::EventKind::End) {
        let (f, i) = match e.to.feature {
            crate::simulate::Feature::Edge(i) => (1, i),
            crate::simulate::Feature::Vertex(i) => (2, i),
            crate::simulate::Feature::Flush(i) => (3, i),
            crate::simulate::Feature::None => (4, 0),
        };
        eat(e.kind as u64 + 1);
        eat(f);
        eat(i as u64);
        eat(e.mode.map_or(0, |m| m as u64 + 1));
    }
    h
}

/// The coarse version of an integration method, `None` when there is none.
pub fn coarse_method(m: &Integrator) -> Option<Integrator> {
    match *m {
        Integrator::Dopri5 { rtol, atol, h0, h_max } if rtol < COARSE_TOL || atol < COARSE_TOL => {
            Some(Integrator::Dopri5 { rtol: rtol.max(COARSE_TOL), atol: atol.max(COARSE_TOL), h0, h_max })
        }
        _ => None,
    }
}

impl<'a> Shooter<'a> {
    /// A shooter aiming at the first reading.
    pub fn new(problem: &'a Problem) -> Self {
        Shooter::at(problem, 0)
    }

    /// A shooter aiming at reading `target` (clamped to the last).
    pub fn at(problem: &'a Problem, target: usize) -> Self {
        let times = problem.times();
        let target = target.min(times.len().saturating_sub(1));
        let mut first = problem.scenario.clone();
        let mut all = problem.scenario.clone();
        // The problem guarantees at least one reading; fall back to the
        // whole push for a hand-built one without.
        first.duration = times.get(target).copied().unwrap_or(problem.scenario.duration);
        all.duration = times.last().copied().unwrap_or(problem.scenario.duration);
        if problem.through {
            // Through every reading and every gap.
            if let Some(&g) = problem.gaps.last() {
                all.duration = all.duration.max(g);
            }
        }
        let mut first_coarse = first.clone();
        let mut all_coarse = all.clone();
        if let Some(m) = coarse_method(&first.method) {
            first_coarse.method = m;
            all_coarse.method = m;
        }
        let target_u = if target < problem.readings.len() { problem.target_u(target) } else { f64::NAN };
        Shooter {
            problem,
            target,
            target_u,
            first,
            first_coarse,
            all,
            all_coarse,
            times,
            sims: 0,
            coarse_sims: 0,
            rhs: 0,
            signature: 0,
            pin: None,
        }
    }

    /// Whether the problem has a coarse phase.
    pub fn has_coarse(&self) -> bool {
        coarse_method(&self.problem.scenario.method).is_some()
    }

    /// Simulates from `(feature, s)` to the horizon.
    pub fn shoot(&mut self, feature: usize, s: f64, horizon: Horizon) -> Shot {
        self.sims += 1;
        let all_times = &self.times[..];
        let target_time = self.times.get(self.target..(self.target + 1).min(self.times.len())).unwrap_or(&[]);
        let (sc, times) = match horizon {
            Horizon::Target => (&mut self.first, target_time),
            Horizon::TargetCoarse => {
                self.coarse_sims += 1;
                (&mut self.first_coarse, target_time)
            }
            Horizon::All => (&mut self.all, all_times),
            Horizon::AllCoarse => {
                self.coarse_sims += 1;
                (&mut self.all_coarse, all_times)
            }
        };
        sc.contact.edge = feature;
        sc.contact.s = s;
        if self.problem.corners {
            let n = self.problem.scenario.object.n_features();
            sc.contact.s = 0.0;
            sc.contact.start = if feature < n {
                crate::scenario::StartFeature::Vertex { vertex: feature, theta: s }
            } else {
                sc.contact.edge = feature - n;
                crate::scenario::StartFeature::Flush
            };
        }
        if self.problem.through {
            let sc = sc.clone();
            let times = times.to_vec();
            return self.shoot_through(&sc, &times);
        }
        let tr = simulate_at(sc, times);
        if let Ok(tr) = &tr {
            self.rhs += tr.stats.n_rhs;
        }
        match tr {
            Err(_) => Shot::Infeasible { reason: "invalid", t: Some(0.0), reached: Vec::new() },
            Ok(tr) if tr.status < 0 => Shot::Infeasible { reason: "failed", t: None, reached: Vec::new() },
            Ok(tr) if tr.status == 0 && tr.u.len() == times.len() => Shot::Feasible(predicted(self.problem, &tr)),
            Ok(tr) => match tr.events.last() {
                Some(e) => {
                    Shot::Infeasible { reason: e.kind.as_str(), t: Some(e.t), reached: predicted(self.problem, &tr) }
                }
                None => Shot::Infeasible { reason: "failed", t: None, reached: Vec::new() },
            },
        }
    }

    /// [`Shooter::shoot`] for a problem that follows hand-overs: the push
    /// sampled at the contact readings `times` and at the gaps up to the
    /// horizon (`sc.duration`); feasible when it touches the finger at every
    /// contact reading and at no gap with more than `gap_force`. Sets the
    /// signature (of the events up to the last contact reading).
    fn shoot_through(&mut self, sc: &Scenario, times: &[f64]) -> Shot {
        let t_end = times.last().copied().unwrap_or(0.0);
        let gaps: Vec<f64> = self.problem.gaps.iter().copied().filter(|&t| t <= sc.duration).collect();
        // Merged sample times; `is_gap[k]` marks the gaps.
        let mut all: Vec<(f64, bool)> =
            times.iter().map(|&t| (t, false)).chain(gaps.iter().map(|&t| (t, true))).collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        let sample: Vec<f64> = all.iter().map(|x| x.0).collect();
        self.signature = 0;
        let tr = match simulate_at(sc, &sample) {
            Err(_) => return Shot::Infeasible { reason: "invalid", t: Some(0.0), reached: Vec::new() },
            Ok(tr) => tr,
        };
        self.rhs += tr.stats.n_rhs;
        if tr.status != 0 || tr.u.len() != sample.len() {
            return Shot::Infeasible { reason: "failed", t: None, reached: Vec::new() };
        }
        self.signature = signature(&tr, t_end);
        let pred = predicted(self.problem, &tr);
        let gap_force = self.problem.options.gap_force;
        let mut out = Vec::with_capacity(times.len());
        for (k, &(t, is_gap)) in all.iter().enumerate() {
            let touching = tr.feature[k] != crate::simulate::Feature::None;
            if is_gap {
                if touching && tr.normal_force[k].hypot(tr.tangential_force[k]) > gap_force {
                    return Shot::Infeasible { reason: "contact_at_a_gap", t: Some(t), reached: out };
                }
            } else if !touching || !pred[k].is_finite() {
                return Shot::Infeasible { reason: "no_contact_at_a_reading", t: Some(t), reached: out };
            } else {
                out.push(pred[k]);
            }
        }
        Shot::Feasible(out)
    }

    /// The shooting misfit `u(t_j; s) - u_j` at the target reading `j`
    /// (wrapped for an angle; `u_j` smoothed for a noisy dense stream,
    /// [`Problem::target_u`]), or why the start is infeasible before `t_j`.
    pub fn misfit1(&mut self, feature: usize, s: f64, coarse: bool) -> Result<f64, &'static str> {
        let h = if coarse { Horizon::TargetCoarse } else { Horizon::Target };
        match self.shoot(feature, s, h) {
            Shot::Feasible(_) if self.pin.is_some_and(|p| p != self.signature) => Err("another event sequence"),
            Shot::Feasible(u) => match u.first() {
                Some(p) if self.target < self.problem.readings.len() => Ok(self.problem.misfit(*p, self.target_u)),
                _ => Err("no readings"),
            },
            Shot::Infeasible { reason, .. } => Err(reason),
        }
    }

    /// Misfits at every reading, or why the start is infeasible.
    pub fn misfits(&mut self, feature: usize, s: f64) -> Result<Vec<f64>, &'static str> {
        self.misfits_at(feature, s, false)
    }

    /// [`Shooter::misfits`], at the coarse accuracy when `coarse`.
    pub fn misfits_at(&mut self, feature: usize, s: f64, coarse: bool) -> Result<Vec<f64>, &'static str> {
        match self.shoot(feature, s, if coarse { Horizon::AllCoarse } else { Horizon::All }) {
            Shot::Feasible(u) => {
                Ok(u.iter().zip(&self.problem.readings).map(|(p, r)| self.problem.misfit(*p, r.u)).collect())
            }
            Shot::Infeasible { reason, .. } => Err(reason),
        }
    }
}

/// How Newton's method from one start ended.
#[derive(Clone, Debug, PartialEq)]
pub enum ShotOutcome {
    /// Converged: `|u(t1; s) - u1| <= tolerance`; `slope` is the last
    /// derivative used.
    Root { s: f64, misfit: f64, slope: f64 },
    /// The start itself is infeasible (why).
    Infeasible(&'static str),
    /// No root from here: the misfit stopped decreasing, the derivative
    /// vanished or the iterations ran out (why).
    NoRoot(&'static str),
}

/// Newton's method on `u(t1; s) - u1` from `start` on `feature`, damped,
/// kept inside the edge and backing off infeasible starts, to tolerance
/// `tol`, with coarse or full-accuracy simulations. Returns the outcome and
/// the misfit at the start (`None` when the start is infeasible).
///
/// The derivative is a finite difference: the difference quotient of the
/// last two iterates when there are two (the secant update, no extra
/// simulation), `slope` (a derivative from an earlier phase) for the first
/// step when given, and otherwise a forward difference with step `1e-6 L`.
/// A step taken with a secant or earlier slope that fails to reduce the
/// misfit is retried with a fresh forward difference and halved as needed.
/// The iteration gives up when a step cannot reduce the misfit, or when
/// [`STAGNATION`] iterations in a row each reduce it by less than 10%
/// (a minimum of `|u(t1; s) - u1|` that is not a root).
pub fn newton(
    sh: &mut Shooter,
    feature: usize,
    start: f64,
    coarse: bool,
    tol: f64,
    slope: Option<f64>,
) -> (ShotOutcome, Option<f64>) {
    newton_from(sh, feature, start, None, coarse, tol, slope)
}

/// [`newton`] with the misfit at the start already known (`f_start`).
/// Pinned to the start's signature ([`Shooter::pin`], the caller's when set,
/// else the start's own), so that it works on one smooth piece.
pub fn newton_from(
    sh: &mut Shooter,
    feature: usize,
    start: f64,
    f_start: Option<f64>,
    coarse: bool,
    tol: f64,
    slope: Option<f64>,
) -> (ShotOutcome, Option<f64>) {
    if sh.pin.is_some() {
        return newton_pinned(sh, feature, start, f_start, coarse, tol, slope);
    }
    let f = match f_start.map_or_else(|| sh.misfit1(feature, start, coarse), Ok) {
        Ok(f) => f,
        Err(why) => return (ShotOutcome::Infeasible(why), None),
    };
    sh.pin = Some(sh.signature);
    let out = newton_pinned(sh, feature, start, Some(f), coarse, tol, slope);
    sh.pin = None;
    out
}

fn newton_pinned(
    sh: &mut Shooter,
    feature: usize,
    start: f64,
    f_start: Option<f64>,
    coarse: bool,
    tol: f64,
    slope: Option<f64>,
) -> (ShotOutcome, Option<f64>) {
    let dom = Domain::of(sh.problem, feature);
    let max_it = sh.problem.options.max_iterations;
    let mut s = start;
    let mut f = match f_start.map_or_else(|| sh.misfit1(feature, s, coarse), Ok) {
        Ok(f) => f,
        Err(why) => return (ShotOutcome::Infeasible(why), None),
    };
    let f0 = Some(f);
    let usable = |d: f64| d.is_finite() && d != 0.0;
    let mut quotient = slope.filter(|d| usable(*d));
    let mut df = f64::NAN;
    let mut slow = 0;
    for _ in 0..max_it {
        if f.abs() <= tol {
            return (ShotOutcome::Root { s, misfit: f, slope: df }, f0);
        }
        if slow >= STAGNATION {
            return (ShotOutcome::NoRoot("the misfit stagnates"), f0);
        }
        let f_before = f.abs();
        // A full step with the secant (or earlier phase's) slope.
        let mut moved = false;
        if let Some(d) = quotient.take() {
            let sn = dom.normalize(s + dom.limit_step(s, -f / d));
            if dom.contains(sn) && sn != s {
                if let Ok(fnew) = sh.misfit1(feature, sn, coarse) {
                    if fnew.abs() < f.abs() {
                        quotient = Some(sh.problem.misfit(fnew, f) / dom.diff(s, sn)).filter(|d| usable(*d));
                        (s, f, df) = (sn, fnew, d);
                        moved = true;
                    }
                }
            }
        }
        if !moved {
            df = match derivative(sh, feature, &dom, s, f, coarse) {
                Some(d) if usable(d) => d,
                Some(_) => return (ShotOutcome::NoRoot("the derivative vanished"), f0),
                None => return (ShotOutcome::NoRoot("no feasible neighbour for the derivative"), f0),
            };
            let mut step = dom.limit_step(s, -f / df);
            for _ in 0..MAX_HALVINGS {
                let sn = dom.normalize(s + step);
                if dom.contains(sn) && sn != s {
                    if let Ok(fnew) = sh.misfit1(feature, sn, coarse) {
                        if fnew.abs() < f.abs() {
                            quotient = Some(sh.problem.misfit(fnew, f) / dom.diff(s, sn)).filter(|d| usable(*d));
                            (s, f) = (sn, fnew);
                            moved = true;
                            break;
                        }
                    }
                }
                step *= 0.5;
            }
            if !moved {
                return (ShotOutcome::NoRoot("the misfit stopped decreasing"), f0);
            }
        }
        slow = if f.abs() > 0.9 * f_before { slow + 1 } else { 0 };
    }
    if f.abs() <= tol {
        (ShotOutcome::Root { s, misfit: f, slope: df }, f0)
    } else {
        (ShotOutcome::NoRoot("no convergence within max_iterations"), f0)
    }
}

/// Halvings of the interval between an infeasible guess and a feasible
/// neighbour when looking for the feasible start nearest the boundary.
pub const PROBE_HALVINGS: usize = 6;

/// From an infeasible start `bad` towards a feasible one `good` (its misfit
/// `f_good`), halves the interval [`PROBE_HALVINGS`] times, keeping the
/// infeasible end infeasible and the feasible end feasible. Returns the
/// feasible end nearest the boundary and its misfit, unless that is `good`
/// itself.
pub fn probe_feasible(
    sh: &mut Shooter,
    feature: usize,
    bad: f64,
    good: f64,
    f_good: f64,
    coarse: bool,
) -> Option<(f64, f64)> {
    let dom = Domain::of(sh.problem, feature);
    let (mut bad, mut good, mut fg) = (bad, good, f_good);
    let mut moved = false;
    for _ in 0..PROBE_HALVINGS {
        let mid = 0.5 * (bad + good);
        match sh.misfit1(feature, dom.normalize(mid), coarse) {
            Ok(f) => {
                (good, fg) = (mid, f);
                moved = true;
            }
            Err(_) => bad = mid,
        }
    }
    moved.then_some((good, fg))
}

/// Iterations in a row with less than 10% progress before Newton gives up.
pub const STAGNATION: usize = 4;

/// Newton's method inside a bracket `a = (s_a, f_a)`, `b = (s_b, f_b)` with
/// `f_a f_b <= 0` (on an ellipse `s_b` may exceed pi: the bracket is taken
/// the short way round). The derivative is the difference quotient of the
/// bracket, then of the last two iterates (`slope` first when given); a step
/// that would leave the bracket is replaced by bisection, and an infeasible
/// point inside it shrinks the bracket towards the end with the smaller misfit.
pub fn bracketed(
    sh: &mut Shooter,
    feature: usize,
    a: (f64, f64),
    b: (f64, f64),
    coarse: bool,
    tol: f64,
    slope: Option<f64>,
) -> ShotOutcome {
    let dom = Domain::of(sh.problem, feature);
    let ((mut a, mut fa), (mut b, mut fb)) = (a, b);
    if fa.abs() <= tol {
        return ShotOutcome::Root { s: dom.normalize(a), misfit: fa, slope: f64::NAN };
    }
    if fb.abs() <= tol {
        return ShotOutcome::Root { s: dom.normalize(b), misfit: fb, slope: f64::NAN };
    }
    let (mut xp, mut fp) = (a, fa);
    let mut d = slope.filter(|d| d.is_finite() && *d != 0.0).unwrap_or((fb - fa) / (b - a));
    let mut x = a - fa / d;
    for _ in 0..sh.problem.options.max_iterations {
        if !(x > a.min(b) && x < a.max(b) && x.is_finite()) {
            x = 0.5 * (a + b);
        }
        let fx = match sh.misfit1(feature, dom.normalize(x), coarse) {
            Ok(f) => f,
            Err(_) => {
                if fa.abs() < fb.abs() {
                    b = x;
                } else {
                    a = x;
                }
                x = 0.5 * (a + b);
                if (b - a).abs() <= 1e-12 * dom.scale() {
                    return ShotOutcome::NoRoot("the bracket closed on an infeasible start");
                }
                continue;
            }
        };
        if fx.abs() <= tol {
            return ShotOutcome::Root { s: dom.normalize(x), misfit: fx, slope: d };
        }
        if (fx < 0.0) == (fa < 0.0) {
            (a, fa) = (x, fx);
        } else {
            (b, fb) = (x, fx);
        }
        if x != xp && fx != fp {
            d = (fx - fp) / (x - xp);
        }
        (xp, fp) = (x, fx);
        let xn = x - fx / d;
        // Bisect when the step leaves the bracket or would gain little on it.
        x = if xn > a.min(b) && xn < a.max(b) { xn } else { 0.5 * (a + b) };
        if (b - a).abs() <= 1e-13 * dom.scale() {
            break;
        }
    }
    ShotOutcome::NoRoot("no convergence in the bracket")
}

/// Newton's method in two phases: coarse simulations to `100 tol`, then the
/// problem's own accuracy from there (one phase when there is no coarse
/// integrator). Used where a start is refined on its own; the observer
/// runs the phases separately to merge repeated coarse roots in between.
pub fn newton_two_phase(sh: &mut Shooter, feature: usize, start: f64) -> ShotOutcome {
    let tol = sh.problem.options.tol();
    if !sh.has_coarse() {
        return newton(sh, feature, start, false, tol, None).0;
    }
    match newton(sh, feature, start, true, 100.0 * tol, None).0 {
        ShotOutcome::Root { s, slope, .. } => newton(sh, feature, s, false, tol, Some(slope)).0,
        other => other,
    }
}

/// Forward difference of the first-reading misfit at `s` (backward when the
/// forward neighbour is infeasible).
fn derivative(sh: &mut Shooter, feature: usize, dom: &Domain, s: f64, f: f64, coarse: bool) -> Option<f64> {
    let h = dom.fd_step(s);
    for h in [h, -h] {
        let sh_s = dom.normalize(s + h);
        if !dom.contains(sh_s) {
            continue;
        }
        if let Ok(fh) = sh.misfit1(feature, sh_s, coarse) {
            return Some(sh.problem.misfit(fh, f) / h);
        }
    }
    None
}

/// Gauss-Newton on the sum of squared misfits over every reading, from a
/// feasible start `s` with misfits `r`: the least-squares initial contact.
/// Returns the refined `s` and its misfits (the start's when no step helps).
pub fn least_squares(sh: &mut Shooter, feature: usize, mut s: f64, mut r: Vec<f64>) -> (f64, Vec<f64>) {
    let dom = Domain::of(sh.problem, feature);
    let cost = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
    let mut c = cost(&r);
    for _ in 0..sh.problem.options.max_iterations {
        let h0 = dom.fd_step(s);
        let mut jac = None;
        for h in [h0, -h0] {
            let sn = dom.normalize(s + h);
            if !dom.contains(sn) {
                continue;
            }
            if let Ok(rh) = sh.misfits(feature, sn) {
                let j: Vec<f64> = rh.iter().zip(&r).map(|(a, b)| sh.problem.misfit(*a, *b) / h).collect();
                jac = Some(j);
                break;
            }
        }
        let Some(j) = jac else { break };
        let jj: f64 = j.iter().map(|x| x * x).sum();
        if !(jj > 0.0 && jj.is_finite()) {
            break;
        }
        let jr: f64 = j.iter().zip(&r).map(|(a, b)| a * b).sum();
        let mut step = dom.limit_step(s, -jr / jj);
        let mut accepted = false;
        for _ in 0..MAX_HALVINGS {
            let sn = dom.normalize(s + step);
            if dom.contains(sn) && sn != s {
                if let Ok(rn) = sh.misfits(feature, sn) {
                    let cn = cost(&rn);
                    if cn < c {
                        let gain = c - cn;
                        (s, r, c) = (sn, rn, cn);
                        accepted = true;
                        // Converged: a tiny step, or a negligible decrease.
                        if step.abs() <= 1e-9 * dom.scale() || gain <= 1e-10 * c {
                            return (s, r);
                        }
                        break;
                    }
                }
            }
            step *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    (s, r)
}

/// Whether an object boundary feature index is a polygon edge.
pub fn is_edge(problem: &Problem) -> bool {
    matches!(problem.scenario.object.shape, ObjectShape::Polygon(_))
}
