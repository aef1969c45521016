//! Simple polygons (convex or not), validated and re-expressed about their
//! centroid. Edge `i` runs from vertex `i` to vertex `i+1`; on it the contact
//! coordinate `s` is the signed distance along the edge's counter-clockwise
//! direction from the foot of the perpendicular dropped from the centroid
//! (the seed paper's Figure 6).

use super::{Curve, Local};
use crate::{cross, perp, Error, Result, Vec2};
use parry2d_f64::mass_properties::MassProperties as ParryMass;
use parry2d_f64::math::Point;
use parry2d_f64::shape::TriMesh;

/// One edge in the centroid frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// Unit direction, counter-clockwise.
    pub e: Vec2,
    /// Foot of the perpendicular from the centroid onto the edge's line.
    pub foot: Vec2,
    /// Signed height of the centroid above the edge's line, positive on the
    /// interior side (the seed paper's `h`; negative can happen only for a
    /// non-convex polygon).
    pub h: f64,
    /// `s` at the edge's start and end vertex.
    pub s_lo: f64,
    pub s_hi: f64,
}

impl Curve for Edge {
    fn local(&self, s: f64) -> Local {
        Local { p: self.foot + self.e * s, d1: self.e, d2: Vec2::zeros() }
    }
    fn range(&self) -> Option<(f64, f64)> {
        Some((self.s_lo, self.s_hi))
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    /// Vertices in the centroid frame (axes of the input).
    pub vertices: Vec<Vec2>,
    /// The centroid in the input frame.
    pub centroid: Vec2,
    pub edges: Vec<Edge>,
    /// Whether each vertex is convex (interior angle below pi).
    pub convex_vertex: Vec<bool>,
    pub area: f64,
    /// Radius of gyration about the centroid.
    pub rho: f64,
    pub is_convex: bool,
}

impl Polygon {
    /// Validates `vertices` (at least 3, finite, no repeated vertex or
    /// zero-length edge, no straight or folded-back vertex, simple,
    /// counter-clockwise) and builds the polygon. `field` names the input in
    /// error messages (for example `object.vertices`).
    pub fn new(vertices: &[Vec2], field: &str) -> Result<Self> {
        let n = vertices.len();
        if n < 3 {
            return Err(Error::invalid(field, format!("a polygon needs at least 3 vertices, got {n}")));
        }
        for (i, v) in vertices.iter().enumerate() {
            if !(v.x.is_finite() && v.y.is_finite()) {
                return Err(Error::invalid(format!("{field}[{i}]"), "must be finite"));
            }
        }
        let scale = vertices.iter().map(|v| v.norm()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let tol = 1e-12 * scale;
        for i in 0..n {
            if (vertices[(i + 1) % n] - vertices[i]).norm() <= tol {
                return Err(Error::invalid(
                    field,
                    format!("vertices {i} and {} coincide (zero-length edge)", (i + 1) % n),
                ));
            }
        }
        for i in 0..n {
            let (a, b, c) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
            let (e1, e2) = (b - a, c - b);
            if cross(e1, e2).abs() <= 1e-12 * e1.norm() * e2.norm() {
                return Err(Error::invalid(
                    field,
                    format!(
                        "vertex {} is straight or folds back (edges {i} and {} are collinear); remove it",
                        (i + 1) % n,
                        (i + 1) % n
                    ),
                ));
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    continue;
                }
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                let (c, d) = (vertices[j], vertices[(j + 1) % n]);
                if segments_intersect(a, b, c, d) {
                    return Err(Error::invalid(
                        field,
                        format!("the polygon is not simple: edges {i} and {j} intersect"),
                    ));
                }
            }
        }
        let signed_area = 0.5 * (0..n).map(|i| cross(vertices[i], vertices[(i + 1) % n])).sum::<f64>();
        if signed_area < 0.0 {
            return Err(Error::invalid(
                field,
                format!("vertices are clockwise (signed area {signed_area:.6e}); give them counter-clockwise"),
            ));
        }
        let convex_vertex: Vec<bool> = (0..n)
            .map(|i| {
                let (a, b, c) = (vertices[(i + n - 1) % n], vertices[i], vertices[(i + 1) % n]);
                cross(b - a, c - b) > 0.0
            })
            .collect();
        let is_convex = convex_vertex.iter().all(|&c| c);
        let mass = parry_mass(vertices, is_convex).ok_or_else(|| Error::invalid(field, "could not be triangulated"))?;
        let area = 1.0 / mass.inv_mass;
        let centroid = Vec2::new(mass.local_com.x, mass.local_com.y);
        // Density 1: the angular inertia about the centroid is A rho^2.
        let rho = (mass.principal_inertia() / area).sqrt();
        let local: Vec<Vec2> = vertices.iter().map(|v| v - centroid).collect();
        let edges = (0..n)
            .map(|i| {
                let (a, b) = (local[i], local[(i + 1) % n]);
                let e = (b - a).normalize();
                let foot = a - e * a.dot(&e);
                Edge { e, foot, h: -foot.dot(&perp(e)), s_lo: a.dot(&e), s_hi: b.dot(&e) }
            })
            .collect();
        Ok(Polygon { vertices: local, centroid, edges, convex_vertex, area, rho, is_convex })
    }

