//! Three-point contact of a curved finger: a non-convex object touching a
//! disk or ellipse finger at three places (the primary contact, the second
//! and the third, each an edge interior or a corner), all three gap
//! constraints active with unilateral normal forces.
//!
//! Without finger friction the three rows of
//! [`Setup::contact_row`] (per unit mass, the second's and the third's
//! gaps held by the Baumgarte term) are solved for the three normal forces
//! through their 3x3 Delassus matrix `D` (`D_ij = n_i . (n_j + perp(r_i)
//! (r_j x n_j) / rho^2)`). An ellipse finger generically gives `D` of rank
//! 3: the three gaps fix the object's pose relative to the finger, so it
//! moves rigidly with it (`omega` 0, the finger's velocity and
//! acceleration), locked in the pocket. A disk finger's three normals all
//! pass through its centre: `D` has rank 2, the object can still turn about
//! the disk's centre, and the forces are determined up to the null
//! direction `z` of `D` (a squeeze that moves nothing); the ones reported
//! are those nearest the least-squares forces `x0` (`x0 + alpha z`, `|alpha|`
//! least) with all three pushing, and the contact holds while such forces
//! exist.
//!
//! With finger friction the three contacts stick (a locked object has no
//! slip left): the object moves rigidly with the finger, and each force is
//! a nonnegative combination `c+ (n + mu t) + c- (n - mu t)` of its cone's
//! edges, six unknowns for the three equations of the rigid motion
//! (`sum F = a_F + f1`, `sum r x F / rho^2 = f2`). The lock holds while
//! some `c >= 0` solves them; the reported forces are the least-norm such
//! `c` (unique, continuous while the lock holds), and its end is where the
//! largest `s` with some solution `c >= s` (a linear programme, by its
//! basic solutions) reaches zero.

use super::two_point::ContactGeo;
use super::*;
use nalgebra::{Matrix3, Vector3};

/// Relative size of a singular value of a three-point Delassus matrix
/// below which it is taken as zero (a disk's three normals through its
/// centre leave roundoff, 1e-16; a real configuration is far above).
const RANK_TOL: f64 = 1e-9;

/// `Eval::slack` of a rank-2 three-point contact whose feasible forces are
/// unbounded (a squeeze the normals allow with any force): finite, so that
/// it is told from a rank-3 contact's `INFINITY`.
const UNBOUNDED: f64 = f64::MAX;

