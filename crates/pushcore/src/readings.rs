//! Finger-contact readings, as both observers take them: parsed once, from
//! either layout of the input tree, with errors that name the field.
//!
//! * Columns, a sensor's stream: `{"t": [...], "u": [...], "valid": [...],
//!   "noise": sigma}`. `valid` (optional, booleans, one per reading) flags
//!   the readings to keep: the others are dropped, whatever they hold;
//!   `noise` (optional, finite, >= 0) is the stated standard deviation of
//!   `u`. Errors name `readings.t[3]`, `readings.valid`, `readings.noise`.
//! * Rows: `[{"t": .., "u": ..}, ...]`. Errors name `readings[3].t`.
//!
//! Every number is finite and the kept readings' times increase strictly.
//! How many readings are needed, and what the times may be beyond that,
//! is the caller's to say (see [`Readings::parse`]).

use crate::input::Node;
use crate::{Error, Result};

/// How the readings were laid out in the input (for naming fields).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// `{"t": [...], "u": [...]}`.
    Columns,
    /// `[{"t": .., "u": ..}, ...]`.
    Rows,
}

/// Validated readings: `u` (the contact reading, in the finger's units) at
/// the strictly increasing times `t` (s), invalid ones dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct Readings {
    t: Vec<f64>,
    u: Vec<f64>,
    /// Each kept reading's position in the input (before dropping).
    source: Vec<usize>,
    noise: Option<f64>,
    layout: Layout,
}

const KEYS: &[&str] = &["t", "u", "valid", "noise"];

impl Readings {
    /// Readings already in memory (programmatic callers), with the same
    /// checks as parsed ones; at least `min` of them.
    pub fn new(t: Vec<f64>, u: Vec<f64>, min: usize) -> Result<Readings> {
        if t.len() != u.len() {
            return Err(Error::invalid("readings.u", format!("has {} entries, readings.t has {}", u.len(), t.len())));
        }
        let r = Readings { source: (0..t.len()).collect(), t, u, noise: None, layout: Layout::Columns };
        for k in 0..r.len() {
            for (field, x) in [(r.t_field(k), r.t[k]), (r.u_field(k), r.u[k])] {
                if !x.is_finite() {
                    return Err(Error::invalid(field, format!("must be a finite number, got {x}")));
                }
            }
        }
        r.checked(min)
    }

    /// Parses `parent.readings` (required), needing at least `min` readings
    /// after the invalid ones are dropped.
    pub fn parse(parent: &Node, min: usize) -> Result<Readings> {
        let Some(n) = parent.opt("readings") else {
            return Err(Error::invalid(
                parent.path("readings"),
                "is required: {\"t\": [...], \"u\": [...]} or a list of {\"t\": ..., \"u\": ...} readings",
            ));
        };
        Readings::from_node(&n, min)
    }

    /// Parses a readings node (either layout).
    pub fn from_node(n: &Node, min: usize) -> Result<Readings> {
        let r = match n.value() {
            crate::input::Value::List(_) => {
                let (mut t, mut u) = (Vec::new(), Vec::new());
                for row in n.list()? {
                    let row = row.map_keys(&["t", "u"])?;
                    t.push(row.req("t")?.num()?);
                    u.push(row.req("u")?.num()?);
                }
                Readings { source: (0..t.len()).collect(), t, u, noise: None, layout: Layout::Rows }
            }
            crate::input::Value::Map(_) => {
                let m = n.map_keys(KEYS)?;
                let t = m.req("t")?.nums()?;
                let u = m.req("u")?.nums()?;
                if t.len() != u.len() {
                    return Err(Error::invalid(
                        m.path("u"),
                        format!("has {} entries, {} has {}", u.len(), m.path("t"), t.len()),
                    ));
                }
                let valid = match m.opt("valid") {
                    None => vec![true; t.len()],
                    Some(v) => {
                        let bad = || v.error("must be booleans, one per reading");
                        let items = v.list().map_err(|_| bad())?;
                        if items.len() != t.len() {
                            return Err(bad());
                        }
                        items.iter().map(|x| x.bool().map_err(|_| bad())).collect::<Result<Vec<bool>>>()?
                    }
                };
                let noise = match m.opt("noise") {
                    None => None,
                    Some(x) => {
                        let s = x.num()?;
                        if s < 0.0 {
                            return Err(x.error(format!("must be finite and >= 0, got {s}")));
                        }
                        Some(s)
                    }
                };
                let keep: Vec<usize> = (0..t.len()).filter(|&k| valid[k]).collect();
                Readings {
                    t: keep.iter().map(|&k| t[k]).collect(),
                    u: keep.iter().map(|&k| u[k]).collect(),
                    source: keep,
                    noise,
                    layout: Layout::Columns,
                }
            }
            other => {
                return Err(n.error(format!(
                    "must be {{\"t\": [...], \"u\": [...]}} or a list of {{\"t\", \"u\"}} readings, got {}",
                    other.kind()
                )))
            }
        };
        r.checked(min)
    }

    fn checked(self, min: usize) -> Result<Readings> {
        self.at_least(min)?;
        for k in 1..self.len() {
            if self.t[k] <= self.t[k - 1] {
                return Err(Error::invalid(
                    self.t_field(k),
                    format!("must be later than {} ({} s), got {} s", self.t_field(k - 1), self.t[k - 1], self.t[k]),
                ));
            }
        }
        Ok(self)
    }

