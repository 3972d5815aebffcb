//! Air at the tree: the T_a of [P17] Eq. 12, and the air speed that blows
//! flames off (`combustion::blow_off`), sampled trilinearly from the fire
//! grid at each surface element's and leaf's current position.

use glam::Vec3;
use rayon::prelude::*;

use crate::fluid::FluidSolver;

/// Fills `out[i]` with the air temperature (°C) at `positions[i]`; outside
/// the fire domain the air is at ambient.
pub fn sample_air_temperature(fluid: &FluidSolver, positions: &[Vec3], out: &mut [f32]) {
    debug_assert_eq!(positions.len(), out.len());
    out.par_iter_mut().zip(positions.par_iter()).with_min_len(4096).for_each(|(t, &p)| {
        *t = fluid.sample_temperature(p);
    });
}

/// Fills `out[i]` with the air speed |u| (m s⁻¹) at `positions[i]`; outside
/// the fire domain the air is still.
pub fn sample_air_speed(fluid: &FluidSolver, positions: &[Vec3], out: &mut [f32]) {
    debug_assert_eq!(positions.len(), out.len());
    out.par_iter_mut().zip(positions.par_iter()).with_min_len(4096).for_each(|(s, &p)| {
        *s = fluid.sample_velocity(p).length();
    });
}
