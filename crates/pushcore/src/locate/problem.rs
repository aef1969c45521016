//! The locate problem: a scenario without `contact.edge` / `contact.s`, with
//! the initial finger contact `contact.u`, the `readings` taken during the
//! push and optional `observer` settings. Parsed from the same loosely typed
//! tree as a scenario, with errors naming the field.

use crate::geometry::finger::wrap_angle;
use crate::geometry::{Curve, Finger, ObjectShape};
use crate::input::{Node, Value};
use crate::readings::{Measurement, Readings};
use crate::scenario::{parse_object_value, Scenario};
use crate::{Error, Result};
use std::collections::BTreeMap;

/// One finger-contact reading: the sensor's `u` at time `t` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    pub t: f64,
    pub u: f64,
}

/// The observer's settings (the problem's `observer` key).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Starting guesses per boundary feature: per polygon edge, or on the
    /// whole ellipse. `None`: the paper's 3 per edge and 10 on an ellipse.
    pub guesses: Option<usize>,
    /// Newton's tolerance on the misfit `|u(t1; s0) - u1|` (the units of `u`:
    /// rad, or m for a line finger). `None`: [`DEFAULT_TOLERANCE`].
    pub tolerance: Option<f64>,
    /// Standard deviation of the reading noise (units of `u`), 0 for exact
    /// readings. Sets how well a pose must explain the readings to count.
    pub noise: f64,
    /// Two poses whose occupied regions differ by at most this (m) are the
    /// same pose (duplicates, or twins under a symmetry of the object).
    pub pose_tolerance: f64,
    /// Newton iterations per guess (and Gauss-Newton iterations per candidate).
    pub max_iterations: usize,
    /// Evaluate the guesses and candidates on all cores (rayon). The result is
    /// identical either way.
    pub parallel: bool,
    /// A precompiled table file (see [`super::table`]) to start from instead
    /// of the guesses.
    pub table: Option<String>,
    /// What the readings' `u` is (`observer.measurement`): the contact, or
    /// the force's direction as two bending bridges report it. `None`: what
    /// the stream says (`readings.measurement`, `contact` unless stated).
    pub measurement: Option<Measurement>,
    /// Which pushes the shooting follows (`observer.follow`).
    pub follow: Follow,
    /// A start's push contradicts a reading without contact (a gap) when it
    /// touches the finger there with a force above this (N): the sensor's
    /// default `force_threshold`, below which it flags readings invalid.
    pub gap_force: f64,
}

/// Which pushes the shooting follows (`observer.follow`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Follow {
    /// First the pushes that keep their initial edge through the last
    /// reading (as the paper's shooting); if none explains the readings,
    /// every push, through every hand-over.
    #[default]
    Auto,
    /// Only pushes that keep their initial edge (`"edge"`).
    Edge,
    /// Every push through corners, flush contact and gaps (`"all"`).
    All,
}

impl Follow {
    pub fn name(self) -> &'static str {
        match self {
            Follow::Auto => "auto",
            Follow::Edge => "edge",
            Follow::All => "all",
        }
    }
}

/// Default `gap_force` (N): the sensor's default `force_threshold`.
pub const DEFAULT_GAP_FORCE: f64 = 0.02;

/// Default Newton tolerance on the shooting misfit, in the units of `u`.
/// The default integrator is accurate to about 1e-9 in `u`, so this sits a
/// decade above the simulation's own error.
pub const DEFAULT_TOLERANCE: f64 = 1e-8;
/// Default `pose_tolerance` (m): 10 um.
pub const DEFAULT_POSE_TOLERANCE: f64 = 1e-5;
pub const DEFAULT_MAX_ITERATIONS: usize = 30;

impl Default for Options {
    fn default() -> Self {
        Options {
            guesses: None,
            tolerance: None,
            noise: 0.0,
            pose_tolerance: DEFAULT_POSE_TOLERANCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            parallel: true,
            table: None,
            measurement: None,
            follow: Follow::Auto,
            gap_force: DEFAULT_GAP_FORCE,
        }
    }
}

impl Options {
    /// The Newton tolerance in force.
    pub fn tol(&self) -> f64 {
        self.tolerance.unwrap_or(DEFAULT_TOLERANCE)
    }

