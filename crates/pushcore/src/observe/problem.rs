//! The observe problem: a scenario without `contact` and `object_velocity`,
//! with the `readings` ([`crate::readings`]), optionally `contact: {"edge":
//! i}` when the contact edge is known, `initial_estimate: {"s", "omega",
//! "v_t"}` and `observer: {...}` options. `finger_velocity` and
//! `finger_motion` describe the finger from the first reading on (after the
//! last piece it keeps its velocity). Parsed from the input tree once, with
//! errors naming the field, into the [`ObserveSpec`] that [`observe`] runs.
//!
//! Options (`observer: {...}`), each default one constant below: `model`
//! (frictionless, (32), when `contact_friction` is 0, else rolling, (43)),
//! `zeta` ([`ZETA`]; 0 gives the model's open-loop prediction),
//! `duty_cycle` (off by default; `true` is the paper's [`PAPER_DUTY`],
//! `{"period", "off"}` or a pair `[period, off]` another; null or false:
//! off), `h_max` ([`H_MAX`]), for an unknown edge `convergence_period`
//! ([`CONVERGENCE_PERIOD`]), `track_tol` ([`TRACK_TOL`]) and `window`
//! ([`WINDOW`], also the final window that decides `converged`),
//! `parallel` ([`PARALLEL`]), and beyond the paper `restarts` ([`RESTARTS`],
//! a bank of observers on a known edge) and `guard` ([`GUARD`]), and
//! `measurement` (the stream's own, `readings.measurement`: what `u` is,
//! [`super::measurement`]). A null option takes its default.
//!
//! Stated reading noise `sigma` (`readings.noise`): the tracking tolerance
//! is at least [`NOISE_TRACK_FACTOR`] `sigma` unless `track_tol` is given,
//! and the default gain is [`NOISY_ZETA`] unless `zeta` is given.

use super::batch::{observe, ObserveOutput, ObserveSpec};
use super::gho::{Gho, GhoConfig};
use super::measurement::OutputMap;
use super::mhe;
use super::model::ObserverModel;
use super::stream::FollowStream;
use crate::geometry::{Curve, Finger, ObjectShape};
use crate::input::{Node, Value};
use crate::mechanics::FingerMotion;
use crate::readings::{Measurement, Readings};
use crate::scenario::{parse_object_value, Scenario};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Default convergence rate `zeta` (1/s), the paper's.
pub const ZETA: f64 = 10.0;
/// Default `zeta` for readings with stated noise: a lower gain filters them
/// (on the Table 1 protocol at 0.5 degree and 2000 Hz, zeta 3 succeeds in
/// 89% of tests, zeta 10 in 58%).
pub const NOISY_ZETA: f64 = 3.0;
/// Default largest RK4 step (s).
pub const H_MAX: f64 = 2e-3;
/// Default time (s) each edge hypothesis corrects, for an unknown edge.
pub const CONVERGENCE_PERIOD: f64 = 0.9;
/// Default tracking tolerance `|u_hat - u|` (rad).
pub const TRACK_TOL: f64 = 2e-3;
/// On a line finger `u` is a length (m): the default tracking tolerance is
/// [`TRACK_TOL`] times this length, a 1 cm fingertip's radius (2e-5 m), as
/// the noise of a line finger's readings is stated (an angle times 1 cm).
pub const LINE_SCALE: f64 = 0.01;
/// With stated reading noise `sigma`, the default tracking tolerance is at
/// least this many `sigma`.
pub const NOISE_TRACK_FACTOR: f64 = 4.0;
/// Default final window (s) that decides `converged`.
pub const WINDOW: f64 = 0.2;
/// Default observers in the bank on a known edge: `None`, a bank sized by
/// the edge's length ([`BANK_SPACING`]; 1: the paper's single one).
pub const RESTARTS: Option<usize> = None;
/// The default bank's spacing (m) of its starting contacts along the edge:
/// one observer's basin in `s` is of the order of a centimetre, and 2.5 mm
/// keeps paper-size polygons (edges up to 10 cm) at 97-100% on Table 1.
pub const BANK_SPACING: f64 = 2.5e-3;
/// Fewest and most members of the default bank.
pub const BANK_MIN: usize = 4;
pub const BANK_MAX: usize = 64;
/// The default bank is pruned after this many time constants `1 / zeta`
/// (0.4 s at zeta 10), when the wrong members' scores have grown apart ...
pub const BANK_PRUNE: f64 = 4.0;
/// ... to its best this many members.
pub const BANK_KEEP: usize = 3;
/// The paper's duty cycle `(period, off)` (s): correction off during the
/// last 0.04 s of every 0.1 s.
pub const PAPER_DUTY: (f64, f64) = (0.1, 0.04);
/// Default of `guard` (keep the estimate in a generous box).
pub const GUARD: bool = true;
/// Default of `parallel` (edge hypotheses and bank members on all cores).
pub const PARALLEL: bool = true;
/// Length (s) over which the finger's motion is set up, from the first
/// reading: well past any readings (a stream's too).
pub const STREAM_HORIZON: f64 = 1e4;

