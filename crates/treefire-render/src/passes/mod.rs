//! The render passes, in drawing order. Each folder holds the pass's Rust side
//! and its WGSL; `common.wgsl` (globals, full-screen triangle, noise, blackbody
//! lookup) is prepended to every shader.
//!
//! 1. [`sky`]: sky gradient and ground plane (writes the ground's depth);
//! 2. [`mesh`]: branch mesh — bark, char, embers;
//! 3. [`leaves`]: leaf quads;
//! 4. [`volume`]: ray-marched fire and smoke against the scene depth;
//! 5. [`sparks`]: additive point sprites;
//! 6. [`bloom`]: bright pass + two-pass Gaussian glow;
//! 7. [`composite`]: HDR + glow → tonemap → output.

pub mod bloom;
pub mod composite;
pub mod leaves;
pub mod mesh;
pub mod sky;
pub mod sparks;
pub mod volume;
