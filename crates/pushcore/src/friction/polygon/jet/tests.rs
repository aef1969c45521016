//! The polygon jet against Richardson-extrapolated central differences of
//! `friction_integrals` (gradient) and of the jet's own gradient (Hessian),
//! plus the structural laws: homogeneity, symmetry, mirror and rotation,
//! continuity across the regime switch and through the boundary, and
//! relative accuracy as `omega -> 0`.
//!
//! Errors are measured in the scaled variables `(v, omega R)` and outputs
//! `(I1, I2 / R)`, relative to the largest entry:
//! `max |d X~| / max |X~|`, `X~_ij = X_ij / (sigma_i tau_j)`.

use super::*;
use crate::friction::brute::TestRng;
use crate::friction::polygon::tests::{polygons_from, v_for_irc, winding_inside};
use crate::friction::FrictionIntegrals;
use crate::{perp, rotate};
use nalgebra::{Matrix3, Vector3};

type V3 = Vector3<f64>;

/// Random convex and star-shaped polygons, a thin rectangle, an L shape, a comb.
fn polygons() -> Vec<Vec<Vec2>> {
    polygons_from(31, 8, 13)
}

fn boundary_distance(poly: &[Vec2], c: Vec2) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let ab = b - a;
            let t = ((c - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (a + ab * t - c).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Velocity cases (normalised so that `max(|v_x|, |v_y|, |omega| R) = 1`),
/// none with the i.r.c. on the boundary: inside, near inside and outside an
/// edge, outside, both sides of the switch, far, small ratios, translation,
/// rotation; `omega` of both signs.
fn cases(rng: &mut TestRng, poly: &[Vec2], r: f64) -> Vec<(&'static str, Vec2, f64)> {
    let mut out = Vec::new();
    let dir = |rng: &mut TestRng| {
        let t = rng.range(0.0, 2.0 * std::f64::consts::PI);
        Vec2::new(t.cos(), t.sin())
    };
    let sgn = |rng: &mut TestRng| if rng.unif() < 0.5 { -1.0 } else { 1.0 };
    out.push(("translation", dir(rng), 0.0));
    if boundary_distance(poly, Vec2::zeros()) > 1e-3 * r {
        out.push(("rotation", Vec2::zeros(), sgn(rng) / r));
    }
    for k in [-6.0, -4.0, -2.0, -1.0, -0.5] {
        let ratio = 10f64.powf(k + rng.unif() * 0.3);
        out.push(("ratio", dir(rng), sgn(rng) * ratio / r));
    }
    for _ in 0..2 {
        let c = loop {
            let c = Vec2::new(rng.range(-r, r), rng.range(-r, r));
            if winding_inside(poly, c) && boundary_distance(poly, c) > 1e-2 * r {
                break c;
            }
        };
        let w = sgn(rng);
        out.push(("inside", v_for_irc(c, w), w));
    }
    let n = poly.len();
    for _ in 0..2 {
        let i = (rng.next_u64() % n as u64) as usize;
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let nrm = Vec2::new((b - a).y, -(b - a).x).normalize();
        let w = sgn(rng);
        for off in [-1e-3, 1e-5, 1e-3, 0.3] {
            let c = a + (b - a) * rng.range(0.1, 0.9) + nrm * (off * r);
            if boundary_distance(poly, c) > 0.5 * off.abs() * r {
                out.push(("near_edge", v_for_irc(c, w), w));
            }
        }
        // On the edge's line, beyond a vertex.
        let c = a + (b - a) * 1.3;
        if boundary_distance(poly, c) > 1e-2 * r {
            out.push(("edge_line", v_for_irc(c, w), w));
        }
    }
    for s in [0.5, 0.9, 1.0 - 1e-9, 1.0 + 1e-9, 1.1, 2.0, 20.0] {
        let w = sgn(rng);
        out.push(("switch", v_for_irc(dir(rng) * (POLYGON_KAPPA * r * s), w), w));
    }
    out.into_iter()
        .map(|(what, v, w)| {
            let s = v.x.abs().max(v.y.abs()).max(w.abs() * r);
            (what, v / s, w / s)
        })
        .collect()
}

fn ivec(f: FrictionIntegrals) -> V3 {
    V3::new(f.i1.x, f.i1.y, f.i2)
}

fn split(q: V3) -> (Vec2, f64) {
    (Vec2::new(q.x, q.y), q.z)
}

/// Richardson-extrapolated central difference of `g` along `q_j` with step
/// `h tau_j^{-1}` (`tau = (1, 1, R)`): `(4 D(h/2) - D(h))/3`.
fn richardson<const N: usize>(g: &dyn Fn(V3) -> [f64; N], q: V3, j: usize, h: f64) -> [f64; N] {
    let d = |h: f64| {
        let mut e = V3::zeros();
        e[j] = h;
        let (p, m) = (g(q + e), g(q - e));
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = (p[i] - m[i]) / (2.0 * h);
        }
        out
    };
    let (d1, d2) = (d(h), d(0.5 * h));
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = (4.0 * d2[i] - d1[i]) / 3.0;
    }
    out
}

