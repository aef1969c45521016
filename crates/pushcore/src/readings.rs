//! Finger-contact readings, as both observers take them: parsed once, from
//! either layout of the input tree, with errors that name the field.
//!
//! * Columns, a sensor's stream: `{"t": [...], "u": [...], "valid": [...],
//!   "noise": sigma}`. `valid` (optional, booleans, one per reading) flags
//!   the readings to keep: the others are dropped, whatever they hold;
//!   `noise` (optional, finite, >= 0) is the stated standard deviation of
//!   `u`. Errors name `readings.t[3]`, `readings.valid`, `readings.noise`.
//!   `measurement` (optional) says what `u` is: `"contact"` (the default,
//!   the contact's polar angle on the finger) or `"force_direction"` (the
//!   direction of the measured force, as two bending bridges report it,
//!   which contact friction turns off the contact normal by up to
//!   `atan(mu_c)`). Errors name `readings.measurement`.
//! * Forces, a sensor's force estimate in the finger frame: `{"t": [...],
//!   "fx": [...], "fy": [...], "valid": [...], "noise": sigma_f}`, the
//!   force the object exerts on the finger (N). It points into the finger
//!   at the contact, so its direction is read as `u = atan2(-fy, -fx)` in
//!   (-pi, pi], as `pushsense sense` reports `u`; the measurement is
//!   `force_direction` (a `measurement` of `"contact"` is refused). `noise`
//!   (N, per axis) becomes the rms over the kept readings of
//!   `noise / |f|`, the angle's standard deviation for an isotropic force
//!   noise. A kept reading of zero force has no direction: an error.
//! * Rows: `[{"t": .., "u": ..}, ...]`. Errors name `readings[3].t`.
//!   `{"t": .., "u": null}` is an instant without contact (a *gap*).
//!
//! Gaps: a stream's readings flagged `valid: false` and the rows whose `u`
//! is null are kept apart, as times only ([`Readings::gaps`]): `locate`
//! takes them as evidence that the finger read no contact there; the GHO
//! observer ignores them.
//!
//! `locate` predicts what the measurement says ([`Measurement::predict`]),
//! and so does the GHO observer ([`crate::observe::measurement`]).
//!
//! Every number is finite and the kept readings' times increase strictly.
//! How many readings are needed, and what the times may be beyond that,
//! is the caller's to say (see [`Readings::parse`]).

use crate::geometry::finger::wrap_angle;
use crate::geometry::Finger;
use crate::input::Node;
use crate::{Error, Result};

/// How the readings were laid out in the input (for naming fields).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// `{"t": [...], "u": [...]}`.
    Columns,
    /// `[{"t": .., "u": ..}, ...]`.
    Rows,
    /// `{"t": [...], "fx": [...], "fy": [...]}`: `u` named by `fx`.
    Forces,
}

/// What a reading `u` means (`readings.measurement`).
///
/// Both observers fit the predicted measurement ([`Measurement::predict`];
/// the GHO observer's rolling model, [`crate::observe::measurement`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Measurement {
    /// The contact's polar angle on the finger (a three-bridge sensor, or
    /// readings of the contact itself).
    #[default]
    Contact,
    /// The direction of the measured force on the finger, `atan2(-fy, -fx)`:
    /// the contact normal's direction only without contact friction.
    ForceDirection,
}

impl Measurement {
    /// The name in the input: `"contact"` or `"force_direction"`.
    pub fn name(self) -> &'static str {
        match self {
            Measurement::Contact => "contact",
            Measurement::ForceDirection => "force_direction",
        }
    }

    /// The reading a contact at `u` on `finger` gives, the contact carrying
    /// the normal force `normal` and the tangential force `tangential` (a
    /// trajectory's `normal_force` and `tangential_force`: the finger's
    /// force on the object is `N n + T t`, `n` the finger's outward normal,
    /// `t` it turned by +90 degrees, towards increasing `u`).
    ///
    /// * `Contact`: `u`.
    /// * `ForceDirection`: the force on the finger, `-(N n + T t)`, read as
    ///   the two bending bridges do, `atan2(-f_y, -f_x)`: on a disk
    ///   `u + atan2(T, N)` in (-pi, pi]; on an ellipse finger that angle
    ///   is the normal's, and the polar angle of the point with that normal
    ///   is reported (as the sensor model does). Without a tangential force
    ///   (`T = 0`, as always at `mu_c = 0`) exactly `u`. A line finger's
    ///   force is along its normal: `u` (its readings are a position, and
    ///   the problems refuse the force direction on it).
    pub fn predict(self, finger: &Finger, u: f64, normal: f64, tangential: f64) -> f64 {
        if self == Measurement::Contact || tangential == 0.0 {
            return u;
        }
        let delta = tangential.atan2(normal);
        match *finger {
            Finger::Disk { .. } => wrap_angle(u + delta),
            Finger::Ellipse { a, b, angle } => {
                let up = u - angle;
                let psi = (a * a * up.sin()).atan2(b * b * up.cos()) + delta;
                wrap_angle(angle + (b * b * psi.sin()).atan2(a * a * psi.cos()))
            }
            Finger::Line { .. } => u,
        }
    }

    pub(crate) fn from_node(n: &Node) -> Result<Measurement> {
        match n.str()? {
            "contact" => Ok(Measurement::Contact),
            "force_direction" => Ok(Measurement::ForceDirection),
            other => Err(n.error(format!("must be \"contact\" or \"force_direction\", got {other:?}"))),
        }
    }
}

