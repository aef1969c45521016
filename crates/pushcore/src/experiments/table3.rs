//! The seed paper's Table 3 protocol (Section 6.2): random finger and object
//! shapes and random pushes from rest; the initial, one intermediate and
//! the final finger contacts are recorded; the initial-pose observer is
//! asked where the object started.
//!
//! # Generators (lengths in metres)
//!
//! * Ellipse object: semi-axis `a ~ U[0.015, 0.04]`, `b = a U[0.3, 0.9]`.
//! * Convex polygon object: `n ~ U{3..8}` vertices at sorted uniform angles
//!   and radii `R U[0.6, 1]`, `R ~ U[0.02, 0.04]`, and their convex hull;
//!   redrawn unless every interior angle is below 170 degrees and every edge
//!   at least `0.15 R` long (so that 3 guesses per edge are meaningful).
//! * Ellipse finger: `a ~ U[0.005, 0.015]`, `b = a U[0.4, 1]`, orientation
//!   `U[0, pi)`. Line finger: normal at a uniform angle.
//! * Object mass 0.1 kg (the motion does not depend on it).
//! * The push: the true contact is a uniform edge and `s0` in the middle 80%
//!   of it (polygon) or `s0 ~ U[-pi, pi)` (ellipse); `u0 ~ U(-pi, pi]` on an
//!   ellipse finger, `U[-0.01, 0.01]` m on a line; a constant finger
//!   acceleration from rest, of magnitude `U[0.1, 0.5]` m/s^2 and direction
//!   within 60 degrees of the finger's outward normal at the contact;
//!   duration `T ~ U[0.5, 1]` s. Readings at `T/2` and `T`.
//! * A push whose contact breaks, reaches a vertex or touches a second
//!   feature before `T` is redrawn (the paper's pushes kept one edge in
//!   contact); so is one the integrator fails on.
//! * Readings are exact (the simulator's, accurate to about 1e-9) unless a
//!   noise level `sigma` is given: then each reading gets Gaussian noise of
//!   standard deviation `sigma` (rad; on the line finger, whose `u` is a
//!   length, `sigma` times 1 cm, the arc a radian covers on a 1 cm
//!   fingertip), drawn after the push from the test's stream, and the
//!   observer is told (`observer.noise`). The pushes are the same at every
//!   noise level.
//! * The sensor ([`Sensing`]): with `rate > 0` the readings are a dense
//!   stream at `t = k / rate`, `k = 1 .. floor(T rate)` (a strain-gauge
//!   fingertip's 2000 Hz), each with Gaussian noise `sigma` and a constant
//!   bias `b` (the same units and line-finger scaling); the observer is told
//!   the sensor's RMS error `sqrt(sigma^2 + b^2)`, what a calibration report
//!   gives, not the bias itself. Its shooting aims at a local fit to the
//!   stream and its least squares use every reading.
//!
//! # Verdict
//!
//! A test succeeds when the best candidate occupies the same region of the
//! plane as the true pose to within 0.1 mm ([`region_distance`], so a
//! symmetric twin counts as right) and no different pose explains the
//! readings as well (the observer does not report an ambiguity). It fails
//! when the best candidate is elsewhere, when two different poses explain
//! the readings (ambiguous), or when nothing explains them.
//!
//! With noise or bias (the sensor's criterion): a test succeeds
//! when the best candidate is on the right edge (or a symmetric twin of it)
//! and puts the object's centroid within 1 mm and its orientation within 1
//! degree of the truth (modulo pi on an ellipse); the observer groups poses
//! within 1 mm (`observer.pose_tolerance`). Whether it also succeeds
//! *strictly* is reported beside: no different pose explains the readings
//! as well (not ambiguous) and the best one explains them within the
//! stated noise. With noise, a different pose that the readings cannot
//! tell apart is often physical: on a frictionless plane two edges at the
//! same distance from the centroid give the same push.
//!
//! # All pushes
//!
//! [`Protocol::AllPushes`] keeps every push as first drawn (only one the
//! integrator fails on is redrawn): it runs to `T` through whatever its
//! contact does (corners, the next edge, breaks and regained contact), and
//! a reading taken while the finger touches nothing is a gap, written
//! `{"t": .., "u": null}`. The object, finger, contact and push are the
//! same draws as the paper protocol's first attempt. The locate problem
//! says `observer.gap_force: 0` (the simulator's readings are exact: a gap
//! is no contact at all). The verdict is the paper protocol's. A test
//! whose readings are all gaps cannot be located: it counts as not found.
//! [`Handover`] (`Table3TestResult::handover`) counts the push's `vertex`
//! and `contact_break` events before `T`, to report the pushes that cross
//! a corner on their own.
//!
//! Every test draws from its own random stream ([`StreamRng::stream`] of the seed,
//! the row and the test's index): a test does not depend on which others
//! run, so the results are the same serial or parallel, whole or in chunks.

