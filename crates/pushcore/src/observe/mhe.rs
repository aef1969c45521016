//! The GHO problem beyond the disk on a polygon: a moving-horizon
//! estimator through the simulator (beyond the paper), for every finger
//! and object the simulator pushes except a disk on a polygon (which has
//! the edge models (32)/(43), [`super::model`]).
//!
//! A line finger touches a polygon at a corner or flush along an edge; a
//! curved finger (an ellipse) touches a polygon at a corner or at a point
//! of an edge; any finger touches an ellipse object at a point of its
//! boundary. The edge models do not exist there, but the simulator's model
//! of the push does: its state at a reading (a corner `k` with the object
//! at `theta`, an edge `e` flush, or a point contact at `s` on edge `e` or
//! on the ellipse, the orientation following from `u` and `s`; the contact
//! at `u` on the finger; `omega` and the contact's slip along the finger)
//! fixes the push from there, corners, edge hand-overs, flush landings,
//! lift-off, breaks and regained contact included, and its output is the
//! reading `u` (the contact's place on the finger: an angle on a curved
//! finger, a length on a line; flush, the centre of pressure).
//!
//! - **Start**: seeds on every corner (orientations spread over the range
//!   where that corner alone touches the finger at the reading), every
//!   edge flush (a line finger) or at points spread along it (a curved
//!   finger), and around an ellipse's boundary (or only edge `i` and its
//!   corners tilted towards it, given `contact.edge`), with the velocities
//!   of an object not turning whose contact moves as the first readings
//!   do, and of one pushed along (`initial_estimate`'s too, and its `s` on
//!   a point contact); each is simulated over the first [`HORIZON`] of
//!   readings, the best [`SEED_FIT`] (and the best corner and other seeds)
//!   are fitted to them (Gauss-Newton through the simulator) and the best
//!   fit is kept, a flush one if it is nearly as good ([`FLUSH_SLACK`]).
//! - **Then**: the estimate at each reading is the simulator's prediction
//!   from the last fitted state. Every [`REFIT_EVERY`] the state at the
//!   reading [`HORIZON`] back ([`NOISY_HORIZON`] on readings of stated
//!   noise) is refitted to the readings since (starting from the
//!   prediction there), and the prediction from it carries the estimate on:
//!   at every reading the estimate uses only the readings up to it (after
//!   the first horizon).
//! - **Recovery**: a refit that leaves an RMS misfit above
//!   [`RECOVER_RMS`] `track_tol` is followed by a new bank at the window's
//!   start, first on the features next to the estimate's, then on all,
//!   velocities from the estimate's and the readings; the better fit is
//!   kept.
//! - **Gaps**: readings flagged `valid: false` are instants without
//!   contact. A prediction in contact there, or without contact at a
//!   reading, misses by [`GAP_PENALTY`] `track_tol` in the fits.
//!
//! Misfits are in the reading's unit (metres on a line, radians wrapped to
//! (-pi, pi] on a curved finger) scaled by `track_tol`: with stated noise
//! `sigma`, `track_tol` is at least 4 sigma, so the fits' thresholds follow
//! the noise.

use super::batch::{ObserveOutput, ObserveSpec};
use super::gho::Estimate;
use super::model::ObjectState;
use crate::geometry::finger::wrap_angle;
use crate::geometry::{Curve, Finger, Object, ObjectShape, Polygon};
use crate::mechanics::contact::contact_orientation;
use crate::scenario::{default_method, ContactSpec, DynamicsPath, Scenario, StartFeature};
use crate::simulate::{simulate_at, Feature, Trajectory};
use crate::{rotate, Error, Result, Vec2};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The fitting horizon (s): a corner's orientation and spin show in how its
/// place on the finger moves, and 0.15 s of readings pin them (and, flush,
/// the centre of pressure and the slide) while the model's prediction over
/// it stays exact; a longer one costs simulation time in every refit.
pub const HORIZON: f64 = 0.15;
/// The horizon (s) on readings of stated noise: more readings average the
/// noise out of the state (the fit forgets everything before its window).
pub const NOISY_HORIZON: f64 = 0.3;
/// The refit period (s): a landing, a lift-off or a regained contact that
/// the prediction misplaced is corrected within this time.
pub const REFIT_EVERY: f64 = 0.05;
/// Seed orientations across each corner's range (half of them on a known
/// edge's side).
pub const SEED_THETAS: usize = 6;
/// Seed points `s` along each edge touched by a curved finger.
pub const SEED_S: usize = 6;
/// Seed points `s` around half an ellipse's boundary (`s` and `s + pi` are
/// the same pose: the ellipse turned by pi about its centre).
pub const SEED_S_ELLIPSE: usize = 12;
/// The seeds with the smallest misfit over the first horizon that are
/// fitted.
pub const SEED_FIT: usize = 6;
/// Gauss-Newton steps at most per fit; a fit stops once its RMS misfit is
/// within [`FIT_DONE`] `track_tol`.
const FIT_ITERATIONS: usize = 8;
const FIT_DONE: f64 = 0.01;
/// A refit whose RMS misfit stays above this many `track_tol` re-seeds
/// (a correct fit's is far below: the simulator's accuracy on exact
/// readings, sigma = track_tol / 4 on noisy ones) ...
pub const RECOVER_RMS: f64 = 0.5;
/// ... at most once per this time (s).
const RECOVER_EVERY: f64 = 0.1;
/// The misfit (in `track_tol`) of a prediction in contact at an instant
/// without contact (`valid: false`), or without contact at a reading.
pub const GAP_PENALTY: f64 = 10.0;
/// A flush fit whose RMS misfit is within this many `track_tol` of the
/// best corner fit's is preferred to it.
pub const FLUSH_SLACK: f64 = 0.05;
/// Rival tracks (beyond a line on a polygon): the best fits of the first
/// bank whose poses differ from the chosen one's (and each other's) by
/// [`RIVAL_APART`] (m) or [`RIVAL_APART_THETA`] (1 degree) are carried
/// along too, each refitted (at most [`RIVAL_ITERATIONS`]
/// Gauss-Newton steps, never re-seeded), and the estimate reported is the
/// track whose prediction has explained the readings best so far (the
/// squared misfits forgotten over [`TRACK_MEMORY`] s): a slow push can
/// leave two poses explaining its first horizon alike, which later
/// readings tell apart. The reported track changes when another's score
/// is below [`SWITCH`] times its own or [`SWITCH_GAP`] under it; a rival
/// [`DROP`] times the reported one's and [`SWITCH_GAP`] above it, or
/// [`DROP_GAP`] above it (noisy readings: every score then has the noise's
/// share), is dropped. (Scores in `track_tol^2`: over the memory at 2000 Hz
/// the gaps are RMS misfits of about 0.2 and 0.4 `track_tol`.)
pub const RIVALS: usize = 3;
pub const RIVAL_APART: f64 = 1e-3;
pub const RIVAL_APART_THETA: f64 = 0.0175;
pub const RIVAL_ITERATIONS: usize = 3;
pub const TRACK_MEMORY: f64 = 0.3;
pub const SWITCH: f64 = 0.1;
pub const SWITCH_GAP: f64 = 25.0;
pub const DROP: f64 = 100.0;
pub const DROP_GAP: f64 = 100.0;
/// A recovery looks first at the features this many steps from the
/// estimate's around the outline (a corner's two edges and two
/// neighbouring corners; an edge's two corners and two neighbouring edges).
const NEIGHBOURS: usize = 2;
/// The readings over this span (s) after a seed's reading give its
/// contact's rate along the finger.
pub const SLOPE_SPAN: f64 = 0.03;
/// Forward-difference steps of the fit's parameters: `u` (m on a line, rad
/// on a curved finger), `theta` (rad), `s` (m on an edge, rad on an
/// ellipse), `omega` (rad/s), `slip` (m/s); the simulator's own error is
/// about 1e-9.
const STEP_U: f64 = 1e-6;
const STEP_S: f64 = 1e-6;
const STEP_THETA: f64 = 1e-6;
const STEP_OMEGA: f64 = 1e-5;
const STEP_VT: f64 = 1e-6;
/// The trust region of one Gauss-Newton iteration: `u` (m), `theta`
/// (rad), `omega` (rad/s), `slip` (m/s); and the damping tries per
/// iteration (the damping grows tenfold each).
const MAX_STEP_U: f64 = 5e-3;
/// (`u` on a curved finger (rad); `s` on an edge (m) and on an ellipse (rad))
const MAX_STEP_U_ANGLE: f64 = 0.05;
const MAX_STEP_S_EDGE: f64 = 5e-3;
const MAX_STEP_S_ANGLE: f64 = 0.1;
const MAX_STEP_THETA: f64 = 0.1;
const MAX_STEP_OMEGA: f64 = 1.0;
const MAX_STEP_SLIP: f64 = 0.02;
const LM_TRIES: usize = 8;
/// A corner's orientation is kept this far (rad) inside its range (at the
/// ends an edge lies on the finger: a flush or an edge start), and a point
/// contact's `s` this far (m) inside its edge.
const RANGE_MARGIN: f64 = 1e-9;

/// The contact at a state's start.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Contact {
    /// Corner `k`, the object at `theta`; `u` is the corner's place.
    Vertex { k: usize, theta: f64 },
    /// Edge `e` flush (a line finger); `u` is the centre of its contact
    /// segment.
    Flush { e: usize },
    /// A point at `s` of edge `e` (0 on an ellipse); the orientation
    /// follows from `u` and `s` (opposite normals).
    Point { e: usize, s: f64 },
}