/// Validated readings: `u` (the contact reading, in the finger's units) at
/// the strictly increasing times `t` (s), invalid ones dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct Readings {
    t: Vec<f64>,
    u: Vec<f64>,
    /// Each kept reading's position in the input (before dropping).
    source: Vec<usize>,
    /// The times of the readings without a contact (`valid: false`, or a
    /// row's `u: null`), and their positions in the input.
    gaps: Vec<f64>,
    gap_source: Vec<usize>,
    noise: Option<f64>,
    layout: Layout,
    measurement: Measurement,
}

const KEYS: &[&str] = &["t", "u", "valid", "noise", "measurement"];
const FORCE_KEYS: &[&str] = &["t", "fx", "fy", "valid", "noise", "measurement"];

impl Readings {
    /// Readings already in memory (programmatic callers), with the same
    /// checks as parsed ones; at least `min` of them.
    pub fn new(t: Vec<f64>, u: Vec<f64>, min: usize) -> Result<Readings> {
        if t.len() != u.len() {
            return Err(Error::invalid("readings.u", format!("has {} entries, readings.t has {}", u.len(), t.len())));
        }
        let r = Readings {
            source: (0..t.len()).collect(),
            t,
            u,
            gaps: Vec::new(),
            gap_source: Vec::new(),
            noise: None,
            layout: Layout::Columns,
            measurement: Measurement::Contact,
        };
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
                let (mut t, mut u, mut source) = (Vec::new(), Vec::new(), Vec::new());
                let (mut gaps, mut gap_source) = (Vec::new(), Vec::new());
                let mut last: Option<(usize, f64)> = None;
                for (j, row) in n.list()?.into_iter().enumerate() {
                    let row = row.map_keys(&["t", "u"])?;
                    let tj = row.req("t")?.num()?;
                    // Every row's time, gaps included, follows the one before.
                    if let Some((i, ti)) = last {
                        if tj <= ti {
                            return Err(Error::invalid(
                                row.path("t"),
                                format!("must be later than readings[{i}].t ({ti} s), got {tj} s"),
                            ));
                        }
                    }
                    last = Some((j, tj));
                    if row.has("u") && row.opt("u").is_none() {
                        // `u: null`: no contact read at tj.
                        gaps.push(tj);
                        gap_source.push(j);
                        continue;
                    }
                    t.push(tj);
                    u.push(row.req("u")?.num()?);
                    source.push(j);
                }
                Readings {
                    source,
                    t,
                    u,
                    gaps,
                    gap_source,
                    noise: None,
                    layout: Layout::Rows,
                    measurement: Measurement::Contact,
                }
            }
            crate::input::Value::Map(_) if n.has("fx") || n.has("fy") => Readings::forces(n)?,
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
                let keep = kept(&m, t.len())?;
                let noise = noise(&m)?;
                let measurement = match m.opt("measurement") {
                    None => Measurement::Contact,
                    Some(x) => Measurement::from_node(&x)?,
                };
                let gap_source = dropped(&keep, t.len());
                Readings {
                    t: keep.iter().map(|&k| t[k]).collect(),
                    u: keep.iter().map(|&k| u[k]).collect(),
                    gaps: gap_source.iter().map(|&k| t[k]).collect(),
                    gap_source,
                    source: keep,
                    noise,
                    layout: Layout::Columns,
                    measurement,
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

    /// The force form: `u = atan2(-fy, -fx)` (the force on the finger points
    /// into it at the contact), a force-direction measurement.
    fn forces(n: &Node) -> Result<Readings> {
        let m = n.map_keys(FORCE_KEYS)?;
        let t = m.req("t")?.nums()?;
        let fx = m.req("fx")?.nums()?;
        let fy = m.req("fy")?.nums()?;
        for (name, f) in [("fx", &fx), ("fy", &fy)] {
            if f.len() != t.len() {
                return Err(Error::invalid(
                    m.path(name),
                    format!("has {} entries, {} has {}", f.len(), m.path("t"), t.len()),
                ));
            }
        }
        if let Some(x) = m.opt("measurement") {
            if Measurement::from_node(&x)? != Measurement::ForceDirection {
                return Err(x.error("a force stream measures the force's direction: must be \"force_direction\""));
            }
        }
        let keep = kept(&m, t.len())?;
        let mut u = Vec::with_capacity(keep.len());
        let mut inv_f2 = 0.0;
        for &k in &keep {
            let f2 = fx[k] * fx[k] + fy[k] * fy[k];
            if !(f2 > 0.0) {
                return Err(Error::invalid(
                    format!("{}[{k}]", m.path("fx")),
                    "the force (fx, fy) is zero: it has no direction (flag the reading invalid)",
                ));
            }
            inv_f2 += 1.0 / f2;
            let a = (-fy[k]).atan2(-fx[k]);
            u.push(if a <= -std::f64::consts::PI { a + 2.0 * std::f64::consts::PI } else { a });
        }
        // sigma_u = sigma_f / |f| per reading; one figure: their rms.
        let noise = noise(&m)?.map(|s| if keep.is_empty() { 0.0 } else { s * (inv_f2 / keep.len() as f64).sqrt() });
        let gap_source = dropped(&keep, t.len());
        Ok(Readings {
            t: keep.iter().map(|&k| t[k]).collect(),
            u,
            gaps: gap_source.iter().map(|&k| t[k]).collect(),
            gap_source,
            source: keep,
            noise,
            layout: Layout::Forces,
            measurement: Measurement::ForceDirection,
        })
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

    /// The readings averaged in blocks of `h` seconds from the first (which
    /// stays alone): each block's mean time and mean reading (unwrapped onto
    /// its first), when the readings are at least twice that dense (median
    /// spacing at most `h / 2`); `None` otherwise.
    pub fn averaged(&self, h: f64) -> Option<Readings> {
        let n = self.len();
        if n < 3 || !(h > 0.0) {
            return None;
        }
        let mut d: Vec<f64> = self.t.windows(2).map(|w| w[1] - w[0]).collect();
        let m = d.len() / 2;
        d.select_nth_unstable_by(m, f64::total_cmp);
        if d[m] > 0.5 * h {
            return None;
        }
        let (mut t, mut u, mut source) = (vec![self.t[0]], vec![self.u[0]], vec![self.source[0]]);
        let mut i = 1;
        while i < n {
            let k = ((self.t[i] - self.t[0]) / h).ceil().max(1.0);
            let end = self.t[0] + k * h;
            let (mut st, mut su, mut c) = (0.0, 0.0, 0.0);
            let u0 = self.u[i];
            let first = i;
            // (the block's first reading always, whatever rounding says of it)
            while i < n && (i == first || self.t[i] <= end) {
                st += self.t[i];
                su += u0 + wrap_angle(self.u[i] - u0);
                c += 1.0;
                i += 1;
            }
            t.push(st / c);
            u.push(su / c);
            source.push(self.source[first]);
        }
        Some(Readings { t, u, source, ..self.clone() })
    }

    /// The readings from the `from`-th kept one on (the same noise, layout
    /// and measurement; fields still named by their input positions).
    pub fn from_index(&self, from: usize) -> Readings {
        let k = from.min(self.len());
        Readings { t: self.t[k..].to_vec(), u: self.u[k..].to_vec(), source: self.source[k..].to_vec(), ..self.clone() }
    }

    /// Appends a stream's reading after the last (checked by the caller).
    pub fn push(&mut self, t: f64, u: f64) {
        self.source.push(self.source.last().map_or(0, |&k| k + 1));
        self.t.push(t);
        self.u.push(u);
    }

    /// Keeps the first reading (the time origin) and the last `n`.
    pub fn trim_to_last(&mut self, n: usize) {
        let len = self.t.len();
        if len > n + 1 {
            let cut = 1..len - n;
            self.t.drain(cut.clone());
            self.u.drain(cut.clone());
            self.source.drain(cut);
        }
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

    /// The times of the readings without a contact: a stream's `valid:
    /// false` ones, the rows with `u: null`; in input order.
    pub fn gaps(&self) -> &[f64] {
        &self.gaps
    }

    /// The field of the `k`-th gap's time.
    pub fn gap_field(&self, k: usize) -> String {
        let j = self.gap_source.get(k).copied().unwrap_or(k);
        match self.layout {
            Layout::Rows => format!("readings[{j}].t"),
            _ => format!("readings.t[{j}]"),
        }
    }

    /// The stated standard deviation of `u` (`readings.noise`), if stated.
    pub fn noise(&self) -> Option<f64> {
        self.noise
    }

    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// What `u` means (`readings.measurement`; [`Measurement::Contact`]
    /// unless stated, [`Measurement::ForceDirection`] for a force stream).
    pub fn measurement(&self) -> Measurement {
        self.measurement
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
            Layout::Forces if name == "u" => format!("readings.fx[{j}]"),
            Layout::Forces => format!("readings.{name}[{j}]"),
            Layout::Rows => format!("readings[{j}].{name}"),
        }
    }
}

/// The kept readings' positions: those `valid` flags true (all without it).
fn kept(m: &Node, n: usize) -> Result<Vec<usize>> {
    let valid = match m.opt("valid") {
        None => vec![true; n],
        Some(v) => {
            let bad = || v.error("must be booleans, one per reading");
            let items = v.list().map_err(|_| bad())?;
            if items.len() != n {
                return Err(bad());
            }
            items.iter().map(|x| x.bool().map_err(|_| bad())).collect::<Result<Vec<bool>>>()?
        }
    };
    Ok((0..n).filter(|&k| valid[k]).collect())
}

/// The positions `0..n` not in `keep` (increasing).
fn dropped(keep: &[usize], n: usize) -> Vec<usize> {
    let mut kept = vec![false; n];
    for &k in keep {
        kept[k] = true;
    }
    (0..n).filter(|&k| !kept[k]).collect()
}

/// `noise`: absent, or finite and >= 0.
fn noise(m: &Node) -> Result<Option<f64>> {
    match m.opt("noise") {
        None => Ok(None),
        Some(x) => {
            let s = x.num()?;
            if s < 0.0 {
                return Err(x.error(format!("must be finite and >= 0, got {s}")));
            }
            Ok(Some(s))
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
    fn gaps_are_kept_apart_as_times() {
        let r = parse(r#"[{"t": 0.1, "u": 1.0}, {"t": 0.2, "u": null}, {"t": 0.3, "u": 1.2}]"#, 1).unwrap();
        assert_eq!((r.t(), r.u(), r.gaps()), (&[0.1, 0.3][..], &[1.0, 1.2][..], &[0.2][..]));
        assert_eq!((r.t_field(1), r.gap_field(0)), ("readings[2].t".into(), "readings[1].t".into()));
        let c = parse(r#"{"t": [0.1, 0.2, 0.3], "u": [1, 9, 2], "valid": [true, false, true]}"#, 1).unwrap();
        assert_eq!((c.gaps(), c.gap_field(0)), (&[0.2][..], "readings.t[1]".into()));
        // Gaps alone are not enough, and a gap's time is checked like any row's.
        assert_eq!(field(r#"[{"t": 0.1, "u": null}]"#, 1), "readings");
        assert_eq!(field(r#"[{"t": 0.2, "u": 1}, {"t": 0.1, "u": null}]"#, 1), "readings[1].t");
        assert_eq!(field(r#"[{"t": 0.2, "u": null}, {"t": 0.2, "u": 1}]"#, 1), "readings[1].t");
        assert_eq!(field(r#"[{"t": null, "u": null}]"#, 1), "readings[0].t");
        assert_eq!(field(r#"[{"t": 0.1, "u": [1]}]"#, 1), "readings[0].u");
        assert_eq!(field(r#"[{"t": 0.1, "u": 1}, {"t": 0.2, "u": null, "valid": false}]"#, 1), "readings[1].valid");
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

    #[test]
    fn the_measurement_is_stated_or_contact() {
        let a = parse(r#"{"t": [0.1], "u": [1]}"#, 1).unwrap();
        let b = parse(r#"{"t": [0.1], "u": [1], "measurement": "force_direction"}"#, 1).unwrap();
        let c = parse(r#"{"t": [0.1], "u": [1], "measurement": "contact"}"#, 1).unwrap();
        let d = parse(r#"[{"t": 0.1, "u": 1}]"#, 1).unwrap();
        assert_eq!(a.measurement(), Measurement::Contact);
        assert_eq!(b.measurement(), Measurement::ForceDirection);
        assert_eq!((c.measurement(), d.measurement()), (Measurement::Contact, Measurement::Contact));
        assert_eq!((a.t(), a.u()), (b.t(), b.u()));
        assert_eq!(b.measurement().name(), "force_direction");
        assert_eq!(Readings::new(vec![0.1], vec![1.0], 1).unwrap().measurement(), Measurement::Contact);
    }

    #[test]
    fn a_force_stream_is_read_as_the_force_direction() {
        use std::f64::consts::PI;
        // Forces on the finger, pointing into it: the contact at u has -f along (cos u, sin u).
        let us: [f64; 5] = [0.3, PI / 2.0, -2.0, PI, 3.0];
        let (fx, fy): (Vec<f64>, Vec<f64>) = us.iter().map(|&u| (-0.3 * u.cos(), -0.3 * u.sin())).unzip();
        let t: Vec<f64> = (1..=us.len()).map(|k| 0.1 * k as f64).collect();
        let text = format!(r#"{{"t": {t:?}, "fx": {fx:?}, "fy": {fy:?}, "noise": 0.003}}"#);
        let r = parse(&text, 1).unwrap();
        assert_eq!(r.measurement(), Measurement::ForceDirection);
        assert_eq!(r.layout(), Layout::Forces);
        for (got, want) in r.u().iter().zip(us) {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
        // u = pi exactly, not -pi: the range is (-pi, pi].
        let pi = parse(r#"{"t": [0.1], "fx": [0.5], "fy": [0.0]}"#, 1).unwrap();
        assert_eq!(pi.u(), &[PI][..]);
        // noise 3 mN at 0.3 N: 0.01 rad.
        assert!((r.noise().unwrap() - 0.01).abs() < 1e-15);
        // Invalid readings dropped (a zero force among them is fine), fields named by fx.
        let v = parse(
            r#"{"t": [0.1, 0.2, 0.3], "fx": [0, 0, -1], "fy": [0, 1, 0], "valid": [false, true, true], "measurement": "force_direction"}"#,
            1,
        )
        .unwrap();
        assert_eq!(
            (v.t(), v.u_field(0), v.t_field(1)),
            (&[0.2, 0.3][..], "readings.fx[1]".into(), "readings.t[2]".into())
        );
        assert!((v.u()[0] + PI / 2.0).abs() < 1e-15 && v.u()[1] == 0.0);
    }

    #[test]
    fn measurement_and_force_errors_name_the_field() {
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "measurement": "angle"}"#, 1), "readings.measurement");
        assert_eq!(field(r#"{"t": [0.1], "u": [1], "measurement": 1}"#, 1), "readings.measurement");
        assert_eq!(field(r#"[{"t": 0.1, "u": 1, "measurement": "contact"}]"#, 1), "readings[0].measurement");
        let f = r#""t": [0.1, 0.2], "fx": [1, 1], "fy": [0, 1]"#;
        assert_eq!(field(&format!(r#"{{{f}, "measurement": "contact"}}"#), 1), "readings.measurement");
        assert_eq!(field(&format!(r#"{{{f}, "measurement": "x"}}"#), 1), "readings.measurement");
        assert_eq!(field(&format!(r#"{{{f}, "u": [1, 2]}}"#), 1), "readings.u");
        assert_eq!(field(&format!(r#"{{{f}, "noise": -1}}"#), 1), "readings.noise");
        assert_eq!(field(&format!(r#"{{{f}, "valid": [true]}}"#), 1), "readings.valid");
        assert_eq!(field(r#"{"t": [0.1], "fx": [1]}"#, 1), "readings.fy");
        assert_eq!(field(r#"{"t": [0.1], "fy": [1]}"#, 1), "readings.fx");
        assert_eq!(field(r#"{"fx": [1], "fy": [1]}"#, 1), "readings.t");
        assert_eq!(field(r#"{"t": [0.1, 0.2], "fx": [1], "fy": [1, 1]}"#, 1), "readings.fx");
        assert_eq!(field(r#"{"t": [0.1], "fx": [1], "fy": [1, 1]}"#, 1), "readings.fy");
        assert_eq!(field(r#"{"t": [0.1], "fx": ["a"], "fy": [1]}"#, 1), "readings.fx[0]");
        assert_eq!(field(r#"{"t": [0.1, 0.2], "fx": [1, 0], "fy": [1, 0]}"#, 1), "readings.fx[1]");
        assert_eq!(field(r#"{"t": [0.2, 0.1], "fx": [1, 1], "fy": [1, 1]}"#, 1), "readings.t[1]");
        assert_eq!(field(r#"{"t": [0.1], "fx": [1], "fy": [1]}"#, 2), "readings");
    }
}
