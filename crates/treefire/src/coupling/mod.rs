//! Where the physics subsystems meet ([P17 §6.2]): the fluid, combustion and
//! rods never import each other; only this module joins them.
//!
//! - `air`: sample the air temperature at every surface element and leaf;
//! - `sources`: splat the heat and smoke of burning wood into the fire grid,
//!   conserving energy (joules in = joules on the grid, at any resolution);
//! - `drag`: air velocity → drag forces on rod elements;
//! - `burnt_mechanics`: surface state → element radius and mass;
//! - `skin`: mesh, surface-element centres and leaves follow the rods
//!   (`skin_runs`: items bound alike, skinned together).

pub(crate) mod air;
pub(crate) mod burnt_mechanics;
pub(crate) mod drag;
pub(crate) mod skin;
pub(crate) mod skin_runs;
pub(crate) mod sources;

pub use burnt_mechanics::BurntMechanics;
pub use drag::{apply_drag, apply_drag_with, cylinder_drag};
pub use skin::skin_point;
