//! Point contacts: one formulation of the dynamics and of plastic impacts
//! over the active contacts' gap constraints, used for a polygon corner on
//! any finger, a line finger flush on an edge (two corners) and free
//! sliding (no contact).
//!
//! Contact `i` has the object's material point at offset `r_i` (world
//! frame, from the centroid), the unit normal `n_i` into the object (the
//! finger's outward normal) and the unit finger tangent `t_i`. Per unit
//! mass the force is `F_i = lambda_i n_i + tau_i t_i` and
//!   v_dot = sum F_i - f1,  omega_dot = sum r_i x F_i / rho^2 - f2
//! (`f1`, `f2` the support friction terms). The constraint rows are the
//! normal (and, rolling, tangential) accelerations of the material points,
//!   d . (v_dot + omega_dot perp(r_i)) = rhs,
//! so the system matrix is the contacts' Delassus matrix. Impacts solve the
//! same rows for impulses (velocity jumps) instead of forces.

use super::contact_friction::ContactMode;
use crate::{cross, perp, Error, Result, Vec2};

/// One point contact's geometry, force law and row right-hand sides
/// (`bn` normal, `bt` tangential; `bt` is used only when rolling).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub r: Vec2,
    pub n: Vec2,
    pub t: Vec2,
    pub law: ContactMode,
    pub bn: f64,
    pub bt: f64,
}

impl Point {
    /// The contact point's velocity along its normal relative to the
    /// finger (`v`, `omega` the object's, `vf` the finger's): > 0 separating.
    #[inline]
    pub fn normal_speed(&self, v: Vec2, omega: f64, vf: Vec2) -> f64 {
        self.n.dot(&(v + perp(self.r) * omega - vf))
    }
}

/// The roundoff of a normal speed at an impact or a lift-off: 1e-12 of the
/// speeds involved (`v_rel` the object's velocity relative to the finger,
/// `omega` its turning, `len` the object's size). A contact leaving slower
/// than this does not separate.
#[inline]
pub fn speed_roundoff(v_rel: Vec2, omega: f64, len: f64) -> f64 {
    1e-12 * (1.0 + v_rel.norm() + omega.abs() * len)
}

/// The solution at up to two contacts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointSolution {
    /// Total force (or impulse) per unit mass and its moment over rho^2.
    pub force: Vec2,
    pub moment: f64,
    pub lambda: [f64; 2],
    pub tau: [f64; 2],
}

/// Row `d . (a + alpha perp(r_i))` of a unit force along `e` at `r_j`.
#[inline]
fn coef(d: Vec2, ri: Vec2, e: Vec2, rj: Vec2, rho2: f64) -> f64 {
    d.dot(&e) + d.dot(&perp(ri)) * cross(rj, e) / rho2
}

/// Solves the rows of `pts` (one or two) for the contact forces (or
/// impulses). `mu_c` scales a sliding law's `tau = sigma mu_c lambda`.
pub fn solve(pts: &[Point], rho2: f64, mu_c: f64) -> Result<PointSolution> {
    solve_with(pts, rho2, mu_c, false)
}

/// Below this Hadamard ratio `|det M| / prod |row_i|` (1 for orthogonal
/// rows, 0 for dependent ones) a Delassus matrix of up to three rows is
/// singular: its forces lie along a direction that moves nothing (a
/// sliding force whose line passes through the other contact, as the
/// cones' edges of a disk in a right-angled corner at `mu_c = 1` do).
/// Roundoff leaves such a matrix at 1e-16; any real configuration
/// ends far above 1e-10 (the forces would exceed the rows' right-hand
/// sides by 1e10).
pub const SINGULAR_RATIO: f64 = 1e-10;

/// As [`solve`], but a singular matrix (see [`SINGULAR_RATIO`]) is an
/// error instead of forces of the size of roundoff's inverse: a pair of
/// contact laws whose forces are not determined is no candidate.
pub fn solve_regular(pts: &[Point], rho2: f64, mu_c: f64) -> Result<PointSolution> {
    solve_with(pts, rho2, mu_c, true)
}

