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
//! That is the paper's shooting, over pushes that keep their initial edge.
//! [`Options::follow`] extends it to every push through its hand-overs
//! (corners, the next edge, flush contact, breaks and regained contact,
//! [`Problem::through`]): the misfit is then smooth only within one event
//! sequence, and every iteration is pinned to its start's (see
//! [`shooting`]); readings without contact (gaps) rule out pushes that
//! touch the finger there ([`locate_by_shooting`]). A line finger on a
//! polygon starts on a corner or flush ([`Problem::corners`]).
//!
//! Guesses and candidates are independent and are evaluated in parallel
//! (rayon) when `Options::parallel` is set; the work list is fixed before
//! and the results are taken in its order, so the answer is the same bits
//! either way. [`table`] precompiles `u(t_k; s0)` over a fine grid of the
//! boundary for repeated queries of one push.

pub mod candidates;
#[cfg(test)]
mod handover_tests;
pub mod problem;
pub mod shooting;
pub mod table;
#[cfg(test)]
mod tests;

pub use candidates::{region_distance, Candidate, Pose, Root, Twin};
pub use problem::{Follow, Options, Problem, Reading};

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
    /// The shooting followed every push through its hand-overs (the
    /// problem's `observer.follow` is `"all"`, or it is `"auto"` and no push
    /// that keeps its first edge explained the readings).
    pub through: bool,
    /// No push agreed with the readings without contact: they were read as
    /// sensor dropouts and the answer is from the other readings.
    pub dropouts: bool,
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
///
/// A problem is a scenario without `contact.s` (and, usually, without
/// `contact.edge`: every edge is searched) plus `readings`, the finger
/// contact `u` at times `t` during the push, and optional `observer`
/// settings. Here the readings come from a simulated push from edge 1:
///
/// ```
/// use pushcore::locate::{locate, Problem};
/// use pushcore::scenario::Scenario;
/// use pushcore::simulate::simulate_at;
///
/// let push = r#""finger": {"type": "disk", "radius": 0.01},
///     "object": {"type": "polygon", "mass": 0.1, "vertices":
///         [[0.03, 0.0], [0.01, 0.03], [-0.02, 0.02], [-0.03, -0.01], [0.0, -0.03]]},
///     "support_friction": 0.3,
///     "finger_motion": [{"duration": 0.4, "acceleration": [0.0, 0.3]}]"#;
///
/// // The truth: edge 1 at s = 0.004, finger contact u0 = 1.4 rad.
/// let truth = Scenario::from_json_str(&format!(
///     r#"{{{push}, "contact": {{"edge": 1, "s": 0.004, "u": 1.4}}}}"#
/// ))?;
/// let tr = simulate_at(&truth, &[0.2, 0.4])?;
/// assert_eq!(tr.status, 0, "{}", tr.message);
///
/// let problem = Problem::from_json_str(&format!(
///     r#"{{{push}, "contact": {{"u": 1.4}},
///         "readings": [{{"t": 0.2, "u": {}}}, {{"t": 0.4, "u": {}}}]}}"#,
///     tr.u[0], tr.u[1]
/// ))?;
/// let found = locate(&problem)?;
/// assert!(found.success && !found.ambiguous, "{}", found.message);
/// let best = &found.candidates[0];
/// assert_eq!(best.edge, Some(1));
/// assert!((best.s - 0.004).abs() < 1e-6);
/// # Ok::<(), pushcore::Error>(())
/// ```
pub fn locate(problem: &Problem) -> crate::Result<Located> {
    match &problem.options.table {
        Some(_) if problem.through => Err(crate::Error::invalid(
            "observer.table",
            "a table holds pushes that keep their initial edge: with observer.follow \"all\" shoot instead",
        )),
        Some(path) => {
            let t = table::Table::load(path)?;
            let first = table::locate_with_table(problem, &t)?;
            if problem.options.follow == Follow::Edge {
                return Ok(first);
            }
            let first = against_gaps(problem, first);
            if first.success {
                return Ok(first);
            }
            Ok(then_through(problem, first))
        }
        None => Ok(locate_by_shooting(problem)),
    }
}

