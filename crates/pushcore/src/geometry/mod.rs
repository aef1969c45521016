//! Finger and object boundaries, and the object's mass properties.
//!
//! Every boundary is a set of smooth *features* parametrised counter-clockwise
//! (interior on the left): one periodic feature for a disk or an ellipse, one
//! straight feature per polygon edge, one infinite feature for a line finger.
//! The mechanics is written against [`Local`] (point and first two
//! derivatives at a parameter), never against a concrete shape.

pub mod finger;
pub mod object;
pub mod polygon;

pub use finger::Finger;
pub use object::{MassProperties, Object, ObjectShape};
pub use polygon::Polygon;

use crate::{cross, Vec2};

/// A boundary point with its first and second derivatives with respect to
/// the feature's own parameter (not unit speed in general).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Local {
    pub p: Vec2,
    pub d1: Vec2,
    pub d2: Vec2,
}

impl Local {
    /// Signed curvature `(d1 x d2)/|d1|^3`, positive where the curve bends
    /// towards its interior (convex boundary).
    pub fn curvature(&self) -> f64 {
        cross(self.d1, self.d2) / self.d1.norm().powi(3)
    }

    /// Unit outward normal `(d1_y, -d1_x)/|d1|` (the interior is on the left).
    pub fn outward_normal(&self) -> Vec2 {
        Vec2::new(self.d1.y, -self.d1.x) / self.d1.norm()
    }
}

/// A smooth boundary feature: evaluation at a parameter.
pub trait Curve {
    fn local(&self, t: f64) -> Local;
    /// The parameter interval of the feature, `None` when it is periodic or
    /// unbounded (then no end of feature can be reached).
    fn range(&self) -> Option<(f64, f64)>;
}

/// A convex region given by its support function `h(d) = max_{p in region} p.d`
/// (`d` need not be unit; `h` is positively homogeneous of degree 1).
pub trait Support {
    fn support(&self, d: Vec2) -> f64;
}

/// Chord of a ray with a convex region: the ray `o + lambda d` (`d` unit) is
/// inside for `lambda` in the returned interval, if it meets the region.
pub trait RayChord {
    fn ray_chord(&self, o: Vec2, d: Vec2) -> Option<(f64, f64)>;
}

/// Roots `(l1, l2)`, `l1 <= l2`, of `|o + l d|^2 = 1` for unit `d`: the chord
/// of a ray with the unit disk, computed without cancellation.
pub(crate) fn unit_disk_chord(o: Vec2, d: Vec2) -> Option<(f64, f64)> {
    let b = o.dot(&d);
    let c = o.norm_squared() - 1.0;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let q = -(b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return Some((0.0, 0.0));
    }
    let (l1, l2) = (q, c / q);
    Some(if l1 <= l2 { (l1, l2) } else { (l2, l1) })
}
