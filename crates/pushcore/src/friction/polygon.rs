//! `I1`, `I2` over a simple polygon (convex or not): closed form about the
//! i.r.c. when it is near, a fixed Gauss rule when it is far.

use super::quadrature::{gauss_legendre_01, NodeSet};
use super::{dispatch, FrictionIntegrals, SupportRegion};
use crate::{cross, perp, Vec2};

/// Switch radius in units of `R`: the closed form is used for `|c| <= KAPPA R`.
///
/// The closed form's rounding error grows like `eps (|c|/R)^2 P R / A`
/// (the signed edge triangles about a far i.r.c. cancel), the far rule's
/// truncation error falls geometrically in `|c|/R`. At 4.5 with the 6 x 8
/// rule both stay near 1e-14 (worst 1.0e-14 against the independent brute
/// force of tests/reference on 150 random polygons with the i.r.c. at 3 to
/// 20 R); 3.5 with 7 x 9 was as accurate but 30% slower per push.
pub const POLYGON_KAPPA: f64 = 4.5;

/// Gauss-Legendre points per Duffy-collapsed fan triangle of the far rule
/// (radial, along the edge).
pub const POLYGON_FAR_RULE: (usize, usize) = (6, 8);

/// Edges with `|d| <= D_TINY R` (i.r.c. on the edge's line) contribute `O(d)`
/// at most and are skipped: this keeps `t/|d|` finite.
const D_TINY: f64 = 1e-100;

#[derive(Clone, Debug)]
struct Edge {
    /// Start vertex (centroid frame).
    p: Vec2,
    /// Unit direction `e` and length `L`.
    e: Vec2,
    len: f64,
}

/// A simple polygon of uniform pressure, counter-clockwise vertices in its
/// centroid frame (convex or not).
#[derive(Clone, Debug)]
pub struct PolygonRegion {
    edges: Vec<Edge>,
    area: f64,
    /// Largest vertex distance from the centroid.
    radius: f64,
    far: NodeSet,
}

impl PolygonRegion {
    /// `vertices`: counter-clockwise, simple, already in the centroid frame
    /// (validated by the caller). Precomputes edge data and the far-field rule.
    pub fn new(vertices: &[Vec2]) -> Self {
        let n = vertices.len();
        let mut edges = Vec::with_capacity(n);
        let mut area = 0.0;
        let mut radius: f64 = 0.0;
        for i in 0..n {
            let a = vertices[i];
            let b = vertices[(i + 1) % n];
            let len = (b - a).norm();
            area += 0.5 * cross(a, b);
            radius = radius.max(a.norm());
            if len > 0.0 {
                edges.push(Edge { p: a, e: (b - a) / len, len });
            }
        }
        // Far rule: signed fan of triangles (0, a, b) from the centroid, each
        // Duffy-collapsed at 0: p = s (a + u (b - a)), dA = s (a x b) ds du.
        let (ns, nu) = POLYGON_FAR_RULE;
        let (gs, gu) = (gauss_legendre_01(ns), gauss_legendre_01(nu));
        let mut far = NodeSet::default();
        for i in 0..n {
            let a = vertices[i];
            let b = vertices[(i + 1) % n];
            let jac = cross(a, b);
            if jac == 0.0 {
                continue;
            }
            for &(s, ws) in &gs {
                for &(u, wu) in &gu {
                    far.push((a + (b - a) * u) * s, ws * wu * s * jac);
                }
            }
        }
        PolygonRegion { edges, area, radius, far }
    }

    /// Largest vertex distance `R` from the centroid.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Closed form about the i.r.c. `c` (`omega != 0`): `I1 = sign perp(J1)`,
    /// `I2 = sign (J0 + c.J1)`, `J0 = ∫ |q|`, `J1 = ∫ q/|q|` over `B - c`,
    /// summed over the signed triangles `(c, a, b)` of the edges.
    fn about_irc(&self, c: Vec2, sign: f64) -> FrictionIntegrals {
        let tiny = D_TINY * self.radius;
        let (mut j0, mut j1) = (0.0, Vec2::zeros());
        for edge in &self.edges {
            let a = edge.p - c;
            let b = a + edge.e * edge.len;
            let (e, len) = (edge.e, edge.len);
            let d = cross(a, e); // signed distance of c from the edge line
            if d.abs() <= tiny {
                continue;
            }
            let (na, nb) = (a.norm(), b.norm());
            if na == 0.0 || nb == 0.0 {
                continue; // i.r.c. at a vertex: degenerate triangle
            }
            let (ta, tb) = (a.dot(&e), b.dot(&e));
            let s = na + nb;
            let t = ta + tb;
            let as_ = asinh_diff(ta, tb, na, nb, d.abs(), len, s, t);
            // t_b|b| - t_a|a| = (L/2)(S + T^2/S) and |b| - |a| = L T/S, both
            // without cancellation.
            j0 += d / 6.0 * (0.5 * len * (s + t * t / s) + d * d * as_);
            let m = Vec2::new(e.y, -e.x);
            j1 += (e * (len * t / s) + m * (d * as_)) * (0.5 * d);
        }
        FrictionIntegrals { i1: perp(j1) * sign, i2: sign * (j0 + c.dot(&j1)) }
    }
}

/// `asinh(t_b/|d|) - asinh(t_a/|d|)` without cancellation, from
/// `exp(As) = (t_b + |b|)/(t_a + |a|)`, `t_b - t_a = L`,
/// `|b| - |a| = L T / S`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn asinh_diff(ta: f64, tb: f64, na: f64, nb: f64, ad: f64, len: f64, s: f64, t: f64) -> f64 {
    if ta >= 0.0 {
        // exp(As) - 1 = L (S + T) / (S (t_a + |a|)).
        (len * (s + t) / (s * (ta + na))).ln_1p()
    } else if tb <= 0.0 {
        // Mirror: As = asinh(-t_a/|d|) - asinh(-t_b/|d|).
        (len * (s - t) / (s * (nb - tb))).ln_1p()
    } else {
        // Opposite signs: As = asinh(t_b/|d|) + asinh(-t_a/|d|), both >= 0;
        // asinh(x) = log1p(x + x^2/(1 + sqrt(1 + x^2))), combined in one log1p.
        let u = (tb + tb * tb / (nb + ad)) / ad;
        let w = (-ta + ta * ta / (na + ad)) / ad;
        (u + w + u * w).ln_1p()
    }
}

impl SupportRegion for PolygonRegion {
    /// Closed form about the i.r.c. for `|c| <= KAPPA R` (includes `v = 0`),
    /// else the far Gauss rule; exact eq (16) for `omega = 0`.
    fn friction_integrals(&self, v: Vec2, omega: f64) -> FrictionIntegrals {
        dispatch(
            v,
            omega,
            self.radius,
            self.area,
            POLYGON_KAPPA,
            |c, sign| self.about_irc(c, sign),
            |v, w| self.far.far_field(v, w),
        )
    }

    fn area(&self) -> f64 {
        self.area
    }
}

mod jet;

#[cfg(test)]
mod tests;
