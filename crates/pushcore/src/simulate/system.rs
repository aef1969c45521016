//! The ODE system of one piece of finger motion on one feature: the rates
//! and the event functions whose zeros are the hand-overs.

use super::*;

/// The rates of the active feature: `r.lambda`, `r.tau` are the totals
/// over its contacts (a two-point contact: the first contact's); `la`, `lb`
/// the normal forces at a flush edge's first and second corner (or at a
/// two-point contact's first and second contact), `tb` the second
/// contact's tangential force.
#[derive(Clone, Copy, Debug)]
pub(super) struct Eval {
    pub(super) r: Rates,
    pub(super) la: f64,
    pub(super) lb: f64,
    pub(super) tb: f64,
    /// A three-point contact's third normal force (0 otherwise).
    pub(super) lc: f64,
    /// Two rolling contacts: the width of their feasible forces' interval
    /// (see [`points::solve_rolling_pair`]); infinite otherwise.
    pub(super) slack: f64,
}

/// The ODE system of one piece of finger motion on one feature.
pub(super) struct PushSystem<'a> {
    pub(super) setup: &'a Setup<'a>,
    pub(super) piece: Piece,
    pub(super) feature: Feature,
    /// A two-point contact's second contact (an edge or a corner).
    pub(super) second: Option<Feature>,
    /// A three-point contact's third contact (with `second` set too).
    pub(super) third: Option<Feature>,
    /// A two-point contact's modes at its two contacts, and the times their
    /// sliding runs start from zero slip (their slip events inactive then).
    pub(super) modes2: [ContactMode; 2],
    pub(super) slip_from2: [f64; 2],
    /// Added to the rolling events (the single contact's or the first's,
    /// then the second's; a wedge's slack is the first's): a rolling force
    /// that rides on its cone's edge (see [`rides_cone_edge`]) slides only
    /// once it leaves the cone by [`CONE_HOLD`] (of its normal force), not
    /// on roundoff or drift. 0 otherwise (reset with every mode choice).
    pub(super) cone_offset: [f64; 2],
    /// The rest event is inactive before this time.
    pub(super) armed_after: f64,
    pub(super) mode: ContactMode,
    /// A sliding run that starts from zero slip: its slip event is inactive
    /// at this time (the slip is zero there by construction).
    pub(super) slip_from: f64,
    /// The event that a hand-over starts on (its function is zero there):
    /// inactive at that time.
    pub(super) entry_mask: Option<(usize, f64)>,
    /// The depth from which the touch event counts
    /// ([`super::run::Run::touch_offset`]).
    pub(super) touch_offset: f64,
    /// Free sliding: the velocity `(vx, vy, omega * radius)` where the run
    /// started. The rest event is the velocity's projection on it: it
    /// changes sign where friction stops the object (an explicit method
    /// never lands on the stop itself, where the friction's direction jumps).
    pub(super) rest_ref: Option<[f64; 3]>,
    pub(super) last: Option<CachedRates>,
}

/// The rates last evaluated, at `(t, y)`: the event functions and the
/// right-hand side ask for the same point in turn.
pub(super) struct CachedRates {
    pub(super) t: f64,
    pub(super) y: [f64; NSTATE],
    pub(super) ev: Eval,
}

impl<'a> PushSystem<'a> {
    pub(super) fn pusher(&self) -> &'a Pusher<'a> {
        let i = match self.feature {
            Feature::Edge(i) => i,
            _ => 0,
        };
        &self.setup.pushers[i]
    }

    pub(super) fn rates(&mut self, t: f64, y: &[f64; NSTATE]) -> Result<Eval> {
        if let Some(c) = &self.last {
            if c.t == t && c.y == *y {
                return Ok(c.ev);
            }
        }
        let (_, vf, af) = self.piece.at(t);
        let ev = match (self.second, self.third) {
            (Some(sec), Some(th)) => self.setup.three_point_rates(self.feature, sec, th, y, vf, af)?,
            (Some(sec), None) => self.setup.two_point_rates(self.feature, sec, y, vf, af, self.modes2)?,
            _ => self.setup.eval(self.feature, y, vf, af, self.mode)?,
        };
        self.last = Some(CachedRates { t, y: *y, ev });
        Ok(ev)
    }

    /// Smallest clearance between the finger and the edges in `others`
    /// (parry's queries: metres for a disk, the normalised frame for an
    /// ellipse), and the edge attaining it.
    pub(super) fn second_clearance(&self, t: f64, y: &[f64; NSTATE], others: &[usize]) -> (f64, usize) {
        let (pf, _, _) = self.piece.at(t);
        self.setup.edges_clearance(y, pf, others).unwrap_or((f64::INFINITY, usize::MAX))
    }

