//! Test-only brute-force references, written independently of the
//! production formulas: raw integrand `vhat_p = v_p/|v_p|` evaluated from
//! `(v, omega)` at every node, a different decomposition of the region
//! (ear clipping; polar about the i.r.c. in body coordinates for ellipses)
//! and deep adaptive subdivision.

use super::quadrature::gauss_legendre_01;
use crate::{cross, perp, Vec2};

pub type V3 = [f64; 3];

/// A small deterministic generator (splitmix64).
pub struct TestRng(pub u64);

impl TestRng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn unif(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unif()
    }
}

/// Raw integrand `[vhat_p, p x vhat_p]` at `p`.
pub fn integrand(p: Vec2, v: Vec2, omega: f64) -> V3 {
    let vp = v + perp(p) * omega;
    let n = vp.norm();
    if n == 0.0 {
        return [0.0; 3];
    }
    let h = vp / n;
    [h.x, h.y, cross(p, h)]
}

fn add(a: &mut V3, b: V3, w: f64) {
    for k in 0..3 {
        a[k] += w * b[k];
    }
}

/// Recursive adaptive Gauss-Legendre on `[a, b]` (whole versus halves).
pub fn adapt(f: &dyn Fn(f64) -> V3, a: f64, b: f64, tol: f64, gl: &[(f64, f64)]) -> V3 {
    fn rule(f: &dyn Fn(f64) -> V3, a: f64, b: f64, gl: &[(f64, f64)]) -> V3 {
        let mut s = [0.0; 3];
        for &(x, w) in gl {
            add(&mut s, f(a + (b - a) * x), w * (b - a));
        }
        s
    }
    fn rec(f: &dyn Fn(f64) -> V3, a: f64, b: f64, whole: V3, tol: f64, gl: &[(f64, f64)], depth: u32) -> V3 {
        let m = 0.5 * (a + b);
        let l = rule(f, a, m, gl);
        let r = rule(f, m, b, gl);
        let err: f64 = (0..3).map(|k| (l[k] + r[k] - whole[k]).abs()).sum();
        let size: f64 = (0..3).map(|k| l[k].abs() + r[k].abs()).sum();
        if err.is_nan() || err <= tol || err <= 1e-12 * size || depth >= 40 || !(m > a && m < b) {
            return [l[0] + r[0], l[1] + r[1], l[2] + r[2]];
        }
        let l = rec(f, a, m, l, (0.5 * tol).max(1e-300), gl, depth + 1);
        let r = rec(f, m, b, r, (0.5 * tol).max(1e-300), gl, depth + 1);
        [l[0] + r[0], l[1] + r[1], l[2] + r[2]]
    }
    let whole = rule(f, a, b, gl);
    rec(f, a, b, whole, tol, gl, 0)
}

/// Ear-clipping triangulation of a simple counter-clockwise polygon.
pub fn ear_clip(poly: &[Vec2]) -> Vec<[Vec2; 3]> {
    let mut idx: Vec<usize> = (0..poly.len()).collect();
    let mut tris = Vec::new();
    let inside = |p: Vec2, a: Vec2, b: Vec2, c: Vec2| {
        cross(b - a, p - a) >= 0.0 && cross(c - b, p - b) >= 0.0 && cross(a - c, p - c) >= 0.0
    };
    while idx.len() > 3 {
        let n = idx.len();
        let mut clipped = false;
        for i in 0..n {
            let (ia, ib, ic) = (idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]);
            let (a, b, c) = (poly[ia], poly[ib], poly[ic]);
            if cross(b - a, c - b) <= 0.0 {
                continue; // reflex or flat
            }
            let blocked = idx.iter().any(|&j| j != ia && j != ib && j != ic && inside(poly[j], a, b, c));
            if !blocked {
                tris.push([a, b, c]);
                idx.remove(i);
                clipped = true;
                break;
            }
        }
        assert!(clipped, "ear clipping failed");
    }
    tris.push([poly[idx[0]], poly[idx[1]], poly[idx[2]]]);
    tris
}

fn dist_point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (a + ab * t - p).norm()
}