impl Setup<'_> {
    /// The three contacts' geometry: the primary `f`, the second `sec` and
    /// the third `th` placed by the primary's pose.
    pub(super) fn three_geos(&self, f: Feature, sec: Feature, th: Feature, y: &[f64; NSTATE]) -> [ContactGeo; 3] {
        [self.primary_geo(f, y), self.second_geo(f, sec, y), self.second_geo(f, th, y)]
    }

    /// The rates of a three-point contact (see the module's text): `la`,
    /// `lb`, `lc` the three normal forces, `r.tau`, `tb` the primary's and
    /// the second's tangential forces; `slack` `INFINITY` for a rank-3
    /// frictionless contact, the feasible interval's width for rank 2
    /// ([`UNBOUNDED`] if unbounded), the linear programme's margin with
    /// finger friction.
    pub(super) fn three_point_rates(
        &self,
        f: Feature,
        sec: Feature,
        th: Feature,
        y: &[f64; NSTATE],
        vf: Vec2,
        af: Vec2,
    ) -> Result<Eval> {
        let rho2 = self.rho2();
        let kinds = [f, sec, th];
        let geo = self.three_geos(f, sec, th, y);
        let mu_c = self.mu_c();
        let dyn_with = |fr: (Vec2, f64)| -> Result<Eval> {
            let rows: Vec<(Point, f64, f64)> = (0..3)
                .map(|i| self.contact_row(kinds[i], &geo[i], y, vf, af, fr, ContactMode::Frictionless, i > 0))
                .collect();
            let (udot, sdot) = (rows[0].1, rows[0].2);
            let pts = [rows[0].0, rows[1].0, rows[2].0];
            let mut dy = [0.0; NSTATE];
            (dy[U], dy[S], dy[THETA], dy[X], dy[Y]) = (udot, sdot, y[OMEGA], y[VX], y[VY]);
            if mu_c > 0.0 {
                let (cols, g, scale) = lock_problem(&pts, af, fr, rho2, mu_c);
                let margin = lp_margin(&cols, g);
                let c = nonneg_least_norm(&cols, g, scale).unwrap_or([0.0; 6]);
                let lam = [0, 1, 2].map(|i| c[2 * i] + c[2 * i + 1]);
                let tau = [0, 1, 2].map(|i| mu_c * (c[2 * i] - c[2 * i + 1]));
                (dy[VX], dy[VY], dy[OMEGA]) = (af.x, af.y, 0.0);
                let r = Rates { dy, lambda: lam[0], tau: tau[0] };
                return Ok(Eval { r, la: lam[0], lb: lam[1], tb: tau[1], lc: lam[2], slack: margin });
            }
            let (lam, slack) = three_normal_forces(&pts, rho2)?;
            if slack == f64::INFINITY {
                // Rank 3: locked, the rigid motion's three equations fix the
                // three normal forces (eq. of `lock_problem` with the normals
                // as columns).
                let (cols, g, _) = lock_problem(&pts, af, fr, rho2, 0.0);
                let a = Matrix3::from_columns(&[cols[0], cols[2], cols[4]]);
                let l = a.lu().solve(&g).ok_or_else(|| Error::Numerical("three-point contact: singular".into()))?;
                (dy[VX], dy[VY], dy[OMEGA]) = (af.x, af.y, 0.0);
                let r = Rates { dy, lambda: l[0], tau: 0.0 };
                return Ok(Eval { r, la: l[0], lb: l[1], tb: 0.0, lc: l[2], slack });
            }
            let mut force = Vec2::zeros();
            let mut moment = 0.0;
            for (p, l) in pts.iter().zip(lam) {
                force += p.n * l;
                moment += cross(p.r, p.n) * l / rho2;
            }
            let vdot = force - fr.0;
            (dy[OMEGA], dy[VX], dy[VY]) = (moment - fr.1, vdot.x, vdot.y);
            let r = Rates { dy, lambda: lam[0], tau: 0.0 };
            Ok(Eval { r, la: lam[0], lb: lam[1], tb: 0.0, lc: lam[2], slack })
        };
        let e = dyn_with(self.friction_of(y, self.support_friction(y, &dyn_with)?))?;
        if e.r.dy.iter().all(|x| x.is_finite()) && [e.la, e.lb, e.lc].iter().all(|x| x.is_finite()) {
            Ok(e)
        } else {
            Err(Error::Numerical(format!("non-finite state derivative at state {y:?} (three-point contact)")))
        }
    }

    /// The smallest margin of the three contacts to their ends (as
    /// [`Setup::two_point_margin`]).
    pub(super) fn three_point_margin(&self, f: Feature, sec: Feature, th: Feature, y: &[f64; NSTATE]) -> f64 {
        let a = self.two_point_margins(f, sec, y);
        let b = self.two_point_margins(f, th, y);
        let m = a.iter().chain(&b[1..]).flatten().fold(f64::INFINITY, |p, &q| p.min(q));
        if m.is_finite() {
            m
        } else {
            1.0
        }
    }

    /// Whether contact `i` of a three-point contact separates (its gap's
    /// acceleration not negative) under the rates `e` of the other two.
    fn separates(&self, kind: Feature, c: &ContactGeo, y: &[f64; NSTATE], vf: Vec2, af: Vec2, e: &Eval) -> bool {
        let zero = (Vec2::zeros(), 0.0);
        let (p, _, _) = self.contact_row(kind, c, y, vf, af, zero, ContactMode::Frictionless, true);
        let a = Vec2::new(e.r.dy[VX], e.r.dy[VY]) + perp(p.r) * e.r.dy[OMEGA];
        // 1e-12 of the acceleration scale (m/s^2 of order 1), as in
        // `alone_consistent`.
        p.n.dot(&a) - p.bn >= -1e-12 * (1.0 + a.norm() + p.bn.abs())
    }
}

/// The rigid-motion equations of a locked object with finger friction:
/// the six cone-edge columns `(e, (r x e) / rho)` (contact `i`'s edges
/// `n +- mu t` at `2i`, `2i + 1`), the right-hand side `(a_F + f1, rho f2)`
/// (the moment row times `rho`, so that all rows are accelerations, m/s^2)
/// and the tolerance of a residual.
fn lock_problem(
    pts: &[Point; 3],
    af: Vec2,
    fr: (Vec2, f64),
    rho2: f64,
    mu_c: f64,
) -> ([Vector3<f64>; 6], Vector3<f64>, f64) {
    let rho = rho2.sqrt();
    let mut cols = [Vector3::zeros(); 6];
    for (i, p) in pts.iter().enumerate() {
        for (k, sgn) in [1.0, -1.0].into_iter().enumerate() {
            let e = p.n + p.t * (sgn * mu_c);
            cols[2 * i + k] = Vector3::new(e.x, e.y, cross(p.r, e) / rho);
        }
    }
    let need = af + fr.0;
    let g = Vector3::new(need.x, need.y, fr.1 * rho);
    (cols, g, 1e-9 * (1.0 + g.norm()))
}

