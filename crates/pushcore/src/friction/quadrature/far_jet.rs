//! Far-field jet: the exact derivatives of the far-field rule
//! ([`NodeSet::far_field`]) with respect to `q = (v_x, v_y, omega)`.
//!
//! The rule is `I = sum w dPhi_p/dq` with `Phi_p = |u|`, `u = v + omega perp(p)`
//! linear in `q` (`du/dq = [e_x, e_y, perp(p)]`). With `r = |u|`,
//! `h = u/r`, `t = perp(h)` and the 3-vectors
//! `a = (t, p.h)` (`= (du/dq)^T t`) and `b = (h, p x h)` (`= (du/dq)^T h`):
//!
//! ```text
//! I = sum w b,   dI/dq = sum w a a^T / r,
//! d^2 I/dq^2 = -sum w (a⊗a⊗b + a⊗b⊗a + b⊗a⊗a) / r^2,
//! ```
//!
//! from `dh = t (t.du)/r` and `d^2 h = -(h (t.du)^2 + 2 t (t.du)(h.du))/r^2`.
//!
//! Evaluated in the frame of `vhat` and `t0 = perp(vhat)` (then rotated
//! back), where the node is `p = (X, Y)`, `v = (V, 0)`, and with
//! `alpha = r a = (-omega X, V - omega Y, X V)`,
//! `beta = r b = (V - omega Y, omega X, omega |p|^2 - Y V)` (so `beta_0 = alpha_1`,
//! `beta_1 = -alpha_0`) every entry is a short polynomial over `r^3` or `r^5`.
//! Two summed entries are `O(omega)` with summands linear in `p` at
//! `omega = 0`, `J_12 = dI1_perp/domega` and `T_112 = d^2 I1_perp/dv_perp domega`
//! (index 1 along `t0`): at leading order they sum to multiples of
//! `sum w p = 0` (exactly 0 in the centroid frame, as `far_field` drops
//! `sum w p x v`), so they are summed as the difference from the
//! `omega = 0` summand, with the factor `omega` explicit (as `I2` in
//! `far_field`), and keep their relative accuracy as `omega -> 0`
//! (the other `O(omega)` entries carry an explicit `alpha_0 = -omega X`). With
//! `r - V = omega delta`, `delta = (omega |p|^2 - 2 V Y)/(r + V)`:
//! `E3 = ((V - omega Y)/r^3 - 1/V^2)/omega = -Y/r^3 + V rho3`,
//! `E5 = ((V - omega Y)^2/r^5 - 1/V^3)/omega = (omega Y^2 - 2 V Y)/r^5 + V^2 rho5`,
//! `rho_n = (r^-n - V^-n)/omega = -delta (r^(n-1) + ... + V^(n-1))/(r V)^n`
//! `= -delta (1 + s + ... + s^(n-1))/(r^n V)`, `s = r/V`.
//!
//! Only the entries without a `vhat` index are summed (3 of the Jacobian,
//! 4 of the tensor); the rest follow from Euler's relations, exact for the
//! rule term by term (each `|u|` is homogeneous of degree 1 in `q`): with
//! `q = (V, 0, omega)` in the frame, `J_i0 = -omega J_i2 / V` and
//! `T_ij0 = -(J_ij + omega T_ij2)/V`. In the far field `|omega| R < V/4.5`,
//! so these recursions damp rather than amplify rounding.

use super::NodeSet;
use crate::friction::jet::{symmetric3, Tensor3};
use crate::Vec2;
use std::ops::{Add, Mul, Sub};

/// The arithmetic of the node kernel, on one node (`f64`) or two (SSE2).
trait Lane: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn recip(self) -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        1.0 / self
    }
}

/// Frame constants: `vhat = (cx, cy)`, `V = |v|`, `1/V`, `omega`.
#[derive(Clone, Copy)]
struct Frame<L> {
    cx: L,
    cy: L,
    vv: L,
    iv: L,
    w: L,
}

/// Running sums: `J11, J22, sum w X E3` (negated), the tensor sums
/// `111` (negated), `112`, `122`, `222`, and `sum w Y E5`.
#[derive(Clone, Copy)]
struct Sums<L>([L; 8]);