    /// A two-point contact (the primary and `sec`): the smallest clearance
    /// of the parts that neither contact's feature excludes (the edges that
    /// can touch besides both, or a line finger's other corners), and the
    /// edge or corner attaining it; infinite if there are none.
    pub(super) fn third_clearance(&self, t: f64, y: &[f64; NSTATE], sec: Feature) -> (f64, usize) {
        let (pf, _, _) = self.piece.at(t);
        let setup = self.setup;
        let none = (f64::INFINITY, usize::MAX);
        if let Finger::Line { normal } = setup.sc.finger {
            // The corners on the contact's line between its two corners
            // (them included) touch already, with no force of their own.
            let on = match (self.feature, sec) {
                (Feature::Vertex(a), Feature::Vertex(b)) => Some((a, b)),
                _ => None,
            };
            let touching = |w: usize| on.is_some_and(|(a, b)| w == a || w == b || setup.on_contact_line(a, b, w));
            let pos = Vec2::new(y[X], y[Y]) - pf;
            return (0..setup.geo.vertices.len())
                .filter(|&w| !touching(w))
                .map(|w| (normal.dot(&(pos + setup.vertex_world(y, w))), w))
                .fold(none, |a, b| if b.0 < a.0 { b } else { a });
        }
        let list = |f: Feature| match f {
            Feature::Edge(i) => setup.geo.others.get(i),
            Feature::Vertex(k) => setup.geo.vertex_others.get(k),
            _ => None,
        };
        let (Some(a), Some(b)) = (list(self.feature), list(sec)) else { return none };
        let common: Vec<usize> = a.iter().copied().filter(|j| b.contains(j)).collect();
        setup.edges_clearance(y, pf, &common).unwrap_or(none)
    }

    pub(super) fn slip(&self, t: f64, y: &[f64; NSTATE]) -> f64 {
        let (pf, vf, _) = self.piece.at(t);
        self.setup.slip(self.feature, y, pf, vf)
    }
}

impl OdeSystem<NSTATE> for PushSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64; NSTATE], dy: &mut [f64; NSTATE]) -> Result<()> {
        *dy = self.rates(t, y)?.r.dy;
        Ok(())
    }

    fn n_events(&self) -> usize {
        N_EVENTS
    }

    fn events(&mut self, t: f64, y: &[f64; NSTATE], out: &mut [f64]) {
        // A failed evaluation shows as a break: the integrator then stops on
        // it and the rhs reports the failure.
        let ev = self.rates(t, y).ok();
        let mu_c = self.setup.mu_c();
        out[EV_BREAK] = match (self.feature, ev) {
            (Feature::None, _) => {
                let (pf, _, _) = self.piece.at(t);
                self.setup.free_gap(y, pf).0 + GAP_SLACK + self.touch_offset
            }
            // Resting contact with no push is not a break.
            (_, Some(e)) if at_rest(y) && e.r.lambda == 0.0 => 1.0,
            (Feature::Flush(_), Some(e)) => e.la,
            (_, Some(e)) => e.r.lambda,
            (_, None) => -1.0,
        };
        out[EV_MODE] = match (self.mode, ev) {
            _ if self.feature == Feature::None => 1.0,
            (ContactMode::Frictionless, _) | (_, None) => 1.0,
            // Resting contact with no push: no force, no cone to leave.
            (ContactMode::Rolling, Some(e)) if e.r.lambda == 0.0 && e.r.tau == 0.0 => 1.0,
            (ContactMode::Rolling, Some(e)) => mu_c * e.r.lambda - e.r.tau.abs() + self.cone_offset[0],
            (ContactMode::Sliding { .. }, _) if t <= self.slip_from => 1.0,
            (ContactMode::Sliding { sigma }, _) => -sigma * self.slip(t, y),
        };
        (out[EV_START_VERTEX], out[EV_END_VERTEX], out[EV_SECOND], out[EV_MODE2]) = (1.0, 1.0, 1.0, 1.0);
        if let (Some(sec), Some(th)) = (self.second, self.third) {
            self.three_point_events(t, y, sec, th, ev, out);
        } else if let Some(sec) = self.second {
            // Two-point contact: the primary's and the second's normal
            // forces (lift-off), the contacts' margins to their ends.
            let rest = at_rest(y) && ev.is_some_and(|e| e.la == 0.0 && e.lb == 0.0);
            let jammed = self.modes2 == [ContactMode::Rolling; 2];
            (out[EV_BREAK], out[EV_START_VERTEX]) = match ev {
                _ if rest => (1.0, 1.0),
                // Both rolling: the forces stay feasible while the slack
                // lasts (its event below); they are chosen, not determined.
                Some(_) if jammed => (1.0, 1.0),
                Some(e) => (e.la, e.lb),
                None => (-1.0, -1.0),
            };
            out[EV_END_VERTEX] = self.setup.two_point_margin(self.feature, sec, y);
            // A third part touching (not followed: the push stops there);
            // without parts that could, no event (an event value is finite).
            let third = self.third_clearance(t, y, sec).0;
            out[EV_SECOND] = if third.is_finite() { third } else { 1.0 };
            // Each contact's mode: a rolling force reaching its cone's edge,
            // a sliding slip reaching zero.
            let (pf, vf, _) = self.piece.at(t);
            let slips = self.setup.two_point_slips(self.feature, sec, y, pf, vf);
            for (j, idx) in [(0, EV_MODE), (1, EV_MODE2)] {
                out[idx] = match (self.modes2[j], ev) {
                    (ContactMode::Frictionless, _) | (_, None) => 1.0,
                    (ContactMode::Rolling, Some(e)) if jammed => {
                        if j == 0 {
                            e.slack + self.cone_offset[0]
                        } else {
                            1.0
                        }
                    }
                    (ContactMode::Rolling, Some(e)) => {
                        let (l, tau) = if j == 0 { (e.la, e.r.tau) } else { (e.lb, e.tb) };
                        if l == 0.0 && tau == 0.0 {
                            1.0
                        } else {
                            mu_c * l - tau.abs() + self.cone_offset[j]
                        }
                    }
                    (ContactMode::Sliding { .. }, _) if t <= self.slip_from2[j] => 1.0,
                    (ContactMode::Sliding { sigma }, _) => -sigma * slips[j],
                };
            }
        } else {
            self.single_events(t, y, ev, out);
        }
        out[EV_REST] = if self.feature == Feature::None {
            match self.rest_ref {
                Some(r) => {
                    let w = y[OMEGA] * self.setup.radius;
                    (y[VX] * r[0] + y[VY] * r[1] + w * r[2]) / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
                }
                None => 1.0,
            }
        } else if t < self.armed_after {
            1.0
        } else if ev.is_some_and(|e| {
            let l2 = self.setup.radius * self.setup.radius;
            y[VX] * e.r.dy[VX] + y[VY] * e.r.dy[VY] + y[OMEGA] * e.r.dy[OMEGA] * l2 > 0.0
        }) {
            // Speeding up: a push gentle enough to be still below REST_SPEED
            // when the event is armed (1e-9 m/s^2 for 1e-3 s) is no stop.
            1.0
        } else {
            let w = y[OMEGA] * self.setup.radius;
            (y[VX] * y[VX] + y[VY] * y[VY] + w * w).sqrt() - REST_SPEED
        };
        if self.third.is_some() && ev.is_some_and(|e| self.setup.mu_c() > 0.0 || e.slack == f64::INFINITY) {
            // Locked: the object's velocity is the finger's exactly, and it
            // stops where the finger does (no rest of its own to detect).
            out[EV_REST] = 1.0;
        }
        if let Some((i, tm)) = self.entry_mask {
            if t <= tm {
                out[i] = 1.0;
            }
        }
    }
}

