use super::super::brute::{self, Rng};
use super::*;

fn err(e: &EllipseRegion, got: FrictionIntegrals, want: [f64; 3]) -> f64 {
    let a = e.area();
    ((got.i1.x - want[0]).powi(2) + (got.i1.y - want[1]).powi(2)).sqrt() / a + (got.i2 - want[2]).abs() / (a * e.radius)
}

fn v_for_irc(c: Vec2, omega: f64) -> Vec2 {
    Vec2::new(omega * c.y, -omega * c.x)
}

#[test]
fn explore() {
    let mut rng = Rng(3);
    for &(a, b) in &[(1.0, 1.0), (2.0, 1.0), (1.0, 3.0), (5.0, 0.5)] {
        let reg = EllipseRegion::new(a, b);
        let mut worst_near: f64 = 0.0;
        for &rw in &[0.0, 0.3, 0.9, 0.999, 1.0 - 1e-6, 1.0 - 1e-10, 1.0, 1.0 + 1e-10, 1.0 + 1e-6, 1.001, 1.1, 2.0] {
            for _ in 0..3 {
                let t = rng.range(0.0, 6.3);
                let c = Vec2::new(a * rw * t.cos(), b * rw * t.sin());
                let omega = if rng.unif() < 0.5 { 1.0 } else { -1.0 };
                let v = v_for_irc(c, omega);
                println!("start {a}x{b} rw {rw} t {t}");
                let t0 = std::time::Instant::now();
                let want = brute::ellipse(a, b, v, omega);
                let tb = t0.elapsed();
                let t0 = std::time::Instant::now();
                let e = err(&reg, reg.about_irc(c, omega.signum()), want);
                let tm = t0.elapsed();
                worst_near = worst_near.max(e);
                println!("{a}x{b} rw {rw} near {e:.2e} t {t} brute {tb:?} method {tm:?}");
            }
        }
        for &k in &[2.0, 3.0, 4.0, 5.0, 6.0] {
            let mut wn: f64 = 0.0;
            let mut wf: f64 = 0.0;
            for j in 0..4 {
                let t = if j == 0 { 0.0 } else if j == 1 { 1.5707963 } else { rng.range(0.0, 6.3) };
                let c = Vec2::new(t.cos(), t.sin()) * (k * reg.radius);
                let v = v_for_irc(c, 1.0);
                println!("kstart {a}x{b} k {k} t {t}");
                let want = brute::ellipse(a, b, v, 1.0);
                wn = wn.max(err(&reg, reg.about_irc(c, 1.0), want));
                wf = wf.max(err(&reg, reg.far.far_field(v, 1.0), want));
            }
            println!("{a}x{b} k {k} near {wn:.2e} far {wf:.2e}");
        }
        println!("{a}x{b} worst near {worst_near:.2e}");
    }
}

#[test]
fn explore_case() {
    for &(a, b, rw, t) in &[(1.0, 3.0, 2.0, 0.1125646030074334), (1.0, 3.0, 1.0 - 1e-10, 0.8949374562788295), (1.0, 1.0, 1.0 + 1e-6, 0.3), (1.0, 3.0, 1.0 - 1e-10, 0.3), (1.0, 3.0, 1.0 - 1e-10, 1.3), (1.0, 3.0, 1.0 - 1e-10, 2.3), (5.0, 0.5, 0.5, 0.3)] {
        let reg = EllipseRegion::new(a, b);
        let c = Vec2::new(a * rw * f64::cos(t), b * rw * f64::sin(t));
        let v = v_for_irc(c, 1.0);
        let t0 = std::time::Instant::now();
        let want = brute::ellipse(a, b, v, 1.0);
        let tb = t0.elapsed();
        for tol in [1e-12, 1e-14, 1e-16] {
            let got = reg.about_irc_tol(c, 1.0, tol);
            println!("{a}x{b} rw {rw} t {t} tol {tol:e}: err {:.2e}  got {:?} want {:?} brute {:?}", err(&reg, got, want), got, want, tb);
        }
    }
}
