//! Dormand-Prince 5(4) (Dormand and Prince 1980) as in Hairer's `dopri5.f`
//! (Hairer, Norsett and Wanner, Solving ODEs I, section II.4-II.6):
//!
//! * FSAL: the seventh stage `f(t + h, y_new)` is the next step's first, so
//!   an accepted or rejected step costs 6 new evaluations;
//! * error norm `sqrt(mean((err_i / (atol + rtol * max(|y_i|, |ynew_i|)))^2))`;
//! * PI (Lund-stabilised) step control with `beta = 0.04`, safety `0.9`,
//!   `h_new / h` in `[0.2, 10]`, and no increase right after a rejection;
//! * Hairer's `hinit` for the first step (one extra evaluation);
//! * the last step stretched (by up to 1 %) or cut to land on `t1`;
//! * Hairer's fourth-order continuous extension (`contd5`, the `d`
//!   coefficients, equal to the last column of scipy's `RK45.P`) for sample
//!   times and event location (no extra evaluations).

#![allow(clippy::needless_range_loop)] // several arrays indexed together

use super::{check_state, Counted, FiredEvent, OdeSystem, Run, Segment, MAX_STEPS};
use crate::error::{Error, Result};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;

// Error estimate: (5th-order) - (4th-order embedded) weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// Dense output (Hairer's contd5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size control (dopri5.f defaults).
const SAFE: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// Relative step size below which the integration gives up.
const H_MIN_REL: f64 = 1e-14;

pub(crate) struct Options {
    pub rtol: f64,
    pub atol: f64,
    pub h0: Option<f64>,
    pub h_max: Option<f64>,
}

/// Hairer's continuous extension on one accepted step.
struct Dense<const N: usize> {
    t: f64,
    h: f64,
    r1: [f64; N],
    r2: [f64; N],
    r3: [f64; N],
    r4: [f64; N],
    r5: [f64; N],
}

impl<const N: usize> Dense<N> {
    fn new(t: f64, h: f64, y: &[f64; N], ynew: &[f64; N], k: &[[f64; N]; 7]) -> Self {
        let mut d = Dense { t, h, r1: *y, r2: [0.0; N], r3: [0.0; N], r4: [0.0; N], r5: [0.0; N] };
        for i in 0..N {
            let ydiff = ynew[i] - y[i];
            let bspl = h * k[0][i] - ydiff;
            d.r2[i] = ydiff;
            d.r3[i] = bspl;
            d.r4[i] = ydiff - h * k[6][i] - bspl;
            d.r5[i] = h * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
        }
        d
    }

    #[inline]
    fn eval(&self, t: f64) -> [f64; N] {
        let s = (t - self.t) / self.h;
        let s1 = 1.0 - s;
        let mut y = [0.0; N];
        for i in 0..N {
            y[i] = self.r1[i] + s * (self.r2[i] + s1 * (self.r3[i] + s * (self.r4[i] + s1 * self.r5[i])));
        }
        y
    }
}

