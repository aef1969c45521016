//! Contact kinematics and pushing dynamics (seed paper Section 2).
//!
//! The state integrated is `y = (u, s, theta, x, y, omega, v_x, v_y)`: the
//! finger's boundary parameter at the contact, the object's (edge `s` or
//! ellipse angle), the object's world pose and velocities. `u` and `s` follow
//! the contact kinematics (7)-(8); the pose follows the velocities, so the
//! drift between the integrated pose and the contact's measures how well the
//! two stay consistent (`SimStats::max_drift`).

pub mod contact;
pub mod contact_friction;
pub mod dynamics;
pub mod finger_motion;
pub mod initial_motion;
pub mod points;
#[cfg(test)]
pub(crate) mod test_util;

pub use contact::{initial_state, ContactStart};
pub use contact_friction::ContactMode;
pub use dynamics::{Pusher, Rates};
pub use finger_motion::FingerMotion;

/// Indices into the state vector.
pub mod idx {
    pub const U: usize = 0;
    pub const S: usize = 1;
    pub const THETA: usize = 2;
    pub const X: usize = 3;
    pub const Y: usize = 4;
    pub const OMEGA: usize = 5;
    pub const VX: usize = 6;
    pub const VY: usize = 7;
}

/// Length of the state vector.
pub const NSTATE: usize = 8;
