//! pushcore: a translating finger pushing a planar object on a table with
//! Coulomb support friction (Jia and Erdmann, "Pose and Motion from Contact").
//!
//! Layout, read as the architecture:
//! `geometry` (finger and object boundaries, mass properties) ->
//! `friction` (the support-friction integrals I1, I2 of eq 18) ->
//! `mechanics` (contact kinematics and pushing dynamics, eqs 7-10, 19-21, 24) ->
//! `integrate` (RK4 and DOPRI5 with dense output and events) ->
//! `scenario` / `simulate` / `batch` (the public simulator) ->
//! `locate` (the initial-pose observer, Section 4.2) ->
//! `experiments` (the paper's studies, e.g. Table 3).
//!
//! Units are SI, angles radians, polygons counter-clockwise, `f64` throughout.

// Input checks are written `!(x > 0.0)`, not `x <= 0.0`, on purpose: a NaN
// fails every comparison, so the negated form rejects NaN along with the
// out-of-range values. Clippy's suggested `partial_cmp` spelling hides that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod batch;
pub mod error;
pub mod experiments;
pub mod friction;
pub mod geometry;
pub mod integrate;
pub mod locate;
pub mod mechanics;
pub mod observe;
pub mod scenario;
pub mod simulate;

pub use error::{Error, Result};

/// The 2-vector type used throughout (nalgebra, shared with parry2d-f64 0.25).
pub type Vec2 = nalgebra::Vector2<f64>;

/// The scalar cross product `a x b = a_x b_y - a_y b_x` (the z component).
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `perp(a) = z x a = (-a_y, a_x)`: `a` turned a quarter counter-clockwise.
#[inline]
pub fn perp(a: Vec2) -> Vec2 {
    Vec2::new(-a.y, a.x)
}

/// Rotation of `a` by the angle `theta`.
#[inline]
pub fn rotate(theta: f64, a: Vec2) -> Vec2 {
    let (s, c) = theta.sin_cos();
    Vec2::new(c * a.x - s * a.y, s * a.x + c * a.y)
}
