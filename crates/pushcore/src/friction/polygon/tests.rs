use super::super::brute::{self, TestRng};
use super::*;
use crate::rotate;

/// `|dI1|/A + |dI2|/(A R)`.
fn err(p: &PolygonRegion, got: FrictionIntegrals, want: [f64; 3]) -> f64 {
    let (a, r) = (p.area(), p.radius());
    ((got.i1.x - want[0]).powi(2) + (got.i1.y - want[1]).powi(2)).sqrt() / a + (got.i2 - want[2]).abs() / (a * r)
}

fn diff(p: &PolygonRegion, x: FrictionIntegrals, y: FrictionIntegrals) -> f64 {
    err(p, x, [y.i1.x, y.i1.y, y.i2])
}

/// The polygon moved to its centroid frame.
fn centre(pts: &[Vec2]) -> Vec<Vec2> {
    let n = pts.len();
    let (mut a, mut c) = (0.0, Vec2::zeros());
    for i in 0..n {
        let (p, q) = (pts[i], pts[(i + 1) % n]);
        let k = cross(p, q);
        a += 0.5 * k;
        c += (p + q) * (k / 6.0);
    }
    let c = c / a;
    pts.iter().map(|p| p - c).collect()
}

/// Random polygon, CCW, centroid frame: convex (points on an ellipse) or
/// star-shaped with random radii (non-convex in general).
pub(super) fn random_polygon(rng: &mut TestRng, n: usize, convex: bool) -> Vec<Vec2> {
    let mut ang: Vec<f64> = (0..n).map(|_| rng.range(0.0, 2.0 * std::f64::consts::PI)).collect();
    ang.sort_by(|a, b| a.total_cmp(b));
    let (sx, sy) = (rng.range(0.4, 1.6), rng.range(0.4, 1.6));
    let pts: Vec<Vec2> = ang
        .iter()
        .map(|&t| {
            let r = if convex { 1.0 } else { rng.range(0.25, 1.0) };
            Vec2::new(sx * r * t.cos(), sy * r * t.sin())
        })
        .collect();
    centre(&pts)
}

/// A fixed set of test polygons: random convex and star-shaped, a thin
/// rectangle, an L shape whose centroid lies near a reflex corner, a comb.
fn polygons() -> Vec<Vec<Vec2>> {
    polygons_from(2024, 14, 17)
}

/// `count` random polygons from `TestRng(seed)`, with `3 + (5 i) % modulo`
/// vertices, convex and star-shaped in turn, then the fixed shapes.
pub(super) fn polygons_from(seed: u64, count: usize, modulo: usize) -> Vec<Vec<Vec2>> {
    let mut rng = TestRng(seed);
    let mut out: Vec<Vec<Vec2>> =
        (0..count).map(|i| random_polygon(&mut rng, 3 + (i * 5) % modulo, i % 2 == 0)).collect();
    let v = |x: f64, y: f64| Vec2::new(x, y);
    out.push(centre(&[v(-2.0, -0.1), v(2.0, -0.1), v(2.0, 0.1), v(-2.0, 0.1)]));
    out.push(centre(&[v(0.0, 0.0), v(2.0, 0.0), v(2.0, 0.3), v(0.3, 0.3), v(0.3, 2.0), v(0.0, 2.0)]));
    out.push(centre(&[
        v(0.0, 0.0),
        v(3.0, 0.0),
        v(3.0, 2.0),
        v(2.5, 2.0),
        v(2.5, 0.5),
        v(1.75, 0.5),
        v(1.75, 2.0),
        v(1.25, 2.0),
        v(1.25, 0.5),
        v(0.5, 0.5),
        v(0.5, 2.0),
        v(0.0, 2.0),
    ]));
    out
}

/// The velocity that puts the i.r.c. at `c` for `omega`.
pub(super) fn v_for_irc(c: Vec2, omega: f64) -> Vec2 {
    Vec2::new(omega * c.y, -omega * c.x)
}

pub(super) fn winding_inside(poly: &[Vec2], p: Vec2) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

