//! Exact gradient and Hessian of `I1`, `I2` over a polygon (see
//! [`crate::friction::FrictionJet`] for the layout): edge line integrals
//! about the i.r.c. when it is near, the differentiated far rule when far.
//!
//! About the i.r.c. (`omega != 0`, `c = perp(v)/omega`): the dissipation
//! potential is `Phi = |omega| J0(c)`, `J0(c) = ∫_B |p - c| dA`, so with
//! `M = d^2 J0/dc^2`, `T0 = d^3 J0/dc^3`, `B = omega dc/dq = [R90 | -c]`
//! (2 x 3; `R90 v = perp(v)`) and `N = B^T M B` (perspective-function rules):
//!
//! ```text
//! dI/dq = N / |omega|,
//! d^2 I/dq_a dq_b dq_g = sign(omega)/omega^2 (T0(B_a, B_b, B_g)
//!                        - δ_a2 N_bg - δ_b2 N_ag - δ_g2 N_ab).
//! ```
//!
//! By the divergence theorem (`dJ0/dc = -∫ q/|q|`, `q = p - c`, `n` the
//! outward normal), `M = ∮ (q/|q|) n^T ds` and
//! `T0_jkl = -∮ n_k (δ_jl/|q| - q_j q_l/|q|^3) ds`, edge by edge in closed
//! form. On an edge with unit direction `e`, `n = (e_y, -e_x)`,
//! `q = τ e + d n` for `τ` from `t_a` to `t_b`:
//!
//! ```text
//! ∫ q/|q| = e (|b| - |a|) + n d As,      As = asinh(t_b/|d|) - asinh(t_a/|d|),
//! ∫ (I - q q^T/|q|^2)/|q| = P e e^T + (As - P) n n^T - Q (e n^T + n e^T),
//! P = t_b/|b| - t_a/|a|,   Q = d (1/|a| - 1/|b|),
//! ```
//!
//! each evaluated without cancellation. `M` and `T0` are symmetrised (their
//! antisymmetric parts cancel between edges).
//!
//! The i.r.c. on the boundary: `As` diverges like `-2 ln |d|` as the i.r.c.
//! approaches an edge (or a vertex), so the Hessian is log-divergent there
//! (the integrals are `C^1`, not `C^2`); the gradient stays bounded and
//! continuous. The jet is the exact one at the i.r.c. as computed from
//! `(v, omega)`, whose distance from the boundary is itself only known to
//! rounding (`~1e-16 R`), so the Hessian's normal-normal part there is of
//! size `2 ln(R/dist)` (about 75 at rounding distance) times its scale. When
//! `c` is within `ON_BOUNDARY R` of an edge or vertex the status is
//! [`JetStatus::IrcOnBoundary`]. Exact zeros (`d = 0` with the i.r.c. on the
//! edge or at a vertex) would make `As` infinite and `P` `0/0`: edges with
//! `|d| <= D_TINY R` take `|d| = D_TINY R` in `As`, `P` and the norms
//! (`Q`, `d As` keep the true `d`), so the Hessian stays finite (normal-normal
//! part at most `2 ln(1e100) ~ 460` times its scale) and nothing is NaN.

use super::{asinh_diff, PolygonRegion, D_TINY, POLYGON_KAPPA};
use crate::friction::jet::{symmetric3, FrictionJet, JetStatus, Tensor3};
use crate::friction::quadrature::NodeSet;
use crate::friction::{normalize, SupportRegion};
use crate::{cross, perp, Vec2};

/// Distance from the boundary, in units of `R`, within which the i.r.c. is
/// reported as on it ([`JetStatus::IrcOnBoundary`]: Hessian near-singular).
const ON_BOUNDARY: f64 = 1e-12;

/// `(M, T0, on_boundary)`: second and third derivatives of `J0` in `c`.
type IrcDerivatives = ([[f64; 2]; 2], [[[f64; 2]; 2]; 2], bool);