    /// Checks there are at least `min` readings (after dropping invalid ones).
    pub fn at_least(&self, min: usize) -> Result<()> {
        if self.len() >= min {
            return Ok(());
        }
        let what = if min == 1 { "one reading".to_string() } else { format!("{min} readings") };
        let given = self.source.last().map_or(0, |&k| k + 1);
        let dropped = if given > self.len() { " (after dropping the invalid ones)" } else { "" };
        Err(Error::invalid("readings", format!("needs at least {what}{dropped}, got {}", self.len())))
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The times (s), increasing strictly.
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// The readings at those times.
    pub fn u(&self) -> &[f64] {
        &self.u
    }

    /// The stated standard deviation of `u` (`readings.noise`), if stated.
    pub fn noise(&self) -> Option<f64> {
        self.noise
    }

    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The field of the `k`-th kept reading's time: `readings.t[j]` or
    /// `readings[j].t`, `j` its position in the input.
    pub fn t_field(&self, k: usize) -> String {
        self.field(k, "t")
    }

    /// The field of the `k`-th kept reading's `u`.
    pub fn u_field(&self, k: usize) -> String {
        self.field(k, "u")
    }

    fn field(&self, k: usize, name: &str) -> String {
        let j = self.source.get(k).copied().unwrap_or(k);
        match self.layout {
            Layout::Columns => format!("readings.{name}[{j}]"),
            Layout::Rows => format!("readings[{j}].{name}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::Value;

    fn parse(readings: &str, min: usize) -> Result<Readings> {
        let v = Value::from_json_str(&format!(r#"{{"readings": {readings}}}"#), "test").unwrap();
        Readings::parse(&Node::document(&v, "problem"), min)
    }

    fn field(readings: &str, min: usize) -> String {
        match parse(readings, min) {
            Err(Error::Invalid { field, .. }) => field,
            other => panic!("{readings}: expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn both_layouts_give_the_same_readings() {
        let a = parse(r#"{"t": [0.1, 0.2], "u": [1.0, 1.1]}"#, 2).unwrap();
        let b = parse(r#"[{"t": 0.1, "u": 1.0}, {"t": 0.2, "u": 1.1}]"#, 2).unwrap();
        assert_eq!((a.t(), a.u()), (b.t(), b.u()));
        assert_eq!((a.layout(), b.layout()), (Layout::Columns, Layout::Rows));
        assert_eq!((a.noise(), a.t_field(1), b.u_field(0)), (None, "readings.t[1]".into(), "readings[0].u".into()));
        let c = Readings::new(vec![0.1, 0.2], vec![1.0, 1.1], 2).unwrap();
        assert_eq!((c.t(), c.u()), (a.t(), a.u()));
    }

    #[test]
    fn invalid_readings_are_dropped_and_noise_kept() {
        let r =
            parse(r#"{"t": [0.1, 0.2, 0.3, 0.4], "u": [1, 9, 9, 2], "valid": [true, false, 0, 1], "noise": 0.01}"#, 2)
                .unwrap();
        assert_eq!((r.t(), r.u(), r.noise()), (&[0.1, 0.4][..], &[1.0, 2.0][..], Some(0.01)));
        // Fields keep the input's positions.
        assert_eq!(r.t_field(1), "readings.t[3]");
        // Times are checked on the kept readings only.
        assert!(parse(r#"{"t": [0.1, 0.05, 0.3], "u": [1, 1, 1], "valid": [true, false, true]}"#, 1).is_ok());
        assert_eq!(field(r#"{"t": [0.1, 0.2, 0.3], "u": [1, 1, 1], "valid": [true, false, false]}"#, 2), "readings");
    }

    #[test]
    fn errors_name_the_field() {
        assert_eq!(field("null", 1), "readings");
        assert_eq!(field("3", 1), "readings");
        assert_eq!(field("[]", 1), "readings");
        assert_eq!(field(r#"{"t": [], "u": []}"#, 1), "readings");
        assert_eq!(field(r#"{"t": [0.1], "u": [1]}"#, 2), "readings");
        assert_eq!(field(r#"{"u": [1]}"#, 1), "readings.t");
        assert_eq!(field(r#"{"t": 0.1, "u": [1]}"#, 1), "readings.t");
        assert_eq!(field(r#"{"t": [0.1, "x"], "u": [1, 2]}"#, 1), "readings.t[1]");
        assert_eq!(field(r#"{"t": [0.1], "u": [1, 2]}"#, 1), "readings.u");
        assert_eq!(field(r#"{"t": [0.1, 0.1], "u": [1, 2]}"#, 1), "readings.t[1]");
        assert_eq!(field(r#"{"t": [0.2, 0.1], "u": [1, 2]}"#, 1), "readings.t[1]");
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "valid": [true, true]}"#, 1), "readings.valid");
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "valid": ["yes"]}"#, 1), "readings.valid");
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "valid": true}"#, 1), "readings.valid");
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "noise": -0.1}"#, 1), "readings.noise");
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "noise": "big"}"#, 1), "readings.noise");
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "bias": 0.1}"#, 1), "readings.bias");
        assert_eq!(field(r#"[{"t": 0.1}]"#, 1), "readings[0].u");
        assert_eq!(field(r#"[{"t": 0.1, "u": 1}, 3]"#, 1), "readings[1]");
        assert_eq!(field(r#"[{"t": 0.1, "u": 1, "w": 2}]"#, 1), "readings[0].w");
        assert_eq!(field(r#"[{"t": 0.2, "u": 1}, {"t": 0.1, "u": 1}]"#, 1), "readings[1].t");
        let nan = Readings::new(vec![0.1, f64::NAN], vec![1.0, 1.0], 1).unwrap_err();
        assert!(nan.to_string().starts_with("readings.t[1]:"));
        assert!(Readings::new(vec![0.1], vec![1.0, 1.0], 1).unwrap_err().to_string().starts_with("readings.u:"));
    }
}
