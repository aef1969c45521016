use super::super::brute::{self, TestRng};
use super::*;
use crate::rotate;

/// `|dI1|/A + |dI2|/(A R)`.
fn err(e: &EllipseRegion, got: FrictionIntegrals, want: [f64; 3]) -> f64 {
    let a = e.area();
    ((got.i1.x - want[0]).powi(2) + (got.i1.y - want[1]).powi(2)).sqrt() / a + (got.i2 - want[2]).abs() / (a * e.radius)
}

fn diff(e: &EllipseRegion, x: FrictionIntegrals, y: FrictionIntegrals) -> f64 {
    err(e, x, [y.i1.x, y.i1.y, y.i2])
}

fn v_for_irc(c: Vec2, omega: f64) -> Vec2 {
    Vec2::new(omega * c.y, -omega * c.x)
}

const SHAPES: [(f64, f64); 5] = [(1.0, 1.0), (2.0, 1.0), (1.0, 3.0), (5.0, 0.5), (0.02, 0.05)];

/// Velocity cases: ratio sweep, pure motions, i.r.c. inside, on and near
/// the boundary (relative offsets down to 1e-12), outside, at the switch.
fn cases(rng: &mut TestRng, a: f64, b: f64) -> Vec<(String, Vec2, f64)> {
    let r = a.max(b);
    let sgn = |rng: &mut TestRng| if rng.unif() < 0.5 { -1.0 } else { 1.0 };
    let dir = |rng: &mut TestRng| {
        let t = rng.range(0.0, 2.0 * std::f64::consts::PI);
        Vec2::new(t.cos(), t.sin())
    };
    let mut out =
        vec![("translation".to_string(), dir(rng) * 0.3, 0.0), ("rotation".to_string(), Vec2::zeros(), 2.0 * sgn(rng))];
    for k in -12..=4 {
        let ratio = 10f64.powf(k as f64 + rng.unif());
        out.push((format!("ratio {ratio:.1e}"), dir(rng), sgn(rng) * ratio / r));
    }
    for rw in [0.2, 0.7, 0.99, 1.0 - 1e-6, 1.0 - 1e-12, 1.0, 1.0 + 1e-12, 1.0 + 1e-6, 1.01, 1.5, 3.0] {
        for _ in 0..2 {
            let t = rng.range(0.0, 2.0 * std::f64::consts::PI);
            let c = Vec2::new(a * rw * t.cos(), b * rw * t.sin());
            let w = sgn(rng) * rng.range(0.2, 2.0);
            out.push((format!("|w_c| {rw}"), v_for_irc(c, w), w));
        }
    }
    for s in [1.0 - 1e-9, 1.0 + 1e-9, 6.0] {
        let w = sgn(rng);
        out.push((format!("switch x{s}"), v_for_irc(dir(rng) * (ELLIPSE_KAPPA * r * s), w), w));
    }
    out
}

#[test]
fn agrees_with_brute_force() {
    let mut rng = TestRng(17);
    let mut worst = (0.0f64, String::new());
    for (a, b) in SHAPES {
        let reg = EllipseRegion::new(a, b);
        for (what, v, omega) in cases(&mut rng, a, b) {
            let got = reg.friction_integrals(v, omega);
            let want = brute::ellipse(a, b, v, omega);
            let e = err(&reg, got, want);
            assert!(e < 1e-10, "{a}x{b}, {what}: v {v:?} omega {omega}: {got:?} vs {want:?}, err {e:e}");
            if e > worst.0 {
                worst = (e, format!("{a}x{b} {what}"));
            }
        }
    }
    println!("ellipse: worst error vs brute force {:.2e} ({})", worst.0, worst.1);
}

#[test]
fn circle_rotating_about_its_centre() {
    for a in [1.0, 0.3] {
        let reg = EllipseRegion::new(a, a);
        for omega in [1.0, -0.5] {
            let got = reg.friction_integrals(Vec2::zeros(), omega);
            let want = omega.signum() * 2.0 * std::f64::consts::PI * a * a * a / 3.0;
            assert!(got.i1.norm() < 1e-15 * reg.area());
            assert!(((got.i2 - want) / want).abs() < 1e-14, "{got:?} vs {want}");
        }
    }
}

