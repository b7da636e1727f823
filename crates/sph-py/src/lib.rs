//! Python bindings for sphfluid (the module `sphfluid._sphfluid`). Filled in by the Python issue.

use pyo3::prelude::*;

/// The compiled part of the `sphfluid` Python package.
#[pymodule]
fn _sphfluid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
