//! Scenarios: the simulator's input, a mapping with the required keys
//! `finger`, `object`, `contact` and `finger_motion` (a list of `{duration,
//! acceleration}` pieces), and the optional `support_friction` and
//! `contact_friction` (default 0), `gravity` (9.81), `duration` (the
//! pieces' total), `sample_rate` (100 Hz), `object_velocity`,
//! `finger_velocity`, `integrator`, `dynamics` and `stop_on` (event kinds
//! that end the push; default none); SI units and radians. The contact is
//! `{edge, s, u}` on an edge (an ellipse's boundary: `{s, u}`),
//! `{vertex, u, theta}` on a polygon corner, or `{edge, u}` for a line
//! finger flush on a polygon edge. It is parsed from the input tree ([`crate::input`]) with errors
//! that name the offending field; unknown keys are errors.

use crate::friction::FrictionIntegrals;
use crate::geometry::{Finger, Object, ObjectShape};
use crate::input::Node;
pub use crate::input::Value;
use crate::integrate::Integrator;
pub use crate::simulate::EventKind;
use crate::{Error, Result, Vec2};

/// How the finger accelerates: one piece of piecewise-constant acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionPiece {
    pub duration: f64,
    pub acceleration: Vec2,
}

/// Which formulation of the dynamics to integrate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicsPath {
    /// The disk-polygon closed forms (24) when they apply, else the general system.
    Auto,
    /// Always the general system (7)-(10) through the boundary trait.
    General,
}

/// The initial contact: object feature, its parameter `s`, and the finger
/// reading `u` (contract coordinates); `start` says which kind of feature
/// touches (an edge, whose `edge` and `s` apply, a corner, or a line finger
/// flush on edge `edge`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSpec {
    pub edge: usize,
    pub s: f64,
    pub u: f64,
    pub start: StartFeature,
}

/// The feature a push starts on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StartFeature {
    /// A point of edge `edge` at `s` (an ellipse's boundary for an ellipse).
    Edge,
    /// Polygon corner `vertex`, the object at orientation `theta`.
    Vertex { vertex: usize, theta: f64 },
    /// A line finger along the whole of edge `edge`; `u` is the centre of
    /// the contact segment.
    Flush,
}

impl ContactSpec {
    /// An edge contact `(edge, s, u)`.
    pub fn edge(edge: usize, s: f64, u: f64) -> Self {
        ContactSpec { edge, s, u, start: StartFeature::Edge }
    }
}

#[derive(Clone, Debug)]
pub struct Scenario {
    pub finger: Finger,
    pub object: Object,
    pub support_friction: f64,
    pub contact_friction: f64,
    pub gravity: f64,
    pub contact: ContactSpec,
    /// `(omega, v_t)`; `None` means the object starts at rest relative to the
    /// contact (omega = 0, v_t = 0, the normal velocity from the finger's).
    pub object_velocity: Option<(f64, f64)>,
    pub finger_velocity: Vec2,
    pub finger_motion: Vec<MotionPiece>,
    pub duration: f64,
    pub sample_rate: f64,
    pub method: Integrator,
    pub dynamics: DynamicsPath,
    /// Event kinds that end the push early (status 1); empty: to `duration`.
    pub stop_on: Vec<EventKind>,
}

/// The event kinds that ended a push before the simulator followed corners,
/// breaks and second contacts: the published protocols stop on them.
pub const LEGACY_STOP_ON: [EventKind; 3] = [EventKind::Vertex, EventKind::ContactBreak, EventKind::SecondContact];

/// Default tolerances of DOPRI5: tight enough for 1e-8 in `u` and `s` over a
/// one-second push (tests/test_accuracy.py checks it against rtol 1e-13;
/// observed 2e-10 to 8e-10). The absolute floor 1e-9 (m, rad, m/s, rad/s)
/// matters at the start from rest, where the velocities are tiny: a 1e-12
/// floor there doubled the step count for no accuracy that the 1e-8
/// contract asks for.
pub const DEFAULT_RTOL: f64 = 1e-9;
pub const DEFAULT_ATOL: f64 = 1e-9;

/// Largest number of samples a trajectory may ask for (memory guard).
pub const MAX_SAMPLES: f64 = 1e7;

pub fn default_method() -> Integrator {
    Integrator::Dopri5 { rtol: DEFAULT_RTOL, atol: DEFAULT_ATOL, h0: None, h_max: None }
}

const TOP_KEYS: &[&str] = &[
    "finger",
    "object",
    "support_friction",
    "contact_friction",
    "gravity",
    "contact",
    "object_velocity",
    "finger_velocity",
    "finger_motion",
    "duration",
    "sample_rate",
    "integrator",
    "dynamics",
    "stop_on",
    // Used by other commands of the contract, or free-form notes: accepted, not used here.
    "readings",
    "initial_estimate",
    "observer",
    "sensor",
    "name",
    "description",
    "comment",
];