/// The options an `observer` mapping may hold.
pub const OPTION_KEYS: &[&str] = &[
    "model",
    "zeta",
    "duty_cycle",
    "h_max",
    "convergence_period",
    "track_tol",
    "window",
    "parallel",
    "restarts",
    "guard",
    "measurement",
];

/// Keys of an observe problem that are not the push's (or are ignored:
/// `object_velocity`, `sample_rate`, `duration`, `integrator`).
const PROBLEM_ONLY: &[&str] = &[
    "readings",
    "initial_estimate",
    "observer",
    "contact",
    "object_velocity",
    "sample_rate",
    "duration",
    "integrator",
];

/// A parsed observe problem.
#[derive(Clone, Debug)]
pub struct ObserveProblem {
    /// What the observer runs on; its times are relative to the first
    /// reading's, [`ObserveProblem::t0`].
    pub spec: ObserveSpec,
}

impl ObserveProblem {
    pub fn from_json_str(text: &str) -> Result<ObserveProblem> {
        ObserveProblem::from_value(&Value::from_json_str(text, "problem")?)
    }

    /// A batch problem: at least two readings.
    pub fn from_value(root: &Value) -> Result<ObserveProblem> {
        let top = document(root)?;
        let readings = Readings::parse(&top, 1)?;
        let noise = readings.noise().unwrap_or(0.0);
        let m = readings.measurement();
        let p = ObserveProblem::parse(&top, readings, noise, m, None)?;
        p.spec.validate()?;
        Ok(p)
    }

    /// A streaming problem: `edge` (if given) overrides `contact.edge`; the
    /// first reading is `(t0, u0)` if given (then `readings` is not read),
    /// else the first of `readings`.
    pub fn for_stream(root: &Value, edge: Option<&Value>, t0: Option<f64>, u0: Option<f64>) -> Result<ObserveProblem> {
        let top = document(root)?;
        let (readings, noise, measurement) = match (t0, u0) {
            (Some(t0), Some(u0)) => {
                for (name, x) in [("t0", t0), ("u0", u0)] {
                    if !x.is_finite() {
                        return Err(Error::invalid(name, format!("must be a finite number, got {x}")));
                    }
                }
                (Readings::new(vec![t0], vec![u0], 1)?, 0.0, Measurement::Contact)
            }
            (None, None) => {
                let r = Readings::parse(&top, 1)?;
                let noise = r.noise().unwrap_or(0.0);
                (Readings::new(vec![r.t()[0]], vec![r.u()[0]], 1)?, noise, r.measurement())
            }
            (Some(_), None) => return Err(Error::invalid("u0", "give both t0 and u0 (the first reading), or neither")),
            (None, Some(_)) => return Err(Error::invalid("t0", "give both t0 and u0 (the first reading), or neither")),
        };
        let edge = edge.filter(|v| !matches!(v, Value::Null)).map(|v| Node::at(v, "contact.edge"));
        ObserveProblem::parse(&top, readings, noise, measurement, edge)
    }

