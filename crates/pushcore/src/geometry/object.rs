//! The pushed object: a simple polygon or an ellipse, with uniform mass and
//! pressure, expressed in its centroid frame.

use super::finger::positive;
use super::polygon::{Edge, Polygon};
use super::{unit_disk_chord, Curve, Local, RayChord, Support};
use crate::friction::{EllipseRegion, FrictionIntegrals, PolygonRegion, SupportRegion};
use crate::{Error, Result, Vec2};

/// Area, centroid (in the input frame) and radius of gyration about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    pub area: f64,
    pub rho: f64,
}

#[derive(Clone, Debug)]
pub enum ObjectShape {
    Polygon(Polygon),
    /// Boundary `(a cos t, b sin t)`; `s` is the parametric angle `t`.
    Ellipse {
        a: f64,
        b: f64,
    },
}

#[derive(Clone, Debug)]
enum Region {
    Polygon(PolygonRegion),
    Ellipse(EllipseRegion),
}

/// A boundary feature of the object: an edge, or the whole ellipse.
#[derive(Clone, Copy, Debug)]
pub enum Feature<'a> {
    Edge(&'a Edge),
    Ellipse { a: f64, b: f64 },
}

impl Curve for Feature<'_> {
    fn local(&self, s: f64) -> Local {
        match *self {
            Feature::Edge(e) => e.local(s),
            Feature::Ellipse { a, b } => {
                let (sn, cs) = s.sin_cos();
                Local { p: Vec2::new(a * cs, b * sn), d1: Vec2::new(-a * sn, b * cs), d2: Vec2::new(-a * cs, -b * sn) }
            }
        }
    }
    fn range(&self) -> Option<(f64, f64)> {
        match self {
            Feature::Edge(e) => e.range(),
            Feature::Ellipse { .. } => None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Object {
    pub shape: ObjectShape,
    pub mass: MassProperties,
    region: Region,
}

impl Object {
    pub fn polygon(vertices: &[Vec2], mass: f64) -> Result<Self> {
        positive("object.mass", mass)?;
        let p = Polygon::new(vertices, "object.vertices")?;
        let region = Region::Polygon(PolygonRegion::new(&p.vertices));
        let mp = MassProperties { mass, area: p.area, rho: p.rho };
        Ok(Object { shape: ObjectShape::Polygon(p), mass: mp, region })
    }

    pub fn ellipse(a: f64, b: f64, mass: f64) -> Result<Self> {
        positive("object.a", a)?;
        positive("object.b", b)?;
        positive("object.mass", mass)?;
        // Area pi a b; polar moment pi a b (a^2 + b^2)/4.
        let mp = MassProperties { mass, area: std::f64::consts::PI * a * b, rho: ((a * a + b * b) / 4.0).sqrt() };
        Ok(Object { shape: ObjectShape::Ellipse { a, b }, mass: mp, region: Region::Ellipse(EllipseRegion::new(a, b)) })
    }

    pub fn n_features(&self) -> usize {
        match &self.shape {
            ObjectShape::Polygon(p) => p.edges.len(),
            ObjectShape::Ellipse { .. } => 1,
        }
    }

    pub fn feature(&self, i: usize) -> Result<Feature<'_>> {
        match &self.shape {
            ObjectShape::Polygon(p) => p.edges.get(i).map(Feature::Edge).ok_or_else(|| {
                Error::invalid("contact.edge", format!("must be an edge index in 0..{}, got {i}", p.edges.len()))
            }),
            ObjectShape::Ellipse { a, b } => Ok(Feature::Ellipse { a: *a, b: *b }),
        }
    }

    /// `I1`, `I2` with their exact gradient and Hessian in `(v_x, v_y,
    /// omega)` (body frame); `None` for an ellipse (no jet yet).
    #[inline]
    pub fn friction_jet(&self, v: Vec2, omega: f64) -> Option<crate::friction::FrictionJet> {
        match &self.region {
            Region::Polygon(r) => Some(r.friction_jet(v, omega)),
            Region::Ellipse(_) => None,
        }
    }

    /// Support-friction integrals `I1 = ∫ vhat_p dA`, `I2 = ∫ p x vhat_p dA`
    /// (eq 18) in the body frame, origin at the centroid, for the centroid
    /// velocity `v` (m/s) and angular velocity `omega` (rad/s,
    /// counter-clockwise positive); zeros at rest. See [`crate::friction`]
    /// for the method and its accuracy.
    ///
    /// ```
    /// use pushcore::geometry::Object;
    /// use pushcore::Vec2;
    ///
    /// // A 2 cm x 2 cm square, 50 g.
    /// let v = [[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]];
    /// let square = Object::polygon(&v.map(|[x, y]| Vec2::new(x, y)), 0.05)?;
    /// let area = 4e-4;
    ///
    /// // Pure translation (eq 16): I1 = A vhat, I2 = 0.
    /// let f = square.friction_integrals(Vec2::new(0.3, 0.0), 0.0);
    /// assert!((f.i1 - Vec2::new(area, 0.0)).norm() < 1e-18 && f.i2 == 0.0);
    ///
    /// // Spinning about the centroid: no net force, and I2 has the spin's
    /// // sign (the friction torque -mu eta g I2 opposes the spin).
    /// let f = square.friction_integrals(Vec2::zeros(), 2.0);
    /// assert!(f.i1.norm() < 1e-18 && f.i2 > 0.0);
    ///
    /// // Degree-0 homogeneous in (v, omega).
    /// let a = square.friction_integrals(Vec2::new(0.01, 0.02), 1.5);
    /// let b = square.friction_integrals(Vec2::new(0.1, 0.2), 15.0);
    /// assert!((a.i1 - b.i1).norm() < 1e-17 && (a.i2 - b.i2).abs() < 1e-18);
    /// # Ok::<(), pushcore::Error>(())
    /// ```
    pub fn friction_integrals(&self, v: Vec2, omega: f64) -> FrictionIntegrals {
        match &self.region {
            Region::Polygon(r) => r.friction_integrals(v, omega),
            Region::Ellipse(r) => r.friction_integrals(v, omega),
        }
    }

    /// The centroid in the frame the object was given in (an ellipse is
    /// given about its centre).
    pub fn input_centroid(&self) -> Vec2 {
        match &self.shape {
            ObjectShape::Polygon(p) => p.centroid,
            ObjectShape::Ellipse { .. } => Vec2::zeros(),
        }
    }

    /// Largest distance of the boundary from the centroid.
    pub fn radius(&self) -> f64 {
        match &self.shape {
            ObjectShape::Polygon(p) => p.radius(),
            ObjectShape::Ellipse { a, b } => a.max(*b),
        }
    }

    pub fn is_convex(&self) -> bool {
        match &self.shape {
            ObjectShape::Polygon(p) => p.is_convex,
            ObjectShape::Ellipse { .. } => true,
        }
    }

    /// The boundary as a closed outline of points (centroid frame), for plots.
    pub fn outline(&self, n: usize) -> Vec<Vec2> {
        match &self.shape {
            ObjectShape::Polygon(p) => p.vertices.clone(),
            ObjectShape::Ellipse { a, b } => (0..n)
                .map(|k| {
                    let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                    Vec2::new(a * t.cos(), b * t.sin())
                })
                .collect(),
        }
    }
}

impl Support for Object {
    fn support(&self, d: Vec2) -> f64 {
        match &self.shape {
            ObjectShape::Polygon(p) => p.vertices.iter().map(|v| v.dot(&d)).fold(f64::NEG_INFINITY, f64::max),
            ObjectShape::Ellipse { a, b } => (a * a * d.x * d.x + b * b * d.y * d.y).sqrt(),
        }
    }
}

impl RayChord for Object {
    /// For a polygon, the first entry and the last exit along the ray (the
    /// chord of the convex hull's intersection when the polygon is convex).
    fn ray_chord(&self, o: Vec2, d: Vec2) -> Option<(f64, f64)> {
        match &self.shape {
            ObjectShape::Ellipse { a, b } => {
                let (om, dm) = (Vec2::new(o.x / a, o.y / b), Vec2::new(d.x / a, d.y / b));
                let k = dm.norm();
                unit_disk_chord(om, dm / k).map(|(l1, l2)| (l1 / k, l2 / k))
            }
            ObjectShape::Polygon(p) => {
                let n = p.vertices.len();
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for i in 0..n {
                    let (a, b) = (p.vertices[i], p.vertices[(i + 1) % n]);
                    let e = b - a;
                    let den = crate::cross(d, e);
                    if den == 0.0 {
                        continue;
                    }
                    let w = a - o;
                    let lam = crate::cross(w, e) / den;
                    let mu = crate::cross(w, d) / den;
                    if (0.0..=1.0).contains(&mu) {
                        lo = lo.min(lam);
                        hi = hi.max(lam);
                    }
                }
                (lo <= hi).then_some((lo, hi))
            }
        }
    }
}
