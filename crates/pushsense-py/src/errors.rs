//! Errors: the `FieldError` exception, and the one mapping from core errors
//! (and panics, which are bugs) to Python exceptions.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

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

/// Runs core code with the GIL held, a panic [`guarded`] and its error
/// mapped by [`to_py`].
pub(crate) fn caught<T>(f: impl FnOnce() -> pushcore::Result<T>) -> PyResult<T> {
    guarded(f)?.map_err(to_py)
}

/// Runs core code that cannot fail with the GIL released, a panic
/// [`guarded`].
pub(crate) fn released<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| guarded(f))
}

/// Runs core code with the GIL released, a panic [`guarded`] and its error
/// mapped by [`to_py`].
pub(crate) fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> pushcore::Result<T> + Send) -> PyResult<T> {
    py.detach(|| guarded(f))?.map_err(to_py)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FieldError", m.py().get_type::<FieldError>())
}