/// Signed triangle `(c, x, y)` with the Duffy collapse at `c`: smooth in the
/// radial variable, adaptive along the edge.
fn tri_at_point(c: Vec2, x: Vec2, y: Vec2, v: Vec2, omega: f64, tol: f64) -> V3 {
    let (xp, yp) = (x - c, y - c);
    let jac = cross(xp, yp);
    if jac == 0.0 {
        return [0.0; 3];
    }
    let gs = gauss_legendre_01(24);
    let gu = gauss_legendre_01(16);
    let g = |u: f64| {
        let q = xp + (yp - xp) * u;
        let mut s = [0.0; 3];
        for &(sn, w) in &gs {
            add(&mut s, integrand(c + q * sn, v, omega), w * sn * jac);
        }
        s
    };
    // Break at the foot of the perpendicular from c.
    let ustar = (-xp.dot(&(yp - xp)) / (yp - xp).norm_squared()).clamp(0.0, 1.0);
    let mut out = [0.0; 3];
    for (a, b) in [(0.0, ustar), (ustar, 1.0)] {
        if b > a {
            add(&mut out, adapt(&g, a, b, tol, &gu), 1.0);
        }
    }
    out
}

/// Plain Duffy Gauss on a triangle (for a far singularity).
fn tri_plain(t: &[Vec2; 3], v: Vec2, omega: f64) -> V3 {
    let g = gauss_legendre_01(28);
    let (a, b, c) = (t[0], t[1], t[2]);
    let jac = cross(b - a, c - a);
    let mut s = [0.0; 3];
    for &(sn, ws) in &g {
        for &(u, wu) in &g {
            let p = a + ((b - a) + (c - b) * u) * sn;
            add(&mut s, integrand(p, v, omega), ws * wu * sn * jac);
        }
    }
    s
}

/// Brute-force `[I1x, I1y, I2]` over a simple CCW polygon: ear clipping,
/// then each triangle split at the i.r.c. when it contains it or nearly so,
/// subdivided 4-fold while the i.r.c. is near, plain Duffy Gauss when far.
pub fn polygon(poly: &[Vec2], v: Vec2, omega: f64) -> V3 {
    let r = poly.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let tol = 1e-15 * r * r;
    let c = if omega != 0.0 { Some(Vec2::new(-v.y / omega, v.x / omega)) } else { None };
    let mut out = [0.0; 3];
    for t in ear_clip(poly) {
        add(&mut out, tri_rec(&t, c, v, omega, tol, 0), 1.0);
    }
    out
}

fn tri_rec(t: &[Vec2; 3], c: Option<Vec2>, v: Vec2, omega: f64, tol: f64, depth: u32) -> V3 {
    let Some(c) = c else { return tri_plain(t, v, omega) };
    let diam = (t[0] - t[1]).norm().max((t[1] - t[2]).norm()).max((t[2] - t[0]).norm());
    let inside = (0..3).all(|i| cross(t[(i + 1) % 3] - t[i], c - t[i]) >= 0.0);
    let dist = (0..3).map(|i| dist_point_segment(c, t[i], t[(i + 1) % 3])).fold(f64::INFINITY, f64::min);
    let mut out = [0.0; 3];
    if inside || dist < 0.25 * diam || (dist < 1.5 * diam && depth >= 40) {
        for i in 0..3 {
            add(&mut out, tri_at_point(c, t[i], t[(i + 1) % 3], v, omega, tol), 1.0);
        }
    } else if dist < 1.5 * diam {
        let m = [(t[0] + t[1]) * 0.5, (t[1] + t[2]) * 0.5, (t[2] + t[0]) * 0.5];
        for sub in [[t[0], m[0], m[2]], [m[0], t[1], m[1]], [m[2], m[1], t[2]], [m[0], m[1], m[2]]] {
            add(&mut out, tri_rec(&sub, Some(c), v, omega, 0.25 * tol, depth + 1), 1.0);
        }
    } else {
        out = tri_plain(t, v, omega);
    }
    out
}

