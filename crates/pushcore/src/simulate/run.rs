//! The event loop: the pieces of the finger's motion, integration runs from
//! event to event, recording, and switching the feature.

use super::*;

/// An event that ends the push (status 1).
pub(super) type Stopped = Box<Event>;

/// Why a push ends before its duration.
pub(super) enum Halt {
    /// The scenario is invalid after all (`simulate_at` returns `Err`).
    Invalid(Error),
    /// A numerical failure at `t` (status -1).
    Failed { t: f64, why: String },
    /// The contact mode chatters at `t` (status -1).
    Chatter { t: f64 },
    /// An event named in `stop_on` (status 1).
    Event(Stopped),
}

impl From<Error> for Halt {
    fn from(e: Error) -> Self {
        Halt::Invalid(e)
    }
}

/// A numerical failure at `t`.
pub(super) fn failed(t: f64, why: impl std::fmt::Display) -> Halt {
    Halt::Failed { t, why: why.to_string() }
}

/// What one integration run hands to the next.
pub(super) struct Run {
    /// Time and state where the last run ended.
    pub(super) t: f64,
    pub(super) y: [f64; NSTATE],
    pub(super) feature: Feature,
    /// A two-point contact's second contact.
    pub(super) second: Option<Feature>,
    /// A three-point contact's third contact.
    pub(super) third: Option<Feature>,
    /// A two-point contact's modes at its two contacts.
    pub(super) modes2: [ContactMode; 2],
    /// The second contact was just made (its mode is new, not a change).
    pub(super) second_new: bool,
    /// The contact mode (`None` until first decided).
    pub(super) mode: Option<ContactMode>,
    /// Index of the next sample time to record.
    pub(super) next_sample: usize,
    /// Times of the mode changes so far (to detect chattering).
    pub(super) recent_changes: Vec<f64>,
    /// Times of the feature hand-overs so far.
    pub(super) recent_handovers: Vec<f64>,
    /// The event whose function is zero where the current run starts.
    pub(super) entry_mask: Option<usize>,
    /// The depth (in its event's units) from which the feature's touch
    /// event counts: a free run's start, when a part other than the one
    /// that let go starts at its contact's drift depth ([`FREE_DRIFT`]); a
    /// single contact's second-part touch after a grazing lift-off
    /// ([`LIFT_SLACK`]); 0 otherwise.
    pub(super) touch_offset: f64,
}

/// The deepest start of a free run (free-gap units, normalised by the
/// finger's size for a curved finger) that is the drift of the contact it
/// leaves, not a touch: a two-point contact's second gap, fixed by its
/// touch event's root (to 1e-12 s), is a few 1e-9 off when the pose is
/// re-derived from the other contact. The free run's touch event counts
/// from there, or it would fire at once on a part that separates.
pub(super) const FREE_DRIFT: f64 = 1e-7;

/// The clearance (relative to the finger's size) below zero from which the
/// part that let go at a grazing lift-off (its force through zero, its gap
/// not opening at first order) counts as touching again. With the gap
/// opening at some 1e-8 m/s^2, the clearance's roundoff (some 1e-16) would
/// otherwise make it touch at the next step, let go, and so on without end;
/// 1e-12 of the finger's size is far below the 1e-9 m to which nothing is
/// inside it. An impact's lift-off (the gap opening at a speed) has none.
pub(super) const LIFT_SLACK: f64 = 1e-12;

impl Run {
    pub(super) fn new(y0: [f64; NSTATE], feature: Feature) -> Self {
        Run {
            t: 0.0,
            y: y0,
            feature,
            second: None,
            third: None,
            modes2: [ContactMode::Frictionless; 2],
            second_new: false,
            mode: None,
            next_sample: 0,
            recent_changes: Vec::new(),
            recent_handovers: Vec::new(),
            entry_mask: None,
            touch_offset: 0.0,
        }
    }