/// The simulator's state at a reading.
#[derive(Clone, Copy, Debug, PartialEq)]
struct State {
    c: Contact,
    u: f64,
    omega: f64,
    /// The contact's velocity along the finger's tangent relative to the
    /// finger's (m/s): 0 while it rolls, the contact's rate along the
    /// finger on a corner. (With `v_t`
    /// instead, a step in `omega` alone would make a rolling contact slip.)
    slip: f64,
}

impl State {
    /// The fit's parameters: `(u, theta, omega, slip)` on a corner, `(u,
    /// slip)` flush (the orientation is the edge's, `omega` 0), `(u, s,
    /// omega, slip)` on a point contact.
    fn params(&self) -> Vec<f64> {
        match self.c {
            Contact::Vertex { theta, .. } => vec![self.u, theta, self.omega, self.slip],
            Contact::Flush { .. } => vec![self.u, self.slip],
            Contact::Point { s, .. } => vec![self.u, s, self.omega, self.slip],
        }
    }

    fn with_params(&self, p: &[f64]) -> State {
        match self.c {
            Contact::Vertex { k, .. } => {
                State { c: Contact::Vertex { k, theta: p[1] }, u: p[0], omega: p[2], slip: p[3] }
            }
            Contact::Flush { e } => State { c: Contact::Flush { e }, u: p[0], omega: 0.0, slip: p[1] },
            Contact::Point { e, .. } => State { c: Contact::Point { e, s: p[1] }, u: p[0], omega: p[2], slip: p[3] },
        }
    }

    /// The largest step of each parameter in one Gauss-Newton iteration
    /// (`curved`: `u` is an angle; `ellipse`: so is `s`).
    fn max_steps(&self, curved: bool, ellipse: bool) -> [f64; 4] {
        let mu = if curved { MAX_STEP_U_ANGLE } else { MAX_STEP_U };
        match self.c {
            Contact::Vertex { .. } => [mu, MAX_STEP_THETA, MAX_STEP_OMEGA, MAX_STEP_SLIP],
            Contact::Flush { .. } => [mu, MAX_STEP_SLIP, 0.0, 0.0],
            Contact::Point { .. } => {
                [mu, if ellipse { MAX_STEP_S_ANGLE } else { MAX_STEP_S_EDGE }, MAX_STEP_OMEGA, MAX_STEP_SLIP]
            }
        }
    }

    fn steps(&self) -> &'static [f64] {
        match self.c {
            Contact::Vertex { .. } => &[STEP_U, STEP_THETA, STEP_OMEGA, STEP_VT],
            Contact::Flush { .. } => &[STEP_U, STEP_VT],
            Contact::Point { .. } => &[STEP_U, STEP_S, STEP_OMEGA, STEP_VT],
        }
    }
}

/// A fitted state at timeline index `a`, its cost (squared misfits in
/// `track_tol`) over the window it was fitted to, and the window's length.
#[derive(Clone, Debug)]
struct Fit {
    a: usize,
    st: State,
    cost: f64,
    m: usize,
}

impl Fit {
    fn rms(&self) -> f64 {
        (self.cost / self.m.max(1) as f64).sqrt()
    }
}

/// One track: its last fit, the prediction from it to index `until`, its
/// last recovery's time, its score (the squared misfits of its prediction
/// so far, forgotten over [`TRACK_MEMORY`]), and whether it is still run.
struct Track {
    fit: Fit,
    tr: Option<Trajectory>,
    until: usize,
    last_recover: f64,
    score: f64,
    alive: bool,
}

/// The readings and the instants without contact, in time order.
struct Timeline {
    /// From the first reading (s).
    t: Vec<f64>,
    /// The reading; NaN at an instant without contact.
    u: Vec<f64>,
    /// The reading's index, `None` at an instant without contact.
    reading: Vec<Option<usize>>,
}

impl Timeline {
    fn new(spec: &ObserveSpec) -> Timeline {
        let (t, u) = (spec.readings.t(), spec.readings.u());
        let (t0, t_end) = (t[0], t[t.len() - 1]);
        let mut rows: Vec<(f64, f64, Option<usize>)> =
            t.iter().zip(u).enumerate().map(|(i, (&t, &u))| (t - t0, u, Some(i))).collect();
        for &g in spec.readings.gaps() {
            // (instants before the first reading or after the last say
            // nothing about the stretch followed; one at a reading's time
            // would contradict it)
            if g > t0 && g < t_end && t.binary_search_by(|x| x.total_cmp(&g)).is_err() {
                rows.push((g - t0, f64::NAN, None));
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        rows.dedup_by(|b, a| b.0 == a.0);
        Timeline {
            t: rows.iter().map(|r| r.0).collect(),
            u: rows.iter().map(|r| r.1).collect(),
            reading: rows.iter().map(|r| r.2).collect(),
        }
    }

    fn len(&self) -> usize {
        self.t.len()
    }

    /// The last index at or before time `x` (at least `from`).
    fn index_at(&self, x: f64, from: usize) -> usize {
        (self.t.partition_point(|&y| y <= x + 1e-12).saturating_sub(1)).max(from).min(self.len() - 1)
    }
}

/// Whether the GHO problem is this module's: every finger and object but a
/// disk finger on a polygon (the edge models' GHO).
pub fn applies(spec: &ObserveSpec) -> bool {
    !(matches!(spec.finger, Finger::Disk { .. }) && matches!(spec.object.shape, ObjectShape::Polygon(_)))
}

/// What [`observe_mhe`] needs: the options, two readings or more, the
/// edge (if given) one of the object's (an ellipse's only is 0).
pub fn validate(spec: &ObserveSpec) -> Result<()> {
    spec.validate_options()?;
    spec.readings.at_least(2)?;
    validate_edge(spec)
}

/// The known edge, if given, one of the object's.
pub fn validate_edge(spec: &ObserveSpec) -> Result<()> {
    if let Some(e) = spec.edge {
        let n = spec.object.n_features();
        if e >= n {
            let what = match spec.object.shape {
                ObjectShape::Polygon(_) => "the number of edges",
                ObjectShape::Ellipse { .. } => "an ellipse has one boundary feature, 0",
            };
            return Err(Error::invalid("contact.edge", format!("must be < {n} ({what}), got {e}")));
        }
    }
    Ok(())
}

struct Mhe<'a> {
    spec: &'a ObserveSpec,
    tl: Timeline,
    obj: &'a Object,
    /// The polygon; `None` for an ellipse.
    poly: Option<&'a Polygon>,
    /// A line finger's tangent `(-n_y, n_x)`, along which `u` runs; `None`
    /// on a curved finger (`u` an angle).
    line: Option<Vec2>,
    tol: f64,
    /// The simulator's steps so far (the cost).
    steps: AtomicUsize,
    /// [`HORIZON`], or [`NOISY_HORIZON`] with stated noise.
    horizon: f64,
}

/// The observer beyond the disk on a polygon over all readings: a
/// moving-horizon estimator through the simulator (module doc). Times
/// from the first reading, the finger's centre at the origin there.
pub fn observe_mhe(spec: &ObserveSpec) -> Result<ObserveOutput> {
    validate(spec)?;
    Mhe::new(spec)?.run()
}

impl<'a> Mhe<'a> {
    fn new(spec: &'a ObserveSpec) -> Result<Mhe<'a>> {
        if !applies(spec) {
            return Err(Error::invalid(
                "finger.type",
                "a disk finger on a polygon is observed by the edge models' GHO, not the moving-horizon estimator",
            ));
        }
        let noisy = spec.readings.noise().is_some_and(|x| x > 0.0);
        Ok(Mhe {
            spec,
            tl: Timeline::new(spec),
            obj: &spec.object,
            poly: match &spec.object.shape {
                ObjectShape::Polygon(p) => Some(p),
                ObjectShape::Ellipse { .. } => None,
            },
            line: match spec.finger {
                Finger::Line { normal } => Some(Vec2::new(-normal.y, normal.x)),
                _ => None,
            },
            tol: spec.track_tol,
            steps: AtomicUsize::new(0),
            horizon: if noisy { NOISY_HORIZON } else { HORIZON },
        })
    }
}

impl Mhe<'_> {
    fn n_corners(&self) -> usize {
        self.poly.map_or(0, |p| p.vertices.len())
    }

    /// The polygon (only called on corners and edges of one).
    fn poly(&self) -> &Polygon {
        self.poly.expect("a polygon object")
    }

    /// The finger's unit tangent at the reading `u` (a line's everywhere).
    fn tangent(&self, u: f64) -> Vec2 {
        match self.line {
            Some(t) => t,
            None => {
                let f = &self.spec.finger;
                f.local(f.param_from_u(u)).d1.normalize()
            }
        }
    }

    /// A prediction's `p` minus a reading's `u` (wrapped on a curved
    /// finger, where both are angles).
    fn diff(&self, p: f64, u: f64) -> f64 {
        if self.line.is_some() {
            p - u
        } else {
            wrap_angle(p - u)
        }
    }

    /// A point contact's orientation and its contact point from the
    /// centroid (object frame turned to the world's): opposite normals (6).
    fn point_pose(&self, e: usize, s: f64, u: f64) -> (f64, Vec2) {
        let f = &self.spec.finger;
        let bl = self.obj.feature(e).expect("an edge of the object").local(s);
        let theta = wrap_angle(contact_orientation(f.local(f.param_from_u(u)).d1, bl.d1));
        (theta, rotate(theta, bl.p))
    }

