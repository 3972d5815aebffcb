//! Fire grids as NumPy arrays, one set per output step (`npy` export):
//! - `temperature_NNNN.npy`: air temperature, °C (absolute), scalar grid, shape (nz, ny, nx);
//! - `smoke_NNNN.npy`: smoke density (unitless), scalar grid, shape (nz, ny, nx);
//! - `velocity_NNNN.npy`: air velocity at velocity-cell centres (the mean of
//!   the two MAC faces per axis), m s⁻¹, one 4D array of shape (nz, ny, nx, 3),
//!   last axis (u_x, u_y, u_z);
//!
//! each with a JSON sidecar (`…_NNNN.json`): quantity, units, origin (the
//! grid's minimum corner), dx, shape, axis order, and the simulated time.

use std::path::Path;

use glam::{Vec3, Vec3A};
use serde::Serialize;

use super::npy::{write_atomic, write_field, write_npy, ExportError};
use crate::fluid::sample::sample_clamped;
use crate::fluid::velocity::centre_velocity;
use crate::fluid::FluidSolver;

/// Sidecar of the velocity array.
#[derive(Serialize)]
struct VelocityMeta {
    quantity: &'static str,
    units: &'static str,
    origin: [f32; 3],
    dx: f32,
    shape: [usize; 4],
    axis_order: &'static str,
    sample_points: &'static str,
    time_s: f64,
}

/// Adds `"time_s"` to a sidecar written by [`write_field`].
fn add_time(path: &Path, time_s: f64) -> Result<(), ExportError> {
    let io = |source| ExportError::Io { path: path.to_path_buf(), source };
    let text = std::fs::read(path).map_err(io)?;
    let mut v: serde_json::Value = serde_json::from_slice(&text).map_err(|e| io(std::io::Error::other(e)))?;
    v["time_s"] = serde_json::json!(time_s);
    write_atomic(path, &serde_json::to_vec_pretty(&v).unwrap_or_default())
}

/// Writes the three arrays and sidecars of output step `step` into `dir`.
pub fn write_fire_grids(dir: &Path, step: usize, fluid: &FluidSolver, time_s: f64) -> Result<(), ExportError> {
    let d = fluid.domain();
    let o = d.origin.to_array();
    let sd = d.scalar_dims().as_array();
    let t: Vec<f32> = fluid.temperature_excess().iter().map(|&v| v + fluid.ambient()).collect();
    let stem = |q: &str| format!("{q}_{step:04}");
    write_field(dir, &stem("temperature"), &t, sd, o, d.scalar_dx(), "air temperature", "degC")?;
    add_time(&dir.join(format!("{}.json", stem("temperature"))), time_s)?;
    write_field(dir, &stem("smoke"), fluid.smoke(), sd, o, d.scalar_dx(), "smoke density", "1 (unitless density)")?;
    add_time(&dir.join(format!("{}.json", stem("smoke"))), time_s)?;

    let vd = d.dims;
    let mut c = vec![Vec3A::ZERO; vd.len()];
    centre_velocity(fluid.velocity(), vd, &mut c);
    let flat: Vec<f32> = c.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    let shape = [vd.nz, vd.ny, vd.nx, 3];
    write_npy(&dir.join(format!("{}.npy", stem("velocity"))), &flat, &shape)?;
    let meta = VelocityMeta {
        quantity: "air velocity",
        units: "m s^-1",
        origin: o,
        dx: d.dx,
        shape,
        axis_order: "z, y, x, component (C order; x varies fastest among cells; component = u_x, u_y, u_z; +Y is up)",
        sample_points: "velocity-cell centres: origin + (index + 0.5)·dx (mean of the two MAC faces per axis)",
        time_s,
    };
    write_atomic(&dir.join(format!("{}.json", stem("velocity"))), &serde_json::to_vec_pretty(&meta).unwrap_or_default())
}

/// Air velocity at the scalar-cell centres, m s⁻¹, world axes, x fastest:
/// each MAC component interpolated trilinearly from its faces (clamped at
/// the walls, as the solver samples velocity). With one scalar cell per
/// velocity cell this is the mean of the two faces per axis.
pub fn velocity_at_scalar_centres(fluid: &FluidSolver) -> Vec<[f32; 3]> {
    let d = fluid.domain();
    let sd = d.scalar_dims();
    let up = d.upsample as f32;
    let vel = fluid.velocity();
    let mut out = Vec::with_capacity(sd.len());
    for k in 0..sd.nz {
        for j in 0..sd.ny {
            for i in 0..sd.nx {
                // Position in velocity cells: the face of index n sits at n on its own axis.
                let x = Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5) / up;
                let v = [0, 1, 2].map(|a| {
                    let mut g = x - Vec3::splat(0.5);
                    g[a] = x[a];
                    sample_clamped(vel.component(a), d.face_dims(a), g)
                });
                out.push(v);
            }
        }
    }
    out
}