/// One node (or two) into the sums (module documentation; `m = -alpha_0`).
#[inline(always)]
fn node<L: Lane>(f: &Frame<L>, px: L, py: L, pp: L, wt: L, s: &mut Sums<L>) {
    let (one, two) = (L::splat(1.0), L::splat(2.0));
    let x = px * f.cx + py * f.cy;
    let y = py * f.cx - px * f.cy;
    let m = f.w * x;
    let a1 = f.vv - f.w * y;
    let a2 = x * f.vv;
    let b2 = f.w * pp - y * f.vv;
    let r = (a1 * a1 + m * m).sqrt();
    let rv = r + f.vv;
    let q = (r * rv).recip();
    let ir = rv * q;
    let delta = (b2 - y * f.vv) * (r * q);
    let ir2 = ir * ir;
    let ir3 = ir2 * ir;
    let ir5 = ir3 * ir2;
    let sr = r * f.iv;
    let nd3 = delta * ((sr + one) * sr + one) * ir3 * f.iv; // -rho3
    let nd5 = delta * ((((sr + one) * sr + one) * sr + one) * sr + one) * ir5 * f.iv; // -rho5
    let ne3 = y * ir3 + f.vv * nd3; // -E3
    let e5 = (f.w * y - two * f.vv) * y * ir5 - f.vv * f.vv * nd5;
    let (w3, w5) = (wt * ir3, wt * ir5);
    let a11 = a1 * a1;
    let s = &mut s.0;
    s[0] = s[0] + w3 * a11;
    s[1] = s[1] + w3 * a2 * a2;
    s[2] = s[2] + wt * x * ne3;
    s[3] = s[3] + w5 * a11 * m;
    s[4] = s[4] + w5 * (a11 * f.w * pp + two * m * a1 * a2);
    s[5] = s[5] + w5 * a2 * (two * a1 * b2 + m * a2);
    s[6] = s[6] + w5 * a2 * a2 * b2;
    s[7] = s[7] + wt * y * e5;
}

impl NodeSet {
    /// `(dI/dq, d^2 I/dq^2)` of the far rule at `(v, omega)`, `v != 0`.
    pub(crate) fn far_field_jet(&self, v: Vec2, omega: f64) -> ([[f64; 3]; 3], Tensor3) {
        #[cfg(target_arch = "x86_64")]
        let s = self.far_sums_sse2(v, omega);
        #[cfg(not(target_arch = "x86_64"))]
        let s = self.far_sums_scalar(v, omega);
        assemble(v, omega, s)
    }

    /// The jet at `omega = 0` from the moments of the region in the frame of
    /// `vhat` (`X = p.vhat`, `Y = p.perp(vhat)`): `area`, `∫ X^2`, `∫ X Y`,
    /// `∫ X^2 Y`. There the summands are polynomial in `p` (the far rule sums
    /// them exactly): `J_11 = A/V`, `J_22 = ∫X^2/V`, `T_122 = 2 ∫XY/V^2`,
    /// `T_222 = 3 ∫X^2Y/V^2`, the rest by Euler's relations.
    pub(crate) fn translation_jet(v: Vec2, area: f64, sxx: f64, sxy: f64, sxxy: f64) -> ([[f64; 3]; 3], Tensor3) {
        let vv = v.norm();
        let (iv, iv2) = (1.0 / vv, 1.0 / (vv * vv));
        assemble(v, 0.0, [area * iv, sxx * iv, 0.0, 0.0, 0.0, -2.0 * sxy * iv2, -sxxy * iv2, 0.0])
    }

    /// The sums, one node at a time.
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    fn far_sums_scalar(&self, v: Vec2, omega: f64) -> [f64; 8] {
        let vv = v.norm();
        let f = Frame { cx: v.x / vv, cy: v.y / vv, vv, iv: 1.0 / vv, w: omega };
        let mut s = Sums([0.0; 8]);
        for i in 0..self.len {
            node(&f, self.px[i], self.py[i], self.pp[i], self.w[i], &mut s);
        }
        s.0
    }

    /// The sums, two nodes per SSE2 register (baseline on x86_64).
    #[cfg(target_arch = "x86_64")]
    fn far_sums_sse2(&self, v: Vec2, omega: f64) -> [f64; 8] {
        use sse2::F2;
        let vv = v.norm();
        let f = Frame {
            cx: F2::splat(v.x / vv),
            cy: F2::splat(v.y / vv),
            vv: F2::splat(vv),
            iv: F2::splat(1.0 / vv),
            w: F2::splat(omega),
        };
        let mut s = Sums([F2::splat(0.0); 8]);
        // The arrays are padded to a multiple of 4 with zero-weight nodes.
        let n = self.w.len();
        let mut i = 0;
        while i + 2 <= n {
            let ld = |a: &[f64]| F2::new(a[i], a[i + 1]);
            node(&f, ld(&self.px), ld(&self.py), ld(&self.pp), ld(&self.w), &mut s);
            i += 2;
        }
        s.0.map(F2::sum)
    }
}

