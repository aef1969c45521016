//! Quadrature building blocks: Gauss-Legendre nodes, a fixed node set with
//! the cancellation-free far-field kernel, and a stack-only adaptive
//! Gauss-Legendre integrator.

use super::FrictionIntegrals;
use crate::Vec2;

mod far_jet;

/// Gauss-Legendre nodes and weights on `[0, 1]` (Newton on the three-term
/// recurrence; nodes and weights accurate to a few ulps for `n <= 100`).
pub(crate) fn gauss_legendre_01(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // Initial guess (Tricomi), then Newton.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            // Quadratic convergence: once the step is 1e-14, one more step
            // reaches round-off (a fixed 1e-17 test was rarely met, so most
            // nodes ran all 100 iterations).
            if dx.abs() <= 1e-14 {
                let (p, d) = legendre(n, x);
                x -= p / d;
                break;
            }
        }
        let (_, d) = legendre(n, x);
        if d != 0.0 {
            dp = d;
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (1.0 - x), 0.5 * w));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// `(P_n(x), P_n'(x))`.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let nf = n as f64;
    (p1, nf * (x * p1 - p0) / (x * x - 1.0))
}

/// A fixed set of quadrature nodes `p` (body frame, centroid at the origin)
/// and signed weights, used for the far-i.r.c. branch. Structure of arrays,
/// padded to a multiple of `CHUNK`, so that the kernel vectorises.
#[derive(Clone, Debug, Default)]
pub(crate) struct NodeSet {
    px: Vec<f64>,
    py: Vec<f64>,
    pp: Vec<f64>,
    w: Vec<f64>,
    len: usize,
}

const CHUNK: usize = 4;

impl NodeSet {
    /// Add a node; padding nodes sit at the origin with zero weight.
    pub(crate) fn push(&mut self, p: Vec2, w: f64) {
        if self.len == self.w.len() {
            for _ in 0..CHUNK {
                self.px.push(0.0);
                self.py.push(0.0);
                self.pp.push(0.0);
                self.w.push(0.0);
            }
        }
        let i = self.len;
        self.px[i] = p.x;
        self.py[i] = p.y;
        self.pp[i] = p.norm_squared();
        self.w[i] = w;
        self.len += 1;
    }

    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// `I1 = sum w vhat_p`, and `I2` in cancellation-free form: with `k = p x v`,
    /// `|v_p|^2 - |v|^2 = omega (2k + omega |p|^2)`, and `sum w k = 0` dropped
    /// (exactly 0 in the centroid frame),
    /// `I2 = sum w omega/|v_p| (|p|^2 - k (2k + omega |p|^2) / (|v| (|v_p| + |v|)))`.
    /// Every term is O(omega), so I2 keeps its relative accuracy as omega -> 0.
    /// Requires `v != 0`.
    pub(crate) fn far_field(&self, v: Vec2, omega: f64) -> FrictionIntegrals {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: SSE2 is part of the x86_64 baseline, always available.
        unsafe {
            self.far_field_sse2(v, omega)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self.far_field_scalar(v, omega)
        }
    }

    /// Portable version of the far-field kernel.
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    pub(crate) fn far_field_scalar(&self, v: Vec2, omega: f64) -> FrictionIntegrals {
        let (vx, vy) = (v.x, v.y);
        let nv = v.norm();
        let (mut s1x, mut s1y, mut s2) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for i in 0..self.w.len() {
            let (px, py, pp, w) = (self.px[i], self.py[i], self.pp[i], self.w[i]);
            let vpx = vx - omega * py;
            let vpy = vy + omega * px;
            let nvp = (vpx * vpx + vpy * vpy).sqrt();
            let sum = nvp + nv;
            let d = 1.0 / (nvp * nv * sum); // 1/(|v_p||v|(|v_p|+|v|))
            let k = px * vy - py * vx;
            let a = w * nv * sum * d; // w/|v_p|
            let t = pp - k * (2.0 * k + omega * pp) * (nvp * d);
            let j = i % 2;
            s1x[j] += a * vpx;
            s1y[j] += a * vpy;
            s2[j] += a * t;
        }
        FrictionIntegrals { i1: Vec2::new(s1x[0] + s1x[1], s1y[0] + s1y[1]), i2: omega * (s2[0] + s2[1]) }
    }

