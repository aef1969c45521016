//! A precompiled table for one push: `u(t_k; s0)` at every reading time over
//! a fine grid of initial contacts `s0` on the boundary, built in parallel
//! and kept in a file. A query with that push's readings finds the roots of
//! `u(t1; s0) = u1` between neighbouring grid points (sign changes of the
//! misfit) and refines each by a safeguarded Newton iteration inside its
//! bracket; the rest (feasibility through the last reading, least squares,
//! grouping and ranking) is as for shooting. Brackets whose root the table
//! already shows cannot explain the later readings are not refined (see
//! `explains_later_readings`), so a table query reports the plausible
//! candidates only, where shooting also lists the roots it ruled out.
//!
//! The table is tied to everything that decides `u(t; s0)`: shapes,
//! frictions, gravity, the finger motion, `u0`, the integrator and the
//! reading times (not the readings' `u`, which are what varies between
//! queries). A query with a different push is refused with a `ValueError`
//! naming `observer.table`.
//!
//! File format (JSON): `{"format": "pushsense-locate-table", "version": 1,
//! "key": ..., "push": ..., "times": [t_k], "features": [{"feature": i, "s": [s_j],
//! "u": [[u(t_1; s_j), ...], ...]}]}`, where row `j` lists `u` at the reading
//! times the push from `s_j` reached (all of them unless it stopped early).

use super::problem::Problem;
use super::shooting::{bracketed, newton_two_phase, Domain, Horizon, Shooter, ShotOutcome};
use super::{finish, pmap, LocateMethod, LocateStats, Located, Root};
use crate::{Error, Result};
use serde_json::json;

/// Default grid points per polygon edge.
pub const DEFAULT_EDGE_RESOLUTION: usize = 200;
/// Default grid points on an ellipse.
pub const DEFAULT_ELLIPSE_RESOLUTION: usize = 720;

const FORMAT: &str = "pushsense-locate-table";
const VERSION: u64 = 1;

/// `u(t_k; s_j)` on one feature.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureTable {
    pub feature: usize,
    pub s: Vec<f64>,
    /// Per grid point, `u` at the reading times reached, in order.
    pub u: Vec<Vec<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// What the table was built for ([`key`]).
    pub key: String,
    /// The push in words.
    pub push: String,
    pub times: Vec<f64>,
    pub features: Vec<FeatureTable>,
}

