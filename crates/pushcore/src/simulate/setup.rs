//! What a push is set up with once: the polygon's geometry, the dynamics of
//! every feature, the initial state, and the gaps, poses and touches that
//! the events are built from.

use super::*;

/// The polygon's geometry (all empty for an ellipse): centroid-frame
/// vertices, outward edge normals, convexity, and for a non-convex polygon
/// the edges that can touch a disk or ellipse finger other than through
/// the contact's own corners.
pub(super) struct Geometry {
    pub(super) vertices: Vec<Vec2>,
    /// Outward unit normal of each edge (body frame).
    pub(super) normals: Vec<Vec2>,
    pub(super) convex: bool,
    /// Per contact edge: the other edges that can touch (non-convex only).
    pub(super) others: Vec<Vec<usize>>,
    /// Per corner: the edges not adjacent to it (non-convex only).
    pub(super) vertex_others: Vec<Vec<usize>>,
}

impl Geometry {
    pub(super) fn of(sc: &Scenario) -> Self {
        match &sc.object.shape {
            ObjectShape::Polygon(p) => {
                let n = p.vertices.len();
                let line = matches!(sc.finger, Finger::Line { .. });
                let nonconvex = !p.is_convex && !line;
                // Edges next to the contact edge at a convex vertex can only
                // reach the finger through that vertex (a vertex event), so
                // skip them.
                let others = (0..n)
                    .map(|edge| {
                        if !nonconvex {
                            return Vec::new();
                        }
                        (0..n)
                            .filter(|&j| {
                                j != edge
                                    && !(j == (edge + n - 1) % n && p.convex_vertex[edge])
                                    && !(j == (edge + 1) % n && p.convex_vertex[(edge + 1) % n])
                            })
                            .collect()
                    })
                    .collect();
                let vertex_others = (0..n)
                    .map(|k| {
                        if !nonconvex {
                            return Vec::new();
                        }
                        (0..n).filter(|&j| j != k && j != (k + n - 1) % n).collect()
                    })
                    .collect();
                Geometry {
                    vertices: p.vertices.clone(),
                    normals: p.edges.iter().map(|e| Vec2::new(e.e.y, -e.e.x)).collect(),
                    convex: p.is_convex,
                    others,
                    vertex_others,
                }
            }
            ObjectShape::Ellipse { .. } => Geometry {
                vertices: Vec::new(),
                normals: Vec::new(),
                convex: true,
                others: vec![Vec::new()],
                vertex_others: Vec::new(),
            },
        }
    }
}

/// Corners this close to a line through two others (relative to the
/// object's radius) lie on it: 1e-12 is roundoff in the vertices'
/// coordinates, far below any real step in an outline.
pub(super) const COLLINEAR_TOL: f64 = 1e-12;

/// What the push is set up with once: the dynamics of every feature, the
/// finger's motion, the initial state and feature, the polygon's geometry.
pub(super) struct Setup<'a> {
    pub(super) sc: &'a Scenario,
    /// One pusher per object feature (edge, or the ellipse's boundary).
    pub(super) pushers: Vec<Pusher<'a>>,
    pub(super) motion: FingerMotion,
    pub(super) y0: [f64; NSTATE],
    pub(super) feature0: Feature,
    /// A two-point start's second contact (a line finger on the extremes
    /// of three or more corners on its line, or on two corners of no edge).
    pub(super) second0: Option<Feature>,
    pub(super) geo: Geometry,
    /// Each feature's parameter range (`None`: unbounded, an ellipse).
    pub(super) ranges: Vec<Option<(f64, f64)>>,
    pub(super) radius: f64,
    pub(super) polygon: bool,
}

impl<'a> Setup<'a> {
    pub(super) fn new(sc: &'a Scenario) -> Result<Self> {
        let fast = sc.dynamics == DynamicsPath::Auto;
        let n = sc.object.n_features();
        let mut pushers = Vec::with_capacity(n);
        for i in 0..n {
            pushers.push(
                Pusher::new(&sc.finger, &sc.object, i, sc.support_friction, sc.gravity, fast)?
                    .with_contact_friction(sc.contact_friction)?,
            );
        }
        let motion = FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
        let ranges = pushers.iter().map(|p| p.feature.range()).collect();
        let mut setup = Setup {
            sc,
            pushers,
            motion,
            y0: [0.0; NSTATE],
            feature0: Feature::Edge(sc.contact.edge),
            second0: None,
            geo: Geometry::of(sc),
            ranges,
            radius: sc.object.radius(),
            polygon: matches!(sc.object.shape, ObjectShape::Polygon(_)),
        };
        let (y0, f0) = setup.initial()?;
        let (y0, f0, second0) = setup.line_start(y0, f0);
        setup.y0 = y0;
        setup.feature0 = f0;
        setup.second0 = second0;
        setup.check_clear_at_start()?;
        Ok(setup)
    }

