//! pushsense._core: the PyO3 binding of pushcore. All conversion lives here:
//! Python objects in (as a loosely typed tree, checked by pushcore with
//! errors naming the field), numpy arrays out, pushcore errors to Python
//! exceptions in one place, and the GIL released around the numerical work.

use numpy::PyArray1;
use pushcore::scenario::{Scenario, Value};
use pushcore::simulate::Trajectory;
use pushcore::{batch, Vec2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

mod locate;
mod observe;

pyo3::create_exception!(
    _core,
    FieldError,
    PyValueError,
    "Bad input: a ValueError whose `field` names the offending field (a dotted path such as \
     `finger.radius` or `readings.t[3]`) and whose `reason` says what is wrong with it."
);

/// A `FieldError` for `field`, with `str(e)` = "field: reason".
pub(crate) fn field_error(field: &str, reason: &str) -> PyErr {
    let err = FieldError::new_err(format!("{field}: {reason}"));
    Python::attach(|py| {
        let v = err.value(py);
        // Setting attributes on a fresh exception instance cannot fail in practice;
        // if it did, the message still names the field.
        let _ = v.setattr("field", field);
        let _ = v.setattr("reason", reason);
    });
    err
}

/// The one mapping from core errors to Python exceptions.
pub(crate) fn to_py(e: pushcore::Error) -> PyErr {
    match e {
        pushcore::Error::Invalid { field, message } => field_error(&field, &message),
        pushcore::Error::Numerical(_) => PyRuntimeError::new_err(e.to_string()),
    }
}

/// Runs core code, turning a panic (a bug) into RuntimeError rather than
/// letting `PanicException` (which `except Exception` misses) escape.
pub(crate) fn guarded<T>(f: impl FnOnce() -> T) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        PyRuntimeError::new_err(format!("internal error in pushcore (please report): {msg}"))
    })
}

/// Python object -> input tree; `path` names the position for errors.
fn to_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    let here = || if path.is_empty() { "scenario".to_string() } else { path.to_string() };
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() || obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Num(obj.extract::<f64>()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::Str(s.to_str()?.to_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = BTreeMap::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyValueError::new_err(format!(
                    "{}: keys must be strings, got {}",
                    here(),
                    k.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })?;
            let sub = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            m.insert(key, to_value(&v, &sub)?);
        }
        return Ok(Value::Map(m));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() || obj.hasattr("tolist")? {
        let seq = if obj.hasattr("tolist")? && !obj.is_instance_of::<PyList>() {
            obj.call_method0("tolist")?
        } else {
            obj.clone()
        };
        if let Ok(x) = seq.extract::<f64>() {
            // A numpy scalar.
            return Ok(Value::Num(x));
        }
        let mut items = Vec::new();
        for (i, item) in seq.try_iter()?.enumerate() {
            items.push(to_value(&item?, &format!("{}[{i}]", here()))?);
        }
        return Ok(Value::List(items));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Value::Num(x));
    }
    let tname = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    Err(PyValueError::new_err(format!("{}: unsupported type {tname}", here())))
}

/// A validated scenario (see `pushsense.Scenario` for the Python class).
#[pyclass(module = "pushsense._core", name = "CoreScenario", frozen)]
pub(crate) struct CoreScenario {
    pub(crate) inner: Scenario,
}

#[pyfunction]
fn parse_scenario(d: &Bound<'_, PyAny>) -> PyResult<CoreScenario> {
    let v = to_value(d, "")?;
    let inner = guarded(|| Scenario::from_value(&v))?.map_err(to_py)?;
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

fn arr<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn trajectory_dict<'py>(py: Python<'py>, tr: &Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in [
        ("t", &tr.t),
        ("u", &tr.u),
        ("s", &tr.s),
        ("x", &tr.x),
        ("y", &tr.y),
        ("theta", &tr.theta),
        ("vx", &tr.vx),
        ("vy", &tr.vy),
        ("omega", &tr.omega),
        ("finger_x", &tr.finger_x),
        ("finger_y", &tr.finger_y),
        ("normal_force", &tr.normal_force),
        ("tangential_force", &tr.tangential_force),
    ] {
        d.set_item(k, arr(py, v))?;
    }
    d.set_item("edge", PyArray1::from_slice(py, &tr.edge))?;
    d.set_item("mode", tr.mode.iter().map(|m| m.as_str()).collect::<Vec<_>>())?;
    let events = PyList::empty(py);
    for e in &tr.events {
        let ed = PyDict::new(py);
        ed.set_item("t", e.t)?;
        ed.set_item("kind", e.kind.as_str())?;
        ed.set_item("edge", e.edge)?;
        if let Some(f) = e.feature {
            ed.set_item(if e.kind.as_str() == "vertex" { "vertex" } else { "feature" }, f)?;
        }
        ed.set_item("u", e.u)?;
        ed.set_item("s", e.s)?;
        if let Some(m) = e.mode {
            ed.set_item("mode", m.as_str())?;
        }
        events.append(ed)?;
    }
    d.set_item("events", events)?;
    d.set_item("status", tr.status)?;
    d.set_item("message", &tr.message)?;
    d.set_item("warnings", &tr.warnings)?;
    let st = PyDict::new(py);
    st.set_item("n_rhs", tr.stats.n_rhs)?;
    st.set_item("n_steps", tr.stats.n_steps)?;
    st.set_item("n_rejected", tr.stats.n_rejected)?;
    st.set_item("max_drift", tr.stats.max_drift)?;
    d.set_item("stats", st)?;
    Ok(d)
}

