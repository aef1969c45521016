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
//! Entries that are `O(omega)` with summands linear in `p` at `omega = 0`
//! (`dI1_perp/domega` and two of `d^2 I1/dv domega`) sum to multiples of
//! `sum w p = 0` (exactly 0 in the centroid frame, as `far_field` drops
//! `sum w p x v`) at leading order: they are summed as the difference from
//! the `omega = 0` summand, with the factor `omega` explicit (as `I2` in
//! `far_field`), so they keep their relative accuracy as `omega -> 0`. With
//! `r - V = omega delta`, `delta = (omega |p|^2 - 2 V Y)/(r + V)`:
//! `E3 = ((V - omega Y)/r^3 - 1/V^2)/omega = -Y/r^3 + V rho3`,
//! `E5 = ((V - omega Y)^2/r^5 - 1/V^3)/omega = (omega Y^2 - 2 V Y)/r^5 + V^2 rho5`,
//! `rho_n = (r^-n - V^-n)/omega = -delta (r^(n-1) + ... + V^(n-1))/(r V)^n`
//! `= -delta (1 + s + ... + s^(n-1))/(r^n V)`, `s = r/V`.

use super::NodeSet;
use crate::friction::jet::{symmetric3, Tensor3};
use crate::Vec2;

impl NodeSet {
    /// `(dI/dq, d^2 I/dq^2)` of the far rule at `(v, omega)`, `v != 0`.
    pub(crate) fn far_field_jet(&self, v: Vec2, omega: f64) -> ([[f64; 3]; 3], Tensor3) {
        let vv = v.norm();
        let (cx, cy) = (v.x / vv, v.y / vv); // vhat
        let (iv, w) = (1.0 / vv, omega);
        let (mut j00, mut j11, mut j02, mut j22, mut sxe3) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut t = [0.0; 10]; // 000 001 011 111 002 012 112 022 122 222
        let (mut sxe5, mut sye5) = (0.0, 0.0);
        for i in 0..self.len {
            let (px, py, pp, wt) = (self.px[i], self.py[i], self.pp[i], self.w[i]);
            let x = px * cx + py * cy;
            let y = py * cx - px * cy;
            let a0 = -w * x;
            let a1 = vv - w * y;
            let a2 = x * vv;
            let b2 = w * pp - y * vv;
            let r = (a1 * a1 + a0 * a0).sqrt();
            let q = 1.0 / (r * (r + vv));
            let ir = (r + vv) * q;
            let delta = (w * pp - 2.0 * vv * y) * (r * q);
            let ir2 = ir * ir;
            let ir3 = ir2 * ir;
            let ir5 = ir3 * ir2;
            let s = r * iv;
            let rho3 = -delta * (s * s + s + 1.0) * ir3 * iv;
            let rho5 = -delta * (((s + 1.0) * s + 1.0) * s * s + s + 1.0) * ir5 * iv;
            let e3 = -y * ir3 + vv * rho3;
            let e5 = (w * y * y - 2.0 * vv * y) * ir5 + vv * vv * rho5;
            let (w3, w5) = (wt * ir3, wt * ir5);
            j00 += w3 * a0 * a0;
            j11 += w3 * a1 * a1;
            j02 += w3 * a0 * a2;
            j22 += w3 * a2 * a2;
            sxe3 += wt * x * e3;
            let (a00, a11, a01) = (a0 * a0, a1 * a1, a0 * a1);
            t[0] += w5 * a00 * a1;
            t[1] += w5 * a0 * (2.0 * a11 - a00);
            t[2] += w5 * a1 * (a11 - 2.0 * a00);
            t[3] += w5 * a11 * a0;
            t[4] += w5 * (a00 * b2 + 2.0 * a01 * a2);
            t[5] += w5 * (a01 * b2 - a00 * a2);
            t[6] += w5 * (a11 * w * pp - 2.0 * a01 * a2);
            t[7] += w5 * a2 * (2.0 * a0 * b2 + a1 * a2);
            t[8] += w5 * a2 * (2.0 * a1 * b2 - a0 * a2);
            t[9] += w5 * a2 * a2 * b2;
            sxe5 += wt * x * e5;
            sye5 += wt * y * e5;
        }
        // Frame entries (0 = along vhat, 1 = along t0, 2 = omega).
        let jf = [[j00, -w * w * sxe3, j02], [-w * w * sxe3, j11, w * vv * sxe3], [j02, w * vv * sxe3, j22]];
        let tf = symmetric3(|i, j, k| match (i, j, k) {
            (0, 0, 0) => -3.0 * t[0],
            (0, 0, 1) => -t[1],
            (0, 1, 1) => -t[2],
            (1, 1, 1) => 3.0 * t[3],
            (0, 0, 2) => -t[4],
            (0, 1, 2) => -(t[5] + w * vv * sxe5),
            (1, 1, 2) => -(t[6] - w * vv * sye5),
            (0, 2, 2) => -t[7],
            (1, 2, 2) => -t[8],
            _ => -3.0 * t[9],
        });
        // Back to body axes: q = Q q_frame, Q = [vhat | t0 | e_omega].
        let qm = [[cx, -cy, 0.0], [cy, cx, 0.0], [0.0, 0.0, 1.0]];
        let mut jac = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let mut x = 0.0;
                for i in 0..3 {
                    for j in 0..3 {
                        x += qm[a][i] * qm[b][j] * jf[i][j];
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
}