    /// The contact point from the centroid of state `st` (world axes);
    /// zero flush (the slip's turning term is absent there).
    fn lever(&self, st: &State) -> Option<Vec2> {
        match st.c {
            Contact::Vertex { k, theta } => Some(rotate(theta, self.poly().vertices[k])),
            Contact::Flush { .. } => None,
            Contact::Point { e, s } => Some(self.point_pose(e, s, st.u).1),
        }
    }

    /// The orientation at which edge `e` lies flush on the finger at `u`.
    fn flush_theta(&self, e: usize, u: f64) -> f64 {
        contact_orientation(self.tangent(u), self.poly().edges[e].e)
    }

    /// Corner `k`'s orientations `[lo, hi]` where it alone touches the
    /// finger at `u`: from edge `k` tangent there to edge `k - 1` tangent
    /// (its exterior angle); `None` for a reflex corner, which never
    /// touches alone.
    fn corner_range(&self, k: usize, u: f64) -> Option<(f64, f64)> {
        let n = self.n_corners();
        let poly = self.poly();
        if !poly.convex_vertex[k] {
            return None;
        }
        let lo = self.flush_theta(k, u);
        let (a, b) = (poly.edges[(k + n - 1) % n].e, poly.edges[k].e);
        let ext = (a.x * b.y - a.y * b.x).atan2(a.dot(&b));
        (ext > 0.0).then_some((lo, lo + ext))
    }

    /// The push from timeline index `a` in state `st`, sampled at the
    /// instants `a..=b`; `None` if the state is not a valid contact there
    /// or the simulation fails.
    fn simulate(&self, a: usize, st: &State, b: usize) -> Option<Trajectory> {
        let spec = self.spec;
        if b <= a {
            return None;
        }
        let times: Vec<f64> = self.tl.t[a..=b].iter().map(|&x| (x - self.tl.t[a]).max(0.0)).collect();
        let duration = times[times.len() - 1];
        if !(duration > 0.0) || !st.params().iter().all(|x| x.is_finite()) {
            return None;
        }
        let (_, vf, rest) = spec.motion.after(self.tl.t[a]);
        let contact = match st.c {
            Contact::Vertex { k, theta } => {
                ContactSpec { edge: 0, s: 0.0, u: st.u, start: StartFeature::Vertex { vertex: k, theta } }
            }
            Contact::Flush { e } => ContactSpec { edge: e, s: 0.0, u: st.u, start: StartFeature::Flush },
            Contact::Point { e, s } => ContactSpec::edge(e, s, st.u),
        };
        let sc = Scenario {
            finger: spec.finger.clone(),
            object: (*spec.object).clone(),
            support_friction: spec.support_friction,
            contact_friction: spec.contact_friction,
            gravity: spec.gravity,
            contact,
            object_velocity: Some((st.omega, self.v_t(st, vf))),
            finger_velocity: vf,
            finger_motion: rest,
            duration,
            sample_rate: 100.0,
            method: default_method(),
            dynamics: DynamicsPath::Auto,
            stop_on: Vec::new(),
        };
        let tr = simulate_at(&sc, &times).ok()?;
        self.steps.fetch_add(tr.stats.n_steps, Ordering::Relaxed);
        match tr {
            tr if tr.status >= 0 && tr.len() == times.len() => Some(tr),
            _ => None,
        }
    }

    /// The misfits (in `track_tol`) of `tr` (from index `a`) at the instants
    /// `a..=b`: the reading's, or [`GAP_PENALTY`] where the prediction and
    /// the instant disagree on contact.
    fn residuals(&self, a: usize, tr: &Trajectory, b: usize) -> Vec<f64> {
        (a..=b)
            .map(|i| {
                let p = tr.u[i - a];
                match (self.tl.reading[i].is_some(), p.is_finite()) {
                    (true, true) => self.diff(p, self.tl.u[i]) / self.tol,
                    (false, false) => 0.0,
                    _ => GAP_PENALTY,
                }
            })
            .collect()
    }

    fn cost(&self, a: usize, st: &State, b: usize) -> Option<f64> {
        let tr = self.simulate(a, st, b)?;
        Some(self.residuals(a, &tr, b).iter().map(|r| r * r).sum())
    }

    /// A corner's orientation kept inside its range at `u`, a point's `s`
    /// inside its edge.
    fn clamped(&self, st: State) -> State {
        if !st.params().iter().all(|x| x.is_finite()) {
            // (simulate refuses it)
            return st;
        }
        match st.c {
            Contact::Vertex { k, theta } => match self.corner_range(k, st.u) {
                Some((lo, hi)) => {
                    // (on theta's own branch: the range is known mod 2 pi)
                    let tau = 2.0 * std::f64::consts::PI;
                    let shift = tau * ((theta - 0.5 * (lo + hi)) / tau).round();
                    let th = theta.clamp(lo + shift + RANGE_MARGIN, hi + shift - RANGE_MARGIN);
                    State { c: Contact::Vertex { k, theta: th }, ..st }
                }
                None => st,
            },
            Contact::Flush { .. } => st,
            Contact::Point { e, s } => match self.poly {
                Some(p) => {
                    let ed = &p.edges[e];
                    let s = s.clamp(ed.s_lo + RANGE_MARGIN, ed.s_hi - RANGE_MARGIN);
                    State { c: Contact::Point { e, s }, ..st }
                }
                None => st,
            },
        }
    }

    /// The state `st` at index `a` fitted to the instants `a..=b`:
    /// Gauss-Newton with Levenberg damping on forward differences through
    /// the simulator, each step taken only if it lowers the cost (so the
    /// result is never worse than `st`). `None` if `st` does not simulate.
    fn fit(&self, a: usize, st: State, b: usize) -> Option<Fit> {
        self.fit_n(a, st, b, FIT_ITERATIONS)
    }

    /// [`Mhe::fit`] with at most `iterations` Gauss-Newton steps.
    fn fit_n(&self, a: usize, st: State, b: usize, iterations: usize) -> Option<Fit> {
        let m = b - a + 1;
        let st = self.clamped(st);
        let tr = self.simulate(a, &st, b)?;
        let mut r = self.residuals(a, &tr, b);
        let mut c: f64 = r.iter().map(|x| x * x).sum();
        let mut p = st.params();
        let np = p.len();
        let done = FIT_DONE * FIT_DONE * m as f64;
        let mut lambda = 1e-3;
        if m > np {
            for _ in 0..iterations {
                if c <= done {
                    break;
                }
                // The Jacobian, column by column (a backward step where the
                // forward one leaves the corner's range).
                let mut jac: Vec<Vec<f64>> = Vec::with_capacity(np);
                for (q, &h) in st.steps().iter().enumerate() {
                    let mut col = None;
                    for h in [h, -h] {
                        let mut x = p.clone();
                        x[q] += h;
                        let s1 = st.with_params(&x);
                        if self.clamped(s1) != s1 {
                            continue;
                        }
                        if let Some(t1) = self.simulate(a, &s1, b) {
                            let r1 = self.residuals(a, &t1, b);
                            col = Some(r1.iter().zip(&r).map(|(y, z)| (y - z) / h).collect::<Vec<f64>>());
                            break;
                        }
                    }
                    jac.push(col.unwrap_or_else(|| vec![0.0; m]));
                }
                let mut jtj = nalgebra::DMatrix::<f64>::zeros(np, np);
                let mut jtr = nalgebra::DVector::<f64>::zeros(np);
                for i in 0..np {
                    for j in 0..np {
                        jtj[(i, j)] = jac[i].iter().zip(&jac[j]).map(|(x, y)| x * y).sum();
                    }
                    jtr[i] = jac[i].iter().zip(&r).map(|(x, y)| x * y).sum();
                }
                // Scaled to a unit diagonal (the parameters' units differ).
                let d: Vec<f64> = (0..np).map(|i| jtj[(i, i)].sqrt().max(1e-300)).collect();
                let mut improved = false;
                for _ in 0..LM_TRIES {
                    let mut am = nalgebra::DMatrix::<f64>::zeros(np, np);
                    let mut bv = nalgebra::DVector::<f64>::zeros(np);
                    for i in 0..np {
                        for j in 0..np {
                            am[(i, j)] = jtj[(i, j)] / (d[i] * d[j]);
                        }
                        am[(i, i)] += lambda;
                        bv[i] = -jtr[i] / d[i];
                    }
                    let Some(x) = am.lu().solve(&bv) else { break };
                    // (a trust region: a parameter the readings hardly see
                    // would otherwise take a huge step)
                    let dx: Vec<f64> = (0..np).map(|i| x[i] / d[i]).collect();
                    let over = dx
                        .iter()
                        .zip(&st.max_steps(self.line.is_none(), self.poly.is_none()))
                        .map(|(x, m)| x.abs() / m)
                        .fold(1.0, f64::max);
                    let q: Vec<f64> = (0..np).map(|i| p[i] + dx[i] / over).collect();
                    let s1 = self.clamped(st.with_params(&q));
                    if let Some(t1) = self.simulate(a, &s1, b) {
                        let r1 = self.residuals(a, &t1, b);
                        let c1: f64 = r1.iter().map(|x| x * x).sum();
                        if c1 < c {
                            (p, r, c) = (s1.params(), r1, c1);
                            lambda = (lambda * 0.1).max(1e-9);
                            improved = true;
                            break;
                        }
                    }
                    lambda *= 10.0;
                }
                if !improved {
                    break;
                }
            }
        }
        Some(Fit { a, st: st.with_params(&p), cost: c, m })
    }