/// Simulates one scenario (GIL released); returns a dict of numpy arrays.
#[pyfunction]
fn simulate<'py>(py: Python<'py>, scenario: &CoreScenario) -> PyResult<Bound<'py, PyDict>> {
    let sc = &scenario.inner;
    let tr = py.detach(|| guarded(|| pushcore::simulate::simulate(sc)))?.map_err(to_py)?;
    trajectory_dict(py, &tr)
}

/// Simulates a batch on all cores with the GIL released. `parallel=False`
/// runs the serial loop (same results, for comparison). A scenario that fails
/// its setup gives its ValueError message in place of a result.
#[pyfunction]
#[pyo3(signature = (scenarios, parallel = true))]
fn simulate_many<'py>(
    py: Python<'py>,
    scenarios: Vec<PyRef<'py, CoreScenario>>,
    parallel: bool,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let inner: Vec<Scenario> = scenarios.iter().map(|s| s.inner.clone()).collect();
    let results =
        py.detach(|| guarded(|| if parallel { batch::simulate_many(&inner) } else { batch::simulate_serial(&inner) }))?;
    results
        .iter()
        .map(|r| match r {
            Ok(tr) => trajectory_dict(py, tr).map(|d| d.into_any()),
            Err(e) => Ok(PyString::new(py, &e.to_string()).into_any()),
        })
        .collect()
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
    let object = parse_object(obj)?;
    let vv = match to_value(v, "v")? {
        Value::List(items) if items.len() == 2 => match (&items[0], &items[1]) {
            (Value::Num(a), Value::Num(b)) if a.is_finite() && b.is_finite() => Vec2::new(*a, *b),
            _ => return Err(PyValueError::new_err("v: must be 2 finite numbers")),
        },
        _ => return Err(PyValueError::new_err("v: must be a 2-vector")),
    };
    let w = match to_value(omega, "omega")? {
        Value::Num(x) if x.is_finite() => x,
        _ => return Err(PyValueError::new_err("omega: must be a finite number")),
    };
    let fi = guarded(|| object.friction_integrals(vv, w))?;
    Ok((PyArray1::from_slice(py, &[fi.i1.x, fi.i1.y]), fi.i2))
}

/// Area, centroid (input frame), radius of gyration and outline (centroid
/// frame) of an object dict.
#[pyfunction]
fn object_properties<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let object = parse_object(obj)?;
    let d = PyDict::new(py);
    d.set_item("area", object.mass.area)?;
    d.set_item("rho", object.mass.rho)?;
    d.set_item("mass", object.mass.mass)?;
    let c = match &object.shape {
        pushcore::geometry::ObjectShape::Polygon(p) => (p.centroid.x, p.centroid.y),
        _ => (0.0, 0.0),
    };
    d.set_item("centroid", c)?;
    d.set_item("convex", object.is_convex())?;
    d.set_item("outline", object.outline(128).iter().map(|p| (p.x, p.y)).collect::<Vec<_>>())?;
    Ok(d)
}

fn parse_object(obj: &Bound<'_, PyAny>) -> PyResult<pushcore::geometry::Object> {
    // Reuse the scenario parser's checks by parsing a minimal scenario around it.
    let v = to_value(obj, "object")?;
    let Value::Map(_) = &v else { return Err(PyValueError::new_err("object: must be a mapping")) };
    let mut root = BTreeMap::new();
    root.insert("object".to_string(), v);
    let shape_only = pushcore::scenario::parse_object_value(&Value::Map(root)).map_err(to_py)?;
    Ok(shape_only)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FieldError", m.py().get_type::<FieldError>())?;
    m.add_class::<CoreScenario>()?;
    m.add_function(wrap_pyfunction!(parse_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(friction_integrals, m)?)?;
    m.add_function(wrap_pyfunction!(object_properties, m)?)?;
    observe::register(m)?;
    locate::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