    pub(super) fn system<'a>(&self, setup: &'a Setup<'a>, piece: Piece) -> PushSystem<'a> {
        PushSystem {
            setup,
            piece,
            feature: self.feature,
            second: self.second,
            third: self.third,
            modes2: self.modes2,
            slip_from2: [f64::NEG_INFINITY; 2],
            cone_offset: [0.0; 2],
            armed_after: 0.0,
            mode: if self.feature == Feature::None {
                ContactMode::Frictionless
            } else {
                self.mode.unwrap_or(ContactMode::Frictionless)
            },
            slip_from: f64::NEG_INFINITY,
            entry_mask: self.entry_mask.map(|i| (i, self.t)),
            touch_offset: self.touch_offset,
            rest_ref: None,
            last: None,
        }
    }

    /// Every piece of the finger's motion in turn.
    pub(super) fn push(
        &mut self,
        sc: &Scenario,
        setup: &Setup,
        sample_times: &[f64],
        tr: &mut Trajectory,
    ) -> std::result::Result<(), Halt> {
        let n_pieces = setup.motion.pieces.len();
        for (k, piece) in setup.motion.pieces.iter().enumerate() {
            let mut sys = self.system(setup, *piece);
            self.enter_piece(&mut sys, tr, sc)?;
            let last = k + 1 == n_pieces;
            let hi =
                sample_times.partition_point(|&ts| if last { ts <= piece.t1 } else { ts <= piece.t1 * (1.0 + 1e-14) });
            self.run_piece(&mut sys, tr, sc, &sample_times[..hi])?;
        }
        Ok(())
    }

    /// The mode at the start of a piece, where the finger's acceleration
    /// jumps (a rolling force can leave the cone there): decided afresh
    /// unless the contact slides with a real slip.
    pub(super) fn enter_piece(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
    ) -> std::result::Result<(), Halt> {
        if sys.feature == Feature::None {
            return Ok(());
        }
        if sys.third.is_some() {
            return self.settle_three(sys, tr, sc);
        }
        if sys.second.is_some() {
            // The finger's acceleration jumps: the modes are chosen afresh.
            return self.settle_two(sys, tr, sc);
        }
        let t0 = sys.piece.t0;
        let (pf, vf, af) = sys.piece.at(t0);
        let slip = sys.setup.slip(sys.feature, &self.y, pf, vf);
        let redecide = match self.mode {
            None => true,
            Some(ContactMode::Frictionless) => false,
            Some(ContactMode::Sliding { .. }) => slip.abs() <= ZERO_SLIP,
            Some(ContactMode::Rolling) => true,
        };
        if !redecide {
            return Ok(());
        }
        if sys.setup.mu_c() > 0.0 && slip.abs() <= ZERO_SLIP {
            self.remove_slip(sys, pf, vf);
        }
        let (new, r) = mode_for_state(sys, &self.y, pf, vf, af).map_err(|e| failed(t0, e))?;
        if self.mode.is_some_and(|m| m != new) {
            self.mode_event(sys, tr, sc, t0, new)?;
        }
        set_mode(sys, tr, new, t0, &self.y, vf, Some(r));
        self.mode = Some(new);
        Ok(())
    }

    pub(super) fn remove_slip(&mut self, sys: &PushSystem, pf: Vec2, vf: Vec2) {
        match sys.feature {
            Feature::Edge(_) => remove_slip(sys.pusher(), &mut self.y, vf),
            Feature::Vertex(_) | Feature::Flush(_) => {
                let fl = sys.setup.sc.finger.local(self.y[U]);
                let t = fl.d1 / fl.d1.norm();
                let slip = sys.setup.slip(sys.feature, &self.y, pf, vf);
                self.y[VX] -= slip * t.x;
                self.y[VY] -= slip * t.y;
            }
            Feature::None => {}
        }
    }