use super::convex_hull;
use super::rng::StreamRng;
use crate::locate::{locate, region_distance, Pose, Problem};
use crate::scenario::{Scenario, Value};
use crate::simulate::simulate_at;
use crate::{Error, Result, Vec2};
use serde_json::json;
use std::f64::consts::PI;

/// A row of Table 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Row {
    EllipseEllipse,
    LineEllipse,
    EllipsePolygon,
    /// Ellipse finger and polygon with support friction 0.3 (the paper's
    /// 105 tests "under friction", Section 6.2).
    PolygonFriction,
}

/// The paper's figures for a row: tests and successes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperRow {
    pub tests: usize,
    pub successes: usize,
}

impl Row {
    pub const ALL: [Row; 4] = [Row::EllipseEllipse, Row::LineEllipse, Row::EllipsePolygon, Row::PolygonFriction];

    pub fn name(self) -> &'static str {
        match self {
            Row::EllipseEllipse => "ellipse-ellipse",
            Row::LineEllipse => "line-ellipse",
            Row::EllipsePolygon => "ellipse-polygon",
            Row::PolygonFriction => "ellipse-polygon, support friction 0.3",
        }
    }

    pub fn key(self) -> &'static str {
        match self {
            Row::EllipseEllipse => "ellipse-ellipse",
            Row::LineEllipse => "line-ellipse",
            Row::EllipsePolygon => "ellipse-polygon",
            Row::PolygonFriction => "polygon-friction",
        }
    }

    pub fn from_key(k: &str) -> Result<Row> {
        Row::ALL.into_iter().find(|r| r.key() == k).ok_or_else(|| {
            Error::invalid(
                "row",
                format!("must be one of ellipse-ellipse, line-ellipse, ellipse-polygon, polygon-friction; got {k:?}"),
            )
        })
    }

    pub fn paper(self) -> PaperRow {
        match self {
            Row::EllipseEllipse => PaperRow { tests: 1000, successes: 978 },
            Row::LineEllipse => PaperRow { tests: 1000, successes: 975 },
            Row::EllipsePolygon => PaperRow { tests: 200, successes: 189 },
            Row::PolygonFriction => PaperRow { tests: 105, successes: 94 },
        }
    }

    pub fn support_friction(self) -> f64 {
        if self == Row::PolygonFriction {
            0.3
        } else {
            0.0
        }
    }

    pub(crate) fn id(self) -> u64 {
        match self {
            Row::EllipseEllipse => 1,
            Row::LineEllipse => 2,
            Row::EllipsePolygon => 3,
            Row::PolygonFriction => 4,
        }
    }
}

/// One generated test: the true scenario and the observer's problem.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The push with its true initial contact (a scenario, as JSON).
    pub scenario: serde_json::Value,
    /// The locate problem: the scenario without `contact.edge` / `contact.s`,
    /// with the readings.
    pub problem: serde_json::Value,
    /// True contact: edge (`None` on an ellipse) and `s0`.
    pub edge: Option<usize>,
    pub s: f64,
    pub pose: Pose,
    /// Pushes redrawn before this one was feasible.
    pub redraws: usize,
    /// Standard deviation of the noise added to the readings, and their
    /// bias (units of `u`).
    pub noise: f64,
    pub bias: f64,
}

/// Which pushes a row keeps (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Protocol {
    /// The paper's: pushes that keep their edge to `T`, others redrawn.
    #[default]
    Paper,
    /// Every push as drawn, followed through its hand-overs.
    AllPushes,
}