/// Hairer's `hinit`: an initial step from the sizes of `y`, `f` and an
/// estimate of the second derivative (one extra evaluation).
#[allow(clippy::too_many_arguments)]
fn hinit<const N: usize, S: OdeSystem<N>>(
    sys: &mut Counted<'_, S>,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h_cap: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64> {
    const IORD: f64 = 5.0;
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for i in 0..N {
        let sk = atol + rtol * y[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (y[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(h_cap);
    let mut y1 = [0.0; N];
    for i in 0..N {
        y1[i] = y[i] + h * f0[i];
    }
    let mut f1 = [0.0; N];
    sys.rhs(t + h, &y1, &mut f1)?;
    let mut der2 = 0.0;
    for i in 0..N {
        let sk = atol + rtol * y[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (h.abs() * 1e-3).max(1e-6) } else { (0.01 / der12).powf(1.0 / IORD) };
    Ok((100.0 * h.abs()).min(h1).min(h_cap))
}

pub(crate) fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    opts: &Options,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    sample_times: &[f64],
) -> Result<Segment<N>> {
    let Options { rtol, atol, h0, h_max } = *opts;
    let mut run = Run::new(sys, t0, t1, sample_times);
    if let Some(seg) = run.start(t0, &y0, t1)? {
        return Ok(seg);
    }
    let span = t1 - t0;
    let h_max = h_max.unwrap_or(span);
    let h_scale = t0.abs().max(t1.abs());

    // k[0] = f(t, y) (FSAL), k[1..6] the stages, k[6] = f(t + h, y_new).
    let mut k = [[0.0; N]; 7];
    let mut t = t0;
    let mut y = y0;
    run.sys.rhs(t, &y, &mut k[0])?;
    let mut h = match h0 {
        Some(h) => h.min(h_max),
        None => hinit(&mut run.sys, t, &y, &k[0], h_max.min(span), rtol, atol)?,
    };
    let mut facold: f64 = 1e-4;
    let mut reject = false;
    let mut yt = [0.0; N];
    let mut ynew = [0.0; N];

    loop {
        if run.n_steps + run.n_rejected >= MAX_STEPS {
            return Err(Error::Numerical(format!("DOPRI5: more than {MAX_STEPS} steps, stopped at t = {t:e}")));
        }
        let last = t + 1.01 * h > t1;
        if last {
            h = t1 - t;
        } else if h.is_nan() || h < H_MIN_REL * h_scale.max(t.abs()) {
            return Err(Error::Numerical(format!("DOPRI5: step size underflow, h = {h:e} at t = {t:e}")));
        }
        let tb = if last { t1 } else { t + h };

        // The six new stages.
        let [k1, k2, k3, k4, k5, k6, k7] = &mut k;
        for i in 0..N {
            yt[i] = y[i] + h * (A21 * k1[i]);
        }
        run.sys.rhs(t + C2 * h, &yt, k2)?;
        for i in 0..N {
            yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        run.sys.rhs(t + C3 * h, &yt, k3)?;
        for i in 0..N {
            yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        run.sys.rhs(t + C4 * h, &yt, k4)?;
        for i in 0..N {
            yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        run.sys.rhs(t + C5 * h, &yt, k5)?;
        for i in 0..N {
            yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        run.sys.rhs(tb, &yt, k6)?;
        for i in 0..N {
            ynew[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        check_state("state y", tb, &ynew)?;
        run.sys.rhs(tb, &ynew, k7)?;

        // Error estimate.
        let mut err = 0.0;
        for i in 0..N {
            let sk = atol + rtol * y[i].abs().max(ynew[i].abs());
            let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            err += (e / sk).powi(2);
        }
        let err = (err / N.max(1) as f64).sqrt();
        if !err.is_finite() {
            return Err(Error::Numerical(format!("DOPRI5: non-finite error estimate at t = {t:e}")));
        }

        // PI step-size control.
        let fac11 = err.powf(EXPO1);
        let fac = (fac11 / facold.powf(BETA) / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let mut h_new = h / fac;

        if err <= 1.0 {
            facold = err.max(1e-4);
            run.n_steps += 1;
            let (ta, ya) = (t, y);
            let yb = ynew;
            let dense_needed = run.samples.needs_interior(ta, tb);
            let mut fired = run.events.step_end(run.sys.sys, tb, &yb)?;
            let check = !fired && run.sys.sys.checks_interior();
            if fired || dense_needed || check {
                let dense = Dense::new(ta, h, &ya, &yb, &k);
                let state = |s: f64| -> [f64; N] {
                    if s >= tb {
                        yb
                    } else if s <= ta {
                        ya
                    } else {
                        dense.eval(s)
                    }
                };
                // The end of the bracket to locate the event in: the step's,
                // or a time inside it where the system found an event
                // function <= 0 between the step ends.
                let mut hi = tb;
                if check {
                    if let Some(s) = run.sys.sys.interior_event(ta, &ya, tb, &yb, &state).filter(|&s| s > ta && s < tb)
                    {
                        if run.events.step_end(run.sys.sys, s, &state(s))? {
                            (fired, hi) = (true, s);
                        } else {
                            // Not an event after all: the values at tb again.
                            run.events.step_end(run.sys.sys, tb, &yb)?;
                        }
                    }
                }
                if fired {
                    let mut st = |_: &mut Counted<'_, S>, s: f64| Ok(state(s));
                    let (index, te) = run.events.locate(&mut run.sys, ta, hi, &mut st)?;
                    let ye = state(te);
                    check_state("state y", te, &ye)?;
                    run.samples.emit(ta, &ya, te, &ye, |s| Ok(state(s)))?;
                    return Ok(run.finish((te, ye), Some(FiredEvent { index, t: te })));
                }
                run.samples.emit(ta, &ya, tb, &yb, |s| Ok(state(s)))?;
            } else {
                run.samples.emit(ta, &ya, tb, &yb, |_| Ok(yb))?;
            }
            run.events.advance();
            if last {
                return Ok(run.finish((t1, yb), None));
            }
            k[0] = k[6];
            t = tb;
            y = yb;
            if h_new > h_max {
                h_new = h_max;
            }
            if reject {
                h_new = h_new.min(h);
            }
            reject = false;
        } else {
            h_new = h / (1.0 / FAC_MIN).min(fac11 / SAFE);
            reject = true;
            run.n_rejected += 1;
        }
        h = h_new;
    }
}