    /// A pose explains `k` readings when its residual (the RMS misfit over
    /// them) is at most this: ten times Newton's tolerance, or with reading
    /// noise `sigma` the residual at which the sum of squared misfits reaches
    /// the 99.9% point of `sigma^2 chi^2` with `k - 1` degrees of freedom
    /// (one fitted parameter; one degree for `k = 1`), whichever is larger.
    /// For two readings that is 2.4 sigma, for six 1.9 sigma.
    pub fn accept(&self, k: usize) -> f64 {
        let k = k.max(1);
        let nu = (k.max(2) - 1) as f64;
        (10.0 * self.tol()).max(self.noise * (chi2_999(nu) / k as f64).sqrt())
    }

    /// Parses an `observer` mapping; `None` (or null) gives the defaults.
    pub fn from_value(v: Option<&Value>) -> Result<Options> {
        match v {
            None => Ok(Options::default()),
            Some(v) => Options::from_node(&Node::at(v, "observer")),
        }
    }

    /// Parses the `observer` node; null gives the defaults.
    pub fn from_node(n: &Node) -> Result<Options> {
        let mut o = Options::default();
        if n.is_null() {
            return Ok(o);
        }
        let m = n.map_keys(OBSERVER_KEYS)?;
        if let Some(x) = m.opt("guesses") {
            let g = x.index()?;
            if !(1..=10_000).contains(&g) {
                return Err(x.error(format!("must be between 1 and 10000, got {g}")));
            }
            o.guesses = Some(g);
        }
        if let Some(x) = m.opt("tolerance") {
            o.tolerance = Some(x.positive()?);
        }
        if let Some(x) = m.opt("noise") {
            let s = x.num()?;
            if s < 0.0 {
                return Err(x.error(format!("must be >= 0, got {s}")));
            }
            o.noise = s;
        }
        if let Some(x) = m.opt("pose_tolerance") {
            o.pose_tolerance = x.positive()?;
        }
        if let Some(x) = m.opt("max_iterations") {
            let k = x.index()?;
            if !(1..=1000).contains(&k) {
                return Err(x.error(format!("must be between 1 and 1000, got {k}")));
            }
            o.max_iterations = k;
        }
        if let Some(x) = m.opt("parallel") {
            o.parallel = match x.value() {
                Value::Bool(b) => *b,
                other => return Err(x.error(format!("must be true or false, got {}", other.kind()))),
            };
        }
        if let Some(x) = m.opt("table") {
            o.table = match x.value() {
                Value::Str(s) if !s.is_empty() => Some(s.clone()),
                other => return Err(x.error(format!("must be a file path, got {}", other.kind()))),
            };
        }
        if let Some(x) = m.opt("measurement") {
            o.measurement = Some(Measurement::from_node(&x)?);
        }
        if let Some(x) = m.opt("follow") {
            o.follow = match x.str()? {
                "auto" => Follow::Auto,
                "edge" => Follow::Edge,
                "all" => Follow::All,
                other => return Err(x.error(format!("must be \"auto\", \"edge\" or \"all\", got {other:?}"))),
            };
        }
        if let Some(x) = m.opt("gap_force") {
            let f = x.num()?;
            if f < 0.0 {
                return Err(x.error(format!("must be >= 0 (N), got {f}")));
            }
            o.gap_force = f;
        }
        Ok(o)
    }
}

/// The orientations `(lo, hi)` (rad, `hi - lo` the corner's exterior
/// angle) at which corner `k` of the polygon touches a line finger alone:
/// the object's outward normal at the contact, `-n` (`n` the line's normal,
/// towards the object), strictly between the outward normals of the
/// corner's edges `k - 1` and `k` turned by the orientation. At `lo` edge
/// `k` lies flush, at `hi` edge `k - 1`.
pub fn corner_range(sc: &Scenario, k: usize) -> Option<(f64, f64)> {
    let (ObjectShape::Polygon(p), Finger::Line { normal, .. }) = (&sc.object.shape, &sc.finger) else { return None };
    let n = p.vertices.len();
    if k >= n {
        return None;
    }
    let out = |j: usize| {
        let e = p.vertices[(j + 1) % n] - p.vertices[j];
        (-e.x).atan2(e.y) // angle of (e_y, -e_x), the outward normal of a CCW edge
    };
    let phi = wrap_angle(out(k) - out((k + n - 1) % n));
    let lo = wrap_angle((-normal.y).atan2(-normal.x) - out(k));
    (phi > 0.0).then_some((lo, lo + phi))
}