impl Protocol {
    pub fn key(self) -> &'static str {
        match self {
            Protocol::Paper => "paper",
            Protocol::AllPushes => "all_pushes",
        }
    }

    pub fn from_key(k: &str) -> Result<Protocol> {
        match k {
            "paper" => Ok(Protocol::Paper),
            "all_pushes" => Ok(Protocol::AllPushes),
            _ => Err(Error::invalid("protocol", format!("must be \"paper\" or \"all_pushes\", got {k:?}"))),
        }
    }
}

/// What one push did before `T`: its corners (`vertex` events), breaks
/// (`contact_break` events) and the readings taken without contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Handover {
    pub corners: usize,
    pub breaks: usize,
    pub gap_readings: usize,
}

/// What reads the finger contact: the paper's two exact readings
/// (`Sensing::default()`), the same with noise, or a sensor's dense stream.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sensing {
    /// Standard deviation of the Gaussian noise on each reading (rad).
    pub noise: f64,
    /// Constant bias of every reading (rad).
    pub bias: f64,
    /// Sampling rate (Hz) of a dense stream; 0: readings at `T/2` and `T`.
    pub rate: f64,
}

impl Sensing {
    /// Exact readings, or noisy ones (the paper's two, with `sigma`).
    pub fn noise(sigma: f64) -> Sensing {
        Sensing { noise: sigma, ..Sensing::default() }
    }

    fn noisy(&self) -> bool {
        self.noise > 0.0 || self.bias != 0.0
    }

    fn check(&self) -> Result<()> {
        if !(self.noise >= 0.0 && self.noise.is_finite()) {
            return Err(Error::invalid("noise", format!("must be a finite non-negative number, got {}", self.noise)));
        }
        if !self.bias.is_finite() {
            return Err(Error::invalid("bias", format!("must be finite, got {}", self.bias)));
        }
        if !(self.rate >= 0.0 && self.rate <= 1e5) {
            return Err(Error::invalid(
                "rate",
                format!("must be 0 (two readings) or a rate up to 1e5 Hz, got {}", self.rate),
            ));
        }
        Ok(())
    }
}

/// How a test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Success,
    /// The best candidate is not the true pose.
    Wrong,
    /// Two or more different poses explain the readings.
    Ambiguous,
    /// No candidate explains the readings.
    NotFound,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Success => "success",
            Verdict::Wrong => "wrong",
            Verdict::Ambiguous => "ambiguous",
            Verdict::NotFound => "not_found",
        }
    }
}

/// The result of one test.
#[derive(Clone, Debug)]
pub struct Table3TestResult {
    pub index: usize,
    pub verdict: Verdict,
    /// Region distance (m) of the best candidate from the true pose
    /// (infinite without candidates).
    pub error: f64,
    /// Residual of the best candidate, and of the best *different* pose
    /// (infinite when there is none).
    pub residual: f64,
    pub runner_up: f64,
    /// The noise-free verdict's demands met as well: explained, unambiguous,
    /// right (equal to `verdict == Success` for exact readings).
    pub strict: bool,
    /// The observer's own flags: two different poses explain the readings;
    /// some pose explains them (within the stated noise).
    pub ambiguous: bool,
    pub explained: bool,
    /// Distance (m) of the best candidate's centroid from the truth, and its
    /// orientation error (rad, modulo the object's symmetry period).
    pub position_error: f64,
    pub angle_error: f64,
    pub candidates: usize,
    pub simulations: usize,
    pub rhs_evaluations: usize,
    /// What the push did before `T` (all zero under the paper protocol).
    pub handover: Handover,
    /// The observer followed pushes through their hand-overs.
    pub through: bool,
    pub generated: Generated,
}

/// Success criterion: the best candidate within this of the true pose (m).
pub const POSE_CRITERION: f64 = 1e-4;
/// With noise: the centroid within this (m) and the orientation within
/// [`NOISY_ANGLE`] (rad) of the truth.
pub const NOISY_POSITION: f64 = 1e-3;
pub const NOISY_ANGLE: f64 = 1.0 * PI / 180.0;

