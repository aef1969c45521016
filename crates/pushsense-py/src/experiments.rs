//! Binding of the paper's Table 3 experiment (`pushcore::experiments`): a
//! row's tests run in the core (GIL released), one dict per result.

use crate::convert::{feature_index, to_value, ToPyDict};
use crate::errors::{detached, released, to_py};
use pushcore::experiments::friction;
use pushcore::experiments::table3::{self, Protocol, Row, Sensing, Table3TestResult};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    // Through Python's json module: the generated problems are small.
    let json = py.import("json")?;
    json.call_method1("loads", (v.to_string(),))
}

impl ToPyDict for Table3TestResult {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("index", self.index)?;
        d.set_item("verdict", self.verdict.as_str())?;
        d.set_item("error", self.error)?;
        d.set_item("residual", self.residual)?;
        d.set_item("runner_up", self.runner_up)?;
        d.set_item("candidates", self.candidates)?;
        d.set_item("simulations", self.simulations)?;
        d.set_item("rhs_evaluations", self.rhs_evaluations)?;
        d.set_item("redraws", self.generated.redraws)?;
        d.set_item("noise", self.generated.noise)?;
        d.set_item("bias", self.generated.bias)?;
        d.set_item("strict", self.strict)?;
        d.set_item("ambiguous", self.ambiguous)?;
        d.set_item("explained", self.explained)?;
        d.set_item("position_error", self.position_error)?;
        d.set_item("angle_error", self.angle_error)?;
        d.set_item("readings", self.generated.problem["readings"].as_array().map_or(0, |a| a.len()))?;
        d.set_item("true_edge", feature_index(self.generated.edge))?;
        d.set_item("true_s", self.generated.s)?;
        d.set_item("corners", self.handover.corners)?;
        d.set_item("breaks", self.handover.breaks)?;
        d.set_item("gap_readings", self.handover.gap_readings)?;
        d.set_item("through", self.through)?;
        d.set_item("problem", json_to_py(py, &self.generated.problem)?)?;
        Ok(d)
    }
}

impl ToPyDict for Row {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("key", self.key())?;
        d.set_item("name", self.name())?;
        d.set_item("support_friction", self.support_friction())?;
        d.set_item("paper_tests", self.paper().tests)?;
        d.set_item("paper_successes", self.paper().successes)?;
        Ok(d)
    }
}

/// Runs tests `start .. start + count` of a Table 3 row (GIL released);
/// a list of result dicts, in index order, identical serial or parallel.
#[pyfunction]
#[pyo3(signature = (row, seed, start, count, parallel = true, noise = 0.0, bias = 0.0, rate = 0.0, protocol = "paper"))]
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
    protocol: &str,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let row = Row::from_key(row).map_err(to_py)?;
    let protocol = Protocol::from_key(protocol).map_err(to_py)?;
    let sensing = Sensing { noise, bias, rate };
    let results = released(py, || table3::run_in(row, seed, start, count, parallel, sensing, protocol))?;
    results.iter().map(|r| r.as_ref().map_err(|e| to_py(e.clone())).and_then(|r| r.to_py_dict(py))).collect()
}

/// The rows of Table 3: key, name, support friction and the paper's tests
/// and successes.
#[pyfunction]
fn table3_rows<'py>(py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    Row::ALL.iter().map(|r| r.to_py_dict(py)).collect()
}

/// The friction study's test `index` of `row` at contact friction `mu_c`
/// (`pushcore::experiments::friction`): `{"scenario", "true_edge",
/// "true_s", "redraws"}`, the scenario sampled at `rate` Hz for a sensor.
#[pyfunction]
fn friction_push<'py>(
    py: Python<'py>,
    row: &str,
    seed: u64,
    index: usize,
    mu_c: f64,
    rate: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let row = friction::Row::from_key(row).map_err(to_py)?;
    let g = detached(py, || friction::generate(row, seed, index, mu_c, rate))?;
    let d = PyDict::new(py);
    d.set_item("scenario", json_to_py(py, &g.scenario)?)?;
    d.set_item("true_edge", feature_index(g.edge))?;
    d.set_item("true_s", g.s)?;
    d.set_item("redraws", g.redraws)?;
    Ok(d)
}

