//! The initial-pose observer (Section 4.2): from the initial finger contact
//! `u0` and readings `(t_k, u_k)` taken during a push from rest, every initial
//! contact (edge and `s0` on a polygon, `s0` on an ellipse) consistent with
//! them.
//!
//! The method is the paper's shooting: for a start `s0` the simulator gives
//! the finger contact `u(t; s0)`, and Newton's method solves
//! `u(t1; s0) = u1` from several guesses along the boundary (3 per polygon
//! edge and 10 on an ellipse by default, as in the paper's Section 6.2).
//! Then, in order:
//!
//! 1. roots repeated from different guesses are merged;
//! 2. each root is simulated through the last reading; a push that breaks
//!    contact, reaches a vertex or touches the finger with another feature
//!    first is dropped (infeasible);
//! 3. with two or more readings that the root does not already explain to
//!    Newton's tolerance (noisy readings), Gauss-Newton minimises the sum of
//!    squared misfits over all readings from it ([`shooting::least_squares`]);
//! 4. the survivors are grouped into poses: contacts that put the object on
//!    the same region of the plane (an ellipse's `s` and `s + pi`, a square's
//!    four edges) are one candidate with the others in `symmetric_to`;
//! 5. candidates are ranked by residual (root mean square misfit over the
//!    readings); those within [`Options::accept`] explain the readings, and
//!    two or more different poses that do are an *ambiguity*.
//!
//! Guesses and candidates are independent and are evaluated in parallel
//! (rayon) when `Options::parallel` is set; the work list is fixed before
//! and the results are taken in its order, so the answer is the same bits
//! either way. [`table`] precompiles `u(t_k; s0)` over a fine grid of the
//! boundary for repeated queries of one push.

pub mod candidates;
pub mod problem;
pub mod shooting;
pub mod table;
#[cfg(test)]
mod tests;

pub use candidates::{region_distance, Candidate, Pose, Twin};
pub use problem::{Options, Problem, Reading};

use candidates::{assemble, dedupe, Found};
use rayon::prelude::*;
use shooting::{bracketed, least_squares, newton, newton_from, probe_feasible, Domain, Shooter, ShotOutcome};
use std::collections::BTreeMap;

/// Where the roots came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LocateMethod {
    /// Newton from guesses along the boundary.
    Shooting,
    /// Starting points from a precompiled table.
    Table,
}

impl LocateMethod {
    pub fn as_str(self) -> &'static str {
        match self {
            LocateMethod::Shooting => "shooting",
            LocateMethod::Table => "table",
        }
    }
}

/// Counts of what happened, for diagnostics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LocateStats {
    /// Starting points tried (guesses, or table brackets).
    pub starts: usize,
    /// Starts whose own push was infeasible before the first reading, by reason.
    pub infeasible_starts: BTreeMap<&'static str, usize>,
    /// Starts from which Newton found no root.
    pub no_root: usize,
    /// Infeasible guesses moved towards a feasible neighbour.
    pub probes: usize,
    /// Intervals between starts solved by the bracketed Newton.
    pub brackets: usize,
    /// Roots ruled out without polishing: by the coarse screening through
    /// all readings (shooting; reported at the coarse accuracy) or by the
    /// table itself (table brackets not refined, not reported).
    pub screened: usize,
    /// The shooting was repeated at the last reading (nothing explained
    /// the readings from the first).
    pub fallback: bool,
    /// Guesses per feature of the last shooting: the problem's, or, when
    /// nothing explained the readings after the fallback, 2 or 4 times as
    /// many ([`DENSER`]).
    pub guesses_per_feature: usize,
    /// Distinct roots of `u(t1; s0) = u1` verified through the last reading
    /// at full accuracy (the screened ones not counted).
    pub roots: usize,
    /// Roots whose push stopped before the last reading (dropped).
    pub infeasible_roots: usize,
    /// Candidates refined by least squares over all readings.
    pub refined: usize,
    /// Simulations run, in total, and how many of them at the coarse accuracy.
    pub simulations: usize,
    pub coarse_simulations: usize,
    /// Right-hand-side evaluations of all those simulations (the cost).
    pub rhs_evaluations: usize,
}