/// The least-norm `c >= 0` with `sum c_j cols_j = g` (residual within
/// `tol`), if any: over every support `S` the least-norm solution on `S`
/// (the optimum's support holds it in its interior, where it is the
/// least-norm solution of that support's equations).
pub(super) fn nonneg_least_norm(cols: &[Vector3<f64>], g: Vector3<f64>, tol: f64) -> Option<[f64; 6]> {
    let k = cols.len().min(6);
    if g.norm() <= tol {
        return Some([0.0; 6]);
    }
    let mut best: Option<(f64, [f64; 6])> = None;
    for mask in 1u32..(1 << k) {
        let idx: Vec<usize> = (0..k).filter(|j| mask & (1 << j) != 0).collect();
        let a = nalgebra::DMatrix::from_fn(3, idx.len(), |r, c| cols[idx[c]][r]);
        let svd = a.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let Ok(x) = svd.solve(&nalgebra::DVector::from_column_slice(g.as_slice()), 1e-12 * smax) else { continue };
        if (&a * &x - nalgebra::DVector::from_column_slice(g.as_slice())).norm() > tol {
            continue;
        }
        if x.iter().any(|&v| v < 0.0) {
            continue;
        }
        let n = x.norm_squared();
        if best.is_none_or(|(b, _)| n < b) {
            let mut c = [0.0; 6];
            for (j, &i) in idx.iter().enumerate() {
                c[i] = x[j];
            }
            best = Some((n, c));
        }
    }
    best.map(|(_, c)| c)
}

/// The largest `s` (at most `|g|`) for which some `c >= s` solves `sum c_j
/// cols_j = g` (`c = z + s 1`, `z >= 0`): >= 0 exactly where a
/// nonnegative solution exists. By the basic solutions of the linear
/// programme: `s` basic with two `z`, or `s` at its cap with three `z`.
pub(super) fn lp_margin(cols: &[Vector3<f64>; 6], g: Vector3<f64>) -> f64 {
    let ones: Vector3<f64> = cols.iter().sum();
    let cap = g.norm();
    let mut best = f64::NEG_INFINITY;
    let solve = |m: Matrix3<f64>, b: Vector3<f64>| -> Option<Vector3<f64>> {
        let scale = m.column(0).norm() * m.column(1).norm() * m.column(2).norm();
        if !(m.determinant().abs() > points::SINGULAR_RATIO * scale) {
            return None;
        }
        m.lu().solve(&b)
    };
    let tol = 1e-12 * (1.0 + cap);
    for a in 0..6 {
        for b in a + 1..6 {
            if let Some(x) = solve(Matrix3::from_columns(&[cols[a], cols[b], ones]), g) {
                if x[0] >= -tol && x[1] >= -tol && x[2] <= cap {
                    best = best.max(x[2]);
                }
            }
            for c in b + 1..6 {
                if let Some(x) = solve(Matrix3::from_columns(&[cols[a], cols[b], cols[c]]), g - ones * cap) {
                    if x.iter().all(|&v| v >= -tol) {
                        best = best.max(cap);
                    }
                }
            }
        }
    }
    best
}

/// Three frictionless contacts' normal forces for the rows of `pts`
/// (`D lambda = bn`), and the `slack` of [`Setup::three_point_rates`].
fn three_normal_forces(pts: &[Point; 3], rho2: f64) -> Result<([f64; 3], f64)> {
    let d = Matrix3::from_fn(|i, j| {
        let (p, q) = (&pts[i], &pts[j]);
        p.n.dot(&q.n) + p.n.dot(&perp(p.r)) * cross(q.r, q.n) / rho2
    });
    let b = Vector3::new(pts[0].bn, pts[1].bn, pts[2].bn);
    let svd = d.svd(true, true);
    let smax = svd.singular_values.max();
    let k = svd.singular_values.imin();
    let x0 = svd.solve(&b, RANK_TOL * smax).map_err(|e| Error::Numerical(format!("three-point contact: {e}")))?;
    if svd.singular_values[k] > RANK_TOL * smax {
        return Ok(([x0[0], x0[1], x0[2]], f64::INFINITY));
    }
    let n_small = svd.singular_values.iter().filter(|&&s| s <= RANK_TOL * smax).count();
    if n_small > 1 {
        return Err(Error::Numerical("three-point contact: the normals leave two degrees of freedom".into()));
    }
    let v_t = svd.v_t.ok_or_else(|| Error::Numerical("three-point contact: no SVD".into()))?;
    let z = v_t.row(k).transpose();
    let (alpha, width) = nearest_feasible(&x0, &z);
    let x = x0 + z * alpha;
    Ok(([x[0], x[1], x[2]], width))
}

