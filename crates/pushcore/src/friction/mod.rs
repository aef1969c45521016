//! Support friction: the integrals `I1`, `I2` of eq (18).
//!
//! Frame: the object's body frame, origin at the centroid. For the centroid
//! velocity `v` and angular velocity `omega` (counter-clockwise positive), a
//! point `p` moves with `v_p = v + omega perp(p)`, `vhat_p = v_p / |v_p|`, and
//!
//! ```text
//! I1 = ∫_B vhat_p dA   (2-vector),     I2 = ∫_B p x vhat_p dA   (scalar).
//! ```
//!
//! With uniform pressure the friction force on the object is
//! `-mu eta g R I1` and the torque `-mu eta g I2` (eq 17). Both integrals are
//! homogeneous of degree 0 in `(v, omega)`. Pure translation gives eq (16):
//! `I1 = A vhat`, `I2 = 0`. For `v = 0, omega = 0` both are returned as zero
//! (rest is the caller's business, Section 2.3).
//!
//! For `omega != 0` the instantaneous rotation centre (i.r.c.) is
//! `c = (-v_y/omega, v_x/omega)` and, with `q = p - c`,
//! `vhat_p = sign(omega) perp(q)/|q|`, `p x vhat_p = sign(omega)(|q| + c.q/|q|)`.
//!
//! Switch: near the body (`|c| <= KAPPA R`, `R` the largest distance of the
//! boundary from the centroid) the integrals are evaluated about the i.r.c.
//! (eq 18: closed form for polygons, a one-dimensional polar integral for
//! ellipses). Those forms sum signed pieces of size `~|c|` that cancel to
//! `~R`, so their rounding error grows with `|c|/R` (at
//! `|omega| R/|v| ~ 1e-4` the torque has the wrong sign). Beyond the switch
//! (including `omega -> 0`) a fixed Gauss rule in body coordinates is used,
//! with `I2` in a cancellation-free form (`quadrature::NodeSet::far_field`);
//! there the integrand is analytic on the body and the rule converges
//! geometrically. `KAPPA` (`POLYGON_KAPPA`, `ELLIPSE_KAPPA`) balances the two.
//!
//! Accuracy, as `|dI1|/A + |dI2|/(A R)` against independent brute-force
//! quadrature over `|omega| R/|v|` from 0 through 1e-12..1e4 and pure
//! rotation, i.r.c. inside, at a vertex, on an edge, on and near the
//! boundary, outside: below 3e-14 for polygons (convex and not), below
//! 1e-14 for ellipses of aspect ratio up to 10 (2e-13 at 100).

mod ellipse;
mod jet;
mod polygon;
mod quadrature;

#[cfg(test)]
mod brute;

pub use ellipse::EllipseRegion;
pub use jet::{FrictionJet, JetStatus};
pub use polygon::PolygonRegion;

use crate::Vec2;

/// The support-friction integrals of eq (18), body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionIntegrals {
    /// `I1 = ∫ vhat_p dA`.
    pub i1: Vec2,
    /// `I2 = ∫ p x vhat_p dA`.
    pub i2: f64,
}

impl FrictionIntegrals {
    pub const ZERO: FrictionIntegrals = FrictionIntegrals { i1: Vec2::new(0.0, 0.0), i2: 0.0 };
}

/// A region of uniform pressure on the table, in its centroid frame.
pub trait SupportRegion: Send + Sync {
    /// `I1`, `I2` of eq (18) for body-frame centroid velocity `v` and angular
    /// velocity `omega`; zeros at rest.
    fn friction_integrals(&self, v: Vec2, omega: f64) -> FrictionIntegrals;
    /// Area `A` of the region.
    fn area(&self) -> f64;
}

/// Scale `(v, omega)` so that `max(|v_x|, |v_y|, |omega| R) = 1` (degree-0
/// homogeneity; avoids overflow and underflow). `Err` carries the result to
/// return as is: zeros at rest, NaN for non-finite input.
#[inline]
pub(crate) fn normalize(v: Vec2, omega: f64, r: f64) -> Result<(Vec2, f64), FrictionIntegrals> {
    if !(v.x.is_finite() && v.y.is_finite() && omega.is_finite()) {
        return Err(FrictionIntegrals { i1: Vec2::new(f64::NAN, f64::NAN), i2: f64::NAN });
    }
    let s = v.x.abs().max(v.y.abs()).max(omega.abs() * r);
    if s == 0.0 {
        return Err(FrictionIntegrals::ZERO);
    }
    let inv = 1.0 / s;
    Ok((v * inv, omega * inv))
}

/// The dispatch shared by every region: rest and non-finite input
/// ([`normalize`]), pure translation (eq 16), the form about the i.r.c.
/// `near(c, sign(omega))` for `|c| <= kappa r`, else the far-field rule.
#[inline]
pub(crate) fn dispatch(
    v: Vec2,
    omega: f64,
    r: f64,
    area: f64,
    kappa: f64,
    near: impl FnOnce(Vec2, f64) -> FrictionIntegrals,
    far: impl FnOnce(Vec2, f64) -> FrictionIntegrals,
) -> FrictionIntegrals {
    let (v, omega) = match normalize(v, omega, r) {
        Ok(x) => x,
        Err(res) => return res,
    };
    if omega == 0.0 {
        return FrictionIntegrals { i1: v.normalize() * area, i2: 0.0 };
    }
    if v.norm() <= kappa * r * omega.abs() {
        near(Vec2::new(-v.y / omega, v.x / omega), omega.signum())
    } else {
        far(v, omega)
    }
}
