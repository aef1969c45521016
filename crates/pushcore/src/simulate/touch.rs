//! Touches between the finger and the polygon found with parry2d-f64's
//! queries (the finger frame: the finger's centre at the origin).
//!
//! The polygon is taken as its outline, a compound of segments, so convex
//! and non-convex objects go through the same queries. A disk finger is
//! parry's `Ball`; an ellipse finger is `FingerEllipse`, a custom
//! `SupportMap`. Which part of the outline is nearest (a corner or an
//! edge's interior) comes from parry's point projection with location on
//! each `Segment`: for an ellipse in its normalised frame, where it is the
//! unit disk, so that the gap vanishes exactly at touching. The event
//! functions built on these gaps then refine the instant. A line finger's
//! gaps stay the corners' heights over the line (closed form).

use super::*;
use parry2d_f64::math::{Isometry, Point as PPoint, Vector as PVector};
use parry2d_f64::query::details::contact_support_map_support_map;
use parry2d_f64::query::PointQueryWithLocation;
use parry2d_f64::shape::{Ball, Segment, SegmentPointLocation, SupportMap};

/// An ellipse finger `R(angle) (a cos t, b sin t)` as a parry support map.
#[derive(Clone, Copy, Debug)]
pub(super) struct FingerEllipse {
    pub(super) a: f64,
    pub(super) b: f64,
    pub(super) angle: f64,
}

impl SupportMap for FingerEllipse {
    /// The boundary point farthest along `dir`: in the ellipse's own frame
    /// `(a^2 d_x, b^2 d_y) / sqrt(a^2 d_x^2 + b^2 d_y^2)`.
    fn local_support_point(&self, dir: &PVector<f64>) -> PPoint<f64> {
        let d = rotate(-self.angle, *dir);
        let w = Vec2::new(self.a * self.a * d.x, self.b * self.b * d.y);
        let h = (w.x * d.x + w.y * d.y).sqrt();
        let p = if h > 0.0 { w / h } else { Vec2::new(self.a, 0.0) };
        PPoint::from(rotate(self.angle, p))
    }
}

/// What part of a segment is nearest the finger.
fn part(loc: SegmentPointLocation, j: usize, n: usize) -> Touch {
    match loc {
        SegmentPointLocation::OnVertex(0) => Touch::Vertex(j),
        SegmentPointLocation::OnVertex(_) => Touch::Vertex((j + 1) % n),
        SegmentPointLocation::OnEdge(_) => Touch::Edge(j),
    }
}

/// The segment `p q` (finger frame) against a disk or ellipse finger in
/// its normalised frame (the unit disk): the gap (zero at touching) and
/// where on the segment the nearest point lies (parry's projection of the
/// disk's centre).
fn unit_touch(finger: &Finger, p: Vec2, q: Vec2) -> (f64, SegmentPointLocation) {
    let seg = Segment::new(PPoint::from(finger.to_unit(p)), PPoint::from(finger.to_unit(q)));
    let (proj, loc) = seg.project_local_point_and_get_location(&PPoint::origin(), true);
    (proj.point.coords.norm() - 1.0, loc)
}

/// The clearance of the segment `p q` (finger frame) from a disk finger
/// (metres: parry's projection less the radius) or an ellipse finger (its
/// normalised frame).
fn segment_clearance(finger: &Finger, p: Vec2, q: Vec2) -> f64 {
    match *finger {
        Finger::Disk { radius } => {
            let seg = Segment::new(PPoint::from(p), PPoint::from(q));
            let (proj, _) = seg.project_local_point_and_get_location(&PPoint::origin(), true);
            proj.point.coords.norm() - radius
        }
        Finger::Ellipse { .. } => unit_touch(finger, p, q).0,
        Finger::Line { .. } => f64::INFINITY,
    }
}

