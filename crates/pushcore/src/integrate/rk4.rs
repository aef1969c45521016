//! The classical fixed-step fourth-order Runge-Kutta method.
//!
//! The grid is `t0 + k * dt` (computed from `k`, not accumulated); the last
//! step is shortened to land on `t1` (a grid point within
//! `1e-12 * max(|t1|, dt)` of `t1` is taken as `t1`). The state at an
//! off-grid time `t` in `(t_k, t_k+1)` (a sample or an event) is the RK4 step
//! of size `t - t_k` from the grid point `t_k`, reusing that step's first
//! stage: 3 extra right-hand-side evaluations, and exact for the discrete map
//! (the step of size `t_k+1 - t_k` reproduces the grid state bit for bit).

#![allow(clippy::needless_range_loop)] // several arrays indexed together

use super::{check_state, Counted, FiredEvent, OdeSystem, Run, Segment, MAX_STEPS};
use crate::error::{Error, Result};

/// One RK4 step of size `h` from `(t, y)` with `k1 = f(t, y)` given.
#[inline]
pub(crate) fn step<const N: usize, S: OdeSystem<N>>(
    sys: &mut Counted<'_, S>,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
) -> Result<[f64; N]> {
    let mut yt = [0.0; N];
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    let hh = 0.5 * h;
    let tm = t + hh;
    for i in 0..N {
        yt[i] = y[i] + hh * k1[i];
    }
    sys.rhs(tm, &yt, &mut k2)?;
    for i in 0..N {
        yt[i] = y[i] + hh * k2[i];
    }
    sys.rhs(tm, &yt, &mut k3)?;
    for i in 0..N {
        yt[i] = y[i] + h * k3[i];
    }
    sys.rhs(t + h, &yt, &mut k4)?;
    let h6 = h / 6.0;
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = y[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    check_state("state y", t + h, &out)?;
    Ok(out)
}

pub(crate) fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    dt: f64,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    sample_times: &[f64],
) -> Result<Segment<N>> {
    let mut run = Run::new(sys, t0, t1, sample_times);
    if let Some(seg) = run.start(t0, &y0, t1)? {
        return Ok(seg);
    }
    let n_grid = (t1 - t0) / dt;
    if n_grid > MAX_STEPS as f64 {
        return Err(Error::invalid(
            "method.dt",
            format!("dt = {dt} needs {n_grid:.3e} steps for [{t0}, {t1}], more than {MAX_STEPS}"),
        ));
    }
    let snap = 1e-12 * t1.abs().max(dt);
    let mut t = t0;
    let mut y = y0;
    let mut k1 = [0.0; N];
    let mut k: u64 = 0;
    loop {
        run.sys.rhs(t, &y, &mut k1)?;
        k += 1;
        let mut tb = t0 + (k as f64) * dt;
        let last = tb >= t1 - snap;
        if last {
            tb = t1;
        }
        let h = tb - t;
        if h <= 0.0 {
            return Err(Error::Numerical(format!("RK4 step underflow: dt = {dt:e} does not advance t = {t:e}")));
        }
        let yb = step(&mut run.sys, t, &y, &k1, h)?;
        run.n_steps += 1;

        let (ta, ya) = (t, y);
        let mut state = |sys: &mut Counted<'_, S>, s: f64| -> Result<[f64; N]> {
            if s >= tb {
                Ok(yb)
            } else if s <= ta {
                Ok(ya)
            } else {
                step(sys, ta, &ya, &k1, s - ta)
            }
        };

        if run.events.step_end(run.sys.sys, tb, &yb)? {
            let (index, te) = run.events.locate(&mut run.sys, ta, tb, &mut state)?;
            let ye = state(&mut run.sys, te)?;
            let sys_c = &mut run.sys;
            run.samples.emit(ta, &ya, te, &ye, |s| state(sys_c, s))?;
            return Ok(run.finish((te, ye), Some(FiredEvent { index, t: te })));
        }
        run.events.advance();
        let sys_c = &mut run.sys;
        run.samples.emit(ta, &ya, tb, &yb, |s| state(sys_c, s))?;
        if last {
            return Ok(run.finish((tb, yb), None));
        }
        t = tb;
        y = yb;
    }
}
