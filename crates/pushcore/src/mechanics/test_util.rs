//! Shared helpers for the mechanics unit tests.

use super::{initial_state, ContactStart, NSTATE};
use crate::geometry::Curve;
use crate::geometry::{Finger, Object};
use crate::Vec2;

/// A small deterministic generator (tests only).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

pub fn heptagon() -> Object {
    let r = [0.03, 0.034, 0.028, 0.036, 0.03, 0.026, 0.033];
    let v: Vec<Vec2> = (0..7)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 7.0 + 0.2;
            Vec2::new(r[k] * a.cos(), r[k] * a.sin())
        })
        .collect();
    Object::polygon(&v, 0.1).unwrap()
}

pub fn random_state(rng: &mut Lcg, f: &Finger, o: &Object, edge: usize) -> ([f64; NSTATE], Vec2, Vec2) {
    let feat = o.feature(edge).unwrap();
    let s = match feat.range() {
        Some((lo, hi)) => rng.range(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)),
        None => rng.range(-3.0, 3.0),
    };
    let vf = Vec2::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
    let af = Vec2::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
    // The fields are drawn in the order written: u, omega, v_t.
    let start = ContactStart {
        edge,
        s,
        u: rng.range(-3.0, 3.0),
        omega: rng.range(-2.0, 2.0),
        v_t: rng.range(-0.05, 0.05),
        finger_pos: Vec2::new(0.01, -0.02),
        finger_vel: vf,
    };
    let y = initial_state(f, o, &start).unwrap();
    (y, vf, af)
}

pub fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    let scale = a.iter().chain(b).map(|x| x.abs()).fold(1e-300, f64::max);
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale)
}
