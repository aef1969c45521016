//! Binding of `pushcore::simulate` and `pushcore::batch`: one push or a
//! batch (the GIL released), each trajectory converted by walking the core's
//! one list of columns.

use crate::convert::{column, dict_list, ToPyDict};
use crate::errors::{detached, released, to_py};
use crate::scenario::CoreScenario;
use pushcore::batch;
use pushcore::scenario::Scenario;
use pushcore::simulate::{Event, FeatureRef, SimStats, Trajectory};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

impl ToPyDict for Trajectory {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, c) in self.columns() {
            d.set_item(name, column(py, c)?)?;
        }
        d.set_item("events", dict_list(py, &self.events)?)?;
        d.set_item("status", self.status)?;
        d.set_item("message", &self.message)?;
        d.set_item("warnings", &self.warnings)?;
        d.set_item("stats", self.stats.to_py_dict(py)?)?;
        Ok(d)
    }
}

impl ToPyDict for Event {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", self.t)?;
        d.set_item("kind", self.kind.as_str())?;
        d.set_item("edge", self.edge)?;
        if let Some((name, f)) = self.named_feature() {
            d.set_item(name, f)?;
        }
        // Off an edge (s) or off contact (u) the entry is left out, not NaN:
        // events compare equal by value.
        if !self.u.is_nan() {
            d.set_item("u", self.u)?;
        }
        if !self.s.is_nan() {
            d.set_item("s", self.s)?;
        }
        if let Some(m) = self.mode {
            d.set_item("mode", m.as_str())?;
        }
        d.set_item("from", self.from.to_py_dict(py)?)?;
        d.set_item("to", self.to.to_py_dict(py)?)?;
        let [x, y, theta, vx, vy, omega] = self.state;
        for (k, v) in [("x", x), ("y", y), ("theta", theta), ("vx", vx), ("vy", vy), ("omega", omega)] {
            d.set_item(k, v)?;
        }
        if let Some([vx, vy, omega]) = self.before {
            let b = PyDict::new(py);
            b.set_item("vx", vx)?;
            b.set_item("vy", vy)?;
            b.set_item("omega", omega)?;
            d.set_item("before", b)?;
        }
        if let Some(f) = self.second {
            d.set_item("second", f.to_py_dict(py)?)?;
        }
        if let Some(j) = self.impulse {
            d.set_item("impulse", j.magnitude)?;
            d.set_item("impulse_normal", j.normal)?;
            d.set_item("impulse_tangential", j.tangential)?;
        }
        Ok(d)
    }
}

impl ToPyDict for FeatureRef {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("feature", self.feature.as_str())?;
        d.set_item("edge", self.edge)?;
        d.set_item("vertex", self.vertex)?;
        Ok(d)
    }
}

impl ToPyDict for SimStats {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("n_rhs", self.n_rhs)?;
        d.set_item("n_steps", self.n_steps)?;
        d.set_item("n_rejected", self.n_rejected)?;
        d.set_item("max_drift", self.max_drift)?;
        Ok(d)
    }
}

/// Simulates one scenario (GIL released); returns a dict of numpy arrays.
#[pyfunction]
fn simulate<'py>(py: Python<'py>, scenario: &CoreScenario) -> PyResult<Bound<'py, PyDict>> {
    let sc = &scenario.inner;
    let tr = detached(py, || pushcore::simulate::simulate(sc))?;
    tr.to_py_dict(py)
}

/// Simulates a batch on all cores with the GIL released. `parallel=False`
/// runs the serial loop (same results, for comparison). A scenario that fails
/// its setup gives its exception (a `FieldError` naming the field) in place
/// of a result.
#[pyfunction]
#[pyo3(signature = (scenarios, parallel = true))]
fn simulate_many<'py>(
    py: Python<'py>,
    scenarios: Vec<PyRef<'py, CoreScenario>>,
    parallel: bool,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let inner: Vec<Scenario> = scenarios.iter().map(|s| s.inner.clone()).collect();
    let results =
        released(py, || if parallel { batch::simulate_many(&inner) } else { batch::simulate_serial(&inner) })?;
    results
        .iter()
        .map(|r| match r {
            Ok(tr) => tr.to_py_dict(py).map(|d| d.into_any()),
            Err(e) => Ok(to_py(e.clone()).into_value(py).into_bound(py).into_any()),
        })
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_many, m)?)?;
    let columns = Trajectory::column_kinds();
    m.add("TRAJECTORY_ARRAYS", PyTuple::new(m.py(), columns.iter().map(|(name, _)| *name))?)?;
    m.add("TRAJECTORY_COLUMNS", PyTuple::new(m.py(), columns.iter().map(|(name, k)| (*name, k.as_str())))?)?;
    Ok(())
}