impl Scenario {
    pub fn from_json_str(text: &str) -> Result<Self> {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| Error::invalid("scenario", format!("not valid JSON: {e}")))?;
        Scenario::from_value(&Value::from(&v))
    }

    pub fn from_value(root: &Value) -> Result<Self> {
        let top = Node::root(root).map_keys(TOP_KEYS)?;
        let finger = parse_finger(&top.req("finger")?)?;
        let object = parse_object(&top.req("object")?)?;
        let support_friction = top.opt_num("support_friction")?.unwrap_or(0.0);
        nonneg(&top.path("support_friction"), support_friction)?;
        let contact_friction = top.opt_num("contact_friction")?.unwrap_or(0.0);
        nonneg(&top.path("contact_friction"), contact_friction)?;
        let gravity = top.opt_num("gravity")?.unwrap_or(9.81);
        nonneg(&top.path("gravity"), gravity)?;

        let contact = parse_contact(&top.req("contact")?, &finger, &object)?;
        let object_velocity = match top.opt("object_velocity") {
            None => None,
            Some(n) => {
                let n = n.map_keys(&["omega", "v_t"])?;
                Some((n.opt_num("omega")?.unwrap_or(0.0), n.opt_num("v_t")?.unwrap_or(0.0)))
            }
        };
        let finger_velocity = match top.opt("finger_velocity") {
            None => Vec2::zeros(),
            Some(n) => n.vec2()?,
        };
        let fm = top.req("finger_motion")?;
        let pieces = fm.list()?;
        if pieces.is_empty() {
            return Err(Error::invalid("finger_motion", "must list at least one {duration, acceleration} piece"));
        }
        let mut finger_motion = Vec::with_capacity(pieces.len());
        for p in pieces {
            let p = p.map_keys(&["duration", "acceleration"])?;
            let duration = p.req("duration")?.num()?;
            if !(duration > 0.0) {
                return Err(Error::invalid(p.path("duration"), format!("must be positive, got {duration}")));
            }
            let acceleration = p.req("acceleration")?.vec2()?;
            finger_motion.push(MotionPiece { duration, acceleration });
        }
        let total: f64 = finger_motion.iter().map(|p| p.duration).sum();
        let duration = top.opt_num("duration")?.unwrap_or(total);
        if !(duration > 0.0) {
            return Err(Error::invalid("duration", format!("must be positive, got {duration}")));
        }
        let sample_rate = top.opt_num("sample_rate")?.unwrap_or(100.0);
        if !(sample_rate > 0.0) {
            return Err(Error::invalid("sample_rate", format!("must be positive, got {sample_rate}")));
        }
        if duration * sample_rate > MAX_SAMPLES {
            return Err(Error::invalid(
                "sample_rate",
                format!("{sample_rate} Hz over {duration} s asks for more than {MAX_SAMPLES:.0} samples"),
            ));
        }
        let method = match top.opt("integrator") {
            None => default_method(),
            Some(n) => parse_method(&n)?,
        };
        if let Integrator::Rk4 { dt } = method {
            if duration / dt > crate::integrate::MAX_STEPS as f64 {
                return Err(Error::invalid(
                    "integrator.dt",
                    format!("{dt} s over {duration} s needs more than {} steps", crate::integrate::MAX_STEPS),
                ));
            }
        }
        let dynamics = match top.opt("dynamics") {
            None => DynamicsPath::Auto,
            Some(n) => match n.str()? {
                "auto" => DynamicsPath::Auto,
                "general" => DynamicsPath::General,
                other => {
                    return Err(Error::invalid("dynamics", format!("must be \"auto\" or \"general\", got {other:?}")))
                }
            },
        };
        let stop_on = match top.opt("stop_on") {
            None => Vec::new(),
            Some(n) => {
                let items = n.list()?;
                let mut out = Vec::with_capacity(items.len());
                for (i, k) in items.iter().enumerate() {
                    let name = k.str()?;
                    let kind = EventKind::parse(name).ok_or_else(|| {
                        Error::invalid(
                            format!("stop_on[{i}]"),
                            format!("unknown event kind {name:?}; the kinds are {}", EventKind::NAMES.join(", ")),
                        )
                    })?;
                    out.push(kind);
                }
                out
            }
        };
        Ok(Scenario {
            finger,
            object,
            support_friction,
            contact_friction,
            gravity,
            contact,
            object_velocity,
            finger_velocity,
            finger_motion,
            duration,
            sample_rate,
            method,
            dynamics,
            stop_on,
        })
    }

    /// Sample times `k / sample_rate`, `k = 0, 1, ...`, up to and including `duration`.
    pub fn sample_times(&self) -> Vec<f64> {
        let n = (self.duration * self.sample_rate * (1.0 + 1e-12)).floor() as usize;
        (0..=n).map(|k| (k as f64 / self.sample_rate).min(self.duration)).collect()
    }
}