    pub(super) fn is_line(&self) -> bool {
        matches!(self.sc.finger, Finger::Line { .. })
    }

    pub(super) fn mu_c(&self) -> f64 {
        self.sc.contact_friction
    }

    pub(super) fn rho2(&self) -> f64 {
        self.pushers[0].rho2()
    }

    /// The initial state and feature from the scenario's `contact`.
    pub(super) fn initial(&self) -> Result<([f64; NSTATE], Feature)> {
        let sc = self.sc;
        let (omega, v_t) = sc.object_velocity.unwrap_or((0.0, 0.0));
        let (finger_pos, finger_vel, _) = self.motion.at(0.0);
        match sc.contact.start {
            StartFeature::Edge => {
                let start = ContactStart {
                    edge: sc.contact.edge,
                    s: sc.contact.s,
                    u: sc.contact.u,
                    omega,
                    v_t,
                    finger_pos,
                    finger_vel,
                };
                Ok((initial_state(&sc.finger, &sc.object, &start)?, Feature::Edge(sc.contact.edge)))
            }
            StartFeature::Vertex { vertex: k, theta } => {
                let up = sc.finger.param_from_u(sc.contact.u);
                let fl = sc.finger.local(up);
                let rb = rotate(theta, self.geo.vertices[k]);
                let pos = finger_pos + fl.p - rb;
                let y = start_state(&fl, up, 0.0, theta, pos, rb, omega, v_t, finger_vel);
                // The finger's normal must lie in the corner's cone of normals
                // (else an adjacent edge would cut into the finger).
                if !self.is_line() {
                    let (a, b) = self.cone_sides(&y, k);
                    if a < 0.0 || b < 0.0 {
                        return Err(Error::invalid(
                            "contact.theta",
                            format!(
                                "puts an edge next to corner {k} inside the finger: the finger's normal at u \
                                 must lie between the normals of the corner's two edges"
                            ),
                        ));
                    }
                }
                Ok((y, Feature::Vertex(k)))
            }
            StartFeature::Flush => {
                let i = sc.contact.edge;
                let n = self.geo.vertices.len();
                let e = (self.geo.vertices[(i + 1) % n] - self.geo.vertices[i]).normalize();
                let up = sc.contact.u;
                let fl = sc.finger.local(up);
                let theta = wrap_angle(contact_orientation(fl.d1, e));
                let mid = (self.geo.vertices[i] + self.geo.vertices[(i + 1) % n]) * 0.5;
                let pos = finger_pos + fl.p - rotate(theta, mid);
                let rb = rotate(theta, self.geo.vertices[i]);
                // The state's u is the finger coordinate of the edge's first corner.
                let ua = fl.d1.dot(&(pos + rb - finger_pos));
                let y = start_state(&sc.finger.local(ua), ua, 0.0, theta, pos, rb, omega, v_t, finger_vel);
                Ok((y, Feature::Flush(i)))
            }
        }
    }

    /// No part of the object other than the contact's may overlap or touch
    /// the finger at the start.
    pub(super) fn check_clear_at_start(&self) -> Result<()> {
        let (pf, _, _) = self.motion.at(0.0);
        let y = &self.y0;
        if let (Feature::Vertex(a), Some(Feature::Vertex(b)), &Finger::Line { normal }) =
            (self.feature0, self.second0, &self.sc.finger)
        {
            // A two-point start on a line finger: every corner off the
            // contact's line must lie above it.
            let pos = Vec2::new(y[X], y[Y]) - pf;
            let field = if self.sc.contact.start == StartFeature::Flush { "contact" } else { "contact.theta" };
            let below = (0..self.geo.vertices.len()).find(|&w| {
                w != a
                    && w != b
                    && !self.on_contact_line(a, b, w)
                    && normal.dot(&(pos + self.vertex_world(y, w))) <= 0.0
            });
            return match below {
                Some(j) => Err(Error::invalid(
                    field,
                    format!("the object overlaps or touches the finger away from the contact (at edge or corner {j})"),
                )),
                None => Ok(()),
            };
        }
        let bad = match self.feature0 {
            Feature::Edge(i) if !self.geo.others.is_empty() && !self.geo.others[i].is_empty() => {
                if let Some(j) = self.overlapping_edge(y, pf, &self.geo.others[i]) {
                    return Err(Error::invalid(
                        "contact",
                        format!("the object overlaps or touches the finger away from the contact (edge {j})"),
                    ));
                }
                None
            }
            Feature::Vertex(k) => {
                if self.is_line() {
                    let (g, j) = self.line_vertex_gap(y, pf, k);
                    (g <= 0.0).then_some(("contact.theta", j))
                } else {
                    self.overlapping_edge(y, pf, &self.geo.vertex_others[k]).map(|j| ("contact.theta", j))
                }
            }
            Feature::Flush(i) if !self.geo.convex => {
                let (g, j) = self.flush_other_gap(y, pf, i);
                (g <= 0.0).then_some(("contact", j))
            }
            _ => None,
        };
        match bad {
            Some((field, j)) => Err(Error::invalid(
                field,
                format!("the object overlaps or touches the finger away from the contact (at edge or corner {j})"),
            )),
            None => Ok(()),
        }
    }