/// Velocity cases spanning the ratio range and the i.r.c. placements.
fn cases(rng: &mut TestRng, poly: &[Vec2], r: f64) -> Vec<(&'static str, Vec2, f64)> {
    let mut out = Vec::new();
    let dir = |rng: &mut TestRng| {
        let t = rng.range(0.0, 2.0 * std::f64::consts::PI);
        Vec2::new(t.cos(), t.sin())
    };
    let sgn = |rng: &mut TestRng| if rng.unif() < 0.5 { -1.0 } else { 1.0 };
    out.push(("translation", dir(rng) * 0.7, 0.0));
    out.push(("rotation", Vec2::zeros(), 1.3 * sgn(rng)));
    for k in -12..=4 {
        let ratio = 10f64.powf(k as f64 + rng.unif());
        out.push(("ratio", dir(rng), sgn(rng) * ratio / r));
    }
    let n = poly.len();
    for _ in 0..3 {
        let c = loop {
            let c = Vec2::new(rng.range(-r, r), rng.range(-r, r));
            if winding_inside(poly, c) {
                break c;
            }
        };
        let w = sgn(rng) * rng.range(0.1, 3.0);
        out.push(("inside", v_for_irc(c, w), w));
    }
    for _ in 0..3 {
        let i = (rng.next_u64() % n as u64) as usize;
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let w = sgn(rng);
        out.push(("vertex", v_for_irc(a, w), w));
        let c = a + (b - a) * rng.unif();
        out.push(("edge", v_for_irc(c, w), w));
        let nrm = Vec2::new((b - a).y, -(b - a).x).normalize();
        for off in [1e-9, 1e-3, 0.3] {
            let c = a + (b - a) * rng.unif() + nrm * (off * r);
            out.push(("near_outside", v_for_irc(c, w), w));
        }
    }
    for s in [1.0 - 1e-9, 1.0 + 1e-9, 1.5, 6.0] {
        let w = sgn(rng);
        out.push(("switch", v_for_irc(dir(rng) * (POLYGON_KAPPA * r * s), w), w));
    }
    out
}

#[test]
fn agrees_with_brute_force() {
    let mut rng = TestRng(99);
    let mut worst = (0.0f64, "");
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        for (what, v, omega) in cases(&mut rng, &poly, reg.radius()) {
            let got = reg.friction_integrals(v, omega);
            let want = brute::polygon(&poly, v, omega);
            let e = err(&reg, got, want);
            assert!(e < 1e-12, "{}-gon, {what}: v {v:?} omega {omega}: {got:?} vs {want:?}, err {e:e}", poly.len());
            if e > worst.0 {
                worst = (e, what);
            }
        }
    }
    println!("polygon: worst error vs brute force {:.2e} ({})", worst.0, worst.1);
}

#[test]
fn pure_translation_is_eq_16() {
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        for v in [Vec2::new(0.3, -0.4), Vec2::new(-1e-300, 2e-300), Vec2::new(7e200, 1e200)] {
            let got = reg.friction_integrals(v, 0.0);
            let want = (v / v.x.abs().max(v.y.abs())).normalize() * reg.area();
            assert!((got.i1 - want).norm() <= 2e-16 * reg.area(), "{got:?} vs {want:?}");
            assert_eq!(got.i2, 0.0);
        }
    }
}

#[test]
fn rest_gives_zeros_and_nan_propagates() {
    let reg = PolygonRegion::new(&polygons()[0]);
    assert_eq!(reg.friction_integrals(Vec2::zeros(), 0.0), FrictionIntegrals::ZERO);
    let n = reg.friction_integrals(Vec2::new(f64::NAN, 0.0), 1.0);
    assert!(n.i1.x.is_nan() && n.i2.is_nan());
}

/// `I2 ≈ (omega/|v|) ∫ (p.vhat)^2 dA` as `omega -> 0`, with the sign of omega.
#[test]
fn small_omega_asymptotics() {
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let n = poly.len();
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            let k = cross(p, q);
            sxx += k * (p.x * p.x + p.x * q.x + q.x * q.x) / 12.0;
            syy += k * (p.y * p.y + p.y * q.y + q.y * q.y) / 12.0;
            sxy += k * (p.x * q.y + 2.0 * p.x * p.y + 2.0 * q.x * q.y + q.x * p.y) / 24.0;
        }
        for (t, eps) in [(0.3, 1e-9), (2.0, -1e-9), (4.0, 1e-300)] {
            let vh = Vec2::new(f64::cos(t), f64::sin(t));
            let v = vh * 2.0;
            let omega = eps * 2.0 / reg.radius();
            let got = reg.friction_integrals(v, omega);
            let m2 = vh.x * vh.x * sxx + 2.0 * vh.x * vh.y * sxy + vh.y * vh.y * syy;
            let want = omega / v.norm() * m2;
            assert!(((got.i2 - want) / want).abs() < 1e-7, "{got:?} vs {want}");
            assert_eq!(got.i2.signum(), omega.signum());
            assert!((got.i1 - vh * reg.area()).norm() < 1e-8 * reg.area());
        }
    }
}

