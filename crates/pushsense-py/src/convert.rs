//! Conversion between Python and the core. In: any Python object as a
//! loosely typed [`Value`] tree, which pushcore checks with errors naming
//! the field. Out: each core result type has one conversion to a dict,
//! [`ToPyDict`], and trajectory columns become numpy arrays.

use crate::errors::field_error;
use numpy::PyArray1;
use pushcore::scenario::Value;
use pushcore::simulate::Column;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::collections::BTreeMap;

/// A core value as a Python dict: the one conversion of each result type.
pub(crate) trait ToPyDict {
    fn to_py_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>>;
}

/// A list of dicts, one per item.
pub(crate) fn dict_list<'py, T: ToPyDict>(py: Python<'py>, items: &[T]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for item in items {
        out.append(item.to_py_dict(py)?)?;
    }
    Ok(out)
}

/// A trajectory column: a float or int numpy array, or a list of names.
pub(crate) fn column<'py>(py: Python<'py>, c: Column<'_>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match c {
        Column::Float(v) => PyArray1::from_slice(py, v).into_any(),
        Column::Int(v) => PyArray1::from_slice(py, v).into_any(),
        Column::Mode(v) => PyList::new(py, v.iter().map(|m| m.as_str()))?.into_any(),
        Column::Feature(v) => PyList::new(py, v.iter().map(|f| f.as_str()))?.into_any(),
    })
}

/// An optional feature index as Python sees it: -1 for none (an ellipse).
pub(crate) fn feature_index(e: Option<usize>) -> i64 {
    e.map_or(-1, |e| e as i64)
}

/// A Python object as an input tree whose root is called `root` in errors
/// (the root's entries are named by their own keys: `finger.radius`).
pub(crate) fn to_tree(obj: &Bound<'_, PyAny>, root: &str) -> PyResult<Value> {
    walk(obj, "", root)
}

/// A Python object as the input tree at `path` (entries `path.key`, `path[i]`).
pub(crate) fn to_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    walk(obj, path, path)
}

fn walk(obj: &Bound<'_, PyAny>, path: &str, root: &str) -> PyResult<Value> {
    let here = if path.is_empty() { root } else { path };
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
                let key = k.repr().map(|r| r.to_string()).unwrap_or_default();
                field_error(here, &format!("keys must be strings, got {key}"))
            })?;
            let sub = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
            m.insert(key, walk(&v, &sub, root)?);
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
            items.push(walk(&item?, &format!("{here}[{i}]"), root)?);
        }
        return Ok(Value::List(items));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Value::Num(x));
    }
    let tname = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    Err(field_error(here, &format!("unsupported type {tname}")))
}
