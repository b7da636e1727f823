//! Errors of the renderer and the surface reconstruction.

use thiserror::Error;

/// What the install hint says when no adapter is found.
pub const ADAPTER_HINT: &str = "install Mesa's Vulkan driver (Debian/Ubuntu: `apt-get install \
     mesa-vulkan-drivers libvulkan1`), or run on a machine with a GPU driver; `WGPU_BACKEND` \
     (vulkan, gl, metal, dx12) picks a backend";

/// Everything that can go wrong while rendering or reconstructing a surface.
#[derive(Debug, Error)]
pub enum RenderError {
    /// No graphics adapter could be opened.
    #[error("no graphics adapter found ({reason}): {hint}", hint = ADAPTER_HINT)]
    NoAdapter {
        /// What wgpu reported.
        reason: String,
    },
    /// The adapter was found but refused to open a device or a resource.
    #[error("the graphics device failed: {0}")]
    Device(String),
    /// An argument outside its allowed range; the message says which and what is allowed.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the system reported.
        source: std::io::Error,
    },
    /// Encoding or decoding a PNG or GIF failed.
    #[error("{format} {message}")]
    Codec {
        /// "PNG" or "GIF".
        format: &'static str,
        /// What the encoder reported.
        message: String,
    },
}

/// Result with [`RenderError`].
pub type Result<T> = std::result::Result<T, RenderError>;

pub(crate) fn invalid(message: impl Into<String>) -> RenderError {
    RenderError::InvalidArgument(message.into())
}

pub(crate) fn io_error(path: &std::path::Path, source: std::io::Error) -> RenderError {
    RenderError::Io {
        path: path.display().to_string(),
        source,
    }
}