/// The observer's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct Located {
    /// Distinct poses, best (smallest residual) first.
    pub candidates: Vec<Candidate>,
    /// Two or more different poses explain the readings.
    pub ambiguous: bool,
    /// At least one candidate explains the readings.
    pub success: bool,
    pub message: String,
    /// The residual up to which a candidate explains the readings.
    pub accept: f64,
    pub method: LocateMethod,
    pub stats: LocateStats,
}

/// Runs `f` over `items`, on all cores when `parallel`; results in order.
pub(crate) fn pmap<T: Sync, R: Send>(parallel: bool, items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    if parallel {
        items.par_iter().map(f).collect()
    } else {
        items.iter().map(f).collect()
    }
}

/// Locates the initial contact: by shooting from guesses, or from the table
/// file named in `problem.options.table`.
pub fn locate(problem: &Problem) -> crate::Result<Located> {
    match &problem.options.table {
        Some(path) => {
            let t = table::Table::load(path)?;
            table::locate_with_table(problem, &t)
        }
        None => Ok(locate_by_shooting(problem)),
    }
}

/// The guesses: `problem.guesses_per_feature()` evenly spread on each
/// searched feature (cell midpoints), an ellipse's over one half-turn
/// `[-pi/2, pi/2)`: the push from `s + pi` is the same push (the same
/// region of the plane, the same mass distribution), so its roots are
/// those of the half-turn and their twins.
pub fn guesses(problem: &Problem) -> Vec<(usize, f64)> {
    let n = problem.guesses_per_feature();
    problem
        .features()
        .into_iter()
        .flat_map(|f| {
            let s: Vec<f64> = match (Domain::of(problem, f), symmetry_period(problem)) {
                (Domain::Periodic, Some(p)) => (0..n).map(|k| -0.5 * p + p * (k as f64 + 0.5) / n as f64).collect(),
                (dom, _) => dom.guesses(n),
            };
            s.into_iter().map(move |s| (f, s))
        })
        .collect()
}

/// The period of `s` under the object's symmetry, when `s` is an angle:
/// pi for an ellipse (`s` and `s + pi` occupy the same region).
pub fn symmetry_period(problem: &Problem) -> Option<f64> {
    match problem.scenario.object.shape {
        crate::geometry::ObjectShape::Ellipse { .. } => Some(std::f64::consts::PI),
        crate::geometry::ObjectShape::Polygon(_) => None,
    }
}

/// A starting point of the shooting: feature, `s` and its misfit at the
/// target reading (`None`: infeasible).
type Start = (usize, f64, Option<f64>);

/// An interval `(s_a, f_a), (s_b, f_b)` on a feature over which the misfit
/// changes sign.
type Bracket = (usize, (f64, f64), (f64, f64));

/// Intervals between neighbouring starts on one feature (in order of `s`)
/// whose misfits differ in sign (a jump of a wrapped misfit through +-pi
/// excepted) and that hold none of the roots Newton found from the starts:
/// each holds a root Newton stepped over. On an ellipse the last start
/// pairs with the first one's twin.
fn brackets(problem: &Problem, starts: &[Start], roots: &[(usize, f64, f64)]) -> Vec<Bracket> {
    let period = symmetry_period(problem);
    let mut out = Vec::new();
    for f in problem.features() {
        let on: Vec<&Start> = starts.iter().filter(|st| st.0 == f).collect();
        type End = (f64, Option<f64>);
        let mut pairs: Vec<(End, End)> = on.windows(2).map(|w| ((w[0].1, w[0].2), (w[1].1, w[1].2))).collect();
        if let (Some(p), Some(first), Some(last)) = (period, on.first(), on.last()) {
            if on.len() > 1 {
                pairs.push(((last.1, last.2), (first.1 + p, first.2)));
            }
        }
        for ((a, fa), (b, fb)) in pairs {
            let (Some(fa), Some(fb)) = (fa, fb) else { continue };
            if fa * fb > 0.0 || (fa - fb).abs() >= std::f64::consts::PI {
                continue;
            }
            let inside = roots.iter().any(|&(g, r, _)| {
                let r = match period {
                    Some(p) => a + (r - a).rem_euclid(p),
                    None => r,
                };
                g == f && r > a && r < b
            });
            if !inside {
                out.push((f, (a, fa), (b, fb)));
            }
        }
    }
    out
}

