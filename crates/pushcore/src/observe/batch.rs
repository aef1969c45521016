//! The batch observer: readings in, estimates out, with the contact edge
//! known or searched for (Section 6.1).
//!
//! Unknown edge: one hypothesis per edge, all run in parallel (rayon). Each
//! corrects for the convergence period (at most half the readings' span),
//! then runs open loop; its estimate
//! "tracks" while its predicted contact stays within `track_tol` of the
//! reading. The hypothesis that tracks longest wins (ties: the smaller RMS
//! of `u_hat - u` while tracking), and it is then run again with the
//! correction on throughout to give the reported estimates. Every
//! hypothesis's fate is reported.

use super::gho::{Estimate, Gho, GhoConfig};
use super::hybrid::observe_through;
use super::measurement::OutputMap;
use super::model::{DiskPolygon, ObjectState};
use super::problem::{BANK_KEEP, BANK_MAX, BANK_MIN, BANK_PRUNE, BANK_SPACING, PAPER_DUTY};
use crate::geometry::finger::wrap_angle;
use crate::geometry::{Finger, Object};
use crate::mechanics::FingerMotion;
use crate::readings::Readings;
use crate::simulate::Feature;
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::Arc;

/// What is known besides the readings.
#[derive(Clone, Debug)]
pub struct ObserveSpec {
    pub finger: Finger,
    pub object: Arc<Object>,
    pub support_friction: f64,
    /// The finger contact's friction, for the simulator's model of the
    /// push beyond the edge (corners, lost contact).
    pub contact_friction: f64,
    pub gravity: f64,
    /// The finger's motion from the first reading on (times relative to it).
    pub motion: FingerMotion,
    /// At least two for [`observe`]; a stream needs only the first.
    pub readings: Readings,
    pub edge: Option<usize>,
    /// `(s, omega, v_t)`; `s` outside an edge hypothesis's range is replaced
    /// by that edge's midpoint.
    pub estimate: Option<(f64, f64, f64)>,
    pub cfg: GhoConfig,
    /// Unknown edge: how long each hypothesis corrects (s).
    pub convergence_period: f64,
    /// `|u_hat - u|` (rad) beyond which an open-loop hypothesis has lost the
    /// contact, and within which a final open-loop replay counts as converged.
    pub track_tol: f64,
    /// Length (s) of the final window that decides `converged`.
    pub window: f64,
    pub parallel: bool,
    /// Beyond the paper: a bank of observers on the edge, started from the
    /// given estimate and from points spread along the edge; the reported
    /// estimate at each reading is the member whose prediction has explained
    /// the readings best so far (see `bank`). `None`: one member per
    /// [`BANK_SPACING`] of the edge, pruned to the best [`BANK_KEEP`] after
    /// [`BANK_PRUNE`]` / zeta` s, and a bank on each edge hypothesis too;
    /// `Some(k)`: `k` members throughout, on the known (or chosen) edge
    /// only; `Some(1)`: the paper's single observer.
    pub restarts: Option<usize>,
    /// What the readings are (`observer.measurement`) and the contact
    /// friction bounding the force's direction ([`OutputMap`]).
    pub output: OutputMap,
    /// The seeded member's head start in the bank's choice of the reported
    /// member (a bank started from the simulator's prediction after a
    /// corner or a gap): the others' scores start this much higher,
    /// forgotten as the scores are. 0: none.
    pub seed_prior: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    /// Its estimate left the edge (or the finite numbers) during convergence.
    OutOfRange,
    /// Open loop, it lost the contact at `lost_at`.
    Lost,
    /// It tracked to the last reading.
    Tracked,
}

