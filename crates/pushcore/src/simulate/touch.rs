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
//!
//! For a free object, the time of impact: conservative advancement on
//! parry's distance between the finger's shape and the object (a disk's
//! `Ball`, the ellipse's support map, a line finger's `HalfSpace`, the
//! object's outline segments or its own ellipse). No touch can happen
//! before the distance over an upper bound of the closing speed has passed;
//! each step of a free run is checked with that bound on its interpolant
//! ([`Setup::hidden_touch`]), so that a touch between two step ends (the
//! gap positive at both) is caught and the gap event refines its instant.

use super::*;
use crate::mechanics::finger_motion::Piece;
use parry2d_f64::math::{Isometry, Point as PPoint, Vector as PVector};
use parry2d_f64::query::details::{
    contact_support_map_support_map, distance_halfspace_support_map, distance_support_map_support_map,
};
use parry2d_f64::query::PointQueryWithLocation;
use parry2d_f64::shape::{Ball, HalfSpace, Segment, SegmentPointLocation, SupportMap};

/// parry's GJK stops once its distance bounds agree to `sqrt(10 eps)`
/// (~5e-8) of the distance; a GJK distance times `1 - GJK_MARGIN` is a lower
/// bound of the true one.
const GJK_MARGIN: f64 = 1e-6;
/// The closing-speed bound is raised by this fraction: the kinetic energy
/// it rests on is the integrated one (accurate to the integrator's
/// tolerance), not the exact one.
const SPEED_MARGIN: f64 = 1e-6;
/// A touch that would go less than this deep (m) into the finger between
/// two step ends, and out again, may be missed: the step is taken as clear
/// once the distances at its ends and the closing speed leave no room for a
/// deeper one. A tenth of the 1e-9 m to which no part of the object may be
/// inside the finger.
pub(super) const HIDDEN_DEPTH: f64 = 1e-10;
/// Bisection depth of the search for a touch inside one step (each level
/// halves the interval; the search stops well before, at HIDDEN_DEPTH).
const HIDDEN_LEVELS: u32 = 60;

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

/// The distance (m) between the segment `p q` (finger frame) and the
/// finger's shape (parry; 0 if they overlap), never above the true one.
fn segment_distance(finger: &Finger, p: Vec2, q: Vec2) -> f64 {
    let seg = Segment::new(PPoint::from(p), PPoint::from(q));
    let id = Isometry::identity();
    match *finger {
        Finger::Disk { radius } => {
            let (proj, _) = seg.project_local_point_and_get_location(&PPoint::origin(), true);
            (proj.point.coords.norm() - radius).max(0.0)
        }
        Finger::Ellipse { a, b, angle } => {
            distance_support_map_support_map(&id, &FingerEllipse { a, b, angle }, &seg) * (1.0 - GJK_MARGIN)
        }
        Finger::Line { normal } => distance_halfspace_support_map(&id, &line_half_space(normal), &seg),
    }
}

/// A line finger as parry's half-space: the finger occupies `normal . x <= 0`
/// (finger frame), the object's side being `normal . x > 0`.
fn line_half_space(normal: Vec2) -> HalfSpace {
    HalfSpace::new(nalgebra::Unit::new_normalize(normal))
}

/// One end of an interval searched by [`Setup::hidden_touch`]: the time,
/// the state, parry's distance, and the separation along an axis.
struct End {
    t: f64,
    y: [f64; NSTATE],
    dist: f64,
    /// The finger's outward normal at its point nearest the object (the
    /// line's normal), and the object's separation from the finger along it:
    /// `min over the object of n . x` less the finger's support `h_F(n)`,
    /// at most `dist`, exact for any `n`.
    axis: Vec2,
    sep: f64,
    /// The finger's support `h_F(n)` along the axis.
    support: f64,
}

/// The bisection of one step by [`Setup::hidden_touch`].
struct Walk<'w> {
    setup: &'w Setup<'w>,
    piece: &'w Piece,
    state: &'w dyn Fn(f64) -> [f64; NSTATE],
    /// The energy bound of the closing speed over the whole step.
    energy: f64,
}

