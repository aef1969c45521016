//! The observer through corners and lost contact (beyond the paper): a
//! switching model driven by the simulator's event rules.
//!
//! On an edge the GHO bank corrects as in [`super::batch`]. When its
//! estimate of `s` leaves the edge (the contact has reached a corner: `s`
//! past the edge's end is the corner itself), or the readings stop for a
//! while (readings flagged invalid: the contact may be lost), the estimate
//! at that reading becomes the initial state of the simulator's push: a
//! corner fixed on the object moving on the finger (the configuration `(u,
//! theta)`, the velocity `(omega, v_t)`), or the edge contact across the
//! gap, under the finger's known motion. The simulator's events decide
//! what follows: the corner handing over to the next edge, the contact
//! breaking (free sliding under support friction), the finger catching the
//! object again. The hand-over state is first fitted to the next readings
//! through the simulator ([`FIT_HORIZON`]): off the edge `u` is still the
//! model's output. While no edge touches, the estimate is that prediction;
//! with an edge in contact again, the prediction is followed until it
//! drifts from the readings ([`FOLLOW`]), and a new bank starts on that
//! edge from the predicted `(s, omega, v_t)` (its first member) and
//! corrects from there. A run that does not converge is run again with a
//! recovery: where a stretch had not converged, a small bank of starts over
//! the neighbouring features is fitted to the readings through the
//! simulator, and the one that follows them longest taken.

use super::batch::{converged, known, ObserveOutput, ObserveSpec};
use super::gho::{Estimate, Gho, GhoConfig};
use super::model::{ObjectState, ObserverModel};
use super::problem::TRACK_TOL;
use crate::geometry::finger::wrap_angle;
use crate::geometry::ObjectShape;
use crate::mechanics::{initial_state, ContactStart, FingerMotion, Pusher};
use crate::scenario::{default_method, ContactSpec, DynamicsPath, Scenario, StartFeature};
use crate::simulate::{simulate_at, Feature, Mode, Trajectory};
use crate::{Result, Vec2};

/// A gap between readings longer than this many times their median spacing
/// is a stretch without contact readings: the estimate crosses it open loop.
pub const GAP_FACTOR: f64 = 3.0;
/// A bank started from a prediction (after a corner or a gap) ignores its
/// estimate leaving the edge for this long (s): it starts at the edge's end.
pub const RESTART_GATE: f64 = 0.05;
/// A proposed hand-over to the simulator is taken when its prediction
/// explains the readings over the next this many seconds, to
/// [`VERIFY_FACTOR`] `track_tol`: a bank that has not converged yet
/// proposes false ones (centimetres off, soon radians off in `u`), while a
/// prediction from a nearly converged one (1e-3 rad off in `theta`) may
/// drift a few `track_tol` before the next edge's bank corrects it.
pub const VERIFY: f64 = 0.1;
pub const VERIFY_FACTOR: f64 = 10.0;
/// With stated noise `track_tol` is widened to 4 sigma, and 10 of it
/// accepts nearly any proposal: there the prediction must explain the next
/// [`VERIFY`] s to an RMS misfit of this many `track_tol` (2 sigma; a right
/// one's is about sigma). Noise study, 0.5 degree, 200 a row: 89.5 ->
/// 90.4% (0.35 the same, 0.75 90.2%).
pub const NOISY_VERIFY_RMS: f64 = 0.5;
/// Stated noise (a widened `track_tol`): the bank's closed-loop estimate,
/// converged, still wanders with the noise (millimetres in `s` where `d chi`
/// is poorly conditioned, often late in a push), while the simulator's
/// open-loop prediction from it does not. So every [`HOLD_EVERY`] s (after
/// [`STRICT`] on the first edge) the edge stretch proposes to hold its
/// estimate: the prediction from it is taken when it explains the next
/// [`HOLD_HORIZON`] s to an RMS misfit of [`NOISY_HOLD_RMS`] `track_tol`
/// (1.2 sigma; a right one's is about sigma), and followed, on this edge
/// or past corners, until its RMS misfit over the last [`FOLLOW_WINDOW`] s
/// exceeds [`NOISY_VERIFY_RMS`] `track_tol` (2 sigma; one reading beyond
/// [`FOLLOW`] `track_tol` is noise there), where a bank takes over from it.
/// Table 1 all pushes at 0.5 degree, 100 Hz, 100 a row: 22 / 17 / 67 / 64%
/// -> 71 / 68 / 74 / 72%; with a level of 0.25 (1 sigma) 60 / 54 / 74 /
/// 72%; with 0.35 and a horizon of 0.3 s 62 / 68 / 64 / 64% (50 a row),
/// and with the prediction fitted first (`fit_start`: 0.15 s of noisy
/// readings move it) 60 / 62 / 60 / 54%.
pub const HOLD_EVERY: f64 = 0.1;
pub const HOLD_HORIZON: f64 = 0.5;
pub const NOISY_HOLD_RMS: f64 = 0.3;
/// A hold is proposed while at least this much (s) of the readings is left
/// (the test then covers what is left).
pub const HOLD_LEFT: f64 = 0.3;
pub const FOLLOW_WINDOW: f64 = 0.1;
/// ... at least this many readings in that window before it can drift.
const FOLLOW_MIN: usize = 5;
/// The edge stretch hands over to the simulator when its estimate would
/// reach the edge's end within this time (s) or the next reading: the
/// simulator, from a converged estimate, finds the corner itself, and a
/// hand-over that comes a reading late starts from an estimate the corner's
/// readings have already pulled off.
pub const LOOKAHEAD: f64 = 0.05;
/// A simulated stretch that stays on its edge this long (s) hands back to
/// a bank on the edge.
pub const STAY: f64 = 0.1;
/// For this many time constants `1 / zeta` (0.2 s at zeta 10) the first
/// bank has not converged: a proposal must both explain the readings and
/// beat the edge model. Measured on the Table 1 pushes followed to the end
/// (200 a row): 0.2 s follows 92.5-95.3% of those that reach a corner; 0.4
/// s 89.7-94.6%; 0 gives 91-97.7% but costs the paper-protocol rows up to
/// 1.5 points (false corners taken early).
pub const STRICT: f64 = 2.0;
/// After a corner, the simulator's prediction is followed on the next edge
/// until it is this many `track_tol` off a reading; a bank takes over from
/// there. A bank started at once (near `omega = 0`, just after the
/// landing's impact, `d chi` nearly singular) moved `s` by millimetres on
/// micro-radians of innovation. Measured on pushes across two different
/// corners (`benchmarks/study_gho_corners.py`, 100 tests): a bank at once
/// 85%; followed to 1 `track_tol` 93%, with the fit below 97%; to 0.5
/// `track_tol` with the fit 97%, and unlike 1 it loses none of Table 1's
/// early-corner rolling pushes (50 a row).
pub const FOLLOW: f64 = 0.5;
/// A bank started from the simulator's prediction reports its seeded
/// member unless another's score beats it by more than this many squared
/// `track_tol`s (forgotten as the scores are): a converged estimate carried
/// through a corner is better than the spread members, which the bank's
/// first open-loop pauses do not yet tell apart (Table 1, all pushes, 50 a
/// row: one more success in each frictionless row).
pub const SEED_PRIOR: f64 = 100.0;
/// The hand-over state is fitted to the readings over this horizon (s)
/// after it (the moving-horizon fit): about a corner's stretch (0.06 s and 0.1 s
/// follow one push fewer of the two-corner set above).
pub const FIT_HORIZON: f64 = 0.15;
const FIT_ITERATIONS: usize = 4;
/// The recovery (`reseed`): its starts' horizon (s), how often it is
/// tried along a stretch that did not converge (s), the starts per edge and
/// per corner, how many of the best are fitted, the accept level (RMS, in
/// `track_tol`), how many re-seeds a run may take, and the band (in
/// `track_tol`) within which a fitted start's prediction counts as
/// following the readings. Measured on the two-corner study (200 pushes):
/// 189 -> 198. Choosing the fit by its misfit alone recovered 1 of those 11
/// failures: a wrong neighbouring edge fitted 0.25 s of readings as well.
pub const RESEED_HORIZON: f64 = 0.25;
pub const RESEED_EVERY: f64 = 0.1;
const RESEED_S: usize = 5;
const RESEED_THETA: usize = 3;
const RESEED_FIT: usize = 6;
pub const RESEED_ACCEPT: f64 = 1.0;
const RESEED_MAX: usize = 3;
const RESEED_TRACK: f64 = 3.0;
/// The fit stops once its RMS misfit is within this many `track_tol`.
const FIT_DONE: f64 = 0.05;
/// After a refused proposal, the next is looked at this much later (s).
const HOLD_OFF: f64 = 0.05;
/// Corner hand-over: the corner's orientation is nudged by up to this much
/// (rad) into the corner's cone of normals when the edge estimate puts it
/// on the cone's side (rounding).
const CONE_NUDGE: f64 = 1e-7;