/// The 99.9% point of the chi-square distribution with `nu` degrees of
/// freedom, by the Wilson-Hilferty cube-root approximation (within 3% of
/// the exact value for `nu = 1`, 1% from `nu = 5`).
pub fn chi2_999(nu: f64) -> f64 {
    let z = 3.090_232_306; // the standard normal's 99.9% point
    let c = 2.0 / (9.0 * nu);
    nu * (1.0 - c + z * c.sqrt()).powi(3)
}

/// A problem with more readings than this is a dense stream (a sensor's):
/// shooting aims at the reading nearest the middle of the push and then at
/// the last, rather than at the first (which, a sample period after the
/// start, hardly depends on `s0`).
pub const DENSE: usize = 3;

/// Half-width of the local fit that gives a noisy dense stream's shooting
/// targets, as a fraction of the last reading's time: at 2000 Hz over
/// 0.75 s about 300 readings, so the target's noise is about a tenth of a
/// reading's, while a quadratic over 0.15 s follows the push's `u(t)` to
/// well below that.
pub const SMOOTH_WINDOW: f64 = 0.1;

/// Most readings a locate problem may give.
pub const MAX_READINGS: usize = 100_000;

/// Default starting guesses per polygon edge (the paper's).
pub const DEFAULT_GUESSES_PER_EDGE: usize = 3;
/// Default starting guesses on an ellipse.
pub const DEFAULT_GUESSES_ON_ELLIPSE: usize = 10;

const OBSERVER_KEYS: &[&str] = &[
    "guesses",
    "tolerance",
    "noise",
    "pose_tolerance",
    "max_iterations",
    "parallel",
    "table",
    "measurement",
    "follow",
    "gap_force",
];

/// A parsed locate problem.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The push, with a nominal initial contact (edge 0 / the first
    /// searched edge, mid-edge) that the observer replaces by each guess;
    /// `scenario.contact.u` is the initial finger contact `u0`.
    pub scenario: Scenario,
    /// The readings, in time order, `0 < t_1 < ... <= duration`.
    pub readings: Vec<Reading>,
    /// The times of the readings without contact (gaps), increasing.
    pub gaps: Vec<f64>,
    /// The shooting follows every push through its hand-overs (the
    /// scenario's `stop_on` is empty): [`Problem::through`]. Otherwise a
    /// corner, a break or a second contact ends a start's push.
    pub through: bool,
    /// A line finger on a polygon: the push starts on a corner (feature `k`
    /// of `0..n`, its parameter the object's orientation, [`corner_range`])
    /// or flush on an edge (feature `n + i`, no parameter). Such problems
    /// always follow hand-overs.
    pub corners: bool,
    /// Search only this edge (`contact.edge` given); `None`: every feature.
    pub edge: Option<usize>,
    pub options: Options,
    /// What the readings measure, resolved: `observer.measurement`, else
    /// the stream's own `measurement`, else the contact. The shooting and
    /// the least squares fit [`Measurement::predict`] of each simulated
    /// push to the readings.
    pub measurement: Measurement,
}

impl Problem {
    pub fn from_json_str(text: &str) -> Result<Problem> {
        Problem::from_value(&Value::from_json_str(text, "problem")?)
    }

