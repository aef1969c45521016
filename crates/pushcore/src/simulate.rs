//! The simulator: a scenario in, a sampled trajectory with events out, in the
//! manner of `scipy.integrate.solve_ivp` (status, success, message).

use crate::geometry::finger::wrap_angle;
use crate::geometry::{Curve, Finger, ObjectShape};
use crate::integrate::{integrate_segment, OdeSystem};
use crate::mechanics::contact::contact_orientation;
use crate::mechanics::contact_friction::{remove_slip, ContactMode, ZERO_SLIP};
use crate::mechanics::finger_motion::Piece;
use crate::mechanics::idx::*;
use crate::mechanics::points::{self, Point};
use crate::mechanics::{initial_motion, initial_state, ContactStart, FingerMotion, Pusher, Rates, NSTATE};
use crate::scenario::{DynamicsPath, Scenario, StartFeature};
use crate::{cross, perp, rotate, Error, Result, Vec2};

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
    /// The normal force reached zero: inequality (5) fails; free sliding.
    ContactBreak,
    /// The contact reached a corner (from an edge, or a flush edge lifting
    /// off one corner).
    Vertex,
    /// A corner handed the contact over to an adjacent edge.
    Edge,
    /// A line finger's corner turned until its edge lay flat (an impact).
    Flush,
    /// The finger reached the free object again (an impact).
    Contact,
    /// Another part of the object touched the finger.
    SecondContact,
    ModeChange,
    /// The push reached `duration`.
    End,
}

impl EventKind {
    /// Every kind's name, in the contract's order.
    pub const NAMES: [&'static str; 8] =
        ["vertex", "edge", "flush", "contact_break", "contact", "second_contact", "mode_change", "end"];

    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::ContactBreak => "contact_break",
            EventKind::Vertex => "vertex",
            EventKind::Edge => "edge",
            EventKind::Flush => "flush",
            EventKind::Contact => "contact",
            EventKind::SecondContact => "second_contact",
            EventKind::ModeChange => "mode_change",
            EventKind::End => "end",
        }
    }

    /// The kind named `name`, if any.
    pub fn parse(name: &str) -> Option<EventKind> {
        [
            EventKind::Vertex,
            EventKind::Edge,
            EventKind::Flush,
            EventKind::ContactBreak,
            EventKind::Contact,
            EventKind::SecondContact,
            EventKind::ModeChange,
            EventKind::End,
        ]
        .into_iter()
        .find(|k| k.as_str() == name)
    }
}

/// What touches the finger: a polygon edge (or the ellipse's boundary,
/// index 0), a polygon corner, a polygon edge flush on a line finger, or
/// nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    Edge(usize),
    Vertex(usize),
    Flush(usize),
    None,
}

impl Feature {
    pub fn as_str(self) -> &'static str {
        match self {
            Feature::Edge(_) => "edge",
            Feature::Vertex(_) => "vertex",
            Feature::Flush(_) => "flush",
            Feature::None => "none",
        }
    }

    /// The contract's `edge` (-1 off an edge or flush, and for an ellipse).
    pub fn edge_index(self, polygon: bool) -> i64 {
        match self {
            Feature::Edge(i) | Feature::Flush(i) if polygon => i as i64,
            _ => -1,
        }
    }

    /// The contract's `vertex` (-1 off a corner).
    pub fn vertex_index(self) -> i64 {
        match self {
            Feature::Vertex(k) => k as i64,
            _ => -1,
        }
    }
}

/// A feature as an event names it: `{"feature", "edge", "vertex"}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FeatureRef {
    pub feature: Feature,
    pub edge: i64,
    pub vertex: i64,
}

impl FeatureRef {
    pub fn of(feature: Feature, polygon: bool) -> Self {
        FeatureRef { feature, edge: feature.edge_index(polygon), vertex: feature.vertex_index() }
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
    /// The feature before and after the event.
    pub from: FeatureRef,
    pub to: FeatureRef,
    /// The object's state just after: `x, y, theta, vx, vy, omega`.
    pub state: [f64; 6],
    /// For an impact: the velocities `(vx, vy, omega)` just before it and
    /// the impulse (N s): its magnitude, and its normal and tangential
    /// parts (summed over the contacts).
    pub before: Option<[f64; 3]>,
    pub impulse: Option<Impulse>,
}

/// An impact's impulse (N s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impulse {
    pub magnitude: f64,
    pub normal: f64,
    pub tangential: f64,
}

impl Event {
    /// `feature` under the name its kind gives it: `("vertex", i)` for a
    /// vertex reached, `("feature", j)` for the edge that touched.
    pub fn named_feature(&self) -> Option<(&'static str, usize)> {
        let name = if self.kind == EventKind::Vertex { "vertex" } else { "feature" };
        self.feature.map(|f| (name, f))
    }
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
    /// Contact edge (edge or flush), -1 otherwise and for an ellipse object.
    pub edge: Vec<i64>,
    /// Contact corner, -1 off a corner.
    pub vertex: Vec<i64>,
    /// The feature in contact.
    pub feature: Vec<Feature>,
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

/// The kind of a trajectory column's entries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    Float,
    Int,
    /// A name (the contact mode, the feature).
    Str,
}

impl ColumnKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ColumnKind::Float => "float",
            ColumnKind::Int => "int",
            ColumnKind::Str => "str",
        }
    }
}