/// Where a simulated stretch starts.
#[derive(Clone, Copy, Debug)]
pub(super) enum Start {
    /// A corner, the object at `theta`.
    Vertex { k: usize, theta: f64 },
    /// An edge contact at `s`.
    Edge { e: usize, s: f64 },
}

/// The readings' spacing beyond which a gap is a stretch without contact.
fn gap_threshold(t: &[f64]) -> f64 {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if d.is_empty() {
        return f64::INFINITY;
    }
    let m = d.len() / 2;
    d.select_nth_unstable_by(m, f64::total_cmp);
    GAP_FACTOR * d[m]
}

/// `spec` from reading `i` on: times from `t_i`, the finger's motion from
/// there (its position then the origin), the edge's starting estimate
/// `seed` (or the given one); `carried`: the seed is the prediction carried
/// through a corner (its bank gets [`SEED_PRIOR`]).
fn rebased(spec: &ObserveSpec, i: usize, edge: usize, seed: Option<(f64, f64, f64)>, carried: bool) -> ObserveSpec {
    let ti = spec.readings.t()[i] - spec.readings.t()[0];
    let (_, vf, rest) = spec.motion.after(ti);
    let end = spec.motion.pieces.last().map_or(ti, |p| p.t1);
    ObserveSpec {
        motion: FingerMotion::new(vf, &rest, end - ti),
        readings: spec.readings.from_index(i),
        edge: Some(edge),
        estimate: seed.or(spec.estimate),
        // (readings of stated noise, whose tolerance is widened: none; their
        // prediction is a noisy estimate's, and the prior cost 3 points of
        // the noise study's 88.5% at 0.5 degree, 50 a row)
        seed_prior: if carried && seed.is_some() && !widened(spec) {
            SEED_PRIOR * spec.track_tol * spec.track_tol
        } else {
            0.0
        },
        ..spec.clone()
    }
}

/// The simulator's push from reading `i`, the object's state `st` (world,
/// its orientation and velocity), the contact at `u` on the finger, sampled at
/// the readings from `i` on; `None` if the state is not a valid contact.
fn simulate_from(spec: &ObserveSpec, i: usize, start: Start, u: f64, st: &ObjectState) -> Option<Trajectory> {
    simulate_for(spec, i, start, u, st, f64::INFINITY)
}

/// [`simulate_from`] over the readings within `horizon` (s) of reading `i`.
fn simulate_for(
    spec: &ObserveSpec,
    i: usize,
    start: Start,
    u: f64,
    st: &ObjectState,
    horizon: f64,
) -> Option<Trajectory> {
    let t = spec.readings.t();
    let times: Vec<f64> = t[i..].iter().map(|&x| (x - t[i]).max(0.0)).take_while(|&x| x <= horizon).collect();
    simulate_at_times(spec, t[i] - t[0], start, u, st, &times)
}

/// The simulator's push from the time `ti` after the first reading (the
/// finger then at the origin), sampled at `times` after `ti`.
pub(super) fn simulate_at_times(
    spec: &ObserveSpec,
    ti: f64,
    start: Start,
    u: f64,
    st: &ObjectState,
    times: &[f64],
) -> Option<Trajectory> {
    let (_, vf, rest) = spec.motion.after(ti);
    let v = Vec2::new(st.vx, st.vy);
    let v_t = -u.sin() * v.x + u.cos() * v.y;
    let duration = times.last().copied().unwrap_or(0.0);
    if !(duration > 0.0) {
        return None;
    }
    let mut sc = Scenario {
        finger: spec.finger.clone(),
        object: (*spec.object).clone(),
        support_friction: spec.support_friction,
        contact_friction: spec.contact_friction,
        gravity: spec.gravity,
        contact: ContactSpec::edge(0, 0.0, u),
        object_velocity: Some((st.omega, v_t)),
        finger_velocity: vf,
        finger_motion: rest,
        duration,
        sample_rate: 100.0,
        method: default_method(),
        dynamics: DynamicsPath::Auto,
        stop_on: Vec::new(),
    };
    let tries: &[f64] = match start {
        Start::Vertex { .. } => &[0.0, CONE_NUDGE, -CONE_NUDGE],
        Start::Edge { .. } => &[0.0],
    };
    for &d in tries {
        sc.contact = match start {
            Start::Vertex { k, theta } => {
                ContactSpec { edge: 0, s: 0.0, u, start: StartFeature::Vertex { vertex: k, theta: theta + d } }
            }
            Start::Edge { e, s } => ContactSpec::edge(e, s, u),
        };
        if let Ok(tr) = simulate_at(&sc, times) {
            if tr.status >= 0 && !tr.is_empty() {
                return Some(tr);
            }
        }
    }
    None
}