    /// `measurement`: the stream's own (`readings.measurement`).
    fn parse(
        top: &Node,
        readings: Readings,
        noise: f64,
        measurement: Measurement,
        edge_arg: Option<Node>,
    ) -> Result<ObserveProblem> {
        let Value::Map(top_map) = top.value() else { return Err(top.type_error("a mapping")) };

        // Options: types here, ranges in ObserveSpec::validate_options.
        let obs = top.opt("observer").map(|n| n.map_keys(OPTION_KEYS)).transpose()?;
        let get = |key: &str| obs.as_ref().and_then(|n| n.opt(key));
        let given = |key: &str| obs.as_ref().is_some_and(|n| n.has(key));
        let num = |key: &str, default: f64| get(key).map(|n| n.num()).transpose().map(|x| x.unwrap_or(default));
        let flag = |key: &str, default: bool| get(key).map(|n| n.bool()).transpose().map(|x| x.unwrap_or(default));
        let model = get("model")
            .map(|n| {
                let name = n.str()?;
                ObserverModel::from_name(name)
                    .ok_or_else(|| n.error(format!("must be \"frictionless\" or \"rolling\", got {name:?}")))
            })
            .transpose()?;
        let zeta = if noise > 0.0 && !given("zeta") { NOISY_ZETA } else { num("zeta", ZETA)? };
        let duty = match get("duty_cycle") {
            None => None,
            Some(n) => match n.value() {
                Value::Bool(true) => Some(PAPER_DUTY),
                Value::Bool(false) => None,
                Value::Map(_) => {
                    let m = n.map_keys(&["period", "off"])?;
                    Some((m.req("period")?.num()?, m.req("off")?.num()?))
                }
                Value::List(_) => {
                    let v = n.vec2()?;
                    Some((v.x, v.y))
                }
                _ => {
                    return Err(n.error(format!(
                        "must be true, false, {{\"period\", \"off\"}} or a pair [period, off], got {}",
                        n.value().kind()
                    )))
                }
            },
        };
        let h_max = num("h_max", H_MAX)?;
        let convergence_period = num("convergence_period", CONVERGENCE_PERIOD)?;
        let track_tol = num("track_tol", TRACK_TOL)?;
        let track_tol = if given("track_tol") { track_tol } else { track_tol.max(NOISE_TRACK_FACTOR * noise) };
        let window = num("window", WINDOW)?;
        let parallel = flag("parallel", PARALLEL)?;
        let guard = flag("guard", GUARD)?;
        let restarts = get("restarts").map(|n| n.index()).transpose()?.or(RESTARTS);
        let measurement = get("measurement").map(|n| Measurement::from_node(&n)).transpose()?.unwrap_or(measurement);

        // The contact: at most the known edge.
        let contact = top.opt("contact");
        if let Some(c) = &contact {
            if !matches!(c.value(), Value::Map(_)) {
                return Err(c.type_error("a mapping"));
            }
            if let Some(k) = c.keys().into_iter().find(|k| *k != "edge") {
                return Err(Error::invalid(
                    c.path(k),
                    "an observe problem may only give the known edge, as {\"edge\": i}",
                ));
            }
        }
        let edge = match edge_arg.or_else(|| contact.as_ref().and_then(|c| c.opt("edge"))) {
            None => None,
            Some(e) => Some(e.index()?),
        };

        // The push from the first reading on: the problem's own keys with a
        // nominal contact (edge 0, mid-edge, the first reading) that the
        // scenario parser accepts, over STREAM_HORIZON.
        let object = parse_object_value(top.value())?;
        let s_mid = match object.feature(0)?.range() {
            Some((lo, hi)) => 0.5 * (lo + hi),
            None => 0.0,
        };
        let mut c = BTreeMap::new();
        c.insert("u".to_string(), Value::Num(readings.u()[0]));
        // (a line finger on a polygon: the nominal contact is flush on edge 0)
        let line = top.opt("finger").and_then(|f| f.opt("type")).is_some_and(|t| t.str().ok() == Some("line"));
        if !(line && matches!(object.shape, ObjectShape::Polygon(_))) {
            c.insert("s".to_string(), Value::Num(s_mid));
        }
        if matches!(object.shape, ObjectShape::Polygon(_)) {
            c.insert("edge".to_string(), Value::Num(0.0));
        }
        let mut carrier: BTreeMap<String, Value> = top_map
            .iter()
            .filter(|(k, _)| !PROBLEM_ONLY.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        carrier.insert("contact".to_string(), Value::Map(c));
        carrier.insert("duration".to_string(), Value::Num(STREAM_HORIZON));
        let sc = Scenario::from_value(&Value::Map(carrier))?;
        let model = model.unwrap_or(if sc.contact_friction == 0.0 {
            ObserverModel::Frictionless
        } else {
            ObserverModel::Rolling
        });

        let mut spec = ObserveSpec {
            finger: sc.finger.clone(),
            object: Arc::new(sc.object),
            support_friction: sc.support_friction,
            contact_friction: sc.contact_friction,
            gravity: sc.gravity,
            motion: FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration),
            readings,
            edge,
            estimate: None,
            cfg: GhoConfig { model, zeta, duty, h_max, guard },
            convergence_period,
            track_tol,
            window,
            parallel,
            restarts,
            output: OutputMap { measurement, contact_friction: sc.contact_friction },
            seed_prior: 0.0,
        };
        if mhe::applies(&spec) {
            return ObserveProblem::mhe(top, spec, given("track_tol"), noise);
        }
        // The system on the known edge (or edge 0): a disk finger, a
        // polygon object, an edge of it.
        let sys = spec.system(edge.unwrap_or(0))?;

        if let Some(n) = top.opt("initial_estimate") {
            let m = n.map_keys(&["s", "omega", "v_t"])?;
            let (lo, hi) = sys.s_range;
            let s = m.opt_num("s")?.unwrap_or(0.5 * (lo + hi));
            let omega = m.opt_num("omega")?.unwrap_or(0.0);
            let v_t = match m.opt_num("v_t")? {
                Some(x) => x,
                None => spec.finger_v_t(spec.readings.u()[0]),
            };
            spec.estimate = Some((s, omega, v_t));
        }
        Ok(ObserveProblem { spec })
    }

