//! The simulator: a scenario in, a sampled trajectory with events out, in the
//! manner of `scipy.integrate.solve_ivp` (status, success, message).

use crate::geometry::finger::wrap_angle;
use crate::geometry::{Curve, Finger, ObjectShape};
use crate::integrate::{integrate_segment, OdeSystem};
use crate::mechanics::contact::contact_orientation;
use crate::mechanics::contact_friction::{remove_slip, ContactMode, ZERO_SLIP};
use crate::mechanics::finger_motion::Piece;
use crate::mechanics::idx::*;
use crate::mechanics::{initial_state, ContactStart, FingerMotion, Pusher, Rates, NSTATE};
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

/// The kind of a trajectory column's entries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    Float,
    Int,
    /// A name (the contact mode).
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
}

impl Column<'_> {
    pub fn kind(&self) -> ColumnKind {
        match self {
            Column::Float(_) => ColumnKind::Float,
            Column::Int(_) => ColumnKind::Int,
            Column::Mode(_) => ColumnKind::Str,
        }
    }
    pub fn len(&self) -> usize {
        match self {
            Column::Float(c) => c.len(),
            Column::Int(c) => c.len(),
            Column::Mode(c) => c.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Number of columns of a trajectory.
pub const N_COLUMNS: usize = 15;

impl Trajectory {
    /// The columns, one entry per sample, in the contract's order: the one
    /// list of them that every output (the binding, files) walks.
    pub fn columns(&self) -> [(&'static str, Column<'_>); N_COLUMNS] {
        [
            ("t", Column::Float(&self.t)),
            ("u", Column::Float(&self.u)),
            ("s", Column::Float(&self.s)),
            ("edge", Column::Int(&self.edge)),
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
    last: Option<CachedRates>,
}

/// The rates last evaluated, at `(t, y)`: the event functions and the
/// right-hand side ask for the same point in turn.
struct CachedRates {
    t: f64,
    y: [f64; NSTATE],
    rates: Rates,
}

impl PushSystem<'_> {
    fn rates(&mut self, t: f64, y: &[f64; NSTATE]) -> Result<Rates> {
        if let Some(c) = &self.last {
            if c.t == t && c.y == *y {
                return Ok(c.rates);
            }
        }
        let (_, vf, af) = self.piece.at(t);
        let r = self.pusher.rates(y, vf, af, self.mode)?;
        self.last = Some(CachedRates { t, y: *y, rates: r });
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
    // The steps: `check_sample_times`; `Setup::new` (the pusher, the finger's
    // motion, the initial state and the edges that can make a second
    // contact); then, for each piece of the finger's motion,
    // `Run::enter_piece` (the contact mode at its start) and `Run::run_piece`
    // (integration runs from event to event); the first `Halt` ends the push
    // early.
    check_sample_times(sc, sample_times)?;
    let setup = Setup::new(sc)?;
    let mut run = Run::new(setup.y0);
    let mut tr = Trajectory::default();
    match run.push(sc, &setup, sample_times, &mut tr) {
        Ok(()) => {
            tr.events.push(event(sc, EventKind::End, run.t, &run.y, None));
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
        Err(Halt::Event(stopped)) => Ok(stop(tr, sc, stopped.kind, stopped.t, &stopped.y, stopped.feature)),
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

/// Edges of a non-convex polygon that can touch the finger other than
/// through the contact edge's own vertices, with the polygon's
/// centroid-frame vertices they index (both empty otherwise).
struct SecondContactEdges {
    vertices: Vec<Vec2>,
    others: Vec<usize>,
}

impl SecondContactEdges {
    fn of(sc: &Scenario) -> Self {
        let edge = sc.contact.edge;
        match &sc.object.shape {
            ObjectShape::Polygon(p) if !p.is_convex && !matches!(sc.finger, Finger::Line { .. }) => {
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
                SecondContactEdges { vertices: p.vertices.clone(), others }
            }
            _ => SecondContactEdges { vertices: Vec::new(), others: Vec::new() },
        }
    }
}

/// What the push is set up with once: the dynamics, the finger's motion,
/// the initial state and the possible second contacts.
struct Setup<'a> {
    pusher: Pusher<'a>,
    motion: FingerMotion,
    y0: [f64; NSTATE],
    second: SecondContactEdges,
    /// The contact feature's parameter range (`None`: unbounded, an ellipse).
    range: Option<(f64, f64)>,
}

impl<'a> Setup<'a> {
    fn new(sc: &'a Scenario) -> Result<Self> {
        let fast = sc.dynamics == DynamicsPath::Auto;
        let pusher = Pusher::new(&sc.finger, &sc.object, sc.contact.edge, sc.support_friction, sc.gravity, fast)?
            .with_contact_friction(sc.contact_friction)?;
        let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
        let (omega, v_t) = sc.object_velocity.unwrap_or((0.0, 0.0));
        let (finger_pos, finger_vel, _) = motion.at(0.0);
        let start = ContactStart {
            edge: sc.contact.edge,
            s: sc.contact.s,
            u: sc.contact.u,
            omega,
            v_t,
            finger_pos,
            finger_vel,
        };
        let y0 = initial_state(&sc.finger, &sc.object, &start)?;
        let range = pusher.feature.range();
        Ok(Setup { pusher, motion, y0, second: SecondContactEdges::of(sc), range })
    }

    /// The ODE system of `piece`, starting in `mode` (frictionless until a
    /// mode is decided).
    fn system(&self, piece: Piece, mode: Option<ContactMode>) -> PushSystem<'_> {
        PushSystem {
            pusher: &self.pusher,
            piece,
            others: &self.second.others,
            vertices: &self.second.vertices,
            range: self.range,
            armed_after: 0.0,
            mode: mode.unwrap_or(ContactMode::Frictionless),
            slip_from: f64::NEG_INFINITY,
            last: None,
        }
    }
}

/// A terminal event: the push stops at `t` in state `y`.
struct Stopped {
    kind: EventKind,
    t: f64,
    y: [f64; NSTATE],
    feature: Option<usize>,
}

/// Why a push ends before its duration.
enum Halt {
    /// The scenario is invalid after all (`simulate_at` returns `Err`).
    Invalid(Error),
    /// A numerical failure at `t` (status -1).
    Failed { t: f64, why: String },
    /// The contact mode chatters at `t` (status -1).
    Chatter { t: f64 },
    /// A terminal event (status 1).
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
    /// The contact mode (`None` until first decided).
    mode: Option<ContactMode>,
    /// Index of the next sample time to record.
    next_sample: usize,
    /// Times of the mode changes so far (to detect chattering).
    recent_changes: Vec<f64>,
}

impl Run {
    fn new(y0: [f64; NSTATE]) -> Self {
        Run { t: 0.0, y: y0, mode: None, next_sample: 0, recent_changes: Vec::new() }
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
            let mut sys = setup.system(*piece, self.mode);
            if k == 0 && !sys.others.is_empty() {
                check_clear_at_start(&sys, &self.y)?;
            }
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
        let pusher = sys.pusher;
        let t0 = sys.piece.t0;
        let (_, vf, af) = sys.piece.at(t0);
        let redecide = match self.mode {
            None => true,
            Some(ContactMode::Frictionless) => false,
            Some(ContactMode::Sliding { .. }) => pusher.slip(&self.y, vf).abs() <= ZERO_SLIP,
            Some(ContactMode::Rolling) => true,
        };
        if !redecide {
            return Ok(());
        }
        if pusher.mu_c > 0.0 && pusher.slip(&self.y, vf).abs() <= ZERO_SLIP {
            remove_slip(pusher, &mut self.y, vf);
        }
        let (new, r) = pusher.mode_for_state(&self.y, vf, af).map_err(|e| failed(t0, e))?;
        if self.mode.is_some_and(|m| m != new) {
            tr.events.push(mode_event(sc, t0, &self.y, new));
        }
        set_mode(sys, tr, new, t0, &self.y, vf, Some(r));
        self.mode = Some(new);
        Ok(())
    }

    /// One piece may take several runs: the object can come to rest on the
    /// way (the rest event) and start again from rest, and the contact mode
    /// can change. `sample_times` ends with the piece's last sample.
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
            match index {
                EV_REST => self.restart_from_rest(sys, tr, sc, vf, af)?,
                EV_MODE => self.change_mode(sys, tr, sc, vf, af)?,
                _ => return Err(self.terminal_event(sys, sc, index)),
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
        let hi = sample_times.len();
        let times = &sample_times[self.next_sample.min(hi)..hi];
        let t1 = sys.piece.t1;
        let seg = integrate_segment(sys, &sc.method, t0, self.y, t1, times)
            .map_err(|e| failed(self.t, format!("(or after) {e}")))?;
        tr.stats.n_rhs += seg.n_rhs;
        tr.stats.n_steps += seg.n_steps;
        tr.stats.n_rejected += seg.n_rejected;
        for (ts, ys) in &seg.samples {
            push_sample(tr, sys, *ts, ys, sc)?;
        }
        self.next_sample += seg.samples.len();
        (self.t, self.y) = seg.end;
        Ok(seg.event.map(|ev| ev.index))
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
        match sys.pusher.mode_for_state(&self.y, vf, af) {
            Ok((m, r)) if r.lambda >= 0.0 => {
                if m != sys.mode {
                    tr.events.push(mode_event(sc, t, &self.y, m));
                }
                set_mode(sys, tr, m, t, &self.y, vf, Some(r));
                self.mode = Some(m);
                Ok(())
            }
            Ok(_) => Err(Halt::Event(Stopped { kind: EventKind::ContactBreak, t, y: self.y, feature: None })),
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
        let (new, rates) = match sys.mode {
            ContactMode::Rolling => {
                let r = sys.rates(t, &self.y).map_err(|e| failed(t, e))?;
                (ContactMode::Sliding { sigma: r.tau.signum() }, None)
            }
            _ => {
                // The slip reached zero (to the event tolerance).
                remove_slip(sys.pusher, &mut self.y, vf);
                match sys.pusher.resolve_mode(&self.y, vf, af) {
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
        tr.events.push(mode_event(sc, t, &self.y, new));
        set_mode(sys, tr, new, t, &self.y, vf, rates);
        self.mode = Some(new);
        Ok(())
    }

    /// A break, a vertex or a second contact: the push stops here.
    fn terminal_event(&self, sys: &mut PushSystem, sc: &Scenario, index: usize) -> Halt {
        let (t, y) = (self.t, self.y);
        let edge = sc.contact.edge;
        let (kind, feature) = match index {
            EV_BREAK => {
                // A failed evaluation at the event shows as a break; say so.
                if let Err(e) = sys.rates(t, &y) {
                    return failed(t, e);
                }
                (EventKind::ContactBreak, None)
            }
            EV_START_VERTEX => (EventKind::Vertex, Some(edge)),
            EV_END_VERTEX => (EventKind::Vertex, Some((edge + 1) % vertices_len(sc))),
            _ => (EventKind::SecondContact, Some(sys.second_clearance(t, &y).1)),
        };
        Halt::Event(Stopped { kind, t, y, feature })
    }
}

/// The object must not overlap or touch the finger away from the contact at
/// the start.
fn check_clear_at_start(sys: &PushSystem, y: &[f64; NSTATE]) -> Result<()> {
    let (c, j) = sys.second_clearance(0.0, y);
    if c <= 0.0 {
        return Err(Error::invalid(
            "contact",
            format!("the object overlaps or touches the finger away from the contact (edge {j})"),
        ));
    }
    Ok(())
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
    sys.last = rates.map(|rates| CachedRates { t, y: *y, rates });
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
        assert_eq!(kinds[14], ("mode", ColumnKind::Str));
    }
}