/// One column of a trajectory, borrowed.
#[derive(Clone, Copy, Debug)]
pub enum Column<'a> {
    Float(&'a [f64]),
    Int(&'a [i64]),
    Mode(&'a [Mode]),
    Feature(&'a [Feature]),
}

impl Column<'_> {
    pub fn kind(&self) -> ColumnKind {
        match self {
            Column::Float(_) => ColumnKind::Float,
            Column::Int(_) => ColumnKind::Int,
            Column::Mode(_) | Column::Feature(_) => ColumnKind::Str,
        }
    }
    pub fn len(&self) -> usize {
        match self {
            Column::Float(c) => c.len(),
            Column::Int(c) => c.len(),
            Column::Mode(c) => c.len(),
            Column::Feature(c) => c.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Number of columns of a trajectory.
pub const N_COLUMNS: usize = 17;

impl Trajectory {
    /// The columns, one entry per sample, in the contract's order: the one
    /// list of them that every output (the binding, files) walks.
    pub fn columns(&self) -> [(&'static str, Column<'_>); N_COLUMNS] {
        [
            ("t", Column::Float(&self.t)),
            ("u", Column::Float(&self.u)),
            ("s", Column::Float(&self.s)),
            ("edge", Column::Int(&self.edge)),
            ("vertex", Column::Int(&self.vertex)),
            ("feature", Column::Feature(&self.feature)),
            ("x", Column::Float(&self.x)),
            ("y", Column::Float(&self.y)),
            ("theta", Column::Float(&self.theta)),
            ("vx", Column::Float(&self.vx)),
            ("vy", Column::Float(&self.vy)),
            ("omega", Column::Float(&self.omega)),
            ("finger_x", Column::Float(&self.finger_x)),
            ("finger_y", Column::Float(&self.finger_y)),
            ("normal_force", Column::Float(&self.normal_force)),
            ("tangential_force", Column::Float(&self.tangential_force)),
            ("mode", Column::Mode(&self.mode)),
        ]
    }

    /// Names and kinds of the columns, in order.
    pub fn column_kinds() -> [(&'static str, ColumnKind); N_COLUMNS] {
        Trajectory::default().columns().map(|(name, c)| (name, c.kind()))
    }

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

/// Event function indices. Their meaning depends on the feature:
/// - edge: break (normal force), start and end of the edge, second contact;
/// - vertex: break, the finger's normal reaching the cone side of the
///   previous and of the next edge, another part touching (a line finger's
///   neighbouring corner landing: flush);
/// - flush: the normal force at the edge's first corner, at its second;
/// - none: the gap to the finger (contact regained).
const EV_BREAK: usize = 0;
const EV_START_VERTEX: usize = 1;
const EV_END_VERTEX: usize = 2;
const EV_SECOND: usize = 3;
const EV_REST: usize = 4;
/// Rolling: the force reaches the cone edge; sliding: the slip reaches zero.
const EV_MODE: usize = 5;
const N_EVENTS: usize = 6;
/// Mode changes closer together than this (s), several in a row, mean that
/// no mode is consistent: the run stops with a message instead of chattering.
const CHATTER_WINDOW: f64 = 1e-9;
const CHATTER_COUNT: usize = 4;
/// Feature hand-overs closer together than this (s), this many in a row,
/// mean that neither feature is consistent (a grazing corner): the run
/// stops with a message.
const HANDOVER_WINDOW: f64 = 1e-9;
const HANDOVER_COUNT: usize = 8;

/// Below this speed (m/s, rotation counted at the object's radius) a
/// decelerating object is taken to have stopped. Friction makes the
/// dynamics stiff like 1/speed near rest, so an explicit method can only
/// approach a stop geometrically; the threshold ends that approach with a
/// position error below 1e-13 m.
const REST_SPEED: f64 = 1e-10;
/// The free object's gap (in the finger's normalised frame, or m for a
/// line finger) must fall this far below zero for a touch: a gap that
/// rounds to zero as the finger leaves a contact is not a new one. 1e-14
/// of the finger's size is far below any tolerance of the contact.
const GAP_SLACK: f64 = 1e-14;

/// A line finger regaining contact at a corner lands flush at once when the
/// corner's neighbour would touch within this time (s): two corners that
/// touch within the event tolerance make one two-point impact.
const TOUCH_TIME_TOL: f64 = 1e-9;

/// A flush landing whose leaving corner would leave the line slower than
/// this (m/s) lands flush on both corners.
const FLUSH_SETTLE_SPEED: f64 = 1e-7;
/// A contact that breaks with the object this close to rest (its stopping
/// distance under support friction below this, m) leaves it at rest: the
/// break and the stop coincide, and the friction's direction, undefined
/// at rest, must not pull it back against the finger.
const STOP_AT_BREAK: f64 = 1e-12;
/// A free object whose velocity turns a right angle from where its run
/// started, by then slower than this fraction of its speed there, has
/// stopped: translation and rotation of a sliding body die out together,
/// so near the stop the velocity's direction settles and its projection
/// on an earlier velocity changes sign at the stop itself (to the
/// integrator's accuracy).
const FREE_STOP: f64 = 1e-6;
/// After a start from rest, the rest event is armed this much later (s), once
/// the object has sped up past REST_SPEED.
const REST_ARMING: f64 = 1e-3;

/// The rates of the active feature: `r.lambda`, `r.tau` are the totals
/// over its contacts; `la`, `lb` the normal forces at a flush edge's first
/// and second corner.
#[derive(Clone, Copy, Debug)]
struct Eval {
    r: Rates,
    la: f64,
    lb: f64,
}

/// The ODE system of one piece of finger motion on one feature.
struct PushSystem<'a> {
    setup: &'a Setup<'a>,
    piece: Piece,
    feature: Feature,
    /// The rest event is inactive before this time.
    armed_after: f64,
    mode: ContactMode,
    /// A sliding run that starts from zero slip: its slip event is inactive
    /// at this time (the slip is zero there by construction).
    slip_from: f64,
    /// The event that a hand-over starts on (its function is zero there):
    /// inactive at that time.
    entry_mask: Option<(usize, f64)>,
    /// Free sliding: the velocity `(vx, vy, omega * radius)` where the run
    /// started. The rest event is the velocity's projection on it: it
    /// changes sign where friction stops the object (an explicit method
    /// never lands on the stop itself, where the friction's direction jumps).
    rest_ref: Option<[f64; 3]>,
    last: Option<CachedRates>,
}

/// The rates last evaluated, at `(t, y)`: the event functions and the
/// right-hand side ask for the same point in turn.
struct CachedRates {
    t: f64,
    y: [f64; NSTATE],
    ev: Eval,
}

impl<'a> PushSystem<'a> {
    fn pusher(&self) -> &'a Pusher<'a> {
        let i = match self.feature {
            Feature::Edge(i) => i,
            _ => 0,
        };
        &self.setup.pushers[i]
    }

    fn rates(&mut self, t: f64, y: &[f64; NSTATE]) -> Result<Eval> {
        if let Some(c) = &self.last {
            if c.t == t && c.y == *y {
                return Ok(c.ev);
            }
        }
        let (_, vf, af) = self.piece.at(t);
        let ev = self.setup.eval(self.feature, y, vf, af, self.mode)?;
        self.last = Some(CachedRates { t, y: *y, ev });
        Ok(ev)
    }

    /// Smallest clearance between the finger and the edges in `others`, in
    /// the finger's normalised frame, and the edge attaining it.
    fn second_clearance(&self, t: f64, y: &[f64; NSTATE], others: &[usize]) -> (f64, usize) {
        let (pf, _, _) = self.piece.at(t);
        let g = &self.setup.geo;
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let n = g.vertices.len();
        let w = |i: usize| pos + rotate(y[THETA], g.vertices[i % n]);
        let mut best = (f64::INFINITY, usize::MAX);
        for &j in others {
            let c = self.setup.finger().segment_clearance(w(j), w(j + 1));
            if c < best.0 {
                best = (c, j);
            }
        }
        best
    }

    fn slip(&self, t: f64, y: &[f64; NSTATE]) -> f64 {
        let (pf, vf, _) = self.piece.at(t);
        self.setup.slip(self.feature, y, pf, vf)
    }
}

impl OdeSystem<NSTATE> for PushSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64; NSTATE], dy: &mut [f64; NSTATE]) -> Result<()> {
        *dy = self.rates(t, y)?.r.dy;
        Ok(())
    }

    fn n_events(&self) -> usize {
        N_EVENTS
    }

    fn events(&mut self, t: f64, y: &[f64; NSTATE], out: &mut [f64]) {
        // A failed evaluation shows as a break: the integrator then stops on
        // it and the rhs reports the failure.
        let ev = self.rates(t, y).ok();
        let mu_c = self.setup.mu_c();
        out[EV_BREAK] = match (self.feature, ev) {
            (Feature::None, _) => {
                let (pf, _, _) = self.piece.at(t);
                self.setup.free_gap(y, pf).0 + GAP_SLACK
            }
            // Resting contact with no push is not a break.
            (_, Some(e)) if at_rest(y) && e.r.lambda == 0.0 => 1.0,
            (Feature::Flush(_), Some(e)) => e.la,
            (_, Some(e)) => e.r.lambda,
            (_, None) => -1.0,
        };
        out[EV_MODE] = match (self.mode, ev) {
            _ if self.feature == Feature::None => 1.0,
            (ContactMode::Frictionless, _) | (_, None) => 1.0,
            // Resting contact with no push: no force, no cone to leave.
            (ContactMode::Rolling, Some(e)) if e.r.lambda == 0.0 && e.r.tau == 0.0 => 1.0,
            (ContactMode::Rolling, Some(e)) => mu_c * e.r.lambda - e.r.tau.abs(),
            (ContactMode::Sliding { .. }, _) if t <= self.slip_from => 1.0,
            (ContactMode::Sliding { sigma }, _) => -sigma * self.slip(t, y),
        };
        (out[EV_START_VERTEX], out[EV_END_VERTEX], out[EV_SECOND]) = (1.0, 1.0, 1.0);
        match self.feature {
            Feature::Edge(i) => {
                let (lo, hi) = self.setup.ranges[i].unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                out[EV_START_VERTEX] = if lo.is_finite() { y[S] - lo } else { 1.0 };
                out[EV_END_VERTEX] = if hi.is_finite() { hi - y[S] } else { 1.0 };
                let others = &self.setup.geo.others[i.min(self.setup.geo.others.len().saturating_sub(1))];
                if !others.is_empty() {
                    out[EV_SECOND] = self.second_clearance(t, y, others).0;
                }
            }
            Feature::Vertex(k) => {
                let (pf, _, _) = self.piece.at(t);
                if self.setup.is_line() {
                    out[EV_SECOND] = self.setup.line_vertex_gap(y, pf, k).0;
                } else {
                    (out[EV_START_VERTEX], out[EV_END_VERTEX]) = self.setup.cone_sides(y, k);
                    let others = &self.setup.geo.vertex_others[k];
                    if !others.is_empty() {
                        out[EV_SECOND] = self.second_clearance(t, y, others).0;
                    }
                }
            }
            Feature::Flush(i) => {
                out[EV_START_VERTEX] = match ev {
                    Some(e) if at_rest(y) && e.r.lambda == 0.0 => 1.0,
                    Some(e) => e.lb,
                    None => -1.0,
                };
                if !self.setup.geo.convex {
                    let (pf, _, _) = self.piece.at(t);
                    out[EV_SECOND] = self.setup.flush_other_gap(y, pf, i).0;
                }
            }
            Feature::None => {}
        }
        out[EV_REST] = if self.feature == Feature::None {
            match self.rest_ref {
                Some(r) => {
                    let w = y[OMEGA] * self.setup.radius;
                    (y[VX] * r[0] + y[VY] * r[1] + w * r[2]) / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
                }
                None => 1.0,
            }
        } else if t < self.armed_after {
            1.0
        } else {
            let w = y[OMEGA] * self.setup.radius;
            (y[VX] * y[VX] + y[VY] * y[VY] + w * w).sqrt() - REST_SPEED
        };
        if let Some((i, tm)) = self.entry_mask {
            if t <= tm {
                out[i] = 1.0;
            }
        }
    }
}

/// Simulates a push. `Err` only for a scenario that turns out invalid when
/// set up (the object overlapping the finger elsewhere, say); numerical
/// failures come back as a trajectory with `status == -1`.
///
/// ```
/// use pushcore::scenario::Scenario;
/// use pushcore::simulate::{simulate, EventKind};
///
/// // A disk finger (1 cm radius) pushes a 4 cm square from rest, at the
/// // middle of its edge 0 (`s` runs from -0.02 to 0.02 along it).
/// let sc = Scenario::from_json_str(
///     r#"{
///         "finger": {"type": "disk", "radius": 0.01},
///         "object": {"type": "polygon", "mass": 0.1,
///                    "vertices": [[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]]},
///         "support_friction": 0.3,
///         "contact": {"edge": 0, "s": 0.0, "u": 1.5707963267948966},
///         "finger_motion": [{"duration": 0.2, "acceleration": [0.0, 0.5]}],
///         "duration": 0.2,
///         "sample_rate": 50
///     }"#,
/// )?;
/// let tr = simulate(&sc)?;
/// assert!(tr.success());
/// assert_eq!(tr.len(), 11); // t = 0, 0.02, ..., 0.2
/// assert_eq!(tr.events.last().map(|e| e.kind), Some(EventKind::End));
/// # Ok::<(), pushcore::Error>(())
/// ```
pub fn simulate(sc: &Scenario) -> Result<Trajectory> {
    simulate_at(sc, &sc.sample_times())
}

/// As [`simulate`], sampled at `sample_times` (ascending, within
/// `[0, duration]`) instead of the scenario's `sample_rate`. Used by the
/// observers, which need the state at the reading times only.
pub fn simulate_at(sc: &Scenario, sample_times: &[f64]) -> Result<Trajectory> {
    // The steps: `check_sample_times`; `Setup::new` (the pushers of every
    // edge, the finger's motion, the initial state and feature); then, for
    // each piece of the finger's motion, `Run::enter_piece` (the contact
    // mode at its start) and `Run::run_piece` (integration runs from event
    // to event, each event handing the contact over or changing its mode);
    // an event named in `stop_on` ends the push early.
    check_sample_times(sc, sample_times)?;
    let setup = Setup::new(sc)?;
    let mut run = Run::new(setup.y0, setup.feature0);
    let mut tr = Trajectory::default();
    match run.push(sc, &setup, sample_times, &mut tr) {
        Ok(()) => {
            let (pf, _, _) = setup.motion.at(run.t);
            let f = run.feature;
            tr.events.push(setup.event(EventKind::End, run.t, &run.y, pf, f, f));
            tr.status = 0;
            tr.message = "the push reached its duration".into();
            Ok(tr)
        }
        Err(Halt::Invalid(e)) => Err(e),
        Err(Halt::Failed { t, why }) => {
            tr.status = -1;
            tr.message = format!("integration failed at t = {t:.9} s: {why}");
            Ok(tr)
        }
        Err(Halt::Chatter { t }) => {
            tr.status = -1;
            tr.message = format!(
                "the contact mode chatters at t = {t:.9} s: neither rolling nor sliding is consistent \
                 (a Painleve-type case of contact friction)"
            );
            Ok(tr)
        }
        Err(Halt::Event(ev)) => {
            let t = ev.t;
            let kind = ev.kind;
            tr.events.push(*ev);
            tr.status = 1;
            tr.message = format!("stopped at t = {t:.9} s: {}", kind.as_str());
            Ok(tr)
        }
    }
}

/// The sample times must be ascending and within `[0, duration]` (NaN fails
/// every comparison, so it is rejected too).
fn check_sample_times(sc: &Scenario, sample_times: &[f64]) -> Result<()> {
    if let Some(w) = sample_times.windows(2).position(|w| !(w[0] <= w[1])) {
        return Err(Error::invalid("sample_times", format!("must be ascending (entry {})", w + 1)));
    }
    let before_start = sample_times.first().is_some_and(|&t| !(t >= 0.0));
    let after_end = sample_times.last().is_some_and(|&t| !(t <= sc.duration));
    if before_start || after_end {
        return Err(Error::invalid("sample_times", "must lie within [0, duration]"));
    }
    Ok(())
}

/// The polygon's geometry (all empty for an ellipse): centroid-frame
/// vertices, outward edge normals, convexity, and for a non-convex polygon
/// the edges that can touch a disk or ellipse finger other than through
/// the contact's own corners.
struct Geometry {
    vertices: Vec<Vec2>,
    /// Outward unit normal of each edge (body frame).
    normals: Vec<Vec2>,
    convex: bool,
    /// Per contact edge: the other edges that can touch (non-convex only).
    others: Vec<Vec<usize>>,
    /// Per corner: the edges not adjacent to it (non-convex only).
    vertex_others: Vec<Vec<usize>>,
}

impl Geometry {
    fn of(sc: &Scenario) -> Self {
        match &sc.object.shape {
            ObjectShape::Polygon(p) => {
                let n = p.vertices.len();
                let line = matches!(sc.finger, Finger::Line { .. });
                let nonconvex = !p.is_convex && !line;
                // Edges next to the contact edge at a convex vertex can only
                // reach the finger through that vertex (a vertex event), so
                // skip them.
                let others = (0..n)
                    .map(|edge| {
                        if !nonconvex {
                            return Vec::new();
                        }
                        (0..n)
                            .filter(|&j| {
                                j != edge
                                    && !(j == (edge + n - 1) % n && p.convex_vertex[edge])
                                    && !(j == (edge + 1) % n && p.convex_vertex[(edge + 1) % n])
                            })
                            .collect()
                    })
                    .collect();
                let vertex_others = (0..n)
                    .map(|k| {
                        if !nonconvex {
                            return Vec::new();
                        }
                        (0..n).filter(|&j| j != k && j != (k + n - 1) % n).collect()
                    })
                    .collect();
                Geometry {
                    vertices: p.vertices.clone(),
                    normals: p.edges.iter().map(|e| Vec2::new(e.e.y, -e.e.x)).collect(),
                    convex: p.is_convex,
                    others,
                    vertex_others,
                }
            }
            ObjectShape::Ellipse { .. } => Geometry {
                vertices: Vec::new(),
                normals: Vec::new(),
                convex: true,
                others: vec![Vec::new()],
                vertex_others: Vec::new(),
            },
        }
    }
}

/// What the push is set up with once: the dynamics of every feature, the
/// finger's motion, the initial state and feature, the polygon's geometry.
struct Setup<'a> {
    sc: &'a Scenario,
    /// One pusher per object feature (edge, or the ellipse's boundary).
    pushers: Vec<Pusher<'a>>,
    motion: FingerMotion,
    y0: [f64; NSTATE],
    feature0: Feature,
    geo: Geometry,
    /// Each feature's parameter range (`None`: unbounded, an ellipse).
    ranges: Vec<Option<(f64, f64)>>,
    radius: f64,
    polygon: bool,
}

impl<'a> Setup<'a> {
    fn new(sc: &'a Scenario) -> Result<Self> {
        let fast = sc.dynamics == DynamicsPath::Auto;
        let n = sc.object.n_features();
        let mut pushers = Vec::with_capacity(n);
        for i in 0..n {
            pushers.push(
                Pusher::new(&sc.finger, &sc.object, i, sc.support_friction, sc.gravity, fast)?
                    .with_contact_friction(sc.contact_friction)?,
            );
        }
        let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
        let ranges = pushers.iter().map(|p| p.feature.range()).collect();
        let mut setup = Setup {
            sc,
            pushers,
            motion,
            y0: [0.0; NSTATE],
            feature0: Feature::Edge(sc.contact.edge),
            geo: Geometry::of(sc),
            ranges,
            radius: sc.object.radius(),
            polygon: matches!(sc.object.shape, ObjectShape::Polygon(_)),
        };
        let (y0, f0) = setup.initial()?;
        setup.y0 = y0;
        setup.feature0 = f0;
        setup.check_clear_at_start()?;
        Ok(setup)
    }

    fn finger(&self) -> &'a Finger {
        &self.sc.finger
    }

    fn is_line(&self) -> bool {
        matches!(self.sc.finger, Finger::Line { .. })
    }

    fn mu_c(&self) -> f64 {
        self.sc.contact_friction
    }

    fn rho2(&self) -> f64 {
        self.pushers[0].rho2()
    }

    /// The initial state and feature from the scenario's `contact`.
    fn initial(&self) -> Result<([f64; NSTATE], Feature)> {
        let sc = self.sc;
        let (omega, v_t) = sc.object_velocity.unwrap_or((0.0, 0.0));
        let (finger_pos, finger_vel, _) = self.motion.at(0.0);
        match sc.contact.start {
            StartFeature::Edge => {
                let start = ContactStart {
                    edge: sc.contact.edge,
                    s: sc.contact.s,
                    u: sc.contact.u,
                    omega,
                    v_t,
                    finger_pos,
                    finger_vel,
                };
                Ok((initial_state(&sc.finger, &sc.object, &start)?, Feature::Edge(sc.contact.edge)))
            }
            StartFeature::Vertex { vertex: k, theta } => {
                let up = sc.finger.param_from_u(sc.contact.u);
                let fl = sc.finger.local(up);
                let rb = rotate(theta, self.geo.vertices[k]);
                let pos = finger_pos + fl.p - rb;
                let y = start_state(&fl, up, 0.0, theta, pos, rb, omega, v_t, finger_vel);
                // The finger's normal must lie in the corner's cone of normals
                // (else an adjacent edge would cut into the finger).
                if !self.is_line() {
                    let (a, b) = self.cone_sides(&y, k);
                    if a < 0.0 || b < 0.0 {
                        return Err(Error::invalid(
                            "contact.theta",
                            format!(
                                "puts an edge next to corner {k} inside the finger: the finger's normal at u \
                                 must lie between the normals of the corner's two edges"
                            ),
                        ));
                    }
                }
                Ok((y, Feature::Vertex(k)))
            }
            StartFeature::Flush => {
                let i = sc.contact.edge;
                let n = self.geo.vertices.len();
                let e = (self.geo.vertices[(i + 1) % n] - self.geo.vertices[i]).normalize();
                let up = sc.contact.u;
                let fl = sc.finger.local(up);
                let theta = wrap_angle(contact_orientation(fl.d1, e));
                let mid = (self.geo.vertices[i] + self.geo.vertices[(i + 1) % n]) * 0.5;
                let pos = finger_pos + fl.p - rotate(theta, mid);
                let rb = rotate(theta, self.geo.vertices[i]);
                // The state's u is the finger coordinate of the edge's first corner.
                let ua = fl.d1.dot(&(pos + rb - finger_pos));
                let y = start_state(&sc.finger.local(ua), ua, 0.0, theta, pos, rb, omega, v_t, finger_vel);
                Ok((y, Feature::Flush(i)))
            }
        }
    }

    /// No part of the object other than the contact's may overlap or touch
    /// the finger at the start.
    fn check_clear_at_start(&self) -> Result<()> {
        let (pf, _, _) = self.motion.at(0.0);
        let y = &self.y0;
        let bad = match self.feature0 {
            Feature::Edge(i) if !self.geo.others.is_empty() && !self.geo.others[i].is_empty() => {
                let others = &self.geo.others[i];
                if let Some((c, j)) = clearance(self, y, pf, others) {
                    if c <= 0.0 {
                        return Err(Error::invalid(
                            "contact",
                            format!("the object overlaps or touches the finger away from the contact (edge {j})"),
                        ));
                    }
                }
                None
            }
            Feature::Vertex(k) => {
                if self.is_line() {
                    let (g, j) = self.line_vertex_gap(y, pf, k);
                    (g <= 0.0).then_some(("contact.theta", j))
                } else {
                    let others = &self.geo.vertex_others[k];
                    clearance(self, y, pf, others).filter(|(c, _)| *c <= 0.0).map(|(_, j)| ("contact.theta", j))
                }
            }
            Feature::Flush(i) if !self.geo.convex => {
                let (g, j) = self.flush_other_gap(y, pf, i);
                (g <= 0.0).then_some(("contact", j))
            }
            _ => None,
        };
        match bad {
            Some((field, j)) => Err(Error::invalid(
                field,
                format!("the object overlaps or touches the finger away from the contact (at edge or corner {j})"),
            )),
            None => Ok(()),
        }
    }

    fn vertex_world(&self, y: &[f64; NSTATE], k: usize) -> Vec2 {
        rotate(y[THETA], self.geo.vertices[k % self.geo.vertices.len()])
    }

    /// The feature's rates (the one formulation: the edge contact through
    /// the boundary trait, corners and flush edges through their point
    /// contacts, none through support friction alone).
    fn eval(&self, f: Feature, y: &[f64; NSTATE], vf: Vec2, af: Vec2, mode: ContactMode) -> Result<Eval> {
        match f {
            Feature::Edge(i) => {
                let r = self.pushers[i].rates(y, vf, af, mode)?;
                Ok(Eval { r, la: r.lambda, lb: 0.0 })
            }
            Feature::Vertex(_) | Feature::Flush(_) => self.point_rates(f, y, vf, af, mode),
            Feature::None => {
                let p = &self.pushers[0];
                let (v, w) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
                let (f1, f2) = if at_rest(y) { (Vec2::zeros(), 0.0) } else { p.friction_terms(y[THETA], v, w) };
                let mut dy = [0.0; NSTATE];
                (dy[THETA], dy[X], dy[Y]) = (w, v.x, v.y);
                (dy[OMEGA], dy[VX], dy[VY]) = (-f2, -f1.x, -f1.y);
                Ok(Eval { r: Rates { dy, lambda: 0.0, tau: 0.0 }, la: 0.0, lb: 0.0 })
            }
        }
    }

    /// The point contacts of a corner or a flush edge at `y`, with their
    /// rows' right-hand sides for the friction terms `(f1, f2)`, and the
    /// state's `u_dot`.
    fn points(
        &self,
        f: Feature,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        mode: ContactMode,
        (f1, f2): (Vec2, f64),
    ) -> ([Point; 2], usize, f64) {
        let fl = self.sc.finger.local(y[U]);
        let a1n = fl.d1.norm();
        let t = fl.d1 / a1n;
        let n = Vec2::new(fl.d1.y, -fl.d1.x) / a1n;
        let (v, omega) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
        let (k0, count) = match f {
            Feature::Vertex(k) => (k, 1),
            Feature::Flush(i) => (i, 2),
            _ => (0, 0),
        };
        let mut pts = [Point { r: Vec2::zeros(), n, t, law: mode, bn: 0.0, bt: 0.0 }; 2];
        let mut udot = 0.0;
        for (j, p) in pts.iter_mut().enumerate().take(count) {
            let r = self.vertex_world(y, k0 + j);
            let w = v + perp(r) * omega - vf;
            let ud = t.dot(&w) / a1n;
            if j == 0 {
                udot = ud;
            }
            // n . w_dot = n . alpha'' u_dot^2 with w_dot = v_dot + omega_dot
            // perp(r) - omega^2 r - a_F; rolling: t . w_dot = 0.
            let cn = n.dot(&fl.d2) * ud * ud + omega * omega * n.dot(&r) + n.dot(&af);
            let ct = omega * omega * t.dot(&r) + t.dot(&af);
            p.r = r;
            p.bn = cn + n.dot(&f1) + n.dot(&perp(r)) * f2;
            p.bt = ct + t.dot(&f1) + t.dot(&perp(r)) * f2;
        }
        // Flush: one tangential row (a force along the line has the same
        // moment wherever on the line it acts).
        if count == 2 && mode == ContactMode::Rolling {
            pts[1].law = ContactMode::Frictionless;
        }
        (pts, count, udot)
    }

    fn point_rates(&self, f: Feature, y: &[f64; NSTATE], vf: Vec2, af: Vec2, mode: ContactMode) -> Result<Eval> {
        let p = &self.pushers[0];
        let (rho2, mu_c) = (self.rho2(), self.mu_c());
        let th = y[THETA];
        let dyn_with = |fr: (Vec2, f64)| -> Result<Eval> {
            let (pts, count, udot) = self.points(f, y, vf, af, mode, fr);
            let sol = points::solve(&pts[..count], rho2, mu_c)?;
            let vdot = sol.force - fr.0;
            let wdot = sol.moment - fr.1;
            let mut dy = [0.0; NSTATE];
            (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (udot, 0.0, y[OMEGA], y[VX], y[VY]);
            (dy[OMEGA], dy[VX], dy[VY]) = (wdot, vdot.x, vdot.y);
            let lambda = sol.lambda[0] + sol.lambda[1];
            Ok(Eval { r: Rates { dy, lambda, tau: sol.tau[0] + sol.tau[1] }, la: sol.lambda[0], lb: sol.lambda[1] })
        };
        let fr = if at_rest(y) {
            let m = initial_motion::solve_with(
                self.radius,
                |v, w| p.friction_terms(th, v, w),
                |fr| dyn_with(fr).map(|e| e.r),
            )?;
            if m.v_dot.norm() + m.omega_dot.abs() * self.radius == 0.0 {
                (Vec2::zeros(), 0.0)
            } else {
                p.friction_terms(th, m.v_dot, m.omega_dot)
            }
        } else {
            p.friction_terms(th, Vec2::new(y[VX], y[VY]), y[OMEGA])
        };
        let e = dyn_with(fr)?;
        if e.r.dy.iter().all(|x| x.is_finite()) && e.r.lambda.is_finite() && e.r.tau.is_finite() {
            Ok(e)
        } else {
            Err(Error::Numerical(format!("non-finite state derivative at state {y:?}")))
        }
    }

    /// Slip `t . w` at the feature (the first corner of a flush edge).
    fn slip(&self, f: Feature, y: &[f64; NSTATE], _pf: Vec2, vf: Vec2) -> f64 {
        match f {
            Feature::Edge(i) => self.pushers[i].slip(y, vf),
            Feature::Vertex(k) | Feature::Flush(k) => {
                let fl = self.sc.finger.local(y[U]);
                let r = self.vertex_world(y, k);
                let w = Vec2::new(y[VX], y[VY]) + perp(r) * y[OMEGA] - vf;
                fl.d1.dot(&w) / fl.d1.norm()
            }
            Feature::None => 0.0,
        }
    }

    /// The two sides of corner `k`'s cone of normals: the object's outward
    /// normal at the contact (`-n`, body frame) turned from the previous
    /// edge's normal, and to the next edge's (both > 0 inside the cone).
    fn cone_sides(&self, y: &[f64; NSTATE], k: usize) -> (f64, f64) {
        let nv = self.geo.normals.len();
        let fl = self.sc.finger.local(y[U]);
        let m = rotate(-y[THETA], -fl.outward_normal());
        (cross(self.geo.normals[(k + nv - 1) % nv], m), cross(m, self.geo.normals[k]))
    }

    /// A line finger on corner `k`: the smallest height above the line of
    /// the other corners, and the corner attaining it.
    fn line_vertex_gap(&self, y: &[f64; NSTATE], pf: Vec2, k: usize) -> (f64, usize) {
        let Finger::Line { normal } = self.sc.finger else { return (f64::INFINITY, 0) };
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let mut best = (f64::INFINITY, 0);
        for j in 0..self.geo.vertices.len() {
            if j == k {
                continue;
            }
            let g = normal.dot(&(pos + self.vertex_world(y, j)));
            if g < best.0 {
                best = (g, j);
            }
        }
        best
    }

    /// A line finger's corner `k` (at `y[U]`) landing flush on edge `i`
    /// (`k` one of its ends): the orientation exactly the line's, the
    /// position keeping corner `k` where it touches, `u` at corner `i`.
    fn flush_landing(&self, y: &[f64; NSTATE], pf: Vec2, k: usize, i: usize) -> [f64; NSTATE] {
        let nv = self.geo.vertices.len();
        let mut z = *y;
        let fl = self.sc.finger.local(y[U]);
        let e = (self.geo.vertices[(i + 1) % nv] - self.geo.vertices[i]).normalize();
        z[THETA] = y[THETA] + wrap_angle(contact_orientation(fl.d1, e) - y[THETA]);
        let pos = pf + fl.p - self.vertex_world(&z, k);
        (z[X], z[Y]) = (pos.x, pos.y);
        if i != k {
            z[U] += fl.d1.dot(&(self.vertex_world(&z, i) - self.vertex_world(&z, k)));
        }
        z
    }

    /// A line finger flush on edge `i`: the smallest height of the corners
    /// off the edge (a non-convex polygon's other corners can land).
    fn flush_other_gap(&self, y: &[f64; NSTATE], pf: Vec2, i: usize) -> (f64, usize) {
        let Finger::Line { normal } = self.sc.finger else { return (f64::INFINITY, 0) };
        let n = self.geo.vertices.len();
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let mut best = (f64::INFINITY, 0);
        for j in 0..n {
            if j == i || j == (i + 1) % n {
                continue;
            }
            let g = normal.dot(&(pos + self.vertex_world(y, j)));
            if g < best.0 {
                best = (g, j);
            }
        }
        best
    }

    /// The signed gap between the free object and the finger (in the
    /// finger's normalised frame for a disk or ellipse finger: it vanishes
    /// exactly at touching), with the touch it would make.
    fn free_gap(&self, y: &[f64; NSTATE], pf: Vec2) -> (f64, Touch) {
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let th = y[THETA];
        match (&self.sc.object.shape, &self.sc.finger) {
            (ObjectShape::Polygon(_), Finger::Line { normal }) => {
                let mut best = (f64::INFINITY, Touch::Vertex(0));
                for j in 0..self.geo.vertices.len() {
                    let g = normal.dot(&(pos + self.vertex_world(y, j)));
                    if g < best.0 {
                        best = (g, Touch::Vertex(j));
                    }
                }
                best
            }
            (ObjectShape::Polygon(_), f) => {
                let n = self.geo.vertices.len();
                let mut best = (f64::INFINITY, Touch::Vertex(0));
                for j in 0..n {
                    let (a, b) =
                        (f.to_unit(pos + self.vertex_world(y, j)), f.to_unit(pos + self.vertex_world(y, j + 1)));
                    let d = b - a;
                    let lam = -a.dot(&d) / d.norm_squared();
                    let c = (a + d * lam.clamp(0.0, 1.0)).norm() - 1.0;
                    if c < best.0 {
                        let touch = if lam <= 0.0 {
                            Touch::Vertex(j)
                        } else if lam >= 1.0 {
                            Touch::Vertex((j + 1) % n)
                        } else {
                            Touch::Edge(j)
                        };
                        best = (c, touch);
                    }
                }
                best
            }
            (ObjectShape::Ellipse { a, b }, Finger::Line { normal }) => {
                let d = rotate(-th, -normal);
                let h = (a * a * d.x * d.x + b * b * d.y * d.y).sqrt();
                (normal.dot(&pos) - h, Touch::Edge(0))
            }
            (ObjectShape::Ellipse { a, b }, f) => {
                // The object's boundary pos + R(th) (a cos s, b sin s) in the
                // finger's normalised frame: c + L e(s).
                let c = f.to_unit(pos);
                let l0 = f.to_unit(rotate(th, Vec2::new(*a, 0.0))) - f.to_unit(Vec2::zeros());
                let l1 = f.to_unit(rotate(th, Vec2::new(0.0, *b))) - f.to_unit(Vec2::zeros());
                let (dist, _) = nearest_on_ellipse(c, l0, l1);
                (dist - 1.0, Touch::Edge(0))
            }
        }
    }

    /// The contact state on touching `touch` (from the free gap): the
    /// feature and the state's `u` and `s`.
    fn touch_state(&self, y: &[f64; NSTATE], pf: Vec2, touch: Touch) -> (Feature, f64, f64) {
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let th = y[THETA];
        let f = &self.sc.finger;
        match (touch, &self.sc.object.shape) {
            (Touch::Vertex(k), _) => {
                let p = pos + self.vertex_world(y, k);
                (Feature::Vertex(k), f.param_at_point(p), 0.0)
            }
            (Touch::Edge(j), ObjectShape::Polygon(_)) => {
                // The finger's outward normal at the contact is the edge's
                // inward normal.
                let nw = -rotate(th, self.geo.normals[j]);
                let u = f.param_with_normal(nw);
                let q = rotate(-th, f.local(u).p - pos);
                let e = self.pushers[j].feature.local(0.0).d1;
                (Feature::Edge(j), u, e.dot(&q))
            }
            (Touch::Edge(_), ObjectShape::Ellipse { a, b }) => {
                let s = match f {
                    Finger::Line { normal } => {
                        let m = rotate(-th, -normal);
                        (b * m.y).atan2(a * m.x)
                    }
                    _ => {
                        let c = f.to_unit(pos);
                        let l0 = f.to_unit(rotate(th, Vec2::new(*a, 0.0))) - f.to_unit(Vec2::zeros());
                        let l1 = f.to_unit(rotate(th, Vec2::new(0.0, *b))) - f.to_unit(Vec2::zeros());
                        nearest_on_ellipse(c, l0, l1).1
                    }
                };
                let bl = self.pushers[0].feature.local(s);
                let p = pos + rotate(th, bl.p);
                (Feature::Edge(0), f.param_at_point(p), s)
            }
        }
    }

    /// The world offset (from the centroid) of the contact point and the
    /// finger's normal and tangent there, for each contact of `f`.
    fn contact_points(&self, f: Feature, y: &[f64; NSTATE]) -> ([Point; 2], usize) {
        let fl = self.sc.finger.local(y[U]);
        let a1n = fl.d1.norm();
        let (t, n) = (fl.d1 / a1n, Vec2::new(fl.d1.y, -fl.d1.x) / a1n);
        let mk = |r: Vec2| Point { r, n, t, law: ContactMode::Frictionless, bn: 0.0, bt: 0.0 };
        match f {
            Feature::Edge(i) => ([mk(rotate(y[THETA], self.pushers[i].feature.local(y[S]).p)), mk(Vec2::zeros())], 1),
            Feature::Vertex(k) => ([mk(self.vertex_world(y, k)), mk(Vec2::zeros())], 1),
            Feature::Flush(i) => ([mk(self.vertex_world(y, i)), mk(self.vertex_world(y, i + 1))], 2),
            Feature::None => ([mk(Vec2::zeros()); 2], 0),
        }
    }

    /// The object's pose that the contact implies (the reported one), and
    /// its drift from the integrated pose.
    fn pose(&self, f: Feature, y: &[f64; NSTATE], pf: Vec2) -> (Vec2, f64, f64) {
        let ipos = Vec2::new(y[X], y[Y]);
        let (pos, th) = match f {
            Feature::Edge(i) => {
                // The pose implied by the contact (eq 6 and the coincidence
                // of the contact points), on the integrated orientation's
                // branch.
                let fl = self.sc.finger.local(y[U]);
                let bl = self.pushers[i].feature.local(y[S]);
                let th = y[THETA] + wrap_angle(contact_orientation(fl.d1, bl.d1) - y[THETA]);
                (pf + fl.p - rotate(th, bl.p), th)
            }
            Feature::Vertex(k) | Feature::Flush(k) => {
                let fl = self.sc.finger.local(y[U]);
                (pf + fl.p - self.vertex_world(y, k), y[THETA])
            }
            Feature::None => (ipos, y[THETA]),
        };
        let drift = ((th - y[THETA]).abs() * self.radius).max((pos - ipos).norm());
        (pos, th, drift)
    }

    /// The contract's `u` at the feature (the centre of pressure when
    /// flush, NaN off contact).
    fn sensor_u(&self, f: Feature, y: &[f64; NSTATE], ev: Option<&Eval>) -> f64 {
        match f {
            Feature::None => f64::NAN,
            Feature::Flush(i) => {
                let n = self.geo.vertices.len();
                let fl = self.sc.finger.local(y[U]);
                let ub = y[U] + fl.d1.dot(&(self.vertex_world(y, (i + 1) % n) - self.vertex_world(y, i)));
                match ev {
                    Some(e) if e.la + e.lb > 0.0 && e.la >= 0.0 && e.lb >= 0.0 => {
                        (e.la * y[U] + e.lb * ub) / (e.la + e.lb)
                    }
                    _ => 0.5 * (y[U] + ub),
                }
            }
            _ => self.sc.finger.sensor_u(y[U]),
        }
    }

    fn event(&self, kind: EventKind, t: f64, y: &[f64; NSTATE], pf: Vec2, from: Feature, to: Feature) -> Event {
        let (pos, th, _) = self.pose(to, y, pf);
        Event {
            t,
            kind,
            edge: match from {
                Feature::Edge(i) | Feature::Flush(i) if self.polygon => Some(i),
                _ => None,
            },
            feature: None,
            u: self.sensor_u(from, y, None),
            s: if matches!(from, Feature::Edge(_)) { y[S] } else { f64::NAN },
            mode: None,
            from: FeatureRef::of(from, self.polygon),
            to: FeatureRef::of(to, self.polygon),
            state: [pos.x, pos.y, th, y[VX], y[VY], y[OMEGA]],
            before: None,
            impulse: None,
        }
    }
}

/// What a free object touches first: a polygon corner, or an edge (the
/// ellipse's boundary for an ellipse object).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Touch {
    Vertex(usize),
    Edge(usize),
}

/// Smallest clearance of the `others` edges from a disk or ellipse finger.
fn clearance(setup: &Setup, y: &[f64; NSTATE], pf: Vec2, others: &[usize]) -> Option<(f64, usize)> {
    let pos = Vec2::new(y[X], y[Y]) - pf;
    let mut best: Option<(f64, usize)> = None;
    for &j in others {
        let c = setup.sc.finger.segment_clearance(pos + setup.vertex_world(y, j), pos + setup.vertex_world(y, j + 1));
        if best.is_none_or(|(b, _)| c < b) {
            best = Some((c, j));
        }
    }
    best
}

/// The state for a contact at the finger parameter `up` (local `fl`) and
/// object parameter `s`, the object at `theta`, `pos`, its contact point at
/// world offset `rb`; the normal velocity is the finger's (contact kept).
#[allow(clippy::too_many_arguments)]
fn start_state(
    fl: &crate::geometry::Local,
    up: f64,
    s: f64,
    theta: f64,
    pos: Vec2,
    rb: Vec2,
    omega: f64,
    v_t: f64,
    finger_vel: Vec2,
) -> [f64; NSTATE] {
    let t = fl.d1.normalize();
    let n = fl.outward_normal();
    let v_n = n.dot(&finger_vel) - omega * n.dot(&perp(rb));
    let v = t * v_t + n * v_n;
    [up, s, theta, pos.x, pos.y, omega, v.x, v.y]
}

/// Distance from the origin to the ellipse `c + l0 cos s + l1 sin s` and
/// the parameter `s` of the nearest point: a scan, then Newton's method on
/// the squared distance.
fn nearest_on_ellipse(c: Vec2, l0: Vec2, l1: Vec2) -> (f64, f64) {
    let p = |s: f64| {
        let (sn, cs) = s.sin_cos();
        c + l0 * cs + l1 * sn
    };
    const SCAN: usize = 32;
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..SCAN {
        let s = 2.0 * std::f64::consts::PI * i as f64 / SCAN as f64;
        let d = p(s).norm_squared();
        if d < best.0 {
            best = (d, s);
        }
    }
    let mut s = best.1;
    let step = 2.0 * std::f64::consts::PI / SCAN as f64;
    for _ in 0..50 {
        let (sn, cs) = s.sin_cos();
        let q = c + l0 * cs + l1 * sn;
        let d1 = l1 * cs - l0 * sn;
        let d2 = -(l0 * cs + l1 * sn);
        let g = q.dot(&d1);
        let h = d1.norm_squared() + q.dot(&d2);
        let ds = if h > 0.0 { (-g / h).clamp(-step, step) } else { -g.signum() * step * 0.5 };
        s += ds;
        if ds.abs() < 1e-15 {
            break;
        }
    }
    (p(s).norm(), s)
}

/// An event that ends the push (status 1).
type Stopped = Box<Event>;

/// Why a push ends before its duration.
enum Halt {
    /// The scenario is invalid after all (`simulate_at` returns `Err`).
    Invalid(Error),
    /// A numerical failure at `t` (status -1).
    Failed { t: f64, why: String },
    /// The contact mode chatters at `t` (status -1).
    Chatter { t: f64 },
    /// An event named in `stop_on` (status 1).
    Event(Stopped),
}

impl From<Error> for Halt {
    fn from(e: Error) -> Self {
        Halt::Invalid(e)
    }
}

/// A numerical failure at `t`.
fn failed(t: f64, why: impl std::fmt::Display) -> Halt {
    Halt::Failed { t, why: why.to_string() }
}

/// What one integration run hands to the next.
struct Run {
    /// Time and state where the last run ended.
    t: f64,
    y: [f64; NSTATE],
    feature: Feature,
    /// The contact mode (`None` until first decided).
    mode: Option<ContactMode>,
    /// Index of the next sample time to record.
    next_sample: usize,
    /// Times of the mode changes so far (to detect chattering).
    recent_changes: Vec<f64>,
    /// Times of the feature hand-overs so far.
    recent_handovers: Vec<f64>,
    /// The event whose function is zero where the current run starts.
    entry_mask: Option<usize>,
}

impl Run {
    fn new(y0: [f64; NSTATE], feature: Feature) -> Self {
        Run {
            t: 0.0,
            y: y0,
            feature,
            mode: None,
            next_sample: 0,
            recent_changes: Vec::new(),
            recent_handovers: Vec::new(),
            entry_mask: None,
        }
    }

    fn system<'a>(&self, setup: &'a Setup<'a>, piece: Piece) -> PushSystem<'a> {
        PushSystem {
            setup,
            piece,
            feature: self.feature,
            armed_after: 0.0,
            mode: if self.feature == Feature::None {
                ContactMode::Frictionless
            } else {
                self.mode.unwrap_or(ContactMode::Frictionless)
            },
            slip_from: f64::NEG_INFINITY,
            entry_mask: self.entry_mask.map(|i| (i, self.t)),
            rest_ref: None,
            last: None,
        }
    }

    /// Every piece of the finger's motion in turn.
    fn push(
        &mut self,
        sc: &Scenario,
        setup: &Setup,
        sample_times: &[f64],
        tr: &mut Trajectory,
    ) -> std::result::Result<(), Halt> {
        let n_pieces = setup.motion.pieces.len();
        for (k, piece) in setup.motion.pieces.iter().enumerate() {
            let mut sys = self.system(setup, *piece);
            self.enter_piece(&mut sys, tr, sc)?;
            let last = k + 1 == n_pieces;
            let hi =
                sample_times.partition_point(|&ts| if last { ts <= piece.t1 } else { ts <= piece.t1 * (1.0 + 1e-14) });
            self.run_piece(&mut sys, tr, sc, &sample_times[..hi])?;
        }
        Ok(())
    }

    /// The mode at the start of a piece, where the finger's acceleration
    /// jumps (a rolling force can leave the cone there): decided afresh
    /// unless the contact slides with a real slip.
    fn enter_piece(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
    ) -> std::result::Result<(), Halt> {
        if sys.feature == Feature::None {
            return Ok(());
        }
        let t0 = sys.piece.t0;
        let (pf, vf, af) = sys.piece.at(t0);
        let slip = sys.setup.slip(sys.feature, &self.y, pf, vf);
        let redecide = match self.mode {
            None => true,
            Some(ContactMode::Frictionless) => false,
            Some(ContactMode::Sliding { .. }) => slip.abs() <= ZERO_SLIP,
            Some(ContactMode::Rolling) => true,
        };
        if !redecide {
            return Ok(());
        }
        if sys.setup.mu_c() > 0.0 && slip.abs() <= ZERO_SLIP {
            self.remove_slip(sys, pf, vf);
        }
        let (new, r) = mode_for_state(sys, &self.y, pf, vf, af).map_err(|e| failed(t0, e))?;
        if self.mode.is_some_and(|m| m != new) {
            self.mode_event(sys, tr, sc, t0, new)?;
        }
        set_mode(sys, tr, new, t0, &self.y, vf, Some(r));
        self.mode = Some(new);
        Ok(())
    }

    fn remove_slip(&mut self, sys: &PushSystem, pf: Vec2, vf: Vec2) {
        match sys.feature {
            Feature::Edge(_) => remove_slip(sys.pusher(), &mut self.y, vf),
            Feature::Vertex(_) | Feature::Flush(_) => {
                let fl = sys.setup.sc.finger.local(self.y[U]);
                let t = fl.d1 / fl.d1.norm();
                let slip = sys.setup.slip(sys.feature, &self.y, pf, vf);
                self.y[VX] -= slip * t.x;
                self.y[VY] -= slip * t.y;
            }
            Feature::None => {}
        }
    }

    /// One piece may take several runs: the object can come to rest on the
    /// way (the rest event) and start again from rest, the contact mode can
    /// change and the contact can hand over to another feature.
    /// `sample_times` ends with the piece's last sample.
    fn run_piece(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        sample_times: &[f64],
    ) -> std::result::Result<(), Halt> {
        let mut t0 = sys.piece.t0;
        loop {
            let Some(index) = self.integrate_run(sys, tr, sc, t0, sample_times)? else { return Ok(()) };
            let (_, vf, af) = sys.piece.at(self.t);
            match (sys.feature, index) {
                (Feature::None, EV_REST) => {
                    // The velocity turned a right angle from the run's start:
                    // a stop if it is small by then, else the run goes on
                    // from here with the new reference.
                    let w = self.y[OMEGA] * sys.setup.radius;
                    let speed = (self.y[VX] * self.y[VX] + self.y[VY] * self.y[VY] + w * w).sqrt();
                    let r = sys.rest_ref.unwrap_or([0.0; 3]);
                    let ref_speed = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                    if speed <= REST_SPEED.max(FREE_STOP * ref_speed) {
                        (self.y[VX], self.y[VY], self.y[OMEGA]) = (0.0, 0.0, 0.0);
                        sys.last = None;
                    }
                }
                (_, EV_REST) => self.restart_from_rest(sys, tr, sc, vf, af)?,
                (Feature::None, EV_BREAK) => self.regain(sys, tr, sc)?,
                (_, EV_MODE) => self.change_mode(sys, tr, sc, vf, af)?,
                _ => self.hand_over(sys, tr, sc, index)?,
            }
            t0 = self.t;
        }
    }

    /// Integrates from `t0` to the end of the piece or the first event,
    /// recording the samples on the way; the event's index, if one fired.
    fn integrate_run(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        t0: f64,
        sample_times: &[f64],
    ) -> std::result::Result<Option<usize>, Halt> {
        sys.armed_after = if at_rest(&self.y) { t0 + REST_ARMING } else { t0 };
        sys.entry_mask = self.entry_mask.map(|i| (i, t0));
        sys.rest_ref = (sys.feature == Feature::None && !at_rest(&self.y))
            .then(|| [self.y[VX], self.y[VY], self.y[OMEGA] * sys.setup.radius]);
        let hi = sample_times.len();
        let times = &sample_times[self.next_sample.min(hi)..hi];
        // An event that lands on the piece's end (to the integrator's time
        // equality) leaves nothing to integrate there.
        let t1 =
            if sys.piece.t1 - t0 <= crate::integrate::TIME_EQ_REL * sys.piece.t1.abs() { t0 } else { sys.piece.t1 };
        let method = free_run_method(sys, &sc.method, &self.y, t0, t1);
        let seg = integrate_segment(sys, &method, t0, self.y, t1, times)
            .map_err(|e| failed(self.t, format!("(or after) {e}")))?;
        tr.stats.n_rhs += seg.n_rhs;
        tr.stats.n_steps += seg.n_steps;
        tr.stats.n_rejected += seg.n_rejected;
        for (ts, ys) in &seg.samples {
            push_sample(tr, sys, *ts, ys)?;
        }
        self.next_sample += seg.samples.len();
        (self.t, self.y) = seg.end;
        if seg.event.is_some() || seg.end.0 > t0 {
            self.entry_mask = None;
        }
        Ok(seg.event.map(|ev| ev.index))
    }

    /// Records `ev`; an event kind named in `stop_on` ends the push there.
    fn record(&self, tr: &mut Trajectory, sc: &Scenario, ev: Event) -> std::result::Result<(), Halt> {
        if sc.stop_on.contains(&ev.kind) {
            return Err(Halt::Event(Box::new(ev)));
        }
        tr.events.push(ev);
        Ok(())
    }

    fn mode_event(
        &self,
        sys: &PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        t: f64,
        mode: ContactMode,
    ) -> std::result::Result<(), Halt> {
        let (pf, _, _) = sys.piece.at(t);
        let mut e = sys.setup.event(EventKind::ModeChange, t, &self.y, pf, sys.feature, sys.feature);
        e.mode = Some(Mode::of(mode));
        self.record(tr, sc, e)
    }

    /// Switches to `to` at the current time with `y` already in its
    /// coordinates, masking the event `mask` that the hand-over starts on.
    fn switch(&mut self, sys: &mut PushSystem, to: Feature, mask: Option<usize>) -> std::result::Result<(), Halt> {
        let t = self.t;
        self.recent_handovers.push(t);
        let n = self.recent_handovers.len();
        if n >= HANDOVER_COUNT && t - self.recent_handovers[n - HANDOVER_COUNT] <= HANDOVER_WINDOW {
            return Err(failed(
                t,
                "the contact hands over back and forth between features (a grazing contact that no single \
                 feature is consistent with)",
            ));
        }
        if to == Feature::None {
            self.stop_at_break(sys);
        }
        self.feature = to;
        sys.feature = to;
        sys.last = None;
        self.entry_mask = mask;
        sys.entry_mask = mask.map(|i| (i, t));
        if to == Feature::None {
            sys.mode = ContactMode::Frictionless;
        }
        Ok(())
    }

    /// A break with the object this close to rest leaves it at rest.
    fn stop_at_break(&mut self, sys: &PushSystem) {
        let w = self.y[OMEGA] * sys.setup.radius;
        let v2 = self.y[VX] * self.y[VX] + self.y[VY] * self.y[VY] + w * w;
        let decel = sys.setup.sc.support_friction * sys.setup.sc.gravity;
        if decel > 0.0 && v2 <= 2.0 * decel * STOP_AT_BREAK {
            (self.y[VX], self.y[VY], self.y[OMEGA]) = (0.0, 0.0, 0.0);
        }
    }

    /// Puts the state on the current contact's exact pose (the reported
    /// one) at an event, so that the next feature's gaps start at zero, not
    /// at the integrated pose's drift.
    fn project(&mut self, sys: &PushSystem) {
        if self.feature != Feature::None {
            let (pf, _, _) = sys.piece.at(self.t);
            let (pos, th, _) = sys.setup.pose(self.feature, &self.y, pf);
            (self.y[X], self.y[Y], self.y[THETA]) = (pos.x, pos.y, th);
        }
    }

    /// The contact's mode once it is on a new feature (and whether that
    /// feature pushes: a new contact that would pull breaks at once).
    fn settle(&mut self, sys: &mut PushSystem, tr: &mut Trajectory, sc: &Scenario) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, vf, af) = sys.piece.at(t);
        if sys.feature == Feature::None {
            return Ok(());
        }
        self.project(sys);
        sys.last = None;
        if sys.setup.mu_c() > 0.0 && sys.setup.slip(sys.feature, &self.y, pf, vf).abs() <= ZERO_SLIP {
            self.remove_slip(sys, pf, vf);
        }
        let (m, r) = match mode_for_state(sys, &self.y, pf, vf, af) {
            Ok(x) => x,
            Err(e) => return Err(failed(t, e)),
        };
        // Which corner of a flush edge lets go first, if one pulls.
        // (Both pulling: the whole edge lets go, a break.)
        let flush_lift = match (sys.feature, r) {
            (Feature::Flush(_), e) if e.la < 0.0 && e.lb < 0.0 => None,
            (Feature::Flush(i), e) if e.la < 0.0 || e.lb < 0.0 => Some(if e.la < e.lb { i + 1 } else { i }),
            _ => None,
        };
        if let Some(k) = flush_lift {
            let n = sys.setup.geo.vertices.len();
            let k = k % n;
            let from = sys.feature;
            let y0 = self.y;
            if let Feature::Flush(i) = from {
                if k != i {
                    self.y[U] += sys
                        .setup
                        .sc
                        .finger
                        .local(self.y[U])
                        .d1
                        .dot(&(sys.setup.vertex_world(&self.y, k) - sys.setup.vertex_world(&self.y, i)));
                }
            }
            // `u` on the flush edge before, the state at the corner's `u` after.
            let mut ev = sys.setup.event(EventKind::Vertex, t, &y0, pf, from, Feature::Vertex(k));
            ev.state = sys.setup.event(EventKind::Vertex, t, &self.y, pf, from, Feature::Vertex(k)).state;
            self.record(tr, sc, ev)?;
            self.switch(sys, Feature::Vertex(k), Some(EV_SECOND))?;
            return self.settle(sys, tr, sc);
        }
        if r.r.lambda < 0.0 || (matches!(sys.feature, Feature::Flush(_)) && r.la < 0.0 && r.lb < 0.0) {
            let from = sys.feature;
            self.stop_at_break(sys);
            self.record(tr, sc, sys.setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
            self.switch(sys, Feature::None, Some(EV_BREAK))?;
            return Ok(());
        }
        if self.mode.is_some_and(|old| old != m) {
            self.mode_event(sys, tr, sc, t, m)?;
        }
        set_mode(sys, tr, m, t, &self.y, vf, Some(r));
        self.mode = Some(m);
        Ok(())
    }

    /// A break, a corner, an edge, a flush landing or a second contact.
    fn hand_over(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        index: usize,
    ) -> std::result::Result<(), Halt> {
        self.project(sys);
        sys.last = None;
        let (t, y) = (self.t, self.y);
        let (pf, vf, _) = sys.piece.at(t);
        let setup = sys.setup;
        let nv = setup.geo.vertices.len().max(1);
        let from = sys.feature;
        // A failed evaluation at the event shows as a break; say so.
        let mut both_off = false;
        if index == EV_BREAK || (index == EV_START_VERTEX && matches!(from, Feature::Flush(_))) {
            match sys.rates(t, &y) {
                Err(e) => return Err(failed(t, e)),
                // A flush contact whose two corner forces vanish together
                // breaks directly.
                Ok(e) => both_off = e.la <= 0.0 && e.lb <= 0.0,
            }
        }
        match (from, index) {
            (Feature::Edge(_) | Feature::Vertex(_), EV_BREAK) | (Feature::Flush(_), EV_BREAK | EV_START_VERTEX)
                if !matches!(from, Feature::Flush(_)) || both_off =>
            {
                self.stop_at_break(sys);
                self.record(tr, sc, setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
                self.switch(sys, Feature::None, Some(EV_BREAK))
            }
            (Feature::Edge(i), EV_START_VERTEX | EV_END_VERTEX) => {
                let k = if index == EV_START_VERTEX { i } else { (i + 1) % nv };
                let mut ev = setup.event(EventKind::Vertex, t, &y, pf, from, Feature::Vertex(k));
                ev.feature = Some(k);
                self.record(tr, sc, ev)?;
                let convex = match &sc.object.shape {
                    ObjectShape::Polygon(p) => p.convex_vertex[k],
                    ObjectShape::Ellipse { .. } => true,
                };
                if !convex {
                    return Err(failed(t, format!("the contact reached reflex corner {k} without a second contact")));
                }
                self.y[S] = 0.0;
                // Corner k lies after edge i's end: its cone starts at edge i's
                // normal (the side toward edge k - 1 = i) or ends at it.
                let mask = if index == EV_END_VERTEX { EV_START_VERTEX } else { EV_END_VERTEX };
                self.switch(sys, Feature::Vertex(k), Some(mask))?;
                self.settle(sys, tr, sc)
            }
            (Feature::Vertex(k), EV_START_VERTEX | EV_END_VERTEX) => {
                let (j, s, mask) = if index == EV_START_VERTEX {
                    let j = (k + nv - 1) % nv;
                    (j, setup.ranges[j].map_or(0.0, |r| r.1), EV_END_VERTEX)
                } else {
                    (k, setup.ranges[k].map_or(0.0, |r| r.0), EV_START_VERTEX)
                };
                // The state after is the edge's pose, at the edge's own `s`.
                self.y[S] = s;
                let mut ev = setup.event(EventKind::Edge, t, &y, pf, from, Feature::Edge(j));
                ev.state = setup.event(EventKind::Edge, t, &self.y, pf, Feature::Edge(j), Feature::Edge(j)).state;
                self.record(tr, sc, ev)?;
                self.switch(sys, Feature::Edge(j), Some(mask))?;
                self.settle(sys, tr, sc)
            }
            (Feature::Vertex(k), EV_SECOND) if setup.is_line() => {
                let (_, j) = setup.line_vertex_gap(&y, pf, k);
                let i = if j == (k + 1) % nv {
                    k
                } else if (j + 1) % nv == k {
                    j
                } else {
                    return self.second_contact(sys, tr, sc, j);
                };
                self.y = setup.flush_landing(&y, pf, k, i);
                let to = Feature::Flush(i);
                let (ev, to) = self.impact(sys, to, vf, EventKind::Flush, from)?;
                self.record(tr, sc, ev)?;
                // On one corner after all: the other leaves the line from zero gap.
                let mask = matches!(to, Feature::Vertex(_)).then_some(EV_SECOND);
                self.switch(sys, to, mask)?;
                self.settle(sys, tr, sc)
            }
            (Feature::Flush(i), EV_BREAK | EV_START_VERTEX) => {
                // The normal force at one corner reached zero: it lifts off
                // and the other carries the contact.
                let k = if index == EV_BREAK { (i + 1) % nv } else { i };
                if k != i {
                    self.y[U] += sc.finger.local(y[U]).d1.dot(&(setup.vertex_world(&y, k) - setup.vertex_world(&y, i)));
                }
                // The state after is the corner's pose, at the corner's own `u`.
                let mut ev = setup.event(EventKind::Vertex, t, &y, pf, from, Feature::Vertex(k));
                ev.state = setup.event(EventKind::Vertex, t, &self.y, pf, from, Feature::Vertex(k)).state;
                self.record(tr, sc, ev)?;
                self.switch(sys, Feature::Vertex(k), Some(EV_SECOND))?;
                self.settle(sys, tr, sc)
            }
            (Feature::Edge(i), EV_SECOND) => {
                let (_, j) = sys.second_clearance(t, &y, &setup.geo.others[i]);
                self.second_contact(sys, tr, sc, j)
            }
            (Feature::Vertex(k), EV_SECOND) => {
                let (_, j) = sys.second_clearance(t, &y, &setup.geo.vertex_others[k]);
                self.second_contact(sys, tr, sc, j)
            }
            (Feature::Flush(_), EV_SECOND) => {
                let j = match from {
                    Feature::Flush(i) => setup.flush_other_gap(&y, pf, i).1,
                    _ => 0,
                };
                self.second_contact(sys, tr, sc, j)
            }
            _ => Err(failed(t, format!("internal: event {index} on feature {}", from.as_str()))),
        }
    }

    /// Another part of a non-convex object touched the finger: the push
    /// ends there (named in `stop_on`) or cannot be followed further.
    fn second_contact(
        &mut self,
        sys: &PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        j: usize,
    ) -> std::result::Result<(), Halt> {
        let (pf, _, _) = sys.piece.at(self.t);
        let mut ev = sys.setup.event(EventKind::SecondContact, self.t, &self.y, pf, sys.feature, sys.feature);
        ev.feature = Some(j);
        self.record(tr, sc, ev)?;
        Err(failed(self.t, format!("a second contact (at edge {j}) that this simulator does not follow yet")))
    }

    /// A plastic impact onto `to` from the state `self.y` (in `to`'s
    /// coordinates): the velocities jump, the event reports them.
    fn impact(
        &mut self,
        sys: &PushSystem,
        to: Feature,
        vf: Vec2,
        kind: EventKind,
        from: Feature,
    ) -> std::result::Result<(Event, Feature), Halt> {
        let t = self.t;
        let setup = sys.setup;
        let (pts, count) = setup.contact_points(to, &self.y);
        let v = Vec2::new(self.y[VX], self.y[VY]);
        let before = [self.y[VX], self.y[VY], self.y[OMEGA]];
        let (dv, dw, sol) = points::impact(&pts[..count], v, self.y[OMEGA], vf, setup.rho2(), setup.mu_c())
            .map_err(|e| failed(t, e))?;
        self.y[VX] += dv.x;
        self.y[VY] += dv.y;
        self.y[OMEGA] += dw;
        let (pf, _, _) = sys.piece.at(t);
        // A flush landing in which one corner takes no impulse (the other
        // leaves the line) goes on on the corner that took it.
        let y0 = self.y;
        let mut to = to;
        let mut settled = None;
        if let (Feature::Flush(i), 2) = (to, count) {
            let nv = setup.geo.vertices.len();
            let single = (sol.lambda[0] > 0.0) != (sol.lambda[1] > 0.0);
            // The corner that leaves the line, and how fast.
            let o = if sol.lambda[0] > 0.0 { &pts[1] } else { &pts[0] };
            let leave = o.n.dot(&(Vec2::new(self.y[VX], self.y[VY]) + perp(o.r) * self.y[OMEGA] - vf));
            if single && leave <= FLUSH_SETTLE_SPEED {
                // Rocking between the edge's corners that has died down to
                // this speed lands flush (no endless run of ever smaller
                // impacts): the line's normal velocity, no turning.
                let n = o.n;
                let v = Vec2::new(self.y[VX], self.y[VY]);
                let v = v + n * (n.dot(&vf) - n.dot(&v));
                (self.y[VX], self.y[VY], self.y[OMEGA]) = (v.x, v.y, 0.0);
                settled = Some((n, o.t));
            } else if sol.lambda[0] > 0.0 && sol.lambda[1] == 0.0 {
                to = Feature::Vertex(i);
            } else if sol.lambda[1] > 0.0 && sol.lambda[0] == 0.0 {
                let k = (i + 1) % nv;
                self.y[U] += setup
                    .sc
                    .finger
                    .local(self.y[U])
                    .d1
                    .dot(&(setup.vertex_world(&self.y, k) - setup.vertex_world(&self.y, i)));
                to = Feature::Vertex(k);
            }
        }
        let mut ev = setup.event(kind, t, &y0, pf, from, to);
        ev.state = setup.event(kind, t, &self.y, pf, from, to).state;
        let m = sc_mass(setup.sc);
        ev.before = Some(before);
        ev.impulse = Some(match settled {
            // The impulse that the settled velocities took.
            Some((n, tl)) => {
                let dv = Vec2::new(self.y[VX] - before[0], self.y[VY] - before[1]);
                Impulse { magnitude: dv.norm() * m, normal: n.dot(&dv) * m, tangential: tl.dot(&dv) * m }
            }
            None => Impulse {
                magnitude: dv.norm() * m,
                normal: (sol.lambda[0] + sol.lambda[1]) * m,
                tangential: (sol.tau[0] + sol.tau[1]) * m,
            },
        });
        Ok((ev, to))
    }

    /// The finger reached the free object: a plastic impact, then contact.
    fn regain(&mut self, sys: &mut PushSystem, tr: &mut Trajectory, sc: &Scenario) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, vf, _) = sys.piece.at(t);
        let setup = sys.setup;
        let (_, touch) = setup.free_gap(&self.y, pf);
        let (mut to, u, s) = setup.touch_state(&self.y, pf, touch);
        self.y[U] = u;
        self.y[S] = s;
        // A line finger that touches a corner's neighbour too within the
        // event tolerance lands flush: one two-point plastic impact.
        if let (Feature::Vertex(k), Finger::Line { normal }) = (to, &sc.finger) {
            let nv = setup.geo.vertices.len();
            let (g, j) = setup.line_vertex_gap(&self.y, pf, k);
            let rj = setup.vertex_world(&self.y, j);
            let closing = -normal.dot(&(Vec2::new(self.y[VX], self.y[VY]) + perp(rj) * self.y[OMEGA] - vf));
            let tol = closing.max(0.0) * TOUCH_TIME_TOL + GAP_SLACK * setup.radius;
            let edge = if j == (k + 1) % nv {
                Some(k)
            } else if (j + 1) % nv == k {
                Some(j)
            } else {
                None
            };
            if let Some(i) = edge.filter(|_| g <= tol) {
                self.y = setup.flush_landing(&self.y, pf, k, i);
                to = Feature::Flush(i);
            }
        }
        let (ev, to) = self.impact(sys, to, vf, EventKind::Contact, Feature::None)?;
        self.record(tr, sc, ev)?;
        self.mode = None;
        // The corner's neighbours (or the edge's ends) start at a distance:
        // nothing to mask but a line finger's landing corner.
        let mask = match to {
            Feature::Vertex(_) if setup.is_line() => Some(EV_SECOND),
            _ => None,
        };
        self.switch(sys, to, mask)?;
        self.settle(sys, tr, sc)
    }

    /// Friction has stopped the object (to REST_SPEED): it rests exactly,
    /// and either the finger pushes on from rest or it moves away (contact
    /// breaks).
    fn restart_from_rest(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        vf: Vec2,
        af: Vec2,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        (self.y[VX], self.y[VY], self.y[OMEGA]) = (0.0, 0.0, 0.0);
        sys.last = None;
        if sys.feature == Feature::None {
            return Ok(());
        }
        let (pf, _, _) = sys.piece.at(t);
        match mode_for_state(sys, &self.y, pf, vf, af) {
            Ok((m, r)) if r.r.lambda >= 0.0 && r.la >= 0.0 && r.lb >= 0.0 => {
                if m != sys.mode {
                    self.mode_event(sys, tr, sc, t, m)?;
                }
                set_mode(sys, tr, m, t, &self.y, vf, Some(r));
                self.mode = Some(m);
                Ok(())
            }
            Ok(_) => {
                if matches!(sys.feature, Feature::Flush(_)) {
                    return self.settle(sys, tr, sc);
                }
                let from = sys.feature;
                self.stop_at_break(sys);
                self.record(tr, sc, sys.setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
                self.project(sys);
                self.switch(sys, Feature::None, Some(EV_BREAK))
            }
            Err(e) => Err(failed(t, e)),
        }
    }

    /// Rolling reached the friction cone's edge (it slides on), or sliding
    /// reached zero slip (it rolls, or slides the other way); a run of mode
    /// changes too close together stops the push.
    fn change_mode(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        vf: Vec2,
        af: Vec2,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, _, _) = sys.piece.at(t);
        let (new, rates) = match sys.mode {
            ContactMode::Rolling => {
                let r = sys.rates(t, &self.y).map_err(|e| failed(t, e))?;
                (ContactMode::Sliding { sigma: r.r.tau.signum() }, None)
            }
            _ => {
                // The slip reached zero (to the event tolerance).
                self.remove_slip(sys, pf, vf);
                match resolve_mode(sys, &self.y, vf, af) {
                    // Sliding on, the same way, across zero slip is not
                    // consistent: a tie, which goes to rolling.
                    Ok((m, _)) if m == sys.mode => (ContactMode::Rolling, None),
                    Ok((m, r)) => (m, Some(r)),
                    Err(e) => return Err(failed(t, e)),
                }
            }
        };
        self.recent_changes.push(t);
        let n = self.recent_changes.len();
        if n >= CHATTER_COUNT && t - self.recent_changes[n - CHATTER_COUNT] <= CHATTER_WINDOW {
            return Err(Halt::Chatter { t });
        }
        self.mode_event(sys, tr, sc, t, new)?;
        set_mode(sys, tr, new, t, &self.y, vf, rates);
        self.mode = Some(new);
        Ok(())
    }
}