/// The hand-over state refined by the readings after it (a moving-horizon
/// fit through the simulator): off the edge the simulator's model has the
/// contact `u` as its output, so its state is observable from the readings
/// as the edge model's is. The parameters are the reading `u`, the corner's
/// orientation `theta` (or the edge contact `s`), `omega` and `v_t`; the
/// cost the squared misfit of the predicted `u` over [`FIT_HORIZON`] s;
/// Gauss-Newton with Levenberg damping on forward differences, at most
/// [`FIT_ITERATIONS`] steps, each taken only if it lowers the cost.
/// Returns the refined start and the prediction from it (to the end), or
/// `None` if the fit did not improve on `(start, u, st)`.
pub(super) fn fit_start(
    spec: &ObserveSpec,
    k: usize,
    start: Start,
    u: f64,
    st: &ObjectState,
    horizon: f64,
) -> Option<(Start, f64, ObjectState, Trajectory)> {
    let (t, ur) = (spec.readings.t(), spec.readings.u());
    let m_end = t[k..].partition_point(|&x| x - t[k] <= horizon);
    if m_end < 6 {
        return None;
    }
    let v_t0 = -u.sin() * st.vx + u.cos() * st.vy;
    let p0 = [
        u,
        match start {
            Start::Vertex { theta, .. } => theta,
            Start::Edge { s, .. } => s,
        },
        st.omega,
        v_t0,
    ];
    let unpack = |p: &[f64; 4]| {
        let start = match start {
            Start::Vertex { k, .. } => Start::Vertex { k, theta: p[1] },
            Start::Edge { e, .. } => Start::Edge { e, s: p[1] },
        };
        let st = ObjectState { theta: p[1], vx: -p[0].sin() * p[3], vy: p[0].cos() * p[3], omega: p[2], ..*st };
        (start, p[0], st)
    };
    // The residuals over the horizon (None: the prediction fails or
    // loses the contact there).
    let resid = |p: &[f64; 4]| -> Option<Vec<f64>> {
        let (s1, u1, st1) = unpack(p);
        let tr = simulate_for(spec, k, s1, u1, &st1, horizon)?;
        if tr.len() < m_end {
            return None;
        }
        let r: Vec<f64> = (0..m_end).map(|m| wrap_angle(tr.u[m] - ur[k + m])).collect();
        r.iter().all(|x| x.is_finite()).then_some(r)
    };
    let cost = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
    let mut p = p0;
    let mut r = resid(&p)?;
    let c0 = cost(&r);
    let mut c = c0;
    // Forward-difference steps: a micro-radian, a micrometre, ...
    let h = [1e-6, 1e-6, 1e-5, 1e-6];
    let mut lambda = 1e-3;
    for _ in 0..FIT_ITERATIONS {
        if c <= (FIT_DONE * spec.track_tol).powi(2) * m_end as f64 {
            break;
        }
        let mut jac = Vec::with_capacity(4);
        for a in 0..4 {
            let mut q = p;
            q[a] += h[a];
            let rq = resid(&q)?;
            jac.push(rq.iter().zip(&r).map(|(x, y)| (x - y) / h[a]).collect::<Vec<f64>>());
        }
        // Normal equations, scaled to unit diagonal.
        let mut jtj = [[0.0; 4]; 4];
        let mut jtr = [0.0; 4];
        for a in 0..4 {
            for b in 0..4 {
                jtj[a][b] = jac[a].iter().zip(&jac[b]).map(|(x, y)| x * y).sum();
            }
            jtr[a] = jac[a].iter().zip(&r).map(|(x, y)| x * y).sum();
        }
        let d: Vec<f64> = (0..4).map(|a| jtj[a][a].sqrt().max(1e-300)).collect();
        let mut improved = false;
        for _ in 0..4 {
            let mut a_m = nalgebra::Matrix4::<f64>::zeros();
            let mut b_v = nalgebra::Vector4::<f64>::zeros();
            for a in 0..4 {
                for b in 0..4 {
                    a_m[(a, b)] = jtj[a][b] / (d[a] * d[b]);
                }
                a_m[(a, a)] += lambda;
                b_v[a] = -jtr[a] / d[a];
            }
            let Some(x) = a_m.lu().solve(&b_v) else { break };
            let mut q = p;
            for a in 0..4 {
                q[a] += x[a] / d[a];
            }
            if let Some(rq) = resid(&q) {
                let cq = cost(&rq);
                if cq < c {
                    (p, r, c) = (q, rq, cq);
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
    if !(c < c0) {
        return None;
    }
    let (s1, u1, st1) = unpack(&p);
    let tr = simulate_from(spec, k, s1, u1, &st1)?;
    Some((s1, u1, st1, tr))
}

/// The observer on `edge` through corners and gaps: estimates, features
/// and the object's states at every reading. A run that does not converge
/// is run again with the recovery (`reseed`), kept if that one converges.
pub fn observe_through(spec: &ObserveSpec, edge: usize) -> Result<ObserveOutput> {
    let out = through(spec, edge, false)?;
    // (not on readings of stated noise, whose tolerance is widened: there
    // an unconverged estimate is common and the scan costs minutes at
    // 2000 Hz; nor with `zeta` 0, which asks for no correction)
    if out.converged || widened(spec) || spec.cfg.zeta == 0.0 {
        return Ok(out);
    }
    let again = through(spec, edge, true)?;
    // (the cost counts both runs)
    let (n_steps, n_ill) = (out.n_steps + again.n_steps, out.n_ill_conditioned + again.n_ill_conditioned);
    let kept = if again.converged { again } else { out };
    Ok(ObserveOutput { n_steps, n_ill_conditioned: n_ill, ..kept })
}

fn through(spec: &ObserveSpec, edge: usize, recover: bool) -> Result<ObserveOutput> {
    let (t, u) = (spec.readings.t(), spec.readings.u());
    let n = t.len();
    let n_vertices = match &spec.object.shape {
        ObjectShape::Polygon(p) => p.edges.len(),
        _ => 1,
    };
    let gap = gap_threshold(t);
    let mut out = ObserveOutput {
        edge,
        estimates: Vec::with_capacity(n),
        features: Vec::with_capacity(n),
        states: Vec::with_capacity(n),
        converged: false,
        hypotheses: Vec::new(),
        n_ill_conditioned: 0,
        n_steps: 0,
    };
    // Every proposal to leave the edge is checked against the readings
    // (`explains`, `beats_edge`), so the first bank may propose from the
    // start.
    let first_gate = 0.0;
    let strict_for = if spec.cfg.zeta > 0.0 { STRICT / spec.cfg.zeta } else { 0.0 };
    let (mut i, mut e_cur, mut seed, mut gate, mut carried) = (0usize, edge, spec.estimate, first_gate, false);
    let noisy = widened(spec);
    let mut reseeds = 0usize;
    loop {
        // An edge stretch from reading i.
        let ti = t[i] - t[0];
        let (pfi, _, _) = spec.motion.at(ti);
        let sub = rebased(spec, i, e_cur, seed, carried);
        let r = if sub.readings.len() >= 2 { Some(known(&sub, e_cur)?) } else { None };
        let Some(r) = r else {
            // One reading left: the seed is the estimate.
            let (s, w, vt) = seed.unwrap_or((f64::NAN, f64::NAN, f64::NAN));
            let sys = spec.system(e_cur)?;
            let (pf, vf, _) = spec.motion.at(ti);
            let st = sys.object_state([u[i], s, w, vt], pf, vf, sys.theta_branch(u[i]));
            out.estimates.push(Estimate { t: ti, u: u[i], s, omega: w, v_t: vt });
            out.states.push(st);
            out.features.push(Feature::Edge(e_cur));
            return Ok(out);
        };
        out.n_ill_conditioned += r.n_ill_conditioned;
        out.n_steps += r.n_steps;
        let sys = spec.system(e_cur)?;
        let (lo, hi) = sys.s_range;
        // Rolling: the simulator's mode rule at each estimate (rules 2-3: the
        // force leaving the friction cone starts a slide).
        let pusher = match spec.cfg.model {
            ObserverModel::Rolling if spec.contact_friction > 0.0 => Some(
                Pusher::new(&spec.finger, &spec.object, e_cur, spec.support_friction, spec.gravity, true)?
                    .with_contact_friction(spec.contact_friction)?,
            ),
            _ => None,
        };
        // The first reading where the simulator takes over (a proposal
        // that its prediction explains the readings after, or a gap).
        let start_of = |j: usize, corner: Option<usize>| {
            let (e, st) = (r.estimates[j], shift(r.states[j], pfi));
            let start = match corner {
                Some(v) => Start::Vertex { k: v, theta: st.theta },
                None => Start::Edge { e: e_cur, s: e.s.clamp(lo, hi) },
            };
            (start, e.u, st)
        };
        let start_at = |j: usize, corner: Option<usize>| {
            let (start, u0, st) = start_of(j, corner);
            simulate_from(spec, i + j, start, u0, &st)
        };
        let mut end = None;
        let mut hold_until = f64::NEG_INFINITY;
        let mut next_slide_check = f64::NEG_INFINITY;
        let strict_until = if i == 0 { strict_for } else { 0.0 };
        let mut next_hold = strict_until.max(gate);
        for (j, e) in r.estimates.iter().enumerate() {
            let next_t = if i + j + 1 < n { t[i + j + 1] } else { t[i + j] };
            if i + j + 1 < n && next_t - t[i + j] > gap {
                if let Some(tr) = start_at(j, None) {
                    end = Some((j, tr));
                    break;
                }
            }
            if j == 0 || e.t < gate || e.t < hold_until {
                continue;
            }
            let proposal = if !(e.s >= lo && e.s <= hi) {
                // Past the end: the contact is on the corner there.
                Some(Some(if e.s > hi { (e_cur + 1) % n_vertices } else { e_cur }))
            } else {
                // The edge's end within LOOKAHEAD (the contact's
                // rate on the edge, (31): s' = v_T - v_FT - omega (r + h)),
                // or rolling that would slide: the simulator takes over
                // from here and finds the corner or the slide itself.
                let (_, vf, _) = sub.motion.at(e.t);
                let v_ft = -e.u.sin() * vf.x + e.u.cos() * vf.y;
                let ahead = (next_t - t[i + j]).max(LOOKAHEAD);
                let s_next = e.s + (e.v_t - v_ft - e.omega * (sys.r + sys.h)) * ahead;
                // (at most once per h_max: the mode rule costs a drift evaluation)
                let check = pusher.is_some() && e.t >= next_slide_check;
                if check {
                    next_slide_check = e.t + spec.cfg.h_max;
                }
                let slide = check && pusher.as_ref().is_some_and(|p| slides(p, spec, e_cur, e, &sub));
                (!(s_next >= lo && s_next <= hi) || slide).then_some(None)
            };
            let Some(corner) = proposal else {
                if noisy && e.t >= next_hold && t[n - 1] - t[i + j] >= HOLD_LEFT {
                    next_hold = e.t + HOLD_EVERY;
                    let (start, u0, st) = start_of(j, None);
                    if let Some(tr) = hold(spec, i + j, start, u0, &st) {
                        end = Some((j, tr));
                        break;
                    }
                }
                continue;
            };
            match start_at(j, corner) {
                Some(tr)
                    if accept(explains(spec, i + j, &tr), beats_edge(&sub, e_cur, j, *e, &tr), e.t < strict_until) =>
                {
                    let (start, u0, st) = start_of(j, corner);
                    let tr = match fit_start(spec, i + j, start, u0, &st, FIT_HORIZON) {
                        Some((_, _, _, fitted)) => fitted,
                        None => tr,
                    };
                    end = Some((j, tr));
                    break;
                }
                // An estimate that has not converged yet: the bank goes on.
                _ => hold_until = e.t + HOLD_OFF,
            }
        }
        // The recovery: the bank never converged on this edge (to the end,
        // or by its hand-over), or the contact left it unseen: candidates
        // re-seeded from the readings.
        let unconverged = || match &end {
            None => !r.converged,
            Some((j, _)) => !converged(&sub, e_cur, &r.estimates[..=*j]).unwrap_or(false),
        };
        if recover && reseeds < RESEED_MAX && unconverged() {
            let last = end.as_ref().map_or(n, |(j, _)| i + j + 1);
            let guess = |k: usize| (r.estimates[k - i].omega, r.estimates[k - i].v_t);
            if let Some((k, tr)) = reseed(spec, i, last, e_cur, n_vertices, guess) {
                reseeds += 1;
                end = Some((k - i, tr));
            }
        }
        let upto = end.as_ref().map_or(r.estimates.len(), |(j, _)| *j);
        for j in 0..upto {
            out.estimates.push(r.estimates[j].shifted(ti));
            out.states.push(shift(r.states[j], pfi));
            out.features.push(Feature::Edge(e_cur));
        }
        let Some((j, tr)) = end else {
            out.converged = r.converged;
            return Ok(out);
        };
        // The simulated stretch from reading k.
        let (mut k, mut tr) = (i + j, tr);
        loop {
            let pfk = pf_at(spec, k);
            let tk = t[k] - t[0];
            // The next edge stretch: at the first reading on an edge after the
            // contact has left this one (a corner, no contact), or after
            // STAY if the prediction stays on the edge.
            let mut next = None;
            let mut left = false;
            // (stated noise) the prediction's squared misfit at each reading
            let mut d2: Vec<f64> = Vec::new();
            for m in 0..tr.len() {
                let idx = k + m;
                let f = tr.feature[m];
                left |= f != Feature::Edge(e_cur);
                if noisy {
                    let d = wrap_angle(tr.u[m] - u[idx]);
                    d2.push(if d.is_finite() { d * d } else { (VERIFY_FACTOR * spec.track_tol).powi(2) });
                }
                if m > 0 && idx + 1 < n {
                    // The bank's model must hold there: a sliding contact stays
                    // with the simulator (the rolling model (43) does not slide).
                    let model_holds = match spec.cfg.model {
                        ObserverModel::Frictionless => true,
                        ObserverModel::Rolling => tr.mode[m] == Mode::Rolling,
                    };
                    if let (Feature::Edge(e2), true) = (f, model_holds) {
                        // On the next edge the prediction goes on while it
                        // explains the readings: a bank started there (near
                        // omega = 0, just after the landing's impact) corrects
                        // `s` by millimetres on micro-radians of innovation.
                        let drift = if noisy {
                            window_rms(t, k, &d2, FOLLOW_WINDOW) > NOISY_VERIFY_RMS * spec.track_tol
                        } else {
                            wrap_angle(tr.u[m] - u[idx]).abs() > FOLLOW * spec.track_tol
                        };
                        // (stated noise: a held prediction stays while it explains the readings)
                        let stay_over = if noisy { drift } else { tr.t[m] >= STAY };
                        if (left && drift) || (!left && stay_over) {
                            next = Some((idx, e2, m));
                            break;
                        }
                    }
                }
                out.estimates.push(sample_estimate(&tr, m, tk));
                out.states.push(ObjectState {
                    x: tr.x[m] + pfk.x,
                    y: tr.y[m] + pfk.y,
                    theta: tr.theta[m],
                    vx: tr.vx[m],
                    vy: tr.vy[m],
                    omega: tr.omega[m],
                });
                out.features.push(tr.feature[m]);
            }
            match next {
                Some((idx, e2, m)) => {
                    let est = sample_estimate(&tr, m, tk);
                    // (the head start only on another edge: a prediction back on
                    // this edge is mostly a false corner taken while the bank
                    // converged, whose estimate is not the object's; Table 1
                    // lost 5 tests of 800 with it)
                    carried = left && e2 != e_cur;
                    (i, e_cur, seed, gate) = (idx, e2, Some((est.s, est.omega, est.v_t)), RESTART_GATE);
                    break;
                }
                None => {
                    // The prediction to the end (or as far as it went), the
                    // last sample held (the loop above pushed at least its
                    // m = 0 sample).
                    if let (Some(&last), Some(&state), Some(&feature)) =
                        (out.estimates.last(), out.states.last(), out.features.last())
                    {
                        for idx in out.estimates.len()..n {
                            out.estimates.push(Estimate { t: t[idx] - t[0], ..last });
                            out.states.push(state);
                            out.features.push(feature);
                        }
                    }
                    out.converged = predicted_tracks(spec, &out.estimates);
                    if !out.converged && recover && reseeds < RESEED_MAX {
                        let guess = |m: usize| (out.estimates[m].omega, out.estimates[m].v_t);
                        if let Some((k2, tr2)) = reseed(spec, k, n, e_cur, n_vertices, guess) {
                            reseeds += 1;
                            out.estimates.truncate(k2);
                            out.states.truncate(k2);
                            out.features.truncate(k2);
                            (k, tr) = (k2, tr2);
                            continue;
                        }
                    }
                    return Ok(out);
                }
            }
        }
    }
}

/// Whether `track_tol` is widened past the exact readings' default (by
/// stated noise, 4 sigma, or by the user): the misfit tests are then RMS
/// ones, and a converged estimate may be held.
fn widened(spec: &ObserveSpec) -> bool {
    spec.track_tol > TRACK_TOL
}

/// The RMS of the last readings' squared misfits `d2` (one per reading from
/// `k`) within `window` s of the last; infinite-free, 0 before
/// [`FOLLOW_MIN`] readings.
fn window_rms(t: &[f64], k: usize, d2: &[f64], window: f64) -> f64 {
    let last = k + d2.len() - 1;
    let from = t[k..=last].partition_point(|&x| x < t[last] - window);
    let w = &d2[from..];
    if w.len() < FOLLOW_MIN {
        return 0.0;
    }
    (w.iter().sum::<f64>() / w.len() as f64).sqrt()
}

/// The hold of a converged edge estimate (stated noise, see [`HOLD_EVERY`]):
/// the simulator's prediction from `(start, u, st)` at reading `k`, if it
/// explains the next [`HOLD_HORIZON`] s to [`NOISY_HOLD_RMS`] `track_tol`
/// in RMS.
fn hold(spec: &ObserveSpec, k: usize, start: Start, u: f64, st: &ObjectState) -> Option<Trajectory> {
    let (t, ur) = (spec.readings.t(), spec.readings.u());
    // (the test over the horizon alone, then the prediction to the end)
    let tr = simulate_for(spec, k, start, u, st, HOLD_HORIZON)?;
    if !(misfit_rms(t, ur, k, &tr, HOLD_HORIZON) <= NOISY_HOLD_RMS * spec.track_tol) {
        return None;
    }
    simulate_from(spec, k, start, u, st)
}

/// Recovery, scanned from reading `from` every [`RESEED_EVERY`] s: a small
/// bank of starts over the features next to `edge` (its `s` spread along it
/// and its neighbours', its corners' orientations spread over their cones of
/// normals) with the velocity `guess(k)` of the current estimate; the
/// [`RESEED_FIT`] whose simulated `u` explains the next [`RESEED_HORIZON`]
/// s best are fitted ([`fit_start`]) and the best fit is taken if its RMS
/// misfit is within [`RESEED_ACCEPT`] `track_tol`. Returns the reading and
/// the prediction from there.
fn reseed(
    spec: &ObserveSpec,
    from: usize,
    to: usize,
    edge: usize,
    n_vertices: usize,
    guess: impl Fn(usize) -> (f64, f64),
) -> Option<(usize, Trajectory)> {
    let (t, u) = (spec.readings.t(), spec.readings.u());
    let n = t.len();
    let t_end = t[n - 1];
    let mut next_t = t[from] + RESEED_EVERY / 2.0;
    for k in from + 1..to {
        if t_end - t[k] < FIT_HORIZON {
            return None;
        }
        if t[k] < next_t {
            continue;
        }
        next_t = t[k] + RESEED_EVERY;
        let (w, vt) = guess(k);
        let tk = t[k] - t[0];
        let (pf, vf, _) = spec.motion.at(tk);
        let w = if w.is_finite() { w } else { 0.0 };
        let vt = if vt.is_finite() { vt } else { -u[k].sin() * vf.x + u[k].cos() * vf.y };
        let mut cands: Vec<(f64, Start, ObjectState)> = Vec::new();
        let nv = n_vertices;
        let mut push = |start: Start, st: ObjectState| {
            if let Some(tr) = simulate_for(spec, k, start, u[k], &st, RESEED_HORIZON) {
                let c = misfit_rms(t, u, k, &tr, RESEED_HORIZON);
                if c.is_finite() {
                    cands.push((c, start, st));
                }
            }
        };
        let theta_on = |e: usize| {
            spec.system(e).ok().map(|sys| sys.object_state([u[k], 0.0, w, vt], pf, vf, sys.theta_branch(u[k])))
        };
        for e in [(edge + nv - 1) % nv, edge, (edge + 1) % nv] {
            let Ok(sys) = spec.system(e) else { continue };
            let (lo, hi) = sys.s_range;
            for q in 0..RESEED_S {
                let s = lo + (hi - lo) * (q as f64 + 0.5) / RESEED_S as f64;
                let st = sys.object_state([u[k], s, w, vt], pf, vf, sys.theta_branch(u[k]));
                push(Start::Edge { e, s }, st);
            }
        }
        // Corner v joins edges v - 1 and v: its normals lie between theirs.
        for v in [edge, (edge + 1) % nv] {
            let (Some(a), Some(b)) = (theta_on((v + nv - 1) % nv), theta_on(v)) else { continue };
            let d = wrap_angle(b.theta - a.theta);
            for q in 0..RESEED_THETA {
                let theta = a.theta + d * (q as f64 + 0.5) / RESEED_THETA as f64;
                let st = ObjectState { theta, ..a };
                push(Start::Vertex { k: v, theta }, st);
            }
        }
        cands.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Of the fits within the accept level, the one whose prediction
        // stays with the readings longest (ties: the smaller misfit), as
        // the unknown edge's hypotheses are chosen.
        let mut best: Option<(f64, f64, Trajectory)> = None;
        for (_, start, st) in cands.into_iter().take(RESEED_FIT) {
            let fitted = fit_start(spec, k, start, u[k], &st, RESEED_HORIZON)
                .map(|(_, _, _, tr)| tr)
                .or_else(|| simulate_from(spec, k, start, u[k], &st));
            let Some(tr) = fitted else { continue };
            let c = misfit_rms(t, u, k, &tr, RESEED_HORIZON);
            if !(c <= RESEED_ACCEPT * spec.track_tol) {
                continue;
            }
            let held = tracks_for(t, u, k, &tr, RESEED_TRACK * spec.track_tol);
            if best.as_ref().is_none_or(|(h, b, _)| held > *h || (held == *h && c < *b)) {
                best = Some((held, c, tr));
            }
        }
        if let Some((_, _, tr)) = best {
            return Some((k, tr));
        }
    }
    None
}

/// How long (s) the prediction `tr` from reading `k` stays within `tol` of
/// the readings.
fn tracks_for(t: &[f64], u: &[f64], k: usize, tr: &Trajectory, tol: f64) -> f64 {
    let len = tr.len().min(t.len() - k);
    // The last reading within `tol` before the first beyond it (or the end).
    let m = (0..len).find(|&m| !(wrap_angle(tr.u[m] - u[k + m]).abs() <= tol)).unwrap_or(len);
    t[k + m.saturating_sub(1)] - t[k]
}

/// The RMS of `u_hat - u` over the `horizon` after reading `k` (infinite
/// if the prediction `tr` ends before it or loses the contact there).
fn misfit_rms(t: &[f64], u: &[f64], k: usize, tr: &Trajectory, horizon: f64) -> f64 {
    let m_end = t[k..].partition_point(|&x| x - t[k] <= horizon);
    if tr.len() < m_end || m_end == 0 {
        return f64::INFINITY;
    }
    let ss: f64 = (0..m_end).map(|m| wrap_angle(tr.u[m] - u[k + m]).powi(2)).sum();
    let r = (ss / m_end as f64).sqrt();
    if r.is_nan() {
        f64::INFINITY
    } else {
        r
    }
}

/// Whether the prediction `tr` from reading `k` stays within
/// [`VERIFY_FACTOR`] `track_tol` of the readings for [`VERIFY`] s (readings
/// without predicted contact fail); with a widened tolerance, to
/// [`NOISY_VERIFY_RMS`] in RMS.
fn explains(spec: &ObserveSpec, k: usize, tr: &Trajectory) -> bool {
    let (t, u) = (spec.readings.t(), spec.readings.u());
    if widened(spec) {
        // Widened for stated noise (track_tol 4 sigma): the RMS misfit.
        return misfit_rms(t, u, k, tr, VERIFY) <= NOISY_VERIFY_RMS * spec.track_tol;
    }
    (0..tr.len())
        .take_while(|&m| t[k + m] - t[k] <= VERIFY)
        .all(|m| wrap_angle(tr.u[m] - u[k + m]).abs() <= VERIFY_FACTOR * spec.track_tol)
}

/// A proposal is taken when the prediction explains the readings or beats
/// the edge model's; while the first bank converges (`strict`), only when
/// both.
fn accept(explains: bool, beats: bool, strict: bool) -> bool {
    if strict {
        explains && beats
    } else {
        explains || beats
    }
}

/// The misfit `max |u_hat - u|` over the [`VERIFY`] s after reading `k`
/// of a prediction `uh` (one entry per reading from `k`).
fn misfit(t: &[f64], u: &[f64], k: usize, uh: impl Iterator<Item = f64>) -> f64 {
    let mut worst = 0.0f64;
    for (m, x) in uh.enumerate() {
        if k + m >= t.len() || t[k + m] - t[k] > VERIFY {
            break;
        }
        let d = wrap_angle(x - u[k + m]).abs();
        worst = if d.is_nan() { f64::INFINITY } else { worst.max(d) };
    }
    worst
}

/// Whether the simulator's prediction `tr` from the estimate `e` at
/// reading `j` of `sub` explains the next [`VERIFY`] s better than the edge model's own open-loop
/// prediction from the same estimate (the contact still on the edge).
fn beats_edge(sub: &ObserveSpec, edge: usize, j: usize, e: Estimate, tr: &Trajectory) -> bool {
    let (t, u) = (sub.readings.t(), sub.readings.u());
    let sim = misfit(t, u, j, tr.u.iter().copied());
    let Ok(first) = sub.start(edge) else { return false };
    let Ok(mut obs) = Gho::new(first.sys.clone(), GhoConfig { zeta: 0.0, ..sub.cfg }, sub.motion.clone(), e) else {
        return false;
    };
    let mut pred = vec![e.u];
    for m in j + 1..t.len() {
        if t[m] - t[j] > VERIFY {
            break;
        }
        match obs.update(t[m] - t[0], u[m]) {
            Ok(x) => pred.push(x.u),
            Err(_) => return true,
        }
    }
    sim < misfit(t, u, j, pred.into_iter())
}

/// Whether the rolling estimate `e` (times of `sub`) would slide: its
/// contact force outside the friction cone.
fn slides(p: &Pusher, spec: &ObserveSpec, edge: usize, e: &Estimate, sub: &ObserveSpec) -> bool {
    let (pf, vf, af) = sub.motion.at(e.t);
    let start = ContactStart { edge, s: e.s, u: e.u, omega: e.omega, v_t: e.v_t, finger_pos: pf, finger_vel: vf };
    initial_state(&spec.finger, &spec.object, &start)
        .and_then(|y| p.resolve_mode(&y, vf, af))
        .is_ok_and(|(m, _)| m.is_sliding())
}

fn pf_at(spec: &ObserveSpec, i: usize) -> Vec2 {
    spec.motion.at(spec.readings.t()[i] - spec.readings.t()[0]).0
}

fn shift(s: ObjectState, p: Vec2) -> ObjectState {
    ObjectState { x: s.x + p.x, y: s.y + p.y, ..s }
}

/// The simulated sample `m` as an estimate (times from the first reading;
/// `s` NaN off an edge, `u` and `v_t` NaN without contact).
fn sample_estimate(tr: &Trajectory, m: usize, tk: f64) -> Estimate {
    let u = tr.u[m];
    let v_t = -u.sin() * tr.vx[m] + u.cos() * tr.vy[m];
    Estimate { t: tk + tr.t[m], u, s: tr.s[m], omega: tr.omega[m], v_t }
}

/// Converged, for a push that ends off an edge: the open-loop prediction's
/// contact stays within `track_tol` of the readings over the final window.
fn predicted_tracks(spec: &ObserveSpec, est: &[Estimate]) -> bool {
    let (t, u) = (spec.readings.t(), spec.readings.u());
    let n = t.len();
    let t_end = t[n - 1];
    let i0 = t.partition_point(|&x| x < t_end - spec.window);
    if i0 + 2 > n {
        return false;
    }
    if widened(spec) {
        // Stated noise: the RMS misfit, as a held prediction is followed.
        let ss: f64 = (i0..n).map(|i| wrap_angle(est[i].u - u[i]).powi(2)).sum();
        return (ss / (n - i0) as f64).sqrt() <= NOISY_VERIFY_RMS * spec.track_tol;
    }
    (i0..n).all(|i| wrap_angle(est[i].u - u[i]).abs() <= spec.track_tol)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    /// Test 50 of `benchmarks/study_gho_corners.py`: a frictionless 5-gon
    /// whose push reaches corner 0 at 1.482 s, lands on edge 0 and reaches
    /// corner 1 at 1.945 s (where the contact breaks).
    const TWO_CORNERS: &str = r#"{"finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "mass": 0.1, "vertices": [[0.04975998163848536, 0.009524943076682262],
            [0.03493703361833395, 0.036840569999637925], [-0.016250037396633776, 0.04953752454420384],
            [-0.05094422839185474, 0.008030500539281053], [0.03756346187301228, -0.04304807758242594]]},
        "support_friction": 0.2402653262839452, "contact_friction": 0.0,
        "contact": {"edge": 4, "s": 0.009931316388723202, "u": 1.6290586523764223},
        "object_velocity": {"omega": -0.8819713792651518, "v_t": 0.0020781182076181166},
        "finger_velocity": [0.0, 0.05], "finger_motion": [{"duration": 2.3, "acceleration": [0.0, 0.025]}],
        "duration": 2.2, "sample_rate": 200}"#;

    fn two_corners() -> (Trajectory, ObserveSpec) {
        let (tr, spec) = push_of(TWO_CORNERS);
        let kinds: Vec<_> = tr.events.iter().map(|e| e.kind.as_str()).collect();
        assert_eq!(&kinds[..4], ["vertex", "edge", "vertex", "contact_break"], "{kinds:?}");
        (tr, spec)
    }

    /// The true push of `json` and the problem of following it from its
    /// readings while in contact, the first edge known.
    fn push_of(json: &str) -> (Trajectory, ObserveSpec) {
        use crate::readings::Readings;
        let sc = Scenario::from_json_str(json).unwrap();
        let tr = simulate_at(&sc, &sc.sample_times()).unwrap();
        // The readings while in contact.
        let keep: Vec<usize> = (0..tr.len()).filter(|&i| tr.u[i].is_finite()).collect();
        let readings =
            Readings::new(keep.iter().map(|&i| tr.t[i]).collect(), keep.iter().map(|&i| tr.u[i]).collect(), 2).unwrap();
        let spec = ObserveSpec {
            finger: sc.finger.clone(),
            object: std::sync::Arc::new(sc.object.clone()),
            support_friction: sc.support_friction,
            contact_friction: sc.contact_friction,
            gravity: sc.gravity,
            motion: FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration),
            readings,
            edge: Some(sc.contact.edge),
            estimate: None,
            cfg: GhoConfig::default(),
            convergence_period: 0.9,
            track_tol: TRACK_TOL,
            window: 0.2,
            parallel: false,
            restarts: None,
            output: Default::default(),
            seed_prior: 0.0,
        };
        (tr, spec)
    }

    #[test]
    fn the_corner_fit_pulls_a_perturbed_hand_over_state_to_the_truth() {
        let (tr, spec) = two_corners();
        // The first reading on corner 0, and the true state there.
        let k = tr.feature.iter().position(|f| *f == Feature::Vertex(0)).unwrap();
        let truth =
            ObjectState { x: tr.x[k], y: tr.y[k], theta: tr.theta[k], vx: tr.vx[k], vy: tr.vy[k], omega: tr.omega[k] };
        let u = tr.u[k];
        let err = |st: &ObjectState, p: &Trajectory| {
            let m = p.len().min(40) - 1; // 0.2 s on
            ((st.theta - truth.theta).abs(), (p.theta[m] - tr.theta[k + m]).abs())
        };
        // An estimate a little off: 5 mrad in theta (into the corner's cone
        // of normals: the edge has just left), 0.05 rad/s in omega.
        let off = ObjectState { theta: truth.theta - 5e-3, omega: truth.omega + 0.05, ..truth };
        let start = Start::Vertex { k: 0, theta: off.theta };
        let open = simulate_from(&spec, k, start, u, &off).unwrap();
        let (Start::Vertex { k: v, theta }, _, st, fitted) = fit_start(&spec, k, start, u, &off, FIT_HORIZON).unwrap()
        else {
            panic!("the fit keeps the corner")
        };
        assert_eq!(v, 0);
        assert!((theta - st.theta).abs() < 1e-15);
        let (e0, e0_later) = err(&off, &open);
        let (e1, e1_later) = err(&st, &fitted);
        // The readings pull theta and omega most of the way back, and the
        // prediction from the fit stays closer to the truth.
        // The readings pull the start back (theta and omega trade off over
        // the corner's first readings: 5 -> 0.8 mrad, 0.05 -> 0.03 rad/s),
        // and the prediction from the fit follows the truth (3.7 mrad ->
        // 0.05 mrad 0.2 s on).
        assert!(e1 < 0.5 * e0, "theta error {e0} -> {e1}");
        assert!((st.omega - truth.omega).abs() < 0.04, "omega {} vs {}", st.omega, truth.omega);
        assert!(e1_later < 0.1 * e0_later, "theta 0.2 s on: {e0_later} -> {e1_later}");
        // From the truth there is nothing to improve.
        let exact = Start::Vertex { k: 0, theta: truth.theta };
        if let Some((_, _, st, _)) = fit_start(&spec, k, exact, u, &truth, FIT_HORIZON) {
            assert!((st.theta - truth.theta).abs() < 1e-6 && (st.omega - truth.omega).abs() < 1e-5);
        }
    }

    #[test]
    fn a_push_across_two_different_corners_is_followed_to_the_end() {
        let (tr, spec) = two_corners();
        let out = observe_through(&spec, 4).unwrap();
        let t0 = spec.readings.t()[0];
        let mut runs: Vec<Feature> = Vec::new();
        for f in &out.features {
            if runs.last() != Some(f) {
                runs.push(*f);
            }
        }
        // (an early false corner, taken while the first bank converged,
        // hands back to edge 4 within 0.1 s)
        assert_eq!(&runs[runs.len() - 3..], [Feature::Edge(4), Feature::Vertex(0), Feature::Edge(0)], "{runs:?}");
        // The world pose within 1 mm and 1 degree over the last 0.2 s of
        // readings (0.2 s before corner 1, where the contact breaks), and
        // well within that after corner 0.
        let t_end = spec.readings.t().last().unwrap() - t0;
        let mut worst_late = (0.0f64, 0.0f64);
        for (e, st) in out.estimates.iter().zip(&out.states) {
            let i = tr.t.partition_point(|&x| x < e.t + t0 - 1e-9);
            let dp = (st.x - tr.x[i]).hypot(st.y - tr.y[i]);
            let dth = wrap_angle(st.theta - tr.theta[i]).abs();
            if e.t >= t_end - 0.2 {
                worst_late = (worst_late.0.max(dp), worst_late.1.max(dth));
            }
        }
        assert!(worst_late.0 < 1e-3 && worst_late.1 < 1f64.to_radians(), "{worst_late:?}");
    }

    /// Test 17 of `benchmarks/study_gho_corners.py`: a frictionless 9-gon
    /// (R about 5.5 cm) turning at -1.6 rad/s whose contact reaches corner
    /// 4 at 0.605 s and lands on edge 3 at 0.64 s, where it stays to 2.165
    /// s. The first bank has not converged by the corner (6.5 mm off).
    const EARLY_CORNER: &str = r#"{"finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "mass": 0.1, "vertices": [[0.03309305007790521, 0.043628723773531934],
            [-0.009817089779837482, 0.05157235462468218], [-0.0381560576925526, 0.03778923258758828],
            [-0.05370168103946125, 0.006005134395599403], [-0.042314271699793356, -0.029192291648521045],
            [-0.03446646996520042, -0.04303541156436599], [0.0053940853455919655, -0.0559044937355959],
            [0.0393547234676363, -0.03156582176398237], [0.049193013288502084, -0.00363325704441374]]},
        "support_friction": 0.030734531996038095, "contact_friction": 0.0,
        "contact": {"edge": 4, "s": 0.0052077930860642205, "u": 1.3746325187415114},
        "object_velocity": {"omega": -1.6486352267512876, "v_t": 0.0006019218796225216},
        "finger_velocity": [0.0, 0.05], "finger_motion": [{"duration": 2.3, "acceleration": [0.0, 0.025]}],
        "duration": 2.2, "sample_rate": 200}"#;

    /// The worst world-pose error `(position, orientation)` of `out` over
    /// the last 0.2 s of the readings.
    fn worst_late(tr: &Trajectory, spec: &ObserveSpec, out: &ObserveOutput) -> (f64, f64) {
        let t0 = spec.readings.t()[0];
        let t_end = spec.readings.t().last().unwrap() - t0;
        let mut worst = (0.0f64, 0.0f64);
        for (e, st) in out.estimates.iter().zip(&out.states).filter(|(e, _)| e.t >= t_end - 0.2) {
            let i = tr.t.partition_point(|&x| x < e.t + t0 - 1e-9);
            let dp = (st.x - tr.x[i]).hypot(st.y - tr.y[i]);
            worst = (worst.0.max(dp), worst.1.max(wrap_angle(st.theta - tr.theta[i]).abs()));
        }
        worst
    }

    #[test]
    fn an_estimate_left_on_the_wrong_edge_is_recovered_from_the_readings() {
        let (tr, spec) = push_of(EARLY_CORNER);
        let k = tr.feature.iter().position(|f| *f == Feature::Vertex(4)).unwrap();
        assert!((tr.t[k] - 0.605).abs() < 0.01 && tr.feature[k + 10] == Feature::Edge(3), "{}", tr.t[k]);
        // Without the recovery: the unconverged first bank's false corners
        // leave the estimate on edge 4 to the end, centimetres off.
        let plain = through(&spec, 4, false).unwrap();
        assert!(!plain.converged);
        assert_eq!(*plain.features.last().unwrap(), Feature::Edge(4));
        assert!(worst_late(&tr, &spec, &plain).0 > 1e-2, "{:?}", worst_late(&tr, &spec, &plain));
        // With it: re-seeded from the readings, the estimate ends on edge 3
        // (then corner 3, where the readings end), converged, the pose
        // within 1 mm and 1 degree over the last 0.2 s.
        let out = observe_through(&spec, 4).unwrap();
        assert!(out.converged);
        let on3 = out.features.iter().rposition(|f| *f == Feature::Edge(3)).unwrap();
        assert!(spec.readings.t()[on3] - spec.readings.t()[0] > 2.1, "{:?}", out.features.last());
        let (dp, dth) = worst_late(&tr, &spec, &out);
        assert!(dp < 1e-3 && dth < 1f64.to_radians(), "{dp} m, {dth} rad");
    }

    #[test]
    fn gaps_are_measured_against_the_median_spacing() {
        let t = [0.0, 0.01, 0.02, 0.03, 0.1, 0.11];
        assert!((gap_threshold(&t) - 0.03).abs() < 1e-12);
        assert_eq!(gap_threshold(&[0.0]), f64::INFINITY);
    }

    #[test]
    fn dense_readings_average_in_blocks_of_h() {
        use crate::readings::Readings;
        // 2000 Hz: four readings a block of 2 ms after the first, whose
        // times fall on the blocks' ends up to rounding.
        let t: Vec<f64> = (0..=40).map(|k| 0.3 + k as f64 * 5e-4).collect();
        let u: Vec<f64> = t.iter().map(|&x| 3.1 + 2.0 * x).collect();
        let r = Readings::new(t.clone(), u, 2).unwrap();
        let a = r.averaged(2e-3).unwrap();
        assert_eq!(a.len(), 11);
        assert_eq!((a.t()[0], a.u()[0]), (t[0], r.u()[0]));
        for k in 1..a.len() {
            // A linear reading's block mean is the reading at the mean time.
            assert!((a.u()[k] - (3.1 + 2.0 * a.t()[k])).abs() < 1e-12);
            assert!((a.t()[k] - (0.3 + 2e-3 * k as f64 - 7.5e-4)).abs() < 1e-12, "{k}: {}", a.t()[k]);
        }
        // Sparse readings are left alone.
        assert!(Readings::new(vec![0.0, 0.01, 0.02], vec![0.0; 3], 2).unwrap().averaged(2e-3).is_none());
    }
}