    pub(super) fn vertex_world(&self, y: &[f64; NSTATE], k: usize) -> Vec2 {
        rotate(y[THETA], self.geo.vertices[k % self.geo.vertices.len()])
    }

    /// The feature's rates (the one formulation: the edge contact through
    /// the boundary trait, corners and flush edges through their point
    /// contacts, none through support friction alone).
    pub(super) fn eval(&self, f: Feature, y: &[f64; NSTATE], vf: Vec2, af: Vec2, mode: ContactMode) -> Result<Eval> {
        match f {
            Feature::Edge(i) => {
                let r = self.pushers[i].rates(y, vf, af, mode)?;
                Ok(Eval { r, la: r.lambda, lb: 0.0, tb: 0.0, lc: 0.0, slack: f64::INFINITY })
            }
            Feature::Vertex(_) | Feature::Flush(_) => self.point_rates(f, y, vf, af, mode),
            Feature::None => {
                let p = &self.pushers[0];
                let (v, w) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
                let (f1, f2) = if at_rest(y) { (Vec2::zeros(), 0.0) } else { p.friction_terms(y[THETA], v, w) };
                let mut dy = [0.0; NSTATE];
                (dy[THETA], dy[X], dy[Y]) = (w, v.x, v.y);
                (dy[OMEGA], dy[VX], dy[VY]) = (-f2, -f1.x, -f1.y);
                Ok(Eval {
                    r: Rates { dy, lambda: 0.0, tau: 0.0 },
                    la: 0.0,
                    lb: 0.0,
                    tb: 0.0,
                    lc: 0.0,
                    slack: f64::INFINITY,
                })
            }
        }
    }

    /// The point contacts of a corner or a flush edge at `y`, with their
    /// rows' right-hand sides for the friction terms `(f1, f2)`, and the
    /// state's `u_dot`.
    pub(super) fn points(
        &self,
        f: Feature,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        mode: ContactMode,
        (f1, f2): (Vec2, f64),
    ) -> ([Point; 2], usize, f64) {
        let fl = self.sc.finger.local(y[U]);
        let a1n = fl.d1.norm();
        let t = fl.d1 / a1n;
        let n = Vec2::new(fl.d1.y, -fl.d1.x) / a1n;
        let (v, omega) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
        let (k0, count) = match f {
            Feature::Vertex(k) => (k, 1),
            Feature::Flush(i) => (i, 2),
            _ => (0, 0),
        };
        let mut pts = [Point { r: Vec2::zeros(), n, t, law: mode, bn: 0.0, bt: 0.0 }; 2];
        let mut udot = 0.0;
        for (j, p) in pts.iter_mut().enumerate().take(count) {
            let r = self.vertex_world(y, k0 + j);
            let w = v + perp(r) * omega - vf;
            let ud = t.dot(&w) / a1n;
            if j == 0 {
                udot = ud;
            }
            // n . w_dot = n . alpha'' u_dot^2 with w_dot = v_dot + omega_dot
            // perp(r) - omega^2 r - a_F; rolling: t . w_dot = 0.
            let cn = n.dot(&fl.d2) * ud * ud + omega * omega * n.dot(&r) + n.dot(&af);
            let ct = omega * omega * t.dot(&r) + t.dot(&af);
            p.r = r;
            p.bn = cn + n.dot(&f1) + n.dot(&perp(r)) * f2;
            p.bt = ct + t.dot(&f1) + t.dot(&perp(r)) * f2;
        }
        // Flush: one tangential row (a force along the line has the same
        // moment wherever on the line it acts).
        if count == 2 && mode == ContactMode::Rolling {
            pts[1].law = ContactMode::Frictionless;
        }
        (pts, count, udot)
    }