    /// One piece may take several runs: the object can come to rest on the
    /// way (the rest event) and start again from rest, the contact mode can
    /// change and the contact can hand over to another feature.
    /// `sample_times` ends with the piece's last sample.
    pub(super) fn run_piece(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        sample_times: &[f64],
    ) -> std::result::Result<(), Halt> {
        let mut t0 = sys.piece.t0;
        loop {
            let Some(index) = self.integrate_run(sys, tr, sc, t0, sample_times)? else { return Ok(()) };
            let (_, vf, af) = sys.piece.at(self.t);
            match (sys.feature, index) {
                (Feature::None, EV_REST) => {
                    // The velocity turned a right angle from the run's start:
                    // a stop if it is small by then, else the run goes on
                    // from here with the new reference.
                    let w = self.y[OMEGA] * sys.setup.radius;
                    let speed = (self.y[VX] * self.y[VX] + self.y[VY] * self.y[VY] + w * w).sqrt();
                    let r = sys.rest_ref.unwrap_or([0.0; 3]);
                    let ref_speed = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                    if speed <= REST_SPEED.max(FREE_STOP * ref_speed) {
                        (self.y[VX], self.y[VY], self.y[OMEGA]) = (0.0, 0.0, 0.0);
                        sys.last = None;
                    }
                }
                (_, EV_REST) => self.restart_from_rest(sys, tr, sc, vf, af)?,
                _ if sys.third.is_some() => self.three_point_event(sys, tr, sc, index)?,
                (Feature::None, EV_BREAK) => self.regain(sys, tr, sc)?,
                (_, EV_MODE | EV_MODE2) if sys.second.is_some() => self.change_two_modes(sys, tr, sc, index)?,
                (_, EV_MODE) => self.change_mode(sys, tr, sc, vf, af)?,
                _ => self.hand_over(sys, tr, sc, index)?,
            }
            t0 = self.t;
        }
    }

    /// Integrates from `t0` to the end of the piece or the first event,
    /// recording the samples on the way; the event's index, if one fired.
    pub(super) fn integrate_run(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        t0: f64,
        sample_times: &[f64],
    ) -> std::result::Result<Option<usize>, Halt> {
        sys.armed_after = if at_rest(&self.y) { t0 + REST_ARMING } else { t0 };
        sys.entry_mask = self.entry_mask.map(|i| (i, t0));
        sys.rest_ref = (sys.feature == Feature::None && !at_rest(&self.y))
            .then(|| [self.y[VX], self.y[VY], self.y[OMEGA] * sys.setup.radius]);
        let hi = sample_times.len();
        let times = &sample_times[self.next_sample.min(hi)..hi];
        // An event that lands on the piece's end (to the integrator's time
        // equality) leaves nothing to integrate there.
        let t1 =
            if sys.piece.t1 - t0 <= crate::integrate::TIME_EQ_REL * sys.piece.t1.abs() { t0 } else { sys.piece.t1 };
        let method = free_run_method(sys, &sc.method, &self.y, t0, t1);
        let seg = if sys.feature == Feature::None {
            integrate_segment(&mut FreeRun { sys, last: None }, &method, t0, self.y, t1, times)
        } else {
            integrate_segment(sys, &method, t0, self.y, t1, times)
        }
        .map_err(|e| failed(self.t, format!("(or after) {e}")))?;
        tr.stats.n_rhs += seg.n_rhs;
        tr.stats.n_steps += seg.n_steps;
        tr.stats.n_rejected += seg.n_rejected;
        for (ts, ys) in &seg.samples {
            push_sample(tr, sys, *ts, ys)?;
        }
        self.next_sample += seg.samples.len();
        (self.t, self.y) = seg.end;
        if seg.event.is_some() || seg.end.0 > t0 {
            self.entry_mask = None;
        }
        Ok(seg.event.map(|ev| ev.index))
    }

    /// Records `ev`; an event kind named in `stop_on` ends the push there.
    pub(super) fn record(&self, tr: &mut Trajectory, sc: &Scenario, ev: Event) -> std::result::Result<(), Halt> {
        if sc.stop_on.contains(&ev.kind) {
            return Err(Halt::Event(Box::new(ev)));
        }
        tr.events.push(ev);
        Ok(())
    }