fn solve_with(pts: &[Point], rho2: f64, mu_c: f64, regular: bool) -> Result<PointSolution> {
    // Unknowns: lambda_i along n_i (+ sigma mu_c t_i when sliding), then a
    // tau_i along t_i for each rolling point.
    let mut dirs = [(Vec2::zeros(), Vec2::zeros(), 0usize, false); 4];
    let mut rows = [(Vec2::zeros(), Vec2::zeros(), 0.0); 4];
    let mut k = 0;
    for (i, p) in pts.iter().enumerate() {
        let d = match p.law {
            ContactMode::Sliding { sigma } => p.n + p.t * (sigma * mu_c),
            _ => p.n,
        };
        dirs[k] = (d, p.r, i, false);
        rows[k] = (p.n, p.r, p.bn);
        k += 1;
    }
    for (i, p) in pts.iter().enumerate() {
        if p.law == ContactMode::Rolling {
            dirs[k] = (p.t, p.r, i, true);
            rows[k] = (p.t, p.r, p.bt);
            k += 1;
        }
    }
    let x: [f64; 4] = match k {
        1 => {
            let a = coef(rows[0].0, rows[0].1, dirs[0].0, dirs[0].1, rho2);
            [rows[0].2 / a, 0.0, 0.0, 0.0]
        }
        _ => {
            let mut m = nalgebra::Matrix4::<f64>::identity();
            let mut b = nalgebra::Vector4::<f64>::zeros();
            for i in 0..k {
                for j in 0..k {
                    m[(i, j)] = coef(rows[i].0, rows[i].1, dirs[j].0, dirs[j].1, rho2);
                }
                b[i] = rows[i].2;
            }
            let s = if k == 4 {
                // Two rolling contacts (not on one line): the object moves
                // with the finger and the four forces are statically
                // indeterminate (rank 3); the least-norm ones, through the
                // pseudo-inverse (singular values below 1e-12 of the largest
                // are the null direction).
                let svd = m.svd(true, true);
                let tol = 1e-12 * svd.singular_values.max();
                svd.solve(&b, tol).map_err(|e| Error::Numerical(format!("point contacts: {e}")))?
            } else {
                if regular {
                    let rows: f64 = (0..k).map(|i| m.row(i).norm()).product();
                    if !(m.determinant().abs() > SINGULAR_RATIO * rows) {
                        return Err(Error::Numerical("point contacts: singular Delassus matrix".into()));
                    }
                }
                m.lu().solve(&b).ok_or_else(|| Error::Numerical("point contacts: singular Delassus matrix".into()))?
            };
            [s[0], s[1], s[2], s[3]]
        }
    };
    let mut out = PointSolution::default();
    for j in 0..k {
        let (d, r, i, is_tau) = dirs[j];
        let f = d * x[j];
        out.force += f;
        out.moment += cross(r, f) / rho2;
        if is_tau {
            out.tau[i] = x[j];
        } else {
            out.lambda[i] = x[j];
            if let ContactMode::Sliding { sigma } = pts[i].law {
                out.tau[i] = sigma * mu_c * x[j];
            }
        }
    }
    if out.force.iter().all(|v| v.is_finite()) && out.moment.is_finite() {
        Ok(out)
    } else {
        Err(Error::Numerical("point contacts: non-finite force".into()))
    }
}

/// A feasibility condition of two rolling contacts' forces whose rate
/// along the unit null direction is below this is taken as independent of
/// it (roundoff of a unit vector is 1e-16; a real rate this small would
/// need forces 1e9 times the right-hand sides to matter).
const NULL_EDGE: f64 = 1e-9;