    /// The support friction `(force, moment)` to evaluate the rates at `y`
    /// with (`dyn_with` the rates given a friction): at rest or creeping the
    /// one of the fixed point [`initial_motion::rest_friction`] finds (none
    /// if the object stays put), otherwise the one of the object's velocity.
    #[inline]
    pub(super) fn support_friction(
        &self,
        y: &[f64; NSTATE],
        dyn_with: &impl Fn((Vec2, f64)) -> Result<Eval>,
    ) -> Result<initial_motion::Rest> {
        let p = &self.pushers[0];
        let th = y[THETA];
        let (v, w) = (Vec2::new(y[VX], y[VY]), y[OMEGA]);
        if !initial_motion::may_creep(v, w, self.radius, self.sc.support_friction > 0.0) {
            return Ok(initial_motion::Rest::Moving);
        }
        initial_motion::rest_friction(
            self.radius,
            v,
            w,
            |v, w| p.friction_terms(th, v, w),
            |fr| dyn_with(fr).map(|e| e.r),
        )
    }

    /// The friction terms of [`Setup::support_friction`]'s answer (zero for
    /// an object that stays put).
    pub(super) fn friction_of(&self, y: &[f64; NSTATE], rest: initial_motion::Rest) -> (Vec2, f64) {
        match rest {
            initial_motion::Rest::Moving => self.pushers[0].friction_terms(y[THETA], Vec2::new(y[VX], y[VY]), y[OMEGA]),
            initial_motion::Rest::Friction(fr) => fr,
            initial_motion::Rest::Stays => (Vec2::zeros(), 0.0),
        }
    }

