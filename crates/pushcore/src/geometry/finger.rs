//! Fingers: a disk, an ellipse with a fixed orientation, a line (flat pusher).
//! A finger translates only; its frame is the world frame moved to the
//! finger's reference point (disk or ellipse centre, origin of the line).
//!
//! The integrator runs on each finger's own boundary parameter; [`Finger::sensor_u`]
//! converts it to the contract's `u` (polar angle of the contact about the
//! centre, or signed distance along a line finger's tangent).

use super::{unit_disk_chord, Curve, Local, RayChord, Support};
use crate::{rotate, Error, Result, Vec2};
use std::f64::consts::PI;

#[derive(Clone, Debug, PartialEq)]
pub enum Finger {
    /// `alpha(u) = r (cos u, sin u)`: the parameter is the polar angle.
    Disk { radius: f64 },
    /// `alpha(t) = R(angle) (a cos t, b sin t)`: parametric angle `t`.
    Ellipse { a: f64, b: f64, angle: f64 },
    /// `alpha(u) = u t`, `t = (-n_y, n_x)`; the object lies on the side of `n`.
    Line { normal: Vec2 },
}

impl Finger {
    pub fn disk(radius: f64) -> Result<Self> {
        positive("finger.radius", radius)?;
        Ok(Finger::Disk { radius })
    }

    pub fn ellipse(a: f64, b: f64, angle: f64) -> Result<Self> {
        positive("finger.a", a)?;
        positive("finger.b", b)?;
        finite("finger.angle", angle)?;
        Ok(Finger::Ellipse { a, b, angle })
    }

    pub fn line(normal: Vec2) -> Result<Self> {
        let n = normal.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(Error::invalid("finger.normal", "must be a finite non-zero 2-vector"));
        }
        Ok(Finger::Line { normal: normal / n })
    }

    /// The contract's sensor reading `u` at boundary parameter `t`: the polar
    /// angle in (-pi, pi] for a disk or ellipse, the distance along the
    /// tangent for a line.
    pub fn sensor_u(&self, t: f64) -> f64 {
        match *self {
            Finger::Disk { .. } => wrap_angle(t),
            Finger::Ellipse { a, b, angle } => wrap_angle(angle + (b * t.sin()).atan2(a * t.cos())),
            Finger::Line { .. } => t,
        }
    }

    /// Inverse of [`Finger::sensor_u`]: the boundary parameter for a reading.
    pub fn param_from_u(&self, u: f64) -> f64 {
        match *self {
            Finger::Disk { .. } | Finger::Line { .. } => u,
            Finger::Ellipse { a, b, angle } => {
                // Polar angle phi <-> parametric t: tan(phi) = (b/a) tan(t),
                // in the same quadrant.
                let phi = u - angle;
                (a * phi.sin()).atan2(b * phi.cos())
            }
        }
    }
}

impl Finger {
    /// A point of the finger's frame in its normalised frame: the disk or
    /// ellipse mapped to the unit disk (a line finger's frame unchanged).
    pub fn to_unit(&self, x: Vec2) -> Vec2 {
        match *self {
            Finger::Disk { radius } => x / radius,
            Finger::Ellipse { a, b, angle } => {
                let y = rotate(-angle, x);
                Vec2::new(y.x / a, y.y / b)
            }
            Finger::Line { .. } => x,
        }
    }

    /// The boundary parameter of a point on the boundary (finger frame):
    /// the normalised polar angle, or the distance along a line.
    pub fn param_at_point(&self, p: Vec2) -> f64 {
        match *self {
            Finger::Line { normal } => Vec2::new(-normal.y, normal.x).dot(&p),
            _ => {
                let q = self.to_unit(p);
                q.y.atan2(q.x)
            }
        }
    }

    /// The boundary parameter where the outward normal points along `d`
    /// (a disk or ellipse finger; 0 for a line, whose normal is fixed).
    pub fn param_with_normal(&self, d: Vec2) -> f64 {
        match *self {
            Finger::Disk { .. } => d.y.atan2(d.x),
            Finger::Ellipse { a, b, angle } => {
                let e = rotate(-angle, d);
                (b * e.y).atan2(a * e.x)
            }
            Finger::Line { .. } => 0.0,
        }
    }
}

impl Curve for Finger {
    fn local(&self, t: f64) -> Local {
        match *self {
            Finger::Disk { radius: r } => {
                let (s, c) = t.sin_cos();
                Local { p: Vec2::new(r * c, r * s), d1: Vec2::new(-r * s, r * c), d2: Vec2::new(-r * c, -r * s) }
            }
            Finger::Ellipse { a, b, angle } => {
                let (s, c) = t.sin_cos();
                Local {
                    p: rotate(angle, Vec2::new(a * c, b * s)),
                    d1: rotate(angle, Vec2::new(-a * s, b * c)),
                    d2: rotate(angle, Vec2::new(-a * c, -b * s)),
                }
            }
            Finger::Line { normal: n } => {
                let tan = Vec2::new(-n.y, n.x);
                Local { p: tan * t, d1: tan, d2: Vec2::zeros() }
            }
        }
    }