/// The fingerprint of a problem's push, without the readings' `u`: a
/// 64-bit FNV-1a hash of the parsed scenario (every field, in its `Debug`
/// form, which prints numbers exactly; the nominal contact and the
/// sampling normalised), the reading times, the searched edge and the
/// pushcore version. A field added to the scenario later is covered too.
pub fn key(problem: &Problem) -> String {
    let mut sc = problem.scenario.clone();
    sc.contact.edge = 0;
    sc.contact.s = 0.0;
    sc.sample_rate = 1.0;
    let text = format!(
        "pushcore {}; {:?}; times {:?}; edge {:?}{}",
        env!("CARGO_PKG_VERSION"),
        sc,
        problem.times(),
        problem.edge,
        // Contact tables keep their keys; a force-direction table differs.
        match problem.measurement {
            crate::readings::Measurement::Contact => "",
            crate::readings::Measurement::ForceDirection => "; force_direction",
        }
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A short description of the push, stored in the file for people.
fn describe(problem: &Problem) -> String {
    let sc = &problem.scenario;
    let finger = match sc.finger {
        crate::geometry::Finger::Disk { .. } => "disk",
        crate::geometry::Finger::Ellipse { .. } => "ellipse",
        crate::geometry::Finger::Line { .. } => "line",
    };
    let object = match &sc.object.shape {
        crate::geometry::ObjectShape::Polygon(p) => format!("{}-gon", p.vertices.len()),
        crate::geometry::ObjectShape::Ellipse { .. } => "ellipse".to_string(),
    };
    format!(
        "{finger} finger, {object} object, support friction {}, contact.u {}, readings at {:?} s",
        sc.support_friction,
        problem.u0(),
        problem.times()
    )
}

impl Table {
    /// Tabulates the problem's push over `resolution` grid points per
    /// feature (cell midpoints on an edge, an even grid on an ellipse);
    /// `None`: [`DEFAULT_EDGE_RESOLUTION`] or [`DEFAULT_ELLIPSE_RESOLUTION`].
    /// One simulation per grid point, in parallel when the problem says so.
    pub fn build(problem: &Problem, resolution: Option<usize>) -> Result<Table> {
        let periodic = matches!(Domain::of(problem, 0), Domain::Periodic);
        let n = resolution.unwrap_or(if periodic { DEFAULT_ELLIPSE_RESOLUTION } else { DEFAULT_EDGE_RESOLUTION });
        if !(4..=1_000_000).contains(&n) {
            return Err(Error::invalid("resolution", format!("must be between 4 and 1000000, got {n}")));
        }
        let grid: Vec<(usize, f64)> = problem
            .features()
            .into_iter()
            .flat_map(|f| {
                let dom = Domain::of(problem, f);
                let s: Vec<f64> = match dom {
                    Domain::Periodic => (0..n)
                        .map(|j| -std::f64::consts::PI + 2.0 * std::f64::consts::PI * j as f64 / n as f64)
                        .collect(),
                    Domain::Interval { .. } => dom.guesses(n),
                };
                s.into_iter().map(move |s| (f, s))
            })
            .collect();
        let rows =
            pmap(problem.options.parallel, &grid, |&(f, s)| Shooter::new(problem).shoot(f, s, Horizon::All).reached());
        let mut features: Vec<FeatureTable> = Vec::new();
        for (&(f, s), u) in grid.iter().zip(rows) {
            match features.last_mut() {
                Some(ft) if ft.feature == f => {
                    ft.s.push(s);
                    ft.u.push(u);
                }
                _ => features.push(FeatureTable { feature: f, s: vec![s], u: vec![u] }),
            }
        }
        Ok(Table { key: key(problem), push: describe(problem), times: problem.times(), features })
    }

    /// Grid points in the table.
    pub fn len(&self) -> usize {
        self.features.iter().map(|f| f.s.len()).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn to_json(&self) -> String {
        let feats: Vec<serde_json::Value> =
            self.features.iter().map(|f| json!({"feature": f.feature, "s": f.s, "u": f.u})).collect();
        json!({
            "format": FORMAT,
            "version": VERSION,
            "key": self.key,
            "push": self.push,
            "times": self.times,
            "features": feats,
        })
        .to_string()
    }

    pub fn from_json(text: &str, name: &str) -> Result<Table> {
        let bad =
            |why: &str| Error::invalid("observer.table", format!("{name} is not a pushsense locate table: {why}"));
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| bad(&format!("not valid JSON ({e})")))?;
        if v.get("format").and_then(|x| x.as_str()) != Some(FORMAT) {
            return Err(bad("no \"format\": \"pushsense-locate-table\""));
        }
        if v.get("version").and_then(|x| x.as_u64()) != Some(VERSION) {
            return Err(bad(&format!("unsupported version (this pushsense reads version {VERSION})")));
        }
        let key = v.get("key").and_then(|x| x.as_str()).ok_or_else(|| bad("no key"))?.to_string();
        let push = v.get("push").and_then(|x| x.as_str()).unwrap_or_default().to_string();
        let nums = |x: Option<&serde_json::Value>, what: &str| -> Result<Vec<f64>> {
            x.and_then(|a| a.as_array())
                .ok_or_else(|| bad(&format!("{what} is not a list")))?
                .iter()
                .map(|e| e.as_f64().filter(|f| f.is_finite()).ok_or_else(|| bad(&format!("{what} holds a non-number"))))
                .collect()
        };
        let times = nums(v.get("times"), "times")?;
        let mut features = Vec::new();
        for f in v.get("features").and_then(|x| x.as_array()).ok_or_else(|| bad("features is not a list"))? {
            let feature =
                f.get("feature").and_then(|x| x.as_u64()).ok_or_else(|| bad("a feature without an index"))? as usize;
            let s = nums(f.get("s"), "s")?;
            let rows = f.get("u").and_then(|x| x.as_array()).ok_or_else(|| bad("u is not a list"))?;
            let u = rows.iter().map(|r| nums(Some(r), "u")).collect::<Result<Vec<_>>>()?;
            if u.len() != s.len() || u.iter().any(|r| r.len() > times.len()) {
                return Err(bad("the rows of u do not match s and times"));
            }
            features.push(FeatureTable { feature, s, u });
        }
        Ok(Table { key, push, times, features })
    }

    pub fn save(&self, path: &str) -> Result<()> {
        std::fs::write(path, self.to_json())
            .map_err(|e| Error::invalid("observer.table", format!("cannot write {path}: {e}")))
    }

    pub fn load(path: &str) -> Result<Table> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::invalid("observer.table", format!("cannot read {path}: {e}")))?;
        Table::from_json(&text, path)
    }

    /// Refuses a problem whose push differs from the table's.
    pub fn check(&self, problem: &Problem) -> Result<()> {
        if self.key == key(problem) {
            Ok(())
        } else {
            Err(Error::invalid(
                "observer.table",
                "was built for a different push (shapes, friction, finger motion, contact.u, integrator \
                 or reading times differ); build a table for this one",
            ))
        }
    }
}