    pub fn from_value(root: &Value) -> Result<Problem> {
        let top = Node::document(root, "problem");
        let Value::Map(top_map) = root else { return Err(top.type_error("a mapping")) };
        let readings = Readings::parse(&top, 1)?;
        if readings.len() > MAX_READINGS {
            return Err(Error::invalid("readings", format!("at most {MAX_READINGS} readings, got {}", readings.len())));
        }
        let times = readings.t().iter().enumerate().map(|(k, &t)| (readings.t_field(k), t));
        let gap_times = readings.gaps().iter().enumerate().map(|(k, &t)| (readings.gap_field(k), t));
        let all_times: Vec<(String, f64)> = times.chain(gap_times).collect();
        for (field, t) in &all_times {
            if *t <= 0.0 {
                return Err(Error::invalid(field, format!("must be > 0 (the contact at t = 0 is contact.u), got {t}")));
            }
        }
        let observer = top.opt("observer");
        let mut options = match &observer {
            None => Options::default(),
            Some(n) => Options::from_node(n)?,
        };
        // A stream's own stated noise (`readings.noise`, as a sensor reports
        // it), unless `observer.noise` says otherwise.
        let observer_noise = observer.as_ref().is_some_and(|n| n.has("noise"));
        if let (Some(n), false) = (readings.noise(), observer_noise) {
            options.noise = n;
        }

        // The contact: u only (and optionally the edge to search).
        let Some(contact) = top.opt("contact") else {
            return Err(Error::invalid("contact", "is required (with the initial finger contact contact.u)"));
        };
        let contact = contact.map_keys(&["edge", "s", "u"])?;
        if contact.opt("s").is_some() {
            return Err(Error::invalid(
                "contact.s",
                "is what locate finds: give only contact.u (and contact.edge to search a single edge)",
            ));
        }
        let object = parse_object_value(root)?;
        // (A bad finger is reported when the scenario is parsed below.)
        let line = top.opt("finger").and_then(|f| f.opt("type")).is_some_and(|t| t.str().ok() == Some("line"));
        let corners = line && matches!(object.shape, ObjectShape::Polygon(_));
        let edge = match contact.opt("edge") {
            None => None,
            Some(e) if corners => {
                return Err(e.error(
                    "a line finger on a polygon starts on a corner or flush on an edge: locate searches them all \
                     (omit contact.edge)",
                ))
            }
            Some(e) => {
                let i = e.index()?;
                match &object.shape {
                    ObjectShape::Polygon(p) if i >= p.edges.len() => {
                        return Err(e.error(format!("must be an edge index in 0..{}, got {i}", p.edges.len())))
                    }
                    ObjectShape::Ellipse { .. } if i != 0 => {
                        return Err(e.error("an ellipse has one boundary feature: omit edge or give 0"))
                    }
                    ObjectShape::Polygon(_) => Some(i),
                    ObjectShape::Ellipse { .. } => None,
                }
            }
        };
        // A nominal contact that the scenario parser accepts: the middle
        // of the (first searched) edge, or s = 0 on an ellipse.
        let e0 = edge.unwrap_or(0);
        let s_mid = match object.feature(e0)?.range() {
            Some((lo, hi)) => 0.5 * (lo + hi),
            None => 0.0,
        };
        let mut c = BTreeMap::new();
        if let Some(u) = contact.opt("u") {
            c.insert("u".to_string(), u.value().clone());
        }
        if !corners {
            // (A line finger on a polygon: the nominal contact is flush on edge 0.)
            c.insert("s".to_string(), Value::Num(s_mid));
        }
        if matches!(object.shape, ObjectShape::Polygon(_)) {
            c.insert("edge".to_string(), Value::Num(e0 as f64));
        }
        let mut sc = top_map.clone();
        sc.insert("contact".to_string(), Value::Map(c));
        let mut scenario = Scenario::from_value(&Value::Map(sc))?;
        // Shooting follows one edge contact: a corner, a break or a second
        // contact makes a start infeasible.
        scenario.stop_on = crate::scenario::LEGACY_STOP_ON.to_vec();

        for (field, t) in &all_times {
            if *t > scenario.duration * (1.0 + 1e-12) {
                return Err(Error::invalid(
                    field,
                    format!("{t} s is after the end of the push (duration {} s)", scenario.duration),
                ));
            }
        }
        let mut gaps = readings.gaps().to_vec();
        gaps.sort_by(f64::total_cmp);
        let measurement = options.measurement.unwrap_or(readings.measurement());
        if measurement == Measurement::ForceDirection && matches!(scenario.finger, Finger::Line { .. }) {
            let field = if options.measurement.is_some() { "observer.measurement" } else { "readings.measurement" };
            return Err(Error::invalid(
                field,
                "force_direction needs a disk or ellipse finger: a line finger's readings are a position, \
                 and its contact force is always along its normal",
            ));
        }
        let readings = readings.t().iter().zip(readings.u()).map(|(&t, &u)| Reading { t, u }).collect();
        let mut p = Problem { scenario, readings, gaps, through: false, corners, edge, options, measurement };
        if p.options.follow == Follow::All || corners {
            p = p.through();
        }
        Ok(p)
    }

    /// The same problem with the shooting following every push through its
    /// hand-overs (corners, edges, flush contact, breaks and regained
    /// contact): the scenario's `stop_on` emptied.
    pub fn through(&self) -> Problem {
        let mut p = self.clone();
        p.scenario.stop_on.clear();
        p.through = true;
        p
    }

    /// The initial finger contact (the contract's `u`).
    pub fn u0(&self) -> f64 {
        self.scenario.contact.u
    }

    /// Whether `u` is an angle (disk or ellipse finger): misfits are wrapped.
    pub fn u_is_angle(&self) -> bool {
        !matches!(self.scenario.finger, Finger::Line { .. })
    }

    /// `u_predicted - u_measured`, wrapped to (-pi, pi] for an angle.
    pub fn misfit(&self, predicted: f64, measured: f64) -> f64 {
        if self.u_is_angle() {
            wrap_angle(predicted - measured)
        } else {
            predicted - measured
        }
    }

