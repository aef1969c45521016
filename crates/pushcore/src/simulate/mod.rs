//! The simulator: a scenario in, a sampled trajectory with events out, in the
//! manner of `scipy.integrate.solve_ivp` (status, success, message).

use crate::geometry::finger::wrap_angle;
use crate::geometry::{Curve, Finger, ObjectShape};
use crate::integrate::{integrate_segment, OdeSystem};
use crate::mechanics::contact::contact_orientation;
use crate::mechanics::contact_friction::{cone_tol, remove_slip, ContactMode, CONE_HOLD, ZERO_SLIP};
use crate::mechanics::finger_motion::Piece;
use crate::mechanics::idx::*;
use crate::mechanics::points::{self, Point};
use crate::mechanics::{initial_motion, initial_state, ContactStart, FingerMotion, Pusher, Rates, NSTATE};
use crate::scenario::{DynamicsPath, Scenario, StartFeature};
use crate::{cross, perp, rotate, Error, Result, Vec2};

mod handover;
mod output;
mod run;
mod setup;
mod system;
mod three_point;
mod touch;
mod two_point;

use handover::*;
pub use output::*;
use run::*;
use setup::*;
use system::*;

/// Event function indices. Their meaning depends on the feature:
/// - edge: break (normal force), start and end of the edge, second contact;
/// - vertex: break, the finger's normal reaching the cone side of the
///   previous and of the next edge, another part touching (a line finger's
///   neighbouring corner landing: flush);
/// - flush: the normal force at the edge's first corner, at its second;
/// - none: the gap to the finger (contact regained).
const EV_BREAK: usize = 0;
const EV_START_VERTEX: usize = 1;
const EV_END_VERTEX: usize = 2;
const EV_SECOND: usize = 3;
const EV_REST: usize = 4;
/// Rolling: the force reaches the cone edge; sliding: the slip reaches zero.
const EV_MODE: usize = 5;
/// A two-point contact's second contact: its mode's event, as `EV_MODE`.
const EV_MODE2: usize = 6;
const N_EVENTS: usize = 7;
/// Mode changes closer together than this (s), several in a row, mean that
/// no mode is consistent: the run stops with a message instead of chattering.
const CHATTER_WINDOW: f64 = 1e-9;
const CHATTER_COUNT: usize = 4;
/// Mode chatter with the object and the finger slower than support friction
/// stops the object in this time (s) is their common stop, not a Painleve
/// case: the push goes on from rest.
const CHATTER_STOP: f64 = 1e-8;
/// Feature hand-overs closer together than this (s), this many in a row,
/// mean that neither feature is consistent (a grazing corner): the run
/// stops with a message.
const HANDOVER_WINDOW: f64 = 1e-9;
const HANDOVER_COUNT: usize = 8;

/// Below this speed (m/s, rotation counted at the object's radius) a
/// decelerating object is taken to have stopped. Friction makes the
/// dynamics stiff like 1/speed near rest, so an explicit method can only
/// approach a stop geometrically; the threshold ends that approach with a
/// position error below 1e-13 m.
const REST_SPEED: f64 = 1e-10;
/// The free object's gap (in the finger's normalised frame, or m for a
/// line finger) must fall this far below zero for a touch: a gap that
/// rounds to zero as the finger leaves a contact is not a new one. 1e-14
/// of the finger's size is far below any tolerance of the contact.
const GAP_SLACK: f64 = 1e-14;

/// A line finger regaining contact at a corner lands flush at once when the
/// corner's neighbour would touch within this time (s): two corners that
/// touch within the event tolerance make one two-point impact.
const TOUCH_TIME_TOL: f64 = 1e-9;

/// A flush landing whose leaving corner would leave the line slower than
/// this (m/s) lands flush on both corners. A box taller than sqrt(2) times
/// its landing edge rocks between that edge's corners, each rock slower
/// by a constant factor (rocking_tests.rs): this ends the rocking at a
/// speed that means something (14 impacts there) instead of at roundoff
/// (83, the last ones nanometres and 1e-9 s apart).
const FLUSH_SETTLE_SPEED: f64 = 1e-7;
/// A contact that breaks with the object this close to rest (its stopping
/// distance under support friction below this, m) leaves it at rest: the
/// break and the stop coincide, and the friction's direction, undefined
/// at rest, must not pull it back against the finger.
const STOP_AT_BREAK: f64 = 1e-12;
/// A free object whose velocity turns a right angle from where its run
/// started, by then slower than this fraction of its speed there, has
/// stopped: translation and rotation of a sliding body die out together,
/// so near the stop the velocity's direction settles and its projection
/// on an earlier velocity changes sign at the stop itself (to the
/// integrator's accuracy).
const FREE_STOP: f64 = 1e-6;
/// After a start from rest, the rest event is armed this much later (s), once
/// the object has sped up past REST_SPEED.
const REST_ARMING: f64 = 1e-3;