    /// The centroid's velocity along the finger's tangent `T` at `u`, `v_t`,
    /// of state `st`, the finger at `vf`: the contact point's velocity is
    /// `v + omega perp(r)`, `r` the contact point from the centroid.
    fn v_t(&self, st: &State, vf: Vec2) -> f64 {
        let tan = self.tangent(st.u);
        let turn = self.lever(st).map_or(0.0, |r| st.omega * tan.dot(&crate::perp(r)));
        st.slip + tan.dot(&vf) - turn
    }

    /// `initial_estimate`'s `(omega, v_t)` as `(omega, slip)` on the contact
    /// `c` at `u` (flush, `omega` is 0).
    fn given_slip(&self, a: usize, c: Contact, u: f64) -> Option<(f64, f64)> {
        let (_, w, v_t) = self.spec.estimate?;
        let (_, vf, _) = self.spec.motion.at(self.tl.t[a]);
        let tan = self.tangent(u);
        let rel = v_t - tan.dot(&vf);
        let st = State { c, u, omega: w, slip: 0.0 };
        Some(match self.lever(&st) {
            None => (0.0, rel),
            Some(r) => (w, rel + w * tan.dot(&crate::perp(r))),
        })
    }

    /// The seeds at index `a` (a reading) on the features `allowed` (corners
    /// `k` as positions `2k`, edges `e` as `2e + 1`, an ellipse's boundary
    /// as 1): every allowed corner's orientations (on a known edge, only its
    /// half of the range on that edge's side), each edge flush (a line
    /// finger) or at [`SEED_S`] points along it (a curved finger), and
    /// [`SEED_S_ELLIPSE`] points around half an ellipse (and
    /// `initial_estimate`'s `s` where it lies), each with every velocity
    /// `(omega, slip)`.
    fn seeds(&self, a: usize, velocities: &[(f64, f64)], allowed: &dyn Fn(usize) -> bool, start: bool) -> Vec<State> {
        let n = self.n_corners();
        let u = self.tl.u[a];
        let mut out = Vec::new();
        for k in 0..n {
            if !allowed(2 * k) {
                continue;
            }
            let Some((lo, hi)) = self.corner_range(k, u) else { continue };
            // On a known edge e: corner e on its edge-e side (near lo),
            // corner e + 1 on its edge-e side (near hi).
            let (lo, hi, count) = match self.spec.edge {
                Some(e) if start && k == e => (lo, 0.5 * (lo + hi), SEED_THETAS / 2),
                Some(e) if start && k == (e + 1) % n => (0.5 * (lo + hi), hi, SEED_THETAS / 2),
                _ => (lo, hi, SEED_THETAS),
            };
            for j in 0..count {
                let theta = lo + (hi - lo) * (j as f64 + 0.5) / count as f64;
                let mut vel = velocities.to_vec();
                if let Some(w) = self.given_slip(a, Contact::Vertex { k, theta }, u).filter(|_| start) {
                    vel.insert(0, w);
                }
                for &(omega, slip) in &vel {
                    out.push(State { c: Contact::Vertex { k, theta }, u, omega, slip });
                }
            }
        }
        let given_s = self.spec.estimate.map(|x| x.0).filter(|x| x.is_finite() && start);
        if self.poly.is_none() {
            if allowed(1) {
                let tau = std::f64::consts::PI;
                let spread = (0..SEED_S_ELLIPSE).map(|j| tau * j as f64 / SEED_S_ELLIPSE as f64);
                for s in given_s.into_iter().chain(spread) {
                    out.extend(self.point_seeds(a, 0, s, u, velocities, start));
                }
            }
            return out;
        }
        let poly = self.poly();
        for e in 0..n {
            if !allowed(2 * e + 1) {
                continue;
            }
            if self.line.is_none() {
                let ed = &poly.edges[e];
                let inside = given_s.filter(|&s| s > ed.s_lo && s < ed.s_hi);
                let spread = (0..SEED_S).map(|j| ed.s_lo + (ed.s_hi - ed.s_lo) * (j as f64 + 0.5) / SEED_S as f64);
                for s in inside.into_iter().chain(spread) {
                    out.extend(self.point_seeds(a, e, s, u, velocities, start));
                }
                continue;
            }
            // The segment's centre such that the reading is the centre of
            // pressure of an object translating flush: the support's
            // friction acts at the centroid, so the moments about it of
            // the finger's normal force N (at the centre of pressure) and
            // its friction T (along the line, at the edge's height h)
            // cancel: the centre of pressure lies T/N h from the
            // centroid's place, |T/N| <= mu_c (0 and both cone edges).
            let mid = (poly.vertices[e] + poly.vertices[(e + 1) % n]) * 0.5;
            let uc = u + self.tangent(u).dot(&rotate(self.flush_theta(e, u), mid));
            let off = self.spec.contact_friction * poly.edges[e].h;
            let offsets: &[f64] = if off > 0.0 { &[0.0, 1.0, -1.0] } else { &[0.0] };
            let mut vel = velocities.to_vec();
            if let Some(w) = self.given_slip(a, Contact::Flush { e }, u).filter(|_| start) {
                vel.insert(0, w);
            }
            for &k in offsets {
                for &(_, slip) in &vel {
                    out.push(State { c: Contact::Flush { e }, u: uc + k * off, omega: 0.0, slip });
                }
            }
        }
        out
    }

    /// The seeds on a point contact at `s` of edge `e` (0: the ellipse) at
    /// the reading `u`, one per velocity (`initial_estimate`'s first).
    fn point_seeds(&self, a: usize, e: usize, s: f64, u: f64, velocities: &[(f64, f64)], start: bool) -> Vec<State> {
        let c = Contact::Point { e, s };
        let mut vel = velocities.to_vec();
        if let Some(w) = self.given_slip(a, c, u).filter(|_| start) {
            vel.insert(0, w);
        }
        vel.iter().map(|&(omega, slip)| State { c, u, omega, slip }).collect()
    }

    /// The bank at index `a` over the instants `a..=b`: every seed
    /// simulated, the best [`SEED_FIT`] fitted, the best fit (ties: the
    /// first seed).
    fn bank(
        &self,
        a: usize,
        b: usize,
        velocities: &[(f64, f64)],
        allowed: &dyn Fn(usize) -> bool,
        start: bool,
    ) -> Option<Fit> {
        self.bank_all(a, b, velocities, allowed, start).map(|x| x.0)
    }

    /// [`Mhe::bank`]'s choice and every fit it made.
    fn bank_all(
        &self,
        a: usize,
        b: usize,
        velocities: &[(f64, f64)],
        allowed: &dyn Fn(usize) -> bool,
        start: bool,
    ) -> Option<(Fit, Vec<Fit>)> {
        let seeds = self.seeds(a, velocities, allowed, start);
        let score = |st: &State| self.cost(a, st, b).unwrap_or(f64::INFINITY);
        let costs: Vec<f64> =
            if self.spec.parallel { seeds.par_iter().map(score).collect() } else { seeds.iter().map(score).collect() };
        let mut order: Vec<usize> = (0..seeds.len()).filter(|&i| costs[i].is_finite()).collect();
        order.sort_by(|&x, &y| costs[x].total_cmp(&costs[y]).then(x.cmp(&y)));
        // The best SEED_FIT, and the best corner and other (flush or point)
        // seeds among them (a corner sliding without turning explains a
        // flush slide for a while: each kind gets its fit).
        let flush = |i: &usize| !matches!(seeds[*i].c, Contact::Vertex { .. });
        let best_flush = order.iter().copied().find(flush);
        let best_corner = order.iter().copied().find(|i| !flush(i));
        order.truncate(SEED_FIT);
        for b in [best_flush, best_corner].into_iter().flatten() {
            if !order.contains(&b) {
                order.push(b);
            }
        }
        let fit = |&i: &usize| self.fit(a, seeds[i], b);
        let fits: Vec<Option<Fit>> =
            if self.spec.parallel { order.par_iter().map(fit).collect() } else { order.iter().map(fit).collect() };
        let fits: Vec<Fit> = fits.into_iter().flatten().collect();
        let best = fits.iter().reduce(|x, y| if y.cost < x.cost { y } else { x })?;
        // A flush fit nearly as good is preferred to a corner: a corner that
        // slides without turning (its force through the centroid) or rolls
        // explains a flush push's readings, but it is a balance that lasts
        // only while nothing disturbs it.
        let flush = fits
            .iter()
            .filter(|f| matches!(f.st.c, Contact::Flush { .. }) && f.rms() <= best.rms() + FLUSH_SLACK)
            .reduce(|x, y| if y.cost < x.cost { y } else { x });
        let chosen = flush.unwrap_or(best).clone();
        Some((chosen, fits))
    }

    /// A state's pose at its start, the finger's centre at the origin: the
    /// centroid and the orientation.
    fn pose(&self, st: &State) -> (Vec2, f64) {
        let f = &self.spec.finger;
        let at = f.local(f.param_from_u(st.u)).p;
        match st.c {
            Contact::Vertex { k, theta } => (at - rotate(theta, self.poly().vertices[k]), theta),
            Contact::Flush { e } => {
                let poly = self.poly();
                let mid = (poly.vertices[e] + poly.vertices[(e + 1) % poly.vertices.len()]) * 0.5;
                let theta = self.flush_theta(e, st.u);
                (at - rotate(theta, mid), theta)
            }
            Contact::Point { e, s } => {
                let (theta, r) = self.point_pose(e, s, st.u);
                (at - r, theta)
            }
        }
    }