/// Step for the case (normalised `q`): 1e-3, or, when the i.r.c. is within
/// `R` of the boundary, small enough that the stencil moves it by at most
/// 1/40 of its distance from the boundary.
fn step(poly: &[Vec2], r: f64, v: Vec2, w: f64) -> [f64; 3] {
    let mut h: f64 = 1e-3;
    if w != 0.0 {
        let c = perp(v) / w;
        let dist = boundary_distance(poly, c);
        if dist < r {
            h = h.min(dist * (w.abs() * r) / (40.0 * (r + c.norm())));
        }
    }
    [h, h, h / r]
}

fn fd_grad(reg: &PolygonRegion, q: V3, h: [f64; 3]) -> Matrix3<f64> {
    let g = |q: V3| {
        let (v, w) = split(q);
        let x = ivec(reg.friction_integrals(v, w));
        [x.x, x.y, x.z]
    };
    let mut m = Matrix3::zeros();
    for j in 0..3 {
        let col = richardson(&g, q, j, h[j]);
        for i in 0..3 {
            m[(i, j)] = col[i];
        }
    }
    m
}

fn fd_hess(reg: &PolygonRegion, q: V3, h: [f64; 3]) -> [Matrix3<f64>; 3] {
    let g = |q: V3| {
        let (v, w) = split(q);
        let j = reg.friction_jet(v, w).grad;
        let mut out = [0.0; 9];
        out.copy_from_slice(j.as_slice());
        out
    };
    let mut t = [Matrix3::zeros(); 3];
    for k in 0..3 {
        let col = richardson(&g, q, k, h[k]);
        let m = Matrix3::from_column_slice(&col);
        for i in 0..3 {
            for j in 0..3 {
                t[i][(j, k)] = m[(i, j)];
            }
        }
    }
    t
}

fn scale(r: f64) -> [f64; 3] {
    [1.0, 1.0, r]
}

/// `max |got - want| / max |want|` in scaled variables.
fn rel_err2(got: &Matrix3<f64>, want: &Matrix3<f64>, r: f64) -> f64 {
    let s = scale(r);
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for i in 0..3 {
        for j in 0..3 {
            let f = 1.0 / (s[i] * s[j]);
            num = num.max(((got[(i, j)] - want[(i, j)]) * f).abs());
            den = den.max((want[(i, j)] * f).abs());
        }
    }
    num / den
}

fn rel_err3(got: &[Matrix3<f64>; 3], want: &[Matrix3<f64>; 3], r: f64) -> f64 {
    let s = scale(r);
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                let f = 1.0 / (s[i] * s[j] * s[k]);
                num = num.max(((got[i][(j, k)] - want[i][(j, k)]) * f).abs());
                den = den.max((want[i][(j, k)] * f).abs());
            }
        }
    }
    num / den
}

fn fmt_worst(w: &std::collections::BTreeMap<&str, f64>) -> String {
    w.iter().map(|(k, e)| format!("{k} {e:.1e}")).collect::<Vec<_>>().join(", ")
}

fn all_finite(j: &FrictionJet) -> bool {
    ivec(j.value).iter().all(|x| x.is_finite())
        && j.grad.iter().all(|x| x.is_finite())
        && j.hess.iter().all(|m| m.iter().all(|x| x.is_finite()))
}

#[test]
fn values_are_bitwise_friction_integrals() {
    let mut rng = TestRng(1);
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        for (_, v, w) in cases(&mut rng, &poly, reg.radius()) {
            for s in [1.0, 3.7e-5, 2.2e8] {
                let (v, w) = (v * s, w * s);
                let jet = reg.friction_jet(v, w);
                assert_eq!(jet.value, reg.friction_integrals(v, w));
                assert_eq!(jet.status, JetStatus::Smooth);
            }
        }
    }
}