    /// The same kernel, two nodes per SSE2 register (baseline on x86_64;
    /// the compiler's cost model declines to vectorise sqrt and div itself).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "sse2")]
    fn far_field_sse2(&self, v: Vec2, omega: f64) -> FrictionIntegrals {
        use std::arch::x86_64::*;
        let nv = v.norm();
        let (vx, vy, om, nvv, one, two) = (
            _mm_set1_pd(v.x),
            _mm_set1_pd(v.y),
            _mm_set1_pd(omega),
            _mm_set1_pd(nv),
            _mm_set1_pd(1.0),
            _mm_set1_pd(2.0),
        );
        let (mut s1x, mut s1y, mut s2) = (_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd());
        let n = self.w.len();
        let mut i = 0;
        while i + 2 <= n {
            let px = _mm_set_pd(self.px[i + 1], self.px[i]);
            let py = _mm_set_pd(self.py[i + 1], self.py[i]);
            let pp = _mm_set_pd(self.pp[i + 1], self.pp[i]);
            let w = _mm_set_pd(self.w[i + 1], self.w[i]);
            let vpx = _mm_sub_pd(vx, _mm_mul_pd(om, py));
            let vpy = _mm_add_pd(vy, _mm_mul_pd(om, px));
            let nvp = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(vpx, vpx), _mm_mul_pd(vpy, vpy)));
            let sum = _mm_add_pd(nvp, nvv);
            let d = _mm_div_pd(one, _mm_mul_pd(_mm_mul_pd(nvp, nvv), sum));
            let k = _mm_sub_pd(_mm_mul_pd(px, vy), _mm_mul_pd(py, vx));
            let a = _mm_mul_pd(_mm_mul_pd(w, _mm_mul_pd(nvv, sum)), d);
            let br = _mm_add_pd(_mm_mul_pd(two, k), _mm_mul_pd(om, pp));
            let t = _mm_sub_pd(pp, _mm_mul_pd(_mm_mul_pd(k, br), _mm_mul_pd(nvp, d)));
            s1x = _mm_add_pd(s1x, _mm_mul_pd(a, vpx));
            s1y = _mm_add_pd(s1y, _mm_mul_pd(a, vpy));
            s2 = _mm_add_pd(s2, _mm_mul_pd(a, t));
            i += 2;
        }
        let h = |x: __m128d| _mm_cvtsd_f64(x) + _mm_cvtsd_f64(_mm_unpackhi_pd(x, x));
        FrictionIntegrals { i1: Vec2::new(h(s1x), h(s1y)), i2: omega * h(s2) }
    }
}

/// Vector integrand values: `[I1x, I1y, I2]`.
pub(crate) type V3 = [f64; 3];

#[derive(Clone, Copy)]
struct Panel {
    a: f64,
    b: f64,
    /// Gauss value on each half.
    left: V3,
    right: V3,
    err: f64,
}

/// Maximum number of panels of the adaptive integrator (kept on the stack).
const MAX_PANELS: usize = 96;

/// Globally adaptive Gauss-Legendre quadrature with a bisection error
/// estimate: a panel's value is the sum of the rule on its two halves, its
/// error the difference from the rule on the whole panel.
#[derive(Clone, Debug)]
pub(crate) struct Adaptive {
    x: Vec<f64>,
    w: Vec<f64>,
}

impl Adaptive {
    pub(crate) fn new(n: usize) -> Self {
        let gl = gauss_legendre_01(n);
        Adaptive { x: gl.iter().map(|g| g.0).collect(), w: gl.iter().map(|g| g.1).collect() }
    }

    #[inline]
    fn rule<F: FnMut(f64) -> V3>(&self, f: &mut F, a: f64, b: f64) -> V3 {
        let h = b - a;
        let mut s = [0.0; 3];
        for (x, w) in self.x.iter().zip(&self.w) {
            let v = f(a + h * x);
            for k in 0..3 {
                s[k] += w * v[k];
            }
        }
        [s[0] * h, s[1] * h, s[2] * h]
    }

