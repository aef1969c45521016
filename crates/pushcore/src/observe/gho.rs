//! The Gauthier-Hammouri-Othman observer (Theorem 4, (30)) for the
//! disk-polygon system: (32) frictionless, (43) rolling.
//!
//! `x_hat' = f(x_hat) + input(x_hat) - [d chi(x_hat)]^-1 K (u_hat - u)`,
//! `chi = (u, omega, L_f omega[, L_f^2 omega])` (u is the polar angle here,
//! so the paper's factors r drop out), `K` the first column of
//! `S_inf(zeta)^-1`: `(4 zeta, 6 zeta^2, 4 zeta^3, zeta^4)` for n = 4 and
//! `(3 zeta, 3 zeta^2, zeta^3)` for n = 3 (the characteristic polynomial of
//! the linearised error is `(lambda + zeta)^n`).
//!
//! `d L_f omega` is the exact gradient of the drift's `omega` component (one
//! jet evaluation, friction derivatives exact); `d L_f^2 omega =
//! Hess(L_f omega) f + (df)^T d L_f omega` from the same evaluation, so no
//! finite differences are involved. The finger's velocity is held fixed in
//! these Lie derivatives, as in the paper.
//!
//! Integration: classical RK4 between readings, in steps of at most
//! `h_max` (split at the finger's acceleration jumps), with the reading
//! interpolated linearly between samples, and the gain `[d chi]^-1 K`
//! evaluated once per step (its start); a stream of `update(t, u)` calls and
//! one batch call give identical numbers.

use super::jet::Jet;
use super::model::{DiskPolygon, ObjectState, ObserverModel};
use super::problem::{GUARD, H_MAX, ZETA};
use crate::geometry::finger::wrap_angle;
use crate::mechanics::finger_motion::Piece;
use crate::mechanics::FingerMotion;
use crate::{Error, Result, Vec2};
use nalgebra::{SMatrix, SVector};

/// Observer settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GhoConfig {
    pub model: ObserverModel,
    /// Convergence rate `zeta` (1/s); the paper's 10.
    pub zeta: f64,
    /// The paper's duty cycle: correction off during the last `off` seconds of
    /// every `period` (0.04 of 0.1 s in the paper), timed from the start.
    pub duty: Option<(f64, f64)>,
    /// Largest RK4 step (s).
    pub h_max: f64,
    /// Beyond the paper: keep the estimate in a generous box after every step
    /// (`s` within half an edge length beyond the edge, `|omega| <= 10
    /// rad/s`, `|v_T| <= 0.5 m/s`), so that the high gain near a singular
    /// `d chi` cannot throw it to infinity (it did, in 1 test of 5, within
    /// 0.2 s). `false` gives the paper's plain observer (30). (Truncating or
    /// saturating the correction instead was tried and made it worse: it
    /// creates false equilibria where drift and capped correction cancel.)
    pub guard: bool,
}

impl Default for GhoConfig {
    fn default() -> Self {
        GhoConfig { model: ObserverModel::Frictionless, zeta: ZETA, duty: None, h_max: H_MAX, guard: GUARD }
    }
}

impl GhoConfig {
    /// The settings' own rules (the one place they are checked).
    pub fn validate(&self) -> Result<()> {
        if !(self.zeta.is_finite() && self.zeta >= 0.0) {
            return Err(Error::invalid(
                "observer.zeta",
                format!("must be finite and >= 0 (0: no correction), got {}", self.zeta),
            ));
        }
        if !(self.h_max.is_finite() && self.h_max > 0.0) {
            return Err(Error::invalid("observer.h_max", format!("must be finite and > 0, got {}", self.h_max)));
        }
        if let Some((p, off)) = self.duty {
            if !(p.is_finite() && p > 0.0 && off.is_finite() && (0.0..p).contains(&off)) {
                return Err(Error::invalid(
                    "observer.duty_cycle",
                    format!("needs 0 <= off < period, got period {p}, off {off}"),
                ));
            }
        }
        Ok(())
    }
}

