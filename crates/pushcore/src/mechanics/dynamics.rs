//! The pushing dynamics: the general system (7)-(10) through the boundary
//! trait, and the disk-polygon closed forms (24) as a fast path.
//!
//! General path. (7)-(8) give `u_dot`, `s_dot`. Instead of eliminating the
//! contact force as (9)-(10) do (which divides by `beta'.beta` and needs limit
//! forms where the contact normal passes through the centroid), we keep the
//! normal force per unit mass `lambda` as an unknown: Newton-Euler (2)-(3)
//!   v_dot = lambda n - (mu g / A) R I1,
//!   omega_dot = lambda (R beta x n) / rho^2 - (mu g / (A rho^2)) I2,
//! together with the time derivative (13) of the normal velocity constraint
//! (12), which is linear in `(v_dot, omega_dot)`. Its coefficient of `lambda`
//! is `|alpha'| (1 + a^2/rho^2)` with `a` the tangential offset of the contact
//! from the centroid: never zero, so `beta'.beta = 0` needs no special case.
//! Eliminating `lambda` again gives back (9)-(10) (checked in the tests).

use super::idx::*;
use super::initial_motion;
use super::NSTATE;
use crate::geometry::{Curve, Finger, Object, ObjectShape};
use crate::geometry::object::Feature;
use crate::{cross, perp, rotate, Error, Result, Vec2};

/// Derivatives of the state and the contact force they imply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    pub dy: [f64; NSTATE],
    /// Normal contact force per unit object mass (m/s^2); negative means the
    /// finger would have to pull, so contact breaks (inequality (5)).
    pub lambda: f64,
}

/// A finger pushing one feature of an object, with support friction `mu`
/// under gravity `g`.
#[derive(Clone, Debug)]
pub struct Pusher<'a> {
    pub finger: &'a Finger,
    pub object: &'a Object,
    pub feature: Feature<'a>,
    pub edge: usize,
    /// `mu g / A`: support friction per unit mass per unit area.
    k: f64,
    rho2: f64,
    fast: Option<DiskEdge>,
}

/// Constants of the disk-polygon system (24).
#[derive(Clone, Copy, Debug)]
struct DiskEdge {
    r: f64,
    h: f64,
}

impl<'a> Pusher<'a> {
    /// `fast_path`: use (24) when the finger is a disk and the object a polygon.
    pub fn new(finger: &'a Finger, object: &'a Object, edge: usize, mu: f64, g: f64, fast_path: bool) -> Result<Self> {
        let feature = object.feature(edge)?;
        let fast = match (finger, &object.shape, fast_path) {
            (Finger::Disk { radius }, ObjectShape::Polygon(p), true) => Some(DiskEdge { r: *radius, h: p.edges[edge].h }),
            _ => None,
        };
        let mp = object.mass;
        Ok(Pusher { finger, object, feature, edge, k: mu * g / mp.area, rho2: mp.rho * mp.rho, fast })
    }

    pub fn uses_fast_path(&self) -> bool {
        self.fast.is_some()
    }

    /// Unit finger tangent and outward normal (the force direction) and the
    /// contact point relative to the centroid (`R beta`), at state `y`.
    pub fn geometry(&self, y: &[f64; NSTATE]) -> super::ContactGeometry {
        let fl = self.finger.local(y[U]);
        let t = fl.d1.normalize();
        super::ContactGeometry { t, n: Vec2::new(t.y, -t.x), r: rotate(y[THETA], self.feature.local(y[S]).p) }
    }

