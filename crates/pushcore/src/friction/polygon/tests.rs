use super::super::brute::{self, Rng};
use super::*;

fn err(p: &PolygonRegion, got: FrictionIntegrals, want: [f64; 3]) -> f64 {
    let a = p.area();
    let r = p.radius();
    ((got.i1.x - want[0]).powi(2) + (got.i1.y - want[1]).powi(2)).sqrt() / a + (got.i2 - want[2]).abs() / (a * r)
}

/// Random star-shaped polygon (non-convex in general), CCW, centroid frame.
fn star(rng: &mut Rng, n: usize, convex: bool) -> Vec<Vec2> {
    let mut ang: Vec<f64> = (0..n).map(|_| rng.range(0.0, 2.0 * std::f64::consts::PI)).collect();
    ang.sort_by(|a, b| a.total_cmp(b));
    let (sx, sy) = (rng.range(0.5, 1.5), rng.range(0.5, 1.5));
    let pts: Vec<Vec2> = ang
        .iter()
        .map(|&t| {
            let r = if convex { 1.0 } else { rng.range(0.25, 1.0) };
            Vec2::new(sx * r * t.cos(), sy * r * t.sin())
        })
        .collect();
    centre(&pts)
}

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

fn v_for_irc(c: Vec2, omega: f64) -> Vec2 {
    Vec2::new(omega * c.y, -omega * c.x)
}

#[test]
fn explore() {
    let mut rng = Rng(7);
    let mut worst: f64 = 0.0;
    for trial in 0..20 {
        let poly = star(&mut rng, 3 + trial % 9, trial % 2 == 0);
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for k in 0..8 {
            let ratio = 10f64.powf(rng.range(-12.0, 4.0));
            let th = rng.range(0.0, 6.3);
            let v = Vec2::new(th.cos(), th.sin());
            let omega = if k % 2 == 0 { ratio / r } else { -ratio / r };
            let got = reg.friction_integrals(v, omega);
            let want = brute::polygon(&poly, v, omega);
            let e = err(&reg, got, want);
            worst = worst.max(e);
            println!("n {} ratio {ratio:.3e} err {e:.3e}", poly.len());
        }
    }
    println!("worst {worst:.3e}");
}
