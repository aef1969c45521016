//! What a push returns: the trajectory's columns, its events and their
//! features, and the recording of one sample.

use super::*;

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
    /// Another part of the object touched the finger (an impact): a
    /// two-point contact begins.
    SecondContact,
    /// One of a two-point contact's two contacts let go (its normal force
    /// reached zero): the other carries the contact on alone.
    LiftOff,
    ModeChange,
    /// The push reached `duration`.
    End,
}

impl EventKind {
    /// Every kind's name, in the contract's order.
    pub const NAMES: [&'static str; 9] =
        ["vertex", "edge", "flush", "contact_break", "contact", "second_contact", "lift_off", "mode_change", "end"];

    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::ContactBreak => "contact_break",
            EventKind::Vertex => "vertex",
            EventKind::Edge => "edge",
            EventKind::Flush => "flush",
            EventKind::Contact => "contact",
            EventKind::SecondContact => "second_contact",
            EventKind::LiftOff => "lift_off",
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
            EventKind::LiftOff,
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
    /// For `second_contact`: the part that touched; for `lift_off`: the
    /// part that let go (`from` and `to` name the primary contact).
    pub second: Option<FeatureRef>,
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
    /// A two-point contact's second contact (a non-convex object touching
    /// the finger at two places): its feature (`None` without one), edge,
    /// corner, `u` on the finger, `s` on its edge, normal force (N) and
    /// mode.
    pub second_feature: Vec<Feature>,
    pub second_edge: Vec<i64>,
    pub second_vertex: Vec<i64>,
    pub second_u: Vec<f64>,
    pub second_s: Vec<f64>,
    pub second_normal_force: Vec<f64>,
    pub second_mode: Vec<Mode>,
    /// A three-point contact's third contact (a curved finger touching the
    /// object at three places): its feature (`None` without one), edge,
    /// corner, `u` on the finger, `s` on its edge and normal force (N).
    pub third_feature: Vec<Feature>,
    pub third_edge: Vec<i64>,
    pub third_vertex: Vec<i64>,
    pub third_u: Vec<f64>,
    pub third_s: Vec<f64>,
    pub third_normal_force: Vec<f64>,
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
pub const N_COLUMNS: usize = 30;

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
            ("second_feature", Column::Feature(&self.second_feature)),
            ("second_edge", Column::Int(&self.second_edge)),
            ("second_vertex", Column::Int(&self.second_vertex)),
            ("second_u", Column::Float(&self.second_u)),
            ("second_s", Column::Float(&self.second_s)),
            ("second_normal_force", Column::Float(&self.second_normal_force)),
            ("second_mode", Column::Mode(&self.second_mode)),
            ("third_feature", Column::Feature(&self.third_feature)),
            ("third_edge", Column::Int(&self.third_edge)),
            ("third_vertex", Column::Int(&self.third_vertex)),
            ("third_u", Column::Float(&self.third_u)),
            ("third_s", Column::Float(&self.third_s)),
            ("third_normal_force", Column::Float(&self.third_normal_force)),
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

pub(super) fn push_sample(tr: &mut Trajectory, sys: &mut PushSystem, t: f64, y: &[f64; NSTATE]) -> Result<()> {
    let setup = sys.setup;
    let f = sys.feature;
    let (pf, _, _) = sys.piece.at(t);
    let ev = sys.rates(t, y).ok();
    let (lambda, tau) = ev.map(|e| (e.r.lambda, e.r.tau)).unwrap_or((f64::NAN, f64::NAN));
    // A pulling contact force exists only at the instant the contact breaks
    // (a sample at t = 0 of a push that breaks at once): the contact takes
    // no force there, it lets go.
    let (lambda, tau) = if lambda < 0.0 { (0.0, 0.0) } else { (lambda, tau) };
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
    match sys.second {
        Some(sec) => {
            let q = setup.second_geo(f, sec, y);
            tr.second_feature.push(sec);
            tr.second_edge.push(sec.edge_index(setup.polygon));
            tr.second_vertex.push(sec.vertex_index());
            tr.second_u.push(setup.sc.finger.sensor_u(q.u));
            tr.second_s.push(if matches!(sec, Feature::Edge(_)) { q.s } else { f64::NAN });
            tr.second_normal_force.push(ev.map_or(0.0, |e| e.lb.max(0.0) * m));
            tr.second_mode.push(Mode::of(sys.modes2[1]));
        }
        None => {
            tr.second_feature.push(Feature::None);
            tr.second_edge.push(-1);
            tr.second_vertex.push(-1);
            tr.second_u.push(f64::NAN);
            tr.second_s.push(f64::NAN);
            tr.second_normal_force.push(0.0);
            tr.second_mode.push(Mode::Frictionless);
        }
    }
    match (sys.second, sys.third) {
        (Some(_), Some(th)) => {
            let q = setup.second_geo(f, th, y);
            tr.third_feature.push(th);
            tr.third_edge.push(th.edge_index(setup.polygon));
            tr.third_vertex.push(th.vertex_index());
            tr.third_u.push(setup.sc.finger.sensor_u(q.u));
            tr.third_s.push(if matches!(th, Feature::Edge(_)) { q.s } else { f64::NAN });
            tr.third_normal_force.push(ev.map_or(0.0, |e| e.lc.max(0.0) * m));
        }
        _ => {
            tr.third_feature.push(Feature::None);
            tr.third_edge.push(-1);
            tr.third_vertex.push(-1);
            tr.third_u.push(f64::NAN);
            tr.third_s.push(f64::NAN);
            tr.third_normal_force.push(0.0);
        }
    }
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
            tangential_force: f.clone(),
            mode: vec![Mode::Frictionless; 3],
            second_feature: vec![Feature::None; 3],
            second_edge: vec![-1; 3],
            second_vertex: vec![-1; 3],
            second_u: f.clone(),
            second_s: f.clone(),
            second_normal_force: f.clone(),
            second_mode: vec![Mode::Frictionless; 3],
            third_feature: vec![Feature::None; 3],
            third_edge: vec![-1; 3],
            third_vertex: vec![-1; 3],
            third_u: f.clone(),
            third_s: f.clone(),
            third_normal_force: f.clone(),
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