impl PolygonRegion {
    /// `I1`, `I2` (bitwise equal to [`SupportRegion::friction_integrals`]) with
    /// their exact gradient and Hessian in `q = (v_x, v_y, omega)`, for any
    /// `(v, omega)` with `|v| + |omega| R > 0`. Same regime switch as the
    /// values: edge line integrals about the i.r.c. for `|c| <= KAPPA R`, the
    /// analytically differentiated far rule beyond, the region's moments for
    /// `omega = 0` (where the far rule's summands are polynomials).
    ///
    /// ```
    /// use pushcore::friction::{PolygonRegion, SupportRegion};
    /// use pushcore::Vec2;
    /// let sq = [Vec2::new(-1.0, -1.0), Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0), Vec2::new(-1.0, 1.0)];
    /// let reg = PolygonRegion::new(&sq);
    /// let (v, w) = (Vec2::new(0.3, -0.2), 0.5);
    /// let jet = reg.friction_jet(v, w);
    /// assert_eq!(jet.value, reg.friction_integrals(v, w));
    /// // Degree-0 homogeneity: grad q = 0.
    /// let q = nalgebra::Vector3::new(v.x, v.y, w);
    /// assert!((jet.grad * q).norm() < 1e-12);
    /// ```
    pub fn friction_jet(&self, v: Vec2, omega: f64) -> FrictionJet {
        let value = self.friction_integrals(v, omega);
        // The same normalisation and branch tests as `dispatch`.
        let (vn, wn) = match normalize(v, omega, self.radius) {
            Ok(x) => x,
            Err(res) if res.i2.is_nan() => return FrictionJet::filled(res, f64::NAN, JetStatus::NonFinite),
            Err(res) => return FrictionJet::filled(res, 0.0, JetStatus::Rest),
        };
        let inv_s = 1.0 / v.x.abs().max(v.y.abs()).max(omega.abs() * self.radius);
        if wn == 0.0 {
            // Pure translation (eq 16): the jet from the region's moments.
            let (sxx, sxy, sxxy) = self.frame_moments(vn / vn.norm());
            let (jac, tens) = NodeSet::translation_jet(vn, self.area, sxx, sxy, sxxy);
            FrictionJet::from_normalized(value, &jac, &tens, inv_s, JetStatus::Smooth)
        } else if vn.norm() <= POLYGON_KAPPA * self.radius * wn.abs() {
            let (jac, tens, on_boundary) = self.irc_jet(Vec2::new(-vn.y / wn, vn.x / wn), wn);
            let status = if on_boundary { JetStatus::IrcOnBoundary } else { JetStatus::Smooth };
            FrictionJet::from_normalized(value, &jac, &tens, inv_s, status)
        } else {
            let (jac, tens) = self.far.far_field_jet(vn, wn);
            FrictionJet::from_normalized(value, &jac, &tens, inv_s, JetStatus::Smooth)
        }
    }

