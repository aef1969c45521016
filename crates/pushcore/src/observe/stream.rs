//! The streaming observer through corners: the hand-overs of
//! [`super::hybrid`], causal.
//!
//! A reading at a time: on an edge one GHO observer corrects as the
//! paper's; when its estimate of `s` leaves the edge (the contact has
//! reached a corner), that estimate starts the simulator's push from the
//! corner under the finger's known motion, and the estimate is its
//! prediction. Once [`FIT_HORIZON`] s of readings have come after the
//! hand-over, its state is fitted to them through the simulator (as the
//! batch observer does at once, having them all) and the prediction
//! redone from the fit. When the prediction has an edge in contact again,
//! it is followed while it explains the readings ([`FOLLOW`] `track_tol`);
//! from the first reading where it does not, an observer on that edge
//! takes over from the predicted `(s, omega, v_t)`. Unlike the batch
//! observer, the stream cannot check a hand-over against the readings
//! after it before taking it, nor run a recovery: while the first
//! observer converges ([`STRICT`] `/ zeta` s) its estimate leaving the
//! edge is not taken as a corner.

use super::batch::ObserveSpec;
use super::gho::{Estimate, Gho};
use super::hybrid::{fit_start, simulate_at_times, Start, FIT_HORIZON, FOLLOW, LOOKAHEAD, RESTART_GATE, STAY, STRICT};
use super::model::{ObjectState, ObserverModel};
use crate::geometry::finger::wrap_angle;
use crate::geometry::ObjectShape;
use crate::mechanics::FingerMotion;
use crate::readings::Readings;
use crate::simulate::{Feature, Mode, Trajectory};
use crate::{Error, Result, Vec2};

/// The prediction after a hand-over runs this long (s); a stream that
/// outlasts it has it extended, twice as far each time.
const SPAN: f64 = 1.0;

/// Readings a stream keeps beyond the first when no fit needs them.
const KEPT: usize = 1024;

/// One streamed estimate: in the readings' time, the object's world state
/// (the finger's reference point at the origin at the first reading), and
/// the feature in contact.
#[derive(Clone, Copy, Debug)]
pub struct StreamEstimate {
    pub estimate: Estimate,
    pub state: ObjectState,
    pub feature: Feature,
}

enum Phase {
    /// An observer on `edge` since the readings' time `since`, its finger
    /// frame's origin at `pf` (the finger's position then).
    Edge { gho: Box<Gho>, edge: usize, since: f64, pf: Vec2, first: bool },
    /// The simulator's prediction from reading `k` (at `tk` after the first
    /// reading, the finger then at `pf`), started at `start` with the
    /// contact at `u` and the object's state `st`, from `edge`.
    Sim(Box<Sim>),
}

struct Sim {
    k: usize,
    tk: f64,
    pf: Vec2,
    start: Start,
    u: f64,
    st: ObjectState,
    tr: Trajectory,
    edge: usize,
    fitted: bool,
    left: bool,
    /// Started again from a drifting prediction: not checked for drift
    /// until fitted.
    again: bool,
}

/// The streaming observer on a known edge that hands over at corners.
pub struct FollowStream {
    spec: ObserveSpec,
    t0: f64,
    phase: Phase,
    n_vertices: usize,
    last: StreamEstimate,
    /// Hand over at corners (else one edge, as [`Gho`] alone).
    pub follow: bool,
    /// Hand-overs to the simulator so far.
    pub hand_overs: usize,
    /// Readings fed so far.
    pub n_updates: usize,
    /// GHO steps over every observer so far.
    pub n_steps: usize,
    n_ill_conditioned: usize,
}

impl FollowStream {
    /// The stream from the first observer `gho` on `edge` (`spec`: the
    /// problem, with the first reading).
    pub fn new(spec: ObserveSpec, gho: Gho, edge: usize) -> Result<FollowStream> {
        let n_vertices = match &spec.object.shape {
            ObjectShape::Polygon(p) => p.edges.len(),
            _ => return Err(Error::invalid("object.type", "the streaming observer needs a polygon")),
        };
        let t0 = spec.readings.t()[0];
        let e = gho.current();
        let last = StreamEstimate { estimate: e, state: gho.object_state(&e), feature: Feature::Edge(edge) };
        let phase = Phase::Edge { gho: Box::new(gho), edge, since: t0, pf: Vec2::zeros(), first: true };
        Ok(FollowStream {
            spec,
            t0,
            phase,
            n_vertices,
            last,
            follow: true,
            hand_overs: 0,
            n_updates: 0,
            n_steps: 0,
            n_ill_conditioned: 0,
        })
    }