    pub(super) fn point_rates(
        &self,
        f: Feature,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
        mode: ContactMode,
    ) -> Result<Eval> {
        let (rho2, mu_c) = (self.rho2(), self.mu_c());
        let dyn_with = |fr: (Vec2, f64)| -> Result<Eval> {
            let (pts, count, udot) = self.points(f, y, vf, af, mode, fr);
            let sol = points::solve(&pts[..count], rho2, mu_c)?;
            let vdot = sol.force - fr.0;
            let wdot = sol.moment - fr.1;
            let mut dy = [0.0; NSTATE];
            (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (udot, 0.0, y[OMEGA], y[VX], y[VY]);
            (dy[OMEGA], dy[VX], dy[VY]) = (wdot, vdot.x, vdot.y);
            let lambda = sol.lambda[0] + sol.lambda[1];
            Ok(Eval {
                r: Rates { dy, lambda, tau: sol.tau[0] + sol.tau[1] },
                la: sol.lambda[0],
                lb: sol.lambda[1],
                tb: 0.0,
                lc: 0.0,
                slack: f64::INFINITY,
            })
        };
        let rest = self.support_friction(y, &dyn_with)?;
        let mut e = dyn_with(self.friction_of(y, rest))?;
        if rest == initial_motion::Rest::Stays {
            (e.r.dy[VX], e.r.dy[VY], e.r.dy[OMEGA]) = (0.0, 0.0, 0.0);
            let l = if vf == Vec2::zeros() && af == Vec2::zeros() { 0.0 } else { initial_motion::NO_PUSH };
            (e.r.lambda, e.r.tau, e.la, e.lb) = (l, 0.0, l, if matches!(f, Feature::Flush(_)) { l } else { 0.0 });
        }
        if e.r.dy.iter().all(|x| x.is_finite()) && e.r.lambda.is_finite() && e.r.tau.is_finite() {
            Ok(e)
        } else {
            Err(Error::Numerical(format!("non-finite state derivative at state {y:?}")))
        }
    }

    /// Slip `t . w` at the feature (the first corner of a flush edge).
    pub(super) fn slip(&self, f: Feature, y: &[f64; NSTATE], _pf: Vec2, vf: Vec2) -> f64 {
        match f {
            Feature::Edge(i) => self.pushers[i].slip(y, vf),
            Feature::Vertex(k) | Feature::Flush(k) => {
                let fl = self.sc.finger.local(y[U]);
                let r = self.vertex_world(y, k);
                let w = Vec2::new(y[VX], y[VY]) + perp(r) * y[OMEGA] - vf;
                fl.d1.dot(&w) / fl.d1.norm()
            }
            Feature::None => 0.0,
        }
    }

    /// The two sides of corner `k`'s cone of normals: the object's outward
    /// normal at the contact (`-n`, body frame) turned from the previous
    /// edge's normal, and to the next edge's (both > 0 inside the cone).
    pub(super) fn cone_sides(&self, y: &[f64; NSTATE], k: usize) -> (f64, f64) {
        let nv = self.geo.normals.len();
        let fl = self.sc.finger.local(y[U]);
        let m = rotate(-y[THETA], -fl.outward_normal());
        (cross(self.geo.normals[(k + nv - 1) % nv], m), cross(m, self.geo.normals[k]))
    }

    /// The size that the clearances of a second part are measured against:
    /// a disk's radius (its clearance in metres), 1 for an ellipse (its
    /// unit-disk frame), the object's size for a line (metres).
    pub(super) fn clearance_unit(&self) -> f64 {
        match self.sc.finger {
            Finger::Disk { radius } => radius,
            Finger::Ellipse { .. } => 1.0,
            Finger::Line { .. } => self.radius,
        }
    }

    /// A line finger on corner `k`: the smallest height above the line of
    /// the other corners, and the corner attaining it.
    pub(super) fn line_vertex_gap(&self, y: &[f64; NSTATE], pf: Vec2, k: usize) -> (f64, usize) {
        let Finger::Line { normal } = self.sc.finger else { return (f64::INFINITY, 0) };
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let mut best = (f64::INFINITY, 0);
        for j in 0..self.geo.vertices.len() {
            if j == k {
                continue;
            }
            let g = normal.dot(&(pos + self.vertex_world(y, j)));
            if g < best.0 {
                best = (g, j);
            }
        }
        best
    }

    /// The corners on the body-frame line through corners `k` and `j` (a
    /// line finger touching both touches all of them), ordered along the
    /// line's direction that has the object on its left (as a CCW edge's).
    pub(super) fn line_group(&self, k: usize, j: usize) -> Vec<usize> {
        let v = &self.geo.vertices;
        let mut d = (v[j] - v[k]).normalize();
        if cross(d, -v[k]) < 0.0 {
            d = -d;
        }
        let tol = COLLINEAR_TOL * self.radius;
        let mut g: Vec<(f64, usize)> = (0..v.len())
            .filter(|&w| w == k || w == j || cross(d, v[w] - v[k]).abs() <= tol)
            .map(|w| (d.dot(&(v[w] - v[k])), w))
            .collect();
        g.sort_by(|a, b| a.0.total_cmp(&b.0));
        g.into_iter().map(|(_, w)| w).collect()
    }

    /// A line finger on corner `k` whose line carries corner `j` too: with
    /// three or more corners on that line, the contact is the two-point
    /// contact of the extreme two (the finger's forces on all of them are
    /// equivalent to non-negative forces at those two, and the rest touch
    /// with no force of their own): the primary (`k` if it is an extreme,
    /// else the extreme nearer `k`) and the second. `None` with two corners.
    pub(super) fn line_extremes(&self, k: usize, j: usize) -> Option<(usize, usize)> {
        let g = self.line_group(k, j);
        let (a, b) = (*g.first()?, *g.last()?);
        if g.len() <= 2 {
            return None;
        }
        let v = &self.geo.vertices;
        Some(if k == b || (k != a && (v[b] - v[k]).norm() < (v[a] - v[k]).norm()) { (b, a) } else { (a, b) })
    }

    /// A line finger's corner `k` (at `y[U]`) with corners `a` and `b` on
    /// the line too (three or more corners, `a` the primary): the
    /// orientation exactly the line's, the position keeping corner `k` where
    /// it touches, `u` at corner `a`.
    pub(super) fn line_landing(&self, y: &[f64; NSTATE], pf: Vec2, k: usize, (a, b): (usize, usize)) -> [f64; NSTATE] {
        let v = &self.geo.vertices;
        let mut d = (v[b] - v[a]).normalize();
        if cross(d, -v[a]) < 0.0 {
            d = -d;
        }
        let mut z = *y;
        let fl = self.sc.finger.local(y[U]);
        z[THETA] = y[THETA] + wrap_angle(contact_orientation(fl.d1, d) - y[THETA]);
        let pos = pf + fl.p - self.vertex_world(&z, k);
        (z[X], z[Y]) = (pos.x, pos.y);
        z[U] += fl.d1.dot(&(self.vertex_world(&z, a) - self.vertex_world(&z, k)));
        z
    }

    /// A line finger's start on corner `k` or flush on an edge (`f`, the
    /// state `y`), when other corners touch the line too (a corner start
    /// turned so that they do, or an edge whose line carries other
    /// corners): the flush contact of the edge that the touching corners'
    /// extremes bound, or the two-point contact of those extremes. The
    /// state, the feature and the second contact.
    pub(super) fn line_start(&self, y: [f64; NSTATE], f: Feature) -> ([f64; NSTATE], Feature, Option<Feature>) {
        let (&Finger::Line { normal }, true) = (&self.sc.finger, self.polygon) else { return (y, f, None) };
        let (pf, _, _) = self.motion.at(0.0);
        let n = self.geo.vertices.len();
        let (k, j) = match f {
            Feature::Flush(i) => (i, (i + 1) % n),
            Feature::Vertex(k) => {
                let pos = Vec2::new(y[X], y[Y]) - pf;
                let tol = COLLINEAR_TOL * self.radius;
                let touching = (0..n).find(|&w| w != k && normal.dot(&(pos + self.vertex_world(&y, w))).abs() <= tol);
                match touching {
                    Some(j) => (k, j),
                    None => return (y, f, None),
                }
            }
            _ => return (y, f, None),
        };
        let g = self.line_group(k, j);
        let (a, b) = (g[0], g[g.len() - 1]);
        match f {
            // An edge's own two corners: flush as given.
            Feature::Flush(_) if g.len() == 2 => return (y, f, None),
            // A corner start with its edge's other corner touching: flush.
            _ if g.len() == 2 && (a + 1) % n == b => {
                return (self.flush_landing(&y, pf, k, a), Feature::Flush(a), None)
            }
            _ => {}
        }
        // The named corner stays the primary if it is an extreme.
        let ends = if matches!(f, Feature::Vertex(_)) && k == b { (b, a) } else { (a, b) };
        (self.line_landing(&y, pf, k, ends), Feature::Vertex(ends.0), Some(Feature::Vertex(ends.1)))
    }

    /// Whether corner `w` lies on a line finger's two-point contact of
    /// corners `a` and `b`: on their body-frame line, between them or at
    /// either (such a corner touches and carries no force of its own).
    pub(super) fn on_contact_line(&self, a: usize, b: usize, w: usize) -> bool {
        let v = &self.geo.vertices;
        let e = v[b] - v[a];
        let len = e.norm();
        let tol = COLLINEAR_TOL * self.radius;
        let p = v[w] - v[a];
        let along = e.dot(&p) / len;
        cross(e, p).abs() <= tol * len && along >= -tol && along <= len + tol
    }

    /// A line finger's corner `k` (at `y[U]`) landing flush on edge `i`
    /// (`k` one of its ends): the orientation exactly the line's, the
    /// position keeping corner `k` where it touches, `u` at corner `i`.
    pub(super) fn flush_landing(&self, y: &[f64; NSTATE], pf: Vec2, k: usize, i: usize) -> [f64; NSTATE] {
        let nv = self.geo.vertices.len();
        let mut z = *y;
        let fl = self.sc.finger.local(y[U]);
        let e = (self.geo.vertices[(i + 1) % nv] - self.geo.vertices[i]).normalize();
        z[THETA] = y[THETA] + wrap_angle(contact_orientation(fl.d1, e) - y[THETA]);
        let pos = pf + fl.p - self.vertex_world(&z, k);
        (z[X], z[Y]) = (pos.x, pos.y);
        if i != k {
            z[U] += fl.d1.dot(&(self.vertex_world(&z, i) - self.vertex_world(&z, k)));
        }
        z
    }

    /// A line finger flush on edge `i`: the smallest height of the corners
    /// off the edge (a non-convex polygon's other corners can land).
    pub(super) fn flush_other_gap(&self, y: &[f64; NSTATE], pf: Vec2, i: usize) -> (f64, usize) {
        let Finger::Line { normal } = self.sc.finger else { return (f64::INFINITY, 0) };
        let n = self.geo.vertices.len();
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let mut best = (f64::INFINITY, 0);
        for j in 0..n {
            if j == i || j == (i + 1) % n {
                continue;
            }
            let g = normal.dot(&(pos + self.vertex_world(y, j)));
            if g < best.0 {
                best = (g, j);
            }
        }
        best
    }

    /// The signed gap between the free object and the finger (in the
    /// finger's normalised frame for a disk or ellipse finger: it vanishes
    /// exactly at touching), with the touch it would make.
    pub(super) fn free_gap(&self, y: &[f64; NSTATE], pf: Vec2) -> (f64, Touch) {
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let th = y[THETA];
        match (&self.sc.object.shape, &self.sc.finger) {
            (ObjectShape::Polygon(_), Finger::Line { normal }) => {
                let mut best = (f64::INFINITY, Touch::Vertex(0));
                for j in 0..self.geo.vertices.len() {
                    let g = normal.dot(&(pos + self.vertex_world(y, j)));
                    if g < best.0 {
                        best = (g, Touch::Vertex(j));
                    }
                }
                best
            }
            (ObjectShape::Polygon(_), _) => self.outline_touch(y, pf),
            (ObjectShape::Ellipse { a, b }, Finger::Line { normal }) => {
                let d = rotate(-th, -normal);
                let h = (a * a * d.x * d.x + b * b * d.y * d.y).sqrt();
                (normal.dot(&pos) - h, Touch::Edge(0))
            }
            (ObjectShape::Ellipse { a, b }, f) => {
                // The object's boundary pos + R(th) (a cos s, b sin s) in the
                // finger's normalised frame: c + L e(s).
                let c = f.to_unit(pos);
                let l0 = f.to_unit(rotate(th, Vec2::new(*a, 0.0))) - f.to_unit(Vec2::zeros());
                let l1 = f.to_unit(rotate(th, Vec2::new(0.0, *b))) - f.to_unit(Vec2::zeros());
                let (dist, _) = nearest_on_ellipse(c, l0, l1);
                (dist - 1.0, Touch::Edge(0))
            }
        }
    }

    /// The contact state on touching `touch` (from the free gap): the
    /// feature and the state's `u` and `s`.
    pub(super) fn touch_state(&self, y: &[f64; NSTATE], pf: Vec2, touch: Touch) -> (Feature, f64, f64) {
        let pos = Vec2::new(y[X], y[Y]) - pf;
        let th = y[THETA];
        let f = &self.sc.finger;
        match (touch, &self.sc.object.shape) {
            (Touch::Vertex(k), _) => {
                let p = pos + self.vertex_world(y, k);
                (Feature::Vertex(k), f.param_at_point(p), 0.0)
            }
            (Touch::Edge(j), ObjectShape::Polygon(_)) => {
                // The finger's outward normal at the contact is the edge's
                // inward normal.
                let nw = -rotate(th, self.geo.normals[j]);
                let u = f.param_with_normal(nw);
                let q = rotate(-th, f.local(u).p - pos);
                let e = self.pushers[j].feature.local(0.0).d1;
                (Feature::Edge(j), u, e.dot(&q))
            }
            (Touch::Edge(_), ObjectShape::Ellipse { a, b }) => {
                let s = match f {
                    Finger::Line { normal } => {
                        let m = rotate(-th, -normal);
                        (b * m.y).atan2(a * m.x)
                    }
                    _ => {
                        let c = f.to_unit(pos);
                        let l0 = f.to_unit(rotate(th, Vec2::new(*a, 0.0))) - f.to_unit(Vec2::zeros());
                        let l1 = f.to_unit(rotate(th, Vec2::new(0.0, *b))) - f.to_unit(Vec2::zeros());
                        nearest_on_ellipse(c, l0, l1).1
                    }
                };
                let bl = self.pushers[0].feature.local(s);
                let p = pos + rotate(th, bl.p);
                (Feature::Edge(0), f.param_at_point(p), s)
            }
        }
    }

    /// The world offset (from the centroid) of the contact point and the
    /// finger's normal and tangent there, for each contact of `f`.
    pub(super) fn contact_points(&self, f: Feature, y: &[f64; NSTATE]) -> ([Point; 2], usize) {
        let fl = self.sc.finger.local(y[U]);
        let a1n = fl.d1.norm();
        let (t, n) = (fl.d1 / a1n, Vec2::new(fl.d1.y, -fl.d1.x) / a1n);
        let mk = |r: Vec2| Point { r, n, t, law: ContactMode::Frictionless, bn: 0.0, bt: 0.0 };
        match f {
            Feature::Edge(i) => ([mk(rotate(y[THETA], self.pushers[i].feature.local(y[S]).p)), mk(Vec2::zeros())], 1),
            Feature::Vertex(k) => ([mk(self.vertex_world(y, k)), mk(Vec2::zeros())], 1),
            Feature::Flush(i) => ([mk(self.vertex_world(y, i)), mk(self.vertex_world(y, i + 1))], 2),
            Feature::None => ([mk(Vec2::zeros()); 2], 0),
        }
    }

    /// The object's pose that the contact implies (the reported one), and
    /// its drift from the integrated pose.
    pub(super) fn pose(&self, f: Feature, y: &[f64; NSTATE], pf: Vec2) -> (Vec2, f64, f64) {
        let ipos = Vec2::new(y[X], y[Y]);
        let (pos, th) = match f {
            Feature::Edge(i) => {
                // The pose implied by the contact (eq 6 and the coincidence
                // of the contact points), on the integrated orientation's
                // branch.
                let fl = self.sc.finger.local(y[U]);
                let bl = self.pushers[i].feature.local(y[S]);
                let th = y[THETA] + wrap_angle(contact_orientation(fl.d1, bl.d1) - y[THETA]);
                (pf + fl.p - rotate(th, bl.p), th)
            }
            Feature::Vertex(k) | Feature::Flush(k) => {
                let fl = self.sc.finger.local(y[U]);
                (pf + fl.p - self.vertex_world(y, k), y[THETA])
            }
            Feature::None => (ipos, y[THETA]),
        };
        let drift = ((th - y[THETA]).abs() * self.radius).max((pos - ipos).norm());
        (pos, th, drift)
    }

    /// The contract's `u` at the feature (the centre of pressure when
    /// flush, NaN off contact).
    pub(super) fn sensor_u(&self, f: Feature, y: &[f64; NSTATE], ev: Option<&Eval>) -> f64 {
        match f {
            Feature::None => f64::NAN,
            Feature::Flush(i) => {
                let n = self.geo.vertices.len();
                let fl = self.sc.finger.local(y[U]);
                let ub = y[U] + fl.d1.dot(&(self.vertex_world(y, (i + 1) % n) - self.vertex_world(y, i)));
                match ev {
                    Some(e) if e.la + e.lb > 0.0 && e.la >= 0.0 && e.lb >= 0.0 => {
                        (e.la * y[U] + e.lb * ub) / (e.la + e.lb)
                    }
                    _ => 0.5 * (y[U] + ub),
                }
            }
            _ => self.sc.finger.sensor_u(y[U]),
        }
    }

    pub(super) fn event(
        &self,
        kind: EventKind,
        t: f64,
        y: &[f64; NSTATE],
        pf: Vec2,
        from: Feature,
        to: Feature,
    ) -> Event {
        let (pos, th, _) = self.pose(to, y, pf);
        Event {
            t,
            kind,
            edge: match from {
                Feature::Edge(i) | Feature::Flush(i) if self.polygon => Some(i),
                _ => None,
            },
            feature: None,
            u: self.sensor_u(from, y, None),
            s: if matches!(from, Feature::Edge(_)) { y[S] } else { f64::NAN },
            mode: None,
            from: FeatureRef::of(from, self.polygon),
            to: FeatureRef::of(to, self.polygon),
            state: [pos.x, pos.y, th, y[VX], y[VY], y[OMEGA]],
            before: None,
            impulse: None,
            second: None,
        }
    }
}

/// What a free object touches first: a polygon corner, or an edge (the
/// ellipse's boundary for an ellipse object).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Touch {
    Vertex(usize),
    Edge(usize),
}

