//! Two-point contact of a non-convex object: the primary contact (an edge
//! or a corner, the state's `u` and `s`) and a second one (an edge interior
//! or a corner touching the finger elsewhere), both gap constraints active
//! with unilateral normal forces, through the point-contact rows of
//! [`points`](crate::mechanics::points). A flush edge is the line finger's
//! own two-point contact and keeps its rules.
//!
//! Rows (per unit mass, `n` the finger's outward unit normal at the
//! contact, `t = perp(n)`, `w = v + omega perp(r) - v_F`):
//! - a corner at `r` (a material point): `n . (v_dot + omega_dot perp(r)) =
//!   n . alpha'' u_dot^2 + omega^2 n . r + n . a_F`, `u_dot = t . w / |alpha'|`;
//! - a curved finger on a flat edge (the contact point slides on both): the
//!   gap `g = n_e . (finger point - edge point)` with `n_e = -n` the edge's
//!   outward normal gives `g_dot = n . w` and `g_ddot = 0` for `n .
//!   (v_dot + omega_dot perp(r)) = n . a_F - omega^2 n . r + 2 omega t .
//!   (v_F - v) + omega |alpha'| u_dot`, where the finger's normal turns
//!   with the object, `u_dot = omega |alpha'|^2 / (alpha' x alpha'')` (so
//!   the last term is `omega^2` times the finger's radius of curvature).
//!   Along the edge `s_dot = e . (alpha' u_dot - w)` with `e` the edge's
//!   world direction.
//!
//! Finger friction, per contact: rolling adds the row `t . (v_dot +
//! omega_dot perp(r)) = omega^2 t . r + t . a_F` (zero slip kept, at a corner
//! and on an edge alike), sliding makes the force `lambda (n + sigma mu_c t)`.
//! Both rolling leaves the forces indeterminate (see
//! [`points::solve_rolling_pair`]).
//!
//! The second contact's coordinates follow from the primary's pose; its
//! gap is held at the acceleration level with a Baumgarte term
//! (`g_ddot + 2 k g_dot + k^2 g = 0`) so that integration error does not
//! open or close it.

use super::*;
use crate::geometry::Local;

/// The modes of a two-point contact's two contacts (primary, second).
pub(super) type Modes = [ContactMode; 2];

/// Baumgarte rate (1/s) of the second contact's gap: well above the
/// push's own rates (a few 1/s), far below the integrator's step rates.
const SECOND_BAUMGARTE: f64 = 20.0;

/// A contact that starts sliding from zero slip must not have its slip
/// accelerate against its friction force by more than this (m/s^2, 1e-6
/// of a push's accelerations). Where the wedge ends the sliding that
/// follows starts with zero slip acceleration, which grows with the time
/// past that instant; the event's location leaves up to some 1e-7 m/s^2
/// of either sign (measured on the random wedge pushes). A wrong sign this
/// small reverses at once, and the slip's event hands over again.
const SLIP_DOT_TOL: f64 = 1e-6;

/// Where one sliding contact of a two-point contact stops slipping, the
/// other's slip (m/s) below this means both have stopped: two closed gaps
/// leave one degree of freedom, whose rate gives both slips, so the other's
/// is left only by where the event was located (some 1e-11 m/s), far
/// below this and far below a real slip.
const STUCK_SLIP: f64 = 1e-7;

/// This many hand-overs within `ACCUMULATION_WINDOW` (s) when a second
/// contact touches mean an accumulation of impacts (touching, letting go
/// and touching again ever faster) that no feature sequence resolves: the
/// push stops with a message instead of crawling toward the accumulation
/// point. A physical push makes a few hand-overs per millisecond at most.
const ACCUMULATION_COUNT: usize = 64;
const ACCUMULATION_WINDOW: f64 = 1e-6;

/// A contact's geometry on the finger: the finger's local frame at the
/// contact, the object's offset `r` (world, from the centroid) of the
/// contact point, the finger parameter, the object parameter `s` (0 at a
/// corner) and the gap (m, >= 0 outside).
#[derive(Clone, Copy, Debug)]
pub(super) struct ContactGeo {
    pub(super) fl: Local,
    pub(super) r: Vec2,
    pub(super) u: f64,
    pub(super) s: f64,
    pub(super) gap: f64,
}

impl Setup<'_> {
    /// The primary contact `f`'s geometry (edge or corner) at `y`.
    pub(super) fn primary_geo(&self, f: Feature, y: &[f64; NSTATE]) -> ContactGeo {
        let fl = self.sc.finger.local(y[U]);
        let r = match f {
            Feature::Edge(i) => rotate(y[THETA], self.pushers[i].feature.local(y[S]).p),
            Feature::Vertex(k) | Feature::Flush(k) => self.vertex_world(y, k),
            Feature::None => Vec2::zeros(),
        };
        let s = if matches!(f, Feature::Edge(_)) { y[S] } else { 0.0 };
        ContactGeo { fl, r, u: y[U], s, gap: 0.0 }
    }

    /// The second contact `second` (edge `j` or corner `m`) placed by the
    /// primary `f`'s pose at `y`.
    pub(super) fn second_geo(&self, f: Feature, second: Feature, y: &[f64; NSTATE]) -> ContactGeo {
        let p = self.primary_geo(f, y);
        let th = y[THETA];
        // The centroid relative to the finger's reference point.
        let pos = p.fl.p - p.r;
        let fi = &self.sc.finger;
        match second {
            Feature::Edge(j) => {
                // The finger's outward normal is the edge's inward one.
                let ne = rotate(th, self.geo.normals[j]);
                let u = fi.param_with_normal(-ne);
                let fl = fi.local(u);
                let r = fl.p - pos;
                let e = self.pushers[j].feature.local(0.0).d1;
                let s = e.dot(&rotate(-th, r));
                let gap = ne.dot(&(fl.p - pos - self.vertex_world(y, j)));
                ContactGeo { fl, r, u, s, gap }
            }
            Feature::Vertex(m) => {
                let r = self.vertex_world(y, m);
                let q = pos + r;
                let u = fi.param_at_point(q);
                let fl = fi.local(u);
                let gap = fl.outward_normal().dot(&(q - fl.p));
                ContactGeo { fl, r, u, s: 0.0, gap }
            }
            _ => p,
        }
    }

    /// The point row of a contact `c` of kind `kind` (an edge interior or
    /// a corner), with its `u_dot` and (edge) `s_dot`; `stabilise`: hold
    /// its gap with the Baumgarte term (not the primary's, which the
    /// reported pose keeps closed).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn contact_row(
        &self,
        kind: Feature,
        c: &ContactGeo,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        (f1, f2): (Vec2, f64),
        law: ContactMode,
        stabilise: bool,
    ) -> (Point, f64, f64) {
        let fl = &c.fl;
        let a1n = fl.d1.norm();
        let t = fl.d1 / a1n;
        let n = Vec2::new(fl.d1.y, -fl.d1.x) / a1n;
        let (v, omega) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
        let r = c.r;
        let w = v + perp(r) * omega - vf;
        let (cn, udot, sdot) = match kind {
            Feature::Edge(j) => {
                let udot = omega * a1n * a1n / cross(fl.d1, fl.d2);
                let cn = n.dot(&af) - omega * omega * n.dot(&r) + 2.0 * omega * t.dot(&(vf - v)) + omega * a1n * udot;
                let e = rotate(y[THETA], self.pushers[j].feature.local(0.0).d1);
                let sdot = e.dot(&(fl.d1 * udot - w));
                (cn, udot, sdot)
            }
            _ => {
                let udot = t.dot(&w) / a1n;
                (n.dot(&fl.d2) * udot * udot + omega * omega * n.dot(&r) + n.dot(&af), udot, 0.0)
            }
        };
        let k = SECOND_BAUMGARTE;
        let cn = if stabilise { cn - 2.0 * k * n.dot(&w) - k * k * c.gap } else { cn };
        let bn = cn + n.dot(&f1) + n.dot(&perp(r)) * f2;
        // Rolling: the material point at the contact keeps the finger's
        // velocity, t . w_dot = 0 (on an edge too: the contact point's own
        // motion along t adds omega t . perp(alpha' u_dot) = 0).
        let ct = omega * omega * t.dot(&r) + t.dot(&af);
        let bt = ct + t.dot(&f1) + t.dot(&perp(r)) * f2;
        (Point { r, n, t, law, bn, bt }, udot, sdot)
    }

    /// The two contacts' rows at `y` and the primary's `(u_dot, s_dot)`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn two_points(
        &self,
        f: Feature,
        second: Feature,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        fr: (Vec2, f64),
        modes: Modes,
    ) -> ([Point; 2], f64, f64) {
        let p = self.primary_geo(f, y);
        let q = self.second_geo(f, second, y);
        let (pa, udot, sdot) = self.contact_row(f, &p, y, vf, af, fr, modes[0], false);
        let (pb, _, _) = self.contact_row(second, &q, y, vf, af, fr, modes[1], true);
        ([pa, pb], udot, sdot)
    }

    /// The slips `t . w` at a two-point contact's two contacts.
    pub(super) fn two_point_slips(
        &self,
        f: Feature,
        second: Feature,
        y: &[f64; NSTATE],
        _pf: Vec2,
        vf: Vec2,
    ) -> [f64; 2] {
        let v = Vec2::new(y[VX], y[VY]);
        [self.primary_geo(f, y), self.second_geo(f, second, y)].map(|c| {
            let t = c.fl.d1 / c.fl.d1.norm();
            t.dot(&(v + perp(c.r) * y[OMEGA] - vf))
        })
    }

    /// The two-point contact's rates in `modes`: `la`, `lb` the normal
    /// forces of the primary and the second contact, `r.lambda`, `r.tau` the
    /// primary's, `tb` the second's tangential force.
    pub(super) fn two_point_rates(
        &self,
        f: Feature,
        second: Feature,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        modes: Modes,
    ) -> Result<Eval> {
        let (rho2, mu_c) = (self.rho2(), self.mu_c());
        let dyn_with = |fr: (Vec2, f64)| -> Result<Eval> {
            let (pts, udot, sdot) = self.two_points(f, second, y, vf, af, fr, modes);
            let (sol, slack) = if modes == [ContactMode::Rolling; 2] {
                points::solve_rolling_pair(&pts, rho2, mu_c)?
            } else {
                (points::solve_regular(&pts, rho2, mu_c)?, f64::INFINITY)
            };
            let vdot = sol.force - fr.0;
            let wdot = sol.moment - fr.1;
            let mut dy = [0.0; NSTATE];
            (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (udot, sdot, y[OMEGA], y[VX], y[VY]);
            (dy[OMEGA], dy[VX], dy[VY]) = (wdot, vdot.x, vdot.y);
            let r = Rates { dy, lambda: sol.lambda[0], tau: sol.tau[0] };
            Ok(Eval { r, la: sol.lambda[0], lb: sol.lambda[1], tb: sol.tau[1], lc: 0.0, slack })
        };
        let e = dyn_with(self.friction_of(y, self.support_friction(y, &dyn_with)?))?;
        if e.r.dy.iter().all(|x| x.is_finite()) && e.la.is_finite() && e.lb.is_finite() {
            Ok(e)
        } else {
            Err(Error::Numerical(format!("non-finite state derivative at state {y:?} (two-point contact)")))
        }
    }

    /// The margins of a two-point contact's contacts to their ends, per
    /// contact (primary, second) and side: an edge contact's `s` to the
    /// edge's start and end, a corner's finger normal to its cone's sides
    /// toward the previous and the next edge (sines, times the object's
    /// radius: metres); infinite where a contact has no end (a line
    /// finger's corner, an unbounded edge).
    pub(super) fn two_point_margins(&self, f: Feature, second: Feature, y: &[f64; NSTATE]) -> [[f64; 2]; 2] {
        let p = self.primary_geo(f, y);
        let q = self.second_geo(f, second, y);
        [(f, p), (second, q)].map(|(kind, c)| match kind {
            Feature::Edge(j) => match self.ranges[j] {
                Some((lo, hi)) => [c.s - lo, hi - c.s],
                None => [f64::INFINITY; 2],
            },
            Feature::Vertex(k) if !self.is_line() => {
                let nv = self.geo.normals.len();
                let m = rotate(-y[THETA], -c.fl.outward_normal());
                let (a, b) = (cross(self.geo.normals[(k + nv - 1) % nv], m), cross(m, self.geo.normals[k]));
                [a * self.radius, b * self.radius]
            }
            _ => [f64::INFINITY; 2],
        })
    }

    /// The smallest of [`Setup::two_point_margins`]: > 0 while both
    /// contacts are where their rows hold (1 where neither has an end).
    pub(super) fn two_point_margin(&self, f: Feature, second: Feature, y: &[f64; NSTATE]) -> f64 {
        let m = self.two_point_margins(f, second, y).iter().flatten().fold(f64::INFINITY, |a, &b| a.min(b));
        if m.is_finite() {
            m
        } else {
            1.0
        }
    }

    /// Where a two-point contact's contact `c` (an edge or a corner)
    /// goes past its end `side` (0: the edge's start or the cone's side
    /// toward the previous edge, 1: the edge's end or the side toward the
    /// next edge): the same rules as a single contact's hand-overs, edge
    /// `i` to its corner `i` or `i + 1`, corner `k` to edge `k - 1` (at
    /// its end) or edge `k` (at its start). The new feature and its `s`.
    pub(super) fn handed_over(&self, c: Feature, side: usize) -> Option<(Feature, f64)> {
        let nv = self.geo.vertices.len();
        match c {
            Feature::Edge(i) => Some((Feature::Vertex(if side == 0 { i } else { (i + 1) % nv }), 0.0)),
            Feature::Vertex(k) if side == 0 => {
                let j = (k + nv - 1) % nv;
                Some((Feature::Edge(j), self.ranges[j].map_or(0.0, |r| r.1)))
            }
            Feature::Vertex(k) => Some((Feature::Edge(k), self.ranges[k].map_or(0.0, |r| r.0))),
            _ => None,
        }
    }
}