#[test]
fn pure_translation_is_eq_16() {
    for (a, b) in SHAPES {
        let reg = EllipseRegion::new(a, b);
        let v = Vec2::new(-0.3, 0.8);
        let got = reg.friction_integrals(v, 0.0);
        assert!((got.i1 - v.normalize() * reg.area()).norm() <= 2e-16 * reg.area());
        assert_eq!(got.i2, 0.0);
    }
    assert_eq!(EllipseRegion::new(1.0, 2.0).friction_integrals(Vec2::zeros(), 0.0), FrictionIntegrals::ZERO);
}

/// `I2 ≈ (omega/|v|) ∫ (p.vhat)^2 dA = (omega/|v|) pi a b (a^2 vhat_x^2 + b^2 vhat_y^2)/4`.
#[test]
fn small_omega_asymptotics() {
    for (a, b) in SHAPES {
        let reg = EllipseRegion::new(a, b);
        for (t, eps) in [(0.3, 1e-9), (2.0, -1e-9), (4.0, 1e-300)] {
            let vh = Vec2::new(f64::cos(t), f64::sin(t));
            let v = vh * 0.5;
            let omega = eps * 0.5 / reg.radius;
            let got = reg.friction_integrals(v, omega);
            let m2 = std::f64::consts::PI * a * b * (a * a * vh.x * vh.x + b * b * vh.y * vh.y) / 4.0;
            let want = omega / v.norm() * m2;
            assert!(((got.i2 - want) / want).abs() < 1e-7, "{got:?} vs {want}");
            assert_eq!(got.i2.signum(), omega.signum());
        }
    }
}

/// Mirror symmetries of the ellipse, the quarter turn `(a, b) -> (b, a)`,
/// and homogeneity in `(v, omega)`.
#[test]
fn symmetries_and_homogeneity() {
    let mut rng = TestRng(23);
    for (a, b) in SHAPES {
        let reg = EllipseRegion::new(a, b);
        let turned = EllipseRegion::new(b, a);
        let q = std::f64::consts::FRAC_PI_2;
        for (what, v, omega) in cases(&mut rng, a, b) {
            let base = reg.friction_integrals(v, omega);
            let got = reg.friction_integrals(Vec2::new(v.x, -v.y), -omega);
            let want = FrictionIntegrals { i1: Vec2::new(base.i1.x, -base.i1.y), i2: -base.i2 };
            assert!(diff(&reg, got, want) < 1e-13, "{what}: mirror y: {got:?} vs {want:?}");
            let got = reg.friction_integrals(Vec2::new(-v.x, v.y), -omega);
            let want = FrictionIntegrals { i1: Vec2::new(-base.i1.x, base.i1.y), i2: -base.i2 };
            assert!(diff(&reg, got, want) < 1e-13, "{what}: mirror x: {got:?} vs {want:?}");
            let got = turned.friction_integrals(rotate(q, v), omega);
            let want = FrictionIntegrals { i1: rotate(q, base.i1), i2: base.i2 };
            assert!(diff(&reg, got, want) < 1e-13, "{what}: quarter turn: {got:?} vs {want:?}");
            for s in [1e-250, 0.37, 1e250] {
                let got = reg.friction_integrals(v * s, omega * s);
                assert!(diff(&reg, got, base) < 1e-13, "{what}: scale {s}: {got:?} vs {base:?}");
            }
        }
    }
}

#[test]
fn switch_consistency() {
    let mut rng = TestRng(29);
    let mut worst: f64 = 0.0;
    for (a, b) in SHAPES {
        let reg = EllipseRegion::new(a, b);
        for _ in 0..12 {
            let t = rng.range(0.0, 6.3);
            let k = ELLIPSE_KAPPA * rng.range(0.9, 1.1);
            let c = Vec2::new(t.cos(), t.sin()) * (k * reg.radius);
            let omega = if rng.unif() < 0.5 { 1.0 } else { -1.0 };
            let near = reg.about_irc(c, omega);
            let far = reg.far.far_field(v_for_irc(c, omega), omega);
            let d = diff(&reg, near, far);
            worst = worst.max(d);
            assert!(d < 1e-13, "{a}x{b} at |c| = {k} R: {near:?} vs {far:?}");
        }
    }
    println!("ellipse: worst switch mismatch {worst:.2e}");
}