/// The first `tau > 0` at which `sep + rate tau - k tau^2 / 2` reaches
/// `-HIDDEN_DEPTH` (infinite if it never does).
fn first_reach(sep: f64, rate: f64, k: f64) -> f64 {
    let c0 = sep + HIDDEN_DEPTH;
    if c0 <= 0.0 {
        return 0.0;
    }
    let disc = rate * rate + 2.0 * k * c0;
    let denom = if disc < 0.0 { 0.0 } else { disc.sqrt() - rate };
    if denom > 0.0 {
        2.0 * c0 / denom
    } else {
        f64::INFINITY
    }
}

impl Walk<'_> {
    fn end(&self, t: f64, y: [f64; NSTATE], dist: Option<f64>) -> End {
        let setup = self.setup;
        let (pf, _, _) = self.piece.at(t);
        let dist = dist.unwrap_or_else(|| setup.free_distance(&y, pf));
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let (axis, support) = match setup.sc.finger {
            Finger::Line { normal } => (normal.normalize(), 0.0),
            ref f => {
                let (_, touch) = setup.free_gap(&y, pf);
                let n = f.local(setup.touch_state(&y, pf, touch).1).outward_normal();
                let h = match *f {
                    Finger::Disk { radius } => radius,
                    Finger::Ellipse { a, b, angle } => {
                        let d = rotate(-angle, n);
                        (a * a * d.x * d.x + b * b * d.y * d.y).sqrt()
                    }
                    Finger::Line { .. } => 0.0,
                };
                (n, h)
            }
        };
        let low = match &setup.sc.object.shape {
            ObjectShape::Polygon(_) => (0..setup.geo.vertices.len())
                .map(|k| axis.dot(&(pos + setup.vertex_world(&y, k))))
                .fold(f64::INFINITY, f64::min),
            ObjectShape::Ellipse { a, b } => {
                let m = rotate(-y[THETA], axis);
                axis.dot(&pos) - (a * a * m.x * m.x + b * b * m.y * m.y).sqrt()
            }
        };
        End { t, y, dist, axis, sep: (low - support).min(dist), support }
    }

    /// How long from `e` (forward, or backward to it) the gap stays above
    /// `-HIDDEN_DEPTH` for sure, with closing speed at most `c`: the larger
    /// of `(dist + HIDDEN_DEPTH) / c` and the time the separation along the
    /// axis `n` takes to fall that far. The finger's highest point along
    /// `n` moves as its centre. A polygon's lowest point is a corner: each
    /// corner's height `h` over the finger's support changes at its own
    /// relative velocity `n . w_p` and at most `k = mu g + alpha radius +
    /// omega_E^2 radius + n . a_F` in acceleration (friction `|v_dot| <= mu
    /// g`, `|omega_dot| <= alpha = mu g radius / rho^2`, the centripetal
    /// term with the energy's `omega_E`), so `h(tau) >= h + (n . w_p) tau -
    /// k tau^2 / 2`. An ellipse object's lowest point moves at least as its
    /// centre less `radius |dtheta|`: `sep + (n . w) tau - radius (|omega|
    /// tau + alpha tau^2 / 2) - (mu g + n . a_F) tau^2 / 2`. Backward in
    /// time the velocities change sign and `k` stays.
    fn reach(&self, e: &End, c: f64, forward: bool) -> f64 {
        let setup = self.setup;
        let (_, vf, af) = self.piece.at(e.t);
        let (r, rho2) = (setup.radius, setup.rho2());
        let mu_g = setup.sc.support_friction * setup.sc.gravity;
        let n = e.axis;
        let v = Vec2::new(e.y[VX], e.y[VY]);
        let dir = if forward { 1.0 } else { -1.0 };
        let grow = 1.0 + SPEED_MARGIN;
        let by_speed = (e.dist + HIDDEN_DEPTH) / c;
        let along = match &setup.sc.object.shape {
            ObjectShape::Polygon(_) => {
                let omega_e2 = (v.norm_squared() + rho2 * e.y[OMEGA] * e.y[OMEGA]) / rho2;
                let k = (mu_g * (1.0 + r * r / rho2) + omega_e2 * r) * grow + n.dot(&af);
                (0..setup.geo.vertices.len())
                    .map(|j| {
                        let rj = setup.vertex_world(&e.y, j);
                        let pos = Vec2::new(e.y[X], e.y[Y]) - self.piece.at(e.t).0;
                        let h = n.dot(&(pos + rj)) - e.support;
                        let w = n.dot(&(v + perp(rj) * e.y[OMEGA] - vf));
                        first_reach(h, dir * w, k + SPEED_MARGIN * n.dot(&af).abs())
                    })
                    .fold(f64::INFINITY, f64::min)
            }
            ObjectShape::Ellipse { .. } => {
                let rate = dir * n.dot(&(v - vf)) - r * e.y[OMEGA].abs() * grow;
                let k = mu_g * (1.0 + r * r / rho2) * grow + n.dot(&af);
                first_reach(e.sep, rate, k + SPEED_MARGIN * n.dot(&af).abs())
            }
        };
        along.max(by_speed)
    }

    /// `[a, b]`: a time inside at which the gap event is `<= 0`, if the
    /// bounds from the two ends leave room for a touch.
    fn touch_between(&self, a: &End, b: &End, level: u32) -> Option<f64> {
        let c = self.energy.min(self.setup.closing_speed_bound(self.piece, a.t, b.t, &a.y));
        let h = b.t - a.t;
        if level >= HIDDEN_LEVELS || self.reach(a, c, true) + self.reach(b, c, false) >= h {
            return None;
        }
        let m = 0.5 * (a.t + b.t);
        let ym = (self.state)(m);
        let (pf, _, _) = self.piece.at(m);
        if self.setup.free_gap(&ym, pf).0 + GAP_SLACK <= 0.0 {
            // Touching at m: an earlier touch in [a, m] comes first.
            let em = End { t: m, y: ym, dist: 0.0, axis: a.axis, sep: f64::NEG_INFINITY, support: 0.0 };
            return Some(self.touch_between(a, &em, level + 1).unwrap_or(m));
        }
        let em = self.end(m, ym, None);
        self.touch_between(a, &em, level + 1).or_else(|| self.touch_between(&em, b, level + 1))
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

    /// The distance (m) between the free object at `y` and the finger at
    /// `pf` (parry's queries; 0 if they overlap), never above the true one.
    pub(super) fn free_distance(&self, y: &[f64; NSTATE], pf: Vec2) -> f64 {
        match &self.sc.object.shape {
            ObjectShape::Polygon(_) => (0..self.geo.vertices.len())
                .map(|j| {
                    let (p, q) = self.edge_in_finger(y, pf, j);
                    segment_distance(&self.sc.finger, p, q)
                })
                .fold(f64::INFINITY, f64::min),
            ObjectShape::Ellipse { a, b } => {
                // The object's ellipse as a support map at its pose relative
                // to the finger (which does not turn).
                let object = FingerEllipse { a: *a, b: *b, angle: y[THETA] };
                let pos = Isometry::translation(y[X] - pf.x, y[Y] - pf.y);
                match self.sc.finger {
                    Finger::Disk { radius } => {
                        distance_support_map_support_map(&pos, &Ball::new(radius), &object) * (1.0 - GJK_MARGIN)
                    }
                    Finger::Ellipse { a, b, angle } => {
                        distance_support_map_support_map(&pos, &FingerEllipse { a, b, angle }, &object)
                            * (1.0 - GJK_MARGIN)
                    }
                    Finger::Line { normal } => distance_halfspace_support_map(&pos, &line_half_space(normal), &object),
                }
            }
        }
    }

    /// An upper bound of the speed at which any point of the free object
    /// (state `y` at `a`) moves relative to the finger during `[a, b]`
    /// (within one piece of the finger's motion), the smaller of two:
    /// - the finger's largest speed (its velocity is linear in t) plus the
    ///   object's largest point speed. Support friction only dissipates, so
    ///   the kinetic energy `E` at `a` bounds the whole interval: `|v| <=
    ///   sqrt(2E/m)`, `|omega| <= sqrt(2E/I)`, a point at `r <= radius`
    ///   moves at most `|v| + |omega| r`;
    /// - the relative velocity at `a` (at most `|v - v_F| + |omega| radius`)
    ///   plus `(b - a)` times a bound of the relative acceleration: the
    ///   finger's `|a_F|`, support friction's `|F| <= mu m g` and `|M| <= mu
    ///   m g radius` (so `|v_dot| + |omega_dot| radius <= mu g (1 +
    ///   radius^2 / rho^2)`), and the centripetal `omega^2 radius`.
    pub(super) fn closing_speed_bound(&self, piece: &Piece, a: f64, b: f64, y: &[f64; NSTATE]) -> f64 {
        let (_, va, af) = piece.at(a);
        let (_, vb, _) = piece.at(b);
        let (rho2, r) = (self.rho2(), self.radius);
        let v = Vec2::new(y[VX], y[VY]);
        // sqrt(2E/m) = sqrt(v^2 + rho^2 omega^2), with rho^2 = I/m.
        let ve2 = v.norm_squared() + rho2 * y[OMEGA] * y[OMEGA];
        let ve = ve2.sqrt();
        let by_energy = va.norm().max(vb.norm()) + ve * (1.0 + r / rho2.sqrt());
        let mu_g = self.sc.support_friction * self.sc.gravity;
        let accel = af.norm() + mu_g * (1.0 + r * r / rho2) + ve2 / rho2 * r;
        let relative = (v - va).norm() + y[OMEGA].abs() * r + accel * (b - a);
        by_energy.min(relative) * (1.0 + SPEED_MARGIN)
    }

    /// A free run's step `[ta, tb]` in which the object touches the finger
    /// between the step ends (where the gap is positive): a time in
    /// `(ta, tb)` at which the gap event is `<= 0` on the step's
    /// interpolant `state`, or `None` if no touch deeper than
    /// [`HIDDEN_DEPTH`] fits in the step. With distances `da`, `db` at the
    /// ends of an interval of length `h` and closing speed at most `c`, the
    /// gap inside is at least `max(da - c tau, db - c (h - tau))`, above
    /// `-HIDDEN_DEPTH` throughout if `c h <= da + db + 2 HIDDEN_DEPTH`
    /// (conservative advancement from both ends); a second bound, the
    /// separation along a fixed axis (`Walk::reach`), also counts, so that
    /// a finger sliding past the object close by is not taken for one
    /// closing on it. Where neither clears the interval it is halved, the
    /// earlier half first.
    pub(super) fn hidden_touch(
        &self,
        piece: &Piece,
        (ta, ya, da): (f64, &[f64; NSTATE], f64),
        (tb, yb, db): (f64, &[f64; NSTATE], f64),
        state: &dyn Fn(f64) -> [f64; NSTATE],
    ) -> Option<f64> {
        let energy = self.closing_speed_bound(piece, ta, tb, ya);
        // Far from the finger the distances alone clear the step.
        if !(energy * (tb - ta) > da + db + 2.0 * HIDDEN_DEPTH) {
            return None;
        }
        let walk = Walk { setup: self, piece, state, energy };
        let (a, b) = (walk.end(ta, *ya, Some(da)), walk.end(tb, *yb, Some(db)));
        walk.touch_between(&a, &b, 0)
    }

    /// What of edge `j` (from a clearance test) touches a disk or ellipse    /// What of edge `j` (from a clearance test) touches a disk or ellipse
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

    /// A box at rest, free after a break at t = 0; a finger that comes back
    /// and turns round `depth` inside the box's bottom edge: a touch that
    /// lasts a few ms, between two step ends. Returns the scenario and the
    /// exact time of the touch (the box has not moved: closed form).
    fn turning_finger(finger: serde_json::Value, depth: f64) -> (Scenario, f64) {
        use serde_json::json;
        // y of the finger's contact point from its start: -1 m/s^2 for
        // 0.1 s (away, -5 mm), +1.5 m/s^2 for 0.1 s (back to -7.5 mm at
        // 0.05 m/s), then -a3 so that it stops at +depth.
        let a3 = 0.05 * 0.05 / 2.0 / (0.0075 + depth);
        let line = finger["type"] == "line";
        let contact = if line { json!({"edge": 0, "u": 0.0}) } else { json!({"edge": 0, "s": 0.0, "u": FRAC_PI_2}) };
        let v = json!({
            "finger": finger,
            "object": {"type": "polygon", "mass": 0.1,
                       "vertices": [[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]]},
            "support_friction": 0.3,
            "contact": contact,
            "finger_motion": [
                {"duration": 0.1, "acceleration": [0.0, -1.0]},
                {"duration": 0.1, "acceleration": [0.0, 1.5]},
                {"duration": 0.4, "acceleration": [0.0, -a3]}
            ],
            "duration": 0.6,
            "sample_rate": 100
        });
        // -0.0075 + 0.05 tau - a3 tau^2 / 2 = 0, the earlier root.
        let tau = (0.05 - (0.05f64 * 0.05 - 2.0 * a3 * 0.0075).sqrt()) / a3;
        (Scenario::from_json_str(&v.to_string()).unwrap(), 0.2 + tau)
    }

    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn a_touch_between_two_steps_is_caught() {
        use serde_json::json;
        let fingers = [
            json!({"type": "disk", "radius": 0.01}),
            json!({"type": "ellipse", "a": 0.012, "b": 0.006, "angle": 0.0}),
            json!({"type": "line", "normal": [0.0, 1.0]}),
        ];
        let mut missed = 0;
        for f in &fingers {
            for depth in [1e-6, 1e-8] {
                let (sc, t_touch) = turning_finger(f.clone(), depth);
                let tr = simulate(&sc).unwrap();
                assert_eq!(tr.status, 0, "{}", tr.message);
                let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
                assert_eq!(kinds[..2], [EventKind::ContactBreak, EventKind::Contact], "{f} {depth}: {kinds:?}");
                // The box rests where it started until the touch.
                let before = tr.t.iter().position(|&t| t > t_touch).unwrap() - 1;
                assert!(tr.x[..=before].iter().chain(&tr.vx[..=before]).all(|&v| v.abs() < 1e-15));
                // The event lands on the exact instant, but for the gap's
                // slack over the closing speed sqrt(2 a3 depth) at touching
                // (GAP_SLACK of the finger's size for a disk or ellipse,
                // metres for a line).
                let a3 = 0.05 * 0.05 / 2.0 / (0.0075 + depth);
                let slack = if f["type"] == "line" { GAP_SLACK } else { GAP_SLACK * 0.012 };
                let tol = 2.0 * slack / (2.0 * a3 * depth).sqrt() + 1e-11;
                let e = tr.events[1].t;
                assert!((e - t_touch).abs() < tol, "{f} {depth}: touch at {e}, exactly {t_touch} (tol {tol:e})");
                // Checking the step ends alone, the integrator steps over it.
                super::super::run::STEP_ENDS_ONLY.with(|c| c.set(true));
                let tr0 = simulate(&sc).unwrap();
                super::super::run::STEP_ENDS_ONLY.with(|c| c.set(false));
                missed += usize::from(!tr0.events.iter().any(|e| e.kind == EventKind::Contact));
            }
        }
        // 5 of the 6 (measured; the ellipse's 1 um happens to straddle a step end).
        assert!(missed >= 4, "the step ends alone missed only {missed} of 6");
        eprintln!("step ends alone: {missed} of 6 touches missed");
    }

    #[test]
    fn free_distance_is_a_lower_bound_of_the_sampled_distance() {
        use serde_json::json;
        // Brute force: the sampled finger boundary against the object's
        // sampled outline; the finger frame at the origin.
        let mut st = 11u64;
        let objects = [
            json!({"type": "polygon", "mass": 0.1, "vertices": [[0.0, 0.0], [0.04, 0.0], [0.01, 0.01], [0.0, 0.03]]}),
            json!({"type": "ellipse", "mass": 0.1, "a": 0.02, "b": 0.008}),
        ];
        let fingers = [
            json!({"type": "disk", "radius": 0.01}),
            json!({"type": "ellipse", "a": 0.012, "b": 0.005, "angle": 0.6}),
            json!({"type": "line", "normal": [0.3, 1.0]}),
        ];
        let mut checked = 0;
        for o in &objects {
            for f in &fingers {
                let flush = f["type"] == "line" && o["type"] == "polygon";
                let contact = if flush { json!({"edge": 0, "u": 0.0}) } else { json!({"edge": 0, "s": 0.0, "u": 1.0}) };
                let v = json!({"finger": f, "object": o, "support_friction": 0.3, "contact": contact,
                               "finger_motion": [{"duration": 0.1, "acceleration": [0.0, 0.0]}], "duration": 0.1});
                let Ok(sc) = Scenario::from_json_str(&v.to_string()) else { continue };
                let Ok(setup) = Setup::new(&sc) else { continue };
                // The outline sampled densely (a polygon's edges too).
                let corners = sc.object.outline(4000);
                let outline: Vec<Vec2> = match &sc.object.shape {
                    ObjectShape::Polygon(_) => (0..corners.len())
                        .flat_map(|j| {
                            let (p, q) = (corners[j], corners[(j + 1) % corners.len()]);
                            (0..1000).map(move |k| p + (q - p) * (k as f64 / 1000.0))
                        })
                        .collect(),
                    ObjectShape::Ellipse { .. } => corners,
                };
                let fing: Vec<Vec2> = (0..4000)
                    .map(|k| {
                        let t = k as f64 * std::f64::consts::TAU / 4000.0;
                        sc.finger.local(sc.finger.param_from_u(t)).p
                    })
                    .collect();
                for _ in 0..40 {
                    let mut y = [0.0; NSTATE];
                    y[THETA] = lcg(&mut st) * 6.0;
                    let dir = rotate(lcg(&mut st) * 6.3, Vec2::new(1.0, 0.0));
                    let r = 0.04 + 0.03 * lcg(&mut st);
                    (y[X], y[Y]) = (dir.x * r, dir.y * r);
                    if let Finger::Line { normal } = sc.finger {
                        (y[X], y[Y]) = (normal.x * r, normal.y * r);
                    }
                    let d = setup.free_distance(&y, Vec2::zeros());
                    let pts: Vec<Vec2> = outline.iter().map(|p| Vec2::new(y[X], y[Y]) + rotate(y[THETA], *p)).collect();
                    let brute = match sc.finger {
                        Finger::Line { normal } => {
                            pts.iter().map(|p| normal.normalize().dot(p)).fold(f64::INFINITY, f64::min).max(0.0)
                        }
                        _ => pts
                            .iter()
                            .flat_map(|p| fing.iter().map(move |q| (p - q).norm()))
                            .fold(f64::INFINITY, f64::min),
                    };
                    // Never above the true distance (the sampling's own
                    // excess is positive), and close to it.
                    assert!(d <= brute + 1e-12 && d > brute - 2e-5, "{o} {f}: parry {d} brute {brute}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 240, "every object and finger");
    }

    /// Pushed off-centre, then the finger brakes away: the box spins and
    /// slides free under support friction (0.4); sampled at `rate` Hz.
    fn spinning_free_slide(rate: f64) -> (Scenario, Trajectory) {
        let v = serde_json::json!({
            "finger": {"type": "disk", "radius": 0.005},
            "object": {"type": "polygon", "mass": 0.2,
                       "vertices": [[0.02, -0.015], [0.02, 0.015], [-0.02, 0.015], [-0.02, -0.015]]},
            "support_friction": 0.4,
            "contact": {"edge": 0, "s": 0.012, "u": std::f64::consts::PI},
            "finger_velocity": [-0.3, 0.0],
            "finger_motion": [{"duration": 0.05, "acceleration": [-1.0, 0.0]},
                              {"duration": 0.25, "acceleration": [6.0, 1.0]}],
            "duration": 0.3,
            "sample_rate": rate
        });
        let sc = Scenario::from_json_str(&v.to_string()).unwrap();
        let tr = simulate(&sc).unwrap();
        (sc, tr)
    }

    #[test]
    fn closing_speed_bound_holds_along_a_free_slide() {
        let (sc, tr) = spinning_free_slide(1000.0);
        let setup = Setup::new(&sc).unwrap();
        let free: Vec<usize> = (0..tr.len()).filter(|&k| tr.feature[k] == Feature::None && tr.t[k] > 0.05).collect();
        assert!(free.len() > 100 && tr.omega[free[0]].abs() > 1.0, "{:?}", tr.events);
        let state = |k: usize| [0.0, 0.0, tr.theta[k], tr.x[k], tr.y[k], tr.omega[k], tr.vx[k], tr.vy[k]];
        let ObjectShape::Polygon(p) = &sc.object.shape else { panic!() };
        let mut tight: f64 = 0.0;
        for (i, &k) in free.iter().enumerate().step_by(7) {
            let piece = setup.motion.piece_at(tr.t[k]);
            for &j in &free[i..(i + 60).min(free.len())] {
                let (_, vf, _) = piece.at(tr.t[j]);
                // The relative speed of every corner (the outline's fastest
                // points) at t_j against the bound from t_k.
                let fastest = p
                    .vertices
                    .iter()
                    .map(|c| {
                        let r = rotate(tr.theta[j], *c);
                        (Vec2::new(tr.vx[j], tr.vy[j]) + perp(r) * tr.omega[j] - vf).norm()
                    })
                    .fold(0.0, f64::max);
                let bound = setup.closing_speed_bound(piece, tr.t[k], tr.t[j], &state(k));
                assert!(fastest <= bound, "t {} -> {}: {fastest} > {bound}", tr.t[k], tr.t[j]);
                tight = tight.max(fastest / bound);
            }
        }
        // Not vacuous: somewhere within a factor 2.
        assert!(tight > 0.5, "{tight}");
    }

    #[test]
    fn separation_bound_holds_along_a_free_slide() {
        // A spinning box sliding free (as above); for axes in every
        // direction, the corners' lowest height along the axis (relative to
        // the finger's support) never falls more than HIDDEN_DEPTH below
        // zero before the time `reach` gives, the height at the start set
        // to 0.1 mm by the support.
        let (sc, tr) = spinning_free_slide(4000.0);
        let setup = Setup::new(&sc).unwrap();
        let free: Vec<usize> = (0..tr.len()).filter(|&k| tr.feature[k] == Feature::None && tr.t[k] > 0.05).collect();
        let state = |k: usize| [0.0, 0.0, tr.theta[k], tr.x[k], tr.y[k], tr.omega[k], tr.vx[k], tr.vy[k]];
        let no_state = |_: f64| [0.0; NSTATE];
        let (mut checked, mut tight) = (0, 0usize);
        for &k in free.iter().step_by(50) {
            let piece = setup.motion.piece_at(tr.t[k]);
            let walk = Walk { setup: &setup, piece, state: &no_state, energy: f64::INFINITY };
            let y = state(k);
            let height = |j: usize, n: Vec2| {
                let (pf, _, _) = piece.at(tr.t[j]);
                (0..4)
                    .map(|c| n.dot(&(Vec2::new(tr.x[j], tr.y[j]) + rotate(tr.theta[j], setup.geo.vertices[c]) - pf)))
                    .fold(f64::INFINITY, f64::min)
            };
            for i in 0..16 {
                let n = rotate(i as f64 * 0.39, Vec2::new(1.0, 0.0));
                let support = height(k, n) - 1e-4;
                let e = End { t: tr.t[k], y, dist: 1e-4, axis: n, sep: 1e-4, support };
                let fwd = walk.reach(&e, f64::INFINITY, true);
                let bwd = walk.reach(&e, f64::INFINITY, false);
                for &j in &free {
                    let dt = tr.t[j] - tr.t[k];
                    let covered = (dt >= 0.0 && dt <= fwd) || (dt < 0.0 && -dt <= bwd);
                    if covered && piece.t0 <= tr.t[j] && tr.t[j] <= piece.t1 {
                        let h = height(j, n) - support;
                        assert!(h > -HIDDEN_DEPTH, "t {} -> {}: height {h:e} along {n:?}", tr.t[k], tr.t[j]);
                        checked += 1;
                        tight += usize::from(h < 0.5e-4);
                    }
                }
            }
        }
        // Not vacuous: many samples checked, some where the height fell
        // by more than half of its start.
        assert!(checked > 200 && tight > 10, "{checked} {tight}");
    }
}
