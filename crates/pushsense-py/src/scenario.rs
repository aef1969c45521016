//! Binding of `pushcore::scenario`: a scenario dict in, a validated
//! `CoreScenario` out.

use crate::convert::to_tree;
use crate::errors::caught;
use numpy::PyArray1;
use pushcore::scenario::Scenario;
use pyo3::prelude::*;

/// A validated scenario (see `pushsense.Scenario` for the Python class).
#[pyclass(module = "pushsense._core", name = "CoreScenario", frozen)]
pub(crate) struct CoreScenario {
    pub(crate) inner: Scenario,
}

/// Validates a scenario dict; errors are `FieldError`s naming the field.
#[pyfunction]
fn parse_scenario(d: &Bound<'_, PyAny>) -> PyResult<CoreScenario> {
    let v = to_tree(d, "scenario")?;
    let inner = caught(|| Scenario::from_value(&v))?;
    Ok(CoreScenario { inner })
}

#[pymethods]
impl CoreScenario {
    /// Sample times of the scenario's trajectory.
    fn sample_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.sample_times())
    }
    /// Object outline in its centroid frame, as an (n, 2) list.
    fn object_outline(&self, n: usize) -> Vec<(f64, f64)> {
        self.inner.object.outline(n.max(8)).iter().map(|p| (p.x, p.y)).collect()
    }
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CoreScenario>()?;
    m.add_function(wrap_pyfunction!(parse_scenario, m)?)
}
