//! The start of a push from rest (Section 2.3, (19)-(21)).
//!
//! At rest the Coulomb friction on each element opposes that element's
//! acceleration `v_dot + omega_dot x p`, which is unknown. The friction
//! integrals are homogeneous of degree 0, so they are the ordinary `I1`, `I2`
//! evaluated at the "velocity" `(v_dot, omega_dot)`. We solve the fixed point
//! `q = G(q)`, `q = (v_dot, omega_dot)`, where `G` is the general dynamics
//! with the friction evaluated at `q`, by damped Newton's method from the
//! frictionless solution (the paper's starting guess), with a
//! central-difference Jacobian. The solution is unique: it is the minimiser
//! of the strictly convex Gauss function `1/2 q.M q + mu eta g ∫|a_p| dA`
//! under the contact constraint.

use super::contact_friction::ContactMode;
use super::dynamics::Pusher;
use super::idx::*;
use super::NSTATE;
use crate::{Error, Result, Vec2};

/// A normal force per unit mass (m/s^2) below which the frictionless start
/// is round-off, not a push: a finger moving along the contact's tangent
/// leaves ~1e-16, which Newton cannot resolve against the friction terms.
pub const LAMBDA_FLOOR: f64 = 1e-12;

/// Below this speed (m/s, rotation counted at the object's radius) an object
/// pushed far more gently than support friction decelerates it creeps: its
/// velocity's direction is below what the integrator resolves (atol 1e-9),
/// and relaxes onto the acceleration's at the rate `mu g / speed` (a stiff
/// ODE: an explicit step turns round-off into a wrong friction direction).
/// There the friction opposes the acceleration, as at rest. 1e-6 m/s leaves
/// the direction's relaxation time `speed / (mu g)` below 1e-6 s, and the
/// velocity a thousand times above the default atol once it is resolved.
pub const CREEP_SPEED: f64 = 1e-6;
/// A push creeps while the object's acceleration is below this fraction of
/// the friction terms (`|a| < 1e-2 mu g` for a translating object): above
/// it the explicit integration of the velocity's direction is stable from
/// rest, and the velocity's friction is kept.
pub const CREEP_RATIO: f64 = 1e-2;

/// The normal force per unit mass (m/s^2) reported for [`Rest::Stays`]
/// while the finger moves: the contact lets go at once (the finger moves on
/// along or away from the object, which stays put), as a pull does. A
/// finger that does not move at all leaves a resting contact (force 0).
pub const NO_PUSH: f64 = -f64::MIN_POSITIVE;

/// The support friction at a state, for the rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rest {
    /// The velocity's friction (the object moves, and does not creep).
    Moving,
    /// These friction terms (at rest, or creeping): the fixed point's.
    Friction((Vec2, f64)),
    /// At rest with no push: the finger's normal force at rest is zero to
    /// [`LAMBDA_FLOOR`] (a finger moving along the contact's tangent): the
    /// object stays put; see [`NO_PUSH`].
    Stays,
}

/// Whether the object at velocity `(v, omega)` (`len` scales `omega`) is at
/// rest or slow enough to creep ([`CREEP_SPEED`]; only under support
/// friction): where [`rest_friction`] may give a friction that is not the
/// velocity's. A speed test, cheap on the integrator's right-hand side.
pub fn may_creep(v: Vec2, omega: f64, len: f64, friction: bool) -> bool {
    let speed = v.norm() + omega.abs() * len;
    speed == 0.0 || (friction && speed < CREEP_SPEED)
}