    /// Every pair but a disk on a polygon ([`mhe`]): on a line finger `u` is
    /// in metres, so the default `track_tol` is [`TRACK_TOL`] at a 1 cm
    /// fingertip's radius ([`LINE_SCALE`]); on a curved one it is an angle
    /// (the default stands). The readings must be the contact; the edge, if
    /// given, one of the object's; `initial_estimate` gives the seeds'
    /// velocities `omega` and `v_t`, and `s` on a point contact (a line
    /// finger on a polygon has none: it touches a corner or lies flush).
    fn mhe(top: &Node, mut spec: ObserveSpec, track_tol_given: bool, noise: f64) -> Result<ObserveProblem> {
        let line = matches!(spec.finger, Finger::Line { .. });
        let polygon = matches!(spec.object.shape, ObjectShape::Polygon(_));
        if !track_tol_given && line {
            spec.track_tol = (TRACK_TOL * LINE_SCALE).max(NOISE_TRACK_FACTOR * noise);
        }
        if spec.output.measurement != Measurement::Contact {
            let field = if top.opt("observer").is_some_and(|o| o.has("measurement")) {
                "observer.measurement"
            } else {
                "readings.measurement"
            };
            return Err(Error::invalid(
                field,
                "force_direction needs a disk finger on a polygon: beyond it the readings must be the contact's \
                 place on the finger",
            ));
        }
        // (the readings are counted where they are used: a stream needs one)
        spec.validate_options()?;
        mhe::validate_edge(&spec)?;
        if let Some(n) = top.opt("initial_estimate") {
            let m = n.map_keys(&["s", "omega", "v_t"])?;
            if line && polygon && m.opt("s").is_some() {
                return Err(Error::invalid(
                    "initial_estimate.s",
                    "a line finger on a polygon touches a corner or lies flush, never at a point s of an edge: \
                     give only omega and v_t",
                ));
            }
            let s = m.opt_num("s")?.unwrap_or(f64::NAN);
            let omega = m.opt_num("omega")?.unwrap_or(0.0);
            let (_, vf, _) = spec.motion.at(0.0);
            let v_t = match (m.opt_num("v_t")?, &spec.finger) {
                (Some(x), _) => x,
                (None, Finger::Line { normal }) => -normal.y * vf.x + normal.x * vf.y,
                // (along the finger's tangent at the first reading)
                (None, f) => f.local(f.param_from_u(spec.readings.u()[0])).d1.normalize().dot(&vf),
            };
            spec.estimate = Some((s, omega, v_t));
        }
        Ok(ObserveProblem { spec })
    }