#[test]
fn gradient_matches_finite_differences() {
    let mut rng = TestRng(2);
    let mut worst = std::collections::BTreeMap::<&str, f64>::new();
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for (what, v, w) in cases(&mut rng, &poly, r) {
            let q = V3::new(v.x, v.y, w);
            let jet = reg.friction_jet(v, w);
            let fd = fd_grad(&reg, q, step(&poly, r, v, w));
            let e = rel_err2(&jet.grad, &fd, r);
            assert!(e < 2e-8, "{}-gon {what} v {v:?} w {w}: err {e:e}\n{}\nvs FD\n{}", poly.len(), jet.grad, fd);
            let slot = worst.entry(what).or_insert(0.0);
            *slot = slot.max(e);
        }
    }
    println!("polygon jet: worst gradient error vs Richardson FD, by case: {}", fmt_worst(&worst));
}

#[test]
fn hessian_matches_finite_differences_of_gradient() {
    let mut rng = TestRng(3);
    let mut worst = std::collections::BTreeMap::<&str, f64>::new();
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for (what, v, w) in cases(&mut rng, &poly, r) {
            let q = V3::new(v.x, v.y, w);
            let jet = reg.friction_jet(v, w);
            let fd = fd_hess(&reg, q, step(&poly, r, v, w));
            let e = rel_err3(&jet.hess, &fd, r);
            assert!(e < 2e-8, "{}-gon {what} v {v:?} w {w}: err {e:e}\n{:?}\nvs FD\n{:?}", poly.len(), jet.hess, fd);
            let slot = worst.entry(what).or_insert(0.0);
            *slot = slot.max(e);
        }
    }
    println!("polygon jet: worst Hessian error vs Richardson FD of the gradient, by case: {}", fmt_worst(&worst));
}

/// Degree 0: `grad q = 0`, `hess[i] q = -grad` row `i`; scaling `q` by `s`
/// divides `grad` by `s` and `hess` by `s^2`; `grad` and `hess` are symmetric.
#[test]
fn homogeneity_and_symmetry_laws() {
    let mut rng = TestRng(4);
    let mut worst: f64 = 0.0;
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        let s3 = scale(r);
        for (what, v, w) in cases(&mut rng, &poly, r) {
            let q = V3::new(v.x, v.y, w);
            let jet = reg.friction_jet(v, w);
            let gmax = (0..9).map(|m| (jet.grad[(m / 3, m % 3)] / (s3[m / 3] * s3[m % 3])).abs()).fold(0.0, f64::max);
            let res = jet.grad * q;
            for i in 0..3 {
                let e = (res[i] / s3[i]).abs() / gmax;
                worst = worst.max(e);
                assert!(e < 1e-12, "{what}: grad q = {res:?}");
            }
            let hmax = (0..27)
                .map(|m| (jet.hess[m / 9][((m / 3) % 3, m % 3)] / (s3[m / 9] * s3[(m / 3) % 3] * s3[m % 3])).abs())
                .fold(0.0, f64::max);
            for i in 0..3 {
                let res = jet.hess[i] * q + jet.grad.row(i).transpose();
                for j in 0..3 {
                    let e = (res[j] / (s3[i] * s3[j])).abs() / hmax;
                    worst = worst.max(e);
                    assert!(e < 1e-12, "{what}: hess[{i}] q + grad[{i}] = {res:?}");
                }
            }
            assert_eq!(jet.grad, jet.grad.transpose());
            for i in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        assert_eq!(jet.hess[i][(j, k)], jet.hess[j][(i, k)]);
                        assert_eq!(jet.hess[i][(j, k)], jet.hess[k][(j, i)]);
                    }
                }
            }
            // Powers of two: the normalised input is bitwise the same.
            for s in [2f64.powi(-400), 0.125, 32.0, 2f64.powi(400)] {
                let js = reg.friction_jet(v * s, w * s);
                assert_eq!(js.grad * s, jet.grad, "{what} scale {s}");
                assert_eq!(js.hess.map(|m| m * (s * s)), jet.hess, "{what} scale {s}");
            }
            // Otherwise the inputs differ by rounding, amplified only near
            // the boundary (the Hessian varies like 1/dist there) and at
            // the switch (the branches differ by their truncation error).
            for s in [0.37, 5.0] {
                let js = reg.friction_jet(v * s, w * s);
                assert!(rel_err2(&(js.grad * s), &jet.grad, r) < 1e-12, "{what} scale {s}");
                assert!(rel_err3(&js.hess.map(|m| m * (s * s)), &jet.hess, r) < 1e-10, "{what} scale {s}");
            }
        }
    }
    println!("polygon jet: worst homogeneity residual {worst:.2e}");
}

