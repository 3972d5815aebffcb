//! The staggered (MAC) velocity field and the operators on it that the other
//! stages share: cell-centred velocity and discrete divergence.
//!
//! u lives on x-faces at (i·dx, (j+½)dx, (k+½)dx), i ∈ 0..=nx; v and w alike.

use rayon::prelude::*;

use super::grid::{Dims, FluidDomain};

/// MAC velocity components. m s⁻¹.
#[derive(Debug, Clone)]
pub struct MacVelocity {
    /// x-component on x-faces, dims `(nx+1, ny, nz)`.
    pub u: Vec<f32>,
    /// y-component on y-faces, dims `(nx, ny+1, nz)`.
    pub v: Vec<f32>,
    /// z-component on z-faces, dims `(nx, ny, nz+1)`.
    pub w: Vec<f32>,
}

impl MacVelocity {
    /// Zero velocity on `domain`.
    pub fn zeros(domain: &FluidDomain) -> Self {
        Self {
            u: vec![0.0; domain.face_dims(0).len()],
            v: vec![0.0; domain.face_dims(1).len()],
            w: vec![0.0; domain.face_dims(2).len()],
        }
    }
    /// Component `axis` as a slice.
    pub fn component(&self, axis: usize) -> &[f32] {
        match axis {
            0 => &self.u,
            1 => &self.v,
            _ => &self.w,
        }
    }
    /// Component `axis` as a mutable slice.
    pub fn component_mut(&mut self, axis: usize) -> &mut [f32] {
        match axis {
            0 => &mut self.u,
            1 => &mut self.v,
            _ => &mut self.w,
        }
    }
    /// True when every value is finite.
    pub fn is_finite(&self) -> bool {
        all_finite(&self.u) && all_finite(&self.v) && all_finite(&self.w)
    }
}

/// True when every value is finite (parallel; for the debug checks).
pub fn all_finite(f: &[f32]) -> bool {
    f.par_chunks(1 << 14).all(|c| c.iter().all(|v| v.is_finite()))
}

/// The faces around cell row (j, k): u (nx + 1 values), v below and above,
/// w behind and in front (nx values each).
#[inline(always)]
fn face_rows(vel: &MacVelocity, d: Dims, j: usize, k: usize) -> [&[f32]; 5] {
    let (ud, vd, wd) =
        (Dims::new(d.nx + 1, d.ny, d.nz), Dims::new(d.nx, d.ny + 1, d.nz), Dims::new(d.nx, d.ny, d.nz + 1));
    fn row(f: &[f32], dims: Dims, j: usize, k: usize, len: usize) -> &[f32] {
        let at = dims.idx(0, j, k);
        &f[at..at + len]
    }
    [
        row(&vel.u, ud, j, k, d.nx + 1),
        row(&vel.v, vd, j, k, d.nx),
        row(&vel.v, vd, j + 1, k, d.nx),
        row(&vel.w, wd, j, k, d.nx),
        row(&vel.w, wd, j, k + 1, d.nx),
    ]
}

/// Averages the faces of each cell into a cell-centred velocity, one SIMD
/// `Vec3A` per cell (the sampling buffer shared by all advection passes).
pub fn centre_velocity(vel: &MacVelocity, d: Dims, out: &mut [glam::Vec3A]) {
    out.par_chunks_mut(d.slab()).enumerate().for_each(|(k, slab)| {
        super::simd::with_avx2!(|| {
            for j in 0..d.ny {
                centre_row(vel, d, j, k, &mut slab[j * d.nx..(j + 1) * d.nx]);
            }
        })
    });
}

/// The centred velocity of cell row (j, k) into `row` (`d.nx` cells).
#[inline(always)]
fn centre_row(vel: &MacVelocity, d: Dims, j: usize, k: usize, row: &mut [glam::Vec3A]) {
    let [ur, v0, v1, w0, w1] = face_rows(vel, d, j, k);
    for i in 0..d.nx {
        row[i] = glam::Vec3A::new(0.5 * (ur[i] + ur[i + 1]), 0.5 * (v0[i] + v1[i]), 0.5 * (w0[i] + w1[i]));
    }
}

/// [`centre_velocity`] on the cell rows (j, k) with j in `rows_y` and k in
/// `rows_z` only (the same values there; other cells are left as they are).
/// Returns the largest speed of the recomputed cells (NaN if one is NaN).
pub fn centre_velocity_rows(
    vel: &MacVelocity,
    d: Dims,
    rows_y: std::ops::Range<usize>,
    rows_z: std::ops::Range<usize>,
    out: &mut [glam::Vec3A],
) -> f32 {
    let mut m2 = 0.0f32;
    for k in rows_z.start..rows_z.end.min(d.nz) {
        for j in rows_y.start..rows_y.end.min(d.ny) {
            let row = &mut out[d.idx(0, j, k)..d.idx(0, j, k) + d.nx];
            centre_row(vel, d, j, k, row);
            for c in row.iter() {
                let s = c.length_squared();
                if s > m2 || s.is_nan() {
                    m2 = s;
                }
            }
        }
    }
    m2.sqrt()
}

/// Discrete divergence ∇·u per cell, s⁻¹: (u_{i+1} − u_i + v_{j+1} − v_j + w_{k+1} − w_k)/dx.
pub fn divergence(vel: &MacVelocity, d: Dims, dx: f32, out: &mut [f32]) {
    let inv = 1.0 / dx;
    out.par_chunks_mut(d.slab()).enumerate().for_each(|(k, slab)| {
        for j in 0..d.ny {
            let [ur, v0, v1, w0, w1] = face_rows(vel, d, j, k);
            let row = &mut slab[j * d.nx..(j + 1) * d.nx];
            for i in 0..d.nx {
                row[i] = (ur[i + 1] - ur[i] + v1[i] - v0[i] + w1[i] - w0[i]) * inv;
            }
        }
    });
}

/// Root-mean-square of a field (for divergence reports).
pub fn rms(f: &[f32]) -> f32 {
    let s: f64 = f.par_chunks(1 << 14).map(|c| c.iter().map(|&v| (v as f64) * (v as f64)).sum::<f64>()).sum();
    (s / f.len().max(1) as f64).sqrt() as f32
}
