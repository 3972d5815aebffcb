//! One frame of the renderer, top to bottom ([P17 §7.0.1–7.0.3]):
//! 1. `update`: gather the branch mesh (skinned, char-deformed vertices; per-vertex
//!    char, surface temperature and burnt fraction averaged from the surface
//!    elements; the renderer's glow), the leaves and the sparks (advected by the
//!    fluid) on the CPU and upload them; upload T − T_amb and smoke as a 3D texture;
//! 2. `render`: sky and ground → branch mesh → leaves → volumetric fire and smoke →
//!    sparks, into an HDR target with depth; bright pass and two-pass Gaussian
//!    glow; composite with a filmic tonemap into the caller's view.
//!
//! [`Renderer`] draws into any texture view on a device it is given (a window's
//! surface); [`Offscreen`] owns a device and reads the pixels back (headless).
#![doc = include_str!("../README.md")]

pub mod blackbody;
pub mod camera;
pub mod error;
pub mod glow;
mod gpu;
pub mod offscreen;
pub mod passes;
pub mod renderer;
pub mod scene_data;
pub mod sparks;

pub use camera::Camera;
pub use error::RenderError;
pub use offscreen::Offscreen;
pub use renderer::{Lighting, Renderer};
pub use wgpu;