    /// The estimate after the last reading.
    pub fn current(&self) -> StreamEstimate {
        self.last
    }

    /// The edge in contact now (-1 off an edge).
    pub fn edge(&self) -> Option<usize> {
        match self.last.feature {
            Feature::Edge(e) | Feature::Flush(e) => Some(e),
            _ => None,
        }
    }

    /// GHO steps and ill-conditioned gains, over every observer so far.
    pub fn counts(&self) -> (usize, usize) {
        match &self.phase {
            Phase::Edge { gho, .. } => {
                (self.n_steps + gho.stats.n_steps, self.n_ill_conditioned + gho.stats.n_ill_conditioned)
            }
            Phase::Sim(_) => (self.n_steps, self.n_ill_conditioned),
        }
    }

    /// Whether an observer corrects now (off the edge the estimate is the
    /// simulator's prediction).
    pub fn correcting(&self) -> bool {
        matches!(&self.phase, Phase::Edge { gho, .. } if gho.correcting)
    }

    /// Switches the current observer's correction on or off.
    pub fn set_correcting(&mut self, on: bool) {
        if let Phase::Edge { gho, .. } = &mut self.phase {
            gho.correcting = on;
        }
    }

    /// The observer's model.
    pub fn model(&self) -> ObserverModel {
        self.spec.cfg.model
    }

    /// Advances to the reading `(t, u)` (readings' time, after the last).
    pub fn feed(&mut self, t: f64, u: f64) -> Result<StreamEstimate> {
        if !(t.is_finite() && u.is_finite()) {
            return Err(Error::invalid("readings", format!("a reading must be finite, got t = {t}, u = {u}")));
        }
        let t_last = self.spec.readings.t().last().copied().unwrap_or(f64::NEG_INFINITY);
        if t < t_last {
            return Err(Error::invalid("readings.t", format!("must increase: {t} after {t_last}")));
        }
        if t > t_last {
            self.spec.readings.push(t, u);
        }
        let out =
            if matches!(self.phase, Phase::Edge { .. }) { self.on_edge(t, u)? } else { self.on_prediction(t, u)? };
        self.last = out;
        self.n_updates += 1;
        // Only a hand-over's fit reads back (from the hand-over on): with
        // none pending, the readings kept are the first (the time origin)
        // and the last KEPT (the prediction's spacing), not the whole stream.
        let pending = matches!(&self.phase, Phase::Sim(sim) if !sim.fitted);
        if !pending && self.spec.readings.len() > 2 * KEPT {
            self.spec.readings.trim_to_last(KEPT);
        }
        Ok(out)
    }

    fn on_edge(&mut self, t: f64, u: f64) -> Result<StreamEstimate> {
        let Phase::Edge { gho, edge, since, pf, first } = &mut self.phase else { return Ok(self.last) };
        let e = gho.feed(t, u)?;
        let st = shift(gho.object_state(&e), *pf);
        let out = StreamEstimate { estimate: e, state: st, feature: Feature::Edge(*edge) };
        let gate = if *first { STRICT / self.spec.cfg.zeta.max(1e-9) } else { RESTART_GATE };
        let (lo, hi) = gho.sys.s_range;
        let follows = self.follow && self.spec.output.is_contact(self.spec.cfg.model);
        if !follows || t - *since < gate {
            return Ok(out);
        }
        // The edge's end within LOOKAHEAD (the contact's rate on the edge,
        // (31): s' = v_T - v_FT - omega (r + h)): the simulator takes over
        // from here and finds the corner itself (a reading later, the
        // corner's readings have already pulled the estimate off).
        let (_, vf, _) = self.spec.motion.at(t - self.t0);
        let v_ft = -e.u.sin() * vf.x + e.u.cos() * vf.y;
        let s_next = e.s + (e.v_t - v_ft - e.omega * (gho.sys.r + gho.sys.h)) * LOOKAHEAD;
        if s_next >= lo && s_next <= hi && e.s >= lo && e.s <= hi {
            return Ok(out);
        }
        let start = if e.s >= lo && e.s <= hi {
            Start::Edge { e: *edge, s: e.s }
        } else {
            // Past the end: the contact is on the corner there.
            Start::Vertex { k: if e.s > hi { (*edge + 1) % self.n_vertices } else { *edge }, theta: st.theta }
        };
        let k = self.spec.readings.len() - 1;
        let tk = t - self.t0;
        let Some(tr) = predict(&self.spec, tk, start, e.u, &st) else { return Ok(out) };
        let (edge, stats) = (*edge, gho.stats);
        self.n_steps += stats.n_steps;
        self.n_ill_conditioned += stats.n_ill_conditioned;
        self.hand_overs += 1;
        let pf = self.spec.motion.at(tk).0;
        self.phase = Phase::Sim(Box::new(Sim {
            k,
            tk,
            pf,
            start,
            u: e.u,
            st,
            tr,
            edge,
            fitted: false,
            left: false,
            again: false,
        }));
        Ok(out)
    }