    /// `∫ X^2`, `∫ X Y`, `∫ X^2 Y` over the region, `X = p.vh`,
    /// `Y = p.perp(vh)`: signed triangles `(0, a, b)`, with
    /// `∫ x_i x_j x_l = k/60 (3 a_i a_j a_l + (a_i a_j b_l + 2 perms) + (a_i b_j b_l + 2 perms) + 3 b_i b_j b_l)`.
    fn frame_moments(&self, vh: Vec2) -> (f64, f64, f64) {
        let t0 = perp(vh);
        let n = self.edges.len();
        let (mut sxx, mut sxy, mut sxxy) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (a, b) = (self.edges[i].p, self.edges[(i + 1) % n].p);
            let k = cross(a, b);
            let (xa, ya, xb, yb) = (a.dot(&vh), a.dot(&t0), b.dot(&vh), b.dot(&t0));
            sxx += k * (xa * xa + xa * xb + xb * xb) / 12.0;
            sxy += k * (2.0 * xa * ya + xa * yb + xb * ya + 2.0 * xb * yb) / 24.0;
            sxxy += k
                * (3.0 * xa * xa * ya
                    + xa * xa * yb
                    + 2.0 * xa * xb * ya
                    + xb * xb * ya
                    + 2.0 * xa * xb * yb
                    + 3.0 * xb * xb * yb)
                / 60.0;
        }
        (sxx, sxy, sxxy)
    }

    /// `M`, `T0` of `J0` at `c`: edge line integrals (module documentation),
    /// and whether `c` is on the boundary (within `ON_BOUNDARY R`).
    fn irc_derivatives(&self, c: Vec2) -> IrcDerivatives {
        let tiny = D_TINY * self.radius;
        let near = ON_BOUNDARY * self.radius;
        let mut m = [[0.0; 2]; 2];
        let mut t3 = [[[0.0; 2]; 2]; 2];
        let mut on_boundary = false;
        for edge in &self.edges {
            let a = edge.p - c;
            let (e, len) = (edge.e, edge.len);
            let n = Vec2::new(e.y, -e.x);
            let d = cross(a, e);
            let ta = a.dot(&e);
            let tb = ta + len;
            let ad = d.abs().max(tiny);
            if d.abs() <= near && ta <= near && tb >= -near {
                on_boundary = true;
            }
            let (na, nb) = ((ta * ta + ad * ad).sqrt(), (tb * tb + ad * ad).sqrt());
            let (s, t) = (na + nb, ta + tb);
            let as_ = asinh_diff(ta, tb, na, nb, ad, len, s, t);
            let dn = len * t / s; // |b| - |a|
                                  // P = t_b/|b| - t_a/|a|: for t_a, t_b of one sign,
                                  // t_b |a| - t_a |b| = d^2 (t_b^2 - t_a^2)/(t_b |a| + t_a |b|).
            let p = if ta >= 0.0 || tb <= 0.0 {
                ad * ad * len * t.abs() / (na * nb * (tb.abs() * na + ta.abs() * nb))
            } else {
                tb / nb - ta / na
            };
            let q = d * dn / (na * nb);
            let da = d * as_;
            let ap = as_ - p;
            for j in 0..2 {
                for k in 0..2 {
                    m[j][k] += dn * e[j] * n[k] + da * n[j] * n[k];
                    for l in 0..2 {
                        let kjl = p * e[j] * e[l] + ap * n[j] * n[l] - q * (e[j] * n[l] + n[j] * e[l]);
                        t3[j][k][l] -= n[k] * kjl;
                    }
                }
            }
        }
        let ms = 0.5 * (m[0][1] + m[1][0]);
        m[0][1] = ms;
        m[1][0] = ms;
        // Fully symmetric part: 4 independent entries.
        let t001 = (t3[0][0][1] + t3[0][1][0] + t3[1][0][0]) / 3.0;
        let t011 = (t3[0][1][1] + t3[1][0][1] + t3[1][1][0]) / 3.0;
        let (t000, t111) = (t3[0][0][0], t3[1][1][1]);
        let t3 = [[[t000, t001], [t001, t011]], [[t001, t011], [t011, t111]]];
        (m, t3, on_boundary)
    }

    /// Normalised jet about the i.r.c. `c` (`omega != 0`): the perspective
    /// rules of the module documentation.
    fn irc_jet(&self, c: Vec2, omega: f64) -> ([[f64; 3]; 3], Tensor3, bool) {
        let (m, t0, on_boundary) = self.irc_derivatives(c);
        let b = [[0.0, -1.0, -c.x], [1.0, 0.0, -c.y]];
        // N = B^T M B.
        let mut mb = [[0.0; 3]; 2];
        for i in 0..2 {
            for a in 0..3 {
                mb[i][a] = m[i][0] * b[0][a] + m[i][1] * b[1][a];
            }
        }
        let mut nn = [[0.0; 3]; 3];
        for a in 0..3 {
            for g in a..3 {
                let x = b[0][a] * mb[0][g] + b[1][a] * mb[1][g];
                nn[a][g] = x;
                nn[g][a] = x;
            }
        }
        let aw = omega.abs();
        let jac = nn.map(|row| row.map(|x| x / aw));
        // T0(B_a, B_b, B_g), one index at a time.
        let mut t1 = [[[0.0; 3]; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                for g in 0..3 {
                    t1[i][j][g] = t0[i][j][0] * b[0][g] + t0[i][j][1] * b[1][g];
                }
            }
        }
        let mut t2 = [[[0.0; 3]; 3]; 2];
        for i in 0..2 {
            for bb in 0..3 {
                for g in 0..3 {
                    t2[i][bb][g] = b[0][bb] * t1[i][0][g] + b[1][bb] * t1[i][1][g];
                }
            }
        }
        let f = omega.signum() / (omega * omega);
        let tens = symmetric3(|a, bb, g| {
            let mut x = b[0][a] * t2[0][bb][g] + b[1][a] * t2[1][bb][g];
            if a == 2 {
                x -= nn[bb][g];
            }
            if bb == 2 {
                x -= nn[a][g];
            }
            if g == 2 {
                x -= nn[a][bb];
            }
            f * x
        });
        (jac, tens, on_boundary)
    }
}

#[cfg(test)]
mod tests;
