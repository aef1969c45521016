//! Binding of the object and its support-friction integrals
//! (`pushcore::geometry::Object`, `pushcore::friction`): inputs checked by
//! the core, numbers out.

use crate::convert::{to_value, ToPyDict};
use crate::errors::caught;
use numpy::PyArray1;
use pushcore::geometry::Object;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Points of the outline `object_properties` returns.
const OUTLINE_POINTS: usize = 128;

impl ToPyDict for Object {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("area", self.mass.area)?;
        d.set_item("rho", self.mass.rho)?;
        d.set_item("mass", self.mass.mass)?;
        let c = self.input_centroid();
        d.set_item("centroid", (c.x, c.y))?;
        d.set_item("convex", self.is_convex())?;
        d.set_item("outline", self.outline(OUTLINE_POINTS).iter().map(|p| (p.x, p.y)).collect::<Vec<_>>())?;
        Ok(d)
    }
}

/// The seed paper's I1 (2-vector) and I2 (eq 18) for an object dict, centroid
/// velocity `v` and angular velocity `omega` in the object's centroid frame.
#[pyfunction]
fn friction_integrals<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    omega: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
    let (obj, v, omega) = (to_value(obj, "object")?, to_value(v, "v")?, to_value(omega, "omega")?);
    let fi = caught(|| pushcore::scenario::friction_integrals_value(&obj, &v, &omega))?;
    Ok((PyArray1::from_slice(py, &[fi.i1.x, fi.i1.y]), fi.i2))
}

/// Area, centroid (input frame), radius of gyration and outline (centroid
/// frame) of an object dict.
#[pyfunction]
fn object_properties<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let v = to_value(obj, "object")?;
    let object = caught(|| Object::from_value(&v))?;
    object.to_py_dict(py)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(friction_integrals, m)?)?;
    m.add_function(wrap_pyfunction!(object_properties, m)?)
}
