//! Finger-object (contact) friction, Section 5: the contact modes and the
//! hypothesis-and-test that picks one.
//!
//! Sign convention: the contact force on the object per unit mass is
//! `F = lambda n + tau t`, `n` the unit normal into the object, `t` the unit
//! finger tangent `alpha'/|alpha'|` (the direction in which `u` grows). The
//! slip is `t . w`, `w` the velocity of the object's material point at the
//! contact relative to the finger.
//!
//! The rule, applied whenever the mode must be chosen (the start, and every
//! instant the slip reaches zero):
//! 1. with nonzero slip the contact slides, its friction opposing the slip;
//! 2. with zero slip, solve the rolling hypothesis (33)-(35); if its force
//!    lies in the cone, `|tau| <= mu_c lambda`, the contact rolls;
//! 3. otherwise it slides with the force on the cone edge on the side the
//!    rolling force leaves it, `tau = sign(tau_rolling) mu_c lambda` (for a
//!    single contact with positive contact inertia this is the only
//!    consistent sliding direction; ties, a force on the cone's edge to
//!    [`CONE_TOL`], go to rolling).
//!
//! Switches: rolling -> sliding when `|tau|` reaches `mu_c lambda`; sliding
//! -> (rule 2-3) when the slip reaches zero. Both are located events.

use super::dynamics::{Pusher, Rates};
use super::NSTATE;
use crate::geometry::Curve;
use crate::{Result, Vec2};

/// How the finger's contact force is constrained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactMode {
    /// No contact friction: the force is normal (4).
    Frictionless,
    /// No slip (34): the force anywhere in the cone (33).
    Rolling,
    /// Slip: the force on the cone edge (44), `tau = sigma mu_c lambda`,
    /// `sigma = +1` or `-1` (opposite to the slip).
    Sliding { sigma: f64 },
}

impl ContactMode {
    pub fn is_sliding(self) -> bool {
        matches!(self, ContactMode::Sliding { .. })
    }
}

/// Slip speeds below this (m/s) at a mode decision count as zero: the slip
/// of a rolling contact drifts by integration error only (~1e-12 m/s at the
/// default tolerances), a real slip is many orders larger.
pub const ZERO_SLIP: f64 = 1e-10;

/// A rolling force within this of its cone's edge, `|tau| <= mu_c lambda +
/// CONE_TOL (1 + |lambda|)` (N/kg: 1e-12 of forces of order 1, roundoff
/// some 1e-16), lies in the cone. On the edge itself (a push whose force
/// ratio is exactly `mu_c`) rolling and sliding with zero slip
/// acceleration are both consistent, and rolling is the choice: roundoff
/// must not decide between them.
pub const CONE_TOL: f64 = 1e-12;

/// The cone's tolerance [`CONE_TOL`] for a normal force `lambda` (N/kg).
pub fn cone_tol(lambda: f64) -> f64 {
    CONE_TOL * (1.0 + lambda.abs())
}

/// A rolling run that starts with its force on the cone's edge (to
/// [`CONE_TOL`]) slides only once the force leaves the cone by more than
/// this, relative to the normal force as `CONE_TOL` is: the force stays on
/// the edge to the integration's drift (and a two-point contact's to its
/// second gap's stabilisation, some 1e-12 over a push), which must not
/// make it flip. Far below any physical threshold.
pub const CONE_HOLD: f64 = 1e-9;