/// The `contact` entry: `{edge, s, u}` on an edge, `{vertex, u, theta}` on
/// a polygon corner, `{edge, u}` for a line finger flush on a polygon edge.
fn parse_contact(n: &Node, finger: &Finger, object: &Object) -> Result<ContactSpec> {
    let c = n.map_keys(&["edge", "s", "u", "vertex", "theta"])?;
    let u = c.req("u")?.num()?;
    let line = matches!(finger, Finger::Line { .. });
    match &object.shape {
        ObjectShape::Polygon(p) => {
            let nv = p.vertices.len();
            if let Some(k) = c.opt("vertex") {
                if c.opt("edge").is_some() || c.opt("s").is_some() {
                    return Err(Error::invalid(
                        "contact.vertex",
                        "give either vertex (with u, theta) or edge, not both",
                    ));
                }
                let k = k.index()?;
                if k >= nv {
                    return Err(Error::invalid(
                        "contact.vertex",
                        format!("must be a corner index in 0..{nv}, got {k}"),
                    ));
                }
                if !p.convex_vertex[k] {
                    return Err(Error::invalid(
                        "contact.vertex",
                        format!("corner {k} is reflex: a convex finger cannot touch it alone"),
                    ));
                }
                let theta = c.req("theta")?.num()?;
                if !theta.is_finite() {
                    return Err(Error::invalid("contact.theta", "must be finite"));
                }
                return Ok(ContactSpec { edge: k, s: 0.0, u, start: StartFeature::Vertex { vertex: k, theta } });
            }
            if c.opt("theta").is_some() {
                return Err(Error::invalid("contact.theta", "applies to a corner contact only (give vertex)"));
            }
            let edge = c.req("edge")?.index()?;
            let feature = object.feature(edge)?;
            if line {
                if c.opt("s").is_some() {
                    return Err(Error::invalid(
                        "contact.s",
                        "a line finger lies flush along the whole edge: give edge and u (the segment's centre)",
                    ));
                }
                return Ok(ContactSpec { edge, s: 0.0, u, start: StartFeature::Flush });
            }
            let s = c.req("s")?.num()?;
            if let Some((lo, hi)) = crate::geometry::Curve::range(&feature) {
                if !(s > lo && s < hi) {
                    return Err(Error::invalid(
                        "contact.s",
                        format!("must lie strictly inside edge {edge}, in ({lo:.6}, {hi:.6}), got {s}"),
                    ));
                }
            }
            Ok(ContactSpec::edge(edge, s, u))
        }
        ObjectShape::Ellipse { .. } => {
            if c.opt("vertex").is_some() {
                return Err(Error::invalid("contact.vertex", "an ellipse has no corners"));
            }
            if c.opt("theta").is_some() {
                return Err(Error::invalid("contact.theta", "applies to a polygon corner contact only"));
            }
            if let Some(e) = c.opt("edge") {
                if e.index()? != 0 {
                    return Err(Error::invalid(
                        "contact.edge",
                        "an ellipse has one boundary feature: omit edge or give 0",
                    ));
                }
            }
            let s = c.req("s")?.num()?;
            Ok(ContactSpec::edge(0, s, u))
        }
    }
}

fn parse_finger(n: &Node) -> Result<Finger> {
    let m = n.map_keys(&["type", "radius", "a", "b", "angle", "normal"])?;
    match m.req("type")?.str()? {
        "disk" => Finger::disk(m.req("radius")?.num()?),
        "ellipse" => Finger::ellipse(m.req("a")?.num()?, m.req("b")?.num()?, m.opt_num("angle")?.unwrap_or(0.0)),
        "line" => Finger::line(m.req("normal")?.vec2()?),
        other => {
            Err(Error::invalid("finger.type", format!("must be \"disk\", \"ellipse\" or \"line\", got {other:?}")))
        }
    }
}

/// Parses the `object` entry of a tree `{"object": {...}, ...}` (a scenario
/// or a problem) on its own.
pub fn parse_object_value(root: &Value) -> Result<Object> {
    parse_object(&Node::root(root).req("object")?)
}

impl Object {
    /// An object from a scenario's `object` entry itself (`{"type":
    /// "polygon", "vertices": [...]}` or `{"type": "ellipse", "a", "b"}`),
    /// with errors naming `object.<field>`.
    pub fn from_value(v: &Value) -> Result<Object> {
        parse_object(&Node::at(v, "object"))
    }
}

