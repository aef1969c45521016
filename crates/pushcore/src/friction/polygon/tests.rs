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

#[test]
fn explore_switch() {
    let mut rng = Rng(11);
    for trial in 0..12 {
        let poly = star(&mut rng, 3 + trial % 9, trial % 3 == 0);
        let reg = PolygonRegion::new(&poly);
        let r = reg.radius();
        for &k in &[1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 12.0] {
            let th = rng.range(0.0, 6.3);
            let c = Vec2::new(th.cos(), th.sin()) * (k * r);
            let omega = 1.0;
            let v = v_for_irc(c, omega);
            let want = brute::polygon(&poly, v, omega);
            let near = reg.about_irc(c, 1.0);
            let far = reg.far.far_field(v, omega);
            println!("n {:2} k {k:4} near {:.2e} far {:.2e}", poly.len(), err(&reg, near, want), err(&reg, far, want));
        }
    }
}

#[test]
fn explore_far_rule() {
    let mut rng = Rng(5);
    for graded in [false, true] {
        let gs = gauss_legendre_01(7);
        let mut worst = [0.0f64; 3];
        let mut nn = 0;
        for trial in 0..40 {
            let mut poly = star(&mut rng, 3 + trial % 12, trial % 3 == 0);
            if trial % 5 == 4 {
                poly = centre(&[Vec2::new(-2.0, -0.1), Vec2::new(2.0, -0.1), Vec2::new(2.0, 0.1), Vec2::new(-2.0, 0.1)]);
            }
            let reg = PolygonRegion::new(&poly);
            let r = reg.radius();
            let mut far = NodeSet::default();
            let n = poly.len();
            for i in 0..n {
                let (a, b) = (poly[i], poly[(i + 1) % n]);
                for &(s, ws) in &gs {
                    let nu = if graded { (17.5 / (7.0 / s).ln()).ceil() as usize } else { 9 };
                    for &(u, wu) in &gauss_legendre_01(nu) {
                        far.push((a + (b - a) * u) * s, ws * wu * s * cross(a, b));
                    }
                }
            }
            nn = far.len() / n;
            for (j, &k) in [3.0, 3.5, 4.0].iter().enumerate() {
                for dir in 0..4 {
                    let th = if dir == 0 { let p = poly.iter().max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap(); p.y.atan2(p.x) } else { rng.range(0.0, 6.3) };
                    let c = Vec2::new(th.cos(), th.sin()) * (k * r * 1.0000001);
                    let v = v_for_irc(c, 1.0);
                    let want = brute::polygon(&poly, v, 1.0);
                    let e = err(&reg, far.far_field(v, 1.0), want);
                    let en = err(&reg, reg.about_irc(c, 1.0), want);
                    worst[j] = worst[j].max(e);
                    if !graded { println!("near k {k} {en:.2e}"); }
                }
            }
        }
        println!("rule graded={graded} ({nn} nodes per triangle): k=3 {:.2e} k=3.5 {:.2e} k=4 {:.2e}", worst[0], worst[1], worst[2]);
    }
}