    fn range(&self) -> Option<(f64, f64)> {
        None
    }
}

impl Support for Finger {
    fn support(&self, d: Vec2) -> f64 {
        match *self {
            Finger::Disk { radius } => radius * d.norm(),
            Finger::Ellipse { a, b, angle } => {
                let e = rotate(-angle, d);
                (a * a * e.x * e.x + b * b * e.y * e.y).sqrt()
            }
            // A half-plane {p : p.n <= 0}: bounded only along n.
            Finger::Line { normal } => {
                let along = d.dot(&normal);
                if (d - normal * along).norm() <= 1e-15 * d.norm() && along >= 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                }
            }
        }
    }
}

impl RayChord for Finger {
    fn ray_chord(&self, o: Vec2, d: Vec2) -> Option<(f64, f64)> {
        match *self {
            Finger::Disk { radius } => unit_disk_chord(o / radius, d).map(|(l1, l2)| (l1 * radius, l2 * radius)),
            Finger::Ellipse { a, b, angle } => {
                let m = |x: Vec2| {
                    let y = rotate(-angle, x);
                    Vec2::new(y.x / a, y.y / b)
                };
                let (om, dm) = (m(o), m(d));
                let k = dm.norm();
                unit_disk_chord(om, dm / k).map(|(l1, l2)| (l1 / k, l2 / k))
            }
            Finger::Line { normal } => {
                let (po, pd) = (o.dot(&normal), d.dot(&normal));
                if pd == 0.0 {
                    (po <= 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY))
                } else if pd > 0.0 {
                    Some((f64::NEG_INFINITY, -po / pd))
                } else {
                    Some((-po / pd, f64::INFINITY))
                }
            }
        }
    }
}

/// Angle wrapped to (-pi, pi].
pub fn wrap_angle(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI {
        y - 2.0 * PI
    } else {
        y
    }
}

/// Distance from `x` to the segment `p q` (a brute-force check for tests).
#[cfg(test)]
pub(crate) fn point_segment_distance(x: Vec2, p: Vec2, q: Vec2) -> f64 {
    let d = q - p;
    let l2 = d.norm_squared();
    let t = if l2 > 0.0 { ((x - p).dot(&d) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (p + d * t - x).norm()
}

pub(crate) fn positive(field: &str, x: f64) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be a finite positive number, got {x}")))
    }
}

pub(crate) fn finite(field: &str, x: f64) -> Result<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be a finite number, got {x}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(f: &Finger, t: f64) {
        let h = 1e-6;
        let (lm, l0, lp) = (f.local(t - h), f.local(t), f.local(t + h));
        assert!(((lp.p - lm.p) / (2.0 * h) - l0.d1).norm() < 1e-8);
        assert!(((lp.d1 - lm.d1) / (2.0 * h) - l0.d2).norm() < 1e-8);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for f in [
            Finger::disk(0.01).unwrap(),
            Finger::ellipse(0.02, 0.01, 0.3).unwrap(),
            Finger::line(Vec2::new(0.3, 1.0)).unwrap(),
        ] {
            for k in 0..12 {
                fd_check(&f, -3.0 + 0.5 * k as f64);
            }
        }
    }

    #[test]
    fn sensor_u_is_polar_angle_and_inverts() {
        let f = Finger::ellipse(0.02, 0.01, 0.7).unwrap();
        for k in 0..40 {
            let t = -6.0 + 0.3 * k as f64;
            let p = f.local(t).p;
            let u = f.sensor_u(t);
            assert!((wrap_angle(p.y.atan2(p.x) - u)).abs() < 1e-13);
            let t2 = f.param_from_u(u);
            assert!((f.local(t2).p - p).norm() < 1e-14, "t={t} t2={t2}");
        }
    }

    #[test]
    fn boundary_is_counter_clockwise_with_outward_normal() {
        // Outward normal points away from the reference point for disk/ellipse.
        for f in [Finger::disk(0.01).unwrap(), Finger::ellipse(0.03, 0.01, -0.4).unwrap()] {
            for k in 0..8 {
                let l = f.local(0.8 * k as f64);
                assert!(l.outward_normal().dot(&l.p) > 0.0);
                assert!(l.curvature() > 0.0);
                let h = f.support(l.outward_normal());
                assert!((h - l.p.dot(&l.outward_normal())).abs() < 1e-15);
            }
        }
        let f = Finger::line(Vec2::new(0.0, 2.0)).unwrap();
        assert!((f.local(0.0).outward_normal() - Vec2::new(0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(Finger::disk(-1.0).unwrap_err().to_string().contains("finger.radius"));
        assert!(Finger::disk(f64::NAN).is_err());
        assert!(Finger::ellipse(1.0, 0.0, 0.0).unwrap_err().to_string().contains("finger.b"));
        assert!(Finger::line(Vec2::zeros()).unwrap_err().to_string().contains("finger.normal"));
    }
}
