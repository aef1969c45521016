//! Time integration of one smooth segment of a push: the classical fixed-step
//! RK4 (the paper's method) and Dormand-Prince 5(4) with Hairer's step-size
//! control and continuous extension, both with terminal event location.
//!
//! # Why our own integrators
//!
//! The maintained Rust ODE crates (for example `ode_solvers`, whose `Dopri5`
//! is a port of Hairer's code) give dense output but no event location, so
//! stopping a segment exactly where a contact opens, a sliding velocity
//! vanishes or a friction cone is left would have to be bolted on from the
//! outside by re-running steps. They also allocate (`Vec`-backed state and
//! output on every call) and make no promise of bitwise reproducibility. The
//! pushing state is small (`N = 8`) and the right-hand side expensive, so
//! what we need is different from what those crates optimise for:
//!
//! * fixed-size `[f64; N]` states on the stack, no heap allocation inside
//!   the stepping loop (the only allocations are the sample vector, reserved
//!   up front, the event buffers, made once per call, and error messages);
//! * terminal events located on the method's own interpolant (the dense
//!   output for DOPRI5, a partial step for RK4) to 1e-12 s, with no extra
//!   right-hand-side evaluations for DOPRI5;
//! * bitwise determinism: no threads, no hashing, a fixed order of floating
//!   point operations, so the same call gives the same bits every time;
//! * exact control of the grid (the paper's fixed-step RK4 must be
//!   reproducible step for step).
//!
//! # Use
//!
//! The caller integrates one smooth piece at a time (the finger's
//! acceleration is piecewise constant) with [`integrate_segment`], and starts
//! the next piece from [`Segment::end`]. Each event is terminal: the first
//! event function to go from `> 0` to `<= 0` ends the segment at the located
//! time, and the caller decides what to do next (switch contact mode, ...).
//!
//! # Conventions
//!
//! * Two times are "equal" when they differ by at most `1e-12 * |t|`
//!   ([`TIME_EQ_REL`]): a sample time equal to `t0`, a step end (an RK4 grid
//!   point) or the event time takes that point's state, not an
//!   interpolated one.
//! * A located event time `t_e` is the right end of a bracket no wider than
//!   [`EVENT_TIME_TOL`] (plus a few ulps of `t_e`), so the reported state
//!   always has the event function `<= 0`: the event has happened.
//! * An event function that dips below zero and comes back within a single
//!   step is not seen (only step ends are checked), as in every
//!   sign-change event detector; keep `dt` / `h_max` below the time scale of
//!   such features, or (DOPRI5) let the system search the step's
//!   interpolant for such a dip ([`OdeSystem::interior_event`]).

mod dopri5;
mod events;
mod rk4;
#[cfg(test)]
mod tests;

use crate::error::{Error, Result};

pub use events::brent_root;

/// Absolute tolerance (s) to which event times are located.
pub const EVENT_TIME_TOL: f64 = 1e-12;

/// Relative tolerance under which two times are taken as equal.
pub const TIME_EQ_REL: f64 = 1e-12;

/// Upper bound on the number of steps (accepted plus rejected) in one
/// segment; beyond it the integration fails instead of running for ever.
pub const MAX_STEPS: usize = 10_000_000;

/// An ODE `dy/dt = f(t, y)` with `N` state components and optional event
/// functions.
pub trait OdeSystem<const N: usize> {
    /// `dy/dt` at `(t, y)`. An `Err` stops the integration and is returned
    /// unchanged by [`integrate_segment`].
    fn rhs(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Result<()>;

    /// Number of event functions.
    fn n_events(&self) -> usize {
        0
    }

    /// Event function values at `(t, y)` into `out` (of length exactly
    /// `n_events()`). An event fires when a value goes from `> 0` to `<= 0`
    /// (only that direction); every event is terminal. A non-finite value is
    /// an error.
    fn events(&mut self, _t: f64, _y: &[f64; N], _out: &mut [f64]) {}

    /// Whether DOPRI5 asks [`OdeSystem::interior_event`] after every
    /// accepted step on which no event fired at the step ends.
    fn checks_interior(&self) -> bool {
        false
    }

    /// A time `s` in `(ta, tb)` at which an event function is `<= 0` on the
    /// accepted step's interpolant `state`, if the system finds one: an
    /// event that dips below zero and comes back within one step, which the
    /// step-end check cannot see. The event is then located in `(ta, s]`.
    /// Asked only where [`OdeSystem::checks_interior`] says so.
    fn interior_event(
        &mut self,
        _ta: f64,
        _ya: &[f64; N],
        _tb: f64,
        _yb: &[f64; N],
        _state: &dyn Fn(f64) -> [f64; N],
    ) -> Option<f64> {
        None
    }
}

/// The integration method and its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical fixed-step fourth-order Runge-Kutta with step `dt > 0`. The
    /// grid is `t0 + k * dt`; the last step is shortened to land on `t1`.
    Rk4 { dt: f64 },
    /// Dormand-Prince 5(4) with FSAL, Hairer's error norm and PI step-size
    /// control, and the fourth-order continuous extension. `atol > 0`,
    /// `rtol >= 0`; `h0` is the first step (Hairer's `hinit` when `None`),
    /// `h_max` the largest step (the segment length when `None`).
    Dopri5 { rtol: f64, atol: f64, h0: Option<f64>, h_max: Option<f64> },
}