    /// Whether two states' poses differ by [`RIVAL_APART`] (an ellipse
    /// turned by pi is the same pose).
    fn apart(&self, x: &State, y: &State) -> bool {
        let ((p, a), (q, b)) = (self.pose(x), self.pose(y));
        let d = wrap_angle(a - b).abs();
        let d = if self.poly.is_none() { d.min(std::f64::consts::PI - d) } else { d };
        (p - q).norm() > RIVAL_APART || d > RIVAL_APART_THETA
    }

    /// The state at sample `m` of `tr` (started at index `a`) in the fit's
    /// parameters; `None` without contact there.
    fn state_of(&self, tr: &Trajectory, a: usize, m: usize) -> Option<State> {
        let v = Vec2::new(tr.vx[m], tr.vy[m]);
        let (_, vf, _) = self.spec.motion.at(self.tl.t[a + m]);
        if self.line.is_none() && tr.second_feature[m] != Feature::None {
            // (a curved finger touching at two places: no single-contact
            // start there)
            return None;
        }
        let tan = self.tangent(tr.u[m]);
        let rel = tan.dot(&(v - vf));
        match tr.feature[m] {
            Feature::Vertex(k) => {
                let theta = tr.theta[m];
                let slip = rel + tr.omega[m] * tan.dot(&crate::perp(rotate(theta, self.poly().vertices[k])));
                Some(State { c: Contact::Vertex { k, theta }, u: tr.u[m], omega: tr.omega[m], slip })
            }
            Feature::Flush(e) => {
                let poly = self.poly();
                let n = self.n_corners();
                let mid = (poly.vertices[e] + poly.vertices[(e + 1) % n]) * 0.5;
                let c = Vec2::new(tr.x[m], tr.y[m]) + rotate(tr.theta[m], mid);
                let uc = tan.dot(&(c - Vec2::new(tr.finger_x[m], tr.finger_y[m])));
                Some(State { c: Contact::Flush { e }, u: uc, omega: 0.0, slip: rel })
            }
            Feature::Edge(e) if self.line.is_none() || self.poly.is_none() => {
                let s = tr.s[m];
                let r = rotate(tr.theta[m], self.obj.feature(e).ok()?.local(s).p);
                let slip = rel + tr.omega[m] * tan.dot(&crate::perp(r));
                Some(State { c: Contact::Point { e, s }, u: tr.u[m], omega: tr.omega[m], slip })
            }
            _ => None,
        }
    }

    /// The contact's arc length along the finger per unit of `u` at `u`
    /// (1 on a line; a disk's radius): turns the readings' rate into the
    /// contact's speed along the finger.
    fn arc_rate(&self, u: f64) -> f64 {
        let f = &self.spec.finger;
        let h = 1e-6;
        (f.local(f.param_from_u(u + h)).p - f.local(f.param_from_u(u - h)).p).norm() / (2.0 * h)
    }

    /// The velocities `(omega, slip)` of the seeds at index `a`: those
    /// given (the estimate's in a recovery), then an object not turning
    /// whose contact moves along the line as the readings do (`slip = u'`,
    /// the slope of a line fitted to the readings of the next
    /// [`SLOPE_SPAN`]), and one pushed along (`slip` 0).
    fn velocities(&self, a: usize, given: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = given.iter().copied().filter(|(w, x)| w.is_finite() && x.is_finite()).collect();
        if let Some(slope) = self.slope(a) {
            let rate = if self.line.is_some() { slope } else { slope * self.arc_rate(self.tl.u[a]) };
            v.push((0.0, rate));
        }
        v.push((0.0, 0.0));
        // (near-equal ones once)
        let mut out: Vec<(f64, f64)> = Vec::new();
        for x in v {
            if !out.iter().any(|y| (x.0 - y.0).abs() < 1e-3 && (x.1 - y.1).abs() < 1e-4) {
                out.push(x);
            }
        }
        out
    }

    /// The least-squares slope `u'` (m/s on a line, rad/s unwrapped on a
    /// curved finger) of the readings within [`SLOPE_SPAN`] after index `a`
    /// (at least 3).
    fn slope(&self, a: usize) -> Option<f64> {
        let tl = &self.tl;
        let pts: Vec<(f64, f64)> = (a..tl.len())
            .take_while(|&i| tl.t[i] - tl.t[a] <= SLOPE_SPAN)
            .filter(|&i| tl.reading[i].is_some())
            .map(|i| (tl.t[i], if self.line.is_some() { tl.u[i] } else { tl.u[a] + wrap_angle(tl.u[i] - tl.u[a]) }))
            .collect();
        if pts.len() < 3 {
            return None;
        }
        let m = pts.len() as f64;
        let (st, su) = pts.iter().fold((0.0, 0.0), |(x, y), p| (x + p.0, y + p.1));
        let (tm, um) = (st / m, su / m);
        let (num, den) = pts.iter().fold((0.0, 0.0), |(x, y), p| (x + (p.0 - tm) * (p.1 - um), y + (p.0 - tm).powi(2)));
        (den > 0.0).then(|| num / den).filter(|x| x.is_finite())
    }

    fn run(&self) -> Result<ObserveOutput> {
        let tl = &self.tl;
        let n = tl.len();
        let last = n - 1;
        let b0 = tl.index_at(self.horizon, 1);
        // The first horizon's bank: every corner and edge, or the known
        // edge and its corners (an ellipse's one boundary: all).
        let n_c = self.n_corners();
        let allowed = |q: usize| match self.spec.edge {
            Some(e) if n_c > 0 => q == 2 * e + 1 || q == 2 * e || q == (2 * e + 2) % (2 * n_c),
            _ => true,
        };
        let (fit, fits) = self.bank_all(0, b0, &self.velocities(0, &[]), &allowed, true).ok_or_else(|| {
            Error::Numerical("no start of the finger on the object simulates from the first reading".into())
        })?;
        // The rivals (none for a line on a polygon, whose estimator predates
        // them), best first.
        let mut starts = vec![fit];
        if !(self.line.is_some() && self.poly.is_some()) {
            let mut rest: Vec<&Fit> = fits.iter().collect();
            rest.sort_by(|x, y| x.cost.total_cmp(&y.cost));
            for f in rest {
                if starts.len() > RIVALS {
                    break;
                }
                if starts.iter().all(|g| self.apart(&g.st, &f.st)) {
                    starts.push(f.clone());
                }
            }
        }
        // The prediction from each track's fit, to `until`, re-simulated
        // further when needed.
        let reach = |x: f64| tl.index_at(x, 0);
        let mut tracks: Vec<Track> = starts
            .into_iter()
            .map(|fit| {
                let until = reach(tl.t[b0] + 2.0 * REFIT_EVERY).max(b0).max(fit.a + 1).min(last);
                let tr = self.simulate(fit.a, &fit.st, until);
                Track { fit, tr, until, last_recover: f64::NEG_INFINITY, score: 0.0, alive: true }
            })
            .collect();
        let mut cur = 0;
        let mut est: Vec<(Estimate, ObjectState, Feature)> = Vec::with_capacity(n);
        let mut next_refit = tl.t[b0] + REFIT_EVERY;
        let mut prev_theta: Option<f64> = None;
        for j in 0..n {
            let refit = j > b0 && tl.reading[j].is_some() && tl.t[j] >= next_refit - 1e-12;
            if refit {
                next_refit = tl.t[j] + REFIT_EVERY;
            }
            let step = |(q, k): (&mut Track, usize)| {
                if !q.alive {
                    return;
                }
                let rival = k != cur;
                if refit {
                    if let Some(f2) = self.refit(&q.fit, q.tr.as_ref(), j, &mut q.last_recover, rival) {
                        q.fit = f2;
                        q.until = q.fit.a;
                        q.tr = None;
                    }
                }
                // (a prediction that failed is not retried before the next
                // fit: the last estimate is held)
                if j > q.until {
                    q.until = reach(tl.t[j] + 2.0 * REFIT_EVERY).max(j).max(q.fit.a + 1).min(last);
                    q.tr = self.simulate(q.fit.a, &q.fit.st, q.until);
                }
                if j > 0 {
                    let dt = tl.t[j] - tl.t[j - 1];
                    q.score = q.score * (-dt / TRACK_MEMORY).exp() + self.misfit(q, j).powi(2);
                }
            };
            let nt = tracks.len();
            if self.spec.parallel && nt > 1 {
                tracks.par_iter_mut().zip(0..nt).for_each(step);
            } else {
                tracks.iter_mut().zip(0..nt).for_each(step);
            }
            if tracks.len() > 1 {
                // (ties: the lower index)
                let best = (0..tracks.len())
                    .filter(|&k| tracks[k].alive)
                    .min_by(|&x, &y| tracks[x].score.total_cmp(&tracks[y].score).then(x.cmp(&y)))
                    .unwrap_or(cur);
                let (sb, sc) = (tracks[best].score, tracks[cur].score);
                if best != cur && (sb < SWITCH * sc || sc - sb > SWITCH_GAP) {
                    cur = best;
                }
                let s0 = tracks[cur].score;
                for (k, q) in tracks.iter_mut().enumerate() {
                    let worse = q.score - s0;
                    if k != cur && q.alive && ((q.score > DROP * s0 && worse > SWITCH_GAP) || worse > DROP_GAP) {
                        q.alive = false;
                        q.tr = None;
                    }
                }
            }
            let q = &tracks[cur];
            let sample = q.tr.as_ref().map(|p| (p, j - q.fit.a));
            est.push(self.estimate_at(j, sample, &mut prev_theta, est.last().copied()));
        }
        // Only the readings are reported.
        let mut out_est = Vec::with_capacity(self.spec.readings.len());
        let mut states = Vec::with_capacity(self.spec.readings.len());
        let mut features = Vec::with_capacity(self.spec.readings.len());
        let mut gap_ok = true;
        let window_from = tl.t[last] - self.spec.window;
        for (i, (e, s, f)) in est.iter().enumerate() {
            if tl.reading[i].is_some() {
                out_est.push(*e);
                states.push(*s);
                features.push(*f);
            } else if tl.t[i] >= window_from && e.u.is_finite() {
                gap_ok = false;
            }
        }
        let converged = gap_ok && self.tracks(&out_est);
        let edge = features
            .iter()
            .find_map(|f| match f {
                Feature::Flush(e) | Feature::Edge(e) => Some(*e),
                _ => None,
            })
            .or(self.spec.edge)
            .or_else(|| features.iter().find_map(|f| if let Feature::Vertex(k) = f { Some(*k) } else { None }))
            .unwrap_or(0);
        Ok(ObserveOutput {
            edge,
            estimates: out_est,
            features,
            states,
            converged,
            hypotheses: Vec::new(),
            n_ill_conditioned: 0,
            n_steps: self.steps.load(Ordering::Relaxed),
        })
    }

