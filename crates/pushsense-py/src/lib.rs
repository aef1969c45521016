//! pushsense._core: the PyO3 binding of pushcore, one file per core module.
//! The binding holds no logic of its own: Python objects go in as a loosely
//! typed tree (`convert`), checked by pushcore with errors naming the field
//! (`errors`: the one mapping to `FieldError`), and results come out through
//! one conversion per core type, with the GIL released around the work.

use pyo3::prelude::*;

mod convert;
mod errors;
mod experiments;
mod friction;
mod locate;
mod observe;
mod scenario;
mod simulate;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    scenario::register(m)?;
    simulate::register(m)?;
    friction::register(m)?;
    locate::register(m)?;
    experiments::register(m)?;
    observe::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
