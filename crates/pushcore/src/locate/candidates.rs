//! Candidates: the pose an initial contact implies, how far apart two poses
//! are as regions of the plane, and the grouping of roots into distinct
//! poses (duplicates merged, symmetric twins reported together) ranked by
//! how well they explain the readings.

use super::problem::Problem;
use super::shooting::Domain;
use crate::geometry::{Object, ObjectShape};
use crate::mechanics::idx::{THETA, X, Y};
use crate::mechanics::{initial_state, ContactStart};
use crate::scenario::Scenario;
use crate::{rotate, Result, Vec2};

/// A world pose of the object's centroid frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// The initial pose for the contact `(feature, s)` and the finger contact
/// `u0` (contract coordinates), with the finger at the world origin: the
/// tangency (6) and coincident contact points.
pub fn initial_pose(sc: &Scenario, feature: usize, s: f64, u0: f64) -> Result<Pose> {
    let y = initial_state(&sc.finger, &sc.object, &ContactStart::at_rest(feature, s, u0))?;
    Ok(Pose { x: y[X], y: y[Y], theta: y[THETA] })
}

/// The initial pose of the start `(feature, s)` of a problem: an edge
/// contact ([`initial_pose`]), or, for a line finger on a polygon
/// ([`Problem::corners`]), corner `feature` at orientation `s` or edge
/// `feature - n` flush, centred at `u0`.
pub fn pose_of(problem: &Problem, feature: usize, s: f64) -> Result<Pose> {
    let sc = &problem.scenario;
    let ObjectShape::Polygon(p) = &sc.object.shape else { return initial_pose(sc, feature, s, problem.u0()) };
    if !problem.corners {
        return initial_pose(sc, feature, s, problem.u0());
    }
    use crate::geometry::Curve;
    let n = p.vertices.len();
    let fl = sc.finger.local(sc.finger.param_from_u(problem.u0()));
    // The finger starts at the world origin: the contact point is fl.p.
    let (theta, body) = if feature < n {
        (s, p.vertices[feature])
    } else {
        let i = feature - n;
        let e = (p.vertices[(i + 1) % n] - p.vertices[i]).normalize();
        let theta = crate::geometry::finger::wrap_angle(crate::mechanics::contact::contact_orientation(fl.d1, e));
        (theta, (p.vertices[i] + p.vertices[(i + 1) % n]) * 0.5)
    };
    let pos = fl.p - rotate(theta, body);
    Ok(Pose { x: pos.x, y: pos.y, theta })
}

/// How far apart the regions the object occupies at poses `a` and `b` are
/// (m); zero exactly when they are the same region.
///
/// * Polygon: the largest distance between corresponding vertices, under the
///   best cyclic relabelling of the vertices (a rotation that maps the
///   polygon onto itself is a relabelling). It bounds the Hausdorff distance
///   between the two regions from above.
/// * Ellipse: the distance between the centres plus `|a - b| |sin(dtheta)|`,
///   the Hausdorff distance of a rotation about the centre at `dtheta = pi/2`
///   and to first order in `dtheta`; `s` and `s + pi` give the same region.
pub fn region_distance(object: &Object, a: Pose, b: Pose) -> f64 {
    let dc = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
    match &object.shape {
        ObjectShape::Ellipse { a: ea, b: eb } => dc + (ea - eb).abs() * (a.theta - b.theta).sin().abs(),
        ObjectShape::Polygon(p) => {
            let n = p.vertices.len();
            let wa: Vec<Vec2> = p.vertices.iter().map(|v| Vec2::new(a.x, a.y) + rotate(a.theta, *v)).collect();
            let wb: Vec<Vec2> = p.vertices.iter().map(|v| Vec2::new(b.x, b.y) + rotate(b.theta, *v)).collect();
            (0..n)
                .map(|k| (0..n).map(|i| (wa[i] - wb[(i + k) % n]).norm()).fold(0.0, f64::max))
                .fold(f64::INFINITY, f64::min)
        }
    }
}