/// The support friction at a state with object velocity `(v, omega)` when
/// it is not the velocity's: at rest, the initial motion's; creeping
/// ([`CREEP_SPEED`], [`CREEP_RATIO`]), the fixed point's at this state.
/// `friction` and `rates` as for [`solve_with`].
pub fn rest_friction<F, G>(len: f64, v: Vec2, omega: f64, friction: F, rates: G) -> Result<Rest>
where
    F: Fn(Vec2, f64) -> (Vec2, f64),
    G: Fn((Vec2, f64)) -> Result<super::Rates>,
{
    let speed = v.norm() + omega.abs() * len;
    if speed >= CREEP_SPEED {
        return Ok(Rest::Moving);
    }
    let m = solve_with(len, &friction, rates)?;
    let accel = m.v_dot.norm() + m.omega_dot.abs() * len;
    if accel == 0.0 {
        return Ok(match speed == 0.0 {
            false => Rest::Moving,
            true if m.lambda.abs() <= LAMBDA_FLOOR => Rest::Stays,
            // A pull: the contact breaks at once (the caller reads lambda).
            true => Rest::Friction((Vec2::zeros(), 0.0)),
        });
    }
    let fr = friction(m.v_dot, m.omega_dot);
    let creeping = accel < CREEP_RATIO * (fr.0.norm() + fr.1.abs() * len);
    Ok(if speed == 0.0 || creeping { Rest::Friction(fr) } else { Rest::Moving })
}

/// Accelerations at the start of motion and the normal force per unit mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialMotion {
    pub v_dot: Vec2,
    pub omega_dot: f64,
    pub lambda: f64,
}

/// The friction terms `((mu g/A) R I1, (mu g/(A rho^2)) I2)` at rest or
/// creeping ([`rest_friction`]), for [`Pusher::rates_general`].
pub fn friction_at_rest(p: &Pusher, y: &[f64; NSTATE], vf: Vec2, af: Vec2, mode: ContactMode) -> Result<Rest> {
    rest_friction(
        p.object.radius(),
        Vec2::new(y[VX], y[VY]),
        y[OMEGA],
        |v, w| p.friction_terms(y[THETA], v, w),
        |fr| p.rates_general(y, vf, af, Some(fr), mode),
    )
}

/// The fixed point for the contact mode `mode` (the finger contact's force
/// law: frictionless, rolling or sliding on one side of the cone).
pub fn solve(p: &Pusher, y: &[f64; NSTATE], vf: Vec2, af: Vec2, mode: ContactMode) -> Result<InitialMotion> {
    solve_with(
        p.object.radius(),
        |v, w| p.friction_terms(y[THETA], v, w),
        |fr| p.rates_general(y, vf, af, Some(fr), mode),
    )
}