/// The support-friction integrals (eq 18) of an object entry at the body
/// velocity `v` (a 2-vector) and angular velocity `omega` (a number), both
/// in the centroid frame: the inputs checked with errors naming `object.*`,
/// `v` or `omega`.
pub fn friction_integrals_value(object: &Value, v: &Value, omega: &Value) -> Result<FrictionIntegrals> {
    let object = Object::from_value(object)?;
    let v = Node::at(v, "v").vec2()?;
    let omega = Node::at(omega, "omega").num()?;
    Ok(object.friction_integrals(v, omega))
}

fn parse_object(n: &Node) -> Result<Object> {
    let m = n.map_keys(&["type", "vertices", "a", "b", "mass"])?;
    let mass = m.opt_num("mass")?.unwrap_or(1.0);
    match m.req("type")?.str()? {
        "polygon" => {
            let vs = m.req("vertices")?;
            let pts = vs.list()?.iter().map(|p| p.vec2()).collect::<Result<Vec<_>>>()?;
            Object::polygon(&pts, mass)
        }
        "ellipse" => Object::ellipse(m.req("a")?.num()?, m.req("b")?.num()?, mass),
        other => Err(Error::invalid("object.type", format!("must be \"polygon\" or \"ellipse\", got {other:?}"))),
    }
}

fn parse_method(n: &Node) -> Result<Integrator> {
    let m = n.map_keys(&["method", "dt", "rtol", "atol", "h_max"])?;
    let method = m.opt("method").map(|x| x.str().map(str::to_owned)).transpose()?.unwrap_or_else(|| "dopri5".into());
    let pos = |k: &str, default: Option<f64>| -> Result<Option<f64>> {
        match m.opt_num(k)?.or(default) {
            Some(x) if !(x > 0.0) => Err(Error::invalid(m.path(k), format!("must be positive, got {x}"))),
            x => Ok(x),
        }
    };
    match method.as_str() {
        "rk4" => Ok(Integrator::Rk4 {
            dt: pos("dt", None)?.ok_or_else(|| Error::invalid("integrator.dt", "is required for rk4"))?,
        }),
        "dopri5" => Ok(Integrator::Dopri5 {
            rtol: pos("rtol", Some(DEFAULT_RTOL))?.unwrap_or(DEFAULT_RTOL),
            atol: pos("atol", Some(DEFAULT_ATOL))?.unwrap_or(DEFAULT_ATOL),
            h0: None,
            h_max: pos("h_max", None)?,
        }),
        other => Err(Error::invalid("integrator.method", format!("must be \"rk4\" or \"dopri5\", got {other:?}"))),
    }
}

fn nonneg(field: &str, x: f64) -> Result<()> {
    if x >= 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be a finite non-negative number, got {x}")))
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn field_of(e: Error) -> String {
        match e {
            Error::Invalid { field, .. } => field,
            other => panic!("not an input error: {other}"),
        }
    }

    #[test]
    fn object_parses_from_its_own_entry() {
        let v = Value::from(&json!({"type": "ellipse", "a": 0.2, "b": 0.1}));
        let o = Object::from_value(&v).unwrap();
        assert!(matches!(o.shape, ObjectShape::Ellipse { .. }));
        let bad = Value::from(&json!({"type": "ellipse", "a": -1.0, "b": 0.1}));
        assert_eq!(field_of(Object::from_value(&bad).unwrap_err()), "object.a");
        let bad = Value::from(&json!({"type": "ellipse", "a": 0.2, "b": 0.1, "colour": 1}));
        assert_eq!(field_of(Object::from_value(&bad).unwrap_err()), "object.colour");
        assert_eq!(field_of(Object::from_value(&Value::List(vec![])).unwrap_err()), "object");
    }

    #[test]
    fn friction_inputs_are_checked_naming_the_field() {
        let obj = Value::from(&json!({"type": "polygon", "vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]}));
        let v = Value::from(&json!([1.0, 0.0]));
        let w = Value::Num(0.5);
        let fi = friction_integrals_value(&obj, &v, &w).unwrap();
        let direct = Object::from_value(&obj).unwrap().friction_integrals(Vec2::new(1.0, 0.0), 0.5);
        assert_eq!((fi.i1, fi.i2), (direct.i1, direct.i2));
        let err = |v: serde_json::Value, w: Value| {
            field_of(friction_integrals_value(&obj, &Value::from(&v), &w).unwrap_err())
        };
        assert_eq!(err(json!([1.0, 0.0, 0.0]), Value::Num(0.0)), "v");
        assert_eq!(err(json!([1.0, "x"]), Value::Num(0.0)), "v[1]");
        assert_eq!(err(json!([1.0, 0.0]), Value::Num(f64::NAN)), "omega");
        assert_eq!(err(json!([1.0, 0.0]), Value::Str("fast".into())), "omega");
    }
}
