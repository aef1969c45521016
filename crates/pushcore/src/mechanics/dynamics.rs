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
//!
//! Contact friction (Section 5) keeps this form: the contact force per unit
//! mass is `F = lambda n + tau t` (`n` the unit normal into the object, `t`
//! the unit finger tangent `alpha'/|alpha'|`).
//! - Sliding (44): `tau = sigma mu_c lambda`, one unknown as before; its
//!   coefficient `|alpha'| (1 + (b^2 - sigma mu_c a b)/rho^2)` (`a`, `b` the
//!   normal and tangential offsets of the contact from the centroid) can
//!   vanish: the Painleve inconsistency, reported as an error.
//! - Rolling (34): `tau` is a second unknown, fixed by the time derivative of
//!   the no-slip condition `alpha' . w = 0` (`w` the slip velocity of the
//!   object's material point). The 2x2 system is the contact's inverse
//!   inertia (a Delassus matrix), positive definite, so always solvable.

use super::contact_friction::ContactMode;
use super::idx::*;
use super::initial_motion::{self, Rest};
use super::NSTATE;
use crate::geometry::object::Feature;
use crate::geometry::{Curve, Finger, Object, ObjectShape};
use crate::{cross, perp, rotate, Error, Result, Vec2};

/// Derivatives of the state and the contact force they imply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    pub dy: [f64; NSTATE],
    /// Normal contact force per unit object mass (m/s^2); negative means the
    /// finger would have to pull, so contact breaks (inequality (5)).
    pub lambda: f64,
    /// Tangential contact force per unit object mass (m/s^2) along the unit
    /// finger tangent `alpha'/|alpha'|`; zero without contact friction.
    pub tau: f64,
}