/// Shooting from the guesses at the target reading `target`:
///
/// 1. the misfit at every guess; an infeasible guess next to a feasible one
///    is moved, by bisection towards it, to the feasible point nearest the
///    boundary (roots often lie close to where the push stops being
///    feasible);
/// 2. Newton on coarse simulations from every feasible start;
/// 3. a bracketed Newton in every interval between neighbouring starts
///    whose misfits change sign and that holds no root of step 2;
/// 4. repeated coarse roots merged and, with two or more readings, each
///    simulated coarsely through all of them: a root whose residual exceeds
///    [`SCREEN`] times the acceptance level (while another's does not) is
///    ruled out there and reported from the coarse simulation;
/// 5. Newton at the problem's accuracy from each remaining coarse root
///    (reusing its slope).
///
/// Without a coarse integrator (RK4) steps 1-3 run at the problem's
/// accuracy and steps 4-5 are skipped. Returns the roots and the ruled-out
/// contacts with their coarse misfits.
fn shoot_at(problem: &Problem, target: usize, stats: &mut LocateStats) -> (Vec<(usize, f64, f64)>, Vec<Found>) {
    let guesses = guesses(problem);
    let par = problem.options.parallel;
    let tol = problem.options.tol();
    let coarse = Shooter::new(problem).has_coarse();
    let tol1 = if coarse { 100.0 * tol } else { tol };
    let tally = |stats: &mut LocateStats, sh: &Shooter| {
        stats.simulations += sh.sims;
        stats.coarse_simulations += sh.coarse_sims;
        stats.rhs_evaluations += sh.rhs;
    };
    stats.starts += guesses.len();
    // 1. The guesses' misfits, then probes next to the infeasible ones.
    let first = pmap(par, &guesses, |&(f, s)| {
        let mut sh = Shooter::at(problem, target);
        (sh.misfit1(f, s, coarse), sh)
    });
    let mut starts: Vec<Start> = Vec::new();
    for (&(f, s), (m, sh)) in guesses.iter().zip(first) {
        tally(stats, &sh);
        if let Err(why) = m {
            *stats.infeasible_starts.entry(why).or_insert(0) += 1;
        }
        starts.push((f, s, m.ok()));
    }
    let period = symmetry_period(problem);
    let mut probes = Vec::new();
    for (i, &(f, s, m)) in starts.iter().enumerate() {
        if m.is_some() {
            continue;
        }
        let on: Vec<usize> = (0..starts.len()).filter(|&j| starts[j].0 == f).collect();
        let k = on.iter().position(|&j| j == i).unwrap_or(0);
        let n = on.len();
        let mut nb = Vec::new();
        if k > 0 {
            nb.push((on[k - 1], 0.0));
        } else if let Some(p) = period.filter(|_| n > 1) {
            nb.push((on[n - 1], -p));
        }
        if k + 1 < n {
            nb.push((on[k + 1], 0.0));
        } else if let Some(p) = period.filter(|_| n > 1) {
            nb.push((on[0], p));
        }
        for (j, shift) in nb {
            if let Some(fj) = starts[j].2 {
                probes.push((f, s, starts[j].1 + shift, fj));
            }
        }
    }
    stats.probes += probes.len();
    let probed = pmap(par, &probes, |&(f, bad, good, fg)| {
        let mut sh = Shooter::at(problem, target);
        (probe_feasible(&mut sh, f, bad, good, fg, coarse), sh)
    });
    for (&(f, _, _, _), (p, sh)) in probes.iter().zip(probed) {
        tally(stats, &sh);
        if let Some((s, m)) = p {
            let s = match period {
                Some(p) => -0.5 * p + (s + 0.5 * p).rem_euclid(p),
                None => s,
            };
            starts.push((f, s, Some(m)));
        }
    }
    starts.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    // 2. Newton from every feasible start.
    let feasible: Vec<Start> = starts.iter().copied().filter(|st| st.2.is_some()).collect();
    let phase2 = pmap(par, &feasible, |&(f, s, m)| {
        let mut sh = Shooter::at(problem, target);
        (newton_from(&mut sh, f, s, m, coarse, tol1, None).0, sh)
    });
    let mut roots = Vec::new();
    let mut slopes = Vec::new();
    for (&(f, _, _), (out, sh)) in feasible.iter().zip(phase2) {
        tally(stats, &sh);
        match out {
            ShotOutcome::Root { s, misfit, slope } => {
                roots.push((f, s, misfit));
                slopes.push(((f, s), slope));
            }
            ShotOutcome::Infeasible(why) => *stats.infeasible_starts.entry(why).or_insert(0) += 1,
            ShotOutcome::NoRoot(_) => stats.no_root += 1,
        }
    }
    // 3. Brackets Newton stepped over.
    let br = brackets(problem, &starts, &roots);
    stats.brackets += br.len();
    let phase3 = pmap(par, &br, |&(f, a, b)| {
        let mut sh = Shooter::at(problem, target);
        (bracketed(&mut sh, f, a, b, coarse, tol1, None), sh)
    });
    for (&(f, _, _), (out, sh)) in br.iter().zip(phase3) {
        tally(stats, &sh);
        if let ShotOutcome::Root { s, misfit, slope } = out {
            let s = Domain::of(problem, f).normalize(s);
            roots.push((f, s, misfit));
            slopes.push(((f, s), slope));
        }
    }
    if !coarse {
        return (roots, Vec::new());
    }
    // 4. Screening through all readings, coarsely.
    let mut distinct = dedupe(problem, roots);
    let mut ruled_out = Vec::new();
    if problem.readings.len() >= 2 && distinct.len() >= 2 {
        let screen = pmap(par, &distinct, |&(f, s, _)| {
            let mut sh = Shooter::at(problem, target);
            (sh.misfits_at(f, s, true).ok(), sh)
        });
        let limit = SCREEN * problem.options.accept(problem.readings.len());
        let mut keep = Vec::new();
        let mut out = Vec::new();
        for (&(f, s, m), (mis, sh)) in distinct.iter().zip(screen) {
            tally(stats, &sh);
            match mis {
                Some(misfits) if candidates::rms(&misfits) > limit => out.push(Found { feature: f, s, misfits }),
                _ => keep.push((f, s, m)),
            }
        }
        if !keep.is_empty() {
            stats.screened += out.len();
            distinct = keep;
            ruled_out = out;
        }
    }
    // 5. Full accuracy from the remaining coarse roots.
    let slope_of = |f: usize, s: f64| slopes.iter().find(|(k, _)| *k == (f, s)).map(|(_, d)| *d);
    let phase4 = pmap(par, &distinct, |&(f, s, _)| {
        let mut sh = Shooter::at(problem, target);
        (newton(&mut sh, f, s, false, tol, slope_of(f, s)).0, sh)
    });
    let mut fine = Vec::new();
    for (&(f, _, _), (out, sh)) in distinct.iter().zip(phase4) {
        tally(stats, &sh);
        match out {
            ShotOutcome::Root { s, misfit, .. } => fine.push((f, s, misfit)),
            ShotOutcome::Infeasible(_) => stats.infeasible_roots += 1,
            ShotOutcome::NoRoot(_) => stats.no_root += 1,
        }
    }
    (fine, ruled_out)
}