    pub(super) fn mode_event(
        &self,
        sys: &PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        t: f64,
        mode: ContactMode,
    ) -> std::result::Result<(), Halt> {
        let (pf, _, _) = sys.piece.at(t);
        let mut e = sys.setup.event(EventKind::ModeChange, t, &self.y, pf, sys.feature, sys.feature);
        e.mode = Some(Mode::of(mode));
        self.record(tr, sc, e)
    }

    /// Switches to `to` at the current time with `y` already in its
    /// coordinates, masking the event `mask` that the hand-over starts on.
    pub(super) fn switch(
        &mut self,
        sys: &mut PushSystem,
        to: Feature,
        mask: Option<usize>,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        self.recent_handovers.push(t);
        let n = self.recent_handovers.len();
        if n >= HANDOVER_COUNT && t - self.recent_handovers[n - HANDOVER_COUNT] <= HANDOVER_WINDOW {
            return Err(failed(
                t,
                "the contact hands over back and forth between features (a grazing contact that no single \
                 feature is consistent with)",
            ));
        }
        if to == Feature::None {
            self.release(sys);
            self.stop_at_break(sys);
        }
        self.touch_offset = 0.0;
        if to == Feature::None {
            let (pf, _, _) = sys.piece.at(t);
            let g = sys.setup.free_gap(&self.y, pf).0;
            if (-FREE_DRIFT..0.0).contains(&g) {
                self.touch_offset = -g;
            }
        }
        sys.touch_offset = self.touch_offset;
        self.feature = to;
        sys.feature = to;
        (self.second, sys.second) = (None, None);
        (self.third, sys.third) = (None, None);
        sys.last = None;
        self.entry_mask = mask;
        sys.entry_mask = mask.map(|i| (i, t));
        if to == Feature::None {
            sys.mode = ContactMode::Frictionless;
        }
        Ok(())
    }

    /// At a break the contact's normal velocity is zero (the constraint held
    /// up to this instant); what the integration left of it, if closing, is
    /// drift (4e-10 m/s on an ellipse after 0.33 s), and the free object would
    /// touch again within a microsecond on it. So a closing normal velocity
    /// at the contact being left is taken out of the object's velocity.
    fn release(&mut self, sys: &PushSystem) {
        let (pts, count) = sys.setup.contact_points(self.feature, &self.y);
        let (_, vf, _) = sys.piece.at(self.t);
        for p in &pts[..count] {
            let v = Vec2::new(self.y[VX], self.y[VY]);
            let wn = p.normal_speed(v, self.y[OMEGA], vf);
            if wn < 0.0 {
                (self.y[VX], self.y[VY]) = (v.x - wn * p.n.x, v.y - wn * p.n.y);
            }
        }
    }

    /// A break with the object this close to rest leaves it at rest.
    pub(super) fn stop_at_break(&mut self, sys: &PushSystem) {
        let w = self.y[OMEGA] * sys.setup.radius;
        let v2 = self.y[VX] * self.y[VX] + self.y[VY] * self.y[VY] + w * w;
        let decel = sys.setup.sc.support_friction * sys.setup.sc.gravity;
        if decel > 0.0 && v2 <= 2.0 * decel * STOP_AT_BREAK {
            (self.y[VX], self.y[VY], self.y[OMEGA]) = (0.0, 0.0, 0.0);
        }
    }

    /// Puts the state on the current contact's exact pose (the reported
    /// one) at an event, so that the next feature's gaps start at zero, not
    /// at the integrated pose's drift.
    pub(super) fn project(&mut self, sys: &PushSystem) {
        if self.feature != Feature::None {
            let (pf, _, _) = sys.piece.at(self.t);
            let (pos, th, _) = sys.setup.pose(self.feature, &self.y, pf);
            (self.y[X], self.y[Y], self.y[THETA]) = (pos.x, pos.y, th);
        }
    }
}