impl Setup<'_> {
    /// A contact's point for an impact (geometry only).
    pub(super) fn impact_point(c: &ContactGeo) -> Point {
        let n = c.fl.outward_normal();
        Point { r: c.r, n, t: perp(n), law: ContactMode::Frictionless, bn: 0.0, bt: 0.0 }
    }
}

impl Run {
    /// Another part of a non-convex object (`touch`: an edge's interior or
    /// a corner; `j` the edge or corner index) touched the finger: a
    /// plastic impact over both contacts (a contact that would pull takes
    /// no impulse), then the two-point contact.
    pub(super) fn second_contact(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        touch: Feature,
        j: usize,
    ) -> std::result::Result<(), Halt> {
        let from = sys.feature;
        self.two_point_impact(sys, tr, sc, touch, j, EventKind::SecondContact, from)
    }

    /// A line finger's corner `k` reached the line that corners `a` (the
    /// primary after) and `b` lie on, with three or more corners on it (or
    /// two of no edge, `a` = `k`): the
    /// plastic impact over all of them is the two extremes' (`a`, `b`), then
    /// their two-point contact, the corners between touching without a force
    /// of their own. An event `kind` from `from` (`second_contact` during a
    /// contact, `contact` from none).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn land_on_line(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        (k, a, b): (usize, usize, usize),
        kind: EventKind,
        from: Feature,
    ) -> std::result::Result<(), Halt> {
        let setup = sys.setup;
        // The orientation exactly the line's, `u` at corner `a`.
        let (pf, _, _) = sys.piece.at(self.t);
        self.y = setup.line_landing(&self.y, pf, k, (a, b));
        (self.feature, sys.feature) = (Feature::Vertex(a), Feature::Vertex(a));
        sys.last = None;
        self.two_point_impact(sys, tr, sc, Feature::Vertex(b), b, kind, from)
    }

    /// The plastic impact of [`Run::second_contact`] (primary `sys.feature`,
    /// `touch` the part that touched), reported as an event `kind` from
    /// `from`.
    #[allow(clippy::too_many_arguments)]
    fn two_point_impact(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        touch: Feature,
        j: usize,
        kind: EventKind,
        from: Feature,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let n = self.recent_handovers.len();
        if n >= ACCUMULATION_COUNT && t - self.recent_handovers[n - ACCUMULATION_COUNT] <= ACCUMULATION_WINDOW {
            return Err(failed(
                t,
                "an accumulation of impacts at a two-point contact (the contacts touch and let go ever \
                 faster), which this simulator does not resolve",
            ));
        }
        let setup = sys.setup;
        let (pf, vf, _) = sys.piece.at(t);
        let primary = sys.feature;
        if let Some(j3) = self.third_with(sys, touch).filter(|_| kind == EventKind::SecondContact) {
            // A third part touches at the same instant: one impact of three.
            return self.touch_with_third(sys, tr, sc, (touch, j), j3, from);
        }
        let before = [self.y[VX], self.y[VY], self.y[OMEGA]];
        let y0 = self.y;
        let second = Some(FeatureRef::of(touch, setup.polygon));
        let p = Setup::impact_point(&setup.primary_geo(primary, &self.y));
        let q = Setup::impact_point(&setup.second_geo(primary, touch, &self.y));
        let v = Vec2::new(self.y[VX], self.y[VY]);
        let (dv, dw, sol) = if setup.mu_c() > 0.0 {
            coulomb_impact(&[p, q], v, self.y[OMEGA], vf, setup.rho2(), setup.mu_c())
        } else {
            points::impact(&[p, q], v, self.y[OMEGA], vf, setup.rho2(), 0.0)
        }
        .map_err(|e| failed(t, e))?;
        self.y[VX] += dv.x;
        self.y[VY] += dv.y;
        self.y[OMEGA] += dw;
        let (mut dv, mut sol) = (dv, sol);
        // A contact that took no impulse and separates after it leaves at
        // once: the second (the touch was grazing, the contact stays on the
        // primary), or the primary (the second carries the contact on).
        let pq = [p, q];
        let leave = |y: &[f64; NSTATE], i: usize| {
            let pt: &Point = &pq[i];
            pt.normal_speed(Vec2::new(y[VX], y[VY]), y[OMEGA], vf)
        };
        let tol = points::speed_roundoff(v - vf, before[2], setup.radius);
        let mut sep = [0, 1].map(|i| sol.lambda[i] == 0.0 && leave(&self.y, i) > tol);
        if sep.iter().any(|&s| s) && (0..2).all(|i| leave(&self.y, i) <= FLUSH_SETTLE_SPEED) {
            // It would leave slower than this: touching, letting go and
            // touching again ever faster (an accumulation of impacts)
            // has reached it; it lands with the other, as a rocking flush
            // edge lands. The landing is the accumulation's limit: both
            // normal velocities zero, and with finger friction, where the
            // contact that took the impulse sticks (each impact of the
            // accumulation sticks the contact it lands on, which then
            // rolls), its slip zero too, so both stick: the object moves
            // with the finger. Both land by impulses that zero those
            // velocities, the nearest in the kinetic energy (which only
            // decreases); the normal ones alone where it slides.
            let carry = if sep[0] { 1 } else { 0 };
            let w = |y: &[f64; NSTATE], pt: &Point| Vec2::new(y[VX], y[VY]) + perp(pt.r) * y[OMEGA] - vf;
            let stuck = setup.mu_c() > 0.0 && pq[carry].t.dot(&w(&self.y, &pq[carry])).abs() <= ZERO_SLIP;
            let mut pts = pq;
            for pt in pts.iter_mut() {
                let wi = w(&self.y, pt);
                (pt.bn, pt.bt) = (-pt.n.dot(&wi), -pt.t.dot(&wi));
                pt.law = if stuck { ContactMode::Rolling } else { ContactMode::Frictionless };
            }
            let land = if stuck {
                // (Least-norm impulses: the landing stands for the rest of
                // the accumulation, not for one impact's sharing.)
                points::solve_rolling_pair(&pts, setup.rho2(), setup.mu_c()).map(|(sol, _)| sol)
            } else {
                points::solve_regular(&pts, setup.rho2(), 0.0)
            }
            .map_err(|e| failed(t, e))?;
            if stuck {
                // Set exactly (the impulses reach it to roundoff).
                dv += vf - Vec2::new(self.y[VX], self.y[VY]);
                (self.y[VX], self.y[VY], self.y[OMEGA]) = (vf.x, vf.y, 0.0);
            } else {
                self.y[VX] += land.force.x;
                self.y[VY] += land.force.y;
                self.y[OMEGA] += land.moment;
                dv += land.force;
            }
            for i in 0..2 {
                sol.lambda[i] += land.lambda[i];
                sol.tau[i] += land.tau[i];
            }
            sep = [false; 2];
        }
        let m = sc_mass(sc);
        let mut ev = setup.event(kind, t, &y0, pf, from, primary);
        ev.state = setup.event(kind, t, &self.y, pf, primary, primary).state;
        (ev.feature, ev.second) = (Some(j), second);
        ev.before = Some(before);
        ev.impulse = Some(Impulse {
            magnitude: dv.norm() * m,
            normal: (sol.lambda[0] + sol.lambda[1]) * m,
            tangential: (sol.tau[0] + sol.tau[1]) * m,
        });
        self.record(tr, sc, ev)?;
        if sep[1] {
            self.switch(sys, primary, Some(EV_SECOND))?;
            return self.settle(sys, tr, sc);
        }
        self.switch(sys, primary, None)?;
        self.second = Some(touch);
        sys.second = Some(touch);
        self.second_new = true;
        if sep[0] {
            let m0 = self.mode.unwrap_or(ContactMode::Frictionless);
            self.modes2 = [m0, m0];
            return self.lift_off(sys, tr, sc, true);
        }
        if let Some(j) = self.third_at_touch(sys) {
            // A third part touching at the same instant (a pocket the finger fits).
            return self.third_touch(sys, tr, sc, j);
        }
        self.settle(sys, tr, sc)
    }

    /// A two-point contact on a new state: both contacts push on, one lets
    /// go (its force would pull: the one that pulls harder), or both (a
    /// break).
    pub(super) fn settle_two(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
    ) -> std::result::Result<(), Halt> {
        self.settle_two_from(sys, tr, sc, None, None)
    }

    /// As [`Run::settle_two`], the contacts' modes chosen among `cands`
    /// (default: each contact's modes for its slip, see
    /// [`Setup::mode_candidates`]).
    pub(super) fn settle_two_from(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        cands: Option<[Vec<ContactMode>; 2]>,
        exclude: Option<Modes>,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, vf, af) = sys.piece.at(t);
        let Some(sec) = sys.second else { return Ok(()) };
        let setup = sys.setup;
        let f = sys.feature;
        let slips = setup.two_point_slips(f, sec, &self.y, pf, vf);
        let cands = cands.unwrap_or_else(|| slips.map(|sl| setup.mode_candidates(sl)));
        let chosen = setup.choose_two_modes(f, sec, &self.y, vf, af, &cands, exclude).map_err(|e| failed(t, e))?;
        let Some((modes, r)) = chosen else {
            // No consistent modes with both contacts pushing: the one that
            // would pull harder without finger friction lets go (both: a break).
            let free = [ContactMode::Frictionless; 2];
            let r = setup.two_point_rates(f, sec, &self.y, vf, af, free).map_err(|e| failed(t, e))?;
            if r.la < 0.0 && r.lb < 0.0 {
                return self.two_point_break(sys, tr, sc, pf);
            }
            // With finger friction, one contact alone may push consistently
            // while the other separates (the complementarity problem's
            // single-contact sides): that one carries the contact on.
            if setup.mu_c() > 0.0 {
                let alone = [0, 1].map(|c| setup.alone_consistent(f, sec, &self.y, pf, vf, af, c));
                match alone {
                    [Ok(true), Ok(false)] => return self.lift_off(sys, tr, sc, false),
                    [Ok(false), Ok(true)] => return self.lift_off(sys, tr, sc, true),
                    _ => {}
                }
            }
            if r.la < 0.0 || r.lb < 0.0 {
                return self.lift_off(sys, tr, sc, r.la < r.lb);
            }
            return Err(Halt::Chatter { t });
        };
        // Mode changes: the first contact's as for one contact, the second's
        // naming it in `second` (none for a second contact just made).
        if self.mode.is_some_and(|m| m != modes[0]) {
            self.mode_event(sys, tr, sc, t, modes[0])?;
        }
        if !self.second_new && self.modes2[1] != modes[1] {
            let mut e = setup.event(EventKind::ModeChange, t, &self.y, pf, f, f);
            (e.mode, e.second) = (Some(Mode::of(modes[1])), Some(FeatureRef::of(sec, setup.polygon)));
            self.record(tr, sc, e)?;
        }
        self.second_new = false;
        (sys.modes2, self.modes2) = (modes, modes);
        sys.mode = modes[0];
        self.mode = Some(modes[0]);
        sys.slip_from2 =
            [0, 1].map(|j| if modes[j].is_sliding() && slips[j].abs() <= ZERO_SLIP { t } else { f64::NEG_INFINITY });
        let mut r = r;
        if modes == [ContactMode::Rolling; 2] && !at_rest(&self.y) {
            // Wedged: the object moves with the finger (its velocity is the
            // finger's to the slips' tolerance, ZERO_SLIP; set exactly).
            (self.y[VX], self.y[VY], self.y[OMEGA]) = (vf.x, vf.y, 0.0);
            r = setup.two_point_rates(f, sec, &self.y, vf, af, modes).map_err(|e| failed(t, e))?;
        }
        sys.cone_offset = [0.0; 2];
        sys.last = Some(CachedRates { t, y: self.y, ev: r });
        Ok(())
    }

    /// A two-point contact's mode event (`index`: `EV_MODE` for the first
    /// contact, `EV_MODE2` for the second): a rolling contact's force reached
    /// its cone's edge (it slides), or a sliding contact's slip reached zero
    /// (it rolls, or slides the other way); the other contact's modes are
    /// chosen afresh, its present one first.
    pub(super) fn change_two_modes(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        index: usize,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, vf, af) = sys.piece.at(t);
        let Some(sec) = sys.second else { return Ok(()) };
        let j = if index == EV_MODE { 0 } else { 1 };
        // A rolling force (a wedge's) that reached its cone's edge and stays
        // on it rolls on (see `rides_cone_edge`).
        if sys.modes2[j] == ContactMode::Rolling && sys.cone_offset[j] == 0.0 {
            if let Some(hold) = rides_cone_edge(sys, t, &self.y, j).map_err(|e| failed(t, e))? {
                sys.cone_offset[j] = hold;
                return Ok(());
            }
        }
        self.recent_changes.push(t);
        let n = self.recent_changes.len();
        if n >= CHATTER_COUNT && t - self.recent_changes[n - CHATTER_COUNT] <= CHATTER_WINDOW {
            return Err(Halt::Chatter { t });
        }
        // The object and the finger stop together (as for one contact, see
        // `Run::change_mode`): the push goes on from rest.
        let (w, decel) = (self.y[OMEGA] * sys.setup.radius, sc.support_friction * sc.gravity);
        let speed = (self.y[VX] * self.y[VX] + self.y[VY] * self.y[VY] + w * w).sqrt();
        if decel > 0.0 && speed.max(vf.norm()) <= decel * CHATTER_STOP {
            return self.restart_from_rest(sys, tr, sc, vf, af);
        }
        let e = sys.rates(t, &self.y).map_err(|e| failed(t, e))?;
        let mut slips = sys.setup.two_point_slips(sys.feature, sec, &self.y, pf, vf);
        if sys.modes2[j].is_sliding() && slips[1 - j].abs() <= STUCK_SLIP && !at_rest(&self.y) {
            // A sliding contact's slip reached zero and the other's is
            // (nearly) zero too: the one degree of freedom that both closed
            // gaps leave has stopped, and the object moves with the finger
            // (set exactly, as a single contact's slip is removed).
            (self.y[VX], self.y[VY], self.y[OMEGA]) = (vf.x, vf.y, 0.0);
            sys.last = None;
            slips = [0.0; 2];
        }
        let mut cands = slips.map(|sl| sys.setup.mode_candidates(sl));
        // The other contact keeps its mode if it can, unless its slip
        // vanishes too (a disk wedged in a corner: both slips are one
        // turning about its centre), when both try rolling first.
        let o = 1 - j;
        let cur = sys.modes2[o];
        if slips[o].abs() > ZERO_SLIP {
            cands[o].retain(|m| *m != cur);
            cands[o].insert(0, cur);
        }
        let jammed = sys.modes2 == [ContactMode::Rolling; 2];
        cands[j] = match sys.modes2[j] {
            // Both rolling, their feasible forces run out: one (or both)
            // slides.
            _ if jammed => sys.setup.mode_candidates(0.0),
            ContactMode::Rolling => {
                let tau = if j == 0 { e.r.tau } else { e.tb };
                vec![ContactMode::Sliding { sigma: tau.signum() }]
            }
            ContactMode::Sliding { sigma } => vec![ContactMode::Rolling, ContactMode::Sliding { sigma: -sigma }],
            m => vec![m],
        };
        self.settle_two_from(sys, tr, sc, Some(cands), jammed.then_some([ContactMode::Rolling; 2]))
    }

    /// An event of a two-point contact: a contact's normal force reached
    /// zero (it lifts off; both at once: a break), or a contact reached the
    /// end of its edge or of its corner's range of normals.
    pub(super) fn two_point_event(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        index: usize,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (pf, _, _) = sys.piece.at(t);
        let e = sys.rates(t, &self.y).map_err(|e| failed(t, e))?;
        match index {
            EV_BREAK | EV_START_VERTEX if e.la <= 0.0 && e.lb <= 0.0 => self.two_point_break(sys, tr, sc, pf),
            EV_BREAK => self.lift_off(sys, tr, sc, true),
            EV_START_VERTEX => self.lift_off(sys, tr, sc, false),
            EV_END_VERTEX => self.two_point_handover(sys, tr, sc),
            EV_SECOND => {
                let j = sys.second.map_or(usize::MAX, |sec| sys.third_clearance(t, &self.y, sec).1);
                let what = if sys.setup.is_line() { format!("corner {j}") } else { format!("edge {j}") };
                if sys.setup.is_line() {
                    return self.third_contact(
                        sys,
                        tr,
                        sc,
                        j,
                        &format!("{what} touching the finger while two parts already do"),
                    );
                }
                self.third_touch(sys, tr, sc, j)
            }
            _ => Err(failed(t, format!("internal: event {index} on a two-point contact"))),
        }
    }

    /// One contact of a two-point contact reached the end of its edge (it
    /// hands over to the corner there) or its corner's finger normal left
    /// the corner's cone (it hands over to the adjacent edge), by the
    /// single contact's rules; the other contact stays. The event (`vertex`
    /// or `edge`) names the primary contact in `from` and `to` (before and
    /// after); a hand-over of the second contact carries its new feature in
    /// `second`.
    fn two_point_handover(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let setup = sys.setup;
        let (pf, _, _) = sys.piece.at(t);
        let (prim, Some(sec)) = (sys.feature, sys.second) else { return Ok(()) };
        let y0 = self.y;
        let m = setup.two_point_margins(prim, sec, &self.y);
        // The contact and side whose margin reached zero: the smallest.
        let (c, side) = [(0, 0), (0, 1), (1, 0), (1, 1)]
            .into_iter()
            .min_by(|a, b| m[a.0][a.1].total_cmp(&m[b.0][b.1]))
            .unwrap_or((0, 0));
        let (from_c, other) = if c == 0 { (prim, sec) } else { (sec, prim) };
        let Some((to_c, s_new)) = setup.handed_over(from_c, side) else {
            return Err(failed(t, format!("internal: hand-over of a {} contact", from_c.as_str())));
        };
        if let Feature::Vertex(k) = to_c {
            if let ObjectShape::Polygon(p) = &sc.object.shape {
                if !p.convex_vertex[k] {
                    return Err(failed(t, format!("the contact reached reflex corner {k} without a third contact")));
                }
            }
        }
        // Both contacts on one feature (or a corner on the other's edge)
        // would be one contact: not a two-point contact any more.
        let nv = setup.geo.vertices.len();
        let overlaps = |a: Feature, b: Feature| match (a, b) {
            (Feature::Vertex(k), Feature::Edge(i)) | (Feature::Edge(i), Feature::Vertex(k)) => {
                k == i || k == (i + 1) % nv
            }
            _ => a == b,
        };
        if overlaps(to_c, other) {
            return Err(failed(
                t,
                format!(
                    "a two-point contact's {} hands over to {} {}, which the other contact touches",
                    from_c.as_str(),
                    to_c.as_str(),
                    match to_c {
                        Feature::Edge(i) | Feature::Vertex(i) => i,
                        _ => 0,
                    }
                ),
            ));
        }
        let kind = if matches!(to_c, Feature::Vertex(_)) { EventKind::Vertex } else { EventKind::Edge };
        let new_prim = if c == 0 { to_c } else { prim };
        if c == 0 {
            self.y[S] = s_new;
        }
        let mut ev = setup.event(kind, t, &y0, pf, prim, new_prim);
        ev.state = setup.event(kind, t, &self.y, pf, new_prim, new_prim).state;
        if let Feature::Vertex(k) = to_c {
            ev.feature = Some(k);
        }
        if c == 1 {
            ev.second = Some(FeatureRef::of(to_c, setup.polygon));
        }
        self.record(tr, sc, ev)?;
        self.recent_handovers.push(t);
        let n = self.recent_handovers.len();
        if n >= HANDOVER_COUNT && t - self.recent_handovers[n - HANDOVER_COUNT] <= HANDOVER_WINDOW {
            return Err(failed(
                t,
                "a two-point contact hands over back and forth between features (a grazing contact that no \
                 single feature is consistent with)",
            ));
        }
        // The new feature's margin starts at zero: masked where it starts.
        (self.feature, sys.feature) = (new_prim, new_prim);
        let new_sec = if c == 1 { to_c } else { sec };
        (self.second, sys.second) = (Some(new_sec), Some(new_sec));
        sys.last = None;
        self.entry_mask = Some(EV_END_VERTEX);
        sys.entry_mask = Some((EV_END_VERTEX, t));
        self.settle(sys, tr, sc)
    }

    /// Both contacts of a two-point contact let go at once.
    fn two_point_break(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        pf: Vec2,
    ) -> std::result::Result<(), Halt> {
        let from = sys.feature;
        // The free object starts from the contact's exact pose (a break at
        // a piece's start comes without an event that put it there), moved
        // off the finger along both normals if the second's gap, held to
        // the integrator's accuracy only, is closed past zero (else the
        // free object would touch again at once, without approaching).
        self.project(sys);
        if let Some(sec) = sys.second {
            let q = sys.setup.second_geo(from, sec, &self.y);
            if q.gap < 0.0 {
                let n2 = q.fl.outward_normal();
                let d = (sys.setup.primary_geo(from, &self.y).fl.outward_normal() + n2).normalize();
                let shift = d * (-q.gap / n2.dot(&d));
                (self.y[X], self.y[Y]) = (self.y[X] + shift.x, self.y[Y] + shift.y);
            }
        }
        self.stop_at_break(sys);
        let mut ev = sys.setup.event(EventKind::ContactBreak, self.t, &self.y, pf, from, Feature::None);
        ev.second = sys.second.map(|f| FeatureRef::of(f, sys.setup.polygon));
        self.record(tr, sc, ev)?;
        self.switch(sys, Feature::None, Some(EV_BREAK))
    }

    /// One contact of a two-point contact lets go (`primary`: the primary
    /// one, and the second carries the contact on as the new primary).
    fn lift_off(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        primary: bool,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let setup = sys.setup;
        let (pf, _, _) = sys.piece.at(t);
        let (prim, Some(sec)) = (sys.feature, sys.second) else { return Ok(()) };
        let y0 = self.y;
        // The part that lets go: how fast its gap opens (none after its
        // force passed zero: a grazing lift-off; an impact's: some speed).
        let g = if primary { setup.primary_geo(prim, &y0) } else { setup.second_geo(prim, sec, &y0) };
        let (_, vf, _) = sys.piece.at(t);
        let pt = Setup::impact_point(&g);
        let v = Vec2::new(y0[VX], y0[VY]);
        let leave = pt.normal_speed(v, y0[OMEGA], vf);
        let grazing = leave <= points::speed_roundoff(v - vf, y0[OMEGA], setup.radius);
        let (keep, gone) = if primary {
            let q = setup.second_geo(prim, sec, &self.y);
            (self.y[U], self.y[S]) = (q.u, q.s);
            // The remaining contact's mode is the primary's now.
            (sys.mode, self.mode) = (self.modes2[1], Some(self.modes2[1]));
            (sec, prim)
        } else {
            (prim, sec)
        };
        // `u` of the primary before, the state at the remaining contact after.
        let mut ev = setup.event(EventKind::LiftOff, t, &y0, pf, prim, keep);
        ev.state = setup.event(EventKind::LiftOff, t, &self.y, pf, keep, keep).state;
        ev.second = Some(FeatureRef::of(gone, setup.polygon));
        self.record(tr, sc, ev)?;
        // The part that let go starts at zero clearance.
        self.switch(sys, keep, Some(EV_SECOND))?;
        if grazing {
            self.touch_offset = LIFT_SLACK * setup.clearance_unit();
            sys.touch_offset = self.touch_offset;
        }
        self.settle(sys, tr, sc)
    }
}