/// Fraction of the finger's (or the object's, if smaller) size that the
/// finger may move relative to a free object in one step.
const FREE_STEP_FRACTION: f64 = 0.1;

/// The method for a run: off contact, the gap is tested only at the steps'
/// ends, and an object at rest (or coasting) lets the adaptive step grow
/// until a disk or ellipse finger can pass right through it within one
/// step. The step is capped so that the finger moves at most
/// [`FREE_STEP_FRACTION`] of its size relative to the object per step.
fn free_run_method(
    sys: &PushSystem,
    method: &crate::integrate::Integrator,
    y: &[f64; NSTATE],
    t0: f64,
    t1: f64,
) -> crate::integrate::Integrator {
    use crate::integrate::Integrator;
    let Integrator::Dopri5 { rtol, atol, h0, h_max } = *method else { return *method };
    if sys.feature != Feature::None {
        return *method;
    }
    let size = match sys.setup.sc.finger {
        Finger::Disk { radius } => radius,
        Finger::Ellipse { a, b, .. } => a.min(b),
        Finger::Line { .. } => return *method,
    }
    .min(sys.setup.radius);
    // The finger's velocity is linear in t over the piece; the free object
    // only slows down under support friction.
    let (_, v0, _) = sys.piece.at(t0);
    let (_, v1, _) = sys.piece.at(t1);
    let speed = v0.norm().max(v1.norm()) + Vec2::new(y[VX], y[VY]).norm() + y[OMEGA].abs() * sys.setup.radius;
    if !(speed > 0.0 && size > 0.0) {
        return *method;
    }
    let cap = FREE_STEP_FRACTION * size / speed;
    Integrator::Dopri5 { rtol, atol, h0, h_max: Some(h_max.map_or(cap, |h| h.min(cap))) }
}

