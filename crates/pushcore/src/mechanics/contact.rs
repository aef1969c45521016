//! Contact geometry: the object pose implied by a contact, and the state
//! from the contract's contact coordinates.

use super::NSTATE;
use crate::geometry::{Curve, Finger, Object};
use crate::{perp, rotate, Error, Result, Vec2};
use std::f64::consts::PI;

/// Orientation making the object's tangent `beta'(s)` antiparallel to the
/// finger's `alpha'(u)` (eq 6: opposite normals).
pub fn contact_orientation(alpha1: Vec2, beta1: Vec2) -> f64 {
    alpha1.y.atan2(alpha1.x) + PI - beta1.y.atan2(beta1.x)
}

/// A contact in the contract's coordinates, with the object's velocity
/// relative to it and the finger's position and velocity: what
/// [`initial_state`] turns into a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactStart {
    /// Object feature (polygon edge; 0 on an ellipse) and its parameter `s`.
    pub edge: usize,
    pub s: f64,
    /// The finger reading `u` (contract coordinates).
    pub u: f64,
    /// The object's angular velocity and tangential velocity along the contact.
    pub omega: f64,
    pub v_t: f64,
    /// The finger's reference point and velocity.
    pub finger_pos: Vec2,
    pub finger_vel: Vec2,
}

impl ContactStart {
    /// The contact `(edge, s, u)` with the object at rest and the finger at
    /// rest at the origin.
    pub fn at_rest(edge: usize, s: f64, u: f64) -> Self {
        ContactStart { edge, s, u, omega: 0.0, v_t: 0.0, finger_pos: Vec2::zeros(), finger_vel: Vec2::zeros() }
    }
}

/// The state for the contact `start`. The normal velocity is the one that
/// keeps contact: the object's material point at the contact moves along
/// the normal as the finger does.
pub fn initial_state(finger: &Finger, object: &Object, start: &ContactStart) -> Result<[f64; NSTATE]> {
    let ContactStart { edge, s, u, omega, v_t, finger_pos, finger_vel } = *start;
    let up = finger.param_from_u(u);
    let fl = finger.local(up);
    let bl = object.feature(edge)?.local(s);
    let theta = crate::geometry::finger::wrap_angle(contact_orientation(fl.d1, bl.d1));
    let rb = rotate(theta, bl.p);
    let pos = finger_pos + fl.p - rb;
    let t = fl.d1.normalize();
    let n = fl.outward_normal();
    let v_n = n.dot(&finger_vel) - omega * n.dot(&perp(rb));
    let v = t * v_t + n * v_n;
    let y = [up, s, theta, pos.x, pos.y, omega, v.x, v.y];
    if y.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid("contact", "does not define a finite initial state"));
    }
    Ok(y)
}