/// Roots whose coarse residual over all readings exceeds this many times the
/// acceptance level are ruled out without polishing (1000: for exact
/// readings 1e-4, a hundred times the coarse simulation's error).
pub const SCREEN: f64 = 1000.0;

/// Shooting (Section 4.2) at the first reading, [`shoot_at`], with each
/// root's twin `s + pi` added on an ellipse; then [`finish`]. When no
/// candidate explains all the readings and there are two or more, the
/// shooting is repeated at the last reading and the roots of both are
/// pooled (a root of the first reading can hide in a pair of nearby roots
/// that the guesses straddle; the last reading's roots lie elsewhere).
pub fn locate_by_shooting(problem: &Problem) -> Located {
    let mut stats = LocateStats { guesses_per_feature: problem.guesses_per_feature(), ..LocateStats::default() };
    let [first, last] = problem.shooting_targets();
    let (roots, ruled_out) = shoot_at(problem, first, &mut stats);
    let mut located = finish(
        problem,
        with_twins(problem, roots.clone()),
        found_twins(problem, ruled_out.clone()),
        stats,
        LocateMethod::Shooting,
    );
    let k = problem.readings.len();
    if located.success || k < 2 {
        return located;
    }
    let mut stats = located.stats.clone();
    stats.fallback = true;
    let (mut all, mut out_all) = (roots, ruled_out);
    // The last reading's roots, then, if still nothing explains the
    // readings, the shooting again from denser guesses (a root can lie
    // between a vertex and the nearest guess, where every guess's push
    // reaches the vertex: seen with 3 guesses per edge on 6-gons whose start
    // is a quarter edge from a vertex).
    let base = problem.guesses_per_feature();
    let mut plan: Vec<(usize, Vec<usize>)> = vec![(base, vec![last])];
    plan.extend(DENSER.iter().map(|&m| (base * m, vec![first, last])));
    for (n, targets) in plan {
        let denser;
        let p = if n == base {
            problem
        } else {
            denser = Problem { options: Options { guesses: Some(n), ..problem.options.clone() }, ..problem.clone() };
            &denser
        };
        stats.guesses_per_feature = n;
        for target in targets {
            let (more, more_out) = shoot_at(p, target, &mut stats);
            all.extend(more);
            out_all.extend(more_out);
        }
        // `finish` counts the pool's infeasible roots afresh and sets
        // `refined`; the refinements of every round are the work done.
        let refined = stats.refined;
        stats.infeasible_roots = 0;
        located = finish(
            problem,
            with_twins(problem, all.clone()),
            found_twins(problem, out_all.clone()),
            stats,
            LocateMethod::Shooting,
        );
        located.stats.refined += refined;
        if located.success {
            break;
        }
        stats = located.stats.clone();
    }
    located
}