impl Integrator {
    /// `Integrator::Rk4 { dt }`.
    pub fn rk4(dt: f64) -> Self {
        Integrator::Rk4 { dt }
    }

    /// `Integrator::Dopri5` with the given tolerances, automatic initial step and
    /// no step-size limit beyond the segment length.
    pub fn dopri5(rtol: f64, atol: f64) -> Self {
        Integrator::Dopri5 { rtol, atol, h0: None, h_max: None }
    }

    fn validate(&self) -> Result<()> {
        let pos = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(field, format!("must be finite and > 0, got {v}")))
            }
        };
        match *self {
            Integrator::Rk4 { dt } => pos("method.dt", dt),
            Integrator::Dopri5 { rtol, atol, h0, h_max } => {
                if !(rtol.is_finite() && rtol >= 0.0) {
                    return Err(Error::invalid("method.rtol", format!("must be finite and >= 0, got {rtol}")));
                }
                pos("method.atol", atol)?;
                if let Some(h) = h0 {
                    pos("method.h0", h)?;
                }
                if let Some(h) = h_max {
                    pos("method.h_max", h)?;
                }
                Ok(())
            }
        }
    }
}

/// The event that ended a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiredEvent {
    /// Index of the event function (the lowest one on a tie).
    pub index: usize,
    /// Located time of the crossing.
    pub t: f64,
}

/// The result of integrating one segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment<const N: usize> {
    /// `(requested time, state)` for each requested sample time reached, in
    /// order: those `<= t1`, or `<=` the event time when an event fired.
    pub samples: Vec<(f64, [f64; N])>,
    /// Final time and state: the event's, or `t1`'s.
    pub end: (f64, [f64; N]),
    /// The first event in time, if one fired.
    pub event: Option<FiredEvent>,
    /// Right-hand-side evaluations (including the initial-step estimate and
    /// the partial RK4 steps for samples and event location).
    pub n_rhs: usize,
    /// Accepted steps (RK4: grid steps taken, including a step cut short by
    /// an event).
    pub n_steps: usize,
    /// Rejected steps, all of them (Hairer's `NREJCT` leaves out those before
    /// the first accepted step); always 0 for RK4.
    pub n_rejected: usize,
}

/// Integrate from `(t0, y0)` to `t1 >= t0`, reporting the state at each time
/// in `sample_times` (sorted, within `[t0, t1]`; `t0` itself allowed) and
/// stopping early at the first event.
///
/// Event functions are checked at `t0` first: if one is already `<= 0`
/// there, that event (lowest index) is reported at `t0` with no
/// integration. `t1 == t0` is allowed (nothing is integrated).
///
/// Sample times may lie outside `[t0, t1]` by `1e-12 * max(|t0|, |t1|)`;
/// such a sample is reported with its requested time and the state at the
/// nearer end.
///
/// Errors: `Error::Invalid` for bad arguments; `Error::Numerical` for a
/// non-finite state, derivative or event value (the message says at which
/// `t`), a step-size underflow, or more than [`MAX_STEPS`] steps; an error
/// returned by `sys.rhs` is passed through unchanged.
pub fn integrate_segment<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    method: &Integrator,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    sample_times: &[f64],
) -> Result<Segment<N>> {
    validate_args(t0, &y0, t1, sample_times)?;
    method.validate()?;
    match *method {
        Integrator::Rk4 { dt } => rk4::integrate(sys, dt, t0, y0, t1, sample_times),
        Integrator::Dopri5 { rtol, atol, h0, h_max } => {
            let opts = dopri5::Options { rtol, atol, h0, h_max };
            dopri5::integrate(sys, &opts, t0, y0, t1, sample_times)
        }
    }
}

fn validate_args<const N: usize>(t0: f64, y0: &[f64; N], t1: f64, sample_times: &[f64]) -> Result<()> {
    if !t0.is_finite() {
        return Err(Error::invalid("t0", format!("must be finite, got {t0}")));
    }
    if !t1.is_finite() {
        return Err(Error::invalid("t1", format!("must be finite, got {t1}")));
    }
    if t1 < t0 {
        return Err(Error::invalid("t1", format!("must be >= t0 = {t0}, got {t1}")));
    }
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(format!("y0[{i}]"), format!("must be finite, got {}", y0[i])));
    }
    let slack = TIME_EQ_REL * t0.abs().max(t1.abs());
    let mut prev = f64::NEG_INFINITY;
    for (k, &s) in sample_times.iter().enumerate() {
        let field = || format!("sample_times[{k}]");
        if !s.is_finite() {
            return Err(Error::invalid(field(), format!("must be finite, got {s}")));
        }
        if s < t0 - slack || s > t1 + slack {
            return Err(Error::invalid(field(), format!("{s} is outside [t0, t1] = [{t0}, {t1}]")));
        }
        if s < prev {
            return Err(Error::invalid(field(), format!("{s} < the previous sample time {prev}: must be sorted")));
        }
        prev = s;
    }
    Ok(())
}