    /// Integrate `f` over the consecutive intervals of `breaks` until the
    /// summed error estimate (norm `|dx| + |dy| + |dz| * zscale`) is below `tol`.
    /// Returns the integral and the error estimate.
    pub(crate) fn integrate<F: FnMut(f64) -> V3>(&self, mut f: F, breaks: &[f64], zscale: f64, tol: f64) -> (V3, f64) {
        let norm = |a: &V3, b: &V3| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() + (a[2] - b[2]).abs() * zscale;
        let empty = Panel { a: 0.0, b: 0.0, left: [0.0; 3], right: [0.0; 3], err: 0.0 };
        let mut panels = [empty; MAX_PANELS];
        let mut n = 0;
        let make = |f: &mut F, a: f64, b: f64, whole: V3| {
            let m = 0.5 * (a + b);
            let left = self.rule(f, a, m);
            let right = self.rule(f, m, b);
            let sum = [left[0] + right[0], left[1] + right[1], left[2] + right[2]];
            Panel { a, b, left, right, err: norm(&whole, &sum) }
        };
        for ab in breaks.windows(2) {
            let whole = self.rule(&mut f, ab[0], ab[1]);
            panels[n] = make(&mut f, ab[0], ab[1], whole);
            n += 1;
        }
        loop {
            let (mut imax, mut emax, mut etot) = (0, 0.0, 0.0);
            for (i, p) in panels[..n].iter().enumerate() {
                etot += p.err;
                if p.err > emax {
                    emax = p.err;
                    imax = i;
                }
            }
            if etot <= tol || n + 1 > MAX_PANELS || emax == 0.0 {
                let mut s = [0.0; 3];
                for p in &panels[..n] {
                    for (k, sk) in s.iter_mut().enumerate() {
                        *sk += p.left[k] + p.right[k];
                    }
                }
                return (s, etot);
            }
            let p = panels[imax];
            let m = 0.5 * (p.a + p.b);
            if !(m > p.a && m < p.b) {
                // Panel cannot be split further in floating point.
                panels[imax].err = 0.0;
                continue;
            }
            panels[imax] = make(&mut f, p.a, m, p.left);
            panels[n] = make(&mut f, m, p.b, p.right);
            n += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_for_polynomials() {
        for n in [1, 2, 5, 8, 10, 16, 24, 40] {
            let gl = gauss_legendre_01(n);
            for deg in 0..2 * n {
                let s: f64 = gl.iter().map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = 1.0 / (deg as f64 + 1.0);
                assert!((s - exact).abs() < 4e-16, "n {n} deg {deg}: {s} vs {exact}");
            }
        }
    }

    #[test]
    fn far_field_kernels_agree() {
        let mut set = NodeSet::default();
        for i in 0..37 {
            let t = i as f64 * 0.7;
            set.push(Vec2::new(t.cos(), 0.5 * t.sin()) * (0.1 + 0.02 * i as f64), 0.01 + 0.001 * i as f64);
        }
        for (v, w) in [(Vec2::new(0.3, -1.0), 0.2), (Vec2::new(-2.0, 0.1), -1e-9), (Vec2::new(1.0, 1.0), 1e-300)] {
            let (x, y) = (set.far_field(v, w), set.far_field_scalar(v, w));
            assert!((x.i1 - y.i1).norm() < 1e-15 && (x.i2 - y.i2).abs() <= 1e-14 * y.i2.abs(), "{x:?} vs {y:?}");
        }
    }

    #[test]
    fn adaptive_handles_kinks() {
        let q = Adaptive::new(10);
        let (v, _) =
            q.integrate(|x| [x.abs().sqrt(), (x - 0.3).abs(), (1.0 / (1e-6 + x * x))], &[-1.0, 1.0], 1e-6, 1e-14);
        let exact = [4.0 / 3.0, 0.7 * 0.7 / 2.0 + 1.3 * 1.3 / 2.0, 2.0 * (1e3f64).atan() * 1e3];
        for k in 0..3 {
            assert!(((v[k] - exact[k]) / exact[k]).abs() < 1e-10, "{k}: {} vs {}", v[k], exact[k]);
        }
    }
}