fn sc_mass(sc: &Scenario) -> f64 {
    sc.object.mass.mass
}

/// Rules 2-3 of the contact-friction mode choice at zero slip, for any
/// contact feature (the edge's own rule for an edge).
fn resolve_mode(sys: &PushSystem, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> Result<(ContactMode, Eval)> {
    let setup = sys.setup;
    let f = sys.feature;
    if let Feature::Edge(_) = f {
        let (m, r) = sys.pusher().resolve_mode(y, vf, af)?;
        return Ok((m, Eval { r, la: r.lambda, lb: 0.0 }));
    }
    let mu_c = setup.mu_c();
    if mu_c == 0.0 {
        return Ok((ContactMode::Frictionless, setup.eval(f, y, vf, af, ContactMode::Frictionless)?));
    }
    let r = setup.eval(f, y, vf, af, ContactMode::Rolling)?;
    if r.r.lambda <= 0.0 || r.r.tau.abs() <= mu_c * r.r.lambda {
        return Ok((ContactMode::Rolling, r));
    }
    let mode = ContactMode::Sliding { sigma: r.r.tau.signum() };
    Ok((mode, setup.eval(f, y, vf, af, mode)?))
}

/// The mode for a state: sliding against a nonzero slip, else rules 2-3.
fn mode_for_state(sys: &PushSystem, y: &[f64; NSTATE], pf: Vec2, vf: Vec2, af: Vec2) -> Result<(ContactMode, Eval)> {
    if let Feature::Edge(_) = sys.feature {
        let (m, r) = sys.pusher().mode_for_state(y, vf, af)?;
        return Ok((m, Eval { r, la: r.lambda, lb: 0.0 }));
    }
    let slip = sys.setup.slip(sys.feature, y, pf, vf);
    if sys.setup.mu_c() > 0.0 && slip.abs() > ZERO_SLIP {
        let mode = ContactMode::Sliding { sigma: -slip.signum() };
        return Ok((mode, sys.setup.eval(sys.feature, y, vf, af, mode)?));
    }
    resolve_mode(sys, y, vf, af)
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
    rates: Option<Eval>,
) {
    sys.mode = mode;
    sys.last = rates.map(|ev| CachedRates { t, y: *y, ev });
    let (pf, _, _) = sys.piece.at(t);
    let slip = sys.setup.slip(sys.feature, y, pf, vf);
    sys.slip_from = if mode.is_sliding() && slip.abs() <= ZERO_SLIP { t } else { f64::NEG_INFINITY };
    let theorem8 =
        matches!(sys.feature, Feature::Edge(_)) && sys.pusher().theorem8_distance().is_some_and(|d| d <= THEOREM8_TOL);
    if mode.is_sliding() && theorem8 && tr.warnings.is_empty() {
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

fn at_rest(y: &[f64; NSTATE]) -> bool {
    y[VX] == 0.0 && y[VY] == 0.0 && y[OMEGA] == 0.0
}

fn push_sample(tr: &mut Trajectory, sys: &mut PushSystem, t: f64, y: &[f64; NSTATE]) -> Result<()> {
    let setup = sys.setup;
    let f = sys.feature;
    let (pf, _, _) = sys.piece.at(t);
    let ev = sys.rates(t, y).ok();
    let (lambda, tau) = ev.map(|e| (e.r.lambda, e.r.tau)).unwrap_or((f64::NAN, f64::NAN));
    let (pos, th, drift) = setup.pose(f, y, pf);
    tr.stats.max_drift = tr.stats.max_drift.max(drift);
    let m = setup.sc.object.mass.mass;
    tr.t.push(t);
    tr.u.push(setup.sensor_u(f, y, ev.as_ref()));
    tr.s.push(if matches!(f, Feature::Edge(_)) { y[S] } else { f64::NAN });
    tr.edge.push(f.edge_index(setup.polygon));
    tr.vertex.push(f.vertex_index());
    tr.feature.push(f);
    tr.x.push(pos.x);
    tr.y.push(pos.y);
    tr.theta.push(th);
    tr.vx.push(y[VX]);
    tr.vy.push(y[VY]);
    tr.omega.push(y[OMEGA]);
    tr.finger_x.push(pf.x);
    tr.finger_y.push(pf.y);
    tr.normal_force.push(if lambda.is_finite() { lambda * m } else { 0.0 });
    tr.tangential_force.push(if tau.is_finite() { tau * m } else { 0.0 });
    tr.mode.push(if f == Feature::None { Mode::Frictionless } else { Mode::of(sys.mode) });
    Ok(())
}

#[cfg(test)]
mod handover_tests;

#[cfg(test)]
mod column_tests {
    use super::*;

    #[test]
    fn columns_name_every_per_sample_field_once() {
        // Every field listed, without `..Default::default()`: a new field
        // fails to compile here until it is placed in `columns()` or not.
        let f = vec![0.0; 3];
        let tr = Trajectory {
            t: f.clone(),
            u: f.clone(),
            s: f.clone(),
            edge: vec![0; 3],
            vertex: vec![-1; 3],
            feature: vec![Feature::Edge(0); 3],
            x: f.clone(),
            y: f.clone(),
            theta: f.clone(),
            vx: f.clone(),
            vy: f.clone(),
            omega: f.clone(),
            finger_x: f.clone(),
            finger_y: f.clone(),
            normal_force: f.clone(),
            tangential_force: f,
            mode: vec![Mode::Frictionless; 3],
            events: Vec::new(),
            status: 0,
            message: String::new(),
            warnings: Vec::new(),
            stats: SimStats::default(),
        };
        let cols = tr.columns();
        assert!(cols.iter().all(|(_, c)| c.len() == 3));
        let mut names: Vec<_> = cols.iter().map(|(n, _)| *n).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), N_COLUMNS);
        let kinds = Trajectory::column_kinds();
        assert_eq!(kinds[0], ("t", ColumnKind::Float));
        assert_eq!(kinds[3], ("edge", ColumnKind::Int));
        assert_eq!(kinds[4], ("vertex", ColumnKind::Int));
        assert_eq!(kinds[5], ("feature", ColumnKind::Str));
        assert_eq!(kinds[16], ("mode", ColumnKind::Str));
    }
}