/// On the line `x0 + alpha z` the `alpha` nearest 0 with every component
/// `>= 0`, and the width of that interval ([`UNBOUNDED`] if unbounded;
/// negative and `alpha` 0 if empty).
fn nearest_feasible(x0: &Vector3<f64>, z: &Vector3<f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let tol = 1e-12 * (1.0 + x0.norm());
    let mut never = false;
    for i in 0..3 {
        if z[i] > 1e-9 {
            lo = lo.max(-x0[i] / z[i]);
        } else if z[i] < -1e-9 {
            hi = hi.min(-x0[i] / z[i]);
        } else if x0[i] < -tol {
            never = true;
        }
    }
    if never {
        return (0.0, -1.0);
    }
    let width = if lo.is_finite() && hi.is_finite() { hi - lo } else { UNBOUNDED };
    if width < 0.0 {
        return (0.0, width);
    }
    (0.0f64.clamp(lo, hi), width)
}

/// A plastic impact at three frictionless contacts (`pts`, geometry only)
/// on the object's velocity `(v, omega)` against the finger's `vf`: the
/// velocity nearest the present one in the kinetic energy with no contact
/// approaching, by its active set (all three, then pairs, then one), each
/// taking impulses that push. The velocity jump and the impulses per unit
/// mass.
fn frictionless_impact3(
    pts: &[Point; 3],
    v: Vec2,
    omega: f64,
    vf: Vec2,
    rho2: f64,
) -> Result<(Vec2, f64, [f64; 3], [f64; 3])> {
    let vn = |p: &Point, v: Vec2, om: f64| p.normal_speed(v, om, vf);
    let scale = points::speed_roundoff(v - vf, omega, rho2.sqrt());
    let sets: [&[usize]; 8] = [&[0, 1, 2], &[0, 1], &[0, 2], &[1, 2], &[0], &[1], &[2], &[]];
    for set in sets {
        let mut q: Vec<Point> = set.iter().map(|&i| Point { bn: -vn(&pts[i], v, omega), ..pts[i] }).collect();
        let lam: Vec<f64> = match set.len() {
            0 => vec![],
            3 => {
                let arr = [q[0], q[1], q[2]];
                match three_normal_forces(&arr, rho2) {
                    Ok((l, w)) if w >= 0.0 => l.to_vec(),
                    _ => continue,
                }
            }
            _ => {
                for p in q.iter_mut() {
                    p.law = ContactMode::Frictionless;
                }
                let Ok(sol) = points::solve_regular(&q, rho2, 0.0) else { continue };
                sol.lambda[..set.len()].to_vec()
            }
        };
        let mut dv = Vec2::zeros();
        let mut dw = 0.0;
        let mut out = [0.0; 3];
        for (k, &i) in set.iter().enumerate() {
            dv += pts[i].n * lam[k];
            dw += cross(pts[i].r, pts[i].n) * lam[k] / rho2;
            out[i] = lam[k];
        }
        let ok = lam.iter().all(|&l| l >= -scale)
            && (0..3).filter(|i| !set.contains(i)).all(|i| vn(&pts[i], v + dv, omega + dw) >= -scale);
        if ok {
            return Ok((dv, dw, out, [0.0; 3]));
        }
    }
    Err(Error::Numerical("three-point impact: no consistent impulse".into()))
}

/// A plastic Coulomb impact at three contacts: all three sticking (the
/// object takes the finger's velocity) if some impulse inside the three
/// cones gives it that (the least-norm one), else a two-point Coulomb
/// impact of a pair after which the third does not approach.
fn coulomb_impact3(
    pts: &[Point; 3],
    v: Vec2,
    omega: f64,
    vf: Vec2,
    rho2: f64,
    mu_c: f64,
) -> Result<(Vec2, f64, [f64; 3], [f64; 3])> {
    let (cols, _, _) = lock_problem(pts, Vec2::zeros(), (Vec2::zeros(), 0.0), rho2, mu_c);
    let dv = vf - v;
    let rho = rho2.sqrt();
    let g = Vector3::new(dv.x, dv.y, -omega * rho);
    if let Some(c) = nonneg_least_norm(&cols, g, 1e-12 * (1.0 + g.norm())) {
        let lam = [0, 1, 2].map(|i| c[2 * i] + c[2 * i + 1]);
        let tau = [0, 1, 2].map(|i| mu_c * (c[2 * i] - c[2 * i + 1]));
        return Ok((dv, -omega, lam, tau));
    }
    let vn = |p: &Point, v: Vec2, om: f64| p.normal_speed(v, om, vf);
    let scale = points::speed_roundoff(v - vf, omega, rho);
    for (a, b, o) in [(0, 1, 2), (0, 2, 1), (1, 2, 0)] {
        let Ok((dv, dw, sol)) = super::two_point::coulomb_impact(&[pts[a], pts[b]], v, omega, vf, rho2, mu_c) else {
            continue;
        };
        if vn(&pts[o], v + dv, omega + dw) >= -scale {
            let (mut lam, mut tau) = ([0.0; 3], [0.0; 3]);
            (lam[a], lam[b], tau[a], tau[b]) = (sol.lambda[0], sol.lambda[1], sol.tau[0], sol.tau[1]);
            return Ok((dv, dw, lam, tau));
        }
    }
    Err(Error::Numerical("three-point impact: no consistent Coulomb impulse".into()))
}