/// Multiples of the guesses per feature tried, in turn, when nothing
/// explains the readings from the problem's guesses.
pub const DENSER: [usize; 2] = [2, 4];

/// Ruled-out contacts and, on an ellipse, their twins (the same push, so
/// the same misfits).
fn found_twins(problem: &Problem, found: Vec<Found>) -> Vec<Found> {
    match symmetry_period(problem) {
        None => found,
        Some(p) => found
            .into_iter()
            .flat_map(|f| {
                let twin = Found { s: Domain::Periodic.normalize(f.s + p), ..f.clone() };
                [f, twin]
            })
            .collect(),
    }
}

/// The roots and, on an ellipse, their twins `s + pi` (after each root).
pub(crate) fn with_twins(problem: &Problem, roots: Vec<(usize, f64, f64)>) -> Vec<(usize, f64, f64)> {
    match symmetry_period(problem) {
        None => roots,
        Some(p) => {
            let dom = Domain::Periodic;
            let mut out = Vec::with_capacity(2 * roots.len());
            let m = (2.0 * std::f64::consts::PI / p).round() as usize;
            for (f, s, e) in roots {
                for k in 0..m.max(1) {
                    out.push((f, dom.normalize(s + k as f64 * p), e));
                }
            }
            out
        }
    }
}

