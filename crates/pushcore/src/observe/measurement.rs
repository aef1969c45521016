//! The observer's output map: what a reading says about the state.
//!
//! * `contact` (`observer.measurement: "contact"`): `y = u`, the paper's.
//! * `force_direction`: `y = u + delta`, `delta = atan2(T, N)`, the
//!   direction of the force on the finger as two bending bridges report it
//!   ([`Measurement::predict`]), with the contact force `(N, T)` the model
//!   knows. Rolling, (41)-(43): per unit object mass, in the contact frame
//!   (`T = (-sin u, cos u)`, `n = -(cos u, sin u)` into the object),
//!   `F = v_dot + (mu g/A) R I1` with `v_dot` from (39):
//!
//!   `F_T = a_FT + h omega_dot - s omega^2 + k J1y`,
//!   `F_n = a_Fn + s omega_dot + (h - r) omega^2 - k J1x`,
//!
//!   `N = -F_n`, `T = F_T` (`T` towards increasing `u`). `delta` is kept in
//!   the friction cone `|delta| <= atan(mu_c)`: a rolling model that needs
//!   more than the cone gives is sliding, and a sliding contact's force lies
//!   on the cone's edge; so at `mu_c = 0` the map is the contact's exactly.
//!   The frictionless model's contact force is normal: `delta = 0`.
//!
//! The gain: with `y = u + delta(x)` the linearised output in the
//! observer's coordinates `chi` is `C = (c1, c2, c3) = (d h) [d chi]^-1`
//! instead of `(1, 0, 0)`; the gain `K'` that keeps the error's
//! characteristic polynomial at `(lambda + zeta)^3` solves
//! `c1 k3 = zeta^3`, `c1 k2 + c2 k3 = 3 zeta^2`,
//! `c1 k1 + c2 k2 + c3 k3 = 3 zeta` (the chain `chi' = (chi2, chi3, .)`
//! closed by `-K' C`).

use super::jet::Jet;
use super::model::{friction_jet, DiskPolygon, ObserverModel};
use crate::geometry::finger::wrap_angle;
use crate::readings::Measurement;
use crate::Vec2;

/// What the observer's readings are, and the contact friction that bounds
/// the force's direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputMap {
    pub measurement: Measurement,
    /// `mu_c` (the problem's `contact_friction`).
    pub contact_friction: f64,
}

impl Default for OutputMap {
    fn default() -> Self {
        OutputMap { measurement: Measurement::Contact, contact_friction: 0.0 }
    }
}

impl OutputMap {
    /// Whether the reading is the contact `u` itself for `model` (then
    /// everything is the paper's observer, bit for bit).
    pub fn is_contact(&self, model: ObserverModel) -> bool {
        self.measurement == Measurement::Contact || self.contact_friction == 0.0 || model == ObserverModel::Frictionless
    }
}

impl DiskPolygon {
    /// The rolling model's contact force per unit mass `(N, T)` at the state
    /// `x = (u, s, omega)` (jets), the finger moving at `vf`, accelerating
    /// at `af` (the module's equations).
    pub fn rolling_force<const M: usize>(&self, x: &[Jet<M>; 4], vf: Vec2, af: Vec2) -> (Jet<M>, Jet<M>) {
        let (u, s, w) = (x[0], x[1], x[2]);
        let (su, cu) = (u.sin(), u.cos());
        let (ce_s, ce_c) = self.c_e.sin_cos();
        // Body-frame velocity, as the rolling drift: R(-c_e) (R(-u) v_F + omega (-s, h)).
        let (bx, by) = (cu * vf.x + su * vf.y - w * s, cu * vf.y - su * vf.x + w * self.h);
        let vb = [bx * ce_c + by * ce_s, by * ce_c - bx * ce_s];
        let [i1x, i1y, i2] = if self.k == 0.0 {
            [Jet::constant(0.0); 3]
        } else if M == 0 {
            let fi = self.object.friction_integrals(Vec2::new(vb[0].v, vb[1].v), w.v);
            [Jet::constant(fi.i1.x), Jet::constant(fi.i1.y), Jet::constant(fi.i2)]
        } else {
            friction_jet(&self.object, vb, w)
        };
        let j1x = i1x * ce_c - i1y * ce_s;
        let j1y = i1x * ce_s + i1y * ce_c;
        let k = self.k;
        let at = su * (-af.x) + cu * af.y;
        let an = -(cu * af.x) - su * af.y;
        let d = s.sq() + self.h * self.h + self.rho2;
        let w2 = w.sq();
        // (43) with its input term.
        let wdot = (s * w2 * self.r + (s * j1x - j1y * self.h - i2) * k - (at * self.h + s * an)) / d;
        let f_t = at + wdot * self.h - s * w2 + j1y * k;
        let f_n = an + s * wdot + w2 * (self.h - self.r) - j1x * k;
        (-f_n, f_t)
    }