/// Two rolling contacts not on one line (their rows' right-hand sides in
/// `pts`): the object moves with the finger, and the four forces (or
/// impulses) `x = (lambda_0, lambda_1, tau_0, tau_1)` are statically
/// indeterminate along the Delassus matrix's null direction `z`. The
/// feasible ones (both normal forces pushing, both inside their cones
/// `|tau_i| <= mu_c lambda_i`) are an interval of `x0 + alpha z`, `x0` the
/// least-norm solution; the one nearest `x0` is taken. Also returns the
/// interval's width (N/kg, or m/s for impulses; negative: none is feasible,
/// and the one nearest feasible comes back: the middle of the empty
/// interval where its two ends cross, else the least-norm solution).
pub fn solve_rolling_pair(pts: &[Point; 2], rho2: f64, mu_c: f64) -> Result<(PointSolution, f64)> {
    let cols = [(pts[0].n, pts[0].r), (pts[1].n, pts[1].r), (pts[0].t, pts[0].r), (pts[1].t, pts[1].r)];
    let rhs = [pts[0].bn, pts[1].bn, pts[0].bt, pts[1].bt];
    let mut m = nalgebra::Matrix4::<f64>::zeros();
    let mut b = nalgebra::Vector4::<f64>::zeros();
    for i in 0..4 {
        for j in 0..4 {
            m[(i, j)] = coef(cols[i].0, cols[i].1, cols[j].0, cols[j].1, rho2);
        }
        b[i] = rhs[i];
    }
    let svd = m.svd(true, true);
    let tol = 1e-12 * svd.singular_values.max();
    let x0 = svd.solve(&b, tol).map_err(|e| Error::Numerical(format!("point contacts: {e}")))?;
    let v_t = svd.v_t.ok_or_else(|| Error::Numerical("point contacts: no SVD".into()))?;
    let k = svd.singular_values.imin();
    let z = v_t.row(k).transpose();
    // Each condition c + alpha d >= 0 bounds alpha on one side. A
    // condition along which the null direction does not move (|d| at
    // roundoff of the unit `z`: a cone's edge along the line through both
    // contacts, which a disk in a right-angled corner has at mu_c = 1)
    // holds for every alpha or for none: c decides, to roundoff of `x0`.
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut infeasible = false;
    let c_tol = 1e-12 * x0.norm();
    for i in 0..2 {
        let conds = [
            (x0[i], z[i]),
            (mu_c * x0[i] - x0[2 + i], mu_c * z[i] - z[2 + i]),
            (mu_c * x0[i] + x0[2 + i], mu_c * z[i] + z[2 + i]),
        ];
        for (c, d) in conds {
            if d > NULL_EDGE {
                lo = lo.max(-c / d);
            } else if d < -NULL_EDGE {
                hi = hi.min(-c / d);
            } else if c < -c_tol {
                infeasible = true;
            }
        }
    }
    // (Capped: an interval open on one side is as good as a wide one.)
    let width = if infeasible { -1.0 } else { (hi - lo).min(1e12) };
    let alpha = if width >= 0.0 { 0.0f64.clamp(lo, hi) } else { 0.0 };
    let x = x0 + z * alpha;
    let mut out = PointSolution::default();
    for (j, &(d, r)) in cols.iter().enumerate() {
        let f = d * x[j];
        out.force += f;
        out.moment += cross(r, f) / rho2;
    }
    // An empty interval whose two ends cross (forces on both cones' edges,
    // the interval empty by roundoff, say): the forces in its middle, where
    // the two conditions that cross are violated by half its width. (The
    // total force and moment do not depend on alpha: `z` moves nothing.)
    let x = if width < 0.0 && !infeasible && lo.is_finite() && hi.is_finite() { x0 + z * (0.5 * (lo + hi)) } else { x };
    out.lambda = [x[0], x[1]];
    out.tau = [x[2], x[3]];
    if out.force.iter().all(|v| v.is_finite()) && out.moment.is_finite() && width.is_finite() {
        Ok((out, width))
    } else {
        Err(Error::Numerical("point contacts: non-finite force (two rolling contacts)".into()))
    }
}