pub(crate) fn ellipse_object(r: &mut StreamRng) -> serde_json::Value {
    let a = r.range(0.015, 0.04);
    let b = a * r.range(0.3, 0.9);
    json!({"type": "ellipse", "a": a, "b": b, "mass": 0.1})
}

fn ellipse_finger(r: &mut StreamRng) -> serde_json::Value {
    let a = r.range(0.005, 0.015);
    let b = a * r.range(0.4, 1.0);
    json!({"type": "ellipse", "a": a, "b": b, "angle": r.range(0.0, PI)})
}

pub(crate) fn polygon_object(r: &mut StreamRng) -> serde_json::Value {
    loop {
        let n = r.int(3, 8);
        let big = r.range(0.02, 0.04);
        let mut ang: Vec<f64> = (0..n).map(|_| r.range(0.0, 2.0 * PI)).collect();
        ang.sort_by(f64::total_cmp);
        let pts: Vec<Vec2> = ang
            .iter()
            .map(|&t| {
                let rad = big * r.range(0.6, 1.0);
                Vec2::new(rad * t.cos(), rad * t.sin())
            })
            .collect();
        let h = convex_hull(&pts, 0.0);
        let m = h.len();
        if m < 3 {
            continue;
        }
        let ok = (0..m).all(|i| {
            let (e1, e2) = (h[i] - h[(i + m - 1) % m], h[(i + 1) % m] - h[i]);
            let turn = e1.perp(&e2).atan2(e1.dot(&e2));
            // Exterior angle >= 10 degrees: interior angle <= 170.
            e1.x.hypot(e1.y) >= 0.15 * big && turn >= 10f64.to_radians()
        });
        if ok {
            let v: Vec<[f64; 2]> = h.iter().map(|p| [p.x, p.y]).collect();
            return json!({"type": "polygon", "vertices": v, "mass": 0.1});
        }
    }
}

/// Generates test `index` of `row` from `seed`, read by `sensing` (see the
/// module documentation).
pub fn generate(row: Row, seed: u64, index: usize, sensing: Sensing) -> Result<Generated> {
    generate_in(row, seed, index, sensing, Protocol::Paper).map(|(g, _)| g)
}

