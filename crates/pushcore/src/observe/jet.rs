//! Second-order forward automatic differentiation: a value with its
//! gradient and Hessian with respect to `N` independent variables.
//!
//! The GHO observer needs `d L_f omega` exactly and `d L_f^2 omega`, which
//! involves the Hessian of `L_f omega`; evaluating the drift once on jets
//! gives both, without nested finite differences.

use std::ops::{Add, Div, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<const N: usize> {
    pub v: f64,
    pub g: [f64; N],
    /// Symmetric; both triangles are kept.
    pub h: [[f64; N]; N],
}

impl<const N: usize> Jet<N> {
    pub fn constant(v: f64) -> Self {
        Jet { v, g: [0.0; N], h: [[0.0; N]; N] }
    }

    /// The independent variable `i` at value `v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut j = Self::constant(v);
        j.g[i] = 1.0;
        j
    }

    /// `phi(self)` for a scalar function with `phi(v) = d0`, `phi' = d1`,
    /// `phi'' = d2` (the chain rule to second order).
    pub fn chain(&self, d0: f64, d1: f64, d2: f64) -> Self {
        let mut out = Self::constant(d0);
        for i in 0..N {
            out.g[i] = d1 * self.g[i];
            for j in 0..N {
                out.h[i][j] = d1 * self.h[i][j] + d2 * self.g[i] * self.g[j];
            }
        }
        out
    }

    /// `F(q_1, .., q_M)` with `F`'s value, gradient `dq` and Hessian `hq` in
    /// its arguments, the arguments being jets.
    pub fn compose<const M: usize>(q: &[Jet<N>; M], f: f64, dq: &[f64; M], hq: &[[f64; M]; M]) -> Self {
        let mut out = Self::constant(f);
        for a in 0..M {
            for i in 0..N {
                out.g[i] += dq[a] * q[a].g[i];
                for j in 0..N {
                    out.h[i][j] += dq[a] * q[a].h[i][j];
                }
            }
        }
        for a in 0..M {
            for b in 0..M {
                if hq[a][b] == 0.0 {
                    continue;
                }
                for i in 0..N {
                    for j in 0..N {
                        out.h[i][j] += hq[a][b] * q[a].g[i] * q[b].g[j];
                    }
                }
            }
        }
        out
    }

    pub fn sin(&self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }

    pub fn cos(&self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }

    pub fn sq(&self) -> Self {
        *self * *self
    }

    pub fn recip(&self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }

    pub fn scale(&self, k: f64) -> Self {
        let mut out = *self;
        out.v *= k;
        for i in 0..N {
            out.g[i] *= k;
            for j in 0..N {
                out.h[i][j] *= k;
            }
        }
        out
    }

    pub fn is_finite(&self) -> bool {
        self.v.is_finite() && self.g.iter().all(|x| x.is_finite()) && self.h.iter().flatten().all(|x| x.is_finite())
    }
}

impl<const N: usize> Add for Jet<N> {
    type Output = Self;
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for i in 0..N {
            self.g[i] += o.g[i];
            for j in 0..N {
                self.h[i][j] += o.h[i][j];
            }
        }
        self
    }
}

impl<const N: usize> Sub for Jet<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

impl<const N: usize> Neg for Jet<N> {
    type Output = Self;
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
}

impl<const N: usize> Mul for Jet<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let mut out = Self::constant(self.v * o.v);
        for i in 0..N {
            out.g[i] = self.v * o.g[i] + o.v * self.g[i];
            for j in 0..N {
                out.h[i][j] = self.v * o.h[i][j] + o.v * self.h[i][j] + self.g[i] * o.g[j] + o.g[i] * self.g[j];
            }
        }
        out
    }
}

impl<const N: usize> Div for Jet<N> {
    type Output = Self;
    /// `a / b = a * (1 / b)`: the product rule through [`Jet::recip`]'s
    /// derivatives, hence the `*` inside `div`.
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn div(self, o: Self) -> Self {
        self * o.recip()
    }
}

impl<const N: usize> Add<f64> for Jet<N> {
    type Output = Self;
    fn add(mut self, k: f64) -> Self {
        self.v += k;
        self
    }
}

impl<const N: usize> Sub<f64> for Jet<N> {
    type Output = Self;
    fn sub(mut self, k: f64) -> Self {
        self.v -= k;
        self
    }
}

impl<const N: usize> Mul<f64> for Jet<N> {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        self.scale(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x, y) = sin(x) y^2 / (1 + x y) against its hand derivatives.
    #[test]
    fn jets_match_hand_derivatives() {
        let (x0, y0) = (0.7, 0.8);
        let x = Jet::<2>::var(x0, 0);
        let y = Jet::<2>::var(y0, 1);
        let f = x.sin() * y.sq() / ((x * y) + 1.0);
        let d = 1.0 + x0 * y0;
        let (s, c) = x0.sin_cos();
        let val = s * y0 * y0 / d;
        assert!((f.v - val).abs() < 1e-14 * val.abs());
        // Central differences of the value for the gradient, of the gradient
        // for the Hessian (independent of the jet algebra).
        let fun = |x: f64, y: f64| x.sin() * y * y / (1.0 + x * y);
        let h = 1e-5;
        let gx = (fun(x0 + h, y0) - fun(x0 - h, y0)) / (2.0 * h);
        let gy = (fun(x0, y0 + h) - fun(x0, y0 - h)) / (2.0 * h);
        assert!(
            (f.g[0] - gx).abs() < 1e-8 * (1.0 + gx.abs()) && (f.g[1] - gy).abs() < 1e-8 * (1.0 + gy.abs()),
            "{:?} vs {gx} {gy}",
            f.g
        );
        let h = 1e-4; // second differences: round-off ~ eps / h^2
        let fxx = (fun(x0 + h, y0) - 2.0 * val + fun(x0 - h, y0)) / (h * h);
        let fxy =
            (fun(x0 + h, y0 + h) - fun(x0 + h, y0 - h) - fun(x0 - h, y0 + h) + fun(x0 - h, y0 - h)) / (4.0 * h * h);
        let fyy = (fun(x0, y0 + h) - 2.0 * val + fun(x0, y0 - h)) / (h * h);
        assert!(
            (f.h[0][0] - fxx).abs() < 1e-5 * (1.0 + fxx.abs())
                && (f.h[0][1] - fxy).abs() < 1e-5 * (1.0 + fxy.abs())
                && (f.h[1][1] - fyy).abs() < 1e-5 * (1.0 + fyy.abs()),
            "{:?} vs {fxx} {fxy} {fyy}",
            f.h
        );
        assert!((f.h[0][1] - f.h[1][0]).abs() < 1e-14 * f.h[0][1].abs());
        let _ = c;
    }

    #[test]
    fn compose_is_the_chain_rule() {
        // F(q1, q2) = q1^2 q2 with q1 = x + y, q2 = x y, against direct jets.
        let x = Jet::<2>::var(0.3, 0);
        let y = Jet::<2>::var(1.7, 1);
        let (q1, q2) = (x + y, x * y);
        let f = Jet::compose(
            &[q1, q2],
            q1.v * q1.v * q2.v,
            &[2.0 * q1.v * q2.v, q1.v * q1.v],
            &[[2.0 * q2.v, 2.0 * q1.v], [2.0 * q1.v, 0.0]],
        );
        let direct = q1.sq() * q2;
        for i in 0..2 {
            assert!((f.g[i] - direct.g[i]).abs() < 1e-14);
            for j in 0..2 {
                assert!((f.h[i][j] - direct.h[i][j]).abs() < 1e-13);
            }
        }
    }
}