/// Counters of what the observer had to handle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GhoStats {
    pub n_updates: usize,
    pub n_steps: usize,
    /// Correction evaluations where `d chi` was ill-conditioned and the
    /// correction fell back to a truncated pseudo-inverse.
    pub n_ill_conditioned: usize,
}

/// `d chi` with a condition number beyond this is treated as singular.
const MAX_COND: f64 = 1e12;

/// Room beyond the friction cone for a force-direction reading's noise
/// (rad): a few times the sensor's 0.5 degree.
const U_MARGIN: f64 = 0.05;

/// The estimate `(u, s, omega, v_T)`; for the rolling model `v_T` follows
/// from (41): `v_T = v_FT + omega h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub t: f64,
    pub u: f64,
    pub s: f64,
    pub omega: f64,
    pub v_t: f64,
}

impl Estimate {
    /// The same estimate with its time shifted by `dt`.
    pub fn shifted(self, dt: f64) -> Estimate {
        Estimate { t: self.t + dt, ..self }
    }
}

/// One observer on one edge hypothesis (state of up to 4 entries).
#[derive(Clone, Debug)]
pub struct Gho {
    pub sys: DiskPolygon,
    pub cfg: GhoConfig,
    motion: FingerMotion,
    x: [f64; 4],
    t: f64,
    t_start: f64,
    u_last: f64,
    /// Correction on (the unknown-edge search switches it off).
    pub correcting: bool,
    pub stats: GhoStats,
    /// The readings' time of the observer's own `t = 0` (see [`Gho::feed`]).
    origin: f64,
    /// [`DiskPolygon::theta_branch`] at the first reading.
    branch: f64,
}

impl Gho {
    /// Starts from `start`: at time `start.t` with the reading `start.u` and
    /// the estimate `(s, omega, v_t)` (`v_t` ignored by the rolling model).
    pub fn new(sys: DiskPolygon, cfg: GhoConfig, motion: FingerMotion, start: Estimate) -> Result<Self> {
        let Estimate { t: t0, u: u0, s, omega, v_t } = start;
        cfg.validate()?;
        for (name, v) in [
            ("initial_estimate.s", s),
            ("initial_estimate.omega", omega),
            ("initial_estimate.v_t", v_t),
            ("readings.u", u0),
        ] {
            if !v.is_finite() {
                return Err(Error::invalid(name, format!("must be finite, got {v}")));
            }
        }
        // The state's contact from the first reading (the reading itself
        // unless it is the force's direction).
        let (_, vf, af) = motion.at(t0);
        let uc = sys.contact_of_reading(cfg.model, u0, &[u0, s, omega, v_t], vf, af);
        Ok(Gho {
            cfg,
            motion,
            x: [uc, s, omega, v_t],
            t: t0,
            t_start: t0,
            u_last: u0,
            correcting: true,
            stats: GhoStats::default(),
            origin: 0.0,
            branch: sys.theta_branch(uc),
            sys,
        })
    }

    /// The same observer with its own `t = 0` at the readings' time `t0`:
    /// [`Gho::feed`] and [`Gho::current`] then speak the readings' time.
    pub fn with_origin(mut self, t0: f64) -> Self {
        self.origin = t0;
        self
    }

    /// The same observer with the state's contact set to `u` (the first
    /// reading stays the one given to [`Gho::new`]).
    pub fn with_contact(mut self, u: f64) -> Self {
        self.x[0] = u;
        self
    }

    /// The reading the estimate predicts now ([`DiskPolygon::reading`]): `u`
    /// for the contact measurement.
    pub fn reading(&self) -> f64 {
        let (_, vf, af) = self.motion.at(self.t);
        self.sys.reading(self.cfg.model, &self.x, vf, af)
    }

