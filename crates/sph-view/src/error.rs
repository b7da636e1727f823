//! What can go wrong in the viewer, each with what was wrong and what is allowed.

use std::path::PathBuf;

/// A viewer error.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// An option is out of range.
    #[error("view: {0}")]
    InvalidOption(String),
    /// A script file could not be read or is malformed.
    #[error("script {path}: {message}")]
    Script {
        /// The script file.
        path: PathBuf,
        /// What is wrong, with the line.
        message: String,
    },
    /// The windowing system refused (no display, or a window was already open in this thread).
    #[error("window: {0}")]
    Window(String),
    /// A window was asked for from a second thread of the process: the windowing library
    /// (winit) allows one event loop per process, kept by the thread that opened the first.
    #[error("window: {0}")]
    OtherThread(String),
    /// Drawing failed.
    #[error(transparent)]
    Render(#[from] sph_render::RenderError),
    /// The simulation refused a call.
    #[error(transparent)]
    Simulation(#[from] sph_core::SphError),
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The simulation thread stopped unexpectedly.
    #[error("the simulation thread stopped: {0}")]
    Thread(String),
}

/// A viewer result.
pub type Result<T> = std::result::Result<T, ViewError>;

pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> ViewError + '_ {
    move |source| ViewError::Io {
        path: path.to_owned(),
        source,
    }
}
