//! `I1`, `I2` over an ellipse: the one-dimensional polar integral of eq (18)
//! about the i.r.c. when it is near, a fixed two-dimensional rule when far.

use super::quadrature::{gauss_legendre_01, Adaptive, NodeSet, V3};
use super::{dispatch, FrictionIntegrals, SupportRegion};
use crate::Vec2;
use std::f64::consts::{FRAC_PI_2, PI};

/// Switch radius in units of `R = max(a, b)`: the polar integral about the
/// i.r.c. is used for `|c| <= KAPPA R`, the far rule beyond (its truncation
/// error falls like `KAPPA^(-n)`; the polar form cancels like `|c|/R`).
pub const ELLIPSE_KAPPA: f64 = 4.0;

/// Far rule on the unit-disk image: Gauss-Legendre radial x trapezoid angular.
pub const ELLIPSE_FAR_RULE: (usize, usize) = (10, 28);

/// Gauss-Legendre points per panel of the adaptive polar integral.
const ADAPT_POINTS: usize = 10;

/// Target of the adaptive error estimate, relative to `A` (for `I1`) and
/// `A R` (for `I2`). The estimate is pessimistic (it bounds the unrefined
/// rule), so the delivered error is far smaller.
const ADAPT_TOL: f64 = 1e-14;

/// The ellipse `(a cos t, b sin t)` of uniform pressure, centred at the origin.
#[derive(Clone, Debug)]
pub struct EllipseRegion {
    a: f64,
    b: f64,
    radius: f64,
    area: f64,
    far: NodeSet,
    adaptive: Adaptive,
}

impl EllipseRegion {
    /// Semi-axes `a` (along x) and `b` (along y), both positive.
    pub fn new(a: f64, b: f64) -> Self {
        let (nr, nphi) = ELLIPSE_FAR_RULE;
        let mut far = NodeSet::default();
        for (rho, wr) in gauss_legendre_01(nr) {
            for k in 0..nphi {
                let phi = 2.0 * PI * (k as f64 + 0.5) / nphi as f64;
                let (s, c) = phi.sin_cos();
                far.push(Vec2::new(a * rho * c, b * rho * s), a * b * wr * rho * 2.0 * PI / nphi as f64);
            }
        }
        EllipseRegion { a, b, radius: a.max(b), area: PI * a * b, far, adaptive: Adaptive::new(ADAPT_POINTS) }
    }

    /// Polar integral (18) about the i.r.c. `c`, on the unit-disk image
    /// `w = M^-1 p`, `M = diag(a, b)`: along a ray from `w_c` at angle `psi`,
    /// `p - c = rho M e(psi)` so `vhat = sign perp(Me)/|Me|` and
    /// `I1 = sign ab ∫ perp(n) (rho2^2 - rho1^2)/2`,
    /// `I2 = sign ab ∫ c.n (rho2^2 - rho1^2)/2 + |Me| (rho2^3 - rho1^3)/3`,
    /// `n = Me/|Me|`, `theta = psi - psi0` measured from the direction to the centre.
    fn about_irc(&self, c: Vec2, sign: f64) -> FrictionIntegrals {
        self.about_irc_tol(c, sign, ADAPT_TOL)
    }

    fn about_irc_tol(&self, c: Vec2, sign: f64, tol: f64) -> FrictionIntegrals {
        let (a, b) = (self.a, self.b);
        let wc = Vec2::new(c.x / a, c.y / b);
        let r2 = wc.norm_squared();
        let r = r2.sqrt();
        let e0 = if r > 0.0 { -wc / r } else { Vec2::new(1.0, 0.0) };
        // Unit n = M e / |M e| and |M e| for e = rotation of e0 by theta.
        let dir = move |ct: f64, st: f64| {
            let e = Vec2::new(ct * e0.x - st * e0.y, st * e0.x + ct * e0.y);
            let m = Vec2::new(a * e.x, b * e.y);
            let nm = m.norm();
            (m / nm, nm)
        };
        let tol = tol * PI;
        let zscale = 1.0 / self.radius;
        let (val, _err): (V3, f64) = if r2 <= 1.0 {
            // Inside: rho1 = 0, rho2 = r cos + S, S^2 = cos^2 + (1 - r^2) sin^2.
            let h2 = 1.0 - r2;
            let f = |th: f64| {
                let (st, ct) = th.sin_cos();
                let s = (ct * ct + h2 * st * st).sqrt();
                let rho2 = if ct >= 0.0 { r * ct + s } else { h2 / (s - r * ct) };
                let (n, nm) = dir(ct, st);
                let q2 = 0.5 * rho2 * rho2;
                let q3 = rho2 * rho2 * rho2 / 3.0;
                [-n.y * q2, n.x * q2, c.dot(&n) * q2 + nm * q3]
            };
            self.adaptive.integrate(f, &[-PI, -FRAC_PI_2, 0.0, FRAC_PI_2, PI], zscale, tol)
        } else {
            // Outside: theta in the cone of tangents, sin(theta) = sin(delta) sin(tau),
            // sin(delta) = 1/r. Then sqrt(1 - r^2 sin^2 theta) = cos(tau),
            // (rho2^2 - rho1^2)/2 dtheta = 2 cos^2(tau) dtau and
            // (rho2^3 - rho1^3)/3 dtheta = (2/3) r cos^2 tau (3 cos^2 delta + 4 sin^2 delta cos^2 tau)/cos theta dtau.
            let sd = 1.0 / r;
            let sd2 = sd * sd;
            let cd2 = (r2 - 1.0) * sd2;
            let f = |tau: f64| {
                let (stau, ctau) = tau.sin_cos();
                let c2 = ctau * ctau;
                let st = sd * stau;
                let ct = (cd2 + sd2 * c2).sqrt();
                let (n, nm) = dir(ct, st);
                let w2 = 2.0 * c2;
                let w3 = (2.0 / 3.0) * r * c2 * (3.0 * cd2 + 4.0 * sd2 * c2) / ct;
                [-n.y * w2, n.x * w2, c.dot(&n) * w2 + nm * w3]
            };
            self.adaptive.integrate(f, &[-FRAC_PI_2, 0.0, FRAC_PI_2], zscale, tol)
        };
        let k = sign * a * b;
        FrictionIntegrals { i1: Vec2::new(val[0], val[1]) * k, i2: val[2] * k }
    }
}

impl SupportRegion for EllipseRegion {
    /// Polar integral about the i.r.c. for `|c| <= KAPPA R` (includes `v = 0`),
    /// else the far rule; exact eq (16) for `omega = 0`.
    fn friction_integrals(&self, v: Vec2, omega: f64) -> FrictionIntegrals {
        dispatch(
            v,
            omega,
            self.radius,
            self.area,
            ELLIPSE_KAPPA,
            |c, sign| self.about_irc(c, sign),
            |v, w| self.far.far_field(v, w),
        )
    }

    fn area(&self) -> f64 {
        self.area
    }
}

#[cfg(test)]
mod tests;
