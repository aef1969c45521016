//! The simulator: a scenario in, a sampled trajectory with events out, in the
//! manner of `scipy.integrate.solve_ivp` (status, success, message).

use crate::geometry::finger::wrap_angle;
use crate::geometry::{Curve, Finger, ObjectShape};
use crate::integrate::{integrate_segment, OdeSystem};
use crate::mechanics::contact::contact_orientation;
use crate::mechanics::contact_friction::{remove_slip, ContactMode, ZERO_SLIP};
use crate::mechanics::finger_motion::Piece;
use crate::mechanics::idx::*;
use crate::mechanics::{initial_state, FingerMotion, Pusher, Rates, NSTATE};
use crate::scenario::{DynamicsPath, Scenario};
use crate::{rotate, Error, Result, Vec2};

/// Contact mode of the finger-object contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Frictionless,
    Rolling,
    Sliding,
}

impl Mode {
    pub fn of(m: ContactMode) -> Mode {
        match m {
            ContactMode::Frictionless => Mode::Frictionless,
            ContactMode::Rolling => Mode::Rolling,
            ContactMode::Sliding { .. } => Mode::Sliding,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Frictionless => "frictionless",
            Mode::Rolling => "rolling",
            Mode::Sliding => "sliding",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// The normal force reached zero: inequality (5) fails.
    ContactBreak,
    /// The contact reached the end of its edge.
    Vertex,
    /// Another part of the object touched the finger.
    SecondContact,
    ModeChange,
    /// The push reached `duration`.
    End,
}

impl EventKind {
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::ContactBreak => "contact_break",
            EventKind::Vertex => "vertex",
            EventKind::SecondContact => "second_contact",
            EventKind::ModeChange => "mode_change",
            EventKind::End => "end",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub t: f64,
    pub kind: EventKind,
    /// Contact edge (polygon) at the event, `None` for an ellipse.
    pub edge: Option<usize>,
    /// For `vertex`: the vertex reached; for `second_contact`: the edge that touched.
    pub feature: Option<usize>,
    /// Contract contact coordinates at the event.
    pub u: f64,
    pub s: f64,
    /// For `mode_change`: the new mode.
    pub mode: Option<Mode>,
}

/// Integration statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SimStats {
    pub n_rhs: usize,
    pub n_steps: usize,
    pub n_rejected: usize,
    /// Largest distance (m) between the integrated pose and the pose the
    /// contact `(u, s)` implies, over the samples (orientation differences
    /// counted at the object's radius): how well (7)-(8) and the rigid-body
    /// motion stayed consistent. The reported pose is the contact's.
    pub max_drift: f64,
}

/// A sampled push: one entry per sample time in every column.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub u: Vec<f64>,
    pub s: Vec<f64>,
    /// Contact edge, -1 for an ellipse object.
    pub edge: Vec<i64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub theta: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub omega: Vec<f64>,
    pub finger_x: Vec<f64>,
    pub finger_y: Vec<f64>,
    pub normal_force: Vec<f64>,
    pub tangential_force: Vec<f64>,
    pub mode: Vec<Mode>,
    pub events: Vec<Event>,
    /// 0: reached `duration`; 1: stopped by an event; -1: integration failed.
    pub status: i32,
    pub message: String,
    /// Conditions worth a user's attention that did not stop the run (the
    /// Theorem 8 case of an unobservable sliding contact).
    pub warnings: Vec<String>,
    pub stats: SimStats,
}

impl Trajectory {
    pub fn success(&self) -> bool {
        self.status >= 0
    }
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Event function indices.
const EV_BREAK: usize = 0;
const EV_START_VERTEX: usize = 1;
const EV_END_VERTEX: usize = 2;
const EV_SECOND: usize = 3;
const EV_REST: usize = 4;
/// Rolling: the force reaches the cone edge; sliding: the slip reaches zero.
const EV_MODE: usize = 5;
/// Mode changes closer together than this (s), several in a row, mean that
/// no mode is consistent: the run stops with a message instead of chattering.
const CHATTER_WINDOW: f64 = 1e-9;
const CHATTER_COUNT: usize = 4;

/// Below this speed (m/s, rotation counted at the object's radius) a
/// decelerating object is taken to have stopped. Friction makes the
/// dynamics stiff like 1/speed near rest, so an explicit method can only
/// approach a stop geometrically; the threshold ends that approach with a
/// position error below 1e-13 m.
const REST_SPEED: f64 = 1e-10;
/// After a start from rest, the rest event is armed this much later (s), once
/// the object has sped up past REST_SPEED.
const REST_ARMING: f64 = 1e-3;

/// The ODE system of one piece of finger motion.
struct PushSystem<'a> {
    pusher: &'a Pusher<'a>,
    piece: Piece,
    /// Edges that can touch the finger other than through the contact's own
    /// vertices (non-convex polygons only), and the centroid-frame vertices.
    others: &'a [usize],
    vertices: &'a [Vec2],
    range: Option<(f64, f64)>,
    /// The rest event is inactive before this time.
    armed_after: f64,
    mode: ContactMode,
    /// A sliding run that starts from zero slip: its slip event is inactive
    /// at this time (the slip is zero there by construction).
    slip_from: f64,
    last: Option<(f64, [f64; NSTATE], Rates)>,
}