    /// The first reading's time: the observer's `t = 0`.
    pub fn t0(&self) -> f64 {
        self.spec.readings.t().first().copied().unwrap_or(0.0)
    }

    /// The observer over all readings, in the readings' time.
    pub fn observe(&self) -> Result<ObserveOutput> {
        Ok(observe(&self.spec)?.shifted(self.t0()))
    }

    /// A streaming observer on the known edge from the first reading, in
    /// the readings' time ([`Gho::feed`]).
    pub fn stream(&self) -> Result<Gho> {
        if mhe::applies(&self.spec) {
            let field = if matches!(self.spec.finger, Finger::Disk { .. }) { "object.type" } else { "finger.type" };
            return Err(Error::invalid(
                field,
                "the streaming observer follows a disk finger on a polygon; for this finger and object use \
                 pushsense.observe (ps.observe), the batch observer",
            ));
        }
        let Some(edge) = self.spec.edge else {
            return Err(Error::invalid(
                "contact.edge",
                "the streaming observer needs the edge; use observe() to search for it",
            ));
        };
        self.spec.validate_options()?;
        self.spec.readings.at_least(1)?;
        Ok(self.spec.start(edge)?.with_origin(self.t0()))
    }

    /// The streaming observer that hands over at corners
    /// ([`FollowStream`]).
    pub fn follow_stream(&self) -> Result<FollowStream> {
        let gho = self.stream()?;
        let edge = gho.sys.edge;
        FollowStream::new(self.spec.clone(), gho, edge)
    }
}