#[test]
fn pure_rotation_of_centrally_symmetric_shapes() {
    let v = |x: f64, y: f64| Vec2::new(x, y);
    let hex: Vec<Vec2> = (0..6).map(|i| rotate(i as f64 * std::f64::consts::PI / 3.0, v(1.0, 0.0))).collect();
    for poly in [
        vec![v(-1.0, -0.5), v(1.0, -0.5), v(1.0, 0.5), v(-1.0, 0.5)],
        vec![v(-1.0, -0.5), v(0.5, -0.5), v(1.0, 0.5), v(-0.5, 0.5)],
        hex,
    ] {
        let reg = PolygonRegion::new(&poly);
        for omega in [1.0, -3.0] {
            let got = reg.friction_integrals(Vec2::zeros(), omega);
            assert!(got.i1.norm() < 1e-15 * reg.area(), "{got:?}");
            assert!(got.i2 * omega > 0.0);
        }
    }
}

/// Rotating the polygon and v together rotates I1 and leaves I2; mirroring
/// in the x axis (with omega -> -omega) mirrors I1 and flips I2.
#[test]
fn rotation_and_mirror_symmetry() {
    let mut rng = TestRng(5);
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for (_, v, omega) in cases(&mut rng, &poly, r) {
            let base = reg.friction_integrals(v, omega);
            let th = rng.range(-3.0, 3.0);
            let rp: Vec<Vec2> = poly.iter().map(|&p| rotate(th, p)).collect();
            let rr = PolygonRegion::new(&rp);
            let got = rr.friction_integrals(rotate(th, v), omega);
            let want = FrictionIntegrals { i1: rotate(th, base.i1), i2: base.i2 };
            assert!(diff(&reg, got, want) < 1e-13, "rotation: {got:?} vs {want:?}");
            let mp: Vec<Vec2> = poly.iter().rev().map(|p| Vec2::new(p.x, -p.y)).collect();
            let mr = PolygonRegion::new(&mp);
            let got = mr.friction_integrals(Vec2::new(v.x, -v.y), -omega);
            let want = FrictionIntegrals { i1: Vec2::new(base.i1.x, -base.i1.y), i2: -base.i2 };
            assert!(diff(&reg, got, want) < 1e-13, "mirror: {got:?} vs {want:?}");
        }
    }
}

#[test]
fn homogeneous_of_degree_zero() {
    let mut rng = TestRng(8);
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        for (_, v, omega) in cases(&mut rng, &poly, reg.radius()) {
            let base = reg.friction_integrals(v, omega);
            for s in [1e-250, 0.37, 3.0, 1e250] {
                let got = reg.friction_integrals(v * s, omega * s);
                assert!(diff(&reg, got, base) < 5e-14, "scale {s}: {got:?} vs {base:?}");
            }
        }
    }
}

/// Both branches agree at the switch radius (and on either side of it).
#[test]
fn switch_consistency() {
    let mut rng = TestRng(13);
    let mut worst: f64 = 0.0;
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for _ in 0..16 {
            let t = rng.range(0.0, 6.3);
            let k = POLYGON_KAPPA * rng.range(0.9, 1.1);
            let c = Vec2::new(t.cos(), t.sin()) * (k * r);
            let omega = if rng.unif() < 0.5 { 1.0 } else { -1.0 };
            let near = reg.about_irc(c, omega);
            let far = reg.far.far_field(v_for_irc(c, omega), omega);
            let d = diff(&reg, near, far);
            worst = worst.max(d);
            assert!(d < 1e-13, "{}-gon at |c| = {k} R: {near:?} vs {far:?}", poly.len());
        }
    }
    println!("polygon: worst switch mismatch {worst:.2e}");
}

/// Continuity through the singular placements: i.r.c. at a vertex, on an
/// edge, and on the edge's line outside it.
#[test]
fn irc_on_edge_line_and_vertex_is_continuous() {
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let (a, b) = (poly[0], poly[1]);
        let nrm = Vec2::new((b - a).y, -(b - a).x).normalize();
        for c in [a, a + (b - a) * 0.37, a + (b - a) * 1.3, a - (b - a) * 0.2] {
            let at = reg.friction_integrals(v_for_irc(c, 1.0), 1.0);
            for off in [1e-12, -1e-12] {
                let cc = c + nrm * (off * reg.radius());
                let near = reg.friction_integrals(v_for_irc(cc, 1.0), 1.0);
                assert!(diff(&reg, at, near) < 1e-10, "{at:?} vs {near:?}");
            }
        }
    }
}

#[test]
fn far_rule_size() {
    let reg = PolygonRegion::new(&polygons()[3]);
    let (ns, nu) = POLYGON_FAR_RULE;
    assert!(reg.far.len() <= polygons()[3].len() * ns * nu);
}