impl PushSystem<'_> {
    fn rates(&mut self, t: f64, y: &[f64; NSTATE]) -> Result<Rates> {
        if let Some((tl, yl, r)) = &self.last {
            if *tl == t && yl == y {
                return Ok(*r);
            }
        }
        let (_, vf, af) = self.piece.at(t);
        let r = self.pusher.rates(y, vf, af, self.mode)?;
        self.last = Some((t, *y, r));
        Ok(r)
    }

    /// Smallest clearance between the finger and the edges in `others`, in
    /// the finger's normalised frame, and the edge attaining it.
    fn second_clearance(&self, t: f64, y: &[f64; NSTATE]) -> (f64, usize) {
        let (pf, _, _) = self.piece.at(t);
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let n = self.vertices.len();
        let w = |i: usize| pos + rotate(y[THETA], self.vertices[i % n]);
        let mut best = (f64::INFINITY, usize::MAX);
        for &j in self.others {
            let c = self.pusher.finger.segment_clearance(w(j), w(j + 1));
            if c < best.0 {
                best = (c, j);
            }
        }
        best
    }
}

impl OdeSystem<NSTATE> for PushSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64; NSTATE], dy: &mut [f64; NSTATE]) -> Result<()> {
        *dy = self.rates(t, y)?.dy;
        Ok(())
    }

    fn n_events(&self) -> usize {
        6
    }

    fn events(&mut self, t: f64, y: &[f64; NSTATE], out: &mut [f64]) {
        // A failed evaluation shows as a break: the integrator then stops on
        // it and the rhs reports the failure.
        let rates = self.rates(t, y);
        out[EV_BREAK] = match rates {
            // Resting contact with no push is not a break.
            Ok(r) if at_rest(y) && r.lambda == 0.0 => 1.0,
            Ok(r) => r.lambda,
            Err(_) => -1.0,
        };
        out[EV_MODE] = match (self.mode, rates) {
            (ContactMode::Frictionless, _) | (_, Err(_)) => 1.0,
            // Resting contact with no push: no force, no cone to leave.
            (ContactMode::Rolling, Ok(r)) if r.lambda == 0.0 && r.tau == 0.0 => 1.0,
            (ContactMode::Rolling, Ok(r)) => self.pusher.mu_c * r.lambda - r.tau.abs(),
            (ContactMode::Sliding { .. }, _) if t <= self.slip_from => 1.0,
            (ContactMode::Sliding { sigma }, _) => {
                let (_, vf, _) = self.piece.at(t);
                -sigma * self.pusher.slip(y, vf)
            }
        };
        let (lo, hi) = self.range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        out[EV_START_VERTEX] = if lo.is_finite() { y[S] - lo } else { 1.0 };
        out[EV_END_VERTEX] = if hi.is_finite() { hi - y[S] } else { 1.0 };
        out[EV_SECOND] = if self.others.is_empty() { 1.0 } else { self.second_clearance(t, y).0 };
        out[EV_REST] = if t < self.armed_after {
            1.0
        } else {
            let w = y[OMEGA] * self.pusher.object.radius();
            (y[VX] * y[VX] + y[VY] * y[VY] + w * w).sqrt() - REST_SPEED
        };
    }
}

/// Simulates a push. `Err` only for a scenario that turns out invalid when
/// set up (the object overlapping the finger elsewhere, say); numerical
/// failures come back as a trajectory with `status == -1`.
pub fn simulate(sc: &Scenario) -> Result<Trajectory> {
    simulate_at(sc, &sc.sample_times())
}