impl Setup<'_> {
    /// A contact's candidate modes for its slip: frictionless without finger
    /// friction; sliding against a real slip; at zero slip rolling first,
    /// then sliding either way.
    pub(super) fn mode_candidates(&self, slip: f64) -> Vec<ContactMode> {
        if self.mu_c() == 0.0 {
            vec![ContactMode::Frictionless]
        } else if slip.abs() > ZERO_SLIP {
            vec![ContactMode::Sliding { sigma: -slip.signum() }]
        } else {
            vec![ContactMode::Rolling, ContactMode::Sliding { sigma: 1.0 }, ContactMode::Sliding { sigma: -1.0 }]
        }
    }

    /// Whether contact `c` of a two-point contact (0: the primary, 1: the
    /// second) alone pushes in a consistent mode (rules 2-3 of the mode
    /// choice) while the other separates: its gap's acceleration under that
    /// motion is not negative.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn alone_consistent(
        &self,
        f: Feature,
        second: Feature,
        y: &[f64; NSTATE],
        pf: Vec2,
        vf: Vec2,
        af: Vec2,
        c: usize,
    ) -> Result<bool> {
        let geo = [self.primary_geo(f, y), self.second_geo(f, second, y)];
        let kinds = [f, second];
        let mut yc = *y;
        if c == 1 {
            (yc[U], yc[S]) = (geo[1].u, geo[1].s);
        }
        let kind = kinds[c];
        let mu_c = self.mu_c();
        let slip = self.slip(kind, &yc, pf, vf);
        let mode = if mu_c == 0.0 {
            ContactMode::Frictionless
        } else if slip.abs() > ZERO_SLIP {
            ContactMode::Sliding { sigma: -slip.signum() }
        } else {
            let r = self.eval(kind, &yc, vf, af, ContactMode::Rolling)?;
            if r.r.lambda > 0.0 && r.r.tau.abs() <= mu_c * r.r.lambda + cone_tol(r.r.lambda) {
                ContactMode::Rolling
            } else {
                ContactMode::Sliding { sigma: r.r.tau.signum() }
            }
        };
        let e = self.eval(kind, &yc, vf, af, mode)?;
        // Tolerances: 1e-12 of the force and acceleration scales (N/kg,
        // m/s^2 of order 1), far below any physical threshold.
        if e.r.lambda < -1e-12 * (1.0 + e.r.lambda.abs()) {
            return Ok(false);
        }
        let o = 1 - c;
        let zero = (Vec2::zeros(), 0.0);
        let (p, _, _) = self.contact_row(kinds[o], &geo[o], y, vf, af, zero, ContactMode::Frictionless, o == 1);
        let a = Vec2::new(e.r.dy[VX], e.r.dy[VY]) + perp(p.r) * e.r.dy[OMEGA];
        // `bn` (support friction left out) is the acceleration along `n`
        // that keeps the gap closed: more opens it.
        Ok(p.n.dot(&a) - p.bn >= -1e-12 * (1.0 + a.norm() + p.bn.abs()))
    }

    /// The first pair of modes from `cands` (the primary's, the second's)
    /// that is consistent at `y`: both normal forces pushing, a rolling
    /// contact's force inside its cone, a sliding contact that starts from
    /// zero slip slipping against its friction force. `None`: no pair is.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn choose_two_modes(
        &self,
        f: Feature,
        second: Feature,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        cands: &[Vec<ContactMode>; 2],
        exclude: Option<Modes>,
    ) -> Result<Option<(Modes, Eval)>> {
        let mu_c = self.mu_c();
        let geo = [self.primary_geo(f, y), self.second_geo(f, second, y)];
        let v = Vec2::new(y[VX], y[VY]);
        // Both slips zero: the object moves with the finger (both gaps
        // closed leave one degree of freedom, and a rolling contact stops
        // it), so one rolling contact with the other sliding is the wedge
        // (both rolling) with one force on its cone's edge, which the
        // wedge's feasible forces already hold (or rows that fix no force).
        let stuck = self.two_point_slips(f, second, y, Vec2::zeros(), vf).iter().all(|s| s.abs() <= ZERO_SLIP);
        for &m0 in &cands[0] {
            for &m1 in &cands[1] {
                let modes = [m0, m1];
                if exclude == Some(modes) || (stuck && (m0 == ContactMode::Rolling) != (m1 == ContactMode::Rolling)) {
                    continue;
                }
                // A pair whose rows are singular (no motion consistent with
                // those laws) is not a candidate.
                let Ok(e) = self.two_point_rates(f, second, y, vf, af, modes) else { continue };
                // (A wedge on its cones' edges to their tolerance holds.)
                if e.slack < -pair_cone_tol(&e) {
                    continue;
                }
                let (lam, tau) = ([e.la, e.lb], [e.r.tau, e.tb]);
                // Tolerances: 1e-12 of the force scale (the forces are O(1)
                // N/kg), far below any physical threshold.
                let tol = pair_cone_tol(&e);
                let ok = (0..2).all(|j| {
                    let c = &geo[j];
                    let t = c.fl.d1 / c.fl.d1.norm();
                    let w = v + perp(c.r) * y[OMEGA] - vf;
                    let a = Vec2::new(e.r.dy[VX], e.r.dy[VY]);
                    let slip_dot =
                        t.dot(&(a + perp(c.r) * e.r.dy[OMEGA])) - (y[OMEGA] * y[OMEGA] * t.dot(&c.r) + t.dot(&af));
                    lam[j] >= -tol
                        && match modes[j] {
                            ContactMode::Rolling => tau[j].abs() <= mu_c * lam[j] + tol,
                            ContactMode::Sliding { sigma } if t.dot(&w).abs() <= ZERO_SLIP => {
                                sigma * slip_dot <= SLIP_DOT_TOL
                            }
                            _ => true,
                        }
                });
                if ok {
                    return Ok(Some((modes, e)));
                }
            }
        }
        Ok(None)
    }
}