    /// The friction angle `delta` the reading adds to `u` at `x` (values),
    /// and its gradient in `(u, s, omega)` when `grad`; zero for the
    /// contact measurement.
    fn delta(&self, model: ObserverModel, x: &[f64; 4], vf: Vec2, af: Vec2, grad: bool) -> (f64, [f64; 3]) {
        if self.output.is_contact(model) {
            return (0.0, [0.0; 3]);
        }
        let cone = self.output.contact_friction.atan();
        let clamp = |d: f64| d.clamp(-cone, cone);
        if !grad {
            let xs = x.map(Jet::<0>::constant);
            let (n, t) = self.rolling_force(&xs, vf, af);
            return (clamp(t.v.atan2(n.v)), [0.0; 3]);
        }
        let xs: [Jet<3>; 4] = [Jet::var(x[0], 0), Jet::var(x[1], 1), Jet::var(x[2], 2), Jet::constant(0.0)];
        let (n, t) = self.rolling_force(&xs, vf, af);
        let d = t.v.atan2(n.v);
        if d.abs() >= cone {
            return (clamp(d), [0.0; 3]);
        }
        let q = n.v * n.v + t.v * t.v;
        (d, std::array::from_fn(|i| (n.v * t.g[i] - t.v * n.g[i]) / q))
    }

    /// The reading the estimate `x` predicts ([`Measurement::predict`] of
    /// the model's contact force).
    pub fn reading(&self, model: ObserverModel, x: &[f64; 4], vf: Vec2, af: Vec2) -> f64 {
        if self.output.is_contact(model) {
            return x[0];
        }
        wrap_angle(x[0] + self.delta(model, x, vf, af, false).0)
    }

    /// The contact `u` whose predicted reading is `y`, the rest of the state
    /// `x[1..]`: the fixed point of `u = y - delta(u)` (`delta` changes by
    /// far less than `u` does).
    pub fn contact_of_reading(&self, model: ObserverModel, y: f64, x: &[f64; 4], vf: Vec2, af: Vec2) -> f64 {
        if self.output.is_contact(model) {
            return y;
        }
        let mut z = *x;
        z[0] = y;
        for _ in 0..50 {
            let u = y - self.delta(model, &z, vf, af, false).0;
            let done = (u - z[0]).abs() <= 1e-14;
            z[0] = u;
            if done {
                break;
            }
        }
        z[0]
    }