/// Mirroring in the x axis (with `omega -> -omega`) is `S = diag(1, -1, -1)`
/// on both `q` and `I`: `grad' = S grad S`, `hess'_ijk = S_i S_j S_k hess_ijk`.
/// Rotating the polygon and `v` by `theta` rotates the v and I1 blocks.
#[test]
fn mirror_and_rotation_symmetry() {
    let mut rng = TestRng(5);
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        let mp: Vec<Vec2> = poly.iter().rev().map(|p| Vec2::new(p.x, -p.y)).collect();
        let mreg = PolygonRegion::new(&mp);
        let th = rng.range(-3.0, 3.0);
        let rp: Vec<Vec2> = poly.iter().map(|&p| rotate(th, p)).collect();
        let rreg = PolygonRegion::new(&rp);
        let (s, c) = th.sin_cos();
        let rot = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let sm = Matrix3::from_diagonal(&V3::new(1.0, -1.0, -1.0));
        for (what, v, w) in cases(&mut rng, &poly, r) {
            let base = reg.friction_jet(v, w);
            let m = mreg.friction_jet(Vec2::new(v.x, -v.y), -w);
            let e = rel_err2(&m.grad, &(sm * base.grad * sm), r);
            assert!(e < 1e-11, "mirror grad, {what}: {e:e}");
            let sg = [1.0, -1.0, -1.0];
            let want = [0, 1, 2].map(|i| Matrix3::from_fn(|j, k| sg[i] * sg[j] * sg[k] * base.hess[i][(j, k)]));
            let e = rel_err3(&m.hess, &want, r);
            assert!(e < 1e-10, "mirror hess, {what}: {e:e}");
            let rj = rreg.friction_jet(rotate(th, v), w);
            let e = rel_err2(&rj.grad, &(rot * base.grad * rot.transpose()), r);
            assert!(e < 1e-11, "rotation grad, {what}: {e:e}");
            // hess'_ijk = R_ia R_jb R_kc hess_abc.
            let mut want = [Matrix3::zeros(); 3];
            for i in 0..3 {
                for a in 0..3 {
                    want[i] += (rot * base.hess[a] * rot.transpose()) * rot[(i, a)];
                }
            }
            let e = rel_err3(&rj.hess, &want, r);
            assert!(e < 1e-10, "rotation hess, {what}: {e:e}");
        }
    }
}

/// The two branches at and around the switch radius, compared directly.
#[test]
fn continuity_across_the_switch() {
    let mut rng = TestRng(6);
    let (mut wg, mut wh): (f64, f64) = (0.0, 0.0);
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for _ in 0..12 {
            let t = rng.range(0.0, 6.3);
            let k = POLYGON_KAPPA * rng.range(0.9, 1.1);
            let c = Vec2::new(t.cos(), t.sin()) * (k * r);
            let w = if rng.unif() < 0.5 { 1.0 } else { -1.0 } / r;
            let v = v_for_irc(c, w);
            let s = v.x.abs().max(v.y.abs()).max(w.abs() * r);
            let (v, w) = (v / s, w / s);
            let (nj, nt, _) = reg.irc_jet(perp(v) / w, w);
            let (fj, ft) = reg.far.far_field_jet(v, w);
            let m = |a: &[[f64; 3]; 3]| Matrix3::from_fn(|i, j| a[i][j]);
            let t3 = |a: &crate::friction::jet::Tensor3| [0, 1, 2].map(|i| Matrix3::from_fn(|j, k| a[i][j][k]));
            let (eg, eh) = (rel_err2(&m(&fj), &m(&nj), r), rel_err3(&t3(&ft), &t3(&nt), r));
            wg = wg.max(eg);
            wh = wh.max(eh);
            assert!(eg < 1e-11 && eh < 1e-10, "{}-gon at |c| = {k} R: grad {eg:e}, hess {eh:e}", poly.len());
        }
        // Through the public switch itself.
        let c = Vec2::new(0.6, 0.8) * (POLYGON_KAPPA * r);
        let (a, b) = (
            reg.friction_jet(v_for_irc(c * (1.0 - 1e-12), 1.0), 1.0),
            reg.friction_jet(v_for_irc(c * (1.0 + 1e-12), 1.0), 1.0),
        );
        assert!(rel_err2(&a.grad, &b.grad, r) < 1e-11 && rel_err3(&a.hess, &b.hess, r) < 1e-10);
    }
    println!("polygon jet: worst switch mismatch, gradient {wg:.2e}, Hessian {wh:.2e}");
}