/// The equality tolerance at time `t`.
#[inline]
pub(crate) fn eq_tol(t: f64) -> f64 {
    TIME_EQ_REL * t.abs()
}

/// `Err(Numerical)` naming the first non-finite component of `y`.
#[inline]
pub(crate) fn check_state<const N: usize>(what: &str, t: f64, y: &[f64; N]) -> Result<()> {
    match y.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::Numerical(format!("non-finite {what}[{i}] = {} at t = {t:e}", y[i]))),
    }
}

/// The system with a right-hand-side counter and the finiteness check.
pub(crate) struct Counted<'a, S> {
    pub sys: &'a mut S,
    pub n_rhs: usize,
}

impl<S> Counted<'_, S> {
    #[inline]
    pub fn rhs<const N: usize>(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Result<()>
    where
        S: OdeSystem<N>,
    {
        self.n_rhs += 1;
        self.sys.rhs(t, y, dy)?;
        check_state("derivative dy", t, dy)
    }
}

/// Requested sample times and the samples produced so far.
pub(crate) struct Sampler<'s, const N: usize> {
    times: &'s [f64],
    next: usize,
    lo: f64,
    hi: f64,
    pub out: Vec<(f64, [f64; N])>,
}

impl<'s, const N: usize> Sampler<'s, N> {
    pub fn new(times: &'s [f64], t0: f64, t1: f64) -> Self {
        Sampler { times, next: 0, lo: t0, hi: t1, out: Vec::with_capacity(times.len()) }
    }

    /// Whether a pending sample lies strictly inside `(ta, lim)` (beyond the
    /// equality tolerance), i.e. would need the interpolant.
    pub fn needs_interior(&self, ta: f64, lim: f64) -> bool {
        match self.times.get(self.next) {
            None => false,
            Some(&req) => {
                let s = req.clamp(self.lo, self.hi);
                s > ta + eq_tol(ta) && s < lim - eq_tol(lim)
            }
        }
    }

    /// Emit the pending samples up to `lim` for a step that starts at
    /// `(ta, ya)`: a sample equal to `lim` (to [`TIME_EQ_REL`]) gets `ylim`,
    /// one equal to `ta` gets `ya`, others `interp(s)`.
    pub fn emit<F>(&mut self, ta: f64, ya: &[f64; N], lim: f64, ylim: &[f64; N], mut interp: F) -> Result<()>
    where
        F: FnMut(f64) -> Result<[f64; N]>,
    {
        while let Some(&req) = self.times.get(self.next) {
            let s = req.clamp(self.lo, self.hi);
            let y = if s > lim + eq_tol(lim) {
                break;
            } else if s >= lim - eq_tol(lim) {
                *ylim
            } else if s <= ta + eq_tol(ta) {
                *ya
            } else {
                interp(s)?
            };
            self.out.push((req, y));
            self.next += 1;
        }
        Ok(())
    }
}

/// What the integrators share: counters, samples and event buffers.
pub(crate) struct Run<'a, 's, const N: usize, S> {
    pub sys: Counted<'a, S>,
    pub samples: Sampler<'s, N>,
    pub events: events::Events,
    pub n_steps: usize,
    pub n_rejected: usize,
}

impl<'a, 's, const N: usize, S: OdeSystem<N>> Run<'a, 's, N, S> {
    pub fn new(sys: &'a mut S, t0: f64, t1: f64, sample_times: &'s [f64]) -> Self {
        let n_ev = sys.n_events();
        Run {
            sys: Counted { sys, n_rhs: 0 },
            samples: Sampler::new(sample_times, t0, t1),
            events: events::Events::new(n_ev),
            n_steps: 0,
            n_rejected: 0,
        }
    }

    /// The work common to both methods at `t0`: samples at `t0`, events at
    /// `t0`. Returns the finished segment when there is nothing to integrate
    /// (an event at `t0`, or `t1 == t0`).
    pub fn start(&mut self, t0: f64, y0: &[f64; N], t1: f64) -> Result<Option<Segment<N>>> {
        self.samples.emit(t0, y0, t0, y0, |_| Ok(*y0))?;
        if let Some(index) = self.events.initial(self.sys.sys, t0, y0)? {
            return Ok(Some(self.finish((t0, *y0), Some(FiredEvent { index, t: t0 }))));
        }
        if t1 <= t0 {
            return Ok(Some(self.finish((t0, *y0), None)));
        }
        Ok(None)
    }

    pub fn finish(&mut self, end: (f64, [f64; N]), event: Option<FiredEvent>) -> Segment<N> {
        Segment {
            samples: std::mem::take(&mut self.samples.out),
            end,
            event,
            n_rhs: self.sys.n_rhs,
            n_steps: self.n_steps,
            n_rejected: self.n_rejected,
        }
    }
}