/// Simulates a push. `Err` only for a scenario that turns out invalid when
/// set up (the object overlapping the finger elsewhere, say); numerical
/// failures come back as a trajectory with `status == -1`.
///
/// ```
/// use pushcore::scenario::Scenario;
/// use pushcore::simulate::{simulate, EventKind};
///
/// // A disk finger (1 cm radius) pushes a 4 cm square from rest, at the
/// // middle of its edge 0 (`s` runs from -0.02 to 0.02 along it).
/// let sc = Scenario::from_json_str(
///     r#"{
///         "finger": {"type": "disk", "radius": 0.01},
///         "object": {"type": "polygon", "mass": 0.1,
///                    "vertices": [[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]]},
///         "support_friction": 0.3,
///         "contact": {"edge": 0, "s": 0.0, "u": 1.5707963267948966},
///         "finger_motion": [{"duration": 0.2, "acceleration": [0.0, 0.5]}],
///         "duration": 0.2,
///         "sample_rate": 50
///     }"#,
/// )?;
/// let tr = simulate(&sc)?;
/// assert!(tr.success());
/// assert_eq!(tr.len(), 11); // t = 0, 0.02, ..., 0.2
/// assert_eq!(tr.events.last().map(|e| e.kind), Some(EventKind::End));
/// # Ok::<(), pushcore::Error>(())
/// ```
pub fn simulate(sc: &Scenario) -> Result<Trajectory> {
    simulate_at(sc, &sc.sample_times())
}

/// As [`simulate`], sampled at `sample_times` (ascending, within
/// `[0, duration]`) instead of the scenario's `sample_rate`. Used by the
/// observers, which need the state at the reading times only.
pub fn simulate_at(sc: &Scenario, sample_times: &[f64]) -> Result<Trajectory> {
    // The steps: `check_sample_times`; `Setup::new` (the pushers of every
    // edge, the finger's motion, the initial state and feature); then, for
    // each piece of the finger's motion, `Run::enter_piece` (the contact
    // mode at its start) and `Run::run_piece` (integration runs from event
    // to event, each event handing the contact over or changing its mode);
    // an event named in `stop_on` ends the push early.
    check_sample_times(sc, sample_times)?;
    let setup = Setup::new(sc)?;
    let mut run = Run::new(setup.y0, setup.feature0);
    // A two-point start: its second contact's mode is new, not a change.
    (run.second, run.second_new) = (setup.second0, setup.second0.is_some());
    let mut tr = Trajectory::default();
    match run.push(sc, &setup, sample_times, &mut tr) {
        Ok(()) => {
            let (pf, _, _) = setup.motion.at(run.t);
            let f = run.feature;
            tr.events.push(setup.event(EventKind::End, run.t, &run.y, pf, f, f));
            tr.status = 0;
            tr.message = "the push reached its duration".into();
            Ok(tr)
        }
        Err(Halt::Invalid(e)) => Err(e),
        Err(Halt::Failed { t, why }) => {
            tr.status = -1;
            tr.message = format!("integration failed at t = {t:.9} s: {why}");
            Ok(tr)
        }
        Err(Halt::Chatter { t }) => {
            tr.status = -1;
            tr.message = format!(
                "the contact mode chatters at t = {t:.9} s: neither rolling nor sliding is consistent \
                 (a Painleve-type case of contact friction)"
            );
            Ok(tr)
        }
        Err(Halt::Event(ev)) => {
            let t = ev.t;
            let kind = ev.kind;
            tr.events.push(*ev);
            tr.status = 1;
            tr.message = format!("stopped at t = {t:.9} s: {}", kind.as_str());
            Ok(tr)
        }
    }
}

/// The sample times must be ascending and within `[0, duration]` (NaN fails
/// every comparison, so it is rejected too).
fn check_sample_times(sc: &Scenario, sample_times: &[f64]) -> Result<()> {
    if let Some(w) = sample_times.windows(2).position(|w| !(w[0] <= w[1])) {
        return Err(Error::invalid("sample_times", format!("must be ascending (entry {})", w + 1)));
    }
    let before_start = sample_times.first().is_some_and(|&t| !(t >= 0.0));
    let after_end = sample_times.last().is_some_and(|&t| !(t <= sc.duration));
    if before_start || after_end {
        return Err(Error::invalid("sample_times", "must lie within [0, duration]"));
    }
    Ok(())
}

#[cfg(test)]
mod collinear_tests;
#[cfg(test)]
mod cone_edge_tests;
#[cfg(test)]
mod drawn_tests;
#[cfg(test)]
mod handover_tests;
#[cfg(test)]
mod rest_tests;
#[cfg(test)]
mod rocking_tests;
