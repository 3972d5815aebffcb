//! Why the renderer could not start or write its output.

use std::path::PathBuf;

/// Renderer errors. Every message is one line a user can act on.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (hardware or software) could be found.
    #[error("no GPU adapter found; install Mesa's software Vulkan (`apt-get install mesa-vulkan-drivers libvulkan1`)")]
    NoAdapter,
    /// The adapter refused to create a device.
    #[error("the GPU adapter `{adapter}` refused to create a device: {message}")]
    Device { adapter: String, message: String },
    /// A size is zero or above what the device allows.
    #[error("render size {width}x{height} is invalid (each side must be 1..={max})")]
    BadSize { width: u32, height: u32, max: u32 },
    /// Reading the rendered image back failed.
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    /// Writing an image file failed.
    #[error("writing {path}: {message}")]
    Write { path: PathBuf, message: String },
}
