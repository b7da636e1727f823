//! The speed–accuracy study's cases and runner, as JSON text for `sphfluid.study` (which turns
//! it into dicts and spreads the runs over an executor).

use crate::errors::{OrRaise, exceptions};
use pyo3::prelude::*;
use sph_study::{Case, Extent};

/// The cases of the study grid (`quick` for the coarse one), as a JSON list.
#[pyfunction]
#[pyo3(signature = (quick = true))]
pub(crate) fn study_cases(quick: bool) -> PyResult<String> {
    let extent = if quick { Extent::Quick } else { Extent::Full };
    serde_json::to_string(&sph_study::grid(extent))
        .map_err(|e| exceptions::SphError::new_err(e.to_string()))
}

/// Runs one case given as JSON and returns its outcome as JSON, with the GIL released. The
/// outcome's `peak_memory_bytes` counts the heap this module allocated during the run.
#[pyfunction]
pub(crate) fn run_study_case(py: Python<'_>, case: &str) -> PyResult<String> {
    let case: Case = serde_json::from_str(case).map_err(|e| {
        exceptions::ConfigError::new_err(format!("invalid study case: {e} (fields: benchmark, resolution, solver, cfl, support_ratio, boundary, surface_tension, kernel, viscosity, no_slip, depth)"),
        )
    })?;
    let outcome = py
        .detach(|| sph_study::run_case_measured(&case, &crate::ALLOCATOR))
        .or_raise()?;
    serde_json::to_string(&outcome).map_err(|e| exceptions::SphError::new_err(e.to_string()))
}