    /// The rolling gain `K'` (module doc) for the force-direction reading at
    /// `x`, `m` being `d chi` (padded to 4x4 with a unit fourth row); `None`
    /// when the reading is the contact (the gain is the paper's).
    pub fn rolling_gain(
        &self,
        x: &[f64; 4],
        vf: Vec2,
        af: Vec2,
        m: &nalgebra::SMatrix<f64, 4, 4>,
        zeta: f64,
    ) -> Option<nalgebra::SVector<f64, 4>> {
        if self.output.is_contact(ObserverModel::Rolling) {
            return None;
        }
        let (_, g) = self.delta(ObserverModel::Rolling, x, vf, af, true);
        if g == [0.0; 3] {
            return None;
        }
        // C m = dh: solve m^T C^T = dh^T.
        let dh = nalgebra::SVector::<f64, 4>::new(1.0 + g[0], g[1], g[2], 0.0);
        let c = m.transpose().lu().solve(&dh)?;
        let (c1, c2, c3) = (c[0], c[1], c[2]);
        if !(c1.is_finite() && c2.is_finite() && c3.is_finite()) || c1.abs() < 0.5 {
            return None;
        }
        let k3 = zeta.powi(3) / c1;
        let k2 = (3.0 * zeta * zeta - c2 * k3) / c1;
        let k1 = (3.0 * zeta - c2 * k2 - c3 * k3) / c1;
        Some(nalgebra::SVector::<f64, 4>::new(k1, k2, k3, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::FingerMotion;
    use crate::observe::{Estimate, Gho, GhoConfig};
    use crate::scenario::Scenario;
    use crate::simulate::{simulate_at, Trajectory};
    use std::sync::Arc;

    /// A disk (1 cm) rolling on edge 3 of a 6-gon (support friction 0.3),
    /// contact friction `mu_c`, the object's velocity without slip.
    fn rolling(mu_c: f64, accel: [f64; 2]) -> (Scenario, DiskPolygon) {
        let text = format!(
            r#"{{"finger": {{"type": "disk", "radius": 0.01}},
                "object": {{"type": "polygon", "mass": 0.2, "vertices": [[0.03, 0.0], [0.02, 0.025], [-0.015, 0.03],
                                                                   [-0.032, 0.0], [-0.018, -0.028], [0.02, -0.026]]}},
                "support_friction": 0.3, "contact_friction": {mu_c}, "gravity": 9.81,
                "contact": {{"edge": 3, "s": -0.004, "u": 1.5}},
                "object_velocity": {{"omega": 0.3, "v_t": 0.0}},
                "finger_velocity": [0.0, 0.05],
                "finger_motion": [{{"duration": 0.6, "acceleration": [{}, {}]}}],
                "duration": 0.6, "sample_rate": 500,
                "integrator": {{"method": "dopri5", "rtol": 1e-12, "atol": 1e-14}}}}"#,
            accel[0], accel[1]
        );
        let mut sc = Scenario::from_json_str(&text).unwrap();
        let sys = DiskPolygon::new(&sc.finger, Arc::new(sc.object.clone()), 3, 0.3, 9.81).unwrap();
        sc.object_velocity = Some((0.3, (1.5f64).cos() * 0.05 + 0.3 * sys.h));
        let out = OutputMap { measurement: Measurement::ForceDirection, contact_friction: mu_c };
        (sc, sys.with_output(out))
    }

    fn truth(sc: &Scenario) -> Trajectory {
        let tr = simulate_at(sc, &sc.sample_times()).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        tr
    }

    /// The rolling model's force and predicted reading at the true state are
    /// the simulator's `normal_force`, `tangential_force` and their direction.
    #[test]
    fn the_predicted_force_direction_is_the_simulators() {
        for accel in [[0.0, 0.0], [0.03, 0.025], [-0.05, 0.1]] {
            let (sc, sys) = rolling(0.6, accel);
            let tr = truth(&sc);
            assert!(tr.mode.iter().all(|m| m.as_str() == "rolling"));
            let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
            let m = sc.object.mass.mass;
            let mut worst = [0.0f64; 3];
            let mut widest = 0.0f64;
            for i in 0..tr.t.len() - 1 {
                let (_, vf, af) = motion.at(tr.t[i]);
                let x = [tr.u[i], tr.s[i], tr.omega[i], 0.0];
                let (n, t) = sys.rolling_force(&x.map(Jet::<0>::constant), vf, af);
                let want = Measurement::ForceDirection.predict(
                    &sc.finger,
                    tr.u[i],
                    tr.normal_force[i],
                    tr.tangential_force[i],
                );
                let got = sys.reading(ObserverModel::Rolling, &x, vf, af);
                worst[0] = worst[0].max((n.v * m - tr.normal_force[i]).abs());
                worst[1] = worst[1].max((t.v * m - tr.tangential_force[i]).abs());
                worst[2] = worst[2].max(wrap_angle(got - want).abs());
                widest = widest.max(wrap_angle(got - tr.u[i]).abs());
                // The contact measurement and the frictionless model read u.
                let c = sys.clone().with_output(OutputMap::default());
                assert_eq!(c.reading(ObserverModel::Rolling, &x, vf, af), x[0]);
                assert_eq!(sys.reading(ObserverModel::Frictionless, &x, vf, af), x[0]);
            }
            assert!(worst.iter().all(|&w| w < 1e-9), "{accel:?}: {worst:?}");
            assert!(widest > 0.01, "{accel:?}: the friction angle is {widest} at most");
        }
    }

    /// The friction angle's gradient (it enters the gain) against central
    /// differences; outside the cone it is the cone's edge, with no gradient.
    #[test]
    fn the_friction_angle_gradient_and_the_cone() {
        let (sc, sys) = rolling(0.6, [0.03, 0.025]);
        let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
        let (_, vf, af) = motion.at(0.1);
        for x in [[1.5, -0.004, 0.3, 0.0], [1.4, 0.006, -0.5, 0.0], [1.7, 0.0, 0.8, 0.0]] {
            let (d, g) = sys.delta(ObserverModel::Rolling, &x, vf, af, true);
            assert!(d.abs() < 0.6f64.atan(), "{d}");
            for (j, h) in [(0, 1e-6), (1, 1e-7), (2, 1e-6)] {
                let (mut a, mut b) = (x, x);
                a[j] += h;
                b[j] -= h;
                let fd = (sys.delta(ObserverModel::Rolling, &a, vf, af, false).0
                    - sys.delta(ObserverModel::Rolling, &b, vf, af, false).0)
                    / (2.0 * h);
                assert!((fd - g[j]).abs() <= 1e-6 * (1.0 + fd.abs()), "x {x:?} d/dx{j}: {} vs {fd}", g[j]);
            }
            // A cone narrower than the force's angle: the reading is its edge.
            let narrow = sys.clone().with_output(OutputMap { contact_friction: 0.2 * d.abs().tan(), ..sys.output });
            let (dn, gn) = narrow.delta(ObserverModel::Rolling, &x, vf, af, true);
            assert_eq!((dn, gn), (d.signum() * (0.2 * d.abs().tan()).atan(), [0.0; 3]));
            // Its inverse gives the contact back.
            let y = sys.reading(ObserverModel::Rolling, &x, vf, af);
            let u = sys.contact_of_reading(ObserverModel::Rolling, y, &x, vf, af);
            assert!((u - x[0]).abs() < 1e-12, "{u} vs {}", x[0]);
        }
    }

    fn observe_from(sys: DiskPolygon, sc: &Scenario, tr: &Trajectory, y: &[f64], start: (f64, f64)) -> Vec<Estimate> {
        let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
        let cfg = GhoConfig { model: ObserverModel::Rolling, ..GhoConfig::default() };
        let e0 = Estimate { t: 0.0, u: y[0], s: start.0, omega: start.1, v_t: 0.0 };
        let mut obs = Gho::new(sys, cfg, motion, e0).unwrap();
        let mut out = vec![obs.estimate()];
        for (&t, &yi) in tr.t.iter().zip(y).skip(1) {
            out.push(obs.update(t, yi).unwrap());
        }
        out
    }

    /// Force-direction readings of a rolling push: read as what they are, an
    /// observer started on the truth stays on it; read as the contact, the
    /// same readings pull it off by about the friction angle.
    #[test]
    fn the_rolling_observer_reads_force_directions() {
        let (mut sc, sys) = rolling(0.4, [0.0, 0.025]);
        sc.finger_motion[0].duration = 1.0;
        sc.duration = 1.0;
        let tr = truth(&sc);
        assert!(tr.mode.iter().all(|m| m.as_str() == "rolling"));
        let y: Vec<f64> = (0..tr.t.len())
            .map(|i| {
                Measurement::ForceDirection.predict(&sc.finger, tr.u[i], tr.normal_force[i], tr.tangential_force[i])
            })
            .collect();
        let start = (tr.s[0], tr.omega[0]);
        let worst = |est: &[Estimate]| {
            (0..tr.t.len()).fold([0.0f64; 3], |w, i| {
                let e = est[i];
                [
                    w[0].max((e.u - tr.u[i]).abs()),
                    w[1].max((e.s - tr.s[i]).abs()),
                    w[2].max((e.omega - tr.omega[i]).abs()),
                ]
            })
        };
        let fd = worst(&observe_from(sys.clone(), &sc, &tr, &y, start));
        assert!(fd[0] < 1e-5 && fd[1] < 1e-6 && fd[2] < 1e-4, "force direction: {fd:?}");
        let c = worst(&observe_from(sys.with_output(OutputMap::default()), &sc, &tr, &y, start));
        assert!(c[0] > 0.02 && c[1] > 1e-3, "read as the contact: {c:?}");
    }

    /// At `mu_c = 0` the force direction is the contact: the observer's
    /// numbers are the same bit for bit, whichever model.
    #[test]
    fn without_contact_friction_the_force_direction_is_the_contact() {
        let (mut sc, sys) = rolling(0.4, [0.0, 0.025]);
        sc.contact_friction = 0.0;
        let tr = truth(&sc);
        for model in [ObserverModel::Frictionless, ObserverModel::Rolling] {
            let run = |m: Measurement| {
                let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
                let sys = sys.clone().with_output(OutputMap { measurement: m, contact_friction: 0.0 });
                let cfg = GhoConfig { model, ..GhoConfig::default() };
                let e0 = Estimate { t: 0.0, u: tr.u[0], s: 0.0, omega: 0.0, v_t: 0.0 };
                let mut obs = Gho::new(sys, cfg, motion, e0).unwrap();
                (1..tr.t.len()).map(|i| obs.update(tr.t[i], tr.u[i]).unwrap()).collect::<Vec<_>>()
            };
            assert_eq!(run(Measurement::Contact), run(Measurement::ForceDirection), "{model:?}");
        }
    }
}