/// Steps 1-5 of the module documentation, from the roots of the first
/// reading `(feature, s, misfit)` in a fixed order.
/// `ruled_out`: contacts already simulated through every reading (coarsely)
/// and ruled out; they join the candidates as they are.
pub(crate) fn finish(
    problem: &Problem,
    roots: Vec<(usize, f64, f64)>,
    ruled_out: Vec<Found>,
    mut stats: LocateStats,
    method: LocateMethod,
) -> Located {
    let roots = dedupe(problem, roots);
    stats.roots = roots.len();
    let par = problem.options.parallel;
    let tol = problem.options.tol();
    let k = problem.readings.len();

    // 2. Through the last reading. With noisy readings a root of the
    // (noisy) target can sit just past where the push stops being feasible
    // while the true contact, a little away, is feasible: such a root is
    // moved to the nearest feasible contact within 1% of the feature
    // (steps of 1e-4, 1e-3, 1e-2 of its scale, either way) and fitted there.
    let noisy = problem.options.noise > 0.0;
    let verified = pmap(par, &roots, |&(f, s, _)| {
        let mut sh = Shooter::new(problem);
        let mut out = sh.misfits(f, s).ok().map(|m| (s, m));
        if out.is_none() && noisy {
            let dom = Domain::of(problem, f);
            'moves: for frac in [1e-4, 1e-3, 1e-2] {
                for sign in [1.0, -1.0] {
                    let sn = dom.normalize(s + sign * frac * dom.scale());
                    if dom.contains(sn) {
                        if let Ok(m) = sh.misfits(f, sn) {
                            out = Some((sn, m));
                            break 'moves;
                        }
                    }
                }
            }
        }
        (out, sh.sims, sh.rhs)
    });
    let mut found = Vec::new();
    for (&(f, _, _), (m, sims, rhs)) in roots.iter().zip(verified) {
        stats.simulations += sims;
        stats.rhs_evaluations += rhs;
        match m {
            Some((s, misfits)) => found.push(Found { feature: f, s, misfits }),
            None => stats.infeasible_roots += 1,
        }
    }

    // 3. Least squares over all readings, for roots that do not already
    // explain them and are not hopeless (within 100 accept, or 10 times the
    // best residual).
    if k >= 2 {
        let best = found.iter().map(Found::residual).fold(f64::INFINITY, f64::min);
        let cut = (100.0 * problem.options.accept(problem.readings.len())).max(10.0 * best);
        let todo: Vec<usize> =
            (0..found.len()).filter(|&i| found[i].residual() > tol && found[i].residual() <= cut).collect();
        let refined = pmap(par, &todo, |&i| {
            let mut sh = Shooter::new(problem);
            let (s, r) = least_squares(&mut sh, found[i].feature, found[i].s, found[i].misfits.clone());
            (s, r, sh.sims, sh.rhs)
        });
        stats.refined = todo.len();
        for (&i, (s, r, sims, rhs)) in todo.iter().zip(refined) {
            stats.simulations += sims;
            stats.rhs_evaluations += rhs;
            found[i].s = s;
            found[i].misfits = r;
        }
    }

    // 4-5. Poses, ranked.
    found.extend(ruled_out);
    let (candidates, ambiguous) = assemble(problem, found);
    let accept = problem.options.accept(problem.readings.len());
    let n_ok = candidates.iter().filter(|c| c.consistent).count();
    let message = match (n_ok, candidates.first()) {
        (0, None) => {
            let inf: Vec<String> = stats.infeasible_starts.iter().map(|(k, n)| format!("{k}: {n}")).collect();
            format!(
                "no feasible initial contact reproduces the first reading ({} starts: {} infeasible [{}], {} without a root, {} roots stopped before the last reading)",
                stats.starts,
                stats.infeasible_starts.values().sum::<usize>(),
                inf.join(", "),
                stats.no_root,
                stats.infeasible_roots
            )
        }
        (0, Some(c)) => format!(
            "no candidate explains the readings to within {accept:.3e} (best residual {:.3e}); are the readings noisier than observer.noise?",
            c.residual
        ),
        (1, _) => format!("one pose explains the readings (residual <= {accept:.3e})"),
        (n, _) => format!("ambiguous: {n} different poses explain the readings to within {accept:.3e}"),
    };
    Located { success: n_ok > 0, candidates, ambiguous, message, accept, method, stats }
}
