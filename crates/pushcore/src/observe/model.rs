//! The disk-polygon system in the observer's coordinates (Section 4.1).
//!
//! Frictionless contact, (31): `x = (u, s, omega, v_T)`; rolling contact,
//! (42): `x = (u, s, omega)`. Here `u` is the contact's polar angle on the
//! disk (the paper's `u` is the arc length `r u`), `T = (-sin u, cos u)`,
//! `N = -(cos u, sin u)`, `v_T = T . v`, and the finger's world velocity
//! `v_F` and acceleration `a_F` are known inputs. The object's orientation
//! is `theta = u + c_e` on edge `e` (tangency, eq 6), so its body-frame
//! velocity is `R(-c_e) (-v_N, v_T)` with `v_N = v_FN + s omega` (the normal
//! velocity constraint) while frictionless, and
//! `R(-c_e) (R(-u) v_F + omega (-s, h))` while rolling (41).
//!
//! The drift is evaluated on jets so that `L_f omega` comes with its exact
//! gradient and Hessian; the support-friction integrals enter through
//! [`friction_jet`] with their own exact derivatives.

use super::jet::Jet;
use super::measurement::OutputMap;
use crate::geometry::{Curve, Finger, Object, ObjectShape};
use crate::mechanics::contact::contact_orientation;
use crate::{rotate, Error, Result, Vec2};
use std::sync::Arc;

/// Which contact model the observer copies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObserverModel {
    /// (31)-(32): `(u, s, omega, v_T)`.
    Frictionless,
    /// (42)-(43): `(u, s, omega)`.
    Rolling,
}

impl ObserverModel {
    /// The model called `name` ("frictionless" or "rolling").
    pub fn from_name(name: &str) -> Option<ObserverModel> {
        match name {
            "frictionless" => Some(ObserverModel::Frictionless),
            "rolling" => Some(ObserverModel::Rolling),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            ObserverModel::Frictionless => "frictionless",
            ObserverModel::Rolling => "rolling",
        }
    }
}

/// The object's world pose `(x, y, theta)` and velocity `(vx, vy, omega)`,
/// of its centroid frame, as the simulator reports them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjectState {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
}

/// Constants of one edge hypothesis.
#[derive(Clone, Debug)]
pub struct DiskPolygon {
    pub object: Arc<Object>,
    pub edge: usize,
    pub r: f64,
    /// Signed height of the edge above the centroid.
    pub h: f64,
    pub rho2: f64,
    /// `mu g / A`.
    pub k: f64,
    /// `theta = u + c_e`.
    pub c_e: f64,
    /// The edge's range of `s`.
    pub s_range: (f64, f64),
    /// What the readings are ([`super::measurement`]).
    pub output: OutputMap,
}

impl DiskPolygon {
    pub fn new(finger: &Finger, object: Arc<Object>, edge: usize, mu: f64, g: f64) -> Result<Self> {
        let Finger::Disk { radius } = *finger else {
            return Err(Error::invalid(
                "finger.type",
                "the GHO observer is built for a disk finger (the paper's disk-polygon system)",
            ));
        };
        let ObjectShape::Polygon(p) = &object.shape else {
            return Err(Error::invalid(
                "object.type",
                "the GHO observer is built for a polygon object (the paper's disk-polygon system)",
            ));
        };
        if edge >= p.edges.len() {
            return Err(Error::invalid(
                "contact.edge",
                format!("must be < {} (the number of edges), got {edge}", p.edges.len()),
            ));
        }
        let h = p.edges[edge].h;
        let feature = object.feature(edge)?;
        let s_range = feature.range().unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        let c_e = contact_orientation(finger.local(0.0).d1, feature.local(0.0).d1);
        let mp = object.mass;
        Ok(DiskPolygon {
            object: object.clone(),
            edge,
            r: radius,
            h,
            rho2: mp.rho * mp.rho,
            k: mu * g / mp.area,
            c_e,
            s_range,
            output: OutputMap::default(),
        })
    }

    /// The same system read through `output`.
    pub fn with_output(mut self, output: OutputMap) -> Self {
        self.output = output;
        self
    }

    /// The drift `f(x)` on jets (`N` derivative variables; 0 for values
    /// only), for the finger velocity `vf`. The state has 4 slots; the
    /// rolling model ignores the fourth and returns 0 there.
    pub fn drift<const N: usize>(&self, model: ObserverModel, x: &[Jet<N>; 4], vf: Vec2) -> [Jet<N>; 4] {
        let (u, s, w) = (x[0], x[1], x[2]);
        let (su, cu) = (u.sin(), u.cos());
        let (ce_s, ce_c) = self.c_e.sin_cos();
        let rh = self.r + self.h;
        let k = Jet::constant(self.k);
        let mut out = [Jet::constant(0.0); 4];
        match model {
            ObserverModel::Frictionless => {
                let vt = x[3];
                // v_FT = T . v_F, v_FN = N . v_F.
                let vft = su * (-vf.x) + cu * vf.y;
                let vfn = -(cu * vf.x) - su * vf.y;
                let vn = vfn + s * w;
                // Body frame: R(-c_e) (-v_N, v_T).
                let (bx, by) = (-vn, vt);
                let vb = [bx * ce_c + by * ce_s, by * ce_c - bx * ce_s];
                let [i1x, i1y, i2] = self.friction(vb, w);
                // J1 = R(c_e) I1.
                let j1x = i1x * ce_c - i1y * ce_s;
                let j1y = i1x * ce_s + i1y * ce_c;
                let d = s.sq() + self.rho2;
                let rel = vt - vft;
                out[0] = w;
                out[1] = rel - w * rh;
                out[2] = (s * (w.sq() * rh - w * rel * 2.0) + k * (s * j1x - i2)) / d;
                out[3] = w * vn - k * j1y;
            }
            ObserverModel::Rolling => {
                // R(-u) v_F + omega (-s, h), then R(-c_e).
                let (bx, by) = (cu * vf.x + su * vf.y - w * s, cu * vf.y - su * vf.x + w * self.h);
                let vb = [bx * ce_c + by * ce_s, by * ce_c - bx * ce_s];
                let [i1x, i1y, i2] = self.friction(vb, w);
                let j1x = i1x * ce_c - i1y * ce_s;
                let j1y = i1x * ce_s + i1y * ce_c;
                let d = s.sq() + self.h * self.h + self.rho2;
                out[0] = w;
                out[1] = w * (-self.r);
                out[2] = (s * w.sq() * self.r + k * (s * j1x - j1y * self.h - i2)) / d;
            }
        }
        out
    }

