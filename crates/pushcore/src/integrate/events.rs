//! Event detection (sign changes from `> 0` to `<= 0` at step ends) and
//! location (Brent's method on the method's interpolant).

use super::{Counted, OdeSystem, EVENT_TIME_TOL};
use crate::error::{Error, Result};

/// Brent's method (Brent 1973, `zeroin`) for a sign change of `f` in
/// `[a, b]`, where `fa = f(a) > 0` and `fb = f(b) <= 0` (a value of exactly
/// zero counts as "crossed").
///
/// Returns the end of the final bracket on which `f <= 0`; that bracket is
/// at most `tol + 4 eps |t|` wide, so the returned time is within that of a
/// crossing, and never before it. `f` is not called at `a` or `b`.
/// An `Err` from `f` is passed through. Never panics; if the arguments do not
/// bracket (`fa <= 0` or `fb > 0` or NaN) it returns an `Err`.
pub fn brent_root<F>(mut f: F, a: f64, fa: f64, b: f64, fb: f64, tol: f64) -> Result<f64>
where
    F: FnMut(f64) -> Result<f64>,
{
    if !(fa > 0.0 && fb <= 0.0) {
        return Err(Error::Numerical(format!("brent_root: no bracket, f({a}) = {fa}, f({b}) = {fb}")));
    }
    const EPS: f64 = f64::EPSILON;
    const MAX_ITER: usize = 400;
    let neg = |v: f64| v <= 0.0;
    let (mut a, mut fa, mut b, mut fb) = (a, fa, b, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..MAX_ITER {
        if neg(fb) == neg(fc) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * EPS * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation, or the secant when a == c.
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < 3.0 * xm * q - (tol1 * q).abs() && p < (0.5 * e * q).abs() {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
        if fb.is_nan() {
            return Err(Error::Numerical(format!("event function is NaN at t = {b:e}")));
        }
    }
    // [b, c] brackets the crossing; return its "crossed" end.
    Ok(if neg(fb) { b } else { c })
}

/// Event-function buffers, made once per segment.
pub(crate) struct Events {
    n: usize,
    /// Values at the current step start (all `> 0`).
    g_a: Vec<f64>,
    /// Values at the trial step end.
    g_b: Vec<f64>,
    /// Values at the current best event time.
    g_t: Vec<f64>,
    scratch: Vec<f64>,
}

/// Evaluate all event functions and check they are finite.
fn eval<const N: usize, S: OdeSystem<N>>(sys: &mut S, t: f64, y: &[f64; N], out: &mut [f64]) -> Result<()> {
    sys.events(t, y, out);
    match out.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::Numerical(format!("non-finite event function {i} = {} at t = {t:e}", out[i]))),
    }
}

impl Events {
    pub fn new(n: usize) -> Self {
        Events { n, g_a: vec![0.0; n], g_b: vec![0.0; n], g_t: vec![0.0; n], scratch: vec![0.0; n] }
    }

    /// Evaluate at `t0`; the lowest index already `<= 0`, if any.
    pub fn initial<const N: usize, S: OdeSystem<N>>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64; N],
    ) -> Result<Option<usize>> {
        if self.n == 0 {
            return Ok(None);
        }
        eval(sys, t0, y0, &mut self.g_a)?;
        Ok(self.g_a.iter().position(|&g| g <= 0.0))
    }

    /// Evaluate at an accepted step end; whether any event fired.
    pub fn step_end<const N: usize, S: OdeSystem<N>>(&mut self, sys: &mut S, tb: f64, yb: &[f64; N]) -> Result<bool> {
        if self.n == 0 {
            return Ok(false);
        }
        eval(sys, tb, yb, &mut self.g_b)?;
        Ok(self.g_b.iter().any(|&g| g <= 0.0))
    }

    /// Move to the next step (after `step_end` returned `false`).
    pub fn advance(&mut self) {
        std::mem::swap(&mut self.g_a, &mut self.g_b);
    }

    /// Locate the first crossing in `(ta, tb]` among the event functions that
    /// fired at `tb` (after `step_end` returned `true`). `state(sys, t)` is
    /// the interpolant on `[ta, tb]`. Returns `(index, t)`; ties (within
    /// [`EVENT_TIME_TOL`]) go to the lowest index.
    pub fn locate<'a, const N: usize, S, F>(
        &mut self,
        sys: &mut Counted<'a, S>,
        ta: f64,
        tb: f64,
        state: &mut F,
    ) -> Result<(usize, f64)>
    where
        S: OdeSystem<N>,
        F: FnMut(&mut Counted<'a, S>, f64) -> Result<[f64; N]>,
    {
        let Events { n, g_a, g_b, g_t, scratch } = self;
        // Brent's final bracket is `tol + 4 eps |t|` wide: ask for less so
        // the total stays within EVENT_TIME_TOL (while |t| < ~1000 s).
        let tol = (EVENT_TIME_TOL - 4.0 * f64::EPSILON * ta.abs().max(tb.abs())).max(0.0);
        let mut best: Option<(usize, f64)> = None;
        let mut have_g_t = false;
        for i in 0..*n {
            if g_b[i] > 0.0 {
                continue;
            }
            let (hi, g_hi) = match best {
                None => (tb, g_b[i]),
                Some((_, t_best)) => {
                    if !have_g_t {
                        let y = state(sys, t_best)?;
                        eval(sys.sys, t_best, &y, g_t)?;
                        have_g_t = true;
                    }
                    if g_t[i] > 0.0 {
                        // Crosses after the current best.
                        continue;
                    }
                    (t_best, g_t[i])
                }
            };
            let ti = brent_root(
                |t| {
                    let y = state(sys, t)?;
                    eval(sys.sys, t, &y, scratch)?;
                    Ok(scratch[i])
                },
                ta,
                g_a[i],
                hi,
                g_hi,
                tol,
            )?;
            match best {
                Some((_, t_best)) if ti >= t_best - EVENT_TIME_TOL => {}
                _ => {
                    best = Some((i, ti));
                    have_g_t = false;
                }
            }
        }
        best.ok_or_else(|| Error::Numerical(format!("internal: no fired event to locate in ({ta:e}, {tb:e}]")))
    }
}