/// A plastic impact at the points `pts` (geometry only; `law` and the
/// right-hand sides are set here) on an object moving with `(v, omega)`
/// against a finger moving with `vf`: the velocity jump `(dv, domega)` and
/// the impulses per unit mass. The normal velocity at every point taking an
/// impulse becomes zero. Frictionless (`mu_c = 0`): normal impulses; else a
/// Coulomb impulse: sticking if it lies in the cone, else on the cone's
/// edge. A point that would need a pulling impulse takes none.
pub fn impact(
    pts: &[Point],
    v: Vec2,
    omega: f64,
    vf: Vec2,
    rho2: f64,
    mu_c: f64,
) -> Result<(Vec2, f64, PointSolution)> {
    let w = |p: &Point| v + perp(p.r) * omega - vf;
    let try_with = |set: &[Point], stick: bool| -> Result<PointSolution> {
        let mut q = [set[0]; 2];
        for (qi, p) in q.iter_mut().zip(set) {
            *qi = *p;
            qi.bn = -p.n.dot(&w(p));
            qi.bt = -p.t.dot(&w(p));
            qi.law = if mu_c == 0.0 { ContactMode::Frictionless } else { ContactMode::Rolling };
        }
        // Two points on one line (flush): one tangential row carries the
        // tangential impulse (its moment does not depend on where along
        // the line it acts).
        if set.len() == 2 && q[1].law == ContactMode::Rolling && cross(q[0].t, q[1].t).abs() < 1e-9 {
            q[1].law = ContactMode::Frictionless;
        }
        let n = set.len();
        if !stick {
            for qi in q.iter_mut().take(n) {
                qi.law = ContactMode::Frictionless;
            }
        }
        let sol = solve(&q[..n], rho2, mu_c)?;
        if !stick || mu_c == 0.0 {
            return Ok(sol);
        }
        let (ln, lt) = (sol.lambda[0] + sol.lambda[1], sol.tau[0] + sol.tau[1]);
        if lt.abs() <= mu_c * ln {
            return Ok(sol);
        }
        let sigma = lt.signum();
        for qi in q.iter_mut().take(n) {
            qi.law = ContactMode::Sliding { sigma };
        }
        solve(&q[..n], rho2, mu_c)
    };
    let mut sol = try_with(pts, true)?;
    if pts.len() == 2 && (sol.lambda[0] < 0.0 || sol.lambda[1] < 0.0) {
        // Only one point takes the impulse: the first whose impulse pushes
        // and after which the other point does not approach (the plastic
        // impact's complementarity); else the one that pushed harder.
        let leaves = |keep: usize, one: &PointSolution| {
            let o = &pts[1 - keep];
            let vo = v + one.force + perp(o.r) * (omega + one.moment) - vf;
            one.lambda[0] >= 0.0 && o.n.dot(&vo) >= -1e-12 * (1.0 + vf.norm())
        };
        let mut keep = if sol.lambda[0] >= sol.lambda[1] { 0 } else { 1 };
        for k in 0..2 {
            if leaves(k, &try_with(&pts[k..=k], true)?) {
                keep = k;
                break;
            }
        }
        let one = try_with(&pts[keep..=keep], true)?;
        sol = PointSolution { lambda: [0.0; 2], tau: [0.0; 2], ..one };
        sol.lambda[keep] = one.lambda[0];
        sol.tau[keep] = one.tau[0];
    }
    if sol.lambda.iter().any(|&l| l < 0.0) {
        // Separating already: no impulse.
        return Ok((Vec2::zeros(), 0.0, PointSolution::default()));
    }
    Ok((sol.force, sol.moment, sol))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(r: Vec2, n: Vec2) -> Point {
        Point { r, n, t: perp(n), law: ContactMode::Frictionless, bn: 0.0, bt: 0.0 }
    }

    fn energy(v: Vec2, w: f64, rho2: f64) -> f64 {
        0.5 * (v.norm_squared() + rho2 * w * w)
    }

    #[test]
    fn plastic_impacts_zero_the_normal_velocity_and_dissipate() {
        let rho2 = 2e-4;
        let vf = Vec2::new(0.0, 0.3);
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for k in 0..300 {
            let mu_c = [0.0, 0.2, 1.0][k % 3];
            let n = Vec2::new(0.2 * rnd(), 1.0).normalize();
            let r = Vec2::new(0.02 * rnd(), -0.015 + 0.005 * rnd());
            let (v, w) = (Vec2::new(0.05 * rnd(), 0.05 * rnd()), 3.0 * rnd());
            let p = pt(r, n);
            let (dv, dw, sol) = impact(&[p], v, w, vf, rho2, mu_c).unwrap();
            let wrel = |v: Vec2, om: f64| v + perp(r) * om - vf;
            let before = n.dot(&wrel(v, w));
            let after = n.dot(&wrel(v + dv, w + dw));
            if before < 0.0 {
                assert!(after.abs() < 1e-12, "normal velocity after {after}");
                assert!(sol.lambda[0] >= 0.0 && sol.tau[0].abs() <= mu_c * sol.lambda[0] * (1.0 + 1e-12) + 1e-15);
                // Energy in the finger's frame (the finger is driven) does not grow.
                let (e0, e1) = (energy(v - vf, w, rho2), energy(v + dv - vf, w + dw, rho2));
                assert!(e1 <= e0 * (1.0 + 1e-12), "energy {e0} -> {e1}");
                // The impulse is along the normal or inside the cone.
                let (jn, jt) = (n.dot(&dv), p.t.dot(&dv));
                assert!(jt.abs() <= mu_c * jn + 1e-12);
            } else {
                assert_eq!((dv, dw), (Vec2::zeros(), 0.0));
            }
        }
    }

    #[test]
    fn two_rolling_contacts_share_the_force_within_both_cones() {
        // A symmetric wedge (normals 45 degrees either side of +y) pushed
        // straight up: the motion is the finger's, the forces symmetric and
        // inside the cones; with friction too small to hold, none is feasible.
        let rho2 = 2e-4;
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let (na, nb) = (Vec2::new(s, s), Vec2::new(-s, s));
        let mk = |r: Vec2, n: Vec2| Point { r, n, t: perp(n), law: ContactMode::Rolling, bn: 0.0, bt: 0.0 };
        let (mut a, mut b) = (mk(Vec2::new(-0.01, -0.01), na), mk(Vec2::new(0.01, -0.01), nb));
        // The object must accelerate at (0, 1) with no turning.
        let acc = Vec2::new(0.0, 1.0);
        (a.bn, a.bt, b.bn, b.bt) = (na.dot(&acc), a.t.dot(&acc), nb.dot(&acc), b.t.dot(&acc));
        let (sol, width) = solve_rolling_pair(&[a, b], rho2, 0.5).unwrap();
        assert!(width > 0.0);
        assert!((sol.force - acc).norm() < 1e-12 && sol.moment.abs() < 1e-9);
        assert!((sol.lambda[0] - sol.lambda[1]).abs() < 1e-12 && (sol.tau[0] + sol.tau[1]).abs() < 1e-12);
        for i in 0..2 {
            assert!(sol.lambda[i] > 0.0 && sol.tau[i].abs() <= 0.5 * sol.lambda[i] + 1e-12);
        }
        // Pushed sideways harder than the cones allow: no feasible sharing.
        let side = Vec2::new(3.0, 1.0);
        (a.bn, a.bt, b.bn, b.bt) = (na.dot(&side), a.t.dot(&side), nb.dot(&side), b.t.dot(&side));
        let (_, width) = solve_rolling_pair(&[a, b], rho2, 0.5).unwrap();
        assert!(width < 0.0);
    }

    /// A disk of radius `r` (centre at `c`) in a right-angled corner: its
    /// contacts on the floor below and on the wall to its left (the
    /// finger's outward normals -y and -x), with the contact laws `laws`.
    fn corner(c: Vec2, r: f64, laws: [ContactMode; 2]) -> [Point; 2] {
        let (na, nb) = (Vec2::new(0.0, -1.0), Vec2::new(-1.0, 0.0));
        let mk = |n: Vec2, law| Point { r: c + n * r, n, t: perp(n), law, bn: 0.0, bt: 0.0 };
        [mk(na, laws[0]), mk(nb, laws[1])]
    }

    #[test]
    fn singular_rows_give_no_forces() {
        // mu_c = 1: the floor's sliding force n + t lies along the line
        // through both contacts, so with the wall rolling every force passes
        // through the wall's contact (no moment about it): the rows fix no
        // force. Roundoff leaves the matrix at 1e-16 of regular.
        let rho2 = 2e-4;
        let roll = ContactMode::Rolling;
        let mut pts = corner(Vec2::new(0.004, 0.003), 0.006, [ContactMode::Sliding { sigma: 1.0 }, roll]);
        (pts[0].bn, pts[1].bn, pts[1].bt) = (0.3, -0.2, 0.5);
        assert!(solve_regular(&pts, rho2, 1.0).is_err());
        // Just off it (mu_c 0.9) the same rows are regular and both solves agree.
        let a = solve_regular(&pts, rho2, 0.9).unwrap();
        let b = solve(&pts, rho2, 0.9).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn a_disk_wedged_at_the_cones_edges_is_decided_by_the_forces_across_the_chord() {
        // mu_c = 1 in a right-angled corner: the null direction (a squeeze
        // along the chord) lies on both cones' edges. The force on the
        // floor is a d + b e (d = n + t along the chord, e = n - t), on the
        // wall a' d' + b' e'; e and e' are the same direction (1 1)/-sqrt 2, so
        // force and moment fix b, b' and a - a'. Feasible exactly when
        // b >= 0 and b' >= 0 (brute force over the family, independent of
        // the null vector), whatever the roundoff in z.
        let rho2 = 2e-4;
        let mut seed = 3u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let (mut yes, mut no) = (0, 0);
        for _ in 0..400 {
            let c = Vec2::new(0.01 * rnd(), 0.01 * rnd());
            let mut pts = corner(c, 0.006, [ContactMode::Rolling; 2]);
            // The object's wanted acceleration (a, alpha = 0 wedged).
            let a = Vec2::new(rnd(), rnd());
            for p in pts.iter_mut() {
                (p.bn, p.bt) = (p.n.dot(&a), p.t.dot(&a));
            }
            let (sol, width) = solve_rolling_pair(&pts, rho2, 1.0).unwrap();
            // Brute force: the floor's normal force l0 scanned, its
            // tangential force from the moment, the wall's from the total.
            let d = pts[0].r - pts[1].r;
            let feasible = (0..=20000).any(|i| {
                let l0 = 10.0 * i as f64 / 20000.0;
                let t0 = (-cross(pts[1].r, a) - l0 * cross(d, pts[0].n)) / cross(d, pts[0].t);
                let f1 = a - pts[0].n * l0 - pts[0].t * t0;
                let (l1, t1) = (f1.dot(&pts[1].n), f1.dot(&pts[1].t));
                let tol = 1e-9;
                l0 >= -tol && l1 >= -tol && t0.abs() <= l0 + tol && t1.abs() <= l1 + tol
            });
            assert_eq!(width >= 0.0, feasible, "a = {a:?}, width {width}");
            if width >= 0.0 {
                yes += 1;
                assert!((sol.force - a).norm() < 1e-9 && sol.moment.abs() < 1e-6);
                for i in 0..2 {
                    assert!(sol.lambda[i] >= -1e-12 && sol.tau[i].abs() <= sol.lambda[i] + 1e-12);
                }
            } else {
                no += 1;
            }
        }
        assert!(yes > 50 && no > 50, "{yes} {no}");
    }

    #[test]
    fn a_two_point_impact_never_pulls() {
        let rho2 = 2e-4;
        let n = Vec2::new(0.0, 1.0);
        let (a, b) = (pt(Vec2::new(-0.02, -0.01), n), pt(Vec2::new(0.02, -0.01), n));
        // The object spins fast: one corner approaches, the other leaves.
        let (v, w) = (Vec2::new(0.0, 0.0), 20.0);
        let (dv, dw, sol) = impact(&[a, b], v, w, Vec2::zeros(), rho2, 0.0).unwrap();
        assert!(sol.lambda.iter().all(|&l| l >= 0.0));
        let after = |p: &Point| p.n.dot(&(v + dv + perp(p.r) * (w + dw)));
        assert!(after(&a) >= -1e-12 && after(&b) >= -1e-12);
        assert!(sol.lambda[0] == 0.0 || sol.lambda[1] == 0.0);
    }
}