/// The cones' tolerance of a two-point contact's forces (see
/// [`CONE_TOL`](crate::mechanics::contact_friction::CONE_TOL)), of the sum
/// of its normal forces: a force this close to its cone's edge (a wedge's
/// slack this close to zero) lies in the cone.
fn pair_cone_tol(e: &Eval) -> f64 {
    cone_tol(e.la.abs() + e.lb.abs())
}

/// A plastic impact with finger friction at two points: the first of the
/// contact sets (both, the first alone, the second alone) and impulse laws
/// (sticking, then sliding either way, per contact) whose impulses push,
/// stick inside their cones or slide against the remaining slip, and after
/// which a contact left out does not approach. The velocity jump and the
/// impulses per unit mass.
pub(super) fn coulomb_impact(
    pts: &[Point; 2],
    v: Vec2,
    omega: f64,
    vf: Vec2,
    rho2: f64,
    mu_c: f64,
) -> Result<(Vec2, f64, points::PointSolution)> {
    let w = |p: &Point, v: Vec2, om: f64| v + perp(p.r) * om - vf;
    let laws = [ContactMode::Rolling, ContactMode::Sliding { sigma: 1.0 }, ContactMode::Sliding { sigma: -1.0 }];
    let scale = points::speed_roundoff(v - vf, omega, rho2.sqrt());
    for set in [&[0usize, 1][..], &[0][..], &[1][..]] {
        for combo in 0..laws.len().pow(set.len() as u32) {
            let mut q = [pts[0]; 2];
            for (k, &i) in set.iter().enumerate() {
                let law = laws[(combo / laws.len().pow(k as u32)) % laws.len()];
                q[k] = Point {
                    bn: -pts[i].n.dot(&w(&pts[i], v, omega)),
                    bt: -pts[i].t.dot(&w(&pts[i], v, omega)),
                    law,
                    ..pts[i]
                };
            }
            let both_stick = set.len() == 2 && q[0].law == ContactMode::Rolling && q[1].law == ContactMode::Rolling;
            let sol = if both_stick {
                match points::solve_rolling_pair(&q, rho2, mu_c) {
                    Ok((sol, width)) if width >= 0.0 => sol,
                    _ => continue,
                }
            } else {
                let Ok(sol) = points::solve_regular(&q[..set.len()], rho2, mu_c) else { continue };
                sol
            };
            let (v1, om1) = (v + sol.force, omega + sol.moment);
            let ok = set.iter().enumerate().all(|(k, &i)| {
                let (l, tau) = (sol.lambda[k], sol.tau[k]);
                let slip = pts[i].t.dot(&w(&pts[i], v1, om1));
                l >= -scale
                    && match q[k].law {
                        ContactMode::Rolling => tau.abs() <= mu_c * l + scale,
                        ContactMode::Sliding { sigma } => sigma * slip <= scale,
                        ContactMode::Frictionless => true,
                    }
            }) && (0..2).filter(|i| !set.contains(i)).all(|i| pts[i].n.dot(&w(&pts[i], v1, om1)) >= -scale);
            if ok {
                let mut out = points::PointSolution { force: sol.force, moment: sol.moment, ..Default::default() };
                for (k, &i) in set.iter().enumerate() {
                    (out.lambda[i], out.tau[i]) = (sol.lambda[k], sol.tau[k]);
                }
                return Ok((sol.force, sol.moment, out));
            }
        }
    }
    Err(Error::Numerical("two-point impact: no consistent Coulomb impulse".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// An L whose concave corner's lower edge (4, 13 mm) ends at a convex
    /// corner (4) above a step: an ellipse finger wedged on edges 4 and 5
    /// turns the object until its contact on edge 4 slides off onto corner 4.
    fn step_wedge(mirror: bool) -> Scenario {
        let m = if mirror { -1.0 } else { 1.0 };
        let mut v = vec![
            [0.0, 0.0],
            [0.06, 0.0],
            [0.06, 0.015],
            [0.033, 0.015],
            [0.033, 0.02],
            [0.02, 0.02],
            [0.02, 0.06],
            [0.0, 0.06],
        ];
        let (mut edge, mut u) = (4, -1.3);
        if mirror {
            // x -> -x: vertices reversed, edge i -> n - 2 - i, u -> pi - u.
            v = v.iter().rev().map(|p| [-p[0], p[1]]).collect();
            (edge, u) = (2, std::f64::consts::PI + 1.3);
        }
        let sc = json!({
            "finger": {"type": "ellipse", "a": 0.012, "b": 0.007, "angle": 0.4 * m},
            "object": {"type": "polygon", "mass": 0.2, "vertices": v},
            "support_friction": 0.0,
            "contact": {"edge": edge, "s": -0.01177 * m, "u": u},
            "finger_velocity": [0.0, -0.02],
            "finger_motion": [{"duration": 0.48, "acceleration": [-0.4 * m, -0.2]}],
            "duration": 0.48,
            "sample_rate": 500
        });
        Scenario::from_json_str(&sc.to_string()).unwrap()
    }

    /// Least clearance (in the finger's unit-disk frame) of the whole outline
    /// from an ellipse finger at sample `k`: < 1 means inside.
    fn ellipse_clearance(sc: &Scenario, tr: &Trajectory, k: usize) -> f64 {
        let (ObjectShape::Polygon(p), Finger::Ellipse { a, b, angle }) = (&sc.object.shape, &sc.finger) else {
            unreachable!()
        };
        let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
        let to_disk = |q: Vec2| {
            let l = rotate(-angle, q - pf);
            Vec2::new(l.x / a, l.y / b)
        };
        let c: Vec<Vec2> =
            p.vertices.iter().map(|v| to_disk(Vec2::new(tr.x[k], tr.y[k]) + rotate(tr.theta[k], *v))).collect();
        let n = c.len();
        (0..n)
            .map(|i| crate::geometry::finger::point_segment_distance(Vec2::zeros(), c[i], c[(i + 1) % n]))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_wedged_contact_slides_off_its_edge_onto_the_corner_within_the_two_point_contact() {
        for mirror in [false, true] {
            let sc = step_wedge(mirror);
            let tr = simulate(&sc).unwrap();
            assert_eq!(tr.status, 0, "{}", tr.message);
            let n = 8;
            let (e4, v4, e5) = if mirror { (n - 2 - 4, n - 1 - 4, n - 2 - 5) } else { (4, 4, 5) };
            let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
            use EventKind::*;
            assert_eq!(kinds, [SecondContact, Vertex, LiftOff, End], "mirror {mirror}");
            // The hand-over concerns the primary contact: from edge 4 to
            // corner 4, the second (edge 5) staying on.
            let h = &tr.events[1];
            assert_eq!(
                (h.from, h.to),
                (FeatureRef::of(Feature::Edge(e4), true), FeatureRef::of(Feature::Vertex(v4), true))
            );
            assert_eq!(h.feature, Some(v4));
            assert!(h.second.is_none());
            let i = tr.t.partition_point(|&t| t < h.t);
            assert_eq!((tr.feature[i - 1], tr.second_feature[i - 1]), (Feature::Edge(e4), Feature::Edge(e5)));
            assert_eq!((tr.feature[i], tr.second_feature[i]), (Feature::Vertex(v4), Feature::Edge(e5)));
            assert!(tr.s[i].is_nan() && tr.second_s[i].is_finite());
            // Not an impact: the state is continuous through it (2 ms apart,
            // the velocities within their change over that time).
            let dv = (tr.vx[i] - tr.vx[i - 1]).hypot(tr.vy[i] - tr.vy[i - 1]);
            assert!(dv < 1e-3, "{dv}");
            for k in 0..tr.len() {
                // Nothing of the outline inside the finger (1e-9 m at the
                // finger's smaller semi-axis, 7 mm).
                let c = ellipse_clearance(&sc, &tr, k);
                assert!(c >= 1.0 - 1e-9 / 0.007, "sample {k}: clearance {c}");
                assert!(tr.normal_force[k] >= -1e-12 && tr.second_normal_force[k] >= -1e-12, "sample {k}");
                if tr.second_feature[k] != Feature::None {
                    // Both contacts closed: the clearance touches 1.
                    assert!((c - 1.0).abs() < 1e-9 / 0.007, "sample {k}: clearance {c}");
                }
            }
        }
        // Mirror symmetry: the same events at the same times, x mirrored.
        let (a, b) = (simulate(&step_wedge(false)).unwrap(), simulate(&step_wedge(true)).unwrap());
        for (p, q) in a.events.iter().zip(&b.events) {
            assert!((p.t - q.t).abs() < 1e-9, "{} {}", p.t, q.t);
        }
        for k in 0..a.len() {
            assert!((a.x[k] + b.x[k]).abs() < 1e-9 && (a.y[k] - b.y[k]).abs() < 1e-9, "sample {k}");
            assert!((a.theta[k] + b.theta[k]).abs() < 1e-8, "sample {k}");
        }
    }

    #[test]
    fn a_two_point_contact_hands_over_by_the_single_contact_rules() {
        let sc = step_wedge(false);
        let setup = Setup::new(&sc).unwrap();
        // Edge 4 to its start corner 4 or end corner 5; corner 4 to edge 3 (at
        // its end) or edge 4 (at its start).
        assert_eq!(setup.handed_over(Feature::Edge(4), 0), Some((Feature::Vertex(4), 0.0)));
        assert_eq!(setup.handed_over(Feature::Edge(4), 1), Some((Feature::Vertex(5), 0.0)));
        let (lo3, hi3) = setup.ranges[3].unwrap();
        let (lo4, _) = setup.ranges[4].unwrap();
        assert!(lo3 < hi3);
        assert_eq!(setup.handed_over(Feature::Vertex(4), 0), Some((Feature::Edge(3), hi3)));
        assert_eq!(setup.handed_over(Feature::Vertex(4), 1), Some((Feature::Edge(4), lo4)));
        assert_eq!(setup.handed_over(Feature::None, 0), None);
        // At the start the margins are each contact's distance to its ends
        // (edge 4: s from the start pose, 13 mm long).
        let y = setup.y0;
        let m = setup.two_point_margins(Feature::Edge(4), Feature::Edge(5), &y);
        assert!((m[0][0] + m[0][1] - 0.013).abs() < 1e-12, "{m:?}");
        assert!((m[0][0] - (y[S] - setup.ranges[4].unwrap().0)).abs() < 1e-15);
        assert_eq!(
            setup.two_point_margin(Feature::Edge(4), Feature::Edge(5), &y),
            m.iter().flatten().cloned().fold(f64::INFINITY, f64::min)
        );
    }

    #[test]
    fn a_third_part_touching_a_two_point_contact_locks_it_naming_the_part() {
        // A long ellipse finger slides along the U's notch floor (edge 4) to
        // its left wall (edge 5) and turns the block there until its far end
        // meets the right wall (edge 3).
        let sc = json!({
            "finger": {"type": "ellipse", "a": 0.016, "b": 0.005, "angle": 1.1},
            "object": {"type": "polygon", "mass": 0.2,
                       "vertices": [[0, 0], [0.07, 0], [0.07, 0.04], [0.05, 0.04], [0.05, 0.015],
                                    [0.02, 0.015], [0.02, 0.04], [0, 0.04]]},
            "support_friction": 0.3,
            "contact": {"edge": 4, "s": -0.012, "u": -2.1214372411860545},
            "finger_velocity": [-0.02, 0.0],
            "finger_motion": [{"duration": 0.6, "acceleration": [-0.3, 0.0]}],
            "duration": 0.6,
            "sample_rate": 500
        });
        let sc = Scenario::from_json_str(&sc.to_string()).unwrap();
        let tr = simulate(&sc).unwrap();
        // The three-point contact (three_point.rs) goes on to the duration.
        assert_eq!(tr.status, 0, "{}", tr.message);
        let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, [EventKind::SecondContact, EventKind::SecondContact, EventKind::End]);
        let third = &tr.events[1];
        assert_eq!(third.second, Some(FeatureRef::of(Feature::Edge(3), true)));
        // The outline stays outside the finger, the three contacts closed.
        let k = tr.len() - 1;
        assert_eq!((tr.feature[k], tr.second_feature[k]), (Feature::Edge(4), Feature::Edge(5)));
        assert_eq!(tr.third_feature[k], Feature::Edge(3));
        for k in 0..tr.len() {
            assert!(ellipse_clearance(&sc, &tr, k) >= 1.0 - 1e-9 / 0.005, "sample {k}");
        }
    }

    #[test]
    fn a_sticking_wedge_with_no_consistent_pair_goes_on_on_the_contact_that_alone_is_consistent() {
        // The wedging impact sticks both contacts (friction 0.4); with both
        // pushing no mode pair is consistent, while edge 3 alone rolls on and
        // edge 2 separates.
        let sc = json!({
            "finger": {"type": "ellipse", "a": 0.012, "b": 0.007, "angle": 0.4},
            "object": {"type": "polygon", "mass": 0.2,
                       "vertices": [[0, 0], [0.035, 0], [0.035, 0.02], [0.02, 0.02], [0.02, 0.06], [0, 0.06]]},
            "support_friction": 0.0,
            "contact_friction": 0.4,
            "contact": {"edge": 2, "s": -0.018, "u": -1.3},
            "finger_velocity": [0.0, -0.02],
            "finger_motion": [{"duration": 0.3, "acceleration": [-0.4, -0.2]}],
            "duration": 0.3,
            "sample_rate": 500
        });
        let sc = Scenario::from_json_str(&sc.to_string()).unwrap();
        let setup = Setup::new(&sc).unwrap();
        let tr = simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        let (touch, lift) = (&tr.events[0], &tr.events[1]);
        assert_eq!((touch.kind, lift.kind), (EventKind::SecondContact, EventKind::LiftOff));
        assert_eq!(touch.t, lift.t);
        assert_eq!(lift.second, Some(FeatureRef::of(Feature::Edge(2), true)));
        assert_eq!(lift.to, FeatureRef::of(Feature::Edge(3), true));
        // At the impact both contacts stick: the object moves with the finger.
        let (_, vf, _) = setup.motion.at(touch.t);
        assert!((touch.state[3] - vf.x).abs() < 1e-12 && (touch.state[4] - vf.y).abs() < 1e-12);
        // From there the block rolls on edge 3 alone, pushing, within the cone.
        let k0 = tr.t.partition_point(|&t| t <= lift.t);
        for k in k0..tr.len() {
            assert_eq!((tr.feature[k], tr.second_feature[k]), (Feature::Edge(3), Feature::None), "sample {k}");
            assert!(tr.normal_force[k] > 0.0 && tr.tangential_force[k].abs() <= 0.4 * tr.normal_force[k] + 1e-12);
            assert!(ellipse_clearance(&sc, &tr, k) >= 1.0 - 1e-9 / 0.007, "sample {k}");
        }
    }

    #[test]
    fn an_accumulation_of_impacts_lands_on_both_contacts() {
        // An ellipse finger with friction 0.4 meeting an L's second inner
        // edge: touch, lift-off, break and regained contact repeat ever
        // faster (found by the random wedge pushes) until the contact that
        // would leave leaves slower than FLUSH_SETTLE_SPEED: both contacts
        // then land and the two-point contact goes on to the duration.
        for sc in [SC, JAM_31] {
            let sc = Scenario::from_json_str(sc).unwrap();
            let setup = Setup::new(&sc).unwrap();
            let tr = simulate(&sc).unwrap();
            assert_eq!(tr.status, 0, "{}", tr.message);
            let seconds: Vec<_> = tr.events.iter().filter(|e| e.kind == EventKind::SecondContact).collect();
            assert!(seconds.len() < 20, "{}", seconds.len());
            // The last touch keeps both contacts (no lift-off at its instant),
            // with both normal velocities zero after it.
            let last = seconds.last().unwrap();
            let k = tr.events.iter().position(|e| std::ptr::eq(e, *last)).unwrap();
            assert!(tr.events.get(k + 1).is_none_or(|e| e.t > last.t), "{:?}", tr.events[k + 1].kind);
            let mut y = [0.0; NSTATE];
            (y[U], y[S]) = (sc.finger.param_from_u(last.u), last.s);
            (y[X], y[Y], y[THETA], y[VX], y[VY], y[OMEGA]) =
                (last.state[0], last.state[1], last.state[2], last.state[3], last.state[4], last.state[5]);
            let (f, sec) = (last.from.feature, last.second.unwrap().feature);
            let (_, vf, _) = setup.motion.at(last.t);
            for c in [setup.primary_geo(f, &y), setup.second_geo(f, sec, &y)] {
                let n = c.fl.outward_normal();
                let vn = n.dot(&(Vec2::new(y[VX], y[VY]) + perp(c.r) * y[OMEGA] - vf));
                assert!(vn.abs() < 1e-12, "normal velocity {vn}");
            }
            // Every impact dissipates (the finger's frame: it is driven).
            let rho2 = setup.rho2();
            for e in tr.events.iter().filter(|e| e.before.is_some()) {
                let (_, vf, _) = setup.motion.at(e.t);
                let b = e.before.unwrap();
                let ke = |vx: f64, vy: f64, w: f64| (vx - vf.x).powi(2) + (vy - vf.y).powi(2) + rho2 * w * w;
                assert!(ke(e.state[3], e.state[4], e.state[5]) <= ke(b[0], b[1], b[2]) * (1.0 + 1e-12), "{}", e.t);
            }
        }
    }

    /// The largest margin to the conditions of two contacts' forces
    /// (normal forces pushing, both inside their cones) that give the
    /// total force `f` and moment `m` (per unit mass, the moment about the
    /// centroid): by brute force over the first contact's normal force
    /// (0 to `lmax`), its tangential force following from the moment and
    /// the second contact's force from the total (independent of the
    /// Delassus matrix and its null direction).
    fn wedge_margin(p: &[Point; 2], f: Vec2, m: f64, mu: f64, lmax: f64) -> f64 {
        let d = p[0].r - p[1].r;
        let margin = |l0: f64| {
            let t0 = (m - cross(p[1].r, f) - l0 * cross(d, p[0].n)) / cross(d, p[0].t);
            let f1 = f - p[0].n * l0 - p[0].t * t0;
            let (l1, t1) = (f1.dot(&p[1].n), f1.dot(&p[1].t));
            l0.min(l1).min(mu * l0 - t0.abs()).min(mu * l1 - t1.abs())
        };
        // A grid, then a ternary search of its best cell (the margin, a
        // minimum of affine functions and their negated absolute values,
        // is concave in the normal force).
        let n = 20_000;
        let best =
            (0..=n).max_by(|&a, &b| margin(lmax * a as f64 / n as f64).total_cmp(&margin(lmax * b as f64 / n as f64)));
        let h = lmax / n as f64;
        let c = lmax * best.unwrap_or(0) as f64 / n as f64;
        let (mut lo, mut hi) = ((c - h).max(0.0), c + h);
        for _ in 0..200 {
            let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if margin(a) < margin(b) {
                lo = a;
            } else {
                hi = b;
            }
        }
        margin(0.5 * (lo + hi)).max(margin(c))
    }

    /// The state at sample `k` (`u` the reading there: the finger's
    /// parameter follows from it).
    fn sample_state(sc: &Scenario, tr: &Trajectory, k: usize) -> [f64; NSTATE] {
        let mut y = [0.0; NSTATE];
        let u = sc.finger.param_from_u(tr.u[k]);
        (y[U], y[S], y[THETA], y[X], y[Y]) = (u, tr.s[k], tr.theta[k], tr.x[k], tr.y[k]);
        (y[VX], y[VY], y[OMEGA]) = (tr.vx[k], tr.vy[k], tr.omega[k]);
        y
    }

    #[test]
    fn wedged_disks_with_finger_friction_one_run_to_their_duration_and_move_with_the_finger() {
        // A disk in a right-angled corner at mu_c = 1: the cones' edges meet
        // along the line through both contacts (singular rows for a sliding
        // force there), and the wedge's null direction lies on both cones.
        for (json, wedge) in [(JAM_14, true), (JAM_71, true)] {
            let sc = Scenario::from_json_str(json).unwrap();
            let setup = Setup::new(&sc).unwrap();
            let tr = simulate(&sc).unwrap();
            assert_eq!(tr.status, 0, "{}", tr.message);
            let m = sc.object.mass.mass;
            let mut n_wedged = 0;
            for k in 0..tr.len() {
                let both = (tr.mode[k], tr.second_mode[k]) == (Mode::Rolling, Mode::Rolling);
                if !both || tr.second_feature[k] == Feature::None || (tr.t[k] - 0.3).abs() < 1e-9 {
                    continue;
                }
                n_wedged += 1;
                let y = sample_state(&sc, &tr, k);
                let (_, vf, af) = setup.motion.at(tr.t[k]);
                // Wedged: the object moves with the finger, without turning.
                assert!((Vec2::new(y[VX], y[VY]) - vf).norm() < 1e-9 && y[OMEGA].abs() < 1e-8, "sample {k}");
                let (f, sec) = (tr.feature[k], tr.second_feature[k]);
                let modes = [ContactMode::Rolling; 2];
                let e = setup.two_point_rates(f, sec, &y, vf, af, modes).unwrap();
                assert!(e.slack >= 0.0);
                assert!((Vec2::new(e.r.dy[VX], e.r.dy[VY]) - af).norm() < 1e-9 && e.r.dy[OMEGA].abs() < 1e-7);
                // The contact forces sum to the finger's acceleration plus
                // the support friction, and lie in both cones.
                let fr = setup.pushers[0].friction_terms(y[THETA], Vec2::new(y[VX], y[VY]), y[OMEGA]);
                let (pts, _, _) = setup.two_points(f, sec, &y, vf, af, fr, modes);
                let total = pts[0].n * e.la + pts[0].t * e.r.tau + pts[1].n * e.lb + pts[1].t * e.tb;
                assert!((total - (af + fr.0)).norm() < 1e-9, "sample {k}: {total:?}");
                let mu = sc.contact_friction;
                assert!(e.la >= 0.0 && e.lb >= 0.0);
                assert!(e.r.tau.abs() <= mu * e.la + 1e-12 && e.tb.abs() <= mu * e.lb + 1e-12);
                assert!((tr.normal_force[k] - e.la * m).abs() < 1e-9 * m);
                assert!((tr.second_normal_force[k] - e.lb * m).abs() < 1e-9 * m);
                assert!((tr.tangential_force[k] - e.r.tau * m).abs() < 1e-9 * m);
                // And some distribution is feasible by brute force too.
                let need = af + fr.0;
                let lmax = 20.0 * need.norm();
                assert!(wedge_margin(&pts, need, setup.rho2() * fr.1, mu, lmax) >= -1e-4 * need.norm());
            }
            assert_eq!(n_wedged > 0, wedge);
        }
    }

    #[test]
    fn the_wedge_ends_where_no_force_within_both_cones_holds() {
        // An ellipse finger (friction 1.0) whose impact at edge 3 sticks
        // both contacts; the finger turns at 0.3 s and the wedge holds
        // until its feasible forces run out (a mode change of both), then
        // both slide and edge 3 lets go.
        let sc = Scenario::from_json_str(JAM_ELLIPSE).unwrap();
        let setup = Setup::new(&sc).unwrap();
        let tr = simulate(&sc).unwrap();
        assert_eq!(tr.status, 0, "{}", tr.message);
        use EventKind::*;
        let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, [ModeChange, ModeChange, SecondContact, ModeChange, ModeChange, LiftOff, End]);
        let touch = &tr.events[2];
        let (_, vf, _) = setup.motion.at(touch.t);
        // The impact sticks both contacts: the object takes the finger's velocity.
        assert!((touch.state[3] - vf.x).abs() < 1e-12 && (touch.state[4] - vf.y).abs() < 1e-12);
        assert!(touch.state[5].abs() < 1e-12);
        let end = &tr.events[3];
        assert_eq!(end.mode, Some(Mode::Sliding));
        let mu = sc.contact_friction;
        let (f, sec) = (Feature::Edge(2), Feature::Edge(3));
        let modes = [ContactMode::Rolling; 2];
        let margin = |y: &[f64; NSTATE], t: f64| {
            let (_, vf, af) = setup.motion.at(t);
            let fr = setup.pushers[0].friction_terms(y[THETA], Vec2::new(y[VX], y[VY]), y[OMEGA]);
            let (pts, _, _) = setup.two_points(f, sec, y, vf, af, fr, modes);
            let need = af + fr.0;
            let e = setup.two_point_rates(f, sec, y, vf, af, modes).unwrap();
            (wedge_margin(&pts, need, setup.rho2() * fr.1, mu, 20.0 * need.norm()) / need.norm(), e.slack)
        };
        // Wedged samples: feasible by brute force, with the interval open.
        let mut n = 0;
        for k in 0..tr.len() {
            if tr.t[k] > touch.t && tr.t[k] < end.t && (tr.t[k] - 0.3).abs() > 1e-9 {
                let (mg, slack) = margin(&sample_state(&sc, &tr, k), tr.t[k]);
                assert!(mg > 0.0 && slack > 0.0, "sample {k}: {mg} {slack}");
                n += 1;
            }
        }
        assert!(n > 20, "{n}");
        // The end is where no force within both cones is left: by brute
        // force, a microsecond before it some sharing holds, one after none.
        let times = [end.t - 1e-6, end.t + 1e-6];
        let near = crate::simulate::simulate_at(&sc, &times).unwrap();
        let (before, _) = margin(&sample_state(&sc, &near, 0), times[0]);
        let (after, _) = margin(&sample_state(&sc, &near, 1), times[1]);
        assert!(before > 0.0 && after < 0.0, "{before} {after}");
        // Afterwards both contacts slide.
        let k = tr.t.partition_point(|&t| t <= end.t);
        assert_eq!((tr.mode[k], tr.second_mode[k]), (Mode::Sliding, Mode::Sliding));
        // Mirror symmetry through the wedge: the same events, x mirrored.
        let mut mj: serde_json::Value = serde_json::from_str(JAM_ELLIPSE).unwrap();
        let v: Vec<[f64; 2]> = serde_json::from_value(mj["object"]["vertices"].clone()).unwrap();
        mj["object"]["vertices"] = json!(v.iter().rev().map(|p| [-p[0], p[1]]).collect::<Vec<_>>());
        mj["finger"]["angle"] = json!(-1.0);
        mj["contact"] =
            json!({"edge": 2, "s": 0.016265776699029125, "u": std::f64::consts::PI + std::f64::consts::FRAC_PI_2});
        mj["finger_velocity"] = json!([-0.00809209501350934, -0.01828983319476526]);
        mj["finger_motion"] = json!([{"duration": 0.3, "acceleration": [0.4835663694659638, -0.7606993928757317]},
                                     {"duration": 0.3, "acceleration": [-0.8, 0.0]}]);
        let b = simulate(&Scenario::from_json_str(&mj.to_string()).unwrap()).unwrap();
        assert_eq!(b.status, 0, "{}", b.message);
        // (mode changes of the two contacts at one instant may come in
        // either order or as one)
        let others = |tr: &Trajectory| -> Vec<(EventKind, f64)> {
            tr.events.iter().filter(|e| e.kind != ModeChange).map(|e| (e.kind, e.t)).collect()
        };
        let (ea, eb) = (others(&tr), others(&b));
        assert_eq!(ea.iter().map(|e| e.0).collect::<Vec<_>>(), eb.iter().map(|e| e.0).collect::<Vec<_>>());
        for (p, q) in ea.iter().zip(&eb) {
            assert!((p.1 - q.1).abs() < 1e-9, "{} {}", p.1, q.1);
        }
        for k in 0..tr.len() {
            assert!((tr.x[k] + b.x[k]).abs() < 1e-9 && (tr.y[k] - b.y[k]).abs() < 1e-9, "sample {k}");
        }
    }

    const SC: &str = r#"{"finger": {"type": "ellipse", "a": 0.012, "b": 0.007209183903922518, "angle": 0.7994909924700546}, "object": {"type": "polygon", "vertices": [[0.0, 0.0], [0.06, 0.0], [0.06, 0.024192360245848338], [0.024192360245848338, 0.024192360245848338], [0.024192360245848338, 0.06], [0.0, 0.06]], "mass": 0.1}, "support_friction": 0.3, "contact": {"edge": 2, "s": -0.017459051880968884, "u": -1.4777546384357514}, "finger_velocity": [0.009601008571155948, -0.017544817879265377], "finger_motion": [{"duration": 0.3, "acceleration": [-0.24601382189222276, -0.8406133283976838]}, {"duration": 0.3, "acceleration": [-0.7816951316917033, 0.1701549913740134]}], "duration": 0.6, "sample_rate": 200, "contact_friction": 0.4}"#;
    // Found by the random wedge pushes (tests/test_handover_invariants.py).
    const JAM_14: &str = r#"{"finger": {"type": "disk", "radius": 0.00607765591287903}, "object": {"type": "polygon", "vertices": [[0.0, 0.0], [0.06, 0.0], [0.06, 0.02], [0.02, 0.02], [0.02, 0.06], [0.0, 0.06]], "mass": 0.1}, "support_friction": 0.0, "contact": {"edge": 2, "s": -0.005077655912879035, "u": -1.570893551133836}, "finger_velocity": [-1.944486775724154e-06, -0.01999999990547428], "finger_motion": [{"duration": 0.3, "acceleration": [-0.6225423364907997, -0.4720255276809854]}, {"duration": 0.3, "acceleration": [-0.773188128200191, 0.20537798910858274]}], "duration": 0.6, "sample_rate": 200, "contact_friction": 1.0}"#;
    const JAM_71: &str = r#"{"finger": {"type": "disk", "radius": 0.008948008320200623}, "object": {"type": "polygon", "vertices": [[0.0, 0.0], [0.06, 0.0], [0.06, 0.024316794671191057], [0.024316794671191057, 0.024316794671191057], [0.024316794671191057, 0.06], [0.0, 0.06]], "mass": 0.1}, "support_friction": 0.0, "contact": {"edge": 2, "s": -0.01091848447165961, "u": -1.5692963267948965}, "finger_velocity": [2.9999988750003627e-05, -0.019999977500004217], "finger_motion": [{"duration": 0.3, "acceleration": [-0.22130480422817111, -0.20033218245552137]}], "duration": 0.3, "sample_rate": 200, "contact_friction": 1.0}"#;
    const JAM_31: &str = r#"{"finger": {"type": "ellipse", "a": 0.012, "b": 0.008290771270891794, "angle": 0.021323491832818127}, "object": {"type": "polygon", "vertices": [[0.0, 0.0], [0.06, 0.0], [0.06, 0.021323491832818127], [0.021323491832818127, 0.021323491832818127], [0.021323491832818127, 0.06], [0.0, 0.06]], "mass": 0.1}, "support_friction": 0.3, "contact": {"edge": 2, "s": -0.011903169669977287, "u": -1.8707963267948964}, "finger_velocity": [-0.0027164987062746953, -0.019814657069422318], "finger_motion": [{"duration": 0.3, "acceleration": [-0.15956098738783184, -0.17999568560249737]}, {"duration": 0.3, "acceleration": [0.6279643896825702, 0.4956417307800032]}], "duration": 0.6, "sample_rate": 200, "contact_friction": 0.4}"#;
    const JAM_ELLIPSE: &str = r#"{"finger": {"type": "ellipse", "a": 0.012, "b": 0.0078125, "angle": 1.0}, "object": {"type": "polygon", "vertices": [[0.0, 0.0], [0.06, 0.0], [0.06, 0.0234375], [0.0234375, 0.0234375], [0.0234375, 0.06], [0.0, 0.06]], "mass": 0.1}, "support_friction": 0.3, "contact_friction": 1.0, "contact": {"edge": 2, "s": -0.016265776699029125, "u": -1.5707963267948966}, "finger_velocity": [0.00809209501350934, -0.01828983319476526], "finger_motion": [{"duration": 0.3, "acceleration": [-0.4835663694659638, -0.7606993928757317]}, {"duration": 0.3, "acceleration": [0.8, 0.0]}], "duration": 0.6, "sample_rate": 200}"#;
}