    /// The input terms `(a_F . T) g_T + (a_F . N) g_N` at `x` (values).
    pub fn input(&self, model: ObserverModel, x: &[f64], af: Vec2) -> [f64; 4] {
        let (u, s) = (x[0], x[1]);
        let (su, cu) = u.sin_cos();
        let at = -su * af.x + cu * af.y;
        let an = -cu * af.x - su * af.y;
        match model {
            // g_N = (0, 0, -s/(s^2+rho^2), 0): the copy has + (a_F . N) g_N
            // (equations.md).
            ObserverModel::Frictionless => [0.0, 0.0, -an * s / (s * s + self.rho2), 0.0],
            ObserverModel::Rolling => {
                let d = s * s + self.h * self.h + self.rho2;
                [0.0, 0.0, -(self.h * at + s * an) / d, 0.0]
            }
        }
    }

    /// `(I1x, I1y, I2)` at the body-frame velocity `vb` and `omega`, as jets.
    fn friction<const N: usize>(&self, vb: [Jet<N>; 2], w: Jet<N>) -> [Jet<N>; 3] {
        if self.k == 0.0 {
            return [Jet::constant(0.0); 3];
        }
        if N == 0 {
            // Values only: the plain integrals (cheaper than the jet).
            let fi = self.object.friction_integrals(Vec2::new(vb[0].v, vb[1].v), w.v);
            return [Jet::constant(fi.i1.x), Jet::constant(fi.i1.y), Jet::constant(fi.i2)];
        }
        friction_jet(&self.object, vb, w)
    }

    /// The object's world pose and velocity (its centroid frame) for the
    /// estimate `(u, s, omega, v_T)`, the finger's centre at `pf` moving at
    /// `vf`; `theta` is `u + c_e + branch`. The centroid's velocity is `v_N N
    /// + v_T T` with `v_N = v_FN + s omega` (the contact kept).
    pub fn object_state(&self, x: [f64; 4], pf: Vec2, vf: Vec2, branch: f64) -> ObjectState {
        let [u, s, omega, v_t] = x;
        let (su, cu) = u.sin_cos();
        let theta = u + self.c_e + branch;
        let bp = self.object.feature(self.edge).map(|f| f.local(s).p).unwrap_or(Vec2::zeros());
        let pos = pf + Vec2::new(self.r * cu, self.r * su) - rotate(theta, bp);
        let (n, t) = (Vec2::new(-cu, -su), Vec2::new(-su, cu));
        let v = n * (n.dot(&vf) + s * omega) + t * v_t;
        ObjectState { x: pos.x, y: pos.y, theta, vx: v.x, vy: v.y, omega }
    }

    /// The branch of `theta` that puts the object's orientation at the
    /// contact `u0` in (-pi, pi], as the simulator starts it.
    pub fn theta_branch(&self, u0: f64) -> f64 {
        let th = u0 + self.c_e;
        crate::geometry::finger::wrap_angle(th) - th
    }

    /// The object's world pose for an estimate `(u, s)` with the finger's
    /// reference point at `pf`: `(x, y, theta)`.
    pub fn pose(&self, finger: &Finger, u: f64, s: f64, pf: Vec2) -> (f64, f64, f64) {
        let theta = u + self.c_e;
        let fp = finger.local(u).p;
        let bp = self.object.feature(self.edge).map(|f| f.local(s).p).unwrap_or(Vec2::zeros());
        let pos = pf + fp - rotate(theta, bp);
        (pos.x, pos.y, theta)
    }
}

/// The friction integrals and their exact first and second derivatives in
/// `q = (v_x, v_y, omega)` (body frame, [`Object::friction_jet`]), composed
/// with jets of `q`. The object is a polygon (checked on construction).
pub fn friction_jet<const N: usize>(object: &Object, vb: [Jet<N>; 2], w: Jet<N>) -> [Jet<N>; 3] {
    let q = [vb[0], vb[1], w];
    let Some(fj) = object.friction_jet(Vec2::new(vb[0].v, vb[1].v), w.v) else {
        return [Jet::constant(0.0); 3];
    };
    let vals = [fj.value.i1.x, fj.value.i1.y, fj.value.i2];
    std::array::from_fn(|i| {
        let d: [f64; 3] = std::array::from_fn(|j| fj.grad[(i, j)]);
        let h: [[f64; 3]; 3] = std::array::from_fn(|j| std::array::from_fn(|k| fj.hess[i][(j, k)]));
        Jet::compose(&q, vals[i], &d, &h)
    })
}