    /// State derivatives at `y` for finger velocity `vf` and acceleration `af`.
    /// At rest (`v = 0`, `omega = 0`) the friction direction is that of the
    /// unknown accelerations, solved by [`initial_motion::solve`] (19)-(21).
    pub fn rates(&self, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> Result<Rates> {
        let v = Vec2::new(y[VX], y[VY]);
        let omega = y[OMEGA];
        let at_rest = v.norm() + omega.abs() * self.object.radius() == 0.0;
        let r = if at_rest {
            let fr = initial_motion::friction_at_rest(self, y, vf, af)?;
            self.rates_general(y, vf, af, Some(fr))?
        } else if let Some(de) = self.fast {
            self.rates_disk_polygon(de, y, vf, af)
        } else {
            self.rates_general(y, vf, af, None)?
        };
        if r.dy.iter().all(|x| x.is_finite()) && r.lambda.is_finite() {
            Ok(r)
        } else {
            Err(Error::Numerical(format!("non-finite state derivative at state {y:?}")))
        }
    }

    /// `(u_dot, s_dot)` from (7)-(8).
    pub fn contact_rates(&self, y: &[f64; NSTATE], vf: Vec2) -> (f64, f64) {
        let fl = self.finger.local(y[U]);
        let bl = self.feature.local(y[S]);
        let th = y[THETA];
        let (rb, rb1, rb2) = (rotate(th, bl.p), rotate(th, bl.d1), rotate(th, bl.d2));
        let w = Vec2::new(y[VX], y[VY]) + perp(rb) * y[OMEGA] - vf;
        kinematics(fl.d1, fl.d2, rb1, rb2, w, y[OMEGA])
    }

    /// Friction acceleration terms `((mu g/A) R I1, (mu g/(A rho^2)) I2)`
    /// for object velocity `(v, omega)` (world frame) at orientation `theta`.
    #[inline]
    pub fn friction_terms(&self, theta: f64, v: Vec2, omega: f64) -> (Vec2, f64) {
        if self.k == 0.0 {
            return (Vec2::zeros(), 0.0);
        }
        let fi = self.object.friction_integrals(rotate(-theta, v), omega);
        (rotate(theta, fi.i1) * self.k, fi.i2 * self.k / self.rho2)
    }

    /// The general system. `friction` overrides the friction terms (used by
    /// the initial-motion solver, where they depend on the accelerations).
    pub fn rates_general(&self, y: &[f64; NSTATE], vf: Vec2, af: Vec2, friction: Option<(Vec2, f64)>) -> Result<Rates> {
        let fl = self.finger.local(y[U]);
        let bl = self.feature.local(y[S]);
        let (th, omega) = (y[THETA], y[OMEGA]);
        let v = Vec2::new(y[VX], y[VY]);
        let (rb, rb1, rb2) = (rotate(th, bl.p), rotate(th, bl.d1), rotate(th, bl.d2));
        let (a1, a2) = (fl.d1, fl.d2);
        let w = v + perp(rb) * omega - vf;
        let (udot, sdot) = kinematics(a1, a2, rb1, rb2, w, omega);
        if !(udot.is_finite() && sdot.is_finite()) {
            return Err(Error::Numerical("the contact's relative curvature vanished (eqs 7-8 are singular)".into()));
        }
        // (13): -a1 x v_dot - (a1.R beta) omega_dot = kk.
        let kk = (udot * a2.dot(&rb) + a1.dot(&(perp(rb) * omega + rb1 * sdot))) * omega
            - udot * cross(a2, vf - v)
            - cross(a1, af);
        let (f1, f2) = friction.unwrap_or_else(|| self.friction_terms(th, v, omega));
        let a1n = a1.norm();
        let n = Vec2::new(a1.y, -a1.x) / a1n;
        let a1rb = a1.dot(&rb);
        let torque_arm = cross(rb, n) / self.rho2;
        let lambda = (kk - cross(a1, f1) - a1rb * f2) / (a1n - a1rb * torque_arm);
        let vdot = n * lambda - f1;
        let wdot = lambda * torque_arm - f2;
        let mut dy = [0.0; NSTATE];
        (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (udot, sdot, omega, v.x, v.y);
        (dy[OMEGA], dy[VX], dy[VY]) = (wdot, vdot.x, vdot.y);
        Ok(Rates { dy, lambda })
    }

    /// The disk-polygon system (24) with (25) `Gamma = s R I1 + I2 N`, `u` the
    /// polar angle (so `u_dot = omega`), `T = (-sin u, cos u)`,
    /// `N = -(cos u, sin u)`, `h` the signed height of the edge above the
    /// centroid. `(mu g/(A s)) T.Gamma` is evaluated as `(mu g/A) T.R I1`
    /// (equations.md), so `s = 0` is regular.
    fn rates_disk_polygon(&self, de: DiskEdge, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> Rates {
        let (u, s, th, omega) = (y[U], y[S], y[THETA], y[OMEGA]);
        let v = Vec2::new(y[VX], y[VY]);
        let (su, cu) = u.sin_cos();
        let t = Vec2::new(-su, cu);
        let nn = Vec2::new(-cu, -su);
        let rh = de.r + de.h;
        let tv = t.dot(&(v - vf));
        let (f1, i2k) = self.friction_terms(th, v, omega); // f1 = k R I1, i2k = k I2 / rho^2
        let i2 = i2k * self.rho2; // k I2
        let d = s * s + self.rho2;
        let wdot = s / d * (omega * omega * rh - 2.0 * omega * tv - cross(t, af)) - (s * cross(t, f1) + i2) / d;
        let vdot = nn * (self.rho2 / d * (nn.dot(&af) - omega * omega * rh + 2.0 * omega * tv))
            - t * t.dot(&f1)
            - nn * (s / d * (s * nn.dot(&f1) + i2));
        let lambda = -nn.dot(&(vdot + f1));
        let mut dy = [0.0; NSTATE];
        (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (omega, tv - omega * rh, omega, v.x, v.y);
        (dy[OMEGA], dy[VX], dy[VY]) = (wdot, vdot.x, vdot.y);
        Rates { dy, lambda }
    }
}

/// (7)-(8): `(u_dot, s_dot)` from the finger's `alpha', alpha''`, the
/// object's `R beta', R beta''` and the relative velocity
/// `w = v + omega x R beta - v_F` of the object's contact point.
#[inline]
fn kinematics(a1: Vec2, a2: Vec2, rb1: Vec2, rb2: Vec2, w: Vec2, omega: f64) -> (f64, f64) {
    let a1b1 = a1.dot(&rb1);
    let a1w = a1.dot(&w);
    let a1sq = a1.norm_squared();
    let c2 = cross(a1, rb2);
    let c1 = cross(a2, rb1);
    let den = a1b1 * c1 + a1sq * c2;
    ((-a1b1 * a1b1 * omega + c2 * a1w) / den, -(a1sq * a1b1 * omega + c1 * a1w) / den)
}