/// As `omega -> 0` the entries with one omega index are `O(omega)`:
/// `dI1/domega = omega d^2I1/domega^2 + O(omega^2)`, and
/// `d^2 I1/dv domega / omega` tends to a limit; both stay relatively
/// accurate down to `omega R/|v| = 1e-12`. At `omega = 0` the jet is the
/// exact polynomial one: `dI1/dv = A (I - vhat vhat^T)/|v|`,
/// `dI2/domega = ∫ (p.vhat)^2 / |v|`.
#[test]
fn small_omega_keeps_relative_accuracy() {
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        let n = poly.len();
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            let k = cross(p, q);
            sxx += k * (p.x * p.x + p.x * q.x + q.x * q.x) / 12.0;
            syy += k * (p.y * p.y + p.y * q.y + q.y * q.y) / 12.0;
            sxy += k * (p.x * q.y + 2.0 * p.x * p.y + 2.0 * q.x * q.y + q.x * p.y) / 24.0;
        }
        for th in [0.3, 2.0, 4.0] {
            let vh = Vec2::new(f64::cos(th), f64::sin(th));
            let v = vh * 0.8;
            let j0 = reg.friction_jet(v, 0.0);
            let t0 = perp(vh);
            let a = reg.area();
            for i in 0..2 {
                for j in 0..2 {
                    let want = a * t0[i] * t0[j] / v.norm();
                    assert!((j0.grad[(i, j)] - want).abs() < 1e-14 * a, "{} vs {want}", j0.grad[(i, j)]);
                }
                assert_eq!(j0.grad[(i, 2)], 0.0);
                assert_eq!(j0.hess[i][(0, 2)], 0.0);
                assert_eq!(j0.hess[i][(1, 2)], 0.0);
            }
            let m2 = vh.x * vh.x * sxx + 2.0 * vh.x * vh.y * sxy + vh.y * vh.y * syy;
            assert!((j0.grad[(2, 2)] - m2 / v.norm()).abs() < 1e-14 * m2, "{} vs {}", j0.grad[(2, 2)], m2 / v.norm());
            let mut prev: Option<(f64, [f64; 3])> = None;
            for eps in [1e-6, 1e-9, 1e-12] {
                let w = eps * v.norm() / r;
                let jet = reg.friction_jet(v, w);
                for i in 0..2 {
                    let want = w * jet.hess[i][(2, 2)];
                    let got = jet.grad[(i, 2)];
                    assert!(((got - want) / want).abs() < 10.0 * eps + 1e-12, "eps {eps}: dI1/domega {got} vs {want}");
                    assert_eq!(got, jet.grad[(2, i)]);
                }
                let ratio = [jet.hess[0][(0, 2)] / w, jet.hess[0][(1, 2)] / w, jet.hess[1][(1, 2)] / w];
                if let Some((pe, p)) = prev {
                    let scale = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    for m in 0..3 {
                        // Changes by O(omega R/|v|) relative, from the previous eps.
                        let e = (ratio[m] - p[m]).abs() / scale;
                        assert!(e < 10.0 * pe + 1e-11, "eps {eps}: {ratio:?} vs {p:?}");
                    }
                }
                prev = Some((eps, ratio));
            }
        }
    }
}