impl PushSystem<'_> {
    /// The event functions of a three-point contact: the normal forces
    /// (rank 3, frictionless: `EV_BREAK`, `EV_START_VERTEX`, `EV_MODE2` for
    /// the primary, the second, the third), the feasible forces' slack
    /// (rank 2: `EV_BREAK`; finger friction: `EV_MODE`), the contacts'
    /// margins to their ends (`EV_END_VERTEX`). No fourth part can touch:
    /// the object keeps its pose relative to the finger (a disk's turning
    /// about its centre keeps every part's distance from it).
    pub(super) fn three_point_events(
        &self,
        t: f64,
        y: &[f64; NSTATE],
        sec: Feature,
        th: Feature,
        ev: Option<Eval>,
        out: &mut [f64],
    ) {
        for o in out.iter_mut().take(N_EVENTS) {
            *o = 1.0;
        }
        let (_, vf, _) = self.piece.at(t);
        if self.piece.t1 - t <= crate::integrate::TIME_EQ_REL * self.piece.t1.abs() && vf.norm() <= REST_SPEED {
            // The finger stops where its piece ends, the locked object with
            // it: the friction's direction, undefined at rest, may flip the
            // forces there; the next piece decides from rest.
            return;
        }
        out[EV_END_VERTEX] = self.setup.three_point_margin(self.feature, sec, th, y);
        let Some(e) = ev else {
            out[EV_BREAK] = -1.0;
            return;
        };
        if at_rest(y) && e.la == 0.0 && e.lb == 0.0 && e.lc == 0.0 {
            return;
        }
        if self.setup.mu_c() > 0.0 {
            out[EV_MODE] = e.slack;
        } else if e.slack == f64::INFINITY {
            (out[EV_BREAK], out[EV_START_VERTEX], out[EV_MODE2]) = (e.la, e.lb, e.lc);
        } else if e.slack != UNBOUNDED {
            out[EV_BREAK] = e.slack;
        }
    }
}

/// A third part whose clearance (metres for a disk, the unit-disk frame of
/// an ellipse) is within this of zero (times a disk's radius) when a second
/// contact touches touches with it: the two touches' event roots are
/// 1e-12 s apart at most, far below this at the push's speeds.
const THIRD_AT_TOUCH: f64 = 1e-9;

impl Run {
    /// A curved finger's new two-point contact: the part (edge index) that
    /// touches the finger too at that instant, if any.
    pub(super) fn third_at_touch(&self, sys: &PushSystem) -> Option<usize> {
        let setup = sys.setup;
        let size = match setup.sc.finger {
            Finger::Disk { radius } => radius,
            Finger::Ellipse { .. } => 1.0,
            Finger::Line { .. } => return None,
        };
        let sec = sys.second?;
        let (c, j) = sys.third_clearance(self.t, &self.y, sec);
        (c.is_finite() && c <= THIRD_AT_TOUCH * size).then_some(j)
    }

    /// A curved finger's contact on `sys.feature` touched by `touch`: the
    /// part (edge index) that touches the finger too at that instant, if any.
    pub(super) fn third_with(&self, sys: &mut PushSystem, touch: Feature) -> Option<usize> {
        let keep = sys.second;
        sys.second = Some(touch);
        let j = self.third_at_touch(sys);
        sys.second = keep;
        j
    }