/// A starting point from the table.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Start {
    /// The misfit changes sign between `a` and `b` (`b - a` is one grid
    /// cell); `plausible`: the table does not rule out that the root there
    /// explains the other readings.
    Bracket { feature: usize, a: f64, fa: f64, b: f64, fb: f64, plausible: bool },
    /// A local minimum of the misfit's size, or the last grid point before
    /// an infeasible one: Newton from there.
    Point { feature: usize, s: f64 },
}

/// Whether the root in the cell `(j, k)` (first-reading misfits `dj`, `dk`)
/// may explain the later readings: at the linear estimate of the root, the
/// table's interpolated `u` at every later reading must be within
/// `2 |second difference| + 10 accept` of the reading. Linear interpolation
/// errs by at most an eighth of the second difference across a cell, so
/// the margin is sixteen times the interpolation error. Rows that did not
/// reach every reading (or a cell at the end of the grid) cannot be judged
/// and count as plausible.
#[allow(clippy::too_many_arguments)]
fn explains_later_readings(
    problem: &Problem,
    ft: &FeatureTable,
    j: usize,
    k: usize,
    dj: f64,
    dk: f64,
    before: Option<usize>,
    after: Option<usize>,
) -> bool {
    let m = problem.readings.len();
    let full = |i: usize| ft.u[i].len() == m;
    if m < 2 || !full(j) || !full(k) {
        return true;
    }
    let w = if dj == dk { 0.5 } else { dj / (dj - dk) };
    let accept = problem.options.accept(m);
    for (r, reading) in problem.readings.iter().enumerate().skip(1) {
        let (uj, uk) = (ft.u[j][r], ft.u[k][r]);
        let est = uj + w * problem.misfit(uk, uj);
        let mut curv: f64 = 0.0;
        for (a, b, c) in [(before, Some(j), Some(k)), (Some(j), Some(k), after)] {
            if let (Some(a), Some(b), Some(c)) = (a, b, c) {
                if full(a) && full(c) {
                    curv = curv
                        .max((problem.misfit(ft.u[a][r], ft.u[b][r]) - problem.misfit(ft.u[b][r], ft.u[c][r])).abs());
                    continue;
                }
            }
            return true;
        }
        if problem.misfit(est, reading.u).abs() > 2.0 * curv + 10.0 * accept {
            return false;
        }
    }
    true
}