/// Brute-force `[I1x, I1y, I2]` over the ellipse `(a cos t, b sin t)`, by
/// polar coordinates in body space: about the centroid when the i.r.c. is
/// far, about the i.r.c. otherwise (over its cone of tangents when outside).
pub fn ellipse(a: f64, b: f64, v: Vec2, omega: f64) -> V3 {
    let r = a.max(b);
    let tol = 1e-15 * r * r;
    let gr = gauss_legendre_01(24);
    let gphi = gauss_legendre_01(12);
    let two_pi = 2.0 * std::f64::consts::PI;
    let c = Vec2::new(-v.y / omega, v.x / omega);
    let level = |p: Vec2| (p.x / a).powi(2) + (p.y / b).powi(2) - 1.0;
    if omega == 0.0 || c.norm() > 2.5 * r {
        let f = |phi: f64| {
            let (s, co) = phi.sin_cos();
            let rb = 1.0 / ((co / a).powi(2) + (s / b).powi(2)).sqrt();
            let mut out = [0.0; 3];
            for &(x, w) in &gr {
                let rho = rb * x;
                add(&mut out, integrand(Vec2::new(co, s) * rho, v, omega), w * rb * rho);
            }
            out
        };
        let mut out = [0.0; 3];
        for k in 0..8 {
            let (lo, hi) = (two_pi * k as f64 / 8.0, two_pi * (k + 1) as f64 / 8.0);
            add(&mut out, adapt(&f, lo, hi, tol / 8.0, &gphi), 1.0);
        }
        return out;
    }
    // Chord of the ray c + rho e with the ellipse: A rho^2 + 2 B rho + C = 0.
    let chord = |e: Vec2| {
        let qa = (e.x / a).powi(2) + (e.y / b).powi(2);
        let qb = c.x * e.x / (a * a) + c.y * e.y / (b * b);
        let qc = level(c);
        let disc = (qb * qb - qa * qc).max(0.0).sqrt();
        // Roots (-B -+ disc)/A, computed stably.
        let big = if qb > 0.0 { -(qb + disc) } else { -qb + disc };
        let (r1, r2) = if big == 0.0 { (0.0, 0.0) } else { (big / qa, qc / big) };
        (r1.min(r2), r1.max(r2))
    };
    let ray = |e: Vec2, r1: f64, r2: f64| {
        let mut out = [0.0; 3];
        for &(x, w) in &gr[..] {
            let rho = r1 + (r2 - r1) * x;
            add(&mut out, integrand(c + e * rho, v, omega), w * (r2 - r1) * rho);
        }
        out
    };
    if level(c) <= 0.0 {
        let f = |phi: f64| {
            let e = Vec2::new(phi.cos(), phi.sin());
            let (_, r2) = chord(e);
            ray(e, 0.0, r2.max(0.0))
        };
        // Break at the boundary tangent through the nearest image point,
        // where the chord has a near-kink when c is close to the boundary.
        let wc = Vec2::new(c.x / a, c.y / b);
        let tdir = if wc.norm() > 0.0 {
            let t = perp(wc);
            Vec2::new(a * t.x, b * t.y)
        } else {
            Vec2::new(1.0, 0.0)
        };
        let base = tdir.y.atan2(tdir.x);
        let mut out = [0.0; 3];
        for k in 0..8 {
            let (lo, hi) = (base + two_pi * k as f64 / 8.0, base + two_pi * (k + 1) as f64 / 8.0);
            add(&mut out, adapt(&f, lo, hi, tol / 8.0, &gphi), 1.0);
        }
        out
    } else {
        // Tangent points in the unit-disk image w = M^-1 p, mapped back.
        let wc = Vec2::new(c.x / a, c.y / b);
        let rw2 = wc.norm_squared();
        let h = (rw2 - 1.0).sqrt();
        let t1 = (wc - perp(wc) * h) / rw2;
        let t2 = (wc + perp(wc) * h) / rw2;
        let d1 = Vec2::new(a * t1.x, b * t1.y) - c;
        let d2 = Vec2::new(a * t2.x, b * t2.y) - c;
        let (a1, a2) = (d1.y.atan2(d1.x), d2.y.atan2(d2.x));
        let mut span = a2 - a1;
        while span > std::f64::consts::PI {
            span -= two_pi;
        }
        while span < -std::f64::consts::PI {
            span += two_pi;
        }
        let base = if span < 0.0 { a2 } else { a1 };
        let span = span.abs();
        // phi = base + span (1 - cos tau)/2 removes the square-root end points.
        let f = |tau: f64| {
            let phi = base + span * 0.5 * (1.0 - tau.cos());
            let jac = span * 0.5 * tau.sin();
            let e = Vec2::new(phi.cos(), phi.sin());
            let (r1, r2) = chord(e);
            let mut o = ray(e, r1.max(0.0), r2.max(0.0));
            for x in o.iter_mut() {
                *x *= jac;
            }
            o
        };
        let pi = std::f64::consts::PI;
        let mut out = [0.0; 3];
        for k in 0..8 {
            add(&mut out, adapt(&f, pi * k as f64 / 8.0, pi * (k + 1) as f64 / 8.0, tol / 8.0, &gphi), 1.0);
        }
        out
    }
}