/// Fraction of the finger's (or the object's, if smaller) size that the
/// finger may move relative to a free object in one step.
pub(super) const FREE_STEP_FRACTION: f64 = 0.1;

/// The method for a run: off contact the step is capped so that the finger
/// moves at most [`FREE_STEP_FRACTION`] of its size relative to the object
/// per step. A touch between two step ends is caught by [`FreeRun`]'s
/// check inside the steps whatever the step; the cap keeps the free runs'
/// steps (and so their numbers) as they were before that check.
pub(super) fn free_run_method(
    sys: &PushSystem,
    method: &crate::integrate::Integrator,
    y: &[f64; NSTATE],
    t0: f64,
    t1: f64,
) -> crate::integrate::Integrator {
    use crate::integrate::Integrator;
    let Integrator::Dopri5 { rtol, atol, h0, h_max } = *method else { return *method };
    if sys.feature != Feature::None {
        return *method;
    }
    let size = match sys.setup.sc.finger {
        Finger::Disk { radius } => radius,
        Finger::Ellipse { a, b, .. } => a.min(b),
        Finger::Line { .. } => return *method,
    }
    .min(sys.setup.radius);
    // The finger's velocity is linear in t over the piece; the free object
    // only slows down under support friction.
    let (_, v0, _) = sys.piece.at(t0);
    let (_, v1, _) = sys.piece.at(t1);
    let speed = v0.norm().max(v1.norm()) + Vec2::new(y[VX], y[VY]).norm() + y[OMEGA].abs() * sys.setup.radius;
    if !(speed > 0.0 && size > 0.0) {
        return *method;
    }
    let cap = FREE_STEP_FRACTION * size / speed;
    Integrator::Dopri5 { rtol, atol, h0, h_max: Some(h_max.map_or(cap, |h| h.min(cap))) }
}

/// A free run's system: the push's, with every step also searched for a
/// touch between its ends ([`Setup::hidden_touch`]), so that the finger or
/// a corner cannot pass through between two steps with the gap positive at
/// both (DOPRI5; a fixed-step RK4 run checks its grid points only).
pub(super) struct FreeRun<'s, 'a> {
    pub(super) sys: &'s mut PushSystem<'a>,
    /// The distance to the finger at the last step's end: the next step's
    /// start.
    pub(super) last: Option<(f64, [f64; NSTATE], f64)>,
}

#[cfg(test)]
thread_local! {
    /// Tests: check the free runs' step ends only (the search inside the
    /// steps off), to show what it catches.
    pub(super) static STEP_ENDS_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

impl OdeSystem<NSTATE> for FreeRun<'_, '_> {
    fn rhs(&mut self, t: f64, y: &[f64; NSTATE], dy: &mut [f64; NSTATE]) -> Result<()> {
        self.sys.rhs(t, y, dy)
    }

    fn n_events(&self) -> usize {
        self.sys.n_events()
    }

    fn events(&mut self, t: f64, y: &[f64; NSTATE], out: &mut [f64]) {
        self.sys.events(t, y, out)
    }

    fn checks_interior(&self) -> bool {
        #[cfg(test)]
        if STEP_ENDS_ONLY.with(|c| c.get()) {
            return false;
        }
        true
    }

    fn interior_event(
        &mut self,
        ta: f64,
        ya: &[f64; NSTATE],
        tb: f64,
        yb: &[f64; NSTATE],
        state: &dyn Fn(f64) -> [f64; NSTATE],
    ) -> Option<f64> {
        let setup = self.sys.setup;
        let piece = self.sys.piece;
        let da = match self.last {
            Some((t, y, d)) if t == ta && y == *ya => d,
            _ => setup.free_distance(ya, piece.at(ta).0),
        };
        let db = setup.free_distance(yb, piece.at(tb).0);
        self.last = Some((tb, *yb, db));
        setup.hidden_touch(&piece, (ta, ya, da), (tb, yb, db), state)
    }
}