/// Frame entries from the sums (Euler's relations for those with a `vhat`
/// index), rotated back to body axes.
fn assemble(v: Vec2, w: f64, s: [f64; 8]) -> ([[f64; 3]; 3], Tensor3) {
    let vv = v.norm();
    let iv = 1.0 / vv;
    let (cx, cy) = (v.x * iv, v.y * iv);
    // Frame indices: 0 along vhat, 1 along t0, 2 omega.
    let j11 = s[0];
    let j22 = s[1];
    let j12 = -w * vv * s[2];
    let j02 = -w * j22 * iv;
    let j01 = -w * j12 * iv;
    let j00 = -w * j02 * iv;
    let t111 = -3.0 * s[3];
    let t112 = -(s[4] - w * vv * s[7]);
    let t122 = -s[5];
    let t222 = -3.0 * s[6];
    let t022 = -(j22 + w * t222) * iv;
    let t012 = -(j12 + w * t122) * iv;
    let t011 = -(j11 + w * t112) * iv;
    let t002 = -(j02 + w * t022) * iv;
    let t001 = -(j01 + w * t012) * iv;
    let t000 = -(j00 + w * t002) * iv;
    let jf = [[j00, j01, j02], [j01, j11, j12], [j02, j12, j22]];
    let tf = symmetric3(|i, j, k| match (i, j, k) {
        (0, 0, 0) => t000,
        (0, 0, 1) => t001,
        (0, 1, 1) => t011,
        (1, 1, 1) => t111,
        (0, 0, 2) => t002,
        (0, 1, 2) => t012,
        (1, 1, 2) => t112,
        (0, 2, 2) => t022,
        (1, 2, 2) => t122,
        _ => t222,
    });
    // Body axes: q = Q q_frame, Q = [vhat | t0 | e_omega].
    let qm = [[cx, -cy, 0.0], [cy, cx, 0.0], [0.0, 0.0, 1.0]];
    let mut jac = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let mut x = 0.0;
            for (i, qa) in qm[a].iter().enumerate() {
                for (j, qb) in qm[b].iter().enumerate() {
                    x += qa * qb * jf[i][j];
                }
            }
            jac[a][b] = x;
            jac[b][a] = x;
        }
    }
    let tens = symmetric3(|a, b, c| {
        let mut x = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    x += qm[a][i] * qm[b][j] * qm[c][k] * tf[i][j][k];
                }
            }
        }
        x
    });
    (jac, tens)
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::Lane;
    use std::arch::x86_64::*;
    use std::ops::{Add, Mul, Sub};

    /// Two `f64` lanes. SAFETY (every `unsafe` below): SSE2 is part of the
    /// x86_64 baseline, always available; the intrinsics touch no memory.
    #[derive(Clone, Copy)]
    pub(super) struct F2(__m128d);

    impl F2 {
        #[inline(always)]
        pub(super) fn new(lo: f64, hi: f64) -> Self {
            unsafe { F2(_mm_set_pd(hi, lo)) }
        }
        #[inline(always)]
        pub(super) fn sum(self) -> f64 {
            unsafe { _mm_cvtsd_f64(self.0) + _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
        }
    }

    impl Add for F2 {
        type Output = F2;
        #[inline(always)]
        fn add(self, o: F2) -> F2 {
            unsafe { F2(_mm_add_pd(self.0, o.0)) }
        }
    }
    impl Sub for F2 {
        type Output = F2;
        #[inline(always)]
        fn sub(self, o: F2) -> F2 {
            unsafe { F2(_mm_sub_pd(self.0, o.0)) }
        }
    }
    impl Mul for F2 {
        type Output = F2;
        #[inline(always)]
        fn mul(self, o: F2) -> F2 {
            unsafe { F2(_mm_mul_pd(self.0, o.0)) }
        }
    }
    impl Lane for F2 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { F2(_mm_set1_pd(x)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { F2(_mm_sqrt_pd(self.0)) }
        }
        #[inline(always)]
        fn recip(self) -> Self {
            unsafe { F2(_mm_div_pd(_mm_set1_pd(1.0), self.0)) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSE2 and portable sums agree (same formulas, pairwise order).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn far_jet_kernels_agree() {
        let mut set = NodeSet::default();
        for i in 0..37 {
            let t = i as f64 * 0.7;
            set.push(Vec2::new(t.cos(), 0.5 * t.sin()) * (0.1 + 0.02 * i as f64), 0.01 + 0.001 * i as f64);
        }
        for (v, w) in [(Vec2::new(0.3, -1.0), 0.2), (Vec2::new(-2.0, 0.1), -1e-9), (Vec2::new(1.0, 1.0), 0.0)] {
            let (x, y) = (set.far_sums_sse2(v, w), set.far_sums_scalar(v, w));
            for k in 0..8 {
                assert!((x[k] - y[k]).abs() <= 1e-14 * (y[k].abs() + 1e-300), "{k}: {} vs {}", x[k], y[k]);
            }
        }
    }
}
