//! Binding of the initial-pose observer (`pushcore::locate`) and of the
//! Table 3 experiment: problem trees in, plain dicts out, the GIL released
//! around the work, errors through the crate's one mapping.

use super::{guarded, to_py, to_value};
use pushcore::experiments::table3::{self, Row, Sensing, Table3TestResult};
use pushcore::locate::{table::Table, Candidate, Located, Pose, Problem};
use pushcore::scenario::Value;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn parse_problem(problem: &Bound<'_, PyAny>) -> PyResult<Problem> {
    let v = to_value(problem, "")?;
    let Value::Map(_) = &v else {
        return Err(pyo3::exceptions::PyValueError::new_err("problem: must be a mapping"));
    };
    guarded(|| Problem::from_value(&v))?.map_err(to_py)
}

fn pose_dict<'py>(py: Python<'py>, p: &Pose) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x", p.x)?;
    d.set_item("y", p.y)?;
    d.set_item("theta", p.theta)?;
    Ok(d)
}

fn edge_out(e: Option<usize>) -> i64 {
    e.map_or(-1, |e| e as i64)
}

fn candidate_dict<'py>(py: Python<'py>, c: &Candidate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("edge", edge_out(c.edge))?;
    d.set_item("s", c.s)?;
    d.set_item("residual", c.residual)?;
    d.set_item("pose", pose_dict(py, &c.pose)?)?;
    d.set_item("consistent", c.consistent)?;
    d.set_item("misfits", c.misfits.clone())?;
    let twins = PyList::empty(py);
    for t in &c.symmetric_to {
        let td = PyDict::new(py);
        td.set_item("edge", edge_out(t.edge))?;
        td.set_item("s", t.s)?;
        td.set_item("residual", t.residual)?;
        td.set_item("pose", pose_dict(py, &t.pose)?)?;
        twins.append(td)?;
    }
    d.set_item("symmetric_to", twins)?;
    Ok(d)
}

fn located_dict<'py>(py: Python<'py>, r: &Located) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let cands = PyList::empty(py);
    for c in &r.candidates {
        cands.append(candidate_dict(py, c)?)?;
    }
    d.set_item("candidates", cands)?;
    d.set_item("ambiguous", r.ambiguous)?;
    d.set_item("success", r.success)?;
    d.set_item("message", &r.message)?;
    d.set_item("accept", r.accept)?;
    d.set_item("method", r.method.as_str())?;
    let st = PyDict::new(py);
    let s = &r.stats;
    st.set_item("starts", s.starts)?;
    let inf = PyDict::new(py);
    for (k, n) in &s.infeasible_starts {
        inf.set_item(*k, *n)?;
    }
    st.set_item("infeasible_starts", inf)?;
    st.set_item("no_root", s.no_root)?;
    st.set_item("probes", s.probes)?;
    st.set_item("brackets", s.brackets)?;
    st.set_item("screened", s.screened)?;
    st.set_item("fallback", s.fallback)?;
    st.set_item("guesses_per_feature", s.guesses_per_feature)?;
    st.set_item("roots", s.roots)?;
    st.set_item("infeasible_roots", s.infeasible_roots)?;
    st.set_item("refined", s.refined)?;
    st.set_item("simulations", s.simulations)?;
    st.set_item("coarse_simulations", s.coarse_simulations)?;
    st.set_item("rhs_evaluations", s.rhs_evaluations)?;
    d.set_item("stats", st)?;
    Ok(d)
}

/// Locates the initial contact of a problem dict (GIL released).
#[pyfunction]
fn locate<'py>(py: Python<'py>, problem: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let p = parse_problem(problem)?;
    let r = py.detach(|| guarded(|| pushcore::locate::locate(&p)))?.map_err(to_py)?;
    located_dict(py, &r)
}

/// Builds the precompiled table of a problem's push and writes it to `path`.
#[pyfunction]
#[pyo3(signature = (problem, path, resolution = None))]
fn build_locate_table<'py>(
    py: Python<'py>,
    problem: &Bound<'py, PyAny>,
    path: String,
    resolution: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = parse_problem(problem)?;
    let t = py
        .detach(|| guarded(|| Table::build(&p, resolution).and_then(|t| t.save(&path).map(|_| t))))?
        .map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("path", &path)?;
    d.set_item("points", t.len())?;
    d.set_item("features", t.features.len())?;
    d.set_item("times", t.times.clone())?;
    Ok(d)
}

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    // Through Python's json module: the generated problems are small.
    let json = py.import("json")?;
    json.call_method1("loads", (v.to_string(),))
}

fn result_dict<'py>(py: Python<'py>, r: &Table3TestResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("index", r.index)?;
    d.set_item("verdict", r.verdict.as_str())?;
    d.set_item("error", r.error)?;
    d.set_item("residual", r.residual)?;
    d.set_item("runner_up", r.runner_up)?;
    d.set_item("candidates", r.candidates)?;
    d.set_item("simulations", r.simulations)?;
    d.set_item("rhs_evaluations", r.rhs_evaluations)?;
    d.set_item("redraws", r.generated.redraws)?;
    d.set_item("noise", r.generated.noise)?;
    d.set_item("bias", r.generated.bias)?;
    d.set_item("strict", r.strict)?;
    d.set_item("ambiguous", r.ambiguous)?;
    d.set_item("explained", r.explained)?;
    d.set_item("position_error", r.position_error)?;
    d.set_item("angle_error", r.angle_error)?;
    d.set_item("readings", r.generated.problem["readings"].as_array().map_or(0, |a| a.len()))?;
    d.set_item("true_edge", edge_out(r.generated.edge))?;
    d.set_item("true_s", r.generated.s)?;
    d.set_item("problem", json_to_py(py, &r.generated.problem)?)?;
    Ok(d)
}

/// Runs tests `start .. start + count` of a Table 3 row (GIL released);
/// a list of result dicts, in index order, identical serial or parallel.
#[pyfunction]
#[pyo3(signature = (row, seed, start, count, parallel = true, noise = 0.0, bias = 0.0, rate = 0.0))]
#[allow(clippy::too_many_arguments)]
fn table3_run<'py>(
    py: Python<'py>,
    row: &str,
    seed: u64,
    start: usize,
    count: usize,
    parallel: bool,
    noise: f64,
    bias: f64,
    rate: f64,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let row = Row::from_key(row).map_err(to_py)?;
    let sensing = Sensing { noise, bias, rate };
    let results = py.detach(|| guarded(|| table3::run(row, seed, start, count, parallel, sensing)))?;
    results.iter().map(|r| r.as_ref().map_err(|e| to_py(e.clone())).and_then(|r| result_dict(py, r))).collect()
}

/// The rows of Table 3: key, name, finger, object, support friction and
/// the paper's tests and successes.
#[pyfunction]
fn table3_rows<'py>(py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    Row::ALL
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("key", r.key())?;
            d.set_item("name", r.name())?;
            d.set_item("support_friction", r.support_friction())?;
            d.set_item("paper_tests", r.paper().tests)?;
            d.set_item("paper_successes", r.paper().successes)?;
            Ok(d)
        })
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(locate, m)?)?;
    m.add_function(wrap_pyfunction!(build_locate_table, m)?)?;
    m.add_function(wrap_pyfunction!(table3_run, m)?)?;
    m.add_function(wrap_pyfunction!(table3_rows, m)?)?;
    m.add("POSE_CRITERION", table3::POSE_CRITERION)?;
    Ok(())
}
