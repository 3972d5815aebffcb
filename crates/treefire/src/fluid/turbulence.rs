//! The plume model (docs/physics.md "Plume model"):
//! what the coarse fire grid does not resolve.
//!
//! - Sub-grid mixing: a Smagorinsky \[S63\] eddy diffusivity for T and S,
//!   α_t = (C_s Δ)²·|S̄| / Pr_t, with |S̄| = √(2 S̄ᵢⱼ S̄ᵢⱼ) the resolved strain
//!   rate of the velocity grid and Δ its cell size, added to the molecular α
//!   in a conservative (flux-form) explicit diffusion of T and S that also
//!   does the cooling and sources of `temperature::scalar_pass`.
//! - Ideal-gas buoyancy: the buoyant acceleration of a parcel is
//!   g·ΔT/T (T absolute), not the Boussinesq g·ΔT/T_amb.
//!
//! Departure from \[P17\]: §5 and Table 2 diffuse T with the molecular
//! α = 0.8e-4 m² s⁻¹ only and use the Boussinesq buoyancy of Fedkiw et al.
//! 2001, because \[P17\] runs at 64³ over a single tree; at that resolution the
//! plume's entrainment of cold air is sub-grid, and without a model of it
//! the plume stays at the flame temperature to the top of the domain
//! (measured for the default scene's ground fire: 1070 K excess at 4.7 m,
//! where Heskestad gives 520 K for the run's own Q_c = 2.3 MW;
//! tests/fluid_plume_correlation.rs).

use glam::Vec3A;
use rayon::prelude::*;

use super::grid::Dims;
use super::simd::with_avx2;
use super::temperature::MAX_DIFFUSION_NUMBER;
use super::velocity::MacVelocity;

mod scalar;

pub use scalar::{eddy_scalar_pass, EddyFields, EddyPass};

/// Longest scalar row the pass supports (2 × the largest velocity resolution).
pub const MAX_ROW: usize = 512;

/// Celsius to kelvin offset.
pub const KELVIN: f32 = 273.15;

/// |S̄| = √(2 S̄ᵢⱼ S̄ᵢⱼ), s⁻¹, from the velocity gradient `g[i][j]` = ∂uᵢ/∂xⱼ
/// (S̄ᵢⱼ = ½(∂uᵢ/∂xⱼ + ∂uⱼ/∂xᵢ); \[S63\]).
#[inline(always)]
pub fn strain_rate(g: [[f32; 3]; 3]) -> f32 {
    let d = g[0][0] * g[0][0] + g[1][1] * g[1][1] + g[2][2] * g[2][2];
    let (a, b, c) = (g[0][1] + g[1][0], g[0][2] + g[2][0], g[1][2] + g[2][1]);
    (2.0 * d + a * a + b * b + c * c).sqrt()
}

/// Smagorinsky eddy diffusivity α_t = (C_s Δ)² |S̄| / Pr_t, m² s⁻¹.
/// `cs`: Smagorinsky constant, `delta`: filter width (cell size), m,
/// `strain`: |S̄|, s⁻¹, `prandtl`: turbulent Prandtl (= Schmidt) number.
#[inline(always)]
pub fn smagorinsky_diffusivity(cs: f32, delta: f32, strain: f32, prandtl: f32) -> f32 {
    let l = cs * delta;
    l * l * strain / prandtl
}

/// Ideal-gas buoyant excess: the ΔT that, times the Boussinesq β = g/T_amb,
/// gives g·ΔT/(T_amb + ΔT): ΔT / (1 + ΔT/T_amb) (T_amb in K, `inv_t_amb_k` =
/// 1/T_amb). The denominator is kept ≥ 0.05 so a (non-physical) excess near
/// −T_amb cannot blow up.
#[inline(always)]
pub fn ideal_gas_excess(excess: f32, inv_t_amb_k: f32) -> f32 {
    excess / (1.0 + excess * inv_t_amb_k).max(0.05)
}

/// 1/T_amb in K⁻¹ for an ambient temperature in °C (T_amb kept ≥ 1 K), the
/// `inv_t_amb_k` of [`ideal_gas_excess`].
#[inline]
pub fn inv_ambient_kelvin(ambient_celsius: f32) -> f32 {
    1.0 / (ambient_celsius + KELVIN).max(1.0)
}

