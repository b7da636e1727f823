//! Rust errors as the Python exceptions of `sphfluid.errors`.

use pyo3::prelude::*;
use pyo3::types::PyType;
use sph_core::SphError;
use sph_render::RenderError;
use std::sync::{Mutex, MutexGuard, TryLockError};

/// Raises `sphfluid.errors.<class>` with `message`.
pub(crate) fn raise(py: Python<'_>, class: &str, message: impl Into<String>) -> PyErr {
    let class = py
        .import("sphfluid.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
    match class {
        Ok(class) => PyErr::from_type(class, message.into()),
        Err(e) => e,
    }
}

/// The exception class for each kind of failure.
fn sph_class(e: &SphError) -> &'static str {
    match e {
        SphError::InvalidScene(_) | SphError::InvalidCheckpoint(_) | SphError::Parse { .. } => {
            "ConfigError"
        }
        SphError::Io { .. } => "FileError",
        SphError::UnstableTimeStep { .. } => "TimeStepError",
        SphError::NonFinite { .. }
        | SphError::StepTooShort { .. }
        | SphError::TooManySubsteps { .. } => "SimulationError",
        SphError::InvalidArgument { .. } => "ArgumentError",
        _ => "SphError",
    }
}

fn render_class(e: &RenderError) -> &'static str {
    match e {
        RenderError::NoAdapter { .. } => "NoAdapterError",
        RenderError::InvalidArgument(_) => "ArgumentError",
        RenderError::Io { .. } => "FileError",
        RenderError::Device(_) | RenderError::Codec { .. } => "RenderError",
    }
}

/// Turns a library result into a Python one.
pub(crate) trait OrRaise<T> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> OrRaise<T> for Result<T, SphError> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| raise(py, sph_class(&e), e.to_string()))
    }
}

impl<T> OrRaise<T> for Result<T, RenderError> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| raise(py, render_class(&e), e.to_string()))
    }
}

/// Takes `mutex` without waiting: another thread holding it raises `class` with `message`.
/// A poisoned lock is taken anyway (every call leaves the state valid, even one that panicked).
pub(crate) fn try_lock<'a, T>(
    py: Python<'_>,
    mutex: &'a Mutex<T>,
    class: &str,
    message: &str,
) -> PyResult<MutexGuard<'a, T>> {
    match mutex.try_lock() {
        Ok(guard) => Ok(guard),
        Err(TryLockError::Poisoned(poisoned)) => Ok(poisoned.into_inner()),
        Err(TryLockError::WouldBlock) => Err(raise(py, class, message)),
    }
}