impl Fate {
    pub fn as_str(self) -> &'static str {
        match self {
            Fate::OutOfRange => "out_of_range",
            Fate::Lost => "lost",
            Fate::Tracked => "tracked",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Hypothesis {
    pub edge: usize,
    pub fate: Fate,
    /// Time (from the first reading) it tracked open loop.
    pub tracked_for: f64,
    pub lost_at: Option<f64>,
    pub rms: f64,
    /// The estimate at the end of the convergence period.
    pub estimate: Estimate,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ObserveOutput {
    /// The edge the estimate started on (the known or chosen one).
    pub edge: usize,
    pub estimates: Vec<Estimate>,
    /// The feature in contact at each estimate (an edge, a corner, or none
    /// while the contact is lost).
    pub features: Vec<Feature>,
    /// The object's world pose and velocity at each estimate, the finger's
    /// centre at the origin at the first reading.
    pub states: Vec<ObjectState>,
    pub converged: bool,
    /// Unknown edge: every hypothesis, in edge order.
    pub hypotheses: Vec<Hypothesis>,
    pub n_ill_conditioned: usize,
    /// RK4 steps taken by every observer involved (the cost).
    pub n_steps: usize,
}

impl ObserveOutput {
    /// The same output in the readings' time, `t0` the first reading's
    /// (the observer runs from its own `t = 0` there).
    pub fn shifted(mut self, t0: f64) -> ObserveOutput {
        for e in &mut self.estimates {
            *e = e.shifted(t0);
        }
        for h in &mut self.hypotheses {
            h.lost_at = h.lost_at.map(|x| x + t0);
            h.estimate = h.estimate.shifted(t0);
        }
        self
    }

    /// One line on the outcome: "converged on edge 2", or why not.
    pub fn message(&self, spec: &ObserveSpec) -> String {
        if super::mhe::applies(spec) {
            // The moving-horizon estimator: `u` is a length on a line finger.
            let unit = if matches!(spec.finger, crate::geometry::Finger::Line { .. }) { "m" } else { "rad" };
            let verdict = if self.converged { "converged" } else { "did not converge" };
            return format!(
                "{verdict}: the simulator's prediction {} within {} {unit} of the readings over the last {} s",
                if self.converged { "stays" } else { "does not stay" },
                spec.track_tol,
                spec.window
            );
        }
        if self.converged {
            format!("converged on edge {}", self.edge)
        } else if !self.hypotheses.is_empty() && self.hypotheses.iter().all(|h| h.fate == Fate::OutOfRange) {
            format!("did not converge: every edge hypothesis left its edge; edge {} is the least bad", self.edge)
        } else {
            format!(
                "did not converge: on edge {}, the model run open loop over the last {} s does not stay within \
                 {} rad of the readings",
                self.edge, spec.window, spec.track_tol
            )
        }
    }
}

impl ObserveSpec {
    /// The options' rules (the one place they are checked, with
    /// [`GhoConfig::validate`]).
    pub fn validate_options(&self) -> Result<()> {
        self.cfg.validate()?;
        for (name, v) in [
            ("observer.convergence_period", self.convergence_period),
            ("observer.track_tol", self.track_tol),
            ("observer.window", self.window),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(name, format!("must be finite and > 0, got {v}")));
            }
        }
        if self.restarts == Some(0) {
            return Err(Error::invalid("observer.restarts", "must be an integer >= 1, got 0"));
        }
        Ok(())
    }

    /// Everything [`observe`] needs: the options, two readings or more, a
    /// disk finger and a polygon object, and the edge (if given) one of its
    /// edges ([`DiskPolygon::new`] checks those).
    pub fn validate(&self) -> Result<()> {
        if super::mhe::applies(self) {
            return super::mhe::validate(self);
        }
        self.validate_options()?;
        self.readings.at_least(2)?;
        self.system(self.edge.unwrap_or(0)).map(|_| ())
    }

    /// The system on `edge`.
    pub fn system(&self, edge: usize) -> Result<DiskPolygon> {
        Ok(DiskPolygon::new(&self.finger, self.object.clone(), edge, self.support_friction, self.gravity)?
            .with_output(self.output))
    }

    fn n_edges(&self) -> usize {
        self.object.n_features()
    }

    /// An observer on `edge` started at the first reading (its own `t = 0`).
    pub fn start(&self, edge: usize) -> Result<Gho> {
        let sys = self.system(edge)?;
        let (lo, hi) = sys.s_range;
        let u0 = self.readings.u()[0];
        let vft = self.finger_v_t(u0);
        // Defaults: mid-edge, not turning, moving with the finger along T.
        let (s, w, vt) = self.estimate.unwrap_or((0.5 * (lo + hi), 0.0, vft));
        let s = if s > lo && s < hi { s } else { 0.5 * (lo + hi) };
        Gho::new(sys, self.cfg, self.motion.clone(), Estimate { t: 0.0, u: u0, s, omega: w, v_t: vt })
    }
}

impl ObserveSpec {
    /// The finger's velocity along the contact tangent `T` at the first
    /// reading, for the reading `u0` (the default `v_t`).
    pub fn finger_v_t(&self, u0: f64) -> f64 {
        let (_, vf, _) = self.motion.at(0.0);
        -u0.sin() * vf.x + u0.cos() * vf.y
    }
}

/// Runs `obs` over the readings from index 1 (times relative to the first).
fn run(obs: &mut Gho, spec: &ObserveSpec) -> Result<Vec<Estimate>> {
    let t0 = spec.readings.t()[0];
    let mut out = Vec::with_capacity(spec.readings.len());
    out.push(obs.estimate());
    for i in 1..spec.readings.len() {
        out.push(obs.update(spec.readings.t()[i] - t0, spec.readings.u()[i])?);
    }
    Ok(out)
}

/// Open-loop replay of the last `window` from the estimate at its start:
/// does the model explain the readings there without correction?
pub(super) fn converged(spec: &ObserveSpec, edge: usize, est: &[Estimate]) -> Result<bool> {
    let n = est.len();
    let t_end = spec.readings.t()[n - 1] - spec.readings.t()[0];
    let i0 = spec.readings.t()[..n].partition_point(|&t| t - spec.readings.t()[0] < t_end - spec.window);
    if i0 + 2 > n {
        return Ok(false);
    }
    let mut obs = spec.start(edge)?;
    let e0 = est[i0];
    let first = Estimate { u: spec.readings.u()[i0], ..e0 };
    obs =
        Gho::new(obs.sys.clone(), GhoConfig { zeta: 0.0, ..spec.cfg }, spec.motion.clone(), first)?.with_contact(e0.u);
    for i in i0 + 1..n {
        obs.update(spec.readings.t()[i] - spec.readings.t()[0], spec.readings.u()[i])?;
        if wrap_angle(obs.reading() - spec.readings.u()[i]).abs() > spec.track_tol {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The observer over all readings.
///
/// Here the readings come from a simulated push of a 6-gon moving from the
/// start; the observer, told the edge, starts from a wrong estimate of
/// `(s, omega, v_t)` and converges to the truth:
///
/// ```
/// use std::sync::Arc;
/// use pushcore::mechanics::FingerMotion;
/// use pushcore::observe::{observe, GhoConfig, ObserveSpec};
/// use pushcore::readings::Readings;
/// use pushcore::scenario::Scenario;
/// use pushcore::simulate::simulate;
///
/// let sc = Scenario::from_json_str(
///     r#"{"finger": {"type": "disk", "radius": 0.01},
///         "object": {"type": "polygon", "mass": 0.2, "vertices": [[0.03, 0.0], [0.02, 0.025],
///                    [-0.015, 0.03], [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]},
///         "support_friction": 0.3,
///         "contact": {"edge": 3, "s": -0.004, "u": 1.5},
///         "object_velocity": {"omega": 0.3, "v_t": 0.004},
///         "finger_velocity": [0.0, 0.05],
///         "finger_motion": [{"duration": 0.6, "acceleration": [0.0, 0.025]}],
///         "sample_rate": 200}"#,
/// )?;
/// let tr = simulate(&sc)?;
/// assert_eq!(tr.status, 0, "{}", tr.message);
///
/// let spec = ObserveSpec {
///     finger: sc.finger.clone(),
///     object: Arc::new(sc.object.clone()),
///     support_friction: sc.support_friction,
///     contact_friction: sc.contact_friction,
///     gravity: sc.gravity,
///     motion: FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration),
///     readings: Readings::new(tr.t.clone(), tr.u.clone(), 2)?,
///     edge: Some(3),
///     estimate: Some((0.0, 0.0, 0.0)), // truth: s = -0.004, omega = 0.3
///     cfg: GhoConfig::default(),
///     convergence_period: 0.3,
///     track_tol: 2e-3,
///     window: 0.1,
///     parallel: false,
///     restarts: Some(1),
///     output: Default::default(),
///     seed_prior: 0.0,
/// };
/// let out = observe(&spec)?;
/// let (last, n) = (out.estimates.last().unwrap(), tr.len() - 1);
/// assert!((last.s - tr.s[n]).abs() < 1e-4, "s {} vs {}", last.s, tr.s[n]);
/// assert!((last.omega - tr.omega[n]).abs() < 1e-2);
/// # Ok::<(), pushcore::Error>(())
/// ```
pub fn observe(spec: &ObserveSpec) -> Result<ObserveOutput> {
    if super::mhe::applies(spec) {
        // Beyond a disk on a polygon: the moving-horizon estimator.
        return super::mhe::observe_mhe(spec);
    }
    spec.validate()?;
    let edge = match spec.edge {
        Some(e) => e,
        None => {
            let hyps: Vec<Result<Hypothesis>> = if spec.parallel {
                (0..spec.n_edges()).into_par_iter().map(|e| hypothesis(spec, e)).collect()
            } else {
                (0..spec.n_edges()).map(|e| hypothesis(spec, e)).collect()
            };
            let hyps = hyps.into_iter().collect::<Result<Vec<_>>>()?;
            let best = hyps.iter().filter(|h| h.fate != Fate::OutOfRange).min_by(|a, b| {
                b.tracked_for.total_cmp(&a.tracked_for).then(a.rms.total_cmp(&b.rms)).then(a.edge.cmp(&b.edge))
            });
            let Some(best) = best else {
                // Every hypothesis left its edge: report the least bad one.
                let e = hyps.iter().min_by(|a, b| a.rms.total_cmp(&b.rms)).map_or(0, |h| h.edge);
                let mut out = observe_through(spec, e)?;
                out.converged = false;
                out.hypotheses = hyps;
                return Ok(out);
            };
            let e = best.edge;
            let mut out = observe_through(spec, e)?;
            out.hypotheses = hyps;
            return Ok(out);
        }
    };
    observe_through(spec, edge)
}

/// The bank (or one observer) on `edge` over all readings, the contact
/// taken to stay on it.
pub(super) fn known(spec: &ObserveSpec, edge: usize) -> Result<ObserveOutput> {
    let (est, n_ill, n_steps) = if spec.restarts != Some(1) {
        bank(spec, edge)?
    } else {
        let mut obs = spec.start(edge)?;
        let est = run(&mut obs, spec)?;
        (est, obs.stats.n_ill_conditioned, obs.stats.n_steps)
    };
    let conv = converged(spec, edge, &est)?;
    let sys = spec.system(edge)?;
    let branch = sys.theta_branch(est[0].u);
    let states = est
        .iter()
        .map(|e| {
            let (pf, vf, _) = spec.motion.at(e.t);
            sys.object_state([e.u, e.s, e.omega, e.v_t], pf, vf, branch)
        })
        .collect();
    let features = vec![Feature::Edge(edge); est.len()];
    Ok(ObserveOutput {
        edge,
        estimates: est,
        features,
        states,
        converged: conv,
        hypotheses: Vec::new(),
        n_ill_conditioned: n_ill,
        n_steps,
    })
}

/// A default bank's member whose open-loop misfit is this many times the
/// best one's at the end of a duty cycle's pause has clearly lost: it stops
/// there (before the pruning to [`BANK_KEEP`]). On Table 1 (200 tests a
/// row) 1000 loses no test; 300 lost one and 100 five, for 10-30% fewer
/// steps at 2000 Hz.
pub const LOST_FACTOR: f64 = 1000.0;

/// The bank's reported member changes when another's score is below this
/// fraction of its own. On pushes followed past the paper's protocol the
/// reported estimate jumped by a millimetre between converged members
/// whose tiny scores swapped order (1: the best at every reading); 0.1
/// follows 88.1 -> 90.4% of Table 1's frictionless a_F 2.5 pushes that
/// reach a corner.
pub const SWITCH: f64 = 0.1;

/// Time constant (s) of the bank's score: the innovation's squares,
/// exponentially forgotten.
const BANK_MEMORY: f64 = 0.3;

/// One member of the bank over the readings: its observer, its estimates,
/// and its score (the discounted open-loop misfit so far) at each reading.
struct BankMember {
    obs: Gho,
    estimates: Vec<Estimate>,
    scores: Vec<f64>,
    acc: f64,
    /// The head start against it (see [`ObserveSpec::seed_prior`]) at each
    /// reading: counted in the choice of the reported member only.
    prior: Vec<f64>,
    prior_acc: f64,
    /// It blew up: out of the running from there on.
    failed: bool,
}

impl BankMember {
    fn new(spec: &ObserveSpec, cfg: GhoConfig, edge: usize, start: Estimate, prior: f64) -> Result<BankMember> {
        let base = spec.start(edge)?;
        let obs = Gho::new(base.sys.clone(), cfg, spec.motion.clone(), start)?;
        Ok(BankMember {
            estimates: vec![obs.estimate()],
            scores: vec![0.0],
            obs,
            acc: 0.0,
            prior: vec![prior],
            prior_acc: prior,
            failed: false,
        })
    }

    /// Its score at reading `i` in the choice of the reported member.
    fn choice(&self, i: usize) -> f64 {
        self.scores[i] + self.prior[i]
    }

    /// Runs on to reading `end` (exclusive).
    fn run_to(&mut self, spec: &ObserveSpec, end: usize) -> Result<()> {
        let (tr, ur) = (spec.readings.t(), spec.readings.u());
        let t0 = tr[0];
        for i in self.estimates.len()..end {
            let (t, dt) = (tr[i] - t0, tr[i] - tr[i - 1]);
            self.prior_acc *= (-dt / BANK_MEMORY).exp();
            self.prior.push(self.prior_acc);
            if self.failed {
                let last = self.estimates[i - 1];
                self.estimates.push(last);
                self.scores.push(f64::INFINITY);
                continue;
            }
            let e = match self.obs.update(t, ur[i]) {
                Ok(e) => e,
                Err(Error::Numerical(_)) => {
                    self.failed = true;
                    let last = self.estimates[i - 1];
                    self.estimates.push(last);
                    self.scores.push(f64::INFINITY);
                    continue;
                }
                Err(e) => return Err(e),
            };
            self.acc *= (-dt / BANK_MEMORY).exp();
            if !self.obs.correcting_at(t) {
                let d = wrap_angle(self.obs.reading() - ur[i]);
                self.acc += d * d;
            }
            self.estimates.push(e);
            self.scores.push(self.acc);
        }
        Ok(())
    }
}

/// The bank's starting contacts on an edge `(lo, hi)`, the first `s0`: the
/// `restarts` given, or one per [`BANK_SPACING`] of the edge (at least
/// [`BANK_MIN`], at most [`BANK_MAX`]); the others spread evenly.
fn bank_starts(spec: &ObserveSpec, lo: f64, hi: f64, s0: f64) -> Vec<f64> {
    let n = spec.restarts.unwrap_or_else(|| bank_size(hi - lo));
    (0..n).map(|k| if k == 0 { s0 } else { lo + (hi - lo) * (k as f64 - 0.5) / (n - 1) as f64 }).collect()
}

/// The default bank's size on an edge of length `len`.
pub fn bank_size(len: f64) -> usize {
    let n = (len / BANK_SPACING).ceil();
    if n.is_finite() {
        (n as usize + 1).clamp(BANK_MIN, BANK_MAX)
    } else {
        BANK_MIN
    }
}

/// The bank's members on `edge`, run to reading `end` (exclusive); the
/// pruned ones stop at the pruning time.
fn bank_members(spec: &ObserveSpec, edge: usize, end: usize) -> Result<Vec<BankMember>> {
    let first = spec.start(edge)?;
    let (lo, hi) = first.sys.s_range;
    let e0 = first.estimate();
    let starts = bank_starts(spec, lo, hi, e0.s);
    let n = starts.len();
    let u0 = spec.readings.u()[0];
    // The default bank: every member for BANK_PRUNE time constants 1/zeta,
    // then only the best BANK_KEEP (a given `restarts`: all throughout).
    // Closed loop every member tracks `u`, so only open-loop stretches tell
    // them apart: without a duty cycle, the paper's pauses until pruning.
    let (prune_t, keep) = match spec.restarts {
        None if spec.cfg.zeta > 0.0 => (BANK_PRUNE / spec.cfg.zeta, BANK_KEEP),
        _ => (f64::INFINITY, n),
    };
    let cfg = match spec.cfg.duty {
        None if prune_t.is_finite() => GhoConfig { duty: Some(PAPER_DUTY), ..spec.cfg },
        _ => spec.cfg,
    };
    let mut members = starts
        .iter()
        .enumerate()
        .map(|(k, &s)| {
            let prior = if k == 0 { 0.0 } else { spec.seed_prior };
            BankMember::new(spec, cfg, edge, Estimate { t: 0.0, u: u0, s, omega: e0.omega, v_t: e0.v_t }, prior)
        })
        .collect::<Result<Vec<_>>>()?;
    let run = |ms: &mut [BankMember], alive: &[bool], end: usize| -> Result<()> {
        let step = |(m, &a): (&mut BankMember, &bool)| if a { m.run_to(spec, end) } else { Ok(()) };
        if spec.parallel {
            ms.par_iter_mut().zip(alive.par_iter()).try_for_each(step)
        } else {
            ms.iter_mut().zip(alive.iter()).try_for_each(step)
        }
    };
    let t0 = spec.readings.t()[0];
    let i_p = spec.readings.t().partition_point(|&t| t - t0 < prune_t).clamp(1, end);
    let mut alive = vec![true; n];
    // Before the pruning, at the end of each duty cycle's pause: members
    // that have clearly lost (an open-loop misfit LOST_FACTOR times the
    // best one's, and above one reading's track_tol^2) stop there.
    if keep < n {
        // (at most 64 looks, whatever the duty cycle's period)
        let period = cfg.duty.unwrap_or(PAPER_DUTY).0.max(prune_t / 64.0);
        let mut c = period;
        while c < prune_t - 1e-9 {
            let i_c = spec.readings.t().partition_point(|&t| t - t0 < c).clamp(1, end);
            if i_c >= i_p {
                break;
            }
            run(&mut members, &alive, i_c)?;
            let best = (0..n).filter(|&k| alive[k]).map(|k| members[k].scores[i_c - 1]).fold(f64::INFINITY, f64::min);
            let floor = spec.track_tol * spec.track_tol;
            let mut order: Vec<usize> = (0..n).filter(|&k| alive[k]).collect();
            order.sort_by(|&a, &b| members[a].scores[i_c - 1].total_cmp(&members[b].scores[i_c - 1]).then(a.cmp(&b)));
            for &k in order.iter().skip(keep) {
                let sc = members[k].scores[i_c - 1];
                if sc > LOST_FACTOR * best && sc > floor {
                    alive[k] = false;
                }
            }
            c += period;
        }
    }
    run(&mut members, &alive, i_p)?;
    if keep < n && i_p < end {
        let mut order: Vec<usize> = (0..n).filter(|&k| alive[k]).collect();
        order.sort_by(|&a, &b| members[a].scores[i_p - 1].total_cmp(&members[b].scores[i_p - 1]).then(a.cmp(&b)));
        for &k in order.iter().skip(keep) {
            alive[k] = false;
        }
        for m in &mut members {
            m.obs.cfg.duty = spec.cfg.duty;
        }
    }
    run(&mut members, &alive, end)?;
    Ok(members)
}

/// The member with the lowest score at reading `i` (ties: the first).
fn best_member(members: &[BankMember], i: usize) -> usize {
    (0..members.len())
        .filter(|&k| members[k].estimates.len() > i)
        .min_by(|&a, &b| members[a].choice(i).total_cmp(&members[b].choice(i)).then(a.cmp(&b)))
        .unwrap_or(0)
}

/// The bank over readings denser than `h_max`: its members read them
/// averaged over blocks of `h_max` (an RK4 step covers such a block
/// anyway, and the mean keeps the readings' noise averaged), and the
/// reported estimate at each reading is interpolated linearly in time
/// between the best members' at the blocks (extrapolated past the last).
fn bank(spec: &ObserveSpec, edge: usize) -> Result<(Vec<Estimate>, usize, usize)> {
    let Some(avg) = spec.readings.averaged(spec.cfg.h_max) else { return bank_at(spec, edge) };
    // One RK4 step per block (h_max a hair longer than the blocks, which
    // rounding could otherwise split in two).
    let cfg = GhoConfig { h_max: spec.cfg.h_max * (1.0 + 1e-9), ..spec.cfg };
    let coarse = ObserveSpec { readings: avg, cfg, ..spec.clone() };
    let (est, n_ill, n_steps) = bank_at(&coarse, edge)?;
    let t0 = spec.readings.t()[0];
    let tc: Vec<f64> = est.iter().map(|e| e.t).collect();
    let out = spec
        .readings
        .t()
        .iter()
        .map(|&tr| {
            let t = tr - t0;
            let j = tc.partition_point(|&x| x <= t).clamp(1, tc.len() - 1);
            let (a, b) = (&est[j - 1], &est[j]);
            let w = if b.t > a.t { (t - a.t) / (b.t - a.t) } else { 0.0 };
            let lerp = |x: f64, y: f64| x + (y - x) * w;
            Estimate {
                t,
                u: lerp(a.u, a.u + wrap_angle(b.u - a.u)),
                s: lerp(a.s, b.s),
                omega: lerp(a.omega, b.omega),
                v_t: lerp(a.v_t, b.v_t),
            }
        })
        .collect();
    Ok((out, n_ill, n_steps))
}

fn bank_at(spec: &ObserveSpec, edge: usize) -> Result<(Vec<Estimate>, usize, usize)> {
    let len = spec.readings.len();
    let members = bank_members(spec, edge, len)?;
    // The member reported stays until another's score is below SWITCH times
    // its own (converged members' scores are all tiny, and their order
    // then is noise).
    let mut cur = best_member(&members, 0);
    let out = (0..len)
        .map(|i| {
            let b = best_member(&members, i);
            let alive = members[cur].estimates.len() > i && !members[cur].failed;
            if !alive || members[b].choice(i) < SWITCH * members[cur].choice(i) {
                cur = b;
            }
            members[cur].estimates[i]
        })
        .collect();
    let n_ill = members.iter().map(|m| m.obs.stats.n_ill_conditioned).sum();
    Ok((out, n_ill, members.iter().map(|m| m.obs.stats.n_steps).sum()))
}

fn hypothesis(spec: &ObserveSpec, edge: usize) -> Result<Hypothesis> {
    let mut obs = spec.start(edge)?;
    let (lo, hi) = obs.sys.s_range;
    let t0 = spec.readings.t()[0];
    // Short readings: keep at least half of them for the open-loop test,
    // which is what tells the edges apart (closed loop, every edge tracks).
    let span = spec.readings.t()[spec.readings.len() - 1] - t0;
    let period = spec.convergence_period.min(0.5 * span);
    let mut switch: Option<(f64, Estimate)> = None;
    let (mut sum2, mut n) = (0.0, 0usize);
    let mut last = obs.estimate();
    let mut first = 1;
    let i_sw = spec.readings.t().partition_point(|&t| t - t0 < period);
    if spec.restarts.is_none() && i_sw < spec.readings.len() {
        // The bank corrects; its best member at the switch goes on open loop.
        let mut members = bank_members(spec, edge, i_sw + 1)?;
        let m = members.swap_remove(best_member(&members, i_sw));
        let e = m.estimates[i_sw];
        if m.failed || !(e.s >= lo && e.s <= hi) {
            let rms = f64::INFINITY;
            return Ok(Hypothesis { edge, fate: Fate::OutOfRange, tracked_for: 0.0, lost_at: None, rms, estimate: e });
        }
        obs = m.obs;
        obs.correcting = false;
        switch = Some((e.t, e));
        last = e;
        first = i_sw + 1;
    }
    for i in first..spec.readings.len() {
        let t = spec.readings.t()[i] - t0;
        let e = match obs.update(t, spec.readings.u()[i]) {
            Ok(e) => e,
            // A hypothesis whose estimate blows up is out of range, not an error.
            Err(Error::Numerical(_)) => {
                return Ok(Hypothesis {
                    edge,
                    fate: Fate::OutOfRange,
                    tracked_for: 0.0,
                    lost_at: None,
                    rms: f64::INFINITY,
                    estimate: last,
                })
            }
            Err(e) => return Err(e),
        };
        last = e;
        match switch {
            None => {
                if t >= period {
                    switch = Some((t, e));
                    obs.correcting = false;
                    if !(e.s >= lo && e.s <= hi) {
                        return Ok(Hypothesis {
                            edge,
                            fate: Fate::OutOfRange,
                            tracked_for: 0.0,
                            lost_at: None,
                            rms: f64::INFINITY,
                            estimate: e,
                        });
                    }
                }
            }
            Some((ts, es)) => {
                let d = wrap_angle(obs.reading() - spec.readings.u()[i]);
                if d.abs() > spec.track_tol || !(e.s >= lo && e.s <= hi) {
                    let rms = if n > 0 { (sum2 / n as f64).sqrt() } else { d.abs() };
                    return Ok(Hypothesis {
                        edge,
                        fate: Fate::Lost,
                        tracked_for: t - ts,
                        lost_at: Some(t),
                        rms,
                        estimate: es,
                    });
                }
                sum2 += d * d;
                n += 1;
            }
        }
    }
    match switch {
        Some((ts, es)) => {
            let t_end = spec.readings.t()[spec.readings.len() - 1] - t0;
            let rms = if n > 0 { (sum2 / n as f64).sqrt() } else { 0.0 };
            Ok(Hypothesis { edge, fate: Fate::Tracked, tracked_for: t_end - ts, lost_at: None, rms, estimate: es })
        }
        // The readings end before the convergence period: rank by the
        // innovation at the end.
        None => {
            let d = wrap_angle(obs.reading() - spec.readings.u()[spec.readings.len() - 1]).abs();
            let fate = if last.s >= lo && last.s <= hi { Fate::Tracked } else { Fate::OutOfRange };
            Ok(Hypothesis { edge, fate, tracked_for: 0.0, lost_at: None, rms: d, estimate: last })
        }
    }
}
