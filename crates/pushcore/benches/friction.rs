//! Support-friction integrals I1, I2 (eq 18): one call per iteration.
//! Names: `friction/<n>gon/irc_inside`, `friction/<n>gon/irc_outside` (far
//! branch), `friction/<n>gon/irc_near_outside` (closed form, i.r.c. outside),
//! and the same for `friction/ellipse_<a>x<b>`; `friction_jet/7gon/<case>`
//! is the polygon jet (values, gradient and Hessian) on the same cases.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use pushcore::friction::{EllipseRegion, PolygonRegion, SupportRegion};
use pushcore::Vec2;

/// A regular-ish n-gon of radius about 1, centroid frame.
fn ngon(n: usize) -> Vec<Vec2> {
    let pts: Vec<Vec2> = (0..n)
        .map(|i| {
            let t = 2.0 * std::f64::consts::PI * (i as f64 + 0.1 * (i % 3) as f64) / n as f64;
            let r = 1.0 + 0.05 * ((i * 7) % 5) as f64;
            Vec2::new(r * t.cos(), 0.8 * r * t.sin())
        })
        .collect();
    // Shift to the centroid.
    let (mut a, mut c) = (0.0, Vec2::zeros());
    for i in 0..n {
        let (p, q) = (pts[i], pts[(i + 1) % n]);
        let k = p.x * q.y - p.y * q.x;
        a += 0.5 * k;
        c += (p + q) * (k / 6.0);
    }
    let c = c / a;
    pts.iter().map(|p| p - c).collect()
}

/// `(v, omega)` with the i.r.c. at `c`.
fn irc(c: Vec2) -> (Vec2, f64) {
    let omega = 0.7;
    (Vec2::new(omega * c.y, -omega * c.x), omega)
}

fn cases() -> [(&'static str, Vec2, f64); 4] {
    let (vi, wi) = irc(Vec2::new(0.2, -0.1));
    let (vn, wn) = irc(Vec2::new(1.6, 1.1));
    let (vo, wo) = irc(Vec2::new(30.0, -12.0));
    [
        ("irc_inside", vi, wi),
        ("irc_near_outside", vn, wn),
        ("irc_outside", vo, wo),
        ("translation", Vec2::new(0.3, 0.4), 0.0),
    ]
}

fn bench(c: &mut Criterion) {
    for n in [3, 7, 20] {
        let reg = PolygonRegion::new(&ngon(n));
        for (name, v, w) in cases() {
            c.bench_function(&format!("friction/{n}gon/{name}"), |b| {
                b.iter(|| reg.friction_integrals(black_box(v), black_box(w)))
            });
        }
    }
    let reg = PolygonRegion::new(&ngon(7));
    for (name, v, w) in cases() {
        c.bench_function(&format!("friction_jet/7gon/{name}"), |b| {
            b.iter(|| reg.friction_jet(black_box(v), black_box(w)))
        });
    }
    for (a, bb) in [(1.0, 1.0), (1.5, 0.5)] {
        let reg = EllipseRegion::new(a, bb);
        let (vb, wb) = irc(Vec2::new(0.999 * a, 0.0));
        let mut all = cases().to_vec();
        all.push(("irc_near_boundary", vb, wb));
        for (name, v, w) in all {
            c.bench_function(&format!("friction/ellipse_{a}x{bb}/{name}"), |b| {
                b.iter(|| reg.friction_integrals(black_box(v), black_box(w)))
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