    fn on_prediction(&mut self, t: f64, u: f64) -> Result<StreamEstimate> {
        let Phase::Sim(sim) = &mut self.phase else { return Ok(self.last) };
        let tau = t - self.t0 - sim.tk;
        if !sim.fitted && tau >= FIT_HORIZON {
            // The hand-over state fitted to the readings since.
            sim.fitted = true;
            if let Some((start, u0, st, _)) = fit_start(&self.spec, sim.k, sim.start, sim.u, &sim.st, FIT_HORIZON) {
                if let Some(tr) = predict(&self.spec, sim.tk, start, u0, &st) {
                    (sim.start, sim.u, sim.st, sim.tr) = (start, u0, st, tr);
                }
            }
        }
        if sim.tr.t.last().is_none_or(|&end| end < tau) {
            // Past the prediction's end: predicted again, twice as far (a
            // failure keeps the last sample).
            let span = 2.0 * tau.max(SPAN);
            if let Some(tr) = predict_for(&self.spec, sim.tk, sim.start, sim.u, &sim.st, span) {
                sim.tr = tr;
            }
        }
        let (est, state, feature, mode) = sample(&sim.tr, tau, sim.tk);
        let out = StreamEstimate {
            estimate: Estimate { t: t - self.t0, ..est }.shifted(self.t0),
            state: shift(state, sim.pf),
            feature,
        };
        sim.left |= feature != Feature::Edge(sim.edge);
        let model_holds = match self.spec.cfg.model {
            ObserverModel::Frictionless => true,
            ObserverModel::Rolling => mode == Mode::Rolling,
        };
        let Feature::Edge(e2) = feature else { return Ok(out) };
        let drift = wrap_angle(est.u - u).abs() > FOLLOW * self.spec.track_tol;
        let checked = !sim.again || sim.fitted;
        if !(model_holds && checked && tau > 0.0 && ((sim.left && drift) || (!sim.left && tau >= STAY))) {
            return Ok(out);
        }
        let tk = t - self.t0;
        let pf = self.spec.motion.at(tk).0;
        let sys = self.spec.system(e2)?;
        let (_, vf, _) = self.spec.motion.at(tk);
        let v_ft = -est.u.sin() * vf.x + est.u.cos() * vf.y;
        let s_next = est.s + (est.v_t - v_ft - est.omega * (sys.r + sys.h)) * LOOKAHEAD;
        if !(s_next >= sys.s_range.0 && s_next <= sys.s_range.1) {
            // Near the edge's end an observer started now would be pulled
            // off by the corner's readings before it could hand over: the
            // prediction starts again from here, to be fitted.
            let (start, st) = (Start::Edge { e: e2, s: est.s }, shift(state, sim.pf));
            if let Some(tr) = predict(&self.spec, tk, start, est.u, &st) {
                let k = self.spec.readings.len() - 1;
                **sim = Sim { k, tk, pf, start, u: est.u, st, tr, edge: e2, fitted: false, left: false, again: true };
                return Ok(out);
            }
        }
        // An observer on the edge from the predicted estimate (its contact
        // too: the reading that drifted may already be off the edge).
        let gho = self.observer_at(t, u, e2, (est.s, est.omega, est.v_t))?.with_contact(est.u);
        let e = gho.current();
        let out = StreamEstimate { estimate: e, state: shift(gho.object_state(&e), pf), feature };
        self.phase = Phase::Edge { gho: Box::new(gho), edge: e2, since: t, pf, first: false };
        Ok(out)
    }