/// As [`simulate`], sampled at `sample_times` (ascending, within
/// `[0, duration]`) instead of the scenario's `sample_rate`. Used by the
/// observers, which need the state at the reading times only.
pub fn simulate_at(sc: &Scenario, sample_times: &[f64]) -> Result<Trajectory> {
    if let Some(w) = sample_times.windows(2).position(|w| !(w[0] <= w[1])) {
        return Err(Error::invalid("sample_times", format!("must be ascending (entry {})", w + 1)));
    }
    if sample_times.first().is_some_and(|&t| !(t >= 0.0)) || sample_times.last().is_some_and(|&t| !(t <= sc.duration)) {
        return Err(Error::invalid("sample_times", "must lie within [0, duration]"));
    }
    let finger = &sc.finger;
    let object = &sc.object;
    let edge = sc.contact.edge;
    let fast = sc.dynamics == DynamicsPath::Auto;
    let pusher = Pusher::new(finger, object, edge, sc.support_friction, sc.gravity, fast)?
        .with_contact_friction(sc.contact_friction)?;
    let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
    let (omega0, vt0) = sc.object_velocity.unwrap_or((0.0, 0.0));
    let (pf0, vf0, _) = motion.at(0.0);
    let mut y = initial_state(finger, object, edge, sc.contact.s, sc.contact.u, omega0, vt0, pf0, vf0)?;

    let (vertices, others) = match &object.shape {
        ObjectShape::Polygon(p) if !p.is_convex && !matches!(finger, Finger::Line { .. }) => {
            let n = p.vertices.len();
            // Edges next to the contact edge at a convex vertex can only reach
            // the finger through that vertex (a vertex event), so skip them.
            let others: Vec<usize> = (0..n)
                .filter(|&j| {
                    j != edge
                        && !(j == (edge + n - 1) % n && p.convex_vertex[edge])
                        && !(j == (edge + 1) % n && p.convex_vertex[(edge + 1) % n])
                })
                .collect();
            (p.vertices.clone(), others)
        }
        _ => (Vec::new(), Vec::new()),
    };
    let range = pusher.feature.range();
    let mut tr = Trajectory::default();
    let mut next_sample = 0usize;
    let mut t = 0.0;
    let mut mode: Option<ContactMode> = None;
    let mut recent_changes: Vec<f64> = Vec::new();

    macro_rules! fail {
        ($t:expr, $e:expr) => {{
            tr.status = -1;
            tr.message = format!("integration failed at t = {:.9} s: {}", $t, $e);
            return Ok(tr);
        }};
    }

    for (k, piece) in motion.pieces.iter().enumerate() {
        let mut sys = PushSystem {
            pusher: &pusher,
            piece: *piece,
            others: &others,
            vertices: &vertices,
            range,
            armed_after: 0.0,
            mode: mode.unwrap_or(ContactMode::Frictionless),
            slip_from: f64::NEG_INFINITY,
            last: None,
        };
        if k == 0 && !others.is_empty() {
            let (c, j) = sys.second_clearance(0.0, &y);
            if c <= 0.0 {
                return Err(Error::invalid(
                    "contact",
                    format!("the object overlaps or touches the finger away from the contact (edge {j})"),
                ));
            }
        }
        // The mode at the start and wherever the finger's acceleration
        // jumps (a rolling force can leave the cone there): decided afresh
        // unless the contact slides with a real slip.
        let (_, vf, af) = piece.at(piece.t0);
        let redecide = match mode {
            None => true,
            Some(ContactMode::Frictionless) => false,
            Some(ContactMode::Sliding { .. }) => pusher.slip(&y, vf).abs() <= ZERO_SLIP,
            Some(ContactMode::Rolling) => true,
        };
        if redecide {
            if pusher.mu_c > 0.0 && pusher.slip(&y, vf).abs() <= ZERO_SLIP {
                remove_slip(&pusher, &mut y, vf);
            }
            let (new, r) = match pusher.mode_for_state(&y, vf, af) {
                Ok(x) => x,
                Err(e) => fail!(piece.t0, e),
            };
            if mode.is_some_and(|m| m != new) {
                tr.events.push(mode_event(sc, piece.t0, &y, new));
            }
            set_mode(&mut sys, &mut tr, new, piece.t0, &y, vf, Some(r));
            mode = Some(new);
        }
        let last = k + 1 == motion.pieces.len();
        let hi = sample_times.partition_point(|&ts| if last { ts <= piece.t1 } else { ts <= piece.t1 * (1.0 + 1e-14) });
        // One piece may take several runs: the object can come to rest on
        // the way (the rest event) and start again from rest, and the contact
        // mode can change.
        let mut t0 = piece.t0;
        loop {
            sys.armed_after = if at_rest(&y) { t0 + REST_ARMING } else { t0 };
            let times = &sample_times[next_sample.min(hi)..hi];
            let seg = match integrate_segment(&mut sys, &sc.method, t0, y, piece.t1, times) {
                Ok(seg) => seg,
                Err(e) => fail!(t, format!("(or after) {e}")),
            };
            tr.stats.n_rhs += seg.n_rhs;
            tr.stats.n_steps += seg.n_steps;
            tr.stats.n_rejected += seg.n_rejected;
            for (ts, ys) in &seg.samples {
                push_sample(&mut tr, &mut sys, *ts, ys, sc)?;
            }
            next_sample += seg.samples.len();
            (t, y) = seg.end;
            let Some(ev) = seg.event else { break };
            let (_, vf, af) = sys.piece.at(t);
            if ev.index == EV_REST {
                // Friction has stopped the object (to REST_SPEED): it rests
                // exactly, and either the finger pushes on from rest or it
                // moves away (contact breaks).
                (y[VX], y[VY], y[OMEGA]) = (0.0, 0.0, 0.0);
                sys.last = None;
                match pusher.mode_for_state(&y, vf, af) {
                    Ok((m, r)) if r.lambda >= 0.0 => {
                        if m != sys.mode {
                            tr.events.push(mode_event(sc, t, &y, m));
                        }
                        set_mode(&mut sys, &mut tr, m, t, &y, vf, Some(r));
                        mode = Some(m);
                        t0 = t;
                        continue;
                    }
                    Ok(_) => return Ok(stop(tr, sc, EventKind::ContactBreak, t, &y, None)),
                    Err(e) => fail!(t, e),
                }
            }
            if ev.index == EV_MODE {
                let (new, rates) = match sys.mode {
                    ContactMode::Rolling => match sys.rates(t, &y) {
                        Ok(r) => (ContactMode::Sliding { sigma: r.tau.signum() }, None),
                        Err(e) => fail!(t, e),
                    },
                    _ => {
                        // The slip reached zero (to the event tolerance).
                        remove_slip(&pusher, &mut y, vf);
                        match pusher.resolve_mode(&y, vf, af) {
                            // Sliding on, the same way, across zero slip is
                            // not consistent: a tie, which goes to rolling.
                            Ok((m, _)) if m == sys.mode => (ContactMode::Rolling, None),
                            Ok((m, r)) => (m, Some(r)),
                            Err(e) => fail!(t, e),
                        }
                    }
                };
                recent_changes.push(t);
                if recent_changes.len() >= CHATTER_COUNT
                    && t - recent_changes[recent_changes.len() - CHATTER_COUNT] <= CHATTER_WINDOW
                {
                    tr.status = -1;
                    tr.message = format!(
                        "the contact mode chatters at t = {t:.9} s: neither rolling nor sliding is consistent \
                         (a Painleve-type case of contact friction)"
                    );
                    return Ok(tr);
                }
                tr.events.push(mode_event(sc, t, &y, new));
                set_mode(&mut sys, &mut tr, new, t, &y, vf, rates);
                mode = Some(new);
                t0 = t;
                continue;
            }
            let (kind, feature) = match ev.index {
                EV_BREAK => {
                    // A failed evaluation at the event shows as a break; say so.
                    if let Err(e) = sys.rates(t, &y) {
                        fail!(t, e);
                    }
                    (EventKind::ContactBreak, None)
                }
                EV_START_VERTEX => (EventKind::Vertex, Some(edge)),
                EV_END_VERTEX => (EventKind::Vertex, Some((edge + 1) % vertices_len(sc))),
                _ => (EventKind::SecondContact, Some(sys.second_clearance(t, &y).1)),
            };
            return Ok(stop(tr, sc, kind, t, &y, feature));
        }
    }
    tr.events.push(event(sc, EventKind::End, t, &y, None));
    tr.status = 0;
    tr.message = "the push reached its duration".into();
    Ok(tr)
}