/// After `first` (pushes that keep their initial edge) explained nothing:
/// the shooting through every hand-over, returned unless it explains
/// nothing either and `first` came closer; the work of both counted.
fn then_through(problem: &Problem, first: Located) -> Located {
    let mut second = shoot_pushes(&problem.through());
    let best = |l: &Located| l.candidates.first().map_or(f64::INFINITY, |c| c.residual);
    let take_first = !second.success && best(&first) < best(&second);
    add_work(&mut second.stats, &first.stats);
    second.stats.through = true;
    if take_first {
        return Located { stats: second.stats, ..first };
    }
    second
}

/// Adds the work counted in `a` to `b`.
fn add_work(b: &mut LocateStats, a: &LocateStats) {
    b.starts += a.starts;
    b.no_root += a.no_root;
    b.probes += a.probes;
    b.brackets += a.brackets;
    b.screened += a.screened;
    b.simulations += a.simulations;
    b.coarse_simulations += a.coarse_simulations;
    b.rhs_evaluations += a.rhs_evaluations;
    b.refined += a.refined;
    for (k, n) in &a.infeasible_starts {
        *b.infeasible_starts.entry(k).or_insert(0) += n;
    }
    b.through |= a.through;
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

/// A starting point of the shooting: a feature, `s` on it and the misfit
/// there at the target reading (`None`: infeasible).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Start {
    feature: usize,
    s: f64,
    misfit: Option<f64>,
    /// The signature of its push before the target reading (always 0
    /// unless the problem follows hand-overs).
    sig: u64,
}

/// An interval `[a, b]` on a feature over which the misfit changes sign
/// (from `fa` to `fb`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bracket {
    feature: usize,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
    /// Both ends' signature.
    sig: u64,
}

/// An infeasible start `bad` next to a feasible one `good` (misfit
/// `f_good`) on the same feature: the probe looks between them for the
/// feasible point nearest `bad`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Probe {
    feature: usize,
    bad: f64,
    good: f64,
    f_good: f64,
    /// The feasible start's signature: `bad` is infeasible or has another.
    sig: u64,
}

/// A root found at the coarse accuracy and the misfit's slope there (for
/// the polishing Newton's first step).
#[derive(Clone, Copy, Debug, PartialEq)]
struct CoarseRoot {
    root: Root,
    slope: f64,
}

/// What a shooting at one reading finds: the roots, and the contacts ruled
/// out by the coarse screening with their coarse misfits over all readings.
#[derive(Clone, Debug, Default, PartialEq)]
struct Shot {
    roots: Vec<Root>,
    ruled_out: Vec<Found>,
}