    /// A GHO observer on `edge` from the reading `(t, u)` with the estimate
    /// `seed`, in the readings' time; its finger frame's origin at the
    /// finger's position then.
    fn observer_at(&self, t: f64, u: f64, edge: usize, seed: (f64, f64, f64)) -> Result<Gho> {
        // (strictly inside the edge: a seed outside is taken for no seed)
        let (lo, hi) = self.spec.system(edge)?.s_range;
        let pad = 1e-9 * (hi - lo);
        let seed = (seed.0.clamp(lo + pad, hi - pad), seed.1, seed.2);
        let ti = t - self.t0;
        let (_, vf, rest) = self.spec.motion.after(ti);
        let end = self.spec.motion.pieces.last().map_or(ti, |p| p.t1);
        let sub = ObserveSpec {
            motion: FingerMotion::new(vf, &rest, end - ti),
            readings: Readings::new(vec![t], vec![u], 1)?,
            edge: Some(edge),
            estimate: Some(seed),
            ..self.spec.clone()
        };
        Ok(sub.start(edge)?.with_origin(t))
    }
}

/// The prediction from `tk` over [`SPAN`], sampled at the readings'
/// median spacing so far.
fn predict(spec: &ObserveSpec, tk: f64, start: Start, u: f64, st: &ObjectState) -> Option<Trajectory> {
    predict_for(spec, tk, start, u, st, SPAN)
}

fn predict_for(spec: &ObserveSpec, tk: f64, start: Start, u: f64, st: &ObjectState, span: f64) -> Option<Trajectory> {
    let dt = median_spacing(spec.readings.t()).clamp(1e-5, 0.05);
    let n = (span / dt).ceil() as usize;
    let times: Vec<f64> = (0..=n).map(|j| j as f64 * dt).collect();
    simulate_at_times(spec, tk, start, u, st, &times)
}

fn median_spacing(t: &[f64]) -> f64 {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).filter(|x| *x > 0.0).collect();
    if d.is_empty() {
        return 1e-3;
    }
    let m = d.len() / 2;
    d.select_nth_unstable_by(m, f64::total_cmp);
    d[m]
}

/// The prediction `tr` at `tau` after its start (linear between samples
/// on the same feature), as an estimate (times from the first reading),
/// the object's state (finger frame at the start), the feature and mode.
fn sample(tr: &Trajectory, tau: f64, tk: f64) -> (Estimate, ObjectState, Feature, Mode) {
    let n = tr.t.len();
    let m = tr.t.partition_point(|&x| x <= tau).saturating_sub(1).min(n - 1);
    let m1 = (m + 1).min(n - 1);
    let w = if m1 > m && tr.feature[m1] == tr.feature[m] && tr.t[m1] > tr.t[m] {
        ((tau - tr.t[m]) / (tr.t[m1] - tr.t[m])).clamp(0.0, 1.0)
    } else {
        0.0
    };
    // (w = 0 at a feature change, where the next sample's s may be NaN)
    let lerp = |a: &[f64]| if w > 0.0 { a[m] + w * (a[m1] - a[m]) } else { a[m] };
    let u = if w > 0.0 { tr.u[m] + w * wrap_angle(tr.u[m1] - tr.u[m]) } else { tr.u[m] };
    let st = ObjectState {
        x: lerp(&tr.x),
        y: lerp(&tr.y),
        theta: lerp(&tr.theta),
        vx: lerp(&tr.vx),
        vy: lerp(&tr.vy),
        omega: lerp(&tr.omega),
    };
    let v_t = -u.sin() * st.vx + u.cos() * st.vy;
    let e = Estimate { t: tk + tau, u, s: lerp(&tr.s), omega: st.omega, v_t };
    (e, st, tr.feature[m], tr.mode[m])
}

