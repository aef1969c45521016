//! pushcore: a translating finger pushing a planar object on a table with
//! Coulomb support friction (Jia and Erdmann, "Pose and Motion from Contact"),
//! and the two observers that recover the object's pose from the finger's
//! contact readings alone.
//!
//! Layout, read as the architecture (each layer uses only those above it):
//!
//! * [`geometry`]: finger and object boundaries (disk, ellipse and line
//!   fingers; polygon and ellipse objects), mass properties;
//! * [`friction`]: the support-friction integrals `I1`, `I2` of eq (18)
//!   (closed forms about the instantaneous rotation centre, Gauss rules far
//!   from it) and their derivatives;
//! * [`mechanics`]: contact kinematics and the pushing dynamics (eqs 7-10,
//!   19-21, 24), the start from rest and the contact-friction modes
//!   (frictionless, rolling, sliding);
//! * [`integrate`]: RK4 and DOPRI5 with dense output and terminal events;
//! * [`input`]: the loosely typed input tree every parser reads (JSON, TOML
//!   and Python dicts alike), with errors naming the field;
//! * [`scenario`], [`simulate`], [`batch`]: the simulator: a scenario in,
//!   a sampled [`simulate::Trajectory`] with events out;
//! * [`readings`]: finger-contact readings (a sensor's stream or a few
//!   samples), shared by both observers;
//! * [`locate`]: the initial-pose observer by shooting (Section 4.2);
//! * [`observe`]: the Gauthier-Hammouri-Othman asymptotic observer (Section 4)
//!   and its experiments, Tables 1 and 2 ([`observe::tables`]);
//! * [`experiments`]: the initial-pose observer's study, Table 3
//!   ([`experiments::table3`]), and its deterministic random streams.
//!
//! Units are SI (m, kg, s, N), angles radians, polygons counter-clockwise
//! in the object's frame, `f64` throughout. Invalid input comes back as
//! [`Error::Invalid`] naming the offending field; numerical failures of a
//! simulation come back inside the trajectory (`status == -1`).
//!
//! # Example
//!
//! ```
//! use pushcore::scenario::Scenario;
//! use pushcore::simulate::simulate;
//!
//! let sc = Scenario::from_json_str(
//!     r#"{"finger": {"type": "disk", "radius": 0.01},
//!         "object": {"type": "polygon", "mass": 0.1,
//!                    "vertices": [[0.03, 0.0], [0.01, 0.03], [-0.02, 0.02], [-0.03, -0.01], [0.0, -0.03]]},
//!         "support_friction": 0.3,
//!         "contact": {"edge": 4, "s": 0.0, "u": 1.5707963267948966},
//!         "finger_motion": [{"duration": 0.5, "acceleration": [0.0, 0.2]}],
//!         "sample_rate": 10}"#,
//! )?;
//! let tr = simulate(&sc)?;
//! assert!(tr.success(), "{}", tr.message);
//! for i in 0..tr.len() {
//!     println!("t = {:.1} s: s = {:+.5} m, theta = {:+.4} rad", tr.t[i], tr.s[i], tr.theta[i]);
//! }
//! # Ok::<(), pushcore::Error>(())
//! ```
//!
//! See [`locate::locate`] and [`observe::observe`] for the observers and
//! [`geometry::Object::friction_integrals`] for the friction integrals.

// Input checks are written `!(x > 0.0)`, not `x <= 0.0`, on purpose: a NaN
// fails every comparison, so the negated form rejects NaN along with the
// out-of-range values. Clippy's suggested `partial_cmp` spelling hides that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod batch;
pub mod error;
pub mod experiments;
pub mod friction;
pub mod geometry;
pub mod input;
pub mod integrate;
pub mod locate;
pub mod mechanics;
pub mod observe;
pub mod readings;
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

/// The README's usage example, compiled and run as a doctest so that it
/// stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
