//! Binding of the initial-pose observer (`pushcore::locate`): problem trees
//! in, one dict conversion per result type out, the GIL released around the
//! work, errors through the crate's one mapping.

use crate::convert::{dict_list, feature_index, to_tree, ToPyDict};
use crate::errors::{caught, detached, field_error};
use pushcore::locate::{table::Table, Candidate, LocateStats, Located, Pose, Problem, Twin};
use pushcore::scenario::Value;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn parse_problem(problem: &Bound<'_, PyAny>) -> PyResult<Problem> {
    let v = to_tree(problem, "problem")?;
    let Value::Map(_) = &v else {
        return Err(field_error("problem", "must be a mapping"));
    };
    caught(|| Problem::from_value(&v))
}

impl ToPyDict for Pose {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("x", self.x)?;
        d.set_item("y", self.y)?;
        d.set_item("theta", self.theta)?;
        Ok(d)
    }
}

/// The start's feature, as trajectories name it: `edge` (an edge contact,
/// or the ellipse's boundary), `vertex` (a corner under a line finger),
/// `flush` (an edge flush on a line finger).
fn start_feature(vertex: Option<usize>, flush: bool) -> &'static str {
    match (vertex, flush) {
        (Some(_), _) => "vertex",
        (None, true) => "flush",
        (None, false) => "edge",
    }
}

/// `s`: NaN off an edge contact, as in trajectories.
fn start_s(vertex: Option<usize>, flush: bool, s: f64) -> f64 {
    if vertex.is_some() || flush {
        f64::NAN
    } else {
        s
    }
}

impl ToPyDict for Twin {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("edge", feature_index(self.edge))?;
        d.set_item("s", start_s(self.vertex, self.flush, self.s))?;
        d.set_item("feature", start_feature(self.vertex, self.flush))?;
        d.set_item("vertex", feature_index(self.vertex))?;
        d.set_item("residual", self.residual)?;
        d.set_item("pose", self.pose.to_py_dict(py)?)?;
        Ok(d)
    }
}

impl ToPyDict for Candidate {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("edge", feature_index(self.edge))?;
        d.set_item("s", start_s(self.vertex, self.flush, self.s))?;
        d.set_item("feature", start_feature(self.vertex, self.flush))?;
        d.set_item("vertex", feature_index(self.vertex))?;
        d.set_item("residual", self.residual)?;
        d.set_item("pose", self.pose.to_py_dict(py)?)?;
        d.set_item("consistent", self.consistent)?;
        d.set_item("misfits", &self.misfits)?;
        d.set_item("symmetric_to", dict_list(py, &self.symmetric_to)?)?;
        Ok(d)
    }
}

impl ToPyDict for LocateStats {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("starts", self.starts)?;
        let inf = PyDict::new(py);
        for (k, n) in &self.infeasible_starts {
            inf.set_item(*k, *n)?;
        }
        d.set_item("infeasible_starts", inf)?;
        d.set_item("no_root", self.no_root)?;
        d.set_item("probes", self.probes)?;
        d.set_item("brackets", self.brackets)?;
        d.set_item("screened", self.screened)?;
        d.set_item("fallback", self.fallback)?;
        d.set_item("through", self.through)?;
        d.set_item("dropouts", self.dropouts)?;
        d.set_item("guesses_per_feature", self.guesses_per_feature)?;
        d.set_item("roots", self.roots)?;
        d.set_item("infeasible_roots", self.infeasible_roots)?;
        d.set_item("refined", self.refined)?;
        d.set_item("simulations", self.simulations)?;
        d.set_item("coarse_simulations", self.coarse_simulations)?;
        d.set_item("rhs_evaluations", self.rhs_evaluations)?;
        Ok(d)
    }
}

impl ToPyDict for Located {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("candidates", dict_list(py, &self.candidates)?)?;
        d.set_item("ambiguous", self.ambiguous)?;
        d.set_item("success", self.success)?;
        d.set_item("message", &self.message)?;
        d.set_item("accept", self.accept)?;
        d.set_item("method", self.method.as_str())?;
        d.set_item("stats", self.stats.to_py_dict(py)?)?;
        Ok(d)
    }
}

impl ToPyDict for Table {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("points", self.len())?;
        d.set_item("features", self.features.len())?;
        d.set_item("times", &self.times)?;
        Ok(d)
    }
}

/// Locates the initial contact of a problem dict (GIL released).
#[pyfunction]
fn locate<'py>(py: Python<'py>, problem: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let p = parse_problem(problem)?;
    let r = detached(py, || pushcore::locate::locate(&p))?;
    r.to_py_dict(py)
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
    let t = detached(py, || Table::build(&p, resolution).and_then(|t| t.save(&path).map(|_| t)))?;
    let d = t.to_py_dict(py)?;
    d.set_item("path", &path)?;
    Ok(d)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(locate, m)?)?;
    m.add_function(wrap_pyfunction!(build_locate_table, m)?)
}
