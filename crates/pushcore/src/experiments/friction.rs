//! The friction study's pushes: the Table 3 protocol ([`super::table3`])
//! with the fingertip sensor's disk and contact friction, for readings
//! that a sensor model takes from outside (the Python `ps.sense`).
//!
//! A test, from the seed, the row and its index ([`StreamRng::stream`]):
//! the object as in Table 3 (an ellipse or a convex polygon), support
//! friction 0.3 (the paper's "under friction" row: a push's force of a few
//! tenths of a newton, what the sensor reads to half a degree; on a
//! frictionless plane it is the object's inertia only, a few centinewtons,
//! near the sensor's threshold), the finger a disk of [`FINGER_RADIUS`]
//! (the sensor's 3 cm disk), contact friction `mu_c`, the true contact a
//! uniform edge and `s0` in the middle 80% of it (polygon) or
//! `s0 ~ U[-pi, pi)` (ellipse), `u0 ~ U[-pi, pi)`, a constant finger
//! acceleration from rest of `U[0.1, 0.5]` m/s^2 within 60 degrees of the
//! finger's outward normal at the contact, for `T ~ U[0.5, 1]` s. The
//! draws are the same at every `mu_c`; a push that breaks contact, reaches
//! a vertex or touches a second feature before `T` (at that `mu_c`) is
//! redrawn. [`run_test`] then locates from the given readings and judges by
//! Table 3's sensor criterion (the right edge, the centroid within 1 mm and
//! the orientation within 1 degree).

use super::rng::StreamRng;
use super::table3::{self, Generated, Table3TestResult, NOISY_POSITION};
use crate::geometry::Finger;
use crate::input::{Node, Value};
use crate::locate::Problem;
use crate::observe::measurement::OutputMap;
use crate::observe::problem::{NOISE_TRACK_FACTOR, PAPER_DUTY, TRACK_TOL};
use crate::observe::tables::{observe_and_judge, push as table_push, GhoTestResult, TableConfig};
use crate::observe::ObserverModel;
use crate::readings::{Measurement, Readings};
use crate::scenario::Scenario;
use crate::simulate::simulate_at;
use crate::{Error, Result};
use serde_json::json;
use std::f64::consts::PI;

/// The disk finger's radius (m): the sensor model's 3 cm disk.
pub const FINGER_RADIUS: f64 = 0.015;
/// The support friction of every row.
pub const SUPPORT_FRICTION: f64 = 0.3;

/// A row of the study's locate protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Row {
    /// Disk finger, ellipse object, support friction 0.3.
    DiskEllipse,
    /// Disk finger, convex polygon, support friction 0.3.
    DiskPolygon,
}

impl Row {
    pub const ALL: [Row; 2] = [Row::DiskEllipse, Row::DiskPolygon];

    pub fn key(self) -> &'static str {
        match self {
            Row::DiskEllipse => "disk-ellipse",
            Row::DiskPolygon => "disk-polygon",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Row::DiskEllipse => "disk finger, ellipse object, support friction 0.3",
            Row::DiskPolygon => "disk finger, polygon object, support friction 0.3",
        }
    }

    pub fn from_key(k: &str) -> Result<Row> {
        Row::ALL
            .into_iter()
            .find(|r| r.key() == k)
            .ok_or_else(|| Error::invalid("row", format!("must be one of disk-ellipse, disk-polygon; got {k:?}")))
    }

    pub fn support_friction(self) -> f64 {
        SUPPORT_FRICTION
    }

    fn id(self) -> u64 {
        match self {
            Row::DiskEllipse => 101,
            Row::DiskPolygon => 102,
        }
    }
}

fn check(mu_c: f64, rate: f64) -> Result<()> {
    if !(mu_c >= 0.0 && mu_c.is_finite()) {
        return Err(Error::invalid("mu_c", format!("must be a finite non-negative number, got {mu_c}")));
    }
    if !(rate > 0.0 && rate <= 1e5) {
        return Err(Error::invalid("rate", format!("must be a rate in (0, 1e5] Hz, got {rate}")));
    }
    Ok(())
}