/// A finger pushing one feature of an object, with support friction `mu`
/// under gravity `g`.
#[derive(Clone, Debug)]
pub struct Pusher<'a> {
    pub finger: &'a Finger,
    pub object: &'a Object,
    pub feature: Feature<'a>,
    pub edge: usize,
    /// Contact friction coefficient `mu_c`.
    pub mu_c: f64,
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
    /// `fast_path`: use (24) and (42) when the finger is a disk and the object
    /// a polygon. Contact friction is off; see [`Pusher::with_contact_friction`].
    pub fn new(finger: &'a Finger, object: &'a Object, edge: usize, mu: f64, g: f64, fast_path: bool) -> Result<Self> {
        let feature = object.feature(edge)?;
        let fast = match (finger, &object.shape, fast_path) {
            (Finger::Disk { radius }, ObjectShape::Polygon(p), true) => {
                Some(DiskEdge { r: *radius, h: p.edges[edge].h })
            }
            _ => None,
        };
        let mp = object.mass;
        Ok(Pusher { finger, object, feature, edge, mu_c: 0.0, k: mu * g / mp.area, rho2: mp.rho * mp.rho, fast })
    }

    /// The same pusher with contact friction coefficient `mu_c >= 0`.
    pub fn with_contact_friction(mut self, mu_c: f64) -> Result<Self> {
        if !(mu_c.is_finite() && mu_c >= 0.0) {
            return Err(Error::invalid("contact_friction", format!("must be finite and >= 0, got {mu_c}")));
        }
        self.mu_c = mu_c;
        Ok(self)
    }

    /// `rho^2`, the squared radius of gyration about the centroid.
    pub fn rho2(&self) -> f64 {
        self.rho2
    }

    /// `(r, h)` of the disk-polygon fast path, if it applies.
    pub fn disk_edge(&self) -> Option<(f64, f64)> {
        self.fast.map(|de| (de.r, de.h))
    }

    pub fn uses_fast_path(&self) -> bool {
        self.fast.is_some()
    }

    /// State derivatives at `y` for finger velocity `vf` and acceleration `af`.
    /// At rest (`v = 0`, `omega = 0`) the friction direction is that of the
    /// unknown accelerations, solved by [`initial_motion::solve`] (19)-(21);
    /// so is it while the object creeps ([`initial_motion::rest_friction`]).
    pub fn rates(&self, y: &[f64; NSTATE], vf: Vec2, af: Vec2, mode: ContactMode) -> Result<Rates> {
        let v = Vec2::new(y[VX], y[VY]);
        let omega = y[OMEGA];
        // At rest or creeping, the friction's direction is the fixed point's.
        let slow = initial_motion::may_creep(v, omega, self.object.radius(), self.k > 0.0);
        let rest = if slow { initial_motion::friction_at_rest(self, y, vf, af, mode)? } else { Rest::Moving };
        let r = match (rest, self.fast, mode) {
            (Rest::Friction(fr), _, _) => self.rates_general(y, vf, af, Some(fr), mode)?,
            (Rest::Stays, _, _) => {
                let mut r = self.rates_general(y, vf, af, Some((Vec2::zeros(), 0.0)), mode)?;
                let lambda = if vf == Vec2::zeros() && af == Vec2::zeros() { 0.0 } else { initial_motion::NO_PUSH };
                (r.dy[VX], r.dy[VY], r.dy[OMEGA], r.lambda, r.tau) = (0.0, 0.0, 0.0, lambda, 0.0);
                r
            }
            (Rest::Moving, Some(de), ContactMode::Frictionless) => self.rates_disk_polygon(de, y, vf, af),
            (Rest::Moving, Some(de), ContactMode::Rolling) => self.rates_disk_polygon_rolling(de, y, vf, af),
            _ => self.rates_general(y, vf, af, None, mode)?,
        };
        if r.dy.iter().all(|x| x.is_finite()) && r.lambda.is_finite() && r.tau.is_finite() {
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

    /// Slip velocity `t . w` (m/s) of the object's material point at the
    /// contact relative to the finger, along the unit finger tangent `t`.
    pub fn slip(&self, y: &[f64; NSTATE], vf: Vec2) -> f64 {
        let fl = self.finger.local(y[U]);
        let rb = rotate(y[THETA], self.feature.local(y[S]).p);
        let w = Vec2::new(y[VX], y[VY]) + perp(rb) * y[OMEGA] - vf;
        fl.d1.dot(&w) / fl.d1.norm()
    }

    /// The general system. `friction` overrides the friction terms (used by
    /// the initial-motion solver, where they depend on the accelerations).
    pub fn rates_general(
        &self,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        friction: Option<(Vec2, f64)>,
        mode: ContactMode,
    ) -> Result<Rates> {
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
        let t = a1 / a1n;
        let a1rb = a1.dot(&rb);
        // Normal equation (13) with F = lambda n + tau t:
        //   cn lambda + ct tau = bn, the coefficients per unit force.
        let coef_n = |d: Vec2| -cross(a1, d) - a1rb * cross(rb, d) / self.rho2;
        let bn = kk - cross(a1, f1) - a1rb * f2;
        let (lambda, tau) = match mode {
            ContactMode::Frictionless => (bn / coef_n(n), 0.0),
            ContactMode::Sliding { sigma } => {
                let c = coef_n(n + t * (sigma * self.mu_c));
                // The frictionless coefficient is >= |alpha'|; a small one
                // means the sliding hypothesis has no (or no unique) solution.
                if c <= PAINLEVE_TOL * a1n {
                    return Err(Error::Numerical(format!(
                        "sliding contact is inconsistent (Painleve): the normal force coefficient \
                         1 + (b^2 - sigma mu_c a b)/rho^2 = {:.3e} is not positive at s = {}",
                        c / a1n,
                        y[S]
                    )));
                }
                let lambda = bn / c;
                (lambda, sigma * self.mu_c * lambda)
            }
            ContactMode::Rolling => {
                // d/dt (alpha'.w) = 0 with w_dot = v_dot + omega_dot perp(R beta)
                //   - omega^2 R beta + omega s_dot perp(R beta') - a_F.
                let p = a1.dot(&perp(rb));
                let coef_t = |d: Vec2| a1.dot(&d) + p * cross(rb, d) / self.rho2;
                let bt = a1.dot(&(rb * (omega * omega) - perp(rb1) * (omega * sdot) + af)) - udot * a2.dot(&w)
                    + a1.dot(&f1)
                    + p * f2;
                let m = nalgebra::Matrix2::new(coef_n(n), coef_n(t), coef_t(n), coef_t(t));
                let sol = m
                    .lu()
                    .solve(&nalgebra::Vector2::new(bn, bt))
                    .ok_or_else(|| Error::Numerical("rolling contact: singular contact inertia".into()))?;
                (sol[0], sol[1])
            }
        };
        let force = n * lambda + t * tau;
        let vdot = force - f1;
        let wdot = cross(rb, force) / self.rho2 - f2;
        let mut dy = [0.0; NSTATE];
        (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (udot, sdot, omega, v.x, v.y);
        (dy[OMEGA], dy[VX], dy[VY]) = (wdot, vdot.x, vdot.y);
        Ok(Rates { dy, lambda, tau })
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
        Rates { dy, lambda, tau: 0.0 }
    }

    /// The disk-polygon system under rolling contact (42) with (38)'s
    /// friction term `(mu g/A) int R(beta - p) x vhat_p dp
    /// = R beta x (k R I1) - k I2`, `R beta = h N - s T` (41); then `v_dot`
    /// from the derivative (39) of the no-slip condition, with the state's
    /// `s_dot`. The contact force follows from Newton's law.
    fn rates_disk_polygon_rolling(&self, de: DiskEdge, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> Rates {
        let (u, s, th, omega) = (y[U], y[S], y[THETA], y[OMEGA]);
        let v = Vec2::new(y[VX], y[VY]);
        let (su, cu) = u.sin_cos();
        let t = Vec2::new(-su, cu);
        let nn = Vec2::new(-cu, -su);
        let rh = de.r + de.h;
        let sdot = t.dot(&(v - vf)) - omega * rh;
        let (f1, i2k) = self.friction_terms(th, v, omega);
        let rb = nn * de.h - t * s;
        let d = s * s + de.h * de.h + self.rho2;
        let friction = cross(rb, f1) - i2k * self.rho2;
        let wdot = (de.r * s * omega * omega + friction - de.h * af.dot(&t) - s * af.dot(&nn)) / d;
        // (39): a_F = v_dot + omega_dot perp(R beta) - omega^2 R beta
        //   + omega s_dot perp(R beta'), with R beta' = -T and perp(T) = N.
        let vdot = af - perp(rb) * wdot + rb * (omega * omega) + nn * (omega * sdot);
        let force = vdot + f1;
        let mut dy = [0.0; NSTATE];
        (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (omega, sdot, omega, v.x, v.y);
        (dy[OMEGA], dy[VX], dy[VY]) = (wdot, vdot.x, vdot.y);
        Rates { dy, lambda: -nn.dot(&force), tau: t.dot(&force) }
    }
}

/// A sliding normal-force coefficient below this fraction of the
/// frictionless one (which is >= 1 in these units) counts as the Painleve
/// inconsistency: the force needed would exceed 1e9 times the frictionless one.
const PAINLEVE_TOL: f64 = 1e-9;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::object::Feature;
    use crate::mechanics::{initial_state, ContactStart};

    use crate::mechanics::test_util::*;

    #[test]
    fn disk_polygon_fast_path_matches_general_system() {
        let f = Finger::disk(0.01).unwrap();
        let o = heptagon();
        let mut rng = Lcg(7);
        for mu in [0.0, 0.3] {
            for k in 0..200 {
                let edge = k % 7;
                let (y, vf, af) = random_state(&mut rng, &f, &o, edge);
                let fast = Pusher::new(&f, &o, edge, mu, 9.81, true).unwrap();
                let gen = Pusher::new(&f, &o, edge, mu, 9.81, false).unwrap();
                assert!(fast.uses_fast_path() && !gen.uses_fast_path());
                let (a, b) = (
                    fast.rates(&y, vf, af, ContactMode::Frictionless).unwrap(),
                    gen.rates(&y, vf, af, ContactMode::Frictionless).unwrap(),
                );
                assert!(close(&a.dy, &b.dy, 1e-12), "mu {mu} edge {edge}: {:?} vs {:?}", a.dy, b.dy);
                assert!((a.lambda - b.lambda).abs() <= 1e-12 * (a.lambda.abs() + 1.0));
            }
        }
    }

    /// The paper's eliminated form: (9) as corrected in equations.md and (10),
    /// with Gamma of (11) written through I1, I2 (17).
    fn paper_9_10(p: &Pusher, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> (f64, Vec2) {
        let fl = p.finger.local(y[U]);
        let bl = p.feature.local(y[S]);
        let th = y[THETA];
        let (rb, rb1) = (rotate(th, bl.p), rotate(th, bl.d1));
        let (a1, a2) = (fl.d1, fl.d2);
        let (v, w) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
        let (udot, sdot) = p.contact_rates(y, vf);
        let mp = p.object.mass;
        let rho2 = mp.rho * mp.rho;
        let fi = p.object.friction_integrals(rotate(-th, v), w);
        let bb = bl.d1.dot(&bl.p);
        // Gamma = R beta' x (I2 z) + (beta'.beta) R I1.
        let gamma = Vec2::new(rb1.y, -rb1.x) * fi.i2 + rotate(th, fi.i1) * bb;
        let mug = p.k * mp.area;
        let lhs = a1.dot(&rb) + rho2 * a1.dot(&rb1) / bb;
        let rhs = udot * cross(a2, vf - v) + cross(a1, af)
            - (udot * a2.dot(&rb) + a1.dot(&(perp(rb) * w + rb1 * sdot))) * w
            + mug * cross(a1, gamma) / (mp.area * bb);
        let wdot = rhs / lhs;
        let vdot = (perp(rb1) * (rho2 * wdot) - gamma * (mug / mp.area)) / bb;
        (wdot, vdot)
    }

    #[test]
    fn general_system_agrees_with_the_papers_eqs_9_and_10() {
        let fingers = [
            Finger::disk(0.01).unwrap(),
            Finger::ellipse(0.015, 0.009, 0.3).unwrap(),
            Finger::line(Vec2::new(0.2, 1.0)).unwrap(),
        ];
        let objects = [heptagon(), Object::ellipse(0.03, 0.015, 0.2).unwrap()];
        let mut rng = Lcg(11);
        let mut checked = 0;
        for f in &fingers {
            for o in &objects {
                if matches!(f, Finger::Line { .. }) && matches!(o.shape, ObjectShape::Polygon(_)) {
                    continue;
                }
                for k in 0..60 {
                    let edge = k % o.n_features();
                    let (y, vf, af) = random_state(&mut rng, f, o, edge);
                    let p = Pusher::new(f, o, edge, 0.3, 9.81, false).unwrap();
                    let bl = p.feature.local(y[S]);
                    // (9)-(10) divide by beta'.beta; stay away from its zero.
                    if bl.d1.dot(&bl.p).abs() < 0.05 * bl.d1.norm() * bl.p.norm() {
                        continue;
                    }
                    let r = p.rates(&y, vf, af, ContactMode::Frictionless).unwrap();
                    let (wdot, vdot) = paper_9_10(&p, &y, vf, af);
                    assert!(
                        close(&[r.dy[OMEGA] * 0.03, r.dy[VX], r.dy[VY]], &[wdot * 0.03, vdot.x, vdot.y], 1e-10),
                        "{:?} vs {wdot} {vdot:?}",
                        r.dy
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 150);
    }

    #[test]
    fn normal_through_centroid_needs_no_special_case() {
        // A rectangle pushed at the foot of the perpendicular from its centroid:
        // beta'.beta = 0. It translates without turning, and the rates are
        // continuous through s = 0.
        let o = Object::polygon(
            &[Vec2::new(-0.02, -0.01), Vec2::new(0.02, -0.01), Vec2::new(0.02, 0.01), Vec2::new(-0.02, 0.01)],
            1.0,
        )
        .unwrap();
        let f = Finger::disk(0.01).unwrap();
        for fast in [true, false] {
            let p = Pusher::new(&f, &o, 0, 0.3, 9.81, fast).unwrap();
            let at = |s: f64| {
                let start = ContactStart {
                    finger_vel: Vec2::new(0.0, 0.05),
                    ..ContactStart::at_rest(0, s, std::f64::consts::FRAC_PI_2)
                };
                let y = initial_state(&f, &o, &start).unwrap();
                p.rates(&y, Vec2::new(0.0, 0.05), Vec2::new(0.0, 0.3), ContactMode::Frictionless).unwrap()
            };
            let r0 = at(0.0);
            assert!(r0.dy[OMEGA].abs() < 1e-12, "omega_dot {}", r0.dy[OMEGA]);
            assert!((r0.dy[VY] - 0.3).abs() < 1e-12 && r0.dy[VX].abs() < 1e-12);
            let r1 = at(1e-12);
            assert!(close(&r0.dy, &r1.dy, 1e-6));
        }
    }

    #[test]
    fn motion_does_not_depend_on_the_mass() {
        let f = Finger::ellipse(0.015, 0.009, 0.3).unwrap();
        let (o1, o2) = (Object::ellipse(0.03, 0.015, 0.01).unwrap(), Object::ellipse(0.03, 0.015, 50.0).unwrap());
        let mut rng = Lcg(3);
        for _ in 0..20 {
            let (y, vf, af) = random_state(&mut rng, &f, &o1, 0);
            let r1 =
                Pusher::new(&f, &o1, 0, 0.3, 9.81, true).unwrap().rates(&y, vf, af, ContactMode::Frictionless).unwrap();
            let r2 =
                Pusher::new(&f, &o2, 0, 0.3, 9.81, true).unwrap().rates(&y, vf, af, ContactMode::Frictionless).unwrap();
            assert_eq!(r1, r2);
        }
    }

    #[test]
    fn start_from_rest_solves_the_friction_fixed_point() {
        let f = Finger::disk(0.01).unwrap();
        let o = heptagon();
        for edge in 0..7 {
            let feat = o.feature(edge).unwrap();
            let (lo, hi) = feat.range().unwrap();
            for s in [lo * 0.7, 0.3 * lo + 0.7 * hi, 0.0] {
                let y = initial_state(&f, &o, &ContactStart::at_rest(edge, s, 1.2)).unwrap();
                let af = Vec2::new(1.2f64.cos(), 1.2f64.sin()) * 0.25;
                let p = Pusher::new(&f, &o, edge, 0.3, 9.81, true).unwrap();
                let r = p.rates(&y, Vec2::zeros(), af, ContactMode::Frictionless).unwrap();
                assert!(r.lambda > 0.0);
                // Friction evaluated at the accelerations found reproduces them.
                let fr = p.friction_terms(y[THETA], Vec2::new(r.dy[VX], r.dy[VY]), r.dy[OMEGA]);
                let again = p.rates_general(&y, Vec2::zeros(), af, Some(fr), ContactMode::Frictionless).unwrap();
                assert!(close(&again.dy, &r.dy, 1e-11), "{:?} vs {:?}", again.dy, r.dy);
                // Just after the start, the velocity's friction equals it (continuity).
                let eps = 1e-9;
                let mut y2 = y;
                (y2[VX], y2[VY], y2[OMEGA]) = (r.dy[VX] * eps, r.dy[VY] * eps, r.dy[OMEGA] * eps);
                let r2 = p.rates(&y2, af * eps, af, ContactMode::Frictionless).unwrap();
                assert!(close(&r2.dy[5..], &r.dy[5..], 1e-6));
                // And friction slows the start compared with no friction.
                let p0 = Pusher::new(&f, &o, edge, 0.0, 9.81, true).unwrap();
                let r0 = p0.rates(&y, Vec2::zeros(), af, ContactMode::Frictionless).unwrap();
                assert!(r.lambda > r0.lambda);
            }
        }
    }

    #[test]
    fn feature_kinematics_of_an_ellipse_match_curvature_form() {
        // (14)-(15): with unit-speed curves, u_dot = (omega + k_b t.w)/(k_a + k_b).
        let f = Finger::ellipse(0.02, 0.01, 0.4).unwrap();
        let o = Object::ellipse(0.03, 0.015, 1.0).unwrap();
        let mut rng = Lcg(5);
        for _ in 0..50 {
            let (y, vf, _) = random_state(&mut rng, &f, &o, 0);
            let p = Pusher::new(&f, &o, 0, 0.0, 9.81, true).unwrap();
            let (udot, sdot) = p.contact_rates(&y, vf);
            let fl = f.local(y[U]);
            let Feature::Ellipse { .. } = p.feature else { panic!() };
            let bl = p.feature.local(y[S]);
            let (ka, kb) = (fl.curvature(), bl.curvature());
            let rb = rotate(y[THETA], bl.p);
            let w = Vec2::new(y[VX], y[VY]) + perp(rb) * y[OMEGA] - vf;
            let t = fl.d1.normalize();
            let ud = (y[OMEGA] + kb * t.dot(&w)) / (ka + kb);
            let sd = (-y[OMEGA] + ka * t.dot(&w)) / (ka + kb);
            assert!((udot * fl.d1.norm() - ud).abs() < 1e-12 * (1.0 + ud.abs()));
            assert!((sdot * bl.d1.norm() - sd).abs() < 1e-12 * (1.0 + sd.abs()));
        }
    }
}