    /// A second part (`touch`, edge `j`) and a third (edge `j3`) touched at
    /// once: a `second_contact` event for the second (no impulse of its
    /// own), then the impact of all three ([`Run::third_touch`]).
    pub(super) fn touch_with_third(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        (touch, j): (Feature, usize),
        j3: usize,
        from: Feature,
    ) -> std::result::Result<(), Halt> {
        let (pf, _, _) = sys.piece.at(self.t);
        let primary = sys.feature;
        let mut ev = sys.setup.event(EventKind::SecondContact, self.t, &self.y, pf, from, primary);
        (ev.feature, ev.second) = (Some(j), Some(FeatureRef::of(touch, sys.setup.polygon)));
        ev.before = Some([self.y[VX], self.y[VY], self.y[OMEGA]]);
        ev.impulse = Some(Impulse { magnitude: 0.0, normal: 0.0, tangential: 0.0 });
        self.record(tr, sc, ev)?;
        self.switch(sys, primary, None)?;
        (self.second, sys.second) = (Some(touch), Some(touch));
        self.second_new = true;
        self.third_touch(sys, tr, sc, j3)
    }

    /// A third part (edge `j`'s interior or one of its corners) touched a
    /// curved finger's two-point contact: a plastic impact over the three
    /// contacts (an event `second_contact` naming it in `second`), then the
    /// three-point contact of those that keep touching, or the two-point or
    /// single contact that the others leave (a `lift_off` for each of the
    /// two earlier contacts that lets go at once).
    pub(super) fn third_touch(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        j: usize,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let setup = sys.setup;
        let (pf, vf, _) = sys.piece.at(t);
        let (prim, Some(sec)) = (sys.feature, sys.second) else { return Ok(()) };
        let th = setup.segment_touch(&self.y, pf, j);
        let geo = setup.three_geos(prim, sec, th, &self.y);
        let pts = geo.map(|c| Setup::impact_point(&c));
        let before = [self.y[VX], self.y[VY], self.y[OMEGA]];
        let y0 = self.y;
        let v = Vec2::new(self.y[VX], self.y[VY]);
        let (rho2, mu_c) = (setup.rho2(), setup.mu_c());
        let (dv, dw, lam, tau) = if mu_c > 0.0 {
            coulomb_impact3(&pts, v, self.y[OMEGA], vf, rho2, mu_c)
        } else {
            frictionless_impact3(&pts, v, self.y[OMEGA], vf, rho2)
        }
        .map_err(|e| failed(t, e))?;
        if mu_c > 0.0 && dv == vf - v && dw == -self.y[OMEGA] {
            // All three stick: the finger's velocity exactly.
            (self.y[VX], self.y[VY], self.y[OMEGA]) = (vf.x, vf.y, 0.0);
        } else {
            self.y[VX] += dv.x;
            self.y[VY] += dv.y;
            self.y[OMEGA] += dw;
        }
        let m = sc_mass(sc);
        let mut ev = setup.event(EventKind::SecondContact, t, &y0, pf, prim, prim);
        ev.state = setup.event(EventKind::SecondContact, t, &self.y, pf, prim, prim).state;
        (ev.feature, ev.second) = (Some(j), Some(FeatureRef::of(th, setup.polygon)));
        ev.before = Some(before);
        ev.impulse = Some(Impulse {
            magnitude: dv.norm() * m,
            normal: lam.iter().sum::<f64>() * m,
            tangential: tau.iter().sum::<f64>() * m,
        });
        self.record(tr, sc, ev)?;
        // A contact that took no impulse and separates after it leaves at
        // once (as at a two-point impact).
        let tol = points::speed_roundoff(v - vf, before[2], setup.radius);
        let w = Vec2::new(self.y[VX], self.y[VY]);
        let keep: Vec<usize> =
            (0..3).filter(|&i| lam[i] > 0.0 || pts[i].normal_speed(w, self.y[OMEGA], vf) <= tol).collect();
        let kinds = [prim, sec, th];
        if keep.len() == 3 {
            self.switch(sys, prim, None)?;
            (self.second, sys.second, self.third, sys.third) = (Some(sec), Some(sec), Some(th), Some(th));
            return self.settle_three(sys, tr, sc);
        }
        // The earlier contacts that let go, each a `lift_off`.
        for &i in [0usize, 1].iter().filter(|i| !keep.contains(i)) {
            let to = keep.first().map_or(Feature::None, |&k| kinds[k]);
            let mut e = setup.event(EventKind::LiftOff, t, &self.y, pf, prim, to);
            e.second = Some(FeatureRef::of(kinds[i], setup.polygon));
            self.record(tr, sc, e)?;
        }
        self.reduce_to(sys, tr, sc, &geo, kinds, &keep)
    }