/// [`generate`] under `protocol`, with what the push did before `T`.
pub fn generate_in(
    row: Row,
    seed: u64,
    index: usize,
    sensing: Sensing,
    protocol: Protocol,
) -> Result<(Generated, Handover)> {
    sensing.check()?;
    let all = protocol == Protocol::AllPushes;
    let mut r = StreamRng::stream(seed, row.id(), index as u64);
    for redraws in 0..10_000 {
        let object = match row {
            Row::EllipseEllipse | Row::LineEllipse => ellipse_object(&mut r),
            Row::EllipsePolygon | Row::PolygonFriction => polygon_object(&mut r),
        };
        let finger = match row {
            Row::LineEllipse => {
                let t = r.range(0.0, 2.0 * PI);
                json!({"type": "line", "normal": [t.cos(), t.sin()]})
            }
            _ => ellipse_finger(&mut r),
        };
        let edge = object["vertices"].as_array().map(|vs| r.int(0, vs.len() - 1));
        let s_ellipse = r.range(-PI, PI);
        let u0 = if row == Row::LineEllipse { r.range(-0.01, 0.01) } else { r.range(-PI, PI) };
        let mag = r.range(0.1, 0.5);
        let dev = r.range(-PI / 3.0, PI / 3.0);
        let duration = r.range(0.5, 1.0);
        let frac = r.range(0.1, 0.9);
        let s = match edge {
            Some(e) => {
                let shape = crate::scenario::parse_object_value(&Value::from(&json!({"object": object})))?;
                let (lo, hi) = crate::geometry::Curve::range(&shape.feature(e)?).unwrap_or((-1.0, 1.0));
                lo + (hi - lo) * frac
            }
            None => s_ellipse,
        };
        let mut sc = json!({
            "finger": finger, "object": object, "support_friction": row.support_friction(), "gravity": 9.81,
            "contact": {"u": u0, "s": s},
            "finger_motion": [{"duration": duration, "acceleration": [0.0, 0.0]}],
            "duration": duration,
        });
        if let Some(e) = edge {
            sc["contact"]["edge"] = json!(e);
        }
        let mut parsed = Scenario::from_value(&Value::from(&sc))?;
        // The paper protocol keeps pushes that stay on their edge; all
        // pushes run to T.
        parsed.stop_on = if all { Vec::new() } else { crate::scenario::LEGACY_STOP_ON.to_vec() };
        // Push along the finger's outward normal at the contact, turned by `dev`.
        let fl = crate::geometry::Curve::local(&parsed.finger, parsed.finger.param_from_u(u0));
        let n = crate::rotate(dev, fl.outward_normal()) * mag;
        sc["finger_motion"][0]["acceleration"] = json!([n.x, n.y]);
        parsed.finger_motion[0].acceleration = n;
        let times: Vec<f64> = if sensing.rate > 0.0 {
            (1..=(duration * sensing.rate).floor() as usize).map(|k| k as f64 / sensing.rate).collect()
        } else {
            vec![0.5 * duration, duration]
        };
        let tr = simulate_at(&parsed, &times);
        let Ok(tr) = tr else { continue };
        if tr.status != 0 || tr.u.len() != times.len() || times.len() < 2 {
            continue;
        }
        let pose = crate::locate::candidates::initial_pose(&parsed, edge.unwrap_or(0), s, u0)?;
        // The line finger's u is a length: a radian is 1 cm of fingertip.
        let scale = if row == Row::LineEllipse { 0.01 } else { 1.0 };
        let (noise, bias) = (scale * sensing.noise, scale * sensing.bias);
        let wrap = |u: f64| if row == Row::LineEllipse { u } else { crate::geometry::finger::wrap_angle(u) };
        // Drawn after the push: the pushes are the same at every noise level.
        let readings: Vec<serde_json::Value> = times
            .iter()
            .zip(&tr.u)
            .zip(&tr.feature)
            .map(|((&t, &u), &f)| {
                if f == crate::simulate::Feature::None {
                    return json!({"t": t, "u": null});
                }
                let e = if noise > 0.0 { noise * r.normal() } else { 0.0 };
                json!({"t": t, "u": wrap(u + bias + e)})
            })
            .collect();
        let count = |k: crate::simulate::EventKind| tr.events.iter().filter(|e| e.kind == k).count();
        let handover = Handover {
            corners: count(crate::simulate::EventKind::Vertex),
            breaks: count(crate::simulate::EventKind::ContactBreak),
            gap_readings: readings.iter().filter(|x| x["u"].is_null()).count(),
        };
        let mut problem = sc.clone();
        problem["contact"] = json!({"u": u0});
        problem["readings"] = serde_json::Value::Array(readings);
        if sensing.noisy() {
            problem["observer"] = json!({"noise": noise.hypot(bias), "pose_tolerance": NOISY_POSITION});
        }
        if all {
            if !problem["observer"].is_object() {
                problem["observer"] = json!({});
            }
            problem["observer"]["gap_force"] = json!(0.0);
        }
        return Ok((Generated { scenario: sc, problem, edge, s, pose, redraws, noise, bias }, handover));
    }
    Err(Error::Numerical(format!("test {index} of {}: no feasible push in 10000 draws", row.name())))
}

/// Runs test `index`: generate, locate (serially inside), judge.
pub fn run_test(row: Row, seed: u64, index: usize, sensing: Sensing) -> Result<Table3TestResult> {
    run_test_in(row, seed, index, sensing, Protocol::Paper)
}