/// Another initial contact giving the same occupied region as a candidate
/// (a symmetry of the object): the same pose, reported with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Twin {
    /// Polygon edge, `None` on an ellipse and for a corner start.
    pub edge: Option<usize>,
    /// The corner of a corner start (a line finger on a polygon).
    pub vertex: Option<usize>,
    /// A flush start on `edge` (a line finger on a polygon).
    pub flush: bool,
    pub s: f64,
    pub residual: f64,
    pub pose: Pose,
}

/// One initial pose consistent with (or closest to) the readings.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// Polygon edge, `None` on an ellipse and for a corner start.
    pub edge: Option<usize>,
    /// The corner of a corner start (a line finger on a polygon).
    pub vertex: Option<usize>,
    /// A flush start on `edge` (a line finger on a polygon).
    pub flush: bool,
    /// The initial object contact (contract coordinates); for a corner
    /// start the object's orientation (rad), 0 for a flush start.
    pub s: f64,
    /// Root mean square of the misfits (units of `u`).
    pub residual: f64,
    /// `u(t_k; s) - u_k` at each reading (wrapped for an angle).
    pub misfits: Vec<f64>,
    pub pose: Pose,
    /// `residual <= accept`: the pose explains the readings.
    pub consistent: bool,
    /// The same region of the plane from other contacts (object symmetries).
    pub symmetric_to: Vec<Twin>,
}

/// A feasible initial contact with its misfits at every reading.
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    pub feature: usize,
    pub s: f64,
    pub misfits: Vec<f64>,
}

impl Found {
    pub fn residual(&self) -> f64 {
        rms(&self.misfits)
    }
}

pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Tolerance in `s` under which two roots on one feature are the same root:
/// `pose_tolerance` in metres on an edge, over the largest semi-axis on an
/// ellipse.
pub fn same_root_tolerance(problem: &Problem) -> f64 {
    let tol = problem.options.pose_tolerance;
    match problem.scenario.object.shape {
        ObjectShape::Polygon(_) => tol,
        ObjectShape::Ellipse { a, b } => tol / a.max(b),
    }
}

/// A root of `u(t_k; s0) = u_k` at a target reading: the feature, the
/// contact `s0` on it and the misfit left there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    pub feature: usize,
    pub s: f64,
    pub misfit: f64,
}

/// Removes repeated roots (same feature, `s` within [`same_root_tolerance`]),
/// keeping the first of each (the input order is the guesses', so the result
/// does not depend on how the work was scheduled).
pub fn dedupe(problem: &Problem, roots: Vec<Root>) -> Vec<Root> {
    let tol = same_root_tolerance(problem);
    let mut out: Vec<Root> = Vec::new();
    for r in roots {
        let dom = Domain::of(problem, r.feature);
        if let Some(k) = out.iter().position(|q| q.feature == r.feature && dom.diff(q.s, r.s).abs() <= tol) {
            // Keep the better-converged of the two.
            if r.misfit.abs() < out[k].misfit.abs() {
                out[k] = r;
            }
        } else {
            out.push(r);
        }
    }
    out
}

/// The 99.9% point of chi-square with one degree of freedom.
pub const CHI2_1_999: f64 = 10.828;