    /// The reading times.
    pub fn times(&self) -> Vec<f64> {
        self.readings.iter().map(|r| r.t).collect()
    }

    /// The features searched: every edge of a polygon (or the one given), the
    /// single feature (index 0) of an ellipse; every corner of a polygon
    /// under a line finger (its flush starts are tried apart, [`Problem::flush_features`]).
    pub fn features(&self) -> Vec<usize> {
        match (&self.scenario.object.shape, self.edge) {
            (ObjectShape::Polygon(p), _) if self.corners => (0..p.vertices.len()).collect(),
            (ObjectShape::Polygon(_), Some(e)) => vec![e],
            (ObjectShape::Polygon(p), None) => (0..p.edges.len()).collect(),
            (ObjectShape::Ellipse { .. }, _) => vec![0],
        }
    }

    /// The flush starts of a line finger on a polygon, as features `n + i`
    /// (edge `i` flush, centred at `u0`); none otherwise.
    pub fn flush_features(&self) -> Vec<usize> {
        match &self.scenario.object.shape {
            ObjectShape::Polygon(p) if self.corners => (0..p.vertices.len()).map(|i| p.vertices.len() + i).collect(),
            _ => Vec::new(),
        }
    }

    /// The readings shooting aims at, in turn ([`DENSE`]): the first and
    /// then the last (the paper's), or, for a dense stream, the one nearest
    /// half the last reading's time and then the last.
    pub fn shooting_targets(&self) -> [usize; 2] {
        let k = self.readings.len();
        if k <= DENSE {
            return [0, k.saturating_sub(1)];
        }
        let half = 0.5 * self.readings[k - 1].t;
        let mid = (0..k)
            .min_by(|&a, &b| (self.readings[a].t - half).abs().total_cmp(&(self.readings[b].t - half).abs()))
            .unwrap_or(0);
        [mid, k - 1]
    }

    /// The value shooting aims at for reading `j`: the reading itself, or for
    /// a noisy dense stream (stated `noise`, more than [`DENSE`] readings)
    /// the value at `t_j` of a quadratic least-squares fit to the readings
    /// within [`SMOOTH_WINDOW`] `t_K` of `t_j` (one-sided at the ends). The
    /// least-squares refinement over all readings then removes what is left
    /// of the noise; this only puts the roots near the right place.
    pub fn target_u(&self, j: usize) -> f64 {
        let k = self.readings.len();
        let Some(r) = self.readings.get(j) else { return f64::NAN };
        if k <= DENSE || self.options.noise <= 0.0 {
            return r.u;
        }
        let w = SMOOTH_WINDOW * self.readings[k - 1].t;
        // Normal equations in x = (t - t_j) / w, for the misfit from u_j
        // (wrapped: the fit never sees a jump through +-pi).
        let mut a = nalgebra::Matrix3::<f64>::zeros();
        let mut b = nalgebra::Vector3::<f64>::zeros();
        let mut n = 0;
        for q in &self.readings {
            let x = (q.t - r.t) / w;
            if x.abs() > 1.0 {
                continue;
            }
            let p = nalgebra::Vector3::new(1.0, x, x * x);
            a += p * p.transpose();
            b += p * self.misfit(q.u, r.u);
            n += 1;
        }
        match a.lu().solve(&b) {
            Some(c) if n >= 6 && c[0].is_finite() => {
                let u = r.u + c[0];
                if self.u_is_angle() {
                    wrap_angle(u)
                } else {
                    u
                }
            }
            _ => r.u,
        }
    }

    /// Guesses per feature in force (3 per edge, 10 on an ellipse by default).
    pub fn guesses_per_feature(&self) -> usize {
        self.options.guesses.unwrap_or(match self.scenario.object.shape {
            ObjectShape::Polygon(_) => DEFAULT_GUESSES_PER_EDGE,
            ObjectShape::Ellipse { .. } => DEFAULT_GUESSES_ON_ELLIPSE,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(extra: &str) -> Result<Problem> {
        let base = r#"{
            "finger": {"type": "disk", "radius": 0.01},
            "object": {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.05, 0.03], [0.01, 0.05]]},
            "support_friction": 0.3,
            "contact": {"u": 1.5707963267948966},
            "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.25]}],
            "readings": [{"t": 0.4, "u": 1.6}, {"t": 0.8, "u": 1.7}]
        }"#;
        let mut v: serde_json::Value = serde_json::from_str(base).unwrap();
        let e: serde_json::Value = serde_json::from_str(extra).unwrap();
        for (k, x) in e.as_object().unwrap() {
            v[k] = x.clone();
        }
        Problem::from_value(&Value::from(&v))
    }