/// Whether the segment `p q` (finger frame) overlaps or touches a disk or
/// ellipse finger: parry's contact query between the finger's support map
/// and the segment (GJK, EPA when they overlap), with no prediction margin.
pub(super) fn segment_overlaps(finger: &Finger, p: Vec2, q: Vec2) -> bool {
    let seg = Segment::new(PPoint::from(p), PPoint::from(q));
    let id = Isometry::identity();
    let c = match *finger {
        Finger::Disk { radius } => contact_support_map_support_map(&id, &Ball::new(radius), &seg, 0.0),
        Finger::Ellipse { a, b, angle } => {
            contact_support_map_support_map(&id, &FingerEllipse { a, b, angle }, &seg, 0.0)
        }
        Finger::Line { .. } => None,
    };
    c.is_some_and(|c| c.dist <= 0.0)
}

impl Setup<'_> {
    /// Edge `j` in the finger frame (the finger at `pf`).
    fn edge_in_finger(&self, y: &[f64; NSTATE], pf: Vec2, j: usize) -> (Vec2, Vec2) {
        let pos = Vec2::new(y[X], y[Y]) - pf;
        (pos + self.vertex_world(y, j), pos + self.vertex_world(y, j + 1))
    }

    /// The smallest clearance of the `edges` from a disk or ellipse finger
    /// and the edge attaining it (none if `edges` is empty).
    pub(super) fn edges_clearance(&self, y: &[f64; NSTATE], pf: Vec2, edges: &[usize]) -> Option<(f64, usize)> {
        let mut best: Option<(f64, usize)> = None;
        for &j in edges {
            let (p, q) = self.edge_in_finger(y, pf, j);
            let c = segment_clearance(&self.sc.finger, p, q);
            if best.is_none_or(|(b, _)| c < b) {
                best = Some((c, j));
            }
        }
        best
    }

    /// The first of the `edges` that overlaps or touches a disk or ellipse
    /// finger (parry's contact query).
    pub(super) fn overlapping_edge(&self, y: &[f64; NSTATE], pf: Vec2, edges: &[usize]) -> Option<usize> {
        edges.iter().copied().find(|&j| {
            let (p, q) = self.edge_in_finger(y, pf, j);
            segment_overlaps(&self.sc.finger, p, q)
        })
    }

    /// The whole outline against a disk or ellipse finger: the smallest
    /// normalised gap and the part of the outline attaining it.
    pub(super) fn outline_touch(&self, y: &[f64; NSTATE], pf: Vec2) -> (f64, Touch) {
        let n = self.geo.vertices.len();
        let mut best = (f64::INFINITY, Touch::Vertex(0));
        for j in 0..n {
            let (p, q) = self.edge_in_finger(y, pf, j);
            let (c, loc) = unit_touch(&self.sc.finger, p, q);
            if c < best.0 {
                best = (c, part(loc, j, n));
            }
        }
        best
    }

    /// What of edge `j` (from a clearance test) touches a disk or ellipse
    /// finger: its interior, or one of its ends (a corner).
    pub(super) fn segment_touch(&self, y: &[f64; NSTATE], pf: Vec2, j: usize) -> Feature {
        let (p, q) = self.edge_in_finger(y, pf, j);
        match part(unit_touch(&self.sc.finger, p, q).1, j, self.geo.vertices.len()) {
            Touch::Vertex(k) => Feature::Vertex(k),
            Touch::Edge(i) => Feature::Edge(i),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d_f64::query::details::distance_support_map_support_map;

    /// A small deterministic generator (no dependency for a test).
    fn lcg(state: &mut u64) -> f64 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn ellipse_support_point_maximises_the_dot_product() {
        let e = FingerEllipse { a: 0.03, b: 0.012, angle: 0.4 };
        for i in 0..64 {
            let d = rotate(i as f64 * 0.1, Vec2::new(1.0, 0.0));
            let s = e.local_support_point(&d).coords;
            // Brute force over the boundary: no point lies farther along d.
            let far = (0..20000)
                .map(|k| {
                    let t = k as f64 * std::f64::consts::TAU / 20000.0;
                    rotate(e.angle, Vec2::new(e.a * t.cos(), e.b * t.sin())).dot(&d)
                })
                .fold(f64::NEG_INFINITY, f64::max);
            // No sample lies farther; the sampling's own shortfall is at
            // most a (2 pi / 20000)^2 / 2 ~ 1.5e-9 m.
            assert!(s.dot(&d) >= far - 1e-15 && s.dot(&d) - far < 3e-9, "direction {i}");
            // And it lies on the ellipse.
            let l = rotate(-e.angle, s);
            assert!(((l.x / e.a).powi(2) + (l.y / e.b).powi(2) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn overlap_agrees_with_the_normalised_clearance() {
        // parry's GJK/EPA on the support maps against the closed-form sign
        // of the normalised clearance, away from tangency (|gap| > 1e-6).
        let fingers = [Finger::Disk { radius: 0.02 }, Finger::Ellipse { a: 0.03, b: 0.012, angle: 0.4 }];
        let mut st = 7u64;
        let mut both = [0usize; 2];
        for f in &fingers {
            for _ in 0..2000 {
                let p = Vec2::new(lcg(&mut st) - 0.5, lcg(&mut st) - 0.5) * 0.1;
                let q = Vec2::new(lcg(&mut st) - 0.5, lcg(&mut st) - 0.5) * 0.1;
                let (g, _) = unit_touch(f, p, q);
                if g.abs() < 1e-6 {
                    continue;
                }
                assert_eq!(segment_overlaps(f, p, q), g <= 0.0, "{f:?} {p:?} {q:?} gap {g}");
                both[usize::from(g <= 0.0)] += 1;
            }
        }
        assert!(both[0] > 100 && both[1] > 100, "{both:?}");
    }

    #[test]
    fn ellipse_distance_matches_a_brute_force_distance() {
        // parry's distance between the ellipse's support map and a segment
        // against a dense sampling of the ellipse's boundary.
        let e = FingerEllipse { a: 0.03, b: 0.012, angle: -0.7 };
        let seg = Segment::new(PPoint::new(0.05, -0.04), PPoint::new(0.02, 0.06));
        let d = distance_support_map_support_map(&Isometry::identity(), &e, &seg);
        let brute = (0..100000)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 100000.0;
                let x = rotate(e.angle, Vec2::new(e.a * t.cos(), e.b * t.sin()));
                crate::geometry::finger::point_segment_distance(x, seg.a.coords, seg.b.coords)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(d > 0.0 && (d - brute).abs() < 1e-7, "parry {d} brute {brute}");
    }

    #[test]
    fn location_matches_the_segment_parameter() {
        let f = Finger::Disk { radius: 1.0 };
        let (_, l) = unit_touch(&f, Vec2::new(2.0, -1.0), Vec2::new(2.0, 1.0));
        assert!(matches!(l, SegmentPointLocation::OnEdge(_)));
        let (_, l) = unit_touch(&f, Vec2::new(2.0, 0.5), Vec2::new(2.0, 1.0));
        assert!(matches!(l, SegmentPointLocation::OnVertex(0)));
        let (g, l) = unit_touch(&f, Vec2::new(3.0, 1.0), Vec2::new(2.0, 0.0));
        assert!(matches!(l, SegmentPointLocation::OnVertex(1)));
        assert!((g - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_free_object_is_regained_when_parrys_time_of_impact_says() {
        // No support friction: after the break the object coasts with
        // constant velocity and spin, and from 0.2 s the finger moves at a
        // constant velocity, so parry's nonlinear shape cast (conservative
        // advancement) gives the time of impact independently of the
        // simulator's gap event.
        use parry2d_f64::query::{cast_shapes_nonlinear, NonlinearRigidMotion};
        use parry2d_f64::shape::ConvexPolygon;
        use serde_json::json;
        let box_ = [[0.02, -0.015], [0.02, 0.015], [-0.02, 0.015], [-0.02, -0.015]];
        // Pushed off-centre (s), so the box spins; the finger's last
        // approach turned by `ay`: it catches an edge, a corner, or misses.
        let mut seen = [0usize; 3];
        for (finger, s, ay) in [
            (json!({"type": "disk", "radius": 0.01}), 0.008, 0.0),
            (json!({"type": "disk", "radius": 0.006}), -0.005, 0.0),
            (json!({"type": "disk", "radius": 0.003}), 0.014, 0.0),
            (json!({"type": "disk", "radius": 0.004}), -0.013, 3.0),
            (json!({"type": "disk", "radius": 0.004}), 0.01, 5.0),
            (json!({"type": "disk", "radius": 0.008}), -0.01, -6.0),
            (json!({"type": "disk", "radius": 0.005}), -0.01, 2.0),
            (json!({"type": "disk", "radius": 0.005}), 0.0, 2.0),
        ] {
            let radius = finger["radius"].as_f64().unwrap();
            let v = json!({
                "finger": finger,
                "object": {"type": "polygon", "mass": 0.2, "vertices": box_},
                "support_friction": 0.0,
                "contact": {"edge": 0, "s": s, "u": std::f64::consts::PI},
                "finger_velocity": [-0.1, 0.0],
                "finger_motion": [
                    {"duration": 0.1, "acceleration": [-1.0, 0.0]},
                    {"duration": 0.05, "acceleration": [6.0, 0.0]},
                    {"duration": 0.05, "acceleration": [-8.0, ay]},
                    {"duration": 0.3, "acceleration": [0.0, 0.0]}
                ],
                "duration": 0.5,
                "sample_rate": 200
            });
            let sc = Scenario::from_json_str(&v.to_string()).unwrap();
            let tr = simulate(&sc).unwrap();
            assert_eq!(tr.status, 0, "{}", tr.message);
            let contact: Vec<_> = tr.events.iter().filter(|e| e.kind == EventKind::Contact).collect();
            assert!(contact.len() <= 1, "{:?}", tr.events);
            // The state at 0.2 s (sample 40): the object free, the finger's
            // velocity constant from here on.
            let k = 40;
            assert!((tr.t[k] - 0.2).abs() < 1e-12 && contact.iter().all(|e| e.t > 0.2));
            let ObjectShape::Polygon(p) = &sc.object.shape else { panic!("a polygon") };
            let pts: Vec<_> = p.vertices.iter().map(|v| PPoint::from(*v)).collect();
            let poly = ConvexPolygon::from_convex_polyline(pts).unwrap();
            let object = NonlinearRigidMotion::new(
                Isometry::new(Vec2::new(tr.x[k], tr.y[k]), tr.theta[k]),
                PPoint::origin(),
                Vec2::new(tr.vx[k], tr.vy[k]),
                tr.omega[k],
            );
            let fv = Vec2::new(-0.2 + 6.0 * 0.05 - 8.0 * 0.05, ay * 0.05);
            let fing = NonlinearRigidMotion::new(
                Isometry::translation(tr.finger_x[k], tr.finger_y[k]),
                PPoint::origin(),
                fv,
                0.0,
            );
            let hit = cast_shapes_nonlinear(&fing, &Ball::new(radius), &object, &poly, 0.0, 0.3, true).unwrap();
            // parry's conservative advancement stops within its target
            // distance (~1e-10 m here), the event within TOUCH_TIME_TOL.
            match (hit, contact.first()) {
                (Some(h), Some(e)) => {
                    let t_parry = tr.t[k] + h.time_of_impact;
                    assert!((t_parry - e.t).abs() < 1e-9, "s {s}, ay {ay}: parry {t_parry} vs simulator {}", e.t);
                    seen[usize::from(matches!(e.to.feature, Feature::Vertex(_)))] += 1;
                }
                (None, None) => seen[2] += 1,
                (h, e) => panic!("s {s}, ay {ay}: parry {h:?} vs simulator {e:?}"),
            }
        }
        assert!(seen.iter().all(|&c| c > 0), "edge, corner, miss: {seen:?}");
    }
}