/// Enter `mode` at time `t`: a sliding run that starts from zero slip does
/// not test its slip event at `t`; the first sliding on an edge where
/// Theorem 8's observability fails is reported. `rates`: the new mode's
/// rates at `(t, y)` if known (a start from rest solves a fixed point).
fn set_mode(
    sys: &mut PushSystem,
    tr: &mut Trajectory,
    mode: ContactMode,
    t: f64,
    y: &[f64; NSTATE],
    vf: Vec2,
    rates: Option<Rates>,
) {
    sys.mode = mode;
    sys.last = rates.map(|r| (t, *y, r));
    sys.slip_from = if mode.is_sliding() && sys.pusher.slip(y, vf).abs() <= ZERO_SLIP { t } else { f64::NEG_INFINITY };
    if mode.is_sliding() && sys.pusher.theorem8_distance().is_some_and(|d| d <= THEOREM8_TOL) && tr.warnings.is_empty()
    {
        tr.warnings.push(format!(
            "sliding from t = {t:.6} s with tan(phi) = mu_c = (r + h)/rho for the contact edge: \
             the paper's proof of local observability (Theorem 8) does not apply while it slides \
             (the rank condition still holds through higher Lie derivatives; see pushsense.observability)"
        ));
    }
}

/// `|mu_c - (r+h)/rho|` relative to `(r+h)/rho` below which Theorem 8's
/// degenerate case is reported.
const THEOREM8_TOL: f64 = 1e-6;