/// The table's starting points for the first reading `u1`.
fn starts(problem: &Problem, t: &Table) -> Vec<Start> {
    let Some(r1) = problem.readings.first() else { return Vec::new() };
    let mut out = Vec::new();
    for ft in &t.features {
        let dom = Domain::of(problem, ft.feature);
        let periodic = matches!(dom, Domain::Periodic);
        let n = ft.s.len();
        let d: Vec<Option<f64>> = ft.u.iter().map(|u| u.first().map(|&p| problem.misfit(p, r1.u))).collect();
        let next = |j: usize| {
            if j + 1 < n {
                Some(j + 1)
            } else if periodic && n > 1 {
                Some(0)
            } else {
                None
            }
        };
        let prev = |j: usize| {
            if j > 0 {
                Some(j - 1)
            } else if periodic && n > 1 {
                Some(n - 1)
            } else {
                None
            }
        };
        let at = |j: Option<usize>| j.and_then(|j| d[j]);
        let crosses = |j: usize| -> bool {
            match (d[j], at(next(j))) {
                // A sign change, not a jump of the wrapped misfit through +-pi.
                (Some(a), Some(b)) => a * b <= 0.0 && (a - b).abs() < 1.0,
                _ => false,
            }
        };
        for (j, &dj) in d.iter().enumerate().take(n) {
            let Some(dj) = dj else { continue };
            if crosses(j) {
                if let (Some(k), Some(dk)) = (next(j), at(next(j))) {
                    let b = ft.s[j] + dom.diff(ft.s[j], ft.s[k]);
                    let plausible = explains_later_readings(problem, ft, j, k, dj, dk, prev(j), next(k));
                    out.push(Start::Bracket { feature: ft.feature, a: ft.s[j], fa: dj, b, fb: dk, plausible });
                }
                continue;
            }
            if prev(j).is_some_and(crosses) {
                continue;
            }
            match (at(prev(j)), at(next(j))) {
                // A local minimum of |misfit| that may hide a pair of roots.
                (Some(dp), Some(dn)) => {
                    let dip = dj.abs() < dp.abs() && dj.abs() <= dn.abs();
                    if dip && dj.abs() <= 2.0 * (dj - dp).abs().max((dn - dj).abs()) {
                        out.push(Start::Point { feature: ft.feature, s: ft.s[j] });
                    }
                }
                // The last feasible point before an infeasible one, heading
                // for a root: the root may lie between.
                (Some(o), None) | (None, Some(o)) => {
                    if dj.abs() < o.abs() && dj.abs() <= 2.0 * (dj - o).abs() {
                        out.push(Start::Point { feature: ft.feature, s: ft.s[j] });
                    }
                }
                (None, None) => {}
            }
        }
    }
    out
}

/// Locates the initial contact from a table built for this problem's push.
pub fn locate_with_table(problem: &Problem, t: &Table) -> Result<Located> {
    t.check(problem)?;
    let mut st = starts(problem, t);
    // Refine only the brackets the table cannot rule out, unless it rules
    // out all of them (readings noisier than declared, say).
    let keep = |s: &Start| !matches!(s, Start::Bracket { plausible: false, .. });
    let mut screened = 0;
    if st.iter().any(|s| matches!(s, Start::Bracket { plausible: true, .. })) {
        screened = st.iter().filter(|s| !keep(s)).count();
        st.retain(keep);
    }
    let results = pmap(problem.options.parallel, &st, |s| {
        let mut sh = Shooter::new(problem);
        let out = match *s {
            Start::Bracket { feature, a, fa, b, fb, .. } => {
                (feature, bracketed(&mut sh, feature, (a, fa), (b, fb), false, problem.options.tol(), None))
            }
            Start::Point { feature, s } => (feature, newton_two_phase(&mut sh, feature, s)),
        };
        (out, sh.sims, sh.coarse_sims, sh.rhs)
    });
    let mut stats = LocateStats { starts: st.len(), screened, ..LocateStats::default() };
    let mut roots = Vec::new();
    for ((f, out), sims, csims, rhs) in results {
        stats.simulations += sims;
        stats.coarse_simulations += csims;
        stats.rhs_evaluations += rhs;
        match out {
            ShotOutcome::Root { s, misfit, .. } => roots.push(Root { feature: f, s, misfit }),
            ShotOutcome::Infeasible(why) => *stats.infeasible_starts.entry(why).or_insert(0) += 1,
            ShotOutcome::NoRoot(_) => stats.no_root += 1,
        }
    }
    Ok(finish(problem, roots, Vec::new(), stats, LocateMethod::Table))
}