/// Intervals between neighbouring starts on one feature (in order of `s`)
/// whose misfits differ in sign (a jump of a wrapped misfit through +-pi
/// excepted), whose pushes have the same signature (the misfit is smooth
/// between them) and that hold none of the roots Newton found from the
/// starts: each holds a root Newton stepped over. On an ellipse the last
/// start pairs with the first one's twin.
fn brackets(problem: &Problem, starts: &[Start], roots: &[Root]) -> Vec<Bracket> {
    let period = symmetry_period(problem);
    let mut out = Vec::new();
    for f in problem.features() {
        let on: Vec<&Start> = starts.iter().filter(|st| st.feature == f).collect();
        let mut pairs: Vec<(Start, Start)> = on.windows(2).map(|w| (*w[0], *w[1])).collect();
        if let (Some(p), Some(first), Some(last)) = (period, on.first(), on.last()) {
            if on.len() > 1 {
                pairs.push((**last, Start { s: first.s + p, ..**first }));
            }
        }
        for (lo, hi) in pairs {
            let (a, b) = (lo.s, hi.s);
            let (Some(fa), Some(fb)) = (lo.misfit, hi.misfit) else { continue };
            if fa * fb > 0.0 || (fa - fb).abs() >= std::f64::consts::PI || lo.sig != hi.sig {
                continue;
            }
            let inside = roots.iter().any(|root| {
                let r = match period {
                    Some(p) => a + (root.s - a).rem_euclid(p),
                    None => root.s,
                };
                root.feature == f && r > a && r < b
            });
            if !inside {
                out.push(Bracket { feature: f, a, fa, b, fb, sig: lo.sig });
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
///    feasible) ([`Shooting::starts`]);
/// 2. Newton on coarse simulations from every feasible start
///    ([`Shooting::newton_from_starts`]);
/// 3. a bracketed Newton in every interval between neighbouring starts
///    whose misfits change sign and that holds no root of step 2
///    ([`Shooting::bracketed_roots`]);
/// 4. repeated coarse roots merged and, with two or more readings, each
///    simulated coarsely through all of them: a root whose residual exceeds
///    [`SCREEN`] times the acceptance level (while another's does not) is
///    ruled out there and reported from the coarse simulation
///    ([`Shooting::screen`]);
/// 5. Newton at the problem's accuracy from each remaining coarse root
///    (reusing its slope) ([`Shooting::polish`]).
///
/// Without a coarse integrator (RK4) steps 1-3 run at the problem's
/// accuracy and steps 4-5 are skipped. Returns the roots and the ruled-out
/// contacts with their coarse misfits.
fn shoot_at(problem: &Problem, target: usize, stats: &mut LocateStats) -> Shot {
    let sh = Shooting::new(problem, target);
    let starts = sh.starts(stats);
    let mut coarse_roots = sh.newton_from_starts(&starts, stats);
    let roots: Vec<Root> = coarse_roots.iter().map(|c| c.root).collect();
    coarse_roots.extend(sh.bracketed_roots(&starts, &roots, stats));
    let roots: Vec<Root> = coarse_roots.iter().map(|c| c.root).collect();
    if !sh.coarse {
        return Shot { roots, ruled_out: Vec::new() };
    }
    let screened = sh.screen(dedupe(problem, roots), stats);
    Shot { roots: sh.polish(&screened.roots, &coarse_roots, stats), ruled_out: screened.ruled_out }
}

/// One shooting at a target reading: what its steps share.
struct Shooting<'a> {
    problem: &'a Problem,
    target: usize,
    parallel: bool,
    /// Newton's tolerance at the problem's accuracy.
    tol: f64,
    /// Steps 1-3 run on coarse simulations (there is a coarse integrator).
    coarse: bool,
    /// Newton's tolerance in steps 1-3: 100 `tol` when they are coarse.
    tol_coarse: f64,
    /// The symmetry period of `s` (an ellipse's pi).
    period: Option<f64>,
}

impl<'a> Shooting<'a> {
    fn new(problem: &'a Problem, target: usize) -> Self {
        let tol = problem.options.tol();
        let coarse = Shooter::new(problem).has_coarse();
        Shooting {
            problem,
            target,
            parallel: problem.options.parallel,
            tol,
            coarse,
            tol_coarse: if coarse { 100.0 * tol } else { tol },
            period: symmetry_period(problem),
        }
    }

    /// A fresh shooter at the target reading.
    fn shooter(&self) -> Shooter<'a> {
        Shooter::at(self.problem, self.target)
    }

    /// Runs `f` with a fresh shooter on every item (in parallel when asked),
    /// adding the shooters' work to `stats`; the results in order.
    fn each<T: Sync, R: Send>(
        &self,
        items: &[T],
        stats: &mut LocateStats,
        f: impl Fn(&mut Shooter<'a>, &T) -> R + Sync + Send,
    ) -> Vec<R> {
        let done = pmap(self.parallel, items, |item| {
            let mut sh = self.shooter();
            (f(&mut sh, item), sh)
        });
        done.into_iter()
            .map(|(r, sh)| {
                stats.simulations += sh.sims;
                stats.coarse_simulations += sh.coarse_sims;
                stats.rhs_evaluations += sh.rhs;
                r
            })
            .collect()
    }

    /// Step 1: the guesses' misfits, then the probes next to the infeasible
    /// ones; sorted by feature, then `s`.
    fn starts(&self, stats: &mut LocateStats) -> Vec<Start> {
        let guesses = guesses(self.problem);
        stats.starts += guesses.len();
        let coarse = self.coarse;
        let misfits = self.each(&guesses, stats, |sh, &(f, s)| (sh.misfit1(f, s, coarse), sh.signature));
        let mut starts: Vec<Start> = Vec::new();
        for (&(feature, s), (m, sig)) in guesses.iter().zip(misfits) {
            if let Err(why) = m {
                *stats.infeasible_starts.entry(why).or_insert(0) += 1;
            }
            starts.push(Start { feature, s, misfit: m.ok(), sig });
        }
        let probes = self.probes(&starts);
        stats.probes += probes.len();
        let probed = self.each(&probes, stats, |sh, p| {
            sh.pin = Some(p.sig);
            probe_feasible(sh, p.feature, p.bad, p.good, p.f_good, coarse)
        });
        for (p, found) in probes.iter().zip(probed) {
            if let Some((s, m)) = found {
                let s = match self.period {
                    Some(per) => -0.5 * per + (s + 0.5 * per).rem_euclid(per),
                    None => s,
                };
                starts.push(Start { feature: p.feature, s, misfit: Some(m), sig: p.sig });
            }
        }
        starts.sort_by(|a, b| a.feature.cmp(&b.feature).then(a.s.total_cmp(&b.s)));
        starts
    }

    /// An infeasible start's feasible neighbours on its feature (on an
    /// ellipse the first and last starts are neighbours across the period);
    /// when the problem follows hand-overs, also a feasible start's
    /// neighbours whose pushes have another signature (the probe then finds
    /// the neighbour's point nearest the boundary between the two pieces).
    fn probes(&self, starts: &[Start]) -> Vec<Probe> {
        let mut probes = Vec::new();
        for (i, st) in starts.iter().enumerate() {
            if st.misfit.is_some() && !self.problem.through {
                continue;
            }
            let f = st.feature;
            let on: Vec<usize> = (0..starts.len()).filter(|&j| starts[j].feature == f).collect();
            let k = on.iter().position(|&j| j == i).unwrap_or(0);
            let n = on.len();
            let mut neighbours = Vec::new();
            if k > 0 {
                neighbours.push((on[k - 1], 0.0));
            } else if let Some(p) = self.period.filter(|_| n > 1) {
                neighbours.push((on[n - 1], -p));
            }
            if k + 1 < n {
                neighbours.push((on[k + 1], 0.0));
            } else if let Some(p) = self.period.filter(|_| n > 1) {
                neighbours.push((on[0], p));
            }
            for (j, shift) in neighbours {
                if let Some(f_good) = starts[j].misfit {
                    if st.misfit.is_none() || st.sig != starts[j].sig {
                        let sig = starts[j].sig;
                        probes.push(Probe { feature: f, bad: st.s, good: starts[j].s + shift, f_good, sig });
                    }
                }
            }
        }
        probes
    }

    /// Step 2: Newton from every feasible start.
    fn newton_from_starts(&self, starts: &[Start], stats: &mut LocateStats) -> Vec<CoarseRoot> {
        let feasible: Vec<Start> = starts.iter().copied().filter(|st| st.misfit.is_some()).collect();
        let (coarse, tol) = (self.coarse, self.tol_coarse);
        let outcomes = self.each(&feasible, stats, |sh, st| {
            sh.pin = Some(st.sig);
            newton_from(sh, st.feature, st.s, st.misfit, coarse, tol, None).0
        });
        let mut roots = Vec::new();
        for (st, out) in feasible.iter().zip(outcomes) {
            match out {
                ShotOutcome::Root { s, misfit, slope } => {
                    roots.push(CoarseRoot { root: Root { feature: st.feature, s, misfit }, slope })
                }
                ShotOutcome::Infeasible(why) => *stats.infeasible_starts.entry(why).or_insert(0) += 1,
                ShotOutcome::NoRoot(_) => stats.no_root += 1,
            }
        }
        roots
    }

    /// Step 3: the brackets Newton stepped over (`roots`: step 2's).
    fn bracketed_roots(&self, starts: &[Start], roots: &[Root], stats: &mut LocateStats) -> Vec<CoarseRoot> {
        let br = brackets(self.problem, starts, roots);
        stats.brackets += br.len();
        let (coarse, tol) = (self.coarse, self.tol_coarse);
        let outcomes = self.each(&br, stats, |sh, b| {
            sh.pin = Some(b.sig);
            bracketed(sh, b.feature, (b.a, b.fa), (b.b, b.fb), coarse, tol, None)
        });
        let mut found = Vec::new();
        for (b, out) in br.iter().zip(outcomes) {
            if let ShotOutcome::Root { s, misfit, slope } = out {
                let s = Domain::of(self.problem, b.feature).normalize(s);
                found.push(CoarseRoot { root: Root { feature: b.feature, s, misfit }, slope });
            }
        }
        found
    }

    /// Step 4: with two or more readings and two or more distinct roots,
    /// each simulated coarsely through all the readings; those far off
    /// ([`SCREEN`]) are ruled out, unless that would rule out all of them.
    fn screen(&self, distinct: Vec<Root>, stats: &mut LocateStats) -> Shot {
        let problem = self.problem;
        if problem.readings.len() < 2 || distinct.len() < 2 {
            return Shot { roots: distinct, ruled_out: Vec::new() };
        }
        let misfits = self.each(&distinct, stats, |sh, r| sh.misfits_at(r.feature, r.s, true).ok());
        let limit = SCREEN * problem.options.accept(problem.readings.len());
        let mut keep = Vec::new();
        let mut out = Vec::new();
        for (r, mis) in distinct.iter().zip(misfits) {
            match mis {
                Some(misfits) if candidates::rms(&misfits) > limit => {
                    out.push(Found { feature: r.feature, s: r.s, misfits })
                }
                _ => keep.push(*r),
            }
        }
        if keep.is_empty() {
            return Shot { roots: distinct, ruled_out: Vec::new() };
        }
        stats.screened += out.len();
        Shot { roots: keep, ruled_out: out }
    }

    /// Step 5: Newton at full accuracy from each remaining coarse root,
    /// starting with the slope found for it at the coarse accuracy.
    fn polish(&self, roots: &[Root], coarse_roots: &[CoarseRoot], stats: &mut LocateStats) -> Vec<Root> {
        let slope_of =
            |r: &Root| coarse_roots.iter().find(|c| c.root.feature == r.feature && c.root.s == r.s).map(|c| c.slope);
        let tol = self.tol;
        let outcomes = self.each(roots, stats, |sh, r| newton(sh, r.feature, r.s, false, tol, slope_of(r)).0);
        let mut fine = Vec::new();
        for (r, out) in roots.iter().zip(outcomes) {
            match out {
                ShotOutcome::Root { s, misfit, .. } => fine.push(Root { feature: r.feature, s, misfit }),
                ShotOutcome::Infeasible(_) => stats.infeasible_roots += 1,
                ShotOutcome::NoRoot(_) => stats.no_root += 1,
            }
        }
        fine
    }
}

/// Roots whose coarse residual over all readings exceeds this many times the
/// acceptance level are ruled out without polishing (1000: for exact
/// readings 1e-4, a hundred times the coarse simulation's error).
pub const SCREEN: f64 = 1000.0;

/// Shooting, as `observer.follow` says: with `"auto"` first
/// [`shoot_pushes`] on the pushes that keep their initial edge through the
/// last reading (the paper's; gaps are not used there), then, if no
/// candidate explains the readings, on every push through its hand-overs
/// ([`Problem::through`], gaps as evidence). The second answer is returned
/// unless it explains nothing and the first came closer; the work of both
/// is counted.
///
/// When nothing explains the readings and the gaps, the gaps are read as
/// sensor dropouts (a sensor also flags a reading invalid when a channel
/// saturates, or the force dips below its threshold in contact) and the
/// search is repeated without them; an answer found so says so
/// (`stats.dropouts`).
pub fn locate_by_shooting(problem: &Problem) -> Located {
    let out = follow_pushes(problem);
    if out.success || problem.gaps.is_empty() {
        return out;
    }
    let mut plain = problem.clone();
    plain.gaps.clear();
    let mut again = follow_pushes(&plain);
    add_work(&mut again.stats, &out.stats);
    if !again.success {
        return Located { stats: again.stats, ..out };
    }
    again.stats.dropouts = true;
    again.message = format!(
        "{}; no push agrees with the {} readings without contact: they were read as dropouts",
        again.message,
        problem.gaps.len()
    );
    again
}

/// The pushes `observer.follow` names (see [`locate_by_shooting`]).
fn follow_pushes(problem: &Problem) -> Located {
    if problem.through || problem.options.follow == Follow::Edge {
        let mut out = shoot_pushes(problem);
        out.stats.through = problem.through;
        return out;
    }
    let t1 = problem.readings[0].t;
    if problem.gaps.iter().any(|&g| g > t1) {
        // The contact broke after the first contact reading: a push that
        // keeps its first edge to the last contact reading and then lets go
        // is one explanation, one through corners another; every push is
        // searched, so that both are weighed. (Gaps before the first
        // contact reading are a push's start below the sensor's threshold.)
        let mut out = shoot_pushes(&problem.through());
        out.stats.through = true;
        return out;
    }
    let first = against_gaps(problem, shoot_pushes(problem));
    // With stated noise, a first-edge push within NEAR accept: what it
    // misses is the noise model's (a bias, contact friction), not a
    // hand-over, which misses the readings after it by far more.
    let noisy = problem.options.noise > 0.0;
    let near = noisy && first.candidates.first().is_some_and(|c| c.residual <= NEAR * first.accept);
    if first.success || near {
        return first;
    }
    then_through(problem, first)
}

/// With `follow: "auto"`, stated noise and no gap after the first contact
/// reading, the pushes through hand-overs are searched only when no push
/// that keeps its first edge comes within this many times the acceptance
/// level.
pub const NEAR: f64 = 3.0;

/// The consistent candidates of pushes that keep their first edge, checked
/// against the gaps: each simulated through every reading and gap; one whose
/// push touches the finger at a gap (with more than `gap_force`) no longer
/// explains the readings. Success, ambiguity and the message follow. Without
/// gaps the answer is returned as it is.
fn against_gaps(problem: &Problem, mut located: Located) -> Located {
    if problem.gaps.is_empty() || !located.success || problem.corners {
        return located;
    }
    let through = problem.through();
    let pending: Vec<usize> = (0..located.candidates.len()).filter(|&i| located.candidates[i].consistent).collect();
    let checked = pmap(problem.options.parallel, &pending, |&i| {
        let c = &located.candidates[i];
        let mut sh = Shooter::new(&through);
        let ok = sh.misfits(c.edge.unwrap_or(0), c.s).is_ok();
        (ok, sh.sims, sh.rhs)
    });
    let mut ruled_out = 0;
    for (&i, (ok, sims, rhs)) in pending.iter().zip(checked) {
        located.stats.simulations += sims;
        located.stats.rhs_evaluations += rhs;
        if !ok {
            located.candidates[i].consistent = false;
            ruled_out += 1;
        }
    }
    if ruled_out == 0 {
        return located;
    }
    let n_ok = located.candidates.iter().filter(|c| c.consistent).count();
    located.success = n_ok > 0;
    located.ambiguous = candidates::ambiguity(problem, &located.candidates);
    let accept = located.accept;
    located.message = match n_ok {
        0 => format!("no candidate explains the readings and the gaps ({ruled_out} touch the finger at a gap)"),
        1 => format!("one pose explains the readings (residual <= {accept:.3e}) and the gaps"),
        n => format!("ambiguous: {n} different poses explain the readings to within {accept:.3e} and the gaps"),
    };
    located
}

/// Shooting (Section 4.2) at the first reading, `shoot_at`, with each
/// root's twin `s + pi` added on an ellipse; then `finish`. When no
/// candidate explains all the readings and there are two or more, the
/// shooting is repeated at the last reading and the roots of both are
/// pooled (a root of the first reading can hide in a pair of nearby roots
/// that the guesses straddle; the last reading's roots lie elsewhere).
pub fn shoot_pushes(problem: &Problem) -> Located {
    let mut stats = LocateStats { guesses_per_feature: problem.guesses_per_feature(), ..LocateStats::default() };
    let [first, last] = problem.shooting_targets();
    let Shot { roots, mut ruled_out } = shoot_at(problem, first, &mut stats);
    // A line finger's flush starts (no parameter): each simulated through
    // every reading, joining the candidates as they are.
    let flush = problem.flush_features();
    let flush_found = pmap(problem.options.parallel, &flush, |&f| {
        let mut sh = Shooter::new(problem);
        (sh.misfits(f, 0.0).ok().map(|misfits| Found { feature: f, s: 0.0, misfits }), sh.sims, sh.rhs)
    });
    for (found, sims, rhs) in flush_found {
        stats.starts += 1;
        stats.simulations += sims;
        stats.rhs_evaluations += rhs;
        ruled_out.extend(found);
    }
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
            let shot = shoot_at(p, target, &mut stats);
            all.extend(shot.roots);
            out_all.extend(shot.ruled_out);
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
pub(crate) fn with_twins(problem: &Problem, roots: Vec<Root>) -> Vec<Root> {
    match symmetry_period(problem) {
        None => roots,
        Some(p) => {
            let dom = Domain::Periodic;
            let mut out = Vec::with_capacity(2 * roots.len());
            let m = (2.0 * std::f64::consts::PI / p).round() as usize;
            for r in roots {
                for k in 0..m.max(1) {
                    out.push(Root { s: dom.normalize(r.s + k as f64 * p), ..r });
                }
            }
            out
        }
    }
}

/// Steps 1-5 of the module documentation, from the roots of the first
/// reading in a fixed order.
/// `ruled_out`: contacts already simulated through every reading (coarsely)
/// and ruled out; they join the candidates as they are.
pub(crate) fn finish(
    problem: &Problem,
    roots: Vec<Root>,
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
    let verified = pmap(par, &roots, |&Root { feature: f, s, .. }| {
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
    for (&Root { feature: f, .. }, (m, sims, rhs)) in roots.iter().zip(verified) {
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
        let pending: Vec<usize> =
            (0..found.len()).filter(|&i| found[i].residual() > tol && found[i].residual() <= cut).collect();
        let refined = pmap(par, &pending, |&i| {
            let mut sh = Shooter::new(problem);
            let (s, r) = least_squares(&mut sh, found[i].feature, found[i].s, found[i].misfits.clone());
            (s, r, sh.sims, sh.rhs)
        });
        stats.refined = pending.len();
        for (&i, (s, r, sims, rhs)) in pending.iter().zip(refined) {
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
                "no feasible initial contact reproduces the first reading ({} starts: {} infeasible [{}], \
                 {} without a root, {} roots stopped before the last reading)",
                stats.starts,
                stats.infeasible_starts.values().sum::<usize>(),
                inf.join(", "),
                stats.no_root,
                stats.infeasible_roots
            )
        }
        (0, Some(c)) => format!(
            "no candidate explains the readings to within {accept:.3e} (best residual {:.3e}); \
             are the readings noisier than observer.noise?",
            c.residual
        ),
        (1, _) => format!("one pose explains the readings (residual <= {accept:.3e})"),
        (n, _) => format!("ambiguous: {n} different poses explain the readings to within {accept:.3e}"),
    };
    Located { success: n_ok > 0, candidates, ambiguous, message, accept, method, stats }
}