/// The state for a contact at the finger parameter `up` (local `fl`) and
/// object parameter `s`, the object at `theta`, `pos`, its contact point at
/// world offset `rb`; the normal velocity is the finger's (contact kept).
#[allow(clippy::too_many_arguments)]
pub(super) fn start_state(
    fl: &crate::geometry::Local,
    up: f64,
    s: f64,
    theta: f64,
    pos: Vec2,
    rb: Vec2,
    omega: f64,
    v_t: f64,
    finger_vel: Vec2,
) -> [f64; NSTATE] {
    let t = fl.d1.normalize();
    let n = fl.outward_normal();
    let v_n = n.dot(&finger_vel) - omega * n.dot(&perp(rb));
    let v = t * v_t + n * v_n;
    [up, s, theta, pos.x, pos.y, omega, v.x, v.y]
}

/// Distance from the origin to the ellipse `c + l0 cos s + l1 sin s` and
/// the parameter `s` of the nearest point: a scan, then Newton's method on
/// the squared distance.
pub(super) fn nearest_on_ellipse(c: Vec2, l0: Vec2, l1: Vec2) -> (f64, f64) {
    let p = |s: f64| {
        let (sn, cs) = s.sin_cos();
        c + l0 * cs + l1 * sn
    };
    const SCAN: usize = 32;
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..SCAN {
        let s = 2.0 * std::f64::consts::PI * i as f64 / SCAN as f64;
        let d = p(s).norm_squared();
        if d < best.0 {
            best = (d, s);
        }
    }
    let mut s = best.1;
    let step = 2.0 * std::f64::consts::PI / SCAN as f64;
    for _ in 0..50 {
        let (sn, cs) = s.sin_cos();
        let q = c + l0 * cs + l1 * sn;
        let d1 = l1 * cs - l0 * sn;
        let d2 = -(l0 * cs + l1 * sn);
        let g = q.dot(&d1);
        let h = d1.norm_squared() + q.dot(&d2);
        let ds = if h > 0.0 { (-g / h).clamp(-step, step) } else { -g.signum() * step * 0.5 };
        s += ds;
        if ds.abs() < 1e-15 {
            break;
        }
    }
    (p(s).norm(), s)
}