/// The problem's root, which must be a mapping.
fn document(root: &Value) -> Result<Node<'_>> {
    let top = Node::document(root, "problem");
    match root {
        Value::Map(_) => Ok(top),
        _ => Err(top.type_error("a mapping")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"{
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03], [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]},
        "support_friction": 0.3,
        "finger_velocity": [0, 0.05],
        "finger_motion": [{"duration": 1.0, "acceleration": [0, 0]}],
        "readings": {"t": [0.5, 0.51, 0.52], "u": [1.5, 1.5, 1.5]},
        "contact": {"edge": 3}
    }"#;

    fn tree(extra: &str) -> Value {
        let mut v: serde_json::Value = serde_json::from_str(BASE).unwrap();
        let e: serde_json::Value = serde_json::from_str(extra).unwrap();
        for (k, x) in e.as_object().unwrap() {
            if x.is_null() {
                v.as_object_mut().unwrap().remove(k);
            } else {
                v[k] = x.clone();
            }
        }
        Value::from(&v)
    }

    fn problem(extra: &str) -> Result<ObserveProblem> {
        ObserveProblem::from_value(&tree(extra))
    }

    fn field(extra: &str) -> String {
        match problem(extra) {
            Err(Error::Invalid { field, .. }) => field,
            other => panic!("{extra}: expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn defaults_are_the_constants() {
        let s = problem("{}").unwrap().spec;
        assert_eq!(
            s.cfg,
            GhoConfig { model: ObserverModel::Frictionless, zeta: ZETA, duty: None, h_max: H_MAX, guard: GUARD }
        );
        assert_eq!(GhoConfig::default(), s.cfg);
        assert_eq!((s.convergence_period, s.track_tol, s.window), (CONVERGENCE_PERIOD, TRACK_TOL, WINDOW));
        assert_eq!((s.parallel, s.restarts, s.edge, s.estimate), (PARALLEL, RESTARTS, Some(3), None));
        assert_eq!(s.readings.t(), &[0.5, 0.51, 0.52]);
        // The finger's motion starts at the first reading and lasts well past it.
        assert_eq!(s.motion.pieces.last().map(|p| p.t1), Some(STREAM_HORIZON));
        let p = problem(r#"{"contact": null, "contact_friction": 0.5}"#).unwrap();
        assert_eq!((p.spec.edge, p.spec.cfg.model), (None, ObserverModel::Rolling));
        // Null options take their defaults.
        let p = problem(r#"{"observer": {"zeta": null, "restarts": null, "duty_cycle": null}}"#).unwrap();
        assert_eq!((p.spec.cfg.zeta, p.spec.restarts, p.spec.cfg.duty), (ZETA, RESTARTS, None));
    }

    #[test]
    fn options_are_read() {
        let p = problem(
            r#"{"observer": {"model": "rolling", "zeta": 5, "duty_cycle": true, "h_max": 1e-3, "convergence_period": 0.5,
                "track_tol": 1e-3, "window": 0.1, "parallel": false, "restarts": 1, "guard": false}}"#,
        )
        .unwrap()
        .spec;
        assert_eq!(
            p.cfg,
            GhoConfig { model: ObserverModel::Rolling, zeta: 5.0, duty: Some(PAPER_DUTY), h_max: 1e-3, guard: false }
        );
        assert_eq!(
            (p.convergence_period, p.track_tol, p.window, p.parallel, p.restarts),
            (0.5, 1e-3, 0.1, false, Some(1))
        );
        for (d, want) in
            [(r#"{"period": 0.2, "off": 0.05}"#, Some((0.2, 0.05))), ("[0.3, 0.1]", Some((0.3, 0.1))), ("false", None)]
        {
            let p = problem(&format!(r#"{{"observer": {{"duty_cycle": {d}}}}}"#)).unwrap();
            assert_eq!(p.spec.cfg.duty, want, "{d}");
        }
    }

    #[test]
    fn stated_noise_widens_the_tolerance_and_lowers_the_gain() {
        let noisy = r#"{"readings": {"t": [0.5, 0.51, 0.52], "u": [1.5, 1.5, 1.5], "noise": 0.01}"#;
        let s = problem(&format!("{noisy}}}")).unwrap().spec;
        assert_eq!((s.cfg.zeta, s.track_tol), (NOISY_ZETA, NOISE_TRACK_FACTOR * 0.01));
        // Small noise: the default tolerance stands.
        let s = problem(r#"{"readings": {"t": [0.5, 0.51], "u": [1.5, 1.5], "noise": 1e-5}}"#).unwrap().spec;
        assert_eq!((s.cfg.zeta, s.track_tol), (NOISY_ZETA, TRACK_TOL));
        // Explicit options win, even null ones (their defaults).
        let s = problem(&format!(r#"{noisy}, "observer": {{"zeta": 10, "track_tol": 1e-3}}}}"#)).unwrap().spec;
        assert_eq!((s.cfg.zeta, s.track_tol), (10.0, 1e-3));
        let s = problem(&format!(r#"{noisy}, "observer": {{"zeta": null, "track_tol": null}}}}"#)).unwrap().spec;
        assert_eq!((s.cfg.zeta, s.track_tol), (ZETA, TRACK_TOL));
        // Zero noise changes nothing.
        let s = problem(r#"{"readings": {"t": [0.5, 0.51], "u": [1.5, 1.5], "noise": 0}}"#).unwrap().spec;
        assert_eq!((s.cfg.zeta, s.track_tol), (ZETA, TRACK_TOL));
    }

    #[test]
    fn the_measurement_follows_the_stream_unless_given() {
        use crate::readings::Measurement::{Contact, ForceDirection};
        let out = |extra: &str| problem(extra).unwrap().spec.output;
        assert_eq!((out("{}").measurement, out("{}").contact_friction), (Contact, 0.0));
        let fd = r#""readings": {"t": [0.5, 0.51], "u": [1.5, 1.5], "measurement": "force_direction"}"#;
        assert_eq!(out(&format!("{{{fd}, \"contact_friction\": 0.2}}")).measurement, ForceDirection);
        assert_eq!(out(&format!("{{{fd}, \"contact_friction\": 0.2}}")).contact_friction, 0.2);
        let forces = r#"{"readings": {"t": [0.5, 0.51], "fx": [-0.1, -0.1], "fy": [-0.3, -0.3]}}"#;
        assert_eq!(out(forces).measurement, ForceDirection);
        assert_eq!(out(&format!("{{{fd}, \"observer\": {{\"measurement\": \"contact\"}}}}")).measurement, Contact);
        // A stream keeps its readings' measurement.
        let v = tree(&format!("{{{fd}}}"));
        assert_eq!(ObserveProblem::for_stream(&v, None, None, None).unwrap().spec.output.measurement, ForceDirection);
    }

    #[test]
    fn initial_estimate_defaults() {
        let p = problem(r#"{"initial_estimate": {"omega": 0.2}}"#).unwrap();
        let sys = p.spec.system(3).unwrap();
        let (s, w, vt) = p.spec.estimate.unwrap();
        assert_eq!((s, w), (0.5 * (sys.s_range.0 + sys.s_range.1), 0.2));
        assert_eq!(vt, -(1.5f64).sin() * 0.0 + (1.5f64).cos() * 0.05);
        let p = problem(r#"{"initial_estimate": {"s": 0.001, "omega": 0, "v_t": 0.01}}"#).unwrap();
        assert_eq!(p.spec.estimate, Some((0.001, 0.0, 0.01)));
    }

    #[test]
    fn bad_problems_name_the_field() {
        for (extra, want) in [
            (r#"{"readings": null}"#, "readings"),
            (r#"{"readings": {"t": [0.5], "u": [1.5]}}"#, "readings"),
            (r#"{"readings": {"t": [0.5, 0.5], "u": [1.5, 1.5]}}"#, "readings.t[1]"),
            (r#"{"readings": {"t": [0.5, 0.6], "u": [1.5]}}"#, "readings.u"),
            (r#"{"readings": {"t": [0.5, 0.6], "u": [1.5, 1.5], "valid": [true]}}"#, "readings.valid"),
            (r#"{"readings": {"t": [0.5, 0.6], "u": [1.5, 1.5], "noise": -1}}"#, "readings.noise"),
            (r#"{"readings": [{"t": 0.5, "u": 1.5}, {"t": 0.6}]}"#, "readings[1].u"),
            // (every other finger and object is observed: observe::mhe)
            (r#"{"finger": {"type": "ellipse", "a": 0.02, "b": 0.01}, "contact": {"edge": 6}}"#, "contact.edge"),
            (r#"{"finger": {"type": "line", "normal": [0, 1]}, "initial_estimate": {"s": 0}}"#, "initial_estimate.s"),
            (r#"{"finger": {"type": "line", "normal": [0, 1]}, "contact": {"edge": 6}}"#, "contact.edge"),
            (r#"{"object": {"type": "ellipse", "a": 0.03, "b": 0.02}, "contact": {"edge": 1}}"#, "contact.edge"),
            (
                r#"{"object": {"type": "ellipse", "a": 0.03, "b": 0.02}, "observer": {"measurement": "force_direction"}}"#,
                "observer.measurement",
            ),
            (r#"{"object": null}"#, "object"),
            (r#"{"contact": {"edge": 9}}"#, "contact.edge"),
            (r#"{"contact": {"edge": -1}}"#, "contact.edge"),
            (r#"{"contact": {"edge": 1, "s": 0.0}}"#, "contact.s"),
            (r#"{"contact": 3}"#, "contact"),
            (r#"{"observer": 3}"#, "observer"),
            (r#"{"observer": {"gain": 3}}"#, "observer.gain"),
            (r#"{"observer": {"model": "sliding"}}"#, "observer.model"),
            (r#"{"observer": {"zeta": -1}}"#, "observer.zeta"),
            (r#"{"observer": {"zeta": "x"}}"#, "observer.zeta"),
            (r#"{"observer": {"h_max": 0}}"#, "observer.h_max"),
            (r#"{"observer": {"duty_cycle": {"period": 0.1, "off": 0.2}}}"#, "observer.duty_cycle"),
            (r#"{"observer": {"duty_cycle": {"period": 0.1}}}"#, "observer.duty_cycle.off"),
            (r#"{"observer": {"duty_cycle": 3}}"#, "observer.duty_cycle"),
            (r#"{"observer": {"convergence_period": 0}}"#, "observer.convergence_period"),
            (r#"{"observer": {"track_tol": -1}}"#, "observer.track_tol"),
            (r#"{"observer": {"window": 0}}"#, "observer.window"),
            (r#"{"observer": {"restarts": 0}}"#, "observer.restarts"),
            (r#"{"observer": {"restarts": 1.5}}"#, "observer.restarts"),
            (r#"{"observer": {"parallel": "yes"}}"#, "observer.parallel"),
            (r#"{"observer": {"guard": 2}}"#, "observer.guard"),
            (r#"{"observer": {"measurement": "angle"}}"#, "observer.measurement"),
            (r#"{"observer": {"measurement": 1}}"#, "observer.measurement"),
            (r#"{"readings": {"t": [0.5, 0.6], "u": [1.5, 1.5], "measurement": "force"}}"#, "readings.measurement"),
            (r#"{"readings": {"t": [0.5, 0.6], "fx": [1, 0], "fy": [1, 0]}}"#, "readings.fx[1]"),
            (r#"{"readings": {"t": [0.5, 0.6], "fx": [1, 1]}}"#, "readings.fy"),
            (r#"{"initial_estimate": {"s": "x"}}"#, "initial_estimate.s"),
            (r#"{"initial_estimate": {"x": 1}}"#, "initial_estimate.x"),
            (r#"{"initial_estimate": 1}"#, "initial_estimate"),
            (r#"{"support_friction": -1}"#, "support_friction"),
            (r#"{"finger_motion": null}"#, "finger_motion"),
            (r#"{"colour": 1}"#, "colour"),
        ] {
            assert_eq!(field(extra), want, "{extra}");
        }
        assert_eq!(
            ObserveProblem::from_value(&Value::Num(1.0)).unwrap_err().to_string(),
            "problem: must be a mapping, got a number"
        );
    }

    #[test]
    fn a_stream_starts_at_its_first_reading() {
        let v = tree("{}");
        let p = ObserveProblem::for_stream(&v, None, None, None).unwrap();
        assert_eq!((p.t0(), p.spec.readings.len()), (0.5, 1));
        let g = p.stream().unwrap();
        assert_eq!((g.origin(), g.current().t, g.current().u), (0.5, 0.5, 1.5));
        let p = ObserveProblem::for_stream(&v, Some(&Value::Num(2.0)), Some(3.0), Some(1.4)).unwrap();
        assert_eq!((p.spec.edge, p.t0()), (Some(2), 3.0));
        let err = |edge: Option<&Value>, t0, u0, root: &Value| match ObserveProblem::for_stream(root, edge, t0, u0)
            .and_then(|p| p.stream().map(|_| ()))
        {
            Err(Error::Invalid { field, .. }) => field,
            other => panic!("expected an input error, got {other:?}"),
        };
        assert_eq!(err(None, Some(1.0), None, &v), "u0");
        assert_eq!(err(None, None, Some(1.0), &v), "t0");
        assert_eq!(err(None, Some(f64::NAN), Some(1.0), &v), "t0");
        assert_eq!(err(Some(&Value::Bool(true)), None, None, &v), "contact.edge");
        assert_eq!(err(Some(&Value::Num(6.0)), None, None, &v), "contact.edge");
        assert_eq!(err(None, None, None, &tree(r#"{"contact": null}"#)), "contact.edge");
        assert_eq!(err(None, None, None, &tree(r#"{"readings": null}"#)), "readings");
        assert_eq!(err(None, None, None, &tree(r#"{"observer": {"zeta": -1}}"#)), "observer.zeta");
        // One reading is enough for a stream; without readings t0, u0 are.
        assert!(
            ObserveProblem::for_stream(&tree(r#"{"readings": {"t": [0.5], "u": [1.5]}}"#), None, None, None).is_ok()
        );
        assert!(ObserveProblem::for_stream(&tree(r#"{"readings": null}"#), None, Some(0.0), Some(1.5)).is_ok());
    }
}
