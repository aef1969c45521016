//! Exact first and second derivatives of the support-friction integrals
//! (eq 18) with respect to the body velocity, for the observers (Section
//! 4.1 needs `dGamma` in closed form and second derivatives for
//! `dL_f^2 omega`).
//!
//! Variables `q = (v_x, v_y, omega)` (body frame, centroid velocity and
//! angular velocity), outputs `I = (I1_x, I1_y, I2)`. Layout:
//!
//! ```text
//! grad[(i, j)]  = dI_i / dq_j,               i, j in 0..3
//! hess[i][(j, k)] = d^2 I_i / (dq_j dq_k)
//! ```
//!
//! Structure, used by the implementation and checked by the tests: `I` is
//! the gradient of the dissipation potential `Phi(q) = ∫_B |v_p| dA`
//! (`d|v_p|/dv = vhat_p`, `d|v_p|/domega = p x vhat_p`), so `grad` is the
//! Hessian of `Phi` (symmetric: `dI1/domega = dI2/dv`) and `hess` its third
//! derivatives (symmetric in all three indices). `Phi` is homogeneous of
//! degree 1, `I` of degree 0, hence `grad q = 0` and `hess[i] q = -grad` row
//! `i`; `grad` scales like `1/|q|`, `hess` like `1/|q|^2`.

use super::FrictionIntegrals;
use nalgebra::Matrix3;

/// How a [`FrictionJet`] was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JetStatus {
    /// Values, gradient and Hessian exact (analytic).
    Smooth,
    /// The i.r.c. lies on the boundary (within `1e-12 R` of an edge or a
    /// vertex), where the integrals are only `C^1`: values and gradient are
    /// exact, the Hessian is log-divergent (its normal-normal part grows like
    /// `2 ln(R/dist)`) and is returned finite, as the exact one at the i.r.c.
    /// computed from `(v, omega)` (see `PolygonRegion::friction_jet`).
    IrcOnBoundary,
    /// `v = 0`, `omega = 0`: the integrals are returned as zero (as
    /// `friction_integrals` does) and the derivatives, undefined, as zero.
    Rest,
    /// Non-finite input: everything NaN.
    NonFinite,
}

/// The support-friction integrals with their exact gradient and Hessian in
/// `q = (v_x, v_y, omega)` (see the module documentation for the layout).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionJet {
    /// `I1`, `I2`, bitwise equal to `friction_integrals(v, omega)`.
    pub value: FrictionIntegrals,
    /// `grad[(i, j)] = dI_i/dq_j`, `I = (I1_x, I1_y, I2)`; symmetric.
    pub grad: Matrix3<f64>,
    /// `hess[i][(j, k)] = d^2 I_i/(dq_j dq_k)`; symmetric in `(i, j, k)`.
    pub hess: [Matrix3<f64>; 3],
    pub status: JetStatus,
}

/// Third-order tensor `t[i][j][k]`.
pub(crate) type Tensor3 = [[[f64; 3]; 3]; 3];

impl FrictionJet {
    /// Assemble from the symmetric derivatives of `Phi` in unit-normalised
    /// variables `q / s`: `grad = jac / s`, `hess = tens / s^2`.
    pub(crate) fn from_normalized(
        value: FrictionIntegrals,
        jac: &[[f64; 3]; 3],
        tens: &Tensor3,
        inv_s: f64,
        status: JetStatus,
    ) -> Self {
        let inv2 = inv_s * inv_s;
        let grad = Matrix3::from_fn(|i, j| jac[i][j] * inv_s);
        let hess = [0, 1, 2].map(|i| Matrix3::from_fn(|j, k| tens[i][j][k] * inv2));
        FrictionJet { value, grad, hess, status }
    }

    /// Every entry `x` (value, gradient, Hessian).
    pub(crate) fn filled(value: FrictionIntegrals, x: f64, status: JetStatus) -> Self {
        FrictionJet { value, grad: Matrix3::repeat(x), hess: [Matrix3::repeat(x); 3], status }
    }
}

/// Fill a fully symmetric 3-tensor from its 10 independent entries, given as
/// a function of the sorted index triple.
pub(crate) fn symmetric3(f: impl Fn(usize, usize, usize) -> f64) -> Tensor3 {
    let mut t = [[[0.0; 3]; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            for k in j..3 {
                let x = f(i, j, k);
                for (a, b, c) in [(i, j, k), (i, k, j), (j, i, k), (j, k, i), (k, i, j), (k, j, i)] {
                    t[a][b][c] = x;
                }
            }
        }
    }
    t
}