    /// Goes on with the contacts `keep` (indices into `kinds`, in order:
    /// the first the new primary) of a three-point contact at the current
    /// state: a two-point contact, a single contact or none.
    fn reduce_to(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        geo: &[ContactGeo; 3],
        kinds: [Feature; 3],
        keep: &[usize],
    ) -> std::result::Result<(), Halt> {
        let Some(&a) = keep.first() else {
            let (pf, _, _) = sys.piece.at(self.t);
            let ev = sys.setup.event(EventKind::ContactBreak, self.t, &self.y, pf, sys.feature, Feature::None);
            self.record(tr, sc, ev)?;
            return self.switch(sys, Feature::None, Some(EV_BREAK));
        };
        if a != 0 {
            (self.y[U], self.y[S]) = (geo[a].u, geo[a].s);
        }
        let m0 = self.mode.unwrap_or(ContactMode::Frictionless);
        // The parts that left start at zero clearance.
        self.switch(sys, kinds[a], Some(EV_SECOND))?;
        if let Some(&b) = keep.get(1) {
            (self.second, sys.second) = (Some(kinds[b]), Some(kinds[b]));
            self.modes2 = [m0, m0];
            sys.modes2 = self.modes2;
        }
        self.settle(sys, tr, sc)
    }

    /// A three-point contact on a new state: all three push (frictionless:
    /// the normal forces, or for rank 2 some feasible forces; with finger
    /// friction some forces inside the three cones, and the object then
    /// moves with the finger), or one lets go ([`Run::leave_three`]).
    pub(super) fn settle_three(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let (_, vf, af) = sys.piece.at(t);
        let (Some(sec), Some(th)) = (sys.second, sys.third) else { return Ok(()) };
        let setup = sys.setup;
        let f = sys.feature;
        let mu_c = setup.mu_c();
        let mut e = setup.three_point_rates(f, sec, th, &self.y, vf, af).map_err(|e| failed(t, e))?;
        if mu_c > 0.0 || e.slack == f64::INFINITY {
            // Locked: the object moves with the finger (its relative velocity
            // is zero to the impact's and the events' accuracy; set exactly),
            // and rests where the finger does (a finger stopped to roundoff,
            // below REST_SPEED, is at rest: the lock's rest has no event).
            let v = if vf.norm() <= REST_SPEED { Vec2::zeros() } else { vf };
            if [self.y[VX], self.y[VY], self.y[OMEGA]] != [v.x, v.y, 0.0] {
                (self.y[VX], self.y[VY], self.y[OMEGA]) = (v.x, v.y, 0.0);
                e = setup.three_point_rates(f, sec, th, &self.y, vf, af).map_err(|e| failed(t, e))?;
            }
        }
        let lam = [e.la, e.lb, e.lc];
        let tol = 1e-12 * (1.0 + lam.iter().map(|l| l.abs()).sum::<f64>());
        let holds = if mu_c > 0.0 {
            e.slack >= -tol
        } else if e.slack == f64::INFINITY {
            lam.iter().all(|&l| l >= -tol)
        } else {
            e.slack >= 0.0
        };
        if !holds {
            return self.leave_three(sys, tr, sc, None);
        }
        let mode = if mu_c > 0.0 { ContactMode::Rolling } else { ContactMode::Frictionless };
        if self.mode.is_some_and(|m| m != mode) {
            self.mode_event(sys, tr, sc, t, mode)?;
        }
        (self.mode, sys.mode) = (Some(mode), mode);
        (self.modes2, sys.modes2) = ([mode; 2], [mode; 2]);
        self.second_new = false;
        sys.last = Some(CachedRates { t, y: self.y, ev: e });
        Ok(())
    }

    /// An event of a three-point contact: a normal force reached zero, or
    /// the feasible forces ran out (one contact lets go), or a contact
    /// reached the end of its edge or corner (not possible: see below).
    pub(super) fn three_point_event(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        index: usize,
    ) -> std::result::Result<(), Halt> {
        self.project(sys);
        sys.last = None;
        let t = self.t;
        let rank3 = sys.setup.mu_c() == 0.0 && sys.rates(t, &self.y).map_err(|e| failed(t, e))?.slack == f64::INFINITY;
        match index {
            // Each contact stays at its point of the object (locked, or a
            // disk's turning about its centre): a margin reaching zero is
            // the integration's drift.
            EV_END_VERTEX => {
                Err(failed(t, "internal: a three-point contact's contact reached the end of its edge or corner"))
            }
            EV_BREAK if rank3 => self.leave_three(sys, tr, sc, Some(0)),
            EV_START_VERTEX if rank3 => self.leave_three(sys, tr, sc, Some(1)),
            EV_MODE2 if rank3 => self.leave_three(sys, tr, sc, Some(2)),
            _ => self.leave_three(sys, tr, sc, None),
        }
    }