impl PushSystem<'_> {
    /// The event functions of a single contact's feature (edge, corner,
    /// flush): its ends and the other parts that can touch.
    fn single_events(&mut self, t: f64, y: &[f64; NSTATE], ev: Option<Eval>, out: &mut [f64]) {
        match self.feature {
            Feature::Edge(i) => {
                let (lo, hi) = self.setup.ranges[i].unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                out[EV_START_VERTEX] = if lo.is_finite() { y[S] - lo } else { 1.0 };
                out[EV_END_VERTEX] = if hi.is_finite() { hi - y[S] } else { 1.0 };
                let others = &self.setup.geo.others[i.min(self.setup.geo.others.len().saturating_sub(1))];
                if !others.is_empty() {
                    out[EV_SECOND] = self.second_clearance(t, y, others).0 + self.touch_offset;
                }
            }
            Feature::Vertex(k) => {
                let (pf, _, _) = self.piece.at(t);
                if self.setup.is_line() {
                    out[EV_SECOND] = self.setup.line_vertex_gap(y, pf, k).0 + self.touch_offset;
                } else {
                    (out[EV_START_VERTEX], out[EV_END_VERTEX]) = self.setup.cone_sides(y, k);
                    let others = &self.setup.geo.vertex_others[k];
                    if !others.is_empty() {
                        out[EV_SECOND] = self.second_clearance(t, y, others).0 + self.touch_offset;
                    }
                }
            }
            Feature::Flush(i) => {
                out[EV_START_VERTEX] = match ev {
                    Some(e) if at_rest(y) && e.r.lambda == 0.0 => 1.0,
                    Some(e) => e.lb,
                    None => -1.0,
                };
                if !self.setup.geo.convex {
                    let (pf, _, _) = self.piece.at(t);
                    out[EV_SECOND] = self.setup.flush_other_gap(y, pf, i).0;
                }
            }
            Feature::None => {}
        }
    }
}