/// The fixed point for any contact (or none): `friction(v, omega)` gives the
/// friction terms of a velocity field, `rates(friction)` the dynamics with
/// those terms; `len` scales the angular entries (m).
pub fn solve_with<F, G>(len: f64, friction: F, rates: G) -> Result<InitialMotion>
where
    F: Fn(Vec2, f64) -> (Vec2, f64),
    G: Fn((Vec2, f64)) -> Result<super::Rates>,
{
    // G(q): accelerations when the friction acts against the field q.
    // Also the size of the friction terms (m/s^2): G's round-off is
    // relative to them, not to q, which is far smaller for a tiny push.
    let g = |q: [f64; 3]| -> Result<([f64; 3], f64, f64)> {
        let (vq, wq) = (Vec2::new(q[0], q[1]), q[2] / len);
        let fr = if vq.norm() + wq.abs() * len == 0.0 { (Vec2::zeros(), 0.0) } else { friction(vq, wq) };
        let r = rates(fr)?;
        Ok(([r.dy[VX], r.dy[VY], r.dy[OMEGA] * len], r.lambda, fr.0.norm() + fr.1.abs() * len))
    };
    // Frictionless start; q is scaled so that all three entries are m/s^2.
    let r0 = rates((Vec2::zeros(), 0.0))?;
    let mut q = [r0.dy[VX], r0.dy[VY], r0.dy[OMEGA] * len];
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let scale = norm(q);
    if scale == 0.0 || r0.lambda <= LAMBDA_FLOOR {
        // No push (or a pull, or a push at round-off: a finger moving along
        // the contact's tangent): nothing moves; the caller reads lambda.
        return Ok(InitialMotion { v_dot: Vec2::zeros(), omega_dot: 0.0, lambda: r0.lambda });
    }
    let resid = |q: [f64; 3]| -> Result<([f64; 3], f64, f64)> {
        let (gq, lam, fsize) = g(q)?;
        Ok(([q[0] - gq[0], q[1] - gq[1], q[2] - gq[2]], lam, fsize))
    };
    let (mut f, mut lam, mut fsize) = resid(q)?;
    // The residual's round-off floor: G sums terms of the size of q, lambda
    // and the friction (mu g for a push far below it), each to ~1e-16. A
    // push far below the friction (creeping) converges on that floor; the
    // others on q's own scale, as they always did.
    let floor = |lam: f64, fsize: f64| scale.max(lam.abs()).max(fsize);
    let converged = |f: [f64; 3], lam: f64, fsize: f64| {
        norm(f) <= 1e-13 * scale || (scale < CREEP_RATIO * fsize && norm(f) <= 1e-13 * floor(lam, fsize))
    };
    for _ in 0..30 {
        if converged(f, lam, fsize) {
            return Ok(InitialMotion { v_dot: Vec2::new(q[0], q[1]), omega_dot: q[2] / len, lambda: lam });
        }
        // Central differences: G is smooth away from q = 0, which the
        // solution never is while the finger pushes.
        let h = 1e-6 * norm(q).max(1e-3 * scale);
        let mut jac = nalgebra::Matrix3::<f64>::identity();
        for j in 0..3 {
            let (mut qp, mut qm) = (q, q);
            qp[j] += h;
            qm[j] -= h;
            let (gp, gm) = (g(qp)?.0, g(qm)?.0);
            for i in 0..3 {
                jac[(i, j)] -= (gp[i] - gm[i]) / (2.0 * h);
            }
        }
        let rhs = nalgebra::Vector3::new(-f[0], -f[1], -f[2]);
        let step =
            jac.lu().solve(&rhs).ok_or_else(|| Error::Numerical("initial motion: singular Newton step".into()))?;
        let mut t = 1.0;
        loop {
            let qn = [q[0] + t * step[0], q[1] + t * step[1], q[2] + t * step[2]];
            let (fn_, ln, sn) = resid(qn)?;
            if norm(fn_) < norm(f) || t < 1e-6 {
                (q, f, lam, fsize) = (qn, fn_, ln, sn);
                break;
            }
            t *= 0.5;
        }
    }
    // Stalled at the round-off floor of the friction integrals: accept it.
    if norm(f) <= 1e-10 * floor(lam, fsize) {
        return Ok(InitialMotion { v_dot: Vec2::new(q[0], q[1]), omega_dot: q[2] / len, lambda: lam });
    }
    Err(Error::Numerical(format!("initial motion from rest did not converge (residual {:.3e} m/s^2)", norm(f))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Finger;
    use crate::mechanics::test_util::heptagon;
    use crate::mechanics::{initial_state, ContactStart};

    /// A push far below the friction (1e-9 .. 1e-3 m/s^2 against mu g =
    /// 2.9 m/s^2) converges: q = G(q) to the friction terms' round-off
    /// (q's own scale, 1e-13 a, lies below it), the contact pushing.
    #[test]
    fn a_push_far_below_the_friction_converges_on_the_friction_scale() {
        let f = Finger::disk(0.01).unwrap();
        let o = heptagon();
        let len = o.radius();
        for a in [1e-9, 1e-7, 1e-5, 1e-3] {
            for edge in 0..7 {
                let y = initial_state(&f, &o, &ContactStart::at_rest(edge, 0.002, 1.2)).unwrap();
                let af = Vec2::new(1.2f64.cos(), 1.2f64.sin()) * a;
                let p = Pusher::new(&f, &o, edge, 0.3, 9.81, true).unwrap();
                let m = match solve(&p, &y, Vec2::zeros(), af, ContactMode::Frictionless) {
                    Ok(m) => m,
                    Err(e) => panic!("a {a}, edge {edge}: {e}"),
                };
                let fr = p.friction_terms(y[THETA], m.v_dot, m.omega_dot);
                let r = p.rates_general(&y, Vec2::zeros(), af, Some(fr), ContactMode::Frictionless).unwrap();
                let d = Vec2::new(r.dy[VX] - m.v_dot.x, r.dy[VY] - m.v_dot.y).norm()
                    + (r.dy[OMEGA] - m.omega_dot).abs() * len;
                assert!(d <= 1e-12, "a {a}, edge {edge}: residual {d:e}");
                assert!(m.v_dot.norm() > 0.0 && m.lambda > 0.29 * 9.81, "a {a}, edge {edge}: {m:?}");
            }
        }
    }
}