/// [`run_test`] under `protocol`.
pub fn run_test_in(
    row: Row,
    seed: u64,
    index: usize,
    sensing: Sensing,
    protocol: Protocol,
) -> Result<Table3TestResult> {
    let (generated, handover) = generate_in(row, seed, index, sensing, protocol)?;
    let n = generated.problem["readings"].as_array().map_or(0, |a| a.len());
    if handover.gap_readings == n {
        // Every reading a gap: nothing to shoot at, not found.
        return Ok(Table3TestResult {
            index,
            verdict: Verdict::NotFound,
            error: f64::INFINITY,
            residual: f64::INFINITY,
            runner_up: f64::INFINITY,
            strict: false,
            ambiguous: false,
            explained: false,
            position_error: f64::INFINITY,
            angle_error: f64::INFINITY,
            candidates: 0,
            simulations: 0,
            rhs_evaluations: 0,
            handover,
            through: false,
            generated,
        });
    }
    let problem = Problem::from_value(&Value::from(&generated.problem))?;
    let mut out = locate_and_judge(index, generated, problem, sensing.noisy())?;
    out.handover = handover;
    Ok(out)
}

/// Locates test `index` from `problem` (serially inside) and judges the
/// answer against the truth in `generated`: by the noise-free criterion, or
/// with `noisy` by the sensor's (see the module documentation).
pub fn locate_and_judge(
    index: usize,
    generated: Generated,
    mut problem: Problem,
    noisy: bool,
) -> Result<Table3TestResult> {
    problem.options.parallel = false;
    let located = locate(&problem)?;
    let object = &problem.scenario.object;
    let best = located.candidates.first();
    let error = best.map_or(f64::INFINITY, |c| region_distance(object, c.pose, generated.pose));
    let runner_up = located.candidates.get(1).map_or(f64::INFINITY, |c| c.residual);
    let period = match object.shape {
        crate::geometry::ObjectShape::Ellipse { .. } => PI,
        crate::geometry::ObjectShape::Polygon(_) => 2.0 * PI,
    };
    let (position_error, angle_error) = best.map_or((f64::INFINITY, f64::INFINITY), |c| {
        let t = generated.pose;
        let d = (c.pose.theta - t.theta).rem_euclid(period);
        ((c.pose.x - t.x).hypot(c.pose.y - t.y), d.min(period - d))
    });
    let right_edge = best.is_some_and(|c| {
        generated.edge.is_none() || c.edge == generated.edge || c.symmetric_to.iter().any(|t| t.edge == generated.edge)
    });
    let right = if noisy {
        right_edge && position_error <= NOISY_POSITION && angle_error <= NOISY_ANGLE
    } else {
        error <= POSE_CRITERION
    };
    let strict = located.success && !located.ambiguous && right;
    let verdict = if noisy {
        // The best candidate judged alone (ambiguity reported by `strict`).
        match best {
            None => Verdict::NotFound,
            Some(_) if right => Verdict::Success,
            Some(_) => Verdict::Wrong,
        }
    } else if !located.success {
        Verdict::NotFound
    } else if located.ambiguous {
        Verdict::Ambiguous
    } else if !right {
        Verdict::Wrong
    } else {
        Verdict::Success
    };
    Ok(Table3TestResult {
        index,
        verdict,
        error,
        residual: best.map_or(f64::INFINITY, |c| c.residual),
        runner_up,
        strict,
        ambiguous: located.ambiguous,
        explained: located.success,
        position_error,
        angle_error,
        candidates: located.candidates.len(),
        simulations: located.stats.simulations,
        rhs_evaluations: located.stats.rhs_evaluations,
        handover: Handover::default(),
        through: located.stats.through,
        generated,
    })
}

/// Tests `start .. start + count` of `row`, in parallel when asked; the
/// results are in index order and do not depend on `parallel`.
pub fn run(
    row: Row,
    seed: u64,
    start: usize,
    count: usize,
    parallel: bool,
    sensing: Sensing,
) -> Vec<Result<Table3TestResult>> {
    run_in(row, seed, start, count, parallel, sensing, Protocol::Paper)
}

