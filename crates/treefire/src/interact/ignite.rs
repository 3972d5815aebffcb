//! The ignite tool: a torch held where the user clicked. A fire emitter
//! ([`FireEmitter`]) at the hit point burns from the current fire time for
//! `duration_s` seconds, then ends by itself (it stays in the emitter list,
//! inactive).

use super::Hit;
use crate::fluid::{Emitter, FireEmitter};
use crate::params::ParamError;
use crate::world::World;

/// How long the viewer's torch burns per click, s. Long enough to light a
/// dry branch (ignition takes 1–3 s in the default scene), short enough that
/// what burns after it is the tree's own fire.
pub const IGNITE_SECONDS: f32 = 4.0;

/// Torch temperature, °C (a Bunsen-burner or blowtorch flame, as the scene emitters).
pub const TORCH_TEMPERATURE: f32 = 1100.0;

/// Upward jet speed of the torch, m s⁻¹.
pub const TORCH_SPEED: f32 = 1.0;

/// Torch radius: two scalar cells (so the sphere covers cell centres at any
/// resolution), at least 1 cm. m.
pub fn torch_radius(world: &World) -> f32 {
    (2.0 * world.fluid.domain().scalar_dx()).max(0.01)
}

/// Adds a torch at `hit.point` that burns for `duration_s` seconds from now
/// (`world.fluid.time()`). Returns the emitter's index; an error names the
/// bad field (e.g. a non-positive duration makes `end` ≤ `start`).
pub fn ignite(world: &mut World, hit: &Hit, duration_s: f32) -> Result<usize, ParamError> {
    let start = world.fluid.time();
    let torch = FireEmitter {
        position: hit.point,
        radius: torch_radius(world),
        temperature: TORCH_TEMPERATURE,
        speed: TORCH_SPEED,
        smoke_rate: 1.0,
        start,
        end: start + duration_s,
    };
    world.fluid.add_emitter(Emitter::Fire(torch))
}