    fn err(extra: &str) -> String {
        problem(extra).unwrap_err().to_string()
    }

    #[test]
    fn parses_a_problem_and_its_defaults() {
        let p = problem("{}").unwrap();
        assert_eq!(p.readings.len(), 2);
        assert_eq!(p.features(), vec![0, 1, 2, 3]);
        assert_eq!(p.guesses_per_feature(), 3);
        assert_eq!(p.options, Options::default());
        let p = problem(
            r#"{"readings": {"t": [0.2, 0.5], "u": [1.6, 1.65]}, "observer": {"guesses": 5, "parallel": false}}"#,
        )
        .unwrap();
        assert_eq!(p.readings[1], Reading { t: 0.5, u: 1.65 });
        assert_eq!(p.guesses_per_feature(), 5);
        assert!(!p.options.parallel);
        let p = problem(r#"{"contact": {"u": 1.5, "edge": 2}}"#).unwrap();
        assert_eq!(p.features(), vec![2]);
    }

    #[test]
    fn chi_square_points_and_acceptance() {
        // Exact 99.9% points: 10.828 (1), 20.515 (5), 29.588 (10).
        for (nu, q) in [(1.0, 10.828), (5.0, 20.515), (10.0, 29.588)] {
            assert!((chi2_999(nu) / q - 1.0).abs() < 0.04, "{nu}: {}", chi2_999(nu));
        }
        let o = Options { noise: 1e-3, ..Options::default() };
        assert!((o.accept(2) / 1e-3 - 2.36).abs() < 0.02);
        assert!((o.accept(6) / 1e-3 - 1.86).abs() < 0.02);
        assert_eq!(Options::default().accept(3), 1e-7);
    }

    #[test]
    fn bad_problems_name_the_field() {
        assert!(err(r#"{"readings": []}"#).starts_with("readings:"));
        assert!(err(r#"{"readings": null}"#).starts_with("readings:"));
        assert!(err(r#"{"readings": [{"t": 0.0, "u": 1.0}]}"#).starts_with("readings[0].t:"));
        assert!(err(r#"{"readings": [{"t": 0.5, "u": 1.0}, {"t": 0.4, "u": 1.0}]}"#).starts_with("readings[1].t:"));
        assert!(err(r#"{"readings": [{"t": 0.9, "u": 1.0}]}"#).starts_with("readings[0].t:"));
        assert!(err(r#"{"readings": [{"t": 0.5}]}"#).starts_with("readings[0].u:"));
        assert!(err(r#"{"readings": [{"t": 0.5, "u": "x"}]}"#).starts_with("readings[0].u:"));
        assert!(err(r#"{"readings": [{"t": 0.5, "u": 1, "w": 2}]}"#).starts_with("readings[0].w:"));
        assert!(err(r#"{"readings": {"t": [0.5], "u": [1, 2]}}"#).starts_with("readings.u:"));
        assert!(err(r#"{"contact": {"u": 1.5, "s": 0.0}}"#).starts_with("contact.s:"));
        assert!(err(r#"{"contact": {"u": 1.5, "edge": 7}}"#).starts_with("contact.edge:"));
        assert!(err(r#"{"contact": {"edge": 1}}"#).starts_with("contact.u:"));
        assert!(err(r#"{"contact": null}"#).starts_with("contact:"));
        assert!(err(r#"{"observer": {"guesses": 0}}"#).starts_with("observer.guesses:"));
        assert!(err(r#"{"observer": {"tolerance": -1}}"#).starts_with("observer.tolerance:"));
        assert!(err(r#"{"observer": {"noise": -1}}"#).starts_with("observer.noise:"));
        assert!(err(r#"{"observer": {"parallel": 1}}"#).starts_with("observer.parallel:"));
        assert!(err(r#"{"observer": {"table": 3}}"#).starts_with("observer.table:"));
        assert!(err(r#"{"observer": {"colour": 3}}"#).starts_with("observer.colour:"));
        assert!(err(r#"{"finger": {"type": "disk", "radius": -1}}"#).starts_with("finger.radius:"));
        assert!(err(r#"{"object": {"type": "ellipse", "a": 0.02}}"#).starts_with("object.b:"));
    }
}