/// [`run`] under `protocol`.
pub fn run_in(
    row: Row,
    seed: u64,
    start: usize,
    count: usize,
    parallel: bool,
    sensing: Sensing,
    protocol: Protocol,
) -> Vec<Result<Table3TestResult>> {
    let idx: Vec<usize> = (start..start + count).collect();
    crate::locate::pmap(parallel, &idx, |&i| run_test_in(row, seed, i, sensing, protocol))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_tests_are_valid_deterministic_and_feasible() {
        for row in Row::ALL {
            for i in 0..3 {
                let g = generate(row, 11, i, Sensing::default()).unwrap();
                let h = generate(row, 11, i, Sensing::default()).unwrap();
                assert_eq!(g.problem, h.problem);
                // Noise changes the readings, not the push.
                let n = generate(row, 11, i, Sensing::noise(1e-3)).unwrap();
                assert_eq!(n.scenario, g.scenario);
                assert_ne!(n.problem["readings"], g.problem["readings"]);
                assert!(n.problem["observer"]["noise"].as_f64().is_some_and(|x| x > 0.0));
                let sc = Scenario::from_value(&Value::from(&g.scenario)).unwrap();
                let tr = crate::simulate::simulate(&sc).unwrap();
                assert_eq!(tr.status, 0, "{}: {}", row.name(), tr.message);
                Problem::from_value(&Value::from(&g.problem)).unwrap();
                if let Some(vs) = g.scenario["object"]["vertices"].as_array() {
                    assert!((3..=8).contains(&vs.len()));
                }
            }
        }
        assert_ne!(
            generate(Row::EllipseEllipse, 11, 0, Sensing::default()).unwrap().problem,
            generate(Row::EllipseEllipse, 12, 0, Sensing::default()).unwrap().problem
        );
        assert!(generate(Row::EllipseEllipse, 11, 0, Sensing::noise(-1.0))
            .unwrap_err()
            .to_string()
            .starts_with("noise:"));
    }

    #[test]
    fn a_dense_stream_reads_the_same_push_at_the_rate_with_noise_and_bias() {
        for row in [Row::EllipsePolygon, Row::LineEllipse] {
            let g = generate(row, 3, 1, Sensing::default()).unwrap();
            let exact = generate(row, 3, 1, Sensing { rate: 500.0, ..Sensing::default() }).unwrap();
            let biased = generate(row, 3, 1, Sensing { rate: 500.0, bias: 0.01, ..Sensing::default() }).unwrap();
            let noisy = generate(row, 3, 1, Sensing { rate: 500.0, noise: 0.01, bias: 0.01 }).unwrap();
            assert_eq!(g.scenario, exact.scenario);
            assert_eq!(g.scenario, noisy.scenario);
            let t_end = g.scenario["duration"].as_f64().unwrap();
            let rd = |x: &Generated| x.problem["readings"].as_array().unwrap().clone();
            let (e, b, n) = (rd(&exact), rd(&biased), rd(&noisy));
            assert_eq!(e.len(), (t_end * 500.0).floor() as usize);
            assert!((e[0]["t"].as_f64().unwrap() - 0.002).abs() < 1e-15);
            // The bias is exactly the bias (line finger: 1 cm per radian).
            let scale = if row == Row::LineEllipse { 0.01 } else { 1.0 };
            for (x, y) in e.iter().zip(&b) {
                let d = crate::geometry::finger::wrap_angle(y["u"].as_f64().unwrap() - x["u"].as_f64().unwrap());
                assert!((d - 0.01 * scale).abs() < 1e-12);
            }
            // The noise has the stated spread, and the observer is told the RMS error.
            let d: Vec<f64> = e
                .iter()
                .zip(&n)
                .map(|(x, y)| {
                    crate::geometry::finger::wrap_angle(y["u"].as_f64().unwrap() - x["u"].as_f64().unwrap())
                        - 0.01 * scale
                })
                .collect();
            let sd = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt();
            assert!((sd / (0.01 * scale) - 1.0).abs() < 0.15, "{sd}");
            let stated = noisy.problem["observer"]["noise"].as_f64().unwrap();
            assert!((stated - 0.01 * scale * 2f64.sqrt()).abs() < 1e-15);
            assert!(exact.problem.get("observer").is_none());
        }
        assert!(generate(Row::EllipseEllipse, 1, 0, Sensing { rate: -1.0, ..Sensing::default() })
            .unwrap_err()
            .to_string()
            .starts_with("rate:"));
    }

    #[test]
    fn the_noisy_verdict_asks_for_a_millimetre_and_a_degree() {
        let s = Sensing { noise: 0.5f64.to_radians(), rate: 1000.0, bias: 0.0 };
        for row in [Row::PolygonFriction, Row::LineEllipse] {
            for r in run(row, 9, 0, 3, true, s) {
                let r = r.unwrap();
                if r.verdict == Verdict::Success {
                    assert!(r.position_error <= NOISY_POSITION && r.angle_error <= NOISY_ANGLE);
                }
                // Strict success adds the noise-free demands.
                assert_eq!(r.strict, r.verdict == Verdict::Success && r.explained && !r.ambiguous);
                assert_ne!(r.verdict, Verdict::Ambiguous, "with noise, ambiguity is reported beside the verdict");
                assert!(r.position_error.is_finite() && r.angle_error >= 0.0);
            }
        }
    }

    #[test]
    fn all_pushes_keep_the_first_draw_and_read_gaps_as_null() {
        let (mut corners, mut gaps) = (0, 0);
        for row in [Row::EllipsePolygon, Row::PolygonFriction] {
            for i in 0..6 {
                let (g, h) = generate_in(row, 2, i, Sensing::default(), Protocol::AllPushes).unwrap();
                let (g2, h2) = generate_in(row, 2, i, Sensing::default(), Protocol::AllPushes).unwrap();
                assert_eq!((&g.problem, h), (&g2.problem, h2));
                // The first draw: the paper protocol's push when it kept it.
                let paper = generate(row, 2, i, Sensing::default()).unwrap();
                if paper.redraws == 0 {
                    assert_eq!(paper.scenario, g.scenario);
                }
                assert_eq!(g.redraws, 0);
                assert_eq!(g.problem["observer"]["gap_force"], json!(0.0));
                let rd = g.problem["readings"].as_array().unwrap();
                assert_eq!(rd.iter().filter(|x| x["u"].is_null()).count(), h.gap_readings);
                // The push as simulated to T: a null reading exactly where nothing touches.
                let sc = Scenario::from_value(&Value::from(&g.scenario)).unwrap();
                let times: Vec<f64> = rd.iter().map(|x| x["t"].as_f64().unwrap()).collect();
                let tr = simulate_at(&sc, &times).unwrap();
                assert_eq!(tr.status, 0);
                for (x, f) in rd.iter().zip(&tr.feature) {
                    assert_eq!(x["u"].is_null(), *f == crate::simulate::Feature::None);
                }
                let count = |k| tr.events.iter().filter(|e| e.kind == k).count();
                assert_eq!(h.corners, count(crate::simulate::EventKind::Vertex));
                corners += h.corners;
                gaps += h.gap_readings;
            }
        }
        assert!(corners > 0 && gaps > 0, "{corners} corners, {gaps} gaps");
        assert!(Protocol::from_key("some").unwrap_err().to_string().starts_with("protocol:"));
    }

    #[test]
    fn all_pushes_at_a_rate_are_located_and_parallel_equals_serial() {
        let s = Sensing { rate: 100.0, ..Sensing::default() };
        for row in [Row::EllipsePolygon, Row::EllipseEllipse] {
            let a = run_in(row, 4, 0, 4, true, s, Protocol::AllPushes);
            let b = run_in(row, 4, 0, 4, false, s, Protocol::AllPushes);
            for (x, y) in a.iter().zip(&b) {
                let (x, y) = (x.as_ref().unwrap(), y.as_ref().unwrap());
                assert_eq!((x.verdict, x.error.to_bits(), x.handover), (y.verdict, y.error.to_bits(), y.handover));
                assert_eq!(x.verdict, Verdict::Success, "{} test {}: {:?}", row.name(), x.index, x.handover);
            }
        }
    }

    #[test]
    fn a_few_tests_of_each_row_run_and_parallel_equals_serial() {
        for row in Row::ALL {
            let a = run(row, 5, 0, 3, true, Sensing::default());
            let b = run(row, 5, 0, 3, false, Sensing::default());
            for (x, y) in a.iter().zip(&b) {
                let (x, y) = (x.as_ref().unwrap(), y.as_ref().unwrap());
                assert_eq!(
                    (x.verdict, x.error.to_bits(), x.residual.to_bits()),
                    (y.verdict, y.error.to_bits(), y.residual.to_bits())
                );
            }
        }
    }
}
