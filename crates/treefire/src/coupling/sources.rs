//! Heat and smoke of burning wood into the fire ([P17 Eq. 2–3] sources s_T, s_S,
//! from Eq. 11 and 13). Energy is passed in joules, so the temperature rise
//! of the air is E/(ρ_air·c_p·V_cell) whatever the cell size.

use glam::Vec3;

use crate::fluid::FluidSolver;

/// Splats `heat_w[i]·dt` joules and `smoke[i]·dt` smoke at `positions[i]`.
/// Elements with nothing to give are skipped. Returns the joules that landed
/// inside the domain. (In parallel, bit for bit the serial per-point splat:
/// `FluidSolver::splat_sources`, which panics when the slice lengths differ.)
pub fn splat_sources(fluid: &mut FluidSolver, positions: &[Vec3], heat_w: &[f32], smoke: &[f32], dt: f32) -> f64 {
    fluid.splat_sources(positions, heat_w, smoke, dt)
}
