//! Rust errors as the Python exceptions of `sphfluid.errors`.

use pyo3::prelude::*;
use pyo3::type_object::PyTypeInfo;
use sph_core::SphError;
use sph_render::RenderError;
use std::sync::{Mutex, MutexGuard, TryLockError};

/// The exception classes of `sphfluid.errors` (Python classes, so that each can derive from
/// `ValueError`, `TypeError`, `RuntimeError` or `OSError` too), as pyo3 types.
pub(crate) mod exceptions {
    pyo3::import_exception!(sphfluid.errors, SphError);
    pyo3::import_exception!(sphfluid.errors, ConfigError);
    pyo3::import_exception!(sphfluid.errors, ArgumentError);
    pyo3::import_exception!(sphfluid.errors, ArrayTypeError);
    pyo3::import_exception!(sphfluid.errors, TimeStepError);
    pyo3::import_exception!(sphfluid.errors, SimulationError);
    pyo3::import_exception!(sphfluid.errors, NoAdapterError);
    pyo3::import_exception!(sphfluid.errors, RenderError);
    pyo3::import_exception!(sphfluid.errors, FileError);
}

/// The exception for each kind of library failure, with its message.
fn sph_exception(e: SphError) -> PyErr {
    use exceptions as x;
    let message = e.to_string();
    match e {
        SphError::InvalidScene(_) | SphError::InvalidCheckpoint(_) | SphError::Parse { .. } => {
            x::ConfigError::new_err(message)
        }
        SphError::Io { .. } => x::FileError::new_err(message),
        SphError::UnstableTimeStep { .. } => x::TimeStepError::new_err(message),
        SphError::NonFinite { .. }
        | SphError::StepTooShort { .. }
        | SphError::TooManySubsteps { .. } => x::SimulationError::new_err(message),
        SphError::InvalidArgument { .. } => x::ArgumentError::new_err(message),
        _ => x::SphError::new_err(message),
    }
}

fn render_exception(e: RenderError) -> PyErr {
    use exceptions as x;
    let message = e.to_string();
    match e {
        RenderError::NoAdapter { .. } => x::NoAdapterError::new_err(message),
        RenderError::InvalidArgument(_) => x::ArgumentError::new_err(message),
        RenderError::Io { .. } => x::FileError::new_err(message),
        RenderError::Device(_) | RenderError::Codec { .. } => x::RenderError::new_err(message),
    }
}

fn view_exception(e: sph_view::ViewError) -> PyErr {
    use exceptions as x;
    use sph_view::ViewError as V;
    match e {
        V::Render(e) => render_exception(e),
        V::Simulation(e) => sph_exception(e),
        V::InvalidOption(_) => x::ArgumentError::new_err(e.to_string()),
        V::Script { .. } => x::ConfigError::new_err(e.to_string()),
        V::Io { .. } => x::FileError::new_err(e.to_string()),
        V::Window(_) => x::NoAdapterError::new_err(e.to_string()),
        _ => x::SimulationError::new_err(e.to_string()),
    }
}

/// Turns a library result into a Python one.
pub(crate) trait OrRaise<T> {
    fn or_raise(self) -> PyResult<T>;
}

impl<T> OrRaise<T> for Result<T, SphError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(sph_exception)
    }
}

impl<T> OrRaise<T> for Result<T, RenderError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(render_exception)
    }
}

/// Takes `mutex` without waiting: another thread holding it raises `E` with `message`.
/// A poisoned lock is taken anyway (every call leaves the state valid, even one that panicked).
pub(crate) fn try_lock<'a, E: PyTypeInfo, T>(
    mutex: &'a Mutex<T>,
    message: &str,
) -> PyResult<MutexGuard<'a, T>> {
    match mutex.try_lock() {
        Ok(guard) => Ok(guard),
        Err(TryLockError::Poisoned(poisoned)) => Ok(poisoned.into_inner()),
        Err(TryLockError::WouldBlock) => Err(PyErr::new::<E, _>(message.to_string())),
    }
}

impl<T> OrRaise<T> for Result<T, sph_view::ViewError> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(view_exception)
    }
}
