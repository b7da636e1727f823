//! The `sphfluid` Python module: sph-core's scenes and simulation and sph-render's images and
//! surfaces, with numpy arrays in and out. No physics lives here.

mod arrays;
mod errors;
mod render;
mod scene;
mod simulation;
mod study;
mod view;

use pyo3::prelude::*;

/// Counts this module's heap allocations, so that a study run can report its peak memory.
#[global_allocator]
static ALLOCATOR: peak_alloc::PeakAlloc = peak_alloc::PeakAlloc;

/// The compiled part of the `sphfluid` package.
#[pymodule]
fn _sphfluid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The exception classes are Python's (`errors::exceptions` imports them when first raised):
    // importing them here makes a broken installation fail at `import sphfluid` with an
    // ImportError, never later inside a call.
    m.py().import("sphfluid.errors")?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<render::PyRenderer>()?;
    m.add_function(wrap_pyfunction!(render::surface, m)?)?;
    m.add_function(wrap_pyfunction!(render::save_png, m)?)?;
    m.add_function(wrap_pyfunction!(view::view, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_cases, m)?)?;
    m.add_function(wrap_pyfunction!(study::run_study_case, m)?)?;
    Ok(())
}