impl Pusher<'_> {
    /// Rules 2-3 at zero slip: the mode and its rates.
    pub fn resolve_mode(&self, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> Result<(ContactMode, Rates)> {
        if self.mu_c == 0.0 {
            return Ok((ContactMode::Frictionless, self.rates(y, vf, af, ContactMode::Frictionless)?));
        }
        let r = self.rates(y, vf, af, ContactMode::Rolling)?;
        // lambda <= 0 means the push lets go: contact breaks in any mode.
        if r.lambda <= 0.0 || r.tau.abs() <= self.mu_c * r.lambda + cone_tol(r.lambda) {
            return Ok((ContactMode::Rolling, r));
        }
        let mode = ContactMode::Sliding { sigma: r.tau.signum() };
        Ok((mode, self.rates(y, vf, af, mode)?))
    }

    /// The mode for a state: rule 1 if the slip is nonzero, else rules 2-3.
    pub fn mode_for_state(&self, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> Result<(ContactMode, Rates)> {
        let slip = self.slip(y, vf);
        if self.mu_c > 0.0 && slip.abs() > ZERO_SLIP {
            let mode = ContactMode::Sliding { sigma: -slip.signum() };
            return Ok((mode, self.rates(y, vf, af, mode)?));
        }
        self.resolve_mode(y, vf, af)
    }

    /// Theorem 8: for the disk-polygon system sliding on this edge loses
    /// local observability when `tan(phi) = mu_c = (r + h)/rho`. Returns the
    /// relative distance `|mu_c - (r+h)/rho| / ((r+h)/rho)` from that case
    /// (`None` when the pair is not disk-polygon or `mu_c = 0`).
    pub fn theorem8_distance(&self) -> Option<f64> {
        let (r, h) = self.disk_edge()?;
        if self.mu_c == 0.0 {
            return None;
        }
        let critical = (r + h) / self.rho2().sqrt();
        Some((self.mu_c - critical).abs() / critical.abs().max(f64::MIN_POSITIVE))
    }
}

/// Remove the slip from a state exactly: the object's velocity loses its
/// component `slip t` (a change of the size of the located event's error).
pub fn remove_slip(p: &Pusher, y: &mut [f64; NSTATE], vf: Vec2) {
    use super::idx::*;
    let fl = p.finger.local(y[U]);
    let t = fl.d1 / fl.d1.norm();
    let slip = p.slip(y, vf);
    y[VX] -= slip * t.x;
    y[VY] -= slip * t.y;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Finger, Object, ObjectShape};
    use crate::mechanics::idx::*;
    use crate::mechanics::test_util::*;
    use crate::{cross, perp, rotate};

    /// A random state of `random_state` with the slip removed: a rolling state.
    fn rolling_state(rng: &mut Lcg, f: &Finger, o: &Object, edge: usize, p: &Pusher) -> ([f64; NSTATE], Vec2, Vec2) {
        let (mut y, vf, af) = random_state(rng, f, o, edge);
        remove_slip(p, &mut y, vf);
        (y, vf, af)
    }

    fn pairs() -> Vec<(Finger, Object)> {
        let mut v = Vec::new();
        for f in [
            Finger::disk(0.01).unwrap(),
            Finger::ellipse(0.015, 0.009, 0.3).unwrap(),
            Finger::line(Vec2::new(0.2, 1.0)).unwrap(),
        ] {
            for o in [heptagon(), Object::ellipse(0.03, 0.015, 0.2).unwrap()] {
                if !(matches!(f, Finger::Line { .. }) && matches!(o.shape, ObjectShape::Polygon(_))) {
                    v.push((f.clone(), o));
                }
            }
        }
        v
    }

    #[test]
    fn rolling_fast_path_42_matches_general_system() {
        let f = Finger::disk(0.01).unwrap();
        let o = heptagon();
        let mut rng = Lcg(17);
        for mu in [0.0, 0.3] {
            for k in 0..200 {
                let edge = k % 7;
                let fast = Pusher::new(&f, &o, edge, mu, 9.81, true).unwrap().with_contact_friction(0.5).unwrap();
                let gen = Pusher::new(&f, &o, edge, mu, 9.81, false).unwrap().with_contact_friction(0.5).unwrap();
                let (y, vf, af) = rolling_state(&mut rng, &f, &o, edge, &gen);
                let a = fast.rates(&y, vf, af, ContactMode::Rolling).unwrap();
                let b = gen.rates(&y, vf, af, ContactMode::Rolling).unwrap();
                assert!(close(&a.dy, &b.dy, 1e-11), "mu {mu} edge {edge}: {:?} vs {:?}", a.dy, b.dy);
                assert!((a.lambda - b.lambda).abs() <= 1e-11 * (a.lambda.abs() + a.tau.abs() + 1.0));
                assert!((a.tau - b.tau).abs() <= 1e-11 * (a.lambda.abs() + a.tau.abs() + 1.0));
            }
        }
    }

    /// Proposition 5 as printed: (38) for omega_dot, and the no-slip
    /// acceleration (39) for v_dot, against the multiplier formulation.
    #[test]
    fn rolling_general_system_agrees_with_the_papers_eq_38() {
        let mut rng = Lcg(23);
        for (f, o) in pairs() {
            for k in 0..60 {
                let edge = k % o.n_features();
                let p = Pusher::new(&f, &o, edge, 0.3, 9.81, false).unwrap().with_contact_friction(1.0).unwrap();
                let (y, vf, af) = rolling_state(&mut rng, &f, &o, edge, &p);
                assert!(p.slip(&y, vf).abs() < 1e-15);
                let r = p.rates(&y, vf, af, ContactMode::Rolling).unwrap();
                let bl = p.feature.local(y[S]);
                let th = y[THETA];
                let (rb, rb1) = (rotate(th, bl.p), rotate(th, bl.d1));
                let (v, w) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
                let (_, sdot) = p.contact_rates(&y, vf);
                let (f1, f2) = p.friction_terms(th, v, w);
                // (mu g/A) int R(beta - p) x vhat = R beta x (k R I1) - k I2.
                let fr = cross(rb, f1) - f2 * p.rho2();
                let wdot = (cross(rb, af) - bl.p.dot(&bl.d1) * w * sdot + fr) / (bl.p.norm_squared() + p.rho2());
                let vdot = af - perp(rb) * wdot + rb * (w * w) - perp(rb1) * (w * sdot);
                let scale = 0.03;
                assert!(
                    close(&[r.dy[OMEGA] * scale, r.dy[VX], r.dy[VY]], &[wdot * scale, vdot.x, vdot.y], 1e-10),
                    "{:?} vs {wdot} {vdot:?}",
                    r.dy
                );
            }
        }
    }

    /// Sliding: the force lies on the cone edge, and the accelerations obey
    /// Newton-Euler with it and keep the normal velocity constraint, as in
    /// the frictionless system with the force direction turned by phi.
    #[test]
    fn sliding_force_is_on_the_cone_edge_and_keeps_contact() {
        let mut rng = Lcg(29);
        let mu_c = 0.4;
        for (f, o) in pairs() {
            for k in 0..40 {
                let edge = k % o.n_features();
                let p = Pusher::new(&f, &o, edge, 0.3, 9.81, false).unwrap().with_contact_friction(mu_c).unwrap();
                let (y, vf, af) = random_state(&mut rng, &f, &o, edge);
                for sigma in [1.0, -1.0] {
                    let Ok(r) = p.rates(&y, vf, af, ContactMode::Sliding { sigma }) else { continue };
                    assert!((r.tau - sigma * mu_c * r.lambda).abs() <= 1e-14 * r.lambda.abs().max(1.0));
                    // The normal acceleration of the contact equals that of
                    // the frictionless system (both keep contact): compare
                    // the normal-constraint residual by finite differences
                    // of the gap rate along the flow.
                    let h = 1e-7;
                    let gap_rate = |y: &[f64; NSTATE], vf: Vec2| {
                        let fl = p.finger.local(y[U]);
                        let rb = rotate(y[THETA], p.feature.local(y[S]).p);
                        let n = Vec2::new(fl.d1.y, -fl.d1.x) / fl.d1.norm();
                        n.dot(&(Vec2::new(y[VX], y[VY]) + perp(rb) * y[OMEGA] - vf))
                    };
                    let mut yp = y;
                    for (yi, dyi) in yp.iter_mut().zip(&r.dy) {
                        *yi += h * dyi;
                    }
                    let d = (gap_rate(&yp, vf + af * h) - gap_rate(&y, vf)) / h;
                    let scale = af.norm() + r.lambda.abs() + 1.0;
                    assert!(d.abs() < 1e-5 * scale, "normal acceleration {d}");
                }
            }
        }
    }

    #[test]
    fn rolling_keeps_the_slip_rate_zero() {
        let mut rng = Lcg(31);
        for (f, o) in pairs() {
            for k in 0..40 {
                let edge = k % o.n_features();
                let p = Pusher::new(&f, &o, edge, 0.3, 9.81, true).unwrap().with_contact_friction(1.0).unwrap();
                let (y, vf, af) = rolling_state(&mut rng, &f, &o, edge, &p);
                let r = p.rates(&y, vf, af, ContactMode::Rolling).unwrap();
                // Central difference of the slip along the flow.
                let h = 1e-6;
                let step = |sgn: f64| {
                    let mut z = y;
                    for (zi, dyi) in z.iter_mut().zip(&r.dy) {
                        *zi += sgn * h * dyi;
                    }
                    p.slip(&z, vf + af * (sgn * h))
                };
                let rate = (step(1.0) - step(-1.0)) / (2.0 * h);
                assert!(rate.abs() < 1e-6 * (af.norm() + 1.0), "slip rate {rate}");
            }
        }
    }

    #[test]
    fn mode_rule_rolls_inside_the_cone_and_slides_outside() {
        let f = Finger::disk(0.01).unwrap();
        let o = heptagon();
        let mut rng = Lcg(37);
        let (mut rolled, mut slid) = (0, 0);
        for k in 0..200 {
            let edge = k % 7;
            let mu_c = [0.02, 0.1, 0.5][k % 3];
            let p = Pusher::new(&f, &o, edge, 0.3, 9.81, true).unwrap().with_contact_friction(mu_c).unwrap();
            let (y, vf, af) = rolling_state(&mut rng, &f, &o, edge, &p);
            let roll = p.rates(&y, vf, af, ContactMode::Rolling).unwrap();
            if roll.lambda <= 0.0 {
                continue;
            }
            let (mode, r) = p.resolve_mode(&y, vf, af).unwrap();
            match mode {
                ContactMode::Rolling => {
                    rolled += 1;
                    assert!(roll.tau.abs() <= mu_c * roll.lambda);
                }
                ContactMode::Sliding { sigma } => {
                    slid += 1;
                    assert_eq!(sigma, roll.tau.signum());
                    // Consistency: the slip it starts has the sign that the
                    // friction opposes (slip acceleration against sigma).
                    let h = 1e-7;
                    let mut z = y;
                    for (zi, dyi) in z.iter_mut().zip(&r.dy) {
                        *zi += h * dyi;
                    }
                    let accel = p.slip(&z, vf + af * h) / h;
                    assert!(-sigma * accel > -1e-6, "slip accel {accel} with sigma {sigma}");
                }
                ContactMode::Frictionless => unreachable!(),
            }
        }
        assert!(rolled > 20 && slid > 20, "rolled {rolled}, slid {slid}");
    }

    #[test]
    fn theorem8_case_is_detected() {
        let f = Finger::disk(0.01).unwrap();
        let o = heptagon();
        let p = Pusher::new(&f, &o, 2, 0.3, 9.81, true).unwrap();
        let (r, h) = p.disk_edge().unwrap();
        let critical = (r + h) / p.rho2().sqrt();
        let q = p.clone().with_contact_friction(critical).unwrap();
        assert!(q.theorem8_distance().unwrap() < 1e-12);
        assert!(p.clone().with_contact_friction(critical * 1.1).unwrap().theorem8_distance().unwrap() > 0.09);
        assert!(p.theorem8_distance().is_none());
    }
}