    /// The readings' time of the observer's `t = 0`.
    pub fn origin(&self) -> f64 {
        self.origin
    }

    /// Advances to the reading `(t, u)`, `t` in the readings' time; the
    /// estimate there, in the readings' time.
    pub fn feed(&mut self, t: f64, u: f64) -> Result<Estimate> {
        let t0 = self.origin;
        Ok(self.update(t - t0, u)?.shifted(t0))
    }

    /// [`Gho::feed`] over many readings, in order.
    pub fn feed_many(&mut self, t: &[f64], u: &[f64]) -> Result<Vec<Estimate>> {
        if t.len() != u.len() {
            return Err(Error::invalid("readings.u", format!("has {} entries, readings.t has {}", u.len(), t.len())));
        }
        t.iter().zip(u).map(|(&ti, &ui)| self.feed(ti, ui)).collect()
    }

    /// The estimate now, in the readings' time.
    pub fn current(&self) -> Estimate {
        self.estimate().shifted(self.origin)
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    /// The object's world pose and velocity for the estimate `e` (in the
    /// readings' time, as [`Gho::feed`] and [`Gho::current`] give it), the
    /// finger's centre at the origin at the first reading.
    pub fn object_state(&self, e: &Estimate) -> ObjectState {
        let (pf, vf, _) = self.motion.at(e.t - self.origin);
        self.sys.object_state([e.u, e.s, e.omega, e.v_t], pf, vf, self.branch)
    }

    pub fn estimate(&self) -> Estimate {
        let (_, vf, _) = self.motion.at(self.t);
        Estimate { t: self.t, u: self.x[0], s: self.x[1], omega: self.x[2], v_t: self.v_t(&self.x, vf) }
    }

    fn v_t(&self, x: &[f64; 4], vf: Vec2) -> f64 {
        match self.cfg.model {
            ObserverModel::Frictionless => x[3],
            ObserverModel::Rolling => {
                let (su, cu) = x[0].sin_cos();
                -su * vf.x + cu * vf.y + x[2] * self.sys.h
            }
        }
    }

    /// The model's own prediction: the state derivative with no correction.
    pub fn drift_and_input(&self, x: &[f64; 4], t: f64, piece: &Piece) -> [f64; 4] {
        let (_, vf, af) = piece.at(t);
        let xs = x.map(Jet::<0>::constant);
        let f = self.sys.drift::<0>(self.cfg.model, &xs, vf);
        let inp = self.sys.input(self.cfg.model, x, af);
        std::array::from_fn(|i| f[i].v + inp[i])
    }

    /// The correction's gain `[d chi]^-1 K` at `x` (the correction is this
    /// times the output error `e = u_hat - u`), from one jet evaluation of
    /// the drift.
    fn gain(&mut self, x: &[f64; 4], t: f64, piece: &Piece) -> [f64; 4] {
        let (_, vf, _) = piece.at(t);
        let z = self.cfg.zeta;
        if z == 0.0 {
            return [0.0; 4];
        }
        match self.cfg.model {
            ObserverModel::Frictionless => {
                let xs: [Jet<4>; 4] = std::array::from_fn(|i| Jet::var(x[i], i));
                let f = self.sys.drift::<4>(self.cfg.model, &xs, vf);
                let lf = f[2];
                let fv: [f64; 4] = std::array::from_fn(|i| f[i].v);
                let mut m = SMatrix::<f64, 4, 4>::zeros();
                m[(0, 0)] = 1.0;
                m[(1, 2)] = 1.0;
                for j in 0..4 {
                    m[(2, j)] = lf.g[j];
                    // d(L_f^2 omega)_j = sum_i H_ji f_i + sum_i (df_i/dx_j) (dL_f omega)_i.
                    m[(3, j)] = (0..4).map(|i| lf.h[j][i] * fv[i] + f[i].g[j] * lf.g[i]).sum();
                }
                let k = SVector::<f64, 4>::new(4.0 * z, 6.0 * z * z, 4.0 * z.powi(3), z.powi(4));
                let d = self.solve(m, k);
                [d[0], d[1], d[2], d[3]]
            }
            ObserverModel::Rolling => {
                let xs: [Jet<3>; 4] = [Jet::var(x[0], 0), Jet::var(x[1], 1), Jet::var(x[2], 2), Jet::constant(0.0)];
                let f = self.sys.drift::<3>(self.cfg.model, &xs, vf);
                let lf = f[2];
                // The 3x3 system, padded to 4x4 with a unit fourth row.
                let mut m = SMatrix::<f64, 4, 4>::zeros();
                m[(0, 0)] = 1.0;
                m[(1, 2)] = 1.0;
                m[(3, 3)] = 1.0;
                for j in 0..3 {
                    m[(2, j)] = lf.g[j];
                }
                let k = SVector::<f64, 4>::new(3.0 * z, 3.0 * z * z, z.powi(3), 0.0);
                let (_, _, af) = piece.at(t);
                let k = self.sys.rolling_gain(x, vf, af, &m, z).unwrap_or(k);
                let d = self.solve(m, k);
                [d[0], d[1], d[2], 0.0]
            }
        }
    }

    /// `m^-1 k`, or a truncated pseudo-inverse solution when `m` is
    /// ill-conditioned (counted); never NaN.
    fn solve(&mut self, m: SMatrix<f64, 4, 4>, k: SVector<f64, 4>) -> SVector<f64, 4> {
        if m.iter().all(|v| v.is_finite()) {
            // Fast path: LU, accepted when its pivots show no near-singularity
            // (a cheap lower bound of the condition number).
            let lu = m.lu();
            let u = lu.u();
            let (pmax, pmin) =
                (0..4).fold((0.0f64, f64::INFINITY), |(a, b), i| (a.max(u[(i, i)].abs()), b.min(u[(i, i)].abs())));
            if pmin > 0.0 && pmax / pmin <= 1e-4 * MAX_COND {
                if let Some(sol) = lu.solve(&k) {
                    if sol.iter().all(|v| v.is_finite()) {
                        return sol;
                    }
                }
            }
            let svd = m.svd(true, true);
            let smax = svd.singular_values.max();
            let smin = svd.singular_values.min();
            if smin > 0.0 && smax / smin <= MAX_COND {
                if let Ok(sol) = svd.solve(&k, 0.0) {
                    if sol.iter().all(|v| v.is_finite()) {
                        return sol;
                    }
                }
            }
            self.stats.n_ill_conditioned += 1;
            if let Ok(sol) = svd.solve(&k, smax / MAX_COND) {
                if sol.iter().all(|v| v.is_finite()) {
                    return sol;
                }
            }
        } else {
            self.stats.n_ill_conditioned += 1;
        }
        SVector::zeros()
    }

    /// Guarded observer: the estimate kept in the box of [`GhoConfig::guard`];
    /// read as the force's direction `y`, the contact kept within the
    /// friction cone of it (`|u - y| <= atan(mu_c)`, the force lying in the
    /// cone, plus `U_MARGIN` for the reading's noise).
    fn project(&self, x: &mut [f64; 4], y: f64) {
        if !self.cfg.guard {
            return;
        }
        let out = self.sys.output;
        if !out.is_contact(self.cfg.model) {
            let cone = out.contact_friction.atan() + U_MARGIN;
            x[0] = y + wrap_angle(x[0] - y).clamp(-cone, cone);
        }
        let (lo, hi) = self.sys.s_range;
        let m = 0.5 * (hi - lo);
        if m.is_finite() {
            x[1] = x[1].clamp(lo - m, hi + m);
        }
        x[2] = x[2].clamp(-10.0, 10.0);
        x[3] = x[3].clamp(-0.5, 0.5);
    }

    /// Whether the correction acts at `t` (on, and not in a duty-cycle pause).
    pub fn correcting_at(&self, t: f64) -> bool {
        if !self.correcting {
            return false;
        }
        match self.cfg.duty {
            None => true,
            Some((p, off)) => {
                let phase = (t - self.t_start).rem_euclid(p);
                phase < p - off
            }
        }
    }

    /// The observer's right-hand side with the correction gain `gain`.
    fn rhs(&mut self, x: &[f64; 4], t: f64, u_meas: f64, piece: &Piece, gain: &[f64; 4]) -> [f64; 4] {
        let mut dx = self.drift_and_input(x, t, piece);
        if self.correcting_at(t) {
            let (_, vf, af) = piece.at(t);
            let e = wrap_angle(self.sys.reading(self.cfg.model, x, vf, af) - u_meas);
            for i in 0..4 {
                dx[i] -= gain[i] * e;
            }
        }
        if self.cfg.model == ObserverModel::Rolling {
            dx[3] = 0.0;
        }
        dx
    }

    /// Advances to the reading `(t, u)` (t after the previous one).
    pub fn update(&mut self, t: f64, u: f64) -> Result<Estimate> {
        if !(t.is_finite() && u.is_finite()) {
            return Err(Error::invalid("readings", format!("a reading must be finite, got t = {t}, u = {u}")));
        }
        if t < self.t {
            return Err(Error::invalid("readings.t", format!("must increase: {t} after {}", self.t)));
        }
        let (t0, u0) = (self.t, self.u_last);
        // The reading unwrapped onto the previous one.
        let u1 = u0 + wrap_angle(u - u0);
        let span = t - t0;
        let meas = |tau: f64| if span > 0.0 { u0 + (u1 - u0) * ((tau - t0) / span) } else { u1 };
        let mut x = self.x;
        // RK4 on each stretch between the finger's acceleration jumps, with
        // that stretch's piece (so a jump at a step end is not sampled).
        let mut a = t0;
        while a < t {
            let piece = *self.motion.piece_at(a);
            let b = if piece.t1 > a && piece.t1 < t { piece.t1 } else { t };
            let n = ((b - a) / self.cfg.h_max).ceil().max(1.0) as usize;
            for i in 0..n {
                let ta = a + (b - a) * i as f64 / n as f64;
                let tb = if i + 1 == n { b } else { a + (b - a) * (i + 1) as f64 / n as f64 };
                let h = tb - ta;
                let tm = ta + 0.5 * h;
                // The gain [d chi]^-1 K (the costly part: a second-order jet
                // of the drift) is evaluated once per step, at its start;
                // the drift and the output error at every stage.
                let gain = if self.correcting { self.gain(&x, ta, &piece) } else { [0.0; 4] };
                let k1 = self.rhs(&x, ta, meas(ta), &piece, &gain);
                let k2 = self.rhs(&axpy(&x, 0.5 * h, &k1), tm, meas(tm), &piece, &gain);
                let k3 = self.rhs(&axpy(&x, 0.5 * h, &k2), tm, meas(tm), &piece, &gain);
                let k4 = self.rhs(&axpy(&x, h, &k3), tb, meas(tb), &piece, &gain);
                for j in 0..4 {
                    x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
                self.project(&mut x, meas(tb));
                self.stats.n_steps += 1;
            }
            a = b;
        }
        if !x.iter().all(|v| v.is_finite()) {
            return Err(Error::Numerical(format!("the observer's estimate left the finite numbers at t = {t}")));
        }
        self.x = x;
        self.t = t;
        self.u_last = u1;
        self.stats.n_updates += 1;
        Ok(self.estimate())
    }
}

fn axpy(x: &[f64; 4], a: f64, y: &[f64; 4]) -> [f64; 4] {
    [x[0] + a * y[0], x[1] + a * y[1], x[2] + a * y[2], x[3] + a * y[3]]
}