    /// The refit at reading `j`: the state at the instant [`HORIZON`] back
    /// (the first in contact from there in the current prediction `tr`)
    /// fitted to the instants since; a bank there if it stays off.
    fn refit(&self, cur: &Fit, tr: Option<&Trajectory>, j: usize, last_recover: &mut f64, rival: bool) -> Option<Fit> {
        let tl = &self.tl;
        let a0 = tl.index_at(tl.t[j] - self.horizon, cur.a);
        let mut start = None;
        if let Some(tr) = tr {
            for a in a0..j {
                if a >= cur.a && a - cur.a < tr.len() {
                    if let Some(st) = self.state_of(tr, cur.a, a - cur.a) {
                        start = Some((a, st));
                        break;
                    }
                }
            }
        }
        let iterations = if rival { RIVAL_ITERATIONS } else { FIT_ITERATIONS };
        let fitted = start.and_then(|(a, st)| self.fit_n(a, st, j, iterations));
        if rival || fitted.as_ref().is_some_and(|f| f.rms() <= RECOVER_RMS) {
            return fitted;
        }
        if tl.t[j] - *last_recover < RECOVER_EVERY {
            return fitted;
        }
        *last_recover = tl.t[j];
        // The bank at the first reading of the window.
        let a = (a0..j).find(|&a| tl.reading[a].is_some())?;
        // (the estimate's velocities before and after its refit)
        let guess: Vec<(f64, f64)> = [start.map(|(_, st)| st), fitted.as_ref().map(|f| f.st)]
            .iter()
            .flatten()
            .map(|st| (st.omega, st.slip))
            .collect();
        let vel = self.velocities(a, &guess);
        // First the features next to the estimate's (corner k at 2k, edge
        // e at 2e + 1 around the outline): the readings of a flush slide
        // or a rolling contact are explained on every edge alike, and only
        // the estimate's history tells them apart; then all.
        let n2 = 2 * self.n_corners();
        let here = match start.map_or(cur.st.c, |(_, st)| st.c) {
            Contact::Vertex { k, .. } => 2 * k,
            Contact::Flush { e } | Contact::Point { e, .. } => 2 * e + 1,
        };
        let near = |q: usize| {
            // (an ellipse: its one boundary)
            if n2 == 0 {
                return true;
            }
            let d = (q + n2 - here) % n2;
            d.min(n2 - d) <= NEIGHBOURS
        };
        let mut again = self.bank(a, j, &vel, &near, false);
        if again.as_ref().is_none_or(|g| g.rms() > RECOVER_RMS) {
            let all = self.bank(a, j, &vel, &|_| true, false);
            again = match (again, all) {
                (Some(x), Some(y)) => Some(if y.rms() < x.rms() { y } else { x }),
                (x, y) => x.or(y),
            };
        }
        match (fitted, again) {
            (Some(f), Some(g)) => {
                // (per instant: the two windows may start apart)
                Some(if g.rms() < f.rms() { g } else { f })
            }
            (f, g) => f.or(g),
        }
    }

    /// The estimate at index `j` from the prediction's sample (or the last
    /// one held where the prediction ended); `theta` kept continuous.
    fn estimate_at(
        &self,
        j: usize,
        sample: Option<(&Trajectory, usize)>,
        prev_theta: &mut Option<f64>,
        last: Option<(Estimate, ObjectState, Feature)>,
    ) -> (Estimate, ObjectState, Feature) {
        let t = self.tl.t[j];
        let Some((tr, m)) = sample.filter(|(tr, m)| *m < tr.len()) else {
            let nan = Estimate { t, u: f64::NAN, s: f64::NAN, omega: f64::NAN, v_t: f64::NAN };
            return last.map_or((nan, ObjectState::default(), Feature::None), |(e, s, f)| (Estimate { t, ..e }, s, f));
        };
        let start = self.tl.t[j] - tr.t[m];
        let (pf, _, _) = self.spec.motion.at(start);
        let u = tr.u[m];
        let v = Vec2::new(tr.vx[m], tr.vy[m]);
        let v_t = if u.is_finite() { self.tangent(u).dot(&v) } else { f64::NAN };
        let mut theta = tr.theta[m];
        if let Some(p) = *prev_theta {
            theta += (2.0 * std::f64::consts::PI) * ((p - theta) / (2.0 * std::f64::consts::PI)).round();
        }
        *prev_theta = Some(theta);
        // (s on a point contact only: NaN on a corner, flush or off contact)
        let s_pt = if matches!(tr.feature[m], Feature::Edge(_)) { tr.s[m] } else { f64::NAN };
        let e = Estimate { t, u, s: s_pt, omega: tr.omega[m], v_t };
        let s = ObjectState { x: tr.x[m] + pf.x, y: tr.y[m] + pf.y, theta, vx: v.x, vy: v.y, omega: tr.omega[m] };
        (e, s, tr.feature[m])
    }

    /// A track's misfit (in `track_tol`) at index `j`: its prediction's
    /// against the reading, [`GAP_PENALTY`] where they disagree on contact
    /// or the prediction failed.
    fn misfit(&self, q: &Track, j: usize) -> f64 {
        let p = match &q.tr {
            Some(tr) if j >= q.fit.a && j - q.fit.a < tr.len() => tr.u[j - q.fit.a],
            _ => return GAP_PENALTY,
        };
        match (self.tl.reading[j].is_some(), p.is_finite()) {
            (true, true) => self.diff(p, self.tl.u[j]) / self.tol,
            (false, false) => 0.0,
            _ => GAP_PENALTY,
        }
    }

    /// Converged: the estimate's `u` within `track_tol` of every reading of
    /// the final `window` (at least two).
    fn tracks(&self, est: &[Estimate]) -> bool {
        let (t, u) = (self.spec.readings.t(), self.spec.readings.u());
        let n = t.len();
        let i0 = t.partition_point(|&x| x < t[n - 1] - self.spec.window);
        i0 + 2 <= n && (i0..n).all(|i| self.diff(est[i].u, u[i]).abs() <= self.tol)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::Value;
    use crate::observe::problem::ObserveProblem;

    /// `examples/flat_pusher_box.json`: a 6 x 4 cm box on its corner 0,
    /// tilted by 0.35 rad, pushed from rest by a flat pusher (normal +y)
    /// accelerating at 0.3 m/s^2; it turns and lands flush on edge 0 at
    /// 0.33 s. `mu_c` and the finger's motion are set per test.
    const BOX: &str = r#"{"finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "vertices": [[-0.03, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]], "mass": 0.2},
        "support_friction": 0.3, "contact_friction": 0.2, "gravity": 9.81,
        "contact": {"vertex": 0, "u": 0.0, "theta": 0.35},
        "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.3]}],
        "duration": 1.0, "sample_rate": 1000}"#;

    /// The true push of `scenario` (with `extra` keys replaced) and the
    /// observe problem of its readings (`valid: false` without contact),
    /// `contact` and `observer` given as JSON (or null).
    fn push(extra: &str, contact: &str, observer: &str) -> (Trajectory, Value) {
        let (tr, p) = push_json(extra, contact, observer);
        (tr, Value::from(&p))
    }

    fn push_json(extra: &str, contact: &str, observer: &str) -> (Trajectory, serde_json::Value) {
        push_json_on(BOX, extra, contact, observer)
    }

    fn push_json_on(base: &str, extra: &str, contact: &str, observer: &str) -> (Trajectory, serde_json::Value) {
        let mut v: serde_json::Value = serde_json::from_str(base).unwrap();
        let e: serde_json::Value = serde_json::from_str(extra).unwrap();
        for (k, x) in e.as_object().unwrap() {
            v[k] = x.clone();
        }
        let sc = Scenario::from_json_str(&v.to_string()).unwrap();
        let tr = crate::simulate::simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        let mut p = v.clone();
        let m = p.as_object_mut().unwrap();
        for k in ["contact", "duration", "sample_rate"] {
            m.remove(k);
        }
        let valid: Vec<bool> = tr.u.iter().map(|x| x.is_finite()).collect();
        let u: Vec<f64> = tr.u.iter().map(|x| if x.is_finite() { *x } else { 0.0 }).collect();
        m.insert("readings".into(), serde_json::json!({"t": tr.t, "u": u, "valid": valid}));
        for (k, x) in [("contact", contact), ("observer", observer)] {
            let x: serde_json::Value = serde_json::from_str(x).unwrap();
            if !x.is_null() {
                m.insert(k.into(), x);
            }
        }
        (tr, p)
    }