/// Coefficients of the sub-grid model.
#[derive(Debug, Clone, Copy)]
pub struct EddyModel {
    /// Smagorinsky constant C_s.
    pub cs: f32,
    /// Turbulent Prandtl number Pr_t (used as the Schmidt number of smoke too).
    pub prandtl: f32,
}

/// The clamped neighbour rows (x handled in the row) of row (j, k): centre,
/// y−, y+, z−, z+ (one-sided at the walls, as the vorticity of `forces`).
#[inline(always)]
fn clamped_rows<T>(f: &[T], d: Dims, j: usize, k: usize) -> [&[T]; 5] {
    let r = |jj: usize, kk: usize| &f[d.idx(0, jj, kk)..d.idx(0, jj, kk) + d.nx];
    [
        r(j, k),
        r(j.saturating_sub(1), k),
        r((j + 1).min(d.ny - 1), k),
        r(j, k.saturating_sub(1)),
        r(j, (k + 1).min(d.nz - 1)),
    ]
}

/// α_t of one cell from its six neighbours' centred velocities (central
/// differences times 1/(2h) = `inv2h`; Δ = `dx`), m² s⁻¹.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn eddy_cell(
    xm: Vec3A,
    xp: Vec3A,
    ym: Vec3A,
    yp: Vec3A,
    zm: Vec3A,
    zp: Vec3A,
    inv2h: f32,
    dx: f32,
    m: EddyModel,
) -> f32 {
    let (gx, gy, gz) = ((xp - xm) * inv2h, (yp - ym) * inv2h, (zp - zm) * inv2h);
    let g = [[gx.x, gy.x, gz.x], [gx.y, gy.y, gz.y], [gx.z, gy.z, gz.z]];
    smagorinsky_diffusivity(m.cs, dx, strain_rate(g), m.prandtl)
}

/// α_t of one velocity row from the row `c` and its four clamped neighbour
/// rows (`forces::add_forces` calls it on the rows whose vorticity it
/// skips); returns the row's largest value.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn eddy_row(rows: [&[Vec3A]; 5], o: &mut [f32], inv2h: f32, dx: f32, m: EddyModel) -> f32 {
    let [c, ym, yp, zm, zp] = rows;
    let nx = o.len();
    let cell = |xm, xp, ym, yp, zm, zp| eddy_cell(xm, xp, ym, yp, zm, zp, inv2h, dx, m);
    let edge = |i: usize| {
        let (xm, xp) = (c[i.saturating_sub(1)], c[(i + 1).min(nx - 1)]);
        cell(xm, xp, ym[i], yp[i], zm[i], zp[i])
    };
    o[0] = edge(0);
    o[nx - 1] = edge(nx - 1);
    let mut top = 0.0f32.max(o[0]).max(o[nx - 1]);
    // Interior on shifted slices (no clamping).
    let mm = nx.saturating_sub(2);
    let (xl, xr) = (&c[..mm], &c[2..]);
    let (ym, yp, zm, zp) = (&ym[1..=mm], &yp[1..=mm], &zm[1..=mm], &zp[1..=mm]);
    for (i, o) in o[1..=mm].iter_mut().enumerate() {
        *o = cell(xl[i], xr[i], ym[i], yp[i], zm[i], zp[i]);
        top = top.max(*o);
    }
    top
}

/// Eddy diffusivity α_t per velocity cell into `out` from the centred
/// velocity (central differences, clamped at the walls; Δ = `dx`). Returns
/// the largest value, m² s⁻¹. The solver computes α_t inside the vorticity
/// pass of `forces::add_forces` (same cell function, same bits); this
/// separate pass is used without vorticity confinement and by the tests.
pub fn eddy_diffusivity(centred: &[Vec3A], d: Dims, dx: f32, m: EddyModel, out: &mut [f32]) -> f32 {
    let inv2h = 0.5 / dx;
    out[..d.len()]
        .par_chunks_mut(d.slab())
        .enumerate()
        .map(|(k, o)| {
            with_avx2!(|| {
                let mut top = 0.0f32;
                let nx = d.nx;
                for j in 0..d.ny {
                    let rows = clamped_rows(centred, d, j, k);
                    top = top.max(eddy_row(rows, &mut o[j * nx..(j + 1) * nx], inv2h, dx, m));
                }
                top
            })
        })
        .reduce(|| 0.0, f32::max)
}