/// Generates test `index` of `row` at contact friction `mu_c`: the true
/// scenario (sampled at `rate` Hz, what a sensor reads) and the locate
/// problem without its readings (`observer.pose_tolerance` 1 mm, the
/// sensor criterion's).
pub fn generate(row: Row, seed: u64, index: usize, mu_c: f64, rate: f64) -> Result<Generated> {
    check(mu_c, rate)?;
    let mut r = StreamRng::stream(seed, row.id(), index as u64);
    for redraws in 0..10_000 {
        let object = match row {
            Row::DiskEllipse => table3::ellipse_object(&mut r),
            Row::DiskPolygon => table3::polygon_object(&mut r),
        };
        let edge = object["vertices"].as_array().map(|vs| r.int(0, vs.len() - 1));
        let s_ellipse = r.range(-PI, PI);
        let u0 = r.range(-PI, PI);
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
        // Along the finger's outward normal at the contact, turned by `dev`.
        let a = u0 + dev;
        let mut sc = json!({
            "finger": {"type": "disk", "radius": FINGER_RADIUS}, "object": object,
            "support_friction": row.support_friction(), "contact_friction": mu_c, "gravity": 9.81,
            "contact": {"u": u0, "s": s},
            "finger_motion": [{"duration": duration, "acceleration": [mag * a.cos(), mag * a.sin()]}],
            "duration": duration, "sample_rate": rate,
            // The Table 3 pushes end where they always did (the protocol's definition).
            "stop_on": crate::scenario::LEGACY_STOP_ON.iter().map(|k| k.as_str()).collect::<Vec<_>>(),
        });
        if let Some(e) = edge {
            sc["contact"]["edge"] = json!(e);
        }
        let parsed = Scenario::from_value(&Value::from(&sc))?;
        let times: Vec<f64> = (1..=(duration * rate).floor() as usize).map(|k| k as f64 / rate).collect();
        let Ok(tr) = simulate_at(&parsed, &times) else { continue };
        if tr.status != 0 || tr.u.len() != times.len() || times.len() < 2 {
            continue;
        }
        let pose = crate::locate::candidates::initial_pose(&parsed, edge.unwrap_or(0), s, u0)?;
        let mut problem = sc.clone();
        problem["contact"] = json!({"u": u0});
        if let Some(m) = problem.as_object_mut() {
            m.remove("sample_rate");
        }
        problem["observer"] = json!({"pose_tolerance": NOISY_POSITION});
        return Ok(Generated { scenario: sc, problem, edge, s, pose, redraws, noise: 0.0, bias: 0.0 });
    }
    Err(Error::Numerical(format!("test {index} of {}: no feasible push in 10000 draws", row.name())))
}

/// Test `index` of `row` at `mu_c`: locates from `readings` (a readings
/// tree: a sensor's stream, with its stated noise and measurement) and,
/// when given, `measurement` as `observer.measurement`; judged by the
/// sensor criterion.
pub fn run_test(
    row: Row,
    seed: u64,
    index: usize,
    mu_c: f64,
    rate: f64,
    readings: &Value,
    measurement: Option<&str>,
) -> Result<Table3TestResult> {
    let mut g = generate(row, seed, index, mu_c, rate)?;
    if let Some(m) = measurement {
        g.problem["observer"]["measurement"] = json!(m);
    }
    let Value::Map(mut tree) = Value::from(&g.problem) else {
        return Err(Error::invalid("problem", "must be a mapping"));
    };
    tree.insert("readings".to_string(), readings.clone());
    let problem = Problem::from_value(&Value::Map(tree))?;
    g.noise = problem.options.noise;
    table3::locate_and_judge(index, g, problem, true)
}

/// A row of the study's GHO protocol (Table 1's known edge): the finger's
/// acceleration `a_F` along its velocity; the rolling model (43) when
/// `mu_c > 0`, the frictionless one (32) at `mu_c = 0` (nothing rolls).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GhoRow {
    /// `a_F` (m/s^2): Table 1's 0 and 2.5 cm/s^2.
    pub a_f: f64,
}

impl GhoRow {
    pub const ALL: [GhoRow; 2] = [GhoRow { a_f: 0.0 }, GhoRow { a_f: 0.025 }];

    pub fn key(self) -> &'static str {
        if self.a_f == 0.0 {
            "a_F-0"
        } else {
            "a_F-2.5"
        }
    }

    pub fn from_key(k: &str) -> Result<GhoRow> {
        GhoRow::ALL
            .into_iter()
            .find(|r| r.key() == k)
            .ok_or_else(|| Error::invalid("row", format!("must be one of a_F-0, a_F-2.5; got {k:?}")))
    }

    /// The Table 1 configuration at `mu_c`: the GHO settings of the noise
    /// study (gain [`GHO_ZETA`], the paper's duty cycle, a bank of
    /// [`GHO_RESTARTS`]), readings at `rate`.
    pub fn config(self, mu_c: f64, rate: f64) -> TableConfig {
        TableConfig {
            model: if mu_c > 0.0 { ObserverModel::Rolling } else { ObserverModel::Frictionless },
            a_f: self.a_f,
            unknown_edge: false,
            zeta: GHO_ZETA,
            duty: Some(PAPER_DUTY),
            guard: true,
            restarts: Some(GHO_RESTARTS),
            rate,
            // Marks the readings as a sensor's (the pose criterion).
            noise: 0.0,
            bias: 0.0,
            radii: None,
            all_pushes: false,
        }
    }
}