    /// Largest vertex distance from the centroid.
    pub fn radius(&self) -> f64 {
        self.vertices.iter().map(|v| v.norm()).fold(0.0, f64::max)
    }
}

/// Mass properties (density 1) through parry: its convex-polygon formula, or
/// for a non-convex polygon an ear-clipping triangulation whose triangles are
/// each taken as a convex polygon and summed (the sum applies the
/// parallel-axis shift). parry 0.25's `from_triangle` gives wrong inertias for
/// some triangles (its `from_trimesh` says so in its source), which
/// the shoelace test below caught, so it is not used.
fn parry_mass(vertices: &[Vec2], convex: bool) -> Option<ParryMass> {
    let pts: Vec<Point<f64>> = vertices.iter().map(|v| Point::new(v.x, v.y)).collect();
    if convex {
        return Some(ParryMass::from_convex_polygon(1.0, &pts));
    }
    let mesh = TriMesh::from_polygon(pts)?;
    let v = mesh.vertices();
    let parts = mesh
        .indices()
        .iter()
        .map(|t| ParryMass::from_convex_polygon(1.0, &[v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]]));
    Some(parts.sum())
}

/// Closed segments `[a, b]` and `[c, d]` share a point.
fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let o = |p: Vec2, q: Vec2, r: Vec2| cross(q - p, r - p);
    let (d1, d2, d3, d4) = (o(c, d, a), o(c, d, b), o(a, b, c), o(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (d1 == 0.0 && on(c, d, a)) || (d2 == 0.0 && on(c, d, b)) || (d3 == 0.0 && on(a, b, c)) || (d4 == 0.0 && on(a, b, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(pts: &[(f64, f64)]) -> Vec<Vec2> {
        pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
    }

    /// Shoelace area, centroid and polar moment about the origin: a second,
    /// independent formulation of the mass properties.
    fn shoelace(p: &[Vec2]) -> (f64, Vec2, f64) {
        let n = p.len();
        let (mut a, mut c, mut j) = (0.0, Vec2::zeros(), 0.0);
        for i in 0..n {
            let (p0, p1) = (p[i], p[(i + 1) % n]);
            let w = cross(p0, p1);
            a += w / 2.0;
            c += (p0 + p1) * w / 6.0;
            j += w * (p0.norm_squared() + p0.dot(&p1) + p1.norm_squared()) / 12.0;
        }
        (a, c / a, j)
    }

    #[test]
    fn mass_properties_match_shoelace_convex_and_not() {
        let shapes = [
            v(&[(0.0, 0.0), (0.04, 0.0), (0.05, 0.03), (0.01, 0.05)]),
            v(&[(0.0, 0.0), (0.06, 0.0), (0.06, 0.04), (0.03, 0.01), (0.0, 0.04)]),
            v(&[(0.0, 0.0), (0.05, 0.0), (0.05, 0.01), (0.01, 0.01), (0.01, 0.05), (0.0, 0.05)]),
            // A star with a reflex vertex and obtuse ear triangles.
            v(&[
                (0.03125, 0.0),
                (0.019484056308085425, 0.02443223382712593),
                (-0.006953779186134823, 0.030466497255681988),
                (-0.028155277121950595, 0.013558866847423695),
                (-0.0281552771219506, -0.013558866847423688),
                (-0.00869222398266854, -0.03808312156960249),
                (0.013395288711808725, -0.01679716075614908),
            ]),
        ];
        for s in &shapes {
            let poly = Polygon::new(s, "v").unwrap();
            let (a, c, j) = shoelace(s);
            assert!((poly.area - a).abs() < 1e-15 * a.max(1e-300) + 1e-18, "area {} vs {}", poly.area, a);
            assert!((poly.centroid - c).norm() < 1e-14, "centroid");
            let jc = j - a * c.norm_squared();
            let rho2 = jc / a;
            assert!((poly.rho * poly.rho - rho2).abs() < 1e-12 * rho2, "rho^2 {} vs {}", poly.rho * poly.rho, rho2);
            // Centroid frame: the first moment vanishes.
            let (_, c2, _) = shoelace(&poly.vertices);
            assert!(c2.norm() < 1e-15);
        }
    }

    #[test]
    fn edge_coordinates_follow_the_papers_convention() {
        let poly = Polygon::new(&v(&[(-0.02, -0.01), (0.02, -0.01), (0.02, 0.01), (-0.02, 0.01)]), "v").unwrap();
        let e0 = poly.edges[0];
        assert!((e0.h - 0.01).abs() < 1e-15);
        assert!((e0.s_lo + 0.02).abs() < 1e-15 && (e0.s_hi - 0.02).abs() < 1e-15);
        assert!((e0.local(0.0).p - Vec2::new(0.0, -0.01)).norm() < 1e-15);
    }

    #[test]
    fn rejects_malformed_polygons_naming_the_problem() {
        let err = |p: &[(f64, f64)]| Polygon::new(&v(p), "object.vertices").unwrap_err().to_string();
        assert!(err(&[(0.0, 0.0), (1.0, 0.0)]).contains("at least 3"));
        assert!(err(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]).contains("not simple"));
        assert!(err(&[(0.0, 0.0), (0.0, 1.0), (1.0, 0.0)]).contains("clockwise"));
        assert!(err(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (0.0, 1.0)]).contains("coincide"));
        assert!(err(&[(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (0.0, 1.0)]).contains("straight"));
        assert!(err(&[(0.0, 0.0), (f64::NAN, 0.0), (0.0, 1.0)]).contains("object.vertices[1]"));
    }
}