/// Explicit substeps of the eddy diffusion for the largest total diffusivity
/// `alpha_max` (m² s⁻¹) over `dt` on cells of size `h`: r ≤ 1/6 per
/// substep, at most `max` (`fire.eddy_substeps`; beyond, α_t is capped per
/// cell so each substep stays stable).
pub fn eddy_substeps(alpha_max: f32, dt: f32, h: f32, max: u32) -> u32 {
    let r = alpha_max * dt / (h * h);
    ((r / MAX_DIFFUSION_NUMBER).ceil() as u32).clamp(1, max.max(1))
}

/// One explicit step of the sub-grid eddy viscosity on the MAC velocity,
/// u ← u + r·(Σ neighbours − 6u) per component, r = ν_t·dt/dx² capped at
/// 1/6, with ν_t = Pr_t·α_t averaged from the two cells beside the face, and
/// clamped (zero-gradient) neighbours at the walls so the open box gains no
/// drag. `src` → `dst` (all three components).
///
/// This is the simplified ν_t∇²u form (the ∇ν_t·(∇u + ∇uᵀ) term dropped),
/// as commonly done in graphics LES; it damps shear at the sub-grid scale,
/// which carries momentum into the entrained air.
pub fn eddy_viscosity_step(
    src: &MacVelocity,
    dst: &mut MacVelocity,
    alpha_t: &[f32],
    d: Dims,
    dx: f32,
    dt: f32,
    prandtl: f32,
) {
    let k = prandtl * dt / (dx * dx);
    let r = |a: f32, b: f32| (0.5 * (a + b) * k).min(MAX_DIFFUSION_NUMBER);
    let cell_row = |j: usize, kk: usize| &alpha_t[d.idx(0, j, kk)..][..d.nx];
    for axis in 0..3 {
        let fd = match axis {
            0 => Dims::new(d.nx + 1, d.ny, d.nz),
            1 => Dims::new(d.nx, d.ny + 1, d.nz),
            _ => Dims::new(d.nx, d.ny, d.nz + 1),
        };
        let (u, out) = (src.component(axis), dst.component_mut(axis));
        out[..fd.len()].par_chunks_mut(fd.slab()).enumerate().for_each(|(kk, o)| {
            with_avx2!(|| {
                let mut rf = [0.0f32; MAX_ROW + 1];
                for j in 0..fd.ny {
                    // r of each face of the row, from the two cells beside it along `axis`.
                    let rf = &mut rf[..fd.nx];
                    match axis {
                        0 => {
                            let a = cell_row(j, kk);
                            rf[0] = r(a[0], a[0]);
                            rf[d.nx] = r(a[d.nx - 1], a[d.nx - 1]);
                            for i in 1..d.nx {
                                rf[i] = r(a[i - 1], a[i]);
                            }
                        }
                        1 => {
                            let (a, b) = (cell_row(j.saturating_sub(1), kk), cell_row(j.min(d.ny - 1), kk));
                            rf.iter_mut().zip(a.iter().zip(b)).for_each(|(o, (&a, &b))| *o = r(a, b));
                        }
                        _ => {
                            let (a, b) = (cell_row(j, kk.saturating_sub(1)), cell_row(j, kk.min(d.nz - 1)));
                            rf.iter_mut().zip(a.iter().zip(b)).for_each(|(o, (&a, &b))| *o = r(a, b));
                        }
                    }
                    let [c, ym, yp, zm, zp] = clamped_rows(u, fd, j, kk);
                    let o = &mut o[j * fd.nx..(j + 1) * fd.nx];
                    let n = fd.nx;
                    let cell = |i: usize, xm: f32, xp: f32| {
                        let s = xm + xp + ym[i] + yp[i] + zm[i] + zp[i];
                        c[i] + rf[i] * (s - 6.0 * c[i])
                    };
                    o[0] = cell(0, c[0], c[1]);
                    o[n - 1] = cell(n - 1, c[n - 2], c[n - 1]);
                    let m = n - 2;
                    let (cl, cc, cr) = (&c[..m], &c[1..=m], &c[2..]);
                    let (ym, yp, zm, zp, rr) = (&ym[1..=m], &yp[1..=m], &zm[1..=m], &zp[1..=m], &rf[1..=m]);
                    for (i, o) in o[1..=m].iter_mut().enumerate() {
                        let s = cl[i] + cr[i] + ym[i] + yp[i] + zm[i] + zp[i];
                        *o = cc[i] + rr[i] * (s - 6.0 * cc[i]);
                    }
                }
            })
        });
    }
}

#[cfg(test)]
mod tests;