fn mode_event(sc: &Scenario, t: f64, y: &[f64; NSTATE], mode: ContactMode) -> Event {
    let mut e = event(sc, EventKind::ModeChange, t, y, None);
    e.mode = Some(Mode::of(mode));
    e
}

fn stop(
    mut tr: Trajectory,
    sc: &Scenario,
    kind: EventKind,
    t: f64,
    y: &[f64; NSTATE],
    feature: Option<usize>,
) -> Trajectory {
    tr.events.push(event(sc, kind, t, y, feature));
    tr.status = 1;
    tr.message = format!("stopped at t = {t:.9} s: {}", kind.as_str());
    tr
}

fn at_rest(y: &[f64; NSTATE]) -> bool {
    y[VX] == 0.0 && y[VY] == 0.0 && y[OMEGA] == 0.0
}

fn vertices_len(sc: &Scenario) -> usize {
    match &sc.object.shape {
        ObjectShape::Polygon(p) => p.vertices.len(),
        ObjectShape::Ellipse { .. } => 1,
    }
}

fn edge_out(sc: &Scenario) -> Option<usize> {
    matches!(sc.object.shape, ObjectShape::Polygon(_)).then_some(sc.contact.edge)
}

fn event(sc: &Scenario, kind: EventKind, t: f64, y: &[f64; NSTATE], feature: Option<usize>) -> Event {
    Event { t, kind, edge: edge_out(sc), feature, u: sc.finger.sensor_u(y[U]), s: y[S], mode: None }
}

fn push_sample(tr: &mut Trajectory, sys: &mut PushSystem, t: f64, y: &[f64; NSTATE], sc: &Scenario) -> Result<()> {
    let (pf, _, _) = sys.piece.at(t);
    let (lambda, tau) = sys.rates(t, y).map(|r| (r.lambda, r.tau)).unwrap_or((f64::NAN, f64::NAN));
    // The pose implied by the contact (eq 6 and the coincidence of the
    // contact points), on the integrated orientation's branch.
    let fl = sc.finger.local(y[U]);
    let bl = sys.pusher.feature.local(y[S]);
    let th = y[THETA] + wrap_angle(contact_orientation(fl.d1, bl.d1) - y[THETA]);
    let pos = pf + fl.p - rotate(th, bl.p);
    let drift = ((th - y[THETA]).abs() * sc.object.radius()).max((pos - Vec2::new(y[X], y[Y])).norm());
    tr.stats.max_drift = tr.stats.max_drift.max(drift);
    tr.t.push(t);
    tr.u.push(sc.finger.sensor_u(y[U]));
    tr.s.push(y[S]);
    tr.edge.push(edge_out(sc).map_or(-1, |e| e as i64));
    tr.x.push(pos.x);
    tr.y.push(pos.y);
    tr.theta.push(th);
    tr.vx.push(y[VX]);
    tr.vy.push(y[VY]);
    tr.omega.push(y[OMEGA]);
    tr.finger_x.push(pf.x);
    tr.finger_y.push(pf.y);
    tr.normal_force.push(if lambda.is_finite() { lambda * sc.object.mass.mass } else { 0.0 });
    tr.tangential_force.push(if tau.is_finite() { tau * sc.object.mass.mass } else { 0.0 });
    tr.mode.push(Mode::of(sys.mode));
    Ok(())
}