/// The GHO's gain on the sensor's stream (the noise study's at 0.5 degree).
pub const GHO_ZETA: f64 = 3.0;
/// Observers on the known edge (the noise study's).
pub const GHO_RESTARTS: usize = 4;
/// Redraws allowed for a push that rolls throughout.
const GHO_MAX_REDRAWS: usize = 2000;

/// Test `index` of GHO row `row` at `mu_c`: the push (Table 1's, with the
/// contact friction `mu_c`; a push that slides is redrawn), as a scenario
/// tree sampled at `rate`, and its redraws.
pub fn gho_push(row: GhoRow, seed: u64, index: usize, mu_c: f64, rate: f64) -> Result<(serde_json::Value, usize)> {
    check(mu_c, rate)?;
    let cfg = row.config(mu_c, rate);
    let (d, _, redraws) = table_push(&cfg, gho_seed(row, seed, index), Some(mu_c), GHO_MAX_REDRAWS)?;
    Ok((scenario_tree(&d.sc)?, redraws))
}

fn gho_seed(row: GhoRow, seed: u64, index: usize) -> u64 {
    (seed.wrapping_mul(1_000_003) ^ ((row.a_f * 1e3).round() as u64).wrapping_mul(0x9E37_79B9))
        .wrapping_add(index as u64)
}

/// The GHO test `index` of `row` at `mu_c`: observed from `readings` (a
/// sensor's stream) with its measurement, or `measurement` when given, on
/// the known edge; judged by the pose criterion (`s` within 1 mm, `u`
/// within 1 degree, held for 0.2 s within 2 s).
pub fn run_gho_test(
    row: GhoRow,
    seed: u64,
    index: usize,
    mu_c: f64,
    rate: f64,
    readings: &Value,
    measurement: Option<&str>,
) -> Result<GhoTestResult> {
    check(mu_c, rate)?;
    let cfg = row.config(mu_c, rate);
    let seed = gho_seed(row, seed, index);
    let (d, _, redraws) = table_push(&cfg, seed, Some(mu_c), GHO_MAX_REDRAWS)?;
    let holder = Value::Map([("readings".to_string(), readings.clone())].into_iter().collect());
    let r = Readings::parse(&Node::document(&holder, "problem"), 2)?;
    let m = match measurement {
        None => r.measurement(),
        Some(name) => {
            let v = Value::Str(name.to_string());
            Measurement::from_node(&Node::at(&v, "observer.measurement"))?
        }
    };
    // The truth at the kept readings' times (the push may end before them).
    let tr = simulate_at(&d.sc, r.t())?;
    let n = tr.t.len();
    if n < 2 {
        return Err(Error::invalid("readings", "fewer than two readings fall within the push"));
    }
    let readings = Readings::new(r.t()[..n].to_vec(), r.u()[..n].to_vec(), 2)?;
    let noise = r.noise().unwrap_or(0.0);
    let track_tol = TRACK_TOL.max(NOISE_TRACK_FACTOR * noise);
    let output = OutputMap { measurement: m, contact_friction: mu_c };
    observe_and_judge(&cfg, seed, &d, &tr, redraws, readings, track_tol, true, output)
}