    /// One contact of a three-point contact lets go (`gone`, or the first,
    /// weakest first, whose removal leaves a consistent two-point contact
    /// of the others while it separates): a `lift_off` naming it, then the
    /// two-point contact of the others (whose own mode and force choice may
    /// let go further).
    fn leave_three(
        &mut self,
        sys: &mut PushSystem,
        tr: &mut Trajectory,
        sc: &Scenario,
        gone: Option<usize>,
    ) -> std::result::Result<(), Halt> {
        let t = self.t;
        let setup = sys.setup;
        let (pf, vf, af) = sys.piece.at(t);
        let (prim, Some(sec), Some(th)) = (sys.feature, sys.second, sys.third) else { return Ok(()) };
        let kinds = [prim, sec, th];
        let geo = setup.three_geos(prim, sec, th, &self.y);
        let e = setup.three_point_rates(prim, sec, th, &self.y, vf, af).map_err(|e| failed(t, e))?;
        let lam = [e.la, e.lb, e.lc];
        let mu_c = setup.mu_c();
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| lam[a].total_cmp(&lam[b]));
        let pair_of = |i: usize| -> [usize; 2] {
            match i {
                0 => [1, 2],
                1 => [0, 2],
                _ => [0, 1],
            }
        };
        let consistent = |i: usize| -> bool {
            let [a, b] = pair_of(i);
            let mut yc = self.y;
            (yc[U], yc[S]) = (geo[a].u, geo[a].s);
            let slips = setup.two_point_slips(kinds[a], kinds[b], &yc, pf, vf);
            let cands = slips.map(|sl| setup.mode_candidates(sl));
            match setup.choose_two_modes(kinds[a], kinds[b], &yc, vf, af, &cands, None) {
                Ok(Some((_, e2))) => setup.separates(kinds[i], &geo[i], &self.y, vf, af, &e2),
                _ => false,
            }
        };
        // The event's contact if the others are consistent without it, else
        // the first (weakest first) whose removal is; none: the weakest.
        // Contact `c` alone pushes in a consistent mode (as a single
        // contact's rules choose it) while both others separate.
        let alone = |c: usize| -> bool {
            let mut yc = self.y;
            (yc[U], yc[S]) = (geo[c].u, geo[c].s);
            let slip = setup.slip(kinds[c], &yc, pf, vf);
            let mode = if mu_c == 0.0 {
                ContactMode::Frictionless
            } else if slip.abs() > ZERO_SLIP {
                ContactMode::Sliding { sigma: -slip.signum() }
            } else {
                match setup.eval(kinds[c], &yc, vf, af, ContactMode::Rolling) {
                    Ok(r) if r.r.lambda > 0.0 && r.r.tau.abs() <= mu_c * r.r.lambda => ContactMode::Rolling,
                    Ok(r) => ContactMode::Sliding { sigma: r.r.tau.signum() },
                    Err(_) => return false,
                }
            };
            let Ok(e) = setup.eval(kinds[c], &yc, vf, af, mode) else { return false };
            e.r.lambda >= -1e-12 * (1.0 + e.r.lambda.abs())
                && (0..3).filter(|&o| o != c).all(|o| setup.separates(kinds[o], &geo[o], &self.y, vf, af, &e))
        };
        let pick = match gone {
            Some(g) if consistent(g) => Some(g),
            _ => order.into_iter().find(|&i| consistent(i)),
        };
        let keep: Vec<usize> = match pick {
            Some(i) => pair_of(i).to_vec(),
            // No pair: the strongest contact that alone is consistent, or,
            // none pushing, a break.
            None => match order.into_iter().rev().find(|&c| alone(c)) {
                Some(c) => vec![c],
                None if lam.iter().all(|&l| l <= 0.0) => vec![],
                None => pair_of(gone.unwrap_or(order[0])).to_vec(),
            },
        };
        let y0 = self.y;
        let to = keep.first().map_or(Feature::None, |&k| kinds[k]);
        if let Some(&k) = keep.first().filter(|&&k| k != 0) {
            (self.y[U], self.y[S]) = (geo[k].u, geo[k].s);
        }
        if !keep.is_empty() {
            // A `lift_off` for each contact that lets go (a break is one event).
            for i in (0..3).filter(|i| !keep.contains(i)) {
                let mut ev = setup.event(EventKind::LiftOff, t, &y0, pf, prim, to);
                ev.state = setup.event(EventKind::LiftOff, t, &self.y, pf, to, to).state;
                ev.second = Some(FeatureRef::of(kinds[i], setup.polygon));
                self.record(tr, sc, ev)?;
            }
        }
        self.y = y0;
        self.reduce_to(sys, tr, sc, &geo, kinds, &keep)
    }
}

#[cfg(test)]
#[path = "three_point_tests.rs"]
mod tests;