/// The i.r.c. on an edge or at a vertex: flagged, finite, and the gradient
/// continuous with its values just off the boundary on both sides.
#[test]
fn irc_on_boundary_is_flagged_finite_and_continuous() {
    let mut worst: f64 = 0.0;
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        let n = poly.len();
        let normal = |i: usize| {
            let (a, b) = (poly[i % n], poly[(i + 1) % n]);
            Vec2::new((b - a).y, -(b - a).x).normalize()
        };
        for i in [0, n / 2] {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            // Off a vertex along the bisector of the two normals, off an
            // edge along its normal: transverse to the boundary.
            let bisector = (normal(i + n - 1) + normal(i)).normalize();
            for (c, nrm) in [(a, bisector), (a + (b - a) * 0.37, normal(i))] {
                for w in [1.0 / r, -2.0 / r] {
                    let at = reg.friction_jet(v_for_irc(c, w), w);
                    assert_eq!(at.status, JetStatus::IrcOnBoundary);
                    assert!(all_finite(&at), "{at:?}");
                    for off in [1e-9, -1e-9] {
                        let near = reg.friction_jet(v_for_irc(c + nrm * (off * r), w), w);
                        assert_eq!(near.status, JetStatus::Smooth);
                        let e = rel_err2(&near.grad, &at.grad, r);
                        worst = worst.max(e);
                        assert!(e < 1e-7, "{e:e}: {}\nvs\n{}", near.grad, at.grad);
                    }
                }
            }
        }
    }
    println!("polygon jet: worst gradient jump through the boundary (offset 1e-9 R) {worst:.2e}");
}

/// Exact zeros: the i.r.c. exactly at a vertex and exactly on an edge of a
/// rectangle (`d = 0` in floating point) stay finite and flagged.
#[test]
fn irc_exactly_on_vertex_or_edge_is_finite() {
    let v = |x: f64, y: f64| Vec2::new(x, y);
    let reg = PolygonRegion::new(&[v(-0.6, -0.8), v(0.6, -0.8), v(0.6, 0.8), v(-0.6, 0.8)]);
    for c in [v(0.6, 0.8), v(0.6, 0.0), v(0.0, -0.8), v(-0.6, 0.8)] {
        for w in [1.0, -1.0] {
            let jet = reg.friction_jet(v_for_irc(c, w), w);
            assert_eq!(jet.status, JetStatus::IrcOnBoundary);
            assert!(all_finite(&jet), "{jet:?}");
            let big = jet.hess.iter().flat_map(|m| m.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(big < 1e4, "{big}");
            let off = reg.friction_jet(v_for_irc(c * (1.0 + 1e-9), w), w);
            assert!(rel_err2(&off.grad, &jet.grad, 1.0) < 1e-7);
        }
    }
}

/// Pure translation: the moment formulas give the far rule's jet at
/// `omega = 0` (the rule is exact there), and the limit `omega -> 0`.
#[test]
fn translation_jet_is_the_far_rule_at_zero_omega() {
    let mut rng = TestRng(7);
    for poly in polygons() {
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for _ in 0..4 {
            let t = rng.range(0.0, 6.3);
            let v = Vec2::new(t.cos(), t.sin());
            let v = v / v.x.abs().max(v.y.abs());
            let jet = reg.friction_jet(v, 0.0);
            let (jac, tens) = reg.far.far_field_jet(v, 0.0);
            let m = Matrix3::from_fn(|i, j| jac[i][j]);
            let t3 = [0, 1, 2].map(|i| Matrix3::from_fn(|j, k| tens[i][j][k]));
            assert!(rel_err2(&jet.grad, &m, r) < 1e-14, "{}\nvs\n{m}", jet.grad);
            assert!(rel_err3(&jet.hess, &t3, r) < 1e-14, "{:?}\nvs\n{t3:?}", jet.hess);
            let tiny = reg.friction_jet(v, 1e-13 / r);
            assert!(rel_err2(&tiny.grad, &jet.grad, r) < 1e-12 && rel_err3(&tiny.hess, &jet.hess, r) < 1e-12);
        }
    }
}

#[test]
fn rest_and_non_finite() {
    let reg = PolygonRegion::new(&polygons()[0]);
    let rest = reg.friction_jet(Vec2::zeros(), 0.0);
    assert_eq!(rest.status, JetStatus::Rest);
    assert_eq!(rest.value, FrictionIntegrals::ZERO);
    assert!(rest.grad.iter().all(|&x| x == 0.0));
    let nan = reg.friction_jet(Vec2::new(f64::NAN, 0.0), 1.0);
    assert_eq!(nan.status, JetStatus::NonFinite);
    assert!(nan.value.i2.is_nan() && nan.grad[(0, 0)].is_nan() && nan.hess[2][(2, 2)].is_nan());
}
