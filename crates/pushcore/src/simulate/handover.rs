//! The hand-over rules: what each event does to the contact (breaks,
//! corners, edges, flush landings, impacts, regained contact, rest, mode
//! changes), and the contact-mode choice.

use super::*;

impl Run {
    /// The contact's mode once it is on a new feature (and whether that
    /// feature pushes: a new contact that would pull breaks at once).
    pub(super) fn settle(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, vf, af) = sys.piece.at(t);
        if sys.feature == Feature::None {
            return Ok(());
        }
        self.project(sys);
        sys.last = None;
        if sys.third.is_some() {
            return self.settle_three(sys, tr, sc);
        }
        if sys.second.is_some() {
            return self.settle_two(sys, tr, sc);
        }
        if sys.setup.mu_c() > 0.0 && sys.setup.slip(sys.feature, &self.y, pf, vf).abs() <= ZERO_SLIP {
            self.remove_slip(sys, pf, vf);
        }
        let (m, r) = match mode_for_state(sys, &self.y, pf, vf, af) {
            Ok(x) => x,
            Err(e) => return Err(failed(t, e)),
        };
        // Which corner of a flush edge lets go first, if one pulls.
        // (Both pulling: the whole edge lets go, a break.)
        let flush_lift = match (sys.feature, r) {
            (Feature::Flush(_), e) if e.la < 0.0 && e.lb < 0.0 => None,
            (Feature::Flush(i), e) if e.la < 0.0 || e.lb < 0.0 => Some(if e.la < e.lb { i + 1 } else { i }),
            _ => None,
        };
        if let Some(k) = flush_lift {
            let n = sys.setup.geo.vertices.len();
            let k = k % n;
            let from = sys.feature;
            let y0 = self.y;
            if let Feature::Flush(i) = from {
                if k != i {
                    self.y[U] += sys
                        .setup
                        .sc
                        .finger
                        .local(self.y[U])
                        .d1
                        .dot(&(sys.setup.vertex_world(&self.y, k) - sys.setup.vertex_world(&self.y, i)));
                }
            }
            // The corner left pulls too (a pull on the whole edge): the edge
            // lets go at once, one break.
            if corner_pulls(sys, &self.y, k, t).map_err(|e| failed(t, e))? {
                self.y = y0;
                self.stop_at_break(sys);
                self.record(tr, sc, sys.setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
                return self.switch(sys, Feature::None, Some(EV_BREAK));
            }
            // `u` on the flush edge before, the state at the corner's `u` after.
            let mut ev = sys.setup.event(EventKind::Vertex, t, &y0, pf, from, Feature::Vertex(k));
            ev.state = sys.setup.event(EventKind::Vertex, t, &self.y, pf, from, Feature::Vertex(k)).state;
            self.record(tr, sc, ev)?;
            self.switch(sys, Feature::Vertex(k), Some(EV_SECOND))?;
            return self.settle(sys, tr, sc);
        }
        if r.r.lambda < 0.0 || (matches!(sys.feature, Feature::Flush(_)) && r.la < 0.0 && r.lb < 0.0) {
            let from = sys.feature;
            self.stop_at_break(sys);
            self.record(tr, sc, sys.setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
            self.switch(sys, Feature::None, Some(EV_BREAK))?;
            return Ok(());
        }
        if self.mode.is_some_and(|old| old != m) {
            self.mode_event(sys, tr, sc, t, m)?;
        }
        set_mode(sys, tr, m, t, &self.y, vf, Some(r));
        self.mode = Some(m);
        Ok(())
    }

    /// A break, a corner, an edge, a flush landing or a second contact.
    pub(super) fn hand_over(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        index: usize,
    ) -> std::result::Result<(), Halt> {
        self.project(sys);
        sys.last = None;
        if sys.second.is_some() {
            return self.two_point_event(sys, tr, sc, index);
        }
        let (t, y) = (self.t, self.y);
        let (pf, vf, _) = sys.piece.at(t);
        let setup = sys.setup;
        let nv = setup.geo.vertices.len().max(1);
        let from = sys.feature;
        // A failed evaluation at the event shows as a break; say so.
        let mut both_off = false;
        if index == EV_BREAK || (index == EV_START_VERTEX && matches!(from, Feature::Flush(_))) {
            match sys.rates(t, &y) {
                Err(e) => return Err(failed(t, e)),
                // A flush contact whose two corner forces vanish together
                // breaks directly.
                Ok(e) => both_off = e.la <= 0.0 && e.lb <= 0.0,
            }
        }
        match (from, index) {
            (Feature::Edge(_) | Feature::Vertex(_), EV_BREAK) | (Feature::Flush(_), EV_BREAK | EV_START_VERTEX)
                if !matches!(from, Feature::Flush(_)) || both_off =>
            {
                self.stop_at_break(sys);
                self.record(tr, sc, setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
                self.switch(sys, Feature::None, Some(EV_BREAK))
            }
            (Feature::Edge(i), EV_START_VERTEX | EV_END_VERTEX) => {
                let k = if index == EV_START_VERTEX { i } else { (i + 1) % nv };
                let mut ev = setup.event(EventKind::Vertex, t, &y, pf, from, Feature::Vertex(k));
                ev.feature = Some(k);
                self.record(tr, sc, ev)?;
                let convex = match &sc.object.shape {
                    ObjectShape::Polygon(p) => p.convex_vertex[k],
                    ObjectShape::Ellipse { .. } => true,
                };
                if !convex {
                    return Err(failed(t, format!("the contact reached reflex corner {k} without a second contact")));
                }
                self.y[S] = 0.0;
                // Corner k lies after edge i's end: its cone starts at edge i's
                // normal (the side toward edge k - 1 = i) or ends at it.
                let mask = if index == EV_END_VERTEX { EV_START_VERTEX } else { EV_END_VERTEX };
                self.switch(sys, Feature::Vertex(k), Some(mask))?;
                self.settle(sys, tr, sc)
            }
            (Feature::Vertex(k), EV_START_VERTEX | EV_END_VERTEX) => {
                let (j, s, mask) = if index == EV_START_VERTEX {
                    let j = (k + nv - 1) % nv;
                    (j, setup.ranges[j].map_or(0.0, |r| r.1), EV_END_VERTEX)
                } else {
                    (k, setup.ranges[k].map_or(0.0, |r| r.0), EV_START_VERTEX)
                };
                // The state after is the edge's pose, at the edge's own `s`.
                self.y[S] = s;
                let mut ev = setup.event(EventKind::Edge, t, &y, pf, from, Feature::Edge(j));
                ev.state = setup.event(EventKind::Edge, t, &self.y, pf, Feature::Edge(j), Feature::Edge(j)).state;
                self.record(tr, sc, ev)?;
                self.switch(sys, Feature::Edge(j), Some(mask))?;
                self.settle(sys, tr, sc)
            }
            (Feature::Vertex(k), EV_SECOND) if setup.is_line() => {
                let (_, j) = setup.line_vertex_gap(&y, pf, k);
                if let Some((a, b)) = setup.line_extremes(k, j) {
                    return self.land_on_line(sys, tr, sc, (k, a, b), EventKind::SecondContact, from);
                }
                let i = if j == (k + 1) % nv {
                    k
                } else if (j + 1) % nv == k {
                    j
                } else {
                    return self.second_contact(sys, tr, sc, Feature::Vertex(j), j);
                };
                self.y = setup.flush_landing(&y, pf, k, i);
                let to = Feature::Flush(i);
                let (ev, to) = self.impact(sys, to, vf, EventKind::Flush, from)?;
                self.record(tr, sc, ev)?;
                // On one corner after all: the other leaves the line from zero gap.
                let mask = matches!(to, Feature::Vertex(_)).then_some(EV_SECOND);
                self.switch(sys, to, mask)?;
                self.settle(sys, tr, sc)
            }
            (Feature::Flush(i), EV_BREAK | EV_START_VERTEX) => {
                // The normal force at one corner reached zero: it lifts off
                // and the other carries the contact.
                let k = if index == EV_BREAK { (i + 1) % nv } else { i };
                if k != i {
                    self.y[U] += sc.finger.local(y[U]).d1.dot(&(setup.vertex_world(&y, k) - setup.vertex_world(&y, i)));
                }
                if corner_pulls(sys, &self.y, k, t).map_err(|e| failed(t, e))? {
                    // The corner left pulls too (a pull on the whole edge):
                    // the edge lets go at once, one break.
                    self.y = y;
                    self.stop_at_break(sys);
                    self.record(tr, sc, setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
                    return self.switch(sys, Feature::None, Some(EV_BREAK));
                }
                // The state after is the corner's pose, at the corner's own `u`.
                let mut ev = setup.event(EventKind::Vertex, t, &y, pf, from, Feature::Vertex(k));
                ev.state = setup.event(EventKind::Vertex, t, &self.y, pf, from, Feature::Vertex(k)).state;
                self.record(tr, sc, ev)?;
                self.switch(sys, Feature::Vertex(k), Some(EV_SECOND))?;
                self.settle(sys, tr, sc)
            }
            (Feature::Edge(i), EV_SECOND) => {
                let (_, j) = sys.second_clearance(t, &y, &setup.geo.others[i]);
                self.second_contact(sys, tr, sc, setup.segment_touch(&y, pf, j), j)
            }
            (Feature::Vertex(k), EV_SECOND) => {
                let (_, j) = sys.second_clearance(t, &y, &setup.geo.vertex_others[k]);
                self.second_contact(sys, tr, sc, setup.segment_touch(&y, pf, j), j)
            }
            (Feature::Flush(_), EV_SECOND) => {
                let j = match from {
                    Feature::Flush(i) => setup.flush_other_gap(&y, pf, i).1,
                    _ => 0,
                };
                self.third_contact(sys, tr, sc, j, &format!("corner {j} landing on a flush edge"))
            }
            _ => Err(failed(t, format!("internal: event {index} on feature {}", from.as_str()))),
        }
    }

    /// A third part of a non-convex object touched the finger (a corner
    /// landing on a line finger already flush, or a third part of a
    /// two-point contact, `what`): the push ends there (named in `stop_on`)
    /// or cannot be followed further.
    pub(super) fn third_contact(
        &mut self,
        sys: &PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        j: usize,
        what: &str,
    ) -> std::result::Result<(), Halt> {
        let (pf, _, _) = sys.piece.at(self.t);
        let mut ev = sys.setup.event(EventKind::SecondContact, self.t, &self.y, pf, sys.feature, sys.feature);
        ev.feature = Some(j);
        // The part that touched: a line finger's corner, a curved finger's edge.
        let part = if sys.setup.is_line() { Feature::Vertex(j) } else { Feature::Edge(j) };
        ev.second = Some(FeatureRef::of(part, sys.setup.polygon));
        self.record(tr, sc, ev)?;
        Err(failed(self.t, format!("a third contact ({what}) that this simulator does not follow")))
    }

    /// A plastic impact onto `to` from the state `self.y` (in `to`'s
    /// coordinates): the velocities jump, the event reports them.
    pub(super) fn impact(
        &mut self,
        sys: &PushSystem,
        to: Feature,
        vf: Vec2,
        kind: EventKind,
        from: Feature,
    ) -> std::result::Result<(Event, Feature), Halt> {
        let t = self.t;
        let setup = sys.setup;
        let (pts, count) = setup.contact_points(to, &self.y);
        let v = Vec2::new(self.y[VX], self.y[VY]);
        let before = [self.y[VX], self.y[VY], self.y[OMEGA]];
        let (dv, dw, sol) = points::impact(&pts[..count], v, self.y[OMEGA], vf, setup.rho2(), setup.mu_c())
            .map_err(|e| failed(t, e))?;
        self.y[VX] += dv.x;
        self.y[VY] += dv.y;
        self.y[OMEGA] += dw;
        let (pf, _, _) = sys.piece.at(t);
        // A flush landing in which one corner takes no impulse (the other
        // leaves the line) goes on on the corner that took it.
        let y0 = self.y;
        let mut to = to;
        let mut settled = None;
        if let (Feature::Flush(i), 2) = (to, count) {
            let nv = setup.geo.vertices.len();
            let single = (sol.lambda[0] > 0.0) != (sol.lambda[1] > 0.0);
            // The corner that leaves the line, and how fast.
            let o = if sol.lambda[0] > 0.0 { &pts[1] } else { &pts[0] };
            let leave = o.normal_speed(Vec2::new(self.y[VX], self.y[VY]), self.y[OMEGA], vf);
            if single && leave <= FLUSH_SETTLE_SPEED {
                // Rocking between the edge's corners that has died down to
                // this speed lands flush (no endless run of ever smaller
                // impacts): the line's normal velocity, no turning.
                let n = o.n;
                let v = Vec2::new(self.y[VX], self.y[VY]);
                let v = v + n * (n.dot(&vf) - n.dot(&v));
                (self.y[VX], self.y[VY], self.y[OMEGA]) = (v.x, v.y, 0.0);
                settled = Some((n, o.t));
            } else if sol.lambda[0] > 0.0 && sol.lambda[1] == 0.0 {
                to = Feature::Vertex(i);
            } else if sol.lambda[1] > 0.0 && sol.lambda[0] == 0.0 {
                let k = (i + 1) % nv;
                self.y[U] += setup
                    .sc
                    .finger
                    .local(self.y[U])
                    .d1
                    .dot(&(setup.vertex_world(&self.y, k) - setup.vertex_world(&self.y, i)));
                to = Feature::Vertex(k);
            }
        }
        let mut ev = setup.event(kind, t, &y0, pf, from, to);
        ev.state = setup.event(kind, t, &self.y, pf, from, to).state;
        let m = sc_mass(setup.sc);
        ev.before = Some(before);
        ev.impulse = Some(match settled {
            // The impulse that the settled velocities took.
            Some((n, tl)) => {
                let dv = Vec2::new(self.y[VX] - before[0], self.y[VY] - before[1]);
                Impulse { magnitude: dv.norm() * m, normal: n.dot(&dv) * m, tangential: tl.dot(&dv) * m }
            }
            None => Impulse {
                magnitude: dv.norm() * m,
                normal: (sol.lambda[0] + sol.lambda[1]) * m,
                tangential: (sol.tau[0] + sol.tau[1]) * m,
            },
        });
        Ok((ev, to))
    }

    /// The finger reached the free object: a plastic impact, then contact.
    pub(super) fn regain(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, vf, _) = sys.piece.at(t);
        let setup = sys.setup;
        let (_, touch) = setup.free_gap(&self.y, pf);
        let (mut to, u, s) = setup.touch_state(&self.y, pf, touch);
        self.y[U] = u;
        self.y[S] = s;
        // A line finger that touches a corner's neighbour too within the
        // event tolerance lands flush: one two-point plastic impact.
        if let (Feature::Vertex(k), Finger::Line { normal }) = (to, &sc.finger) {
            let nv = setup.geo.vertices.len();
            let (g, j) = setup.line_vertex_gap(&self.y, pf, k);
            let rj = setup.vertex_world(&self.y, j);
            let closing = -normal.dot(&(Vec2::new(self.y[VX], self.y[VY]) + perp(rj) * self.y[OMEGA] - vf));
            let tol = closing.max(0.0) * TOUCH_TIME_TOL + GAP_SLACK * setup.radius;
            let edge = if j == (k + 1) % nv {
                Some(k)
            } else if (j + 1) % nv == k {
                Some(j)
            } else {
                None
            };
            if g <= tol {
                if let Some((a, b)) = setup.line_extremes(k, j) {
                    // Three or more corners on the line at once.
                    self.mode = None;
                    return self.land_on_line(sys, tr, sc, (k, a, b), EventKind::Contact, Feature::None);
                }
                if edge.is_none() {
                    // Two corners of no edge (a hull edge across a notch).
                    self.mode = None;
                    return self.land_on_line(sys, tr, sc, (k, k, j), EventKind::Contact, Feature::None);
                }
            }
            if let Some(i) = edge.filter(|_| g <= tol) {
                self.y = setup.flush_landing(&self.y, pf, k, i);
                to = Feature::Flush(i);
            }
        }
        let (ev, to) = self.impact(sys, to, vf, EventKind::Contact, Feature::None)?;
        self.record(tr, sc, ev)?;
        self.mode = None;
        // The corner's neighbours (or the edge's ends) start at a distance:
        // nothing to mask but a line finger's landing corner.
        let mask = match to {
            Feature::Vertex(_) if setup.is_line() => Some(EV_SECOND),
            _ => None,
        };
        self.switch(sys, to, mask)?;
        self.settle(sys, tr, sc)
    }

    /// Friction has stopped the object (to REST_SPEED): it rests exactly,
    /// and either the finger pushes on from rest or it moves away (contact
    /// breaks).
    pub(super) fn restart_from_rest(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        vf: Vec2,
        af: Vec2,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        (self.y[VX], self.y[VY], self.y[OMEGA]) = (0.0, 0.0, 0.0);
        sys.last = None;
        if sys.feature == Feature::None {
            return Ok(());
        }
        if sys.third.is_some() {
            return self.settle_three(sys, tr, sc);
        }
        if sys.second.is_some() {
            return self.settle_two(sys, tr, sc);
        }
        let (pf, _, _) = sys.piece.at(t);
        match mode_for_state(sys, &self.y, pf, vf, af) {
            Ok((m, r)) if r.r.lambda >= 0.0 && r.la >= 0.0 && r.lb >= 0.0 => {
                if m != sys.mode {
                    self.mode_event(sys, tr, sc, t, m)?;
                }
                set_mode(sys, tr, m, t, &self.y, vf, Some(r));
                self.mode = Some(m);
                Ok(())
            }
            Ok(_) => {
                if matches!(sys.feature, Feature::Flush(_)) {
                    return self.settle(sys, tr, sc);
                }
                let from = sys.feature;
                self.stop_at_break(sys);
                self.record(tr, sc, sys.setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
                self.project(sys);
                self.switch(sys, Feature::None, Some(EV_BREAK))
            }
            Err(e) => Err(failed(t, e)),
        }
    }

    /// Rolling reached the friction cone's edge (it slides on), or sliding
    /// reached zero slip (it rolls, or slides the other way); a run of mode
    /// changes too close together stops the push.
    pub(super) fn change_mode(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        vf: Vec2,
        af: Vec2,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        // A rolling force that rides on its cone's edge rolls on.
        if sys.mode == ContactMode::Rolling && sys.cone_offset[0] == 0.0 {
            if let Some(hold) = rides_cone_edge(sys, t, &self.y, 0).map_err(|e| failed(t, e))? {
                sys.cone_offset[0] = hold;
                return Ok(());
            }
        }
        // The object and the finger both this close to rest (support
        // friction would stop the object within CHATTER_STOP): they stop
        // together (a finger braking to its turn), and the friction's
        // direction, undefined at rest, would flip the mode to and fro. The
        // push goes on from rest (its initial-motion problem: a mode, or a
        // break if the finger pulls).
        let (w, decel) = (self.y[OMEGA] * sys.setup.radius, sc.support_friction * sc.gravity);
        let speed = (self.y[VX] * self.y[VX] + self.y[VY] * self.y[VY] + w * w).sqrt();
        if decel > 0.0 && speed.max(vf.norm()) <= decel * CHATTER_STOP {
            return self.restart_from_rest(sys, tr, sc, vf, af);
        }
        let (pf, _, _) = sys.piece.at(t);
        let (new, rates) = match sys.mode {
            ContactMode::Rolling => {
                let r = sys.rates(t, &self.y).map_err(|e| failed(t, e))?;
                (ContactMode::Sliding { sigma: r.r.tau.signum() }, None)
            }
            _ => {
                // The slip reached zero (to the event tolerance).
                self.remove_slip(sys, pf, vf);
                match resolve_mode(sys, &self.y, vf, af) {
                    // Sliding on, the same way, across zero slip is not
                    // consistent: a tie, which goes to rolling.
                    Ok((m, _)) if m == sys.mode => (ContactMode::Rolling, None),
                    Ok((m, r)) => (m, Some(r)),
                    Err(e) => return Err(failed(t, e)),
                }
            }
        };
        self.recent_changes.push(t);
        let n = self.recent_changes.len();
        if n >= CHATTER_COUNT && t - self.recent_changes[n - CHATTER_COUNT] <= CHATTER_WINDOW {
            // Neither rolling nor sliding is consistent (Painleve). If the
            // object without a contact force moves away from the finger
            // (the frictionless force, whose coefficient is positive, would
            // pull), letting go is: the contact breaks here, within
            // CHATTER_WINDOW of where the modes ran out (the run of mode
            // changes that found none is not reported).
            let free = sys.setup.eval(sys.feature, &self.y, vf, af, ContactMode::Frictionless);
            let single = sys.second.is_none() && matches!(sys.feature, Feature::Edge(_) | Feature::Vertex(_));
            if single && free.is_ok_and(|e| e.r.lambda < 0.0) {
                let t0 = self.recent_changes[n - CHATTER_COUNT];
                while tr.events.last().is_some_and(|e| e.kind == EventKind::ModeChange && e.t >= t0) {
                    tr.events.pop();
                }
                let from = sys.feature;
                self.stop_at_break(sys);
                self.record(tr, sc, sys.setup.event(EventKind::ContactBreak, t, &self.y, pf, from, Feature::None))?;
                return self.switch(sys, Feature::None, Some(EV_BREAK));
            }
            return Err(Halt::Chatter { t });
        }
        self.mode_event(sys, tr, sc, t, new)?;
        set_mode(sys, tr, new, t, &self.y, vf, rates);
        self.mode = Some(new);
        Ok(())
    }
}

/// A rolling force whose margin to its cone's edge reached zero (the mode
/// event's function: `mu_c lambda - |tau|` of contact `c`, 0 a single
/// contact or a two-point contact's first, 1 its second; a wedge's slack)
/// rides on the edge instead of leaving the cone when that margin, at its
/// present rate, would stay within [`CONE_HOLD`] of zero for `RIDE_TIME`:
/// a push whose force ratio is exactly `mu_c` keeps its force on the edge
/// (rolling and sliding without slip acceleration both hold there, and
/// rolling is the choice), and roundoff, the integration's drift or a
/// decaying transient must not make it slide. It then rolls on until the
/// margin falls below `-CONE_HOLD` (the offset returned, N/kg). The rate is
/// a difference quotient along the motion over `RIDE_STEP` (roundoff of the
/// margin, some 1e-15, makes it good to 1e-8 N/kg/s).
pub(super) fn rides_cone_edge(sys: &PushSystem, t: f64, y: &[f64; NSTATE], c: usize) -> Result<Option<f64>> {
    const RIDE_STEP: f64 = 1e-7;
    const RIDE_TIME: f64 = 1e-3;
    let setup = sys.setup;
    let mu_c = setup.mu_c();
    let margin = |t: f64, y: &[f64; NSTATE]| -> Result<(f64, f64, [f64; NSTATE])> {
        let (_, vf, af) = sys.piece.at(t);
        Ok(match sys.second {
            Some(sec) => {
                let e = setup.two_point_rates(sys.feature, sec, y, vf, af, sys.modes2)?;
                let m = if sys.modes2 == [ContactMode::Rolling; 2] {
                    e.slack
                } else if c == 0 {
                    mu_c * e.la - e.r.tau.abs()
                } else {
                    mu_c * e.lb - e.tb.abs()
                };
                (m, 1.0 + e.la.abs() + e.lb.abs(), e.r.dy)
            }
            None => {
                let e = setup.eval(sys.feature, y, vf, af, sys.mode)?;
                (mu_c * e.r.lambda - e.r.tau.abs(), 1.0 + e.r.lambda.abs(), e.r.dy)
            }
        })
    };
    let (m0, scale, dy) = margin(t, y)?;
    let mut y1 = *y;
    for (a, d) in y1.iter_mut().zip(dy) {
        *a += RIDE_STEP * d;
    }
    let (m1, _, _) = margin(t + RIDE_STEP, &y1)?;
    let hold = CONE_HOLD * scale;
    Ok((m0 + (m1 - m0) / RIDE_STEP * RIDE_TIME >= -hold).then_some(hold))
}

pub(super) fn sc_mass(sc: &Scenario) -> f64 {
    sc.object.mass.mass
}

/// A flush contact's corner `k` left alone (`y` at its `u`) at `t` would
/// pull in the mode it would take.
fn corner_pulls(sys: &mut PushSystem, y: &[f64; NSTATE], k: usize, t: f64) -> Result<bool> {
    let (pf, vf, af) = sys.piece.at(t);
    let from = sys.feature;
    sys.feature = Feature::Vertex(k);
    let corner = mode_for_state(sys, y, pf, vf, af);
    (sys.feature, sys.last) = (from, None);
    Ok(corner?.1.r.lambda < 0.0)
}

/// Rules 2-3 of the contact-friction mode choice at zero slip, for any
/// contact feature (the edge's own rule for an edge).
pub(super) fn resolve_mode(sys: &PushSystem, y: &[f64; NSTATE], vf: Vec2, af: Vec2) -> Result<(ContactMode, Eval)> {
    let setup = sys.setup;
    let f = sys.feature;
    if let Some(sec) = sys.second {
        return Ok((sys.modes2[0], setup.two_point_rates(f, sec, y, vf, af, sys.modes2)?));
    }
    if let Feature::Edge(_) = f {
        let (m, r) = sys.pusher().resolve_mode(y, vf, af)?;
        return Ok((m, Eval { r, la: r.lambda, lb: 0.0, tb: 0.0, lc: 0.0, slack: f64::INFINITY }));
    }
    let mu_c = setup.mu_c();
    if mu_c == 0.0 {
        return Ok((ContactMode::Frictionless, setup.eval(f, y, vf, af, ContactMode::Frictionless)?));
    }
    let r = setup.eval(f, y, vf, af, ContactMode::Rolling)?;
    if r.r.lambda <= 0.0 || r.r.tau.abs() <= mu_c * r.r.lambda + cone_tol(r.r.lambda) {
        return Ok((ContactMode::Rolling, r));
    }
    let mode = ContactMode::Sliding { sigma: r.r.tau.signum() };
    Ok((mode, setup.eval(f, y, vf, af, mode)?))
}

/// The mode for a state: sliding against a nonzero slip, else rules 2-3.
pub(super) fn mode_for_state(
    sys: &PushSystem,
    y: &[f64; NSTATE],
    pf: Vec2,
    vf: Vec2,
    af: Vec2,
) -> Result<(ContactMode, Eval)> {
    if let Feature::Edge(_) = sys.feature {
        let (m, r) = sys.pusher().mode_for_state(y, vf, af)?;
        return Ok((m, Eval { r, la: r.lambda, lb: 0.0, tb: 0.0, lc: 0.0, slack: f64::INFINITY }));
    }
    let slip = sys.setup.slip(sys.feature, y, pf, vf);
    if sys.setup.mu_c() > 0.0 && slip.abs() > ZERO_SLIP {
        let mode = ContactMode::Sliding { sigma: -slip.signum() };
        return Ok((mode, sys.setup.eval(sys.feature, y, vf, af, mode)?));
    }
    resolve_mode(sys, y, vf, af)
}

/// Enter `mode` at time `t`: a sliding run that starts from zero slip does
/// not test its slip event at `t`; the first sliding on an edge where
/// Theorem 8's observability fails is reported. `rates`: the new mode's
/// rates at `(t, y)` if known (a start from rest solves a fixed point).
pub(super) fn set_mode(
    sys: &mut PushSystem,
    tr: &mut Trajectory,
    mode: ContactMode,
    t: f64,
    y: &[f64; NSTATE],
    vf: Vec2,
    rates: Option<Eval>,
) {
    sys.mode = mode;
    sys.last = rates.map(|ev| CachedRates { t, y: *y, ev });
    sys.cone_offset = [0.0; 2];
    let (pf, _, _) = sys.piece.at(t);
    let slip = sys.setup.slip(sys.feature, y, pf, vf);
    sys.slip_from = if mode.is_sliding() && slip.abs() <= ZERO_SLIP { t } else { f64::NEG_INFINITY };
    let theorem8 =
        matches!(sys.feature, Feature::Edge(_)) && sys.pusher().theorem8_distance().is_some_and(|d| d <= THEOREM8_TOL);
    if mode.is_sliding() && theorem8 && tr.warnings.is_empty() {
        tr.warnings.push(format!(
            "sliding from t = {t:.6} s with tan(phi) = mu_c = (r + h)/rho for the contact edge: \
             the paper's proof of local observability (Theorem 8) does not apply while it slides \
             (the rank condition still holds through higher Lie derivatives; see pushsense.observability)"
        ));
    }
}

/// `|mu_c - (r+h)/rho|` relative to `(r+h)/rho` below which Theorem 8's
/// degenerate case is reported.
pub(super) const THEOREM8_TOL: f64 = 1e-6;

pub(super) fn at_rest(y: &[f64; NSTATE]) -> bool {
    y[VX] == 0.0 && y[VY] == 0.0 && y[OMEGA] == 0.0
}