fn shift(s: ObjectState, p: Vec2) -> ObjectState {
    ObjectState { x: s.x + p.x, y: s.y + p.y, ..s }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::ObserveProblem;
    use crate::scenario::Scenario;
    use crate::simulate::simulate_at;

    /// Test 2 of `benchmarks/study_gho_corners.py` (seed 0): frictionless,
    /// edge 2 -> corner 2 (1.36 s) -> edge 1 (1.51 s) -> corner 1 (1.84 s),
    /// where the contact breaks.
    const PUSH: &str = r#"{"finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "mass": 0.1, "vertices": [[0.02413756289371631, 0.0016284777297991685],
            [-0.019232686156244044, 0.017151042574034072], [-0.02449703248175103, 0.00178595680659828],
            [-0.0218750027050431, -0.013822744654674252], [0.02040282352366139, -0.013487153188563786]]},
        "support_friction": 0.24205591858328848, "contact_friction": 0.0,
        "contact": {"edge": 2, "s": -2.453177158799109e-05, "u": 1.3661639822195775},
        "object_velocity": {"omega": -0.9023823119394918, "v_t": 0.003627557275131179},
        "finger_velocity": [0.0, 0.05], "finger_motion": [{"duration": 2.3, "acceleration": [0.0, 0.0]}],
        "duration": 2.2, "sample_rate": 200}"#;

    fn streamed(follow: bool) -> (Trajectory, Vec<StreamEstimate>, usize) {
        let sc = Scenario::from_json_str(PUSH).unwrap();
        let tr = simulate_at(&sc, &sc.sample_times()).unwrap();
        let keep: Vec<usize> = (0..tr.len()).filter(|&i| tr.u[i].is_finite()).collect();
        let problem: serde_json::Value = serde_json::from_str(PUSH).unwrap();
        let mut p = problem.as_object().unwrap().clone();
        for k in ["contact", "object_velocity", "duration", "sample_rate"] {
            p.remove(k);
        }
        p.insert("contact".into(), serde_json::json!({"edge": 2}));
        let v = crate::input::Value::from_json_str(&serde_json::Value::Object(p).to_string(), "problem").unwrap();
        let (t0, u0) = (tr.t[keep[0]], tr.u[keep[0]]);
        let mut s = ObserveProblem::for_stream(&v, None, Some(t0), Some(u0)).unwrap().follow_stream().unwrap();
        s.follow = follow;
        let out = keep[1..].iter().map(|&i| s.feed(tr.t[i], tr.u[i]).unwrap()).collect();
        assert!(s.spec.readings.len() <= 2 * KEPT + 1);
        (tr, out, s.hand_overs)
    }

    fn worst_late(tr: &Trajectory, out: &[StreamEstimate]) -> (f64, f64) {
        let t_end = out.last().unwrap().estimate.t;
        let mut worst = (0.0f64, 0.0f64);
        for e in out.iter().filter(|e| e.estimate.t >= t_end - 0.2) {
            let i = tr.t.partition_point(|&x| x < e.estimate.t - 1e-9);
            let dp = (e.state.x - tr.x[i]).hypot(e.state.y - tr.y[i]);
            worst = (worst.0.max(dp), worst.1.max(wrap_angle(e.state.theta - tr.theta[i]).abs()));
        }
        worst
    }

    #[test]
    fn a_long_stream_keeps_a_bounded_window_of_readings() {
        let (tr, _, _) = streamed(false);
        let problem: serde_json::Value = serde_json::from_str(PUSH).unwrap();
        let mut p = problem.as_object().unwrap().clone();
        p.insert("contact".into(), serde_json::json!({"edge": 2}));
        let v = crate::input::Value::from_json_str(&serde_json::Value::Object(p).to_string(), "problem").unwrap();
        let mut s = ObserveProblem::for_stream(&v, None, Some(0.0), Some(tr.u[0])).unwrap().follow_stream().unwrap();
        s.follow = false;
        // 10 s of 2000 Hz readings of the first edge's contact
        for i in 1..20_000 {
            s.feed(i as f64 * 5e-4, tr.u[0]).unwrap();
        }
        let r = &s.spec.readings;
        assert!(r.len() <= 2 * KEPT + 1 && r.t()[0] == 0.0 && *r.t().last().unwrap() == 19_999.0 * 5e-4);
    }

    #[test]
    fn a_stream_across_two_corners_is_followed_to_the_end() {
        let (tr, out, hand_overs) = streamed(true);
        let (dp, dth) = worst_late(&tr, &out);
        assert!(dp < 1e-3 && dth < 1f64.to_radians(), "{dp} m {dth} rad");
        assert!(hand_overs >= 1);
        assert!(out.iter().any(|e| e.feature == Feature::Vertex(2)));
        assert!(out.iter().any(|e| e.feature == Feature::Edge(1)));
        // without following, the estimate stays on edge 2, centimetres off
        let (tr, out, hand_overs) = streamed(false);
        assert_eq!(hand_overs, 0);
        assert!(out.iter().all(|e| e.feature == Feature::Edge(2)));
        assert!(worst_late(&tr, &out).0 > 1e-2);
    }
}