/// Groups the feasible contacts into poses (same region within
/// `pose_tolerance`), best residual first; ties broken by edge, then `s`.
/// Returns the candidates and whether two or more different poses explain
/// the readings (an ambiguity).
pub fn assemble(problem: &Problem, mut found: Vec<Found>) -> (Vec<Candidate>, bool) {
    let accept = problem.options.accept(problem.readings.len());
    let sc = &problem.scenario;
    found.sort_by(|a, b| {
        a.residual().total_cmp(&b.residual()).then(a.feature.cmp(&b.feature)).then(a.s.total_cmp(&b.s))
    });
    let nf = sc.object.n_features();
    let edge_of = |f: usize| match sc.object.shape {
        ObjectShape::Polygon(_) if problem.corners => (f >= nf).then(|| f - nf),
        ObjectShape::Polygon(_) => Some(f),
        ObjectShape::Ellipse { .. } => None,
    };
    let vertex_of = |f: usize| (problem.corners && f < nf).then_some(f);
    let flush_of = |f: usize| problem.corners && f >= nf;
    let same_s = same_root_tolerance(problem);
    let mut out: Vec<Candidate> = Vec::new();
    for f in found {
        let Ok(pose) = pose_of(problem, f.feature, f.s) else { continue };
        let residual = f.residual();
        let group =
            out.iter().position(|c| region_distance(&sc.object, c.pose, pose) <= problem.options.pose_tolerance);
        match group {
            Some(k) => {
                let c = &mut out[k];
                let dom = Domain::of(problem, f.feature);
                let key = (edge_of(f.feature), vertex_of(f.feature));
                let dup =
                    |e: Option<usize>, v: Option<usize>, s: f64| (e, v) == key && dom.diff(s, f.s).abs() <= same_s;
                if dup(c.edge, c.vertex, c.s) || c.symmetric_to.iter().any(|t| dup(t.edge, t.vertex, t.s)) {
                    continue;
                }
                c.symmetric_to.push(Twin {
                    edge: edge_of(f.feature),
                    vertex: vertex_of(f.feature),
                    flush: flush_of(f.feature),
                    s: f.s,
                    residual,
                    pose,
                });
            }
            None => out.push(Candidate {
                edge: edge_of(f.feature),
                vertex: vertex_of(f.feature),
                flush: flush_of(f.feature),
                s: f.s,
                residual,
                misfits: f.misfits,
                pose,
                consistent: residual <= accept,
                symmetric_to: Vec::new(),
            }),
        }
    }
    // With stated noise `sigma`, a consistent different pose makes the answer
    // ambiguous only if the readings cannot tell it from the best one: its
    // sum of squared misfits exceeds the best's by less than the 99.9% point
    // of sigma^2 chi^2 with one degree of freedom (the likelihood-ratio
    // test; with two readings nearly the consistency bound itself, with a
    // dense stream far finer).
    let ambiguous = ambiguity(problem, &out);
    (out, ambiguous)
}

/// Whether two or more different poses among `candidates` (ranked) explain
/// the readings: the rule of [`assemble`].
pub fn ambiguity(problem: &Problem, out: &[Candidate]) -> bool {
    let sigma = problem.options.noise;
    let k = problem.readings.len() as f64;
    match out.iter().position(|c| c.consistent) {
        Some(i0) if sigma > 0.0 => {
            let r0 = out[i0].residual;
            out[i0 + 1..]
                .iter()
                .any(|c| c.consistent && k * (c.residual.powi(2) - r0.powi(2)) <= CHI2_1_999 * sigma * sigma)
        }
        _ => out.iter().filter(|c| c.consistent).count() >= 2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn region_distance_sees_symmetries_and_only_them() {
        let sq = Object::polygon(
            &[Vec2::new(0.0, 0.0), Vec2::new(0.02, 0.0), Vec2::new(0.02, 0.02), Vec2::new(0.0, 0.02)],
            1.0,
        )
        .unwrap();
        let a = Pose { x: 0.01, y: -0.02, theta: 0.3 };
        for k in 0..4 {
            let b = Pose { theta: a.theta + k as f64 * std::f64::consts::FRAC_PI_2, ..a };
            assert!(region_distance(&sq, a, b) < 1e-15);
        }
        let c = Pose { theta: a.theta + 0.01, ..a };
        // A small turn moves the corners by about 0.01 * 0.01414 m.
        assert!((region_distance(&sq, a, c) - 0.01 * 0.02f64.hypot(0.02) / 2.0).abs() < 1e-6);
        let el = Object::ellipse(0.03, 0.015, 1.0).unwrap();
        let d = Pose { theta: a.theta + std::f64::consts::PI, ..a };
        assert!(region_distance(&el, a, d) < 1e-15);
        let e = Pose { theta: a.theta + std::f64::consts::FRAC_PI_2, ..a };
        assert!((region_distance(&el, a, e) - 0.015).abs() < 1e-15);
        let f = Pose { x: a.x + 1e-4, ..a };
        assert!((region_distance(&el, a, f) - 1e-4).abs() < 1e-15);
        let tri = Object::polygon(&[Vec2::new(0.0, 0.0), Vec2::new(0.03, 0.0), Vec2::new(0.0, 0.02)], 1.0).unwrap();
        let g = Pose { theta: a.theta + 2.0 * std::f64::consts::PI / 3.0, ..a };
        assert!(region_distance(&tri, a, g) > 5e-3);
    }
}