/// The drawn push as the scenario tree the parser reads (the same object,
/// contact, state and motion).
fn scenario_tree(sc: &Scenario) -> Result<serde_json::Value> {
    let crate::geometry::ObjectShape::Polygon(p) = &sc.object.shape else {
        return Err(Error::Numerical("the Table 1 protocol draws polygons".into()));
    };
    let Finger::Disk { radius } = sc.finger else {
        return Err(Error::Numerical("the Table 1 protocol's finger is a disk".into()));
    };
    let vertices: Vec<[f64; 2]> = p.vertices.iter().map(|v| [v.x + p.centroid.x, v.y + p.centroid.y]).collect();
    let (omega, v_t) = sc.object_velocity.unwrap_or((0.0, 0.0));
    let motion: Vec<serde_json::Value> = sc
        .finger_motion
        .iter()
        .map(|m| json!({"duration": m.duration, "acceleration": [m.acceleration.x, m.acceleration.y]}))
        .collect();
    Ok(json!({
        "finger": {"type": "disk", "radius": radius},
        "object": {"type": "polygon", "mass": sc.object.mass.mass, "vertices": vertices},
        "support_friction": sc.support_friction, "contact_friction": sc.contact_friction, "gravity": sc.gravity,
        "contact": {"edge": sc.contact.edge, "s": sc.contact.s, "u": sc.contact.u},
        "object_velocity": {"omega": omega, "v_t": v_t},
        "finger_velocity": [sc.finger_velocity.x, sc.finger_velocity.y],
        "finger_motion": motion,
        "duration": sc.duration, "sample_rate": sc.sample_rate,
        "stop_on": sc.stop_on.iter().map(|k| k.as_str()).collect::<Vec<_>>(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushes_are_feasible_deterministic_and_the_same_draws_at_every_friction() {
        for row in Row::ALL {
            let a = generate(row, 7, 1, 0.213, 500.0).unwrap();
            let b = generate(row, 7, 1, 0.213, 500.0).unwrap();
            assert_eq!(a.scenario, b.scenario);
            assert_eq!(a.scenario["contact_friction"], json!(0.213));
            assert!(a.problem.get("readings").is_none() && a.problem["contact"].get("s").is_none());
            let z = generate(row, 7, 1, 0.0, 500.0).unwrap();
            if a.redraws == 0 && z.redraws == 0 {
                assert_eq!(a.scenario["object"], z.scenario["object"]);
            }
        }
        assert!(generate(Row::DiskEllipse, 1, 0, -1.0, 500.0).unwrap_err().to_string().starts_with("mu_c:"));
        assert!(generate(Row::DiskEllipse, 1, 0, 0.1, 0.0).unwrap_err().to_string().starts_with("rate:"));
        assert!(Row::from_key("x").unwrap_err().to_string().starts_with("row:"));
    }

    #[test]
    fn exact_force_directions_locate_the_push() {
        let (row, mu_c, rate) = (Row::DiskPolygon, 0.213, 200.0);
        let g = generate(row, 3, 0, mu_c, rate).unwrap();
        let sc = Scenario::from_value(&Value::from(&g.scenario)).unwrap();
        let times: Vec<f64> = (1..=(sc.duration * rate).floor() as usize).map(|k| k as f64 / rate).collect();
        let tr = simulate_at(&sc, &times).unwrap();
        let m = crate::readings::Measurement::ForceDirection;
        let u: Vec<f64> = (0..tr.u.len())
            .map(|k| m.predict(&sc.finger, tr.u[k], tr.normal_force[k], tr.tangential_force[k]))
            .collect();
        let readings = Value::from(&json!({"t": times, "u": u, "noise": 1e-4, "measurement": "force_direction"}));
        let r = run_test(row, 3, 0, mu_c, rate, &readings, None).unwrap();
        assert_eq!(r.verdict, table3::Verdict::Success, "{:?}", r.position_error);
    }

    /// The GHO push as a tree is the drawn push (the same trajectory), and
    /// exact readings of it, the contact (a three-bridge sensor's) or the
    /// force's direction read as such, are judged a success.
    #[test]
    fn gho_pushes_round_trip_and_exact_readings_succeed() {
        let (mu_c, rate) = (0.213, 200.0);
        for row in GhoRow::ALL {
            let (tree, _) = gho_push(row, 5, 0, mu_c, rate).unwrap();
            let sc = Scenario::from_value(&Value::from(&tree)).unwrap();
            let cfg = row.config(mu_c, rate);
            let (d, tr0, redraws) = table_push(&cfg, gho_seed(row, 5, 0), Some(mu_c), GHO_MAX_REDRAWS).unwrap();
            let tr = simulate_at(&sc, &sc.sample_times()).unwrap();
            assert_eq!((tr.u.len(), d.sc.contact_friction), (tr0.u.len(), mu_c));
            assert!(tr.u.iter().zip(&tr0.u).all(|(a, b)| (a - b).abs() < 1e-12));
            let m = Measurement::ForceDirection;
            let y: Vec<f64> = (0..tr.len())
                .map(|k| m.predict(&sc.finger, tr.u[k], tr.normal_force[k], tr.tangential_force[k]))
                .collect();
            let contact = Value::from(&json!({"t": tr.t, "u": tr.u, "noise": 1e-4}));
            let r = run_gho_test(row, 5, 0, mu_c, rate, &contact, None).unwrap();
            assert_eq!(r.outcome.as_str(), "success", "{row:?} contact: {r:?}");
            let fd = Value::from(&json!({"t": tr.t, "u": y, "noise": 1e-4, "measurement": "force_direction"}));
            // Read as the force direction the test runs (whether the weakly
            // observable contact is found is the study's to measure).
            let r = run_gho_test(row, 5, 0, mu_c, rate, &fd, None).unwrap();
            assert_eq!((r.edge, r.redraws, r.chosen_edge), (d.sc.contact.edge, redraws, None));
        }
        assert!(GhoRow::from_key("x").unwrap_err().to_string().starts_with("row:"));
        let bad = Value::from(&json!({"t": [0.0, 0.1], "u": [1.0, 1.0]}));
        let e = run_gho_test(GhoRow::ALL[0], 5, 0, 0.2, rate, &bad, Some("angle")).unwrap_err();
        assert!(e.to_string().starts_with("observer.measurement:"), "{e}");
    }
}