/// Locates the friction study's test `index` from `readings` (a sensor's
/// stream) and judges it (GIL released); `measurement`: the
/// `observer.measurement` to set, `None` to follow the stream.
#[pyfunction]
#[pyo3(signature = (row, seed, index, mu_c, rate, readings, measurement = None))]
#[allow(clippy::too_many_arguments)]
fn friction_locate<'py>(
    py: Python<'py>,
    row: &str,
    seed: u64,
    index: usize,
    mu_c: f64,
    rate: f64,
    readings: &Bound<'py, PyAny>,
    measurement: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let row = friction::Row::from_key(row).map_err(to_py)?;
    let tree = to_value(readings, "readings")?;
    let r = detached(py, || friction::run_test(row, seed, index, mu_c, rate, &tree, measurement.as_deref()))?;
    let d = r.to_py_dict(py)?;
    d.del_item("problem")?;
    Ok(d)
}

/// The friction study's GHO test `index` of `row` (Table 1's protocol at
/// contact friction `mu_c`): the scenario tree, sampled at `rate`, and its
/// redraws.
#[pyfunction]
fn friction_gho_push<'py>(
    py: Python<'py>,
    row: &str,
    seed: u64,
    index: usize,
    mu_c: f64,
    rate: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let row = friction::GhoRow::from_key(row).map_err(to_py)?;
    let (sc, redraws) = detached(py, || friction::gho_push(row, seed, index, mu_c, rate))?;
    let d = PyDict::new(py);
    d.set_item("scenario", json_to_py(py, &sc)?)?;
    d.set_item("redraws", redraws)?;
    Ok(d)
}

/// Observes the friction study's GHO test from `readings` (a sensor's
/// stream) on the known edge and judges it (GIL released); `measurement`:
/// the `observer.measurement` to set, `None` to follow the stream.
#[pyfunction]
#[pyo3(signature = (row, seed, index, mu_c, rate, readings, measurement = None))]
#[allow(clippy::too_many_arguments)]
fn friction_gho<'py>(
    py: Python<'py>,
    row: &str,
    seed: u64,
    index: usize,
    mu_c: f64,
    rate: f64,
    readings: &Bound<'py, PyAny>,
    measurement: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let row = friction::GhoRow::from_key(row).map_err(to_py)?;
    let tree = to_value(readings, "readings")?;
    let r = detached(py, || friction::run_gho_test(row, seed, index, mu_c, rate, &tree, measurement.as_deref()))?;
    let d = PyDict::new(py);
    d.set_item("index", index)?;
    d.set_item("outcome", r.outcome.as_str())?;
    d.set_item("time", r.time)?;
    d.set_item("edge", r.edge)?;
    d.set_item("n_vertices", r.n_vertices)?;
    d.set_item("edge_length", r.edge_length)?;
    d.set_item("redraws", r.redraws)?;
    Ok(d)
}

/// The friction study's GHO rows' keys (Table 1's a_F 0 and 2.5 cm/s^2).
#[pyfunction]
fn friction_gho_rows() -> Vec<&'static str> {
    friction::GhoRow::ALL.iter().map(|r| r.key()).collect()
}

/// The friction study's locate rows: key, name, support friction.
#[pyfunction]
fn friction_rows<'py>(py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    friction::Row::ALL
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("key", r.key())?;
            d.set_item("name", r.name())?;
            d.set_item("support_friction", r.support_friction())?;
            Ok(d)
        })
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(friction_push, m)?)?;
    m.add_function(wrap_pyfunction!(friction_locate, m)?)?;
    m.add_function(wrap_pyfunction!(friction_rows, m)?)?;
    m.add_function(wrap_pyfunction!(friction_gho_push, m)?)?;
    m.add_function(wrap_pyfunction!(friction_gho, m)?)?;
    m.add_function(wrap_pyfunction!(friction_gho_rows, m)?)?;
    m.add("FRICTION_FINGER_RADIUS", friction::FINGER_RADIUS)?;
    m.add_function(wrap_pyfunction!(table3_run, m)?)?;
    m.add_function(wrap_pyfunction!(table3_rows, m)?)?;
    m.add("POSE_CRITERION", table3::POSE_CRITERION)
}