    /// The worst world-pose error `(m, rad)` over the last 0.2 s of the
    /// readings, a box's twin (turned by pi) counted as the same pose.
    fn worst_late(tr: &Trajectory, out: &ObserveOutput) -> (f64, f64) {
        let t_end = out.estimates.last().unwrap().t;
        let mut worst = (0.0f64, 0.0f64);
        for (e, st) in out.estimates.iter().zip(&out.states).filter(|(e, _)| e.t >= t_end - 0.2) {
            let i = tr.t.partition_point(|&x| x < e.t - 1e-9);
            let dp = (st.x - tr.x[i]).hypot(st.y - tr.y[i]);
            let d = wrap_angle(st.theta - tr.theta[i]).abs();
            worst = (worst.0.max(dp), worst.1.max(d.min(std::f64::consts::PI - d)));
        }
        worst
    }

    fn observe(p: &Value) -> ObserveOutput {
        ObserveProblem::from_value(p).unwrap().observe().unwrap()
    }

    #[test]
    fn a_box_from_a_tilted_corner_lands_flush_and_ends_within_a_millimetre_and_a_degree() {
        for mu_c in [0.0, 0.2] {
            let (tr, p) = push(&format!(r#"{{"contact_friction": {mu_c}}}"#), "null", "null");
            let kinds: Vec<_> = tr.events.iter().map(|e| e.kind.as_str()).collect();
            assert_eq!(kinds[0], "flush", "{kinds:?}");
            let out = observe(&p);
            assert!(out.converged);
            // On the corner first, flush at the end (edge 0, or edge 2 of the
            // twin turned by pi: the readings cannot tell them apart).
            assert!(matches!(out.features[0], Feature::Vertex(0 | 2)), "{:?}", out.features[0]);
            assert!(matches!(out.features.last(), Some(Feature::Flush(0 | 2))), "{:?}", out.features.last());
            assert!(out.estimates.iter().all(|e| e.s.is_nan()));
            let (dp, dth) = worst_late(&tr, &out);
            assert!(dp < 1e-3 && dth < 1f64.to_radians(), "mu_c {mu_c}: {dp} m, {dth} rad");
        }
    }

    #[test]
    fn an_estimate_started_off_is_pulled_onto_the_readings() {
        // The same push told a known edge 1 (wrong: the box lies on edge 0)
        // starts off; the refits re-seed it onto the readings.
        let (tr, p) = push("{}", r#"{"edge": 1}"#, "null");
        let out = observe(&p);
        let (dp, dth) = worst_late(&tr, &out);
        assert!(dp < 1e-3 && dth < 1f64.to_radians(), "{dp} m, {dth} rad");
    }

    #[test]
    fn a_push_with_lost_and_regained_contact_is_followed_through_the_gap() {
        // The finger brakes at 0.4 s: the box slides on alone (contact
        // break), and the finger catches it again at 0.58 s.
        let motion = r#"{"support_friction": 0.1, "contact": {"vertex": 0, "u": 0.0, "theta": 0.3},
            "finger_motion": [{"duration": 0.4, "acceleration": [0.0, 0.5]}, {"duration": 0.1, "acceleration": [0.0, -1.5]},
                              {"duration": 0.6, "acceleration": [0.0, 1.0]}]}"#;
        let (tr, p) = push(motion, "null", "null");
        let kinds: Vec<_> = tr.events.iter().map(|e| e.kind.as_str()).collect();
        assert!(kinds.contains(&"contact_break") && kinds.contains(&"contact"), "{kinds:?}");
        let t_break = tr.events.iter().find(|e| e.kind.as_str() == "contact_break").unwrap().t;
        let t_back = tr.events.iter().find(|e| e.kind.as_str() == "contact").unwrap().t;
        let out = observe(&p);
        // No readings inside the gap; the estimate on either side of it
        // holds the pose.
        assert!(out.estimates.iter().all(|e| e.t <= t_break + 1e-3 || e.t >= t_back - 1e-3));
        let (dp, dth) = worst_late(&tr, &out);
        assert!(out.converged && dp < 1e-3 && dth < 1f64.to_radians(), "{dp} m, {dth} rad");
        // Just after the contact is regained, within 1 mm too.
        let k = out.estimates.iter().position(|e| e.t >= t_back).unwrap();
        let i = tr.t.partition_point(|&x| x < out.estimates[k].t - 1e-9);
        let dp = (out.states[k].x - tr.x[i]).hypot(out.states[k].y - tr.y[i]);
        assert!(dp < 1e-3, "after the gap: {dp} m");
        // The gap's instants are evidence: a prediction in contact there
        // misses them by GAP_PENALTY.
        let problem = ObserveProblem::from_value(&p).unwrap();
        let tl = Timeline::new(&problem.spec);
        assert!(tl.reading.iter().any(|r| r.is_none()));
    }

    #[test]
    fn the_fit_pulls_a_perturbed_corner_state_to_the_truth() {
        let (tr, p) = push("{}", "null", "null");
        let problem = ObserveProblem::from_value(&p).unwrap();
        let f = Mhe::new(&problem.spec).unwrap();
        assert_eq!(f.horizon, HORIZON);
        // The truth at 0.1 s (on corner 0), perturbed by 20 mrad and 0.2 rad/s.
        let a = 100;
        let truth = f.state_of(&tr, 0, a).unwrap();
        let Contact::Vertex { k: 0, theta } = truth.c else { panic!("{truth:?}") };
        let off = State { c: Contact::Vertex { k: 0, theta: theta + 0.02 }, omega: truth.omega + 0.2, ..truth };
        let b = tl_index(&f, 0.25);
        let c0 = f.cost(a, &off, b).unwrap();
        let fit = f.fit(a, off, b).unwrap();
        let Contact::Vertex { theta: th1, .. } = fit.st.c else { panic!() };
        assert!(fit.cost < 1e-6 * c0, "cost {c0} -> {}", fit.cost);
        // (20 mrad -> 0.03 mrad, 0.2 -> 0.005 rad/s: the fit stops at an RMS
        // misfit of FIT_DONE track_tol, 2e-7 m)
        assert!(
            wrap_angle(th1 - theta).abs() < 1e-4 && (fit.st.omega - truth.omega).abs() < 1e-2,
            "{:?} vs {truth:?}",
            fit.st
        );
        // The truth itself explains the readings to the simulator's
        // accuracy (restarted from a sample: 1e-8 track_tol).
        let r = f.fit(a, truth, b).unwrap();
        assert!(r.rms() < 1e-6 && r.st == truth, "{r:?}");
    }

    fn tl_index(f: &Mhe, t: f64) -> usize {
        f.tl.index_at(t, 0)
    }

    #[test]
    fn same_inputs_same_numbers_serial_or_parallel() {
        let (_, p) = push(r#"{"contact_friction": 0.0}"#, "null", r#"{"parallel": true}"#);
        let (_, q) = push(r#"{"contact_friction": 0.0}"#, "null", r#"{"parallel": false}"#);
        let (a, b, c) = (observe(&p), observe(&p), observe(&q));
        // (NaN != NaN: compare the bits)
        let bits = |o: &ObserveOutput| {
            let e: Vec<[u64; 5]> =
                o.estimates.iter().map(|e| [e.t, e.u, e.s, e.omega, e.v_t].map(f64::to_bits)).collect();
            let s: Vec<[u64; 6]> =
                o.states.iter().map(|s| [s.x, s.y, s.theta, s.vx, s.vy, s.omega].map(f64::to_bits)).collect();
            (e, s, o.features.clone(), o.converged, o.edge, o.n_steps)
        };
        assert!(bits(&a) == bits(&b), "two runs differ");
        assert!(bits(&a) == bits(&c), "serial and parallel differ");
    }

    #[test]
    fn bad_problems_name_the_field() {
        let (_, pj) = push_json("{}", "null", "null");
        let p = Value::from(&pj);
        let with = |k: &str, x: &str| {
            let mut v = pj.clone();
            v[k] = serde_json::from_str(x).unwrap();
            match ObserveProblem::from_value(&Value::from(&v)).and_then(|p| p.observe()) {
                Err(Error::Invalid { field, .. }) => field,
                other => panic!("{k}: {x}: expected an input error, got {:?}", other.map(|o| o.converged)),
            }
        };
        assert_eq!(with("contact", r#"{"edge": 4}"#), "contact.edge");
        assert_eq!(with("contact", r#"{"vertex": 0}"#), "contact.vertex");
        assert_eq!(with("initial_estimate", r#"{"s": 0.0}"#), "initial_estimate.s");
        assert_eq!(with("observer", r#"{"measurement": "force_direction"}"#), "observer.measurement");
        assert_eq!(with("observer", r#"{"track_tol": 0}"#), "observer.track_tol");
        assert_eq!(with("readings", r#"{"t": [0.0], "u": [0.0]}"#), "readings");
        // A stream follows one edge of a disk finger: refused.
        let s = ObserveProblem::for_stream(&p, Some(&Value::Num(0.0)), None, None).and_then(|p| p.stream().map(|_| ()));
        assert!(matches!(&s, Err(Error::Invalid { field, .. }) if field == "finger.type"), "{s:?}");
    }

    #[test]
    fn the_line_default_tolerance_is_a_length() {
        let (_, p) = push("{}", "null", "null");
        let s = ObserveProblem::from_value(&p).unwrap().spec;
        assert_eq!(s.track_tol, crate::observe::problem::TRACK_TOL * crate::observe::problem::LINE_SCALE);
    }

    /// An ellipse finger (2 x 0.8 cm half-axes) on the box, pushed along +y.
    const ELLIPSE_ON_BOX: &str = r#"{"finger": {"type": "ellipse", "a": 0.02, "b": 0.008, "angle": 0.0},
        "object": {"type": "polygon", "vertices": [[-0.03, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.03, 0.02]], "mass": 0.2},
        "support_friction": 0.3, "contact_friction": 0.0, "gravity": 9.81,
        "contact": {"vertex": 0, "u": 1.5707963267948966, "theta": 0.35},
        "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 1.0, "acceleration": [0.0, 0.3]}],
        "duration": 1.0, "sample_rate": 1000}"#;

    /// A disk finger on a 4 x 2.5 cm ellipse; finger and contact set per
    /// test.
    const ON_ELLIPSE: &str = r#"{"finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "ellipse", "a": 0.04, "b": 0.025, "mass": 0.1},
        "support_friction": 0.2, "contact_friction": 0.0, "gravity": 9.81,
        "contact": {"s": -2.0, "u": 1.5707963267948966},
        "finger_velocity": [0.0, 0.0],
        "finger_motion": [{"duration": 0.5, "acceleration": [0.1, 0.4]}, {"duration": 0.6, "acceleration": [-0.2, 0.3]}],
        "duration": 1.0, "sample_rate": 1000}"#;

    fn kinds(tr: &Trajectory) -> Vec<&str> {
        tr.events.iter().map(|e| e.kind.as_str()).collect()
    }

    #[test]
    fn an_ellipse_finger_on_a_box_is_followed_from_a_corner_onto_an_edge() {
        for mu_c in [0.0, 0.2] {
            let (tr, p) = push_json_on(ELLIPSE_ON_BOX, &format!(r#"{{"contact_friction": {mu_c}}}"#), "null", "null");
            assert_eq!(kinds(&tr)[0], "edge", "{:?}", kinds(&tr));
            let out = observe(&Value::from(&p));
            let (dp, dth) = worst_late(&tr, &out);
            assert!(out.converged && dp < 1e-3 && dth < 1f64.to_radians(), "mu_c {mu_c}: {dp} m, {dth} rad");
            // A corner first, a point of an edge (s real) after the landing.
            assert!(matches!(out.features[0], Feature::Vertex(_)), "{:?}", out.features[0]);
            assert!(out.estimates[0].s.is_nan());
            let k = out.features.iter().position(|f| matches!(f, Feature::Edge(_))).expect("an edge contact");
            assert!(out.estimates[k..]
                .iter()
                .zip(&out.features[k..])
                .all(|(e, f)| { !matches!(f, Feature::Edge(_)) || e.s.is_finite() }));
            // u is an angle: the default tolerance is the disk GHO's.
            let spec = ObserveProblem::from_value(&Value::from(&p)).unwrap().spec;
            assert_eq!(spec.track_tol, crate::observe::problem::TRACK_TOL);
        }
    }

    #[test]
    fn an_ellipse_finger_told_the_edge_starts_on_it_at_a_point() {
        // A point start on edge 0, the edge given.
        let extra = r#"{"contact": {"edge": 0, "s": 0.01, "u": 1.5707963267948966}}"#;
        let (tr, p) = push_json_on(ELLIPSE_ON_BOX, extra, r#"{"edge": 0}"#, "null");
        let out = observe(&Value::from(&p));
        assert_eq!(out.features[0], Feature::Edge(0));
        let (dp, dth) = worst_late(&tr, &out);
        assert!(out.converged && dp < 1e-3 && dth < 1f64.to_radians(), "{dp} m, {dth} rad");
        // (s: the contact's place on the edge, real; the truth's at the end)
        let (e, n) = (out.estimates.last().unwrap(), tr.len() - 1);
        assert!(tr.feature[n] == Feature::Edge(0) && (e.s - tr.s[n]).abs() < 1e-3, "s {} vs {}", e.s, tr.s[n]);
    }

    /// The fingers on the ellipse: a disk, an ellipse at an angle, a line.
    const FINGERS: [&str; 3] = [
        r#"{"type": "disk", "radius": 0.01}"#,
        r#"{"type": "ellipse", "a": 0.015, "b": 0.006, "angle": 0.4}"#,
        r#"{"type": "line", "normal": [0.0, 1.0]}"#,
    ];

    #[test]
    fn every_finger_on_an_ellipse_ends_within_a_millimetre_and_a_degree() {
        for (i, f) in FINGERS.iter().enumerate() {
            let u = if i == 2 { "0.003" } else { "1.5707963267948966" };
            let extra = format!(r#"{{"finger": {f}, "contact": {{"s": -2.0, "u": {u}}}, "contact_friction": 0.2}}"#);
            let (tr, p) = push_json_on(ON_ELLIPSE, &extra, "null", "null");
            let out = observe(&Value::from(&p));
            let (dp, dth) = worst_late(&tr, &out);
            assert!(out.converged && dp < 1e-3 && dth < 1f64.to_radians(), "{f}: {dp} m, {dth} rad");
            // A point of the ellipse throughout, s real.
            assert!(out.features.iter().all(|f| *f == Feature::Edge(0)));
            assert!(out.estimates.iter().all(|e| e.s.is_finite() && e.u.is_finite()));
        }
    }

    #[test]
    fn a_curved_finger_on_an_ellipse_is_followed_through_lost_and_regained_contact() {
        // The disk brakes at 0.4 s; the ellipse slides on alone and is
        // caught again.
        let extra = r#"{"support_friction": 0.1, "contact": {"s": -1.8, "u": 1.5707963267948966},
            "finger_motion": [{"duration": 0.4, "acceleration": [0.0, 0.5]}, {"duration": 0.1, "acceleration": [0.0, -1.5]},
                              {"duration": 0.6, "acceleration": [0.0, 1.0]}]}"#;
        let (tr, p) = push_json_on(ON_ELLIPSE, extra, "null", "null");
        let k = kinds(&tr);
        assert!(k.contains(&"contact_break") && k.contains(&"contact"), "{k:?}");
        let t_back = tr.events.iter().find(|e| e.kind.as_str() == "contact").unwrap().t;
        let out = observe(&Value::from(&p));
        let (dp, dth) = worst_late(&tr, &out);
        assert!(out.converged && dp < 1e-3 && dth < 1f64.to_radians(), "{dp} m, {dth} rad");
        let j = out.estimates.iter().position(|e| e.t >= t_back).unwrap();
        let i = tr.t.partition_point(|&x| x < out.estimates[j].t - 1e-9);
        let dp = (out.states[j].x - tr.x[i]).hypot(out.states[j].y - tr.y[i]);
        assert!(dp < 1e-3, "after the gap: {dp} m");
    }

    #[test]
    fn curved_pairs_same_numbers_serial_or_parallel_and_bad_input_names_the_field() {
        let extra = format!(r#"{{"finger": {}, "sample_rate": 400}}"#, FINGERS[1]);
        let (_, pj) = push_json_on(ON_ELLIPSE, &extra, "null", "null");
        let mut q = pj.clone();
        q["observer"] = serde_json::json!({"parallel": false});
        let (a, b) = (observe(&Value::from(&pj)), observe(&Value::from(&q)));
        let bits = |o: &ObserveOutput| {
            let e: Vec<[u64; 5]> =
                o.estimates.iter().map(|e| [e.t, e.u, e.s, e.omega, e.v_t].map(f64::to_bits)).collect();
            let s: Vec<[u64; 3]> = o.states.iter().map(|s| [s.x, s.y, s.theta].map(f64::to_bits)).collect();
            (e, s, o.features.clone(), o.n_steps)
        };
        assert!(bits(&a) == bits(&b), "serial and parallel differ");
        let with = |k: &str, x: &str| {
            let mut v = pj.clone();
            v[k] = serde_json::from_str(x).unwrap();
            match ObserveProblem::from_value(&Value::from(&v)).and_then(|p| p.observe()) {
                Err(Error::Invalid { field, .. }) => field,
                other => panic!("{k}: {x}: expected an input error, got {:?}", other.map(|o| o.converged)),
            }
        };
        assert_eq!(with("contact", r#"{"edge": 1}"#), "contact.edge");
        assert_eq!(with("observer", r#"{"measurement": "force_direction"}"#), "observer.measurement");
        assert_eq!(with("initial_estimate", r#"{"s": "a"}"#), "initial_estimate.s");
        // initial_estimate's s is a point contact's: taken.
        let mut v = pj.clone();
        v["initial_estimate"] = serde_json::json!({"s": 1.0, "omega": 0.0});
        assert!(ObserveProblem::from_value(&Value::from(&v)).unwrap().spec.estimate.unwrap().0 == 1.0);
        // The stream follows a disk on a polygon only.
        let p = Value::from(&pj);
        let s = ObserveProblem::for_stream(&p, Some(&Value::Num(0.0)), None, None).and_then(|p| p.stream().map(|_| ()));
        assert!(
            matches!(&s, Err(Error::Invalid { field, message }) if field == "finger.type" && message.contains("observe"))
        );
        let mut d = pj.clone();
        d["finger"] = serde_json::from_str(FINGERS[0]).unwrap();
        let s = ObserveProblem::for_stream(&Value::from(&d), None, None, None).and_then(|p| p.stream().map(|_| ()));
        assert!(matches!(&s, Err(Error::Invalid { field, .. }) if field == "object.type"), "{s:?}");
    }
}
