//! Body forces on the velocity: buoyancy ([FSJ01 Eq. 8]),
//! vorticity confinement ([FSJ01 Eq. 9–11]) and damping.
//!
//! Forces are evaluated at velocity-cell centres, then averaged onto the faces
//! and integrated with forward Euler ([P17 §5]); the damping u·e^(−k·dt) is
//! integrated analytically ([P17 §5]) in the same pass.

use glam::{Vec3, Vec3A};
use rayon::prelude::*;

use super::grid::Dims;
use super::simd::with_avx2;
use super::turbulence::{eddy_cell, eddy_diffusivity, eddy_row, ideal_gas_excess, EddyModel};
use super::velocity::MacVelocity;

mod downsample;

pub use downsample::{downsample_pair, downsample_pair_quiet};

/// Buoyancy acceleration along +Y, m s⁻² ([FSJ01 Eq. 8]):
/// f = −α_s·S + β·(T − T_amb).
/// `alpha_s`: smoke weight (m s⁻² per unit smoke), `s`: smoke density,
/// `beta`: m s⁻² K⁻¹, `dt_excess`: T − T_amb in K.
#[inline(always)]
pub fn buoyancy(alpha_s: f32, s: f32, beta: f32, dt_excess: f32) -> f32 {
    -alpha_s * s + beta * dt_excess
}

#[cfg(test)]
/// Vorticity-confinement force density ([FSJ01 Eq. 11]): f = ε·h·(N × ω),
/// with N = ∇|ω| / |∇|ω|| the unit vector towards higher vorticity.
#[inline(always)]
pub fn confinement(epsilon: f32, h: f32, grad_mag: Vec3, omega: Vec3) -> Vec3 {
    let l = grad_mag.length();
    if l < 1e-12 {
        return Vec3::ZERO;
    }
    epsilon * h * (grad_mag / l).cross(omega)
}

/// Velocity damping factor over dt, integrated analytically: e^(−k·dt).
#[inline(always)]
pub fn damping_factor(k: f32, dt: f32) -> f32 {
    (-k * dt).exp()
}

/// Scratch buffers for the force stage (velocity resolution).
#[derive(Debug, Clone)]
pub struct ForceScratch {
    /// Vorticity per cell, s⁻¹, one array per component (x, y, z).
    pub omega: [Vec<f32>; 3],
    /// |ω| per cell.
    pub omega_mag: Vec<f32>,
    /// Total force per cell, m s⁻², one array per component (x, y, z).
    pub force: [Vec<f32>; 3],
    /// Temperature excess averaged to velocity cells, K.
    pub coarse_t: Vec<f32>,
    /// Smoke averaged to velocity cells.
    pub coarse_s: Vec<f32>,
}

impl ForceScratch {
    /// Buffers for `n` velocity cells.
    pub fn new(n: usize) -> Self {
        Self {
            omega: std::array::from_fn(|_| vec![0.0; n]),
            omega_mag: vec![0.0; n],
            force: std::array::from_fn(|_| vec![0.0; n]),
            coarse_t: vec![0.0; n],
            coarse_s: vec![0.0; n],
        }
    }
}

/// Parameters of [`add_forces`].
#[derive(Debug, Clone, Copy)]
pub struct ForceCoefficients {
    /// Smoke weight α_s, m s⁻².
    pub alpha_s: f32,
    /// Thermal buoyancy β, m s⁻² K⁻¹.
    pub beta: f32,
    /// Confinement ε.
    pub epsilon: f32,
    /// Damping rate k, s⁻¹.
    pub damping: f32,
    /// Ideal-gas buoyancy: `Some(1/T_amb)` (K⁻¹) makes the thermal buoyancy
    /// β·[`ideal_gas_excess`] of the coarse ΔT, computed per cell in the
    /// force pass (the same bits as a separate pass over the coarse field,
    /// golden test `tests/fluid_forces_golden.rs`);
    /// `None`: Boussinesq β·ΔT.
    pub ideal_gas: Option<f32>,
}

/// The sub-grid output of [`add_forces`]: the Smagorinsky α_t per velocity
/// cell, computed in the vorticity pass from the same centred-velocity
/// neighbourhood (`turbulence::eddy_diffusivity`, same cell function).
pub struct EddyTarget<'a> {
    /// Smagorinsky constant and turbulent Prandtl number.
    pub model: EddyModel,
    /// α_t per velocity cell, m² s⁻¹ (written).
    pub alpha_t: &'a mut [f32],
}

/// Row (j, k) of a cell array and its four clamped neighbour rows
/// (y−, y+, z−, z+); clamping gives one-sided differences at the walls.
#[inline(always)]
fn nb_rows<T>(f: &[T], d: Dims, j: usize, k: usize) -> [&[T]; 5] {
    let r = |jj: usize, kk: usize| {
        let s = d.idx(0, jj, kk);
        &f[s..s + d.nx]
    };
    [
        r(j, k),
        r(j.saturating_sub(1), k),
        r((j + 1).min(d.ny - 1), k),
        r(j, k.saturating_sub(1)),
        r(j, (k + 1).min(d.nz - 1)),
    ]
}

/// Computes vorticity, confinement and buoyancy per cell from the centred
/// velocity and the coarse T/S in `s`, then adds dt·f to the faces and damps.
/// With `eddy`, the Smagorinsky α_t of the same centred velocity is written
/// in the vorticity pass (one read of the neighbourhood for both); returns
/// its largest value (0 without `eddy`).
///
/// With `near` (one flag per velocity row (j, k), from the velocity tiles)
/// rows flagged 0 are not computed: their faces are 0 and so is their
/// centred velocity and that of their four neighbour rows, so ω = 0 and the
/// force is buoyancy alone, which is dropped there (their coarse T and S are
/// quiet: docs/physics.md "Active tiles"); their ω, |ω| and force are
/// written as 0 and their faces left at 0. α_t is computed on every row.
#[allow(clippy::too_many_arguments)]
pub fn add_forces(
    vel: &mut MacVelocity,
    centred: &[Vec3A],
    d: Dims,
    dx: f32,
    dt: f32,
    c: ForceCoefficients,
    s: &mut ForceScratch,
    near: Option<&[u8]>,
    eddy: Option<EddyTarget>,
) -> f32 {
    let inv2h = 0.5 / dx;
    let on = |j: usize, k: usize| near.is_none_or(|m| m[j + d.ny * k] != 0);
    let sl = d.slab();
    let eddy_max = {
        let [ox, oy, oz] = &mut s.omega;
        let om = ox.par_chunks_mut(sl).zip(oy.par_chunks_mut(sl)).zip(oz.par_chunks_mut(sl));
        let om = om.zip(s.omega_mag.par_chunks_mut(sl)).map(|(((x, y), z), m)| ([x, y, z], m));
        match (c.epsilon > 0.0, eddy) {
            // ω = ∇ × u by central differences (one-sided via clamping at the walls), and α_t.
            (true, Some(e)) => om
                .zip(e.alpha_t[..d.len()].par_chunks_mut(sl))
                .enumerate()
                .map(|(k, ((om, mag), at))| {
                    with_avx2!(|| curl_strain_slab(centred, d, k, dx, inv2h, om, mag, at, e.model, &|j| on(j, k)))
                })
                .reduce(|| 0.0, f32::max),
            (true, None) => {
                om.enumerate().for_each(|(k, (om, mag))| {
                    with_avx2!(|| vorticity_slab(centred, d, k, inv2h, om, mag, &|j| on(j, k)))
                });
                0.0
            }
            (false, Some(e)) => eddy_diffusivity(centred, d, dx, e.model, e.alpha_t),
            (false, None) => 0.0,
        }
    };
    let (omega, mag, ct, cs) = (&s.omega, &s.omega_mag, &s.coarse_t, &s.coarse_s);
    let [fx, fy, fz] = &mut s.force;
    fx.par_chunks_mut(sl).zip(fy.par_chunks_mut(sl)).zip(fz.par_chunks_mut(sl)).enumerate().for_each(
        |(k, ((x, y), z))| with_avx2!(|| force_slab(omega, mag, ct, cs, d, k, dx, inv2h, c, [x, y, z], &|j| on(j, k))),
    );
    face_update(vel, &s.force, d, dt, damping_factor(c.damping, dt), &on);
    eddy_max
}

/// The three components of a row of an SoA vector field.
type Rows3<'a> = [&'a mut [f32]; 3];

/// [`vorticity_slab`] and the α_t of `turbulence::eddy_diffusivity` on
/// z-slab `k` in one sweep over the centred velocity; returns the slab's
/// largest α_t. Per cell the same operations as the two separate passes.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn curl_strain_slab(
    centred: &[Vec3A],
    d: Dims,
    k: usize,
    dx: f32,
    inv2h: f32,
    om: Rows3,
    mag: &mut [f32],
    at: &mut [f32],
    m: EddyModel,
    on: &dyn Fn(usize) -> bool,
) -> f32 {
    let nx = d.nx;
    let mut top = 0.0f32;
    let [ox, oy, oz] = om;
    for j in 0..d.ny {
        let r = nx * j..nx * (j + 1);
        let (ox, oy, oz) = (&mut ox[r.clone()], &mut oy[r.clone()], &mut oz[r.clone()]);
        let (mag, at) = (&mut mag[r.clone()], &mut at[r]);
        let rows = nb_rows(centred, d, j, k);
        if !on(j) || nx < 3 {
            if on(j) {
                vorticity_row(rows, inv2h, [ox, oy, oz], mag);
            } else {
                [ox, oy, oz, mag].into_iter().for_each(|v| v.fill(0.0));
            }
            top = top.max(eddy_row(rows, at, inv2h, dx, m));
            continue;
        }
        let [row, ym, yp, zm, zp] = rows;
        let both = |xm: Vec3A, xp: Vec3A, ym: Vec3A, yp: Vec3A, zm: Vec3A, zp: Vec3A| {
            let (w, l) = vorticity_cell(xm, xp, ym, yp, zm, zp, inv2h);
            (w, l, eddy_cell(xm, xp, ym, yp, zm, zp, inv2h, dx, m))
        };
        let edge = |i: usize| {
            let (xm, xp) = (row[i.saturating_sub(1)], row[(i + 1).min(nx - 1)]);
            both(xm, xp, ym[i], yp[i], zm[i], zp[i])
        };
        for i in [0, nx - 1] {
            let (w, l, a) = edge(i);
            (ox[i], oy[i], oz[i], mag[i], at[i]) = (w[0], w[1], w[2], l, a);
            top = top.max(a);
        }
        let n = nx - 2;
        let (xl, xr) = (&row[..n], &row[2..]);
        let (ym, yp, zm, zp) = (&ym[1..=n], &yp[1..=n], &zm[1..=n], &zp[1..=n]);
        let (ox, oy, oz) = (&mut ox[1..=n], &mut oy[1..=n], &mut oz[1..=n]);
        let (mag, at) = (&mut mag[1..=n], &mut at[1..=n]);
        for i in 0..n {
            let (w, l, a) = both(xl[i], xr[i], ym[i], yp[i], zm[i], zp[i]);
            (ox[i], oy[i], oz[i], mag[i], at[i]) = (w[0], w[1], w[2], l, a);
            top = top.max(a);
        }
    }
    top
}

/// ω = ∇ × u (times 1/(2h) = `inv2h`) from the six neighbours of a cell, and |ω|.
#[inline(always)]
fn vorticity_cell(xm: Vec3A, xp: Vec3A, ym: Vec3A, yp: Vec3A, zm: Vec3A, zp: Vec3A, inv2h: f32) -> ([f32; 3], f32) {
    let w =
        Vec3::new((yp.z - ym.z) - (zp.y - zm.y), (zp.x - zm.x) - (xp.z - xm.z), (xp.y - xm.y) - (yp.x - ym.x)) * inv2h;
    (w.to_array(), w.length())
}

/// ω = ∇ × u and |ω| on z-slab `k` (central differences, clamped at the walls).
#[inline(always)]
fn vorticity_slab(
    centred: &[Vec3A],
    d: Dims,
    k: usize,
    inv2h: f32,
    om: Rows3,
    mag: &mut [f32],
    on: &dyn Fn(usize) -> bool,
) {
    let nx = d.nx;
    let [ox, oy, oz] = om;
    for j in 0..d.ny {
        let r = nx * j..nx * (j + 1);
        let (ox, oy, oz) = (&mut ox[r.clone()], &mut oy[r.clone()], &mut oz[r.clone()]);
        let mag = &mut mag[r];
        if !on(j) {
            [ox, oy, oz, mag].into_iter().for_each(|v| v.fill(0.0));
            continue;
        }
        vorticity_row(nb_rows(centred, d, j, k), inv2h, [ox, oy, oz], mag);
    }
}

/// ω and |ω| of one row from the row and its four clamped neighbour rows
/// (the same cell function everywhere).
#[inline(always)]
fn vorticity_row(rows: [&[Vec3A]; 5], inv2h: f32, om: Rows3, mag: &mut [f32]) {
    let nx = mag.len();
    let [row, ym, yp, zm, zp] = rows;
    let [ox, oy, oz] = om;
    let mut put = |o: usize, (w, l): ([f32; 3], f32)| (ox[o], oy[o], oz[o], mag[o]) = (w[0], w[1], w[2], l);
    let edge = |i: usize| {
        let (xm, xp) = (row[i.saturating_sub(1)], row[(i + 1).min(nx - 1)]);
        vorticity_cell(xm, xp, ym[i], yp[i], zm[i], zp[i], inv2h)
    };
    put(0, edge(0));
    if nx < 2 {
        return;
    }
    put(nx - 1, edge(nx - 1));
    for i in 1..nx - 1 {
        put(i, vorticity_cell(row[i - 1], row[i + 1], ym[i], yp[i], zm[i], zp[i], inv2h));
    }
}

/// Confinement + buoyancy of one cell (components x, y, z) from the |ω|
/// differences along x, y, z (before × 1/(2h)), its ω, its coarse S and
/// buoyancy ΔT, and ε·h = `eh`. Written on scalars and branch-free (the
/// l < 1e-12 case of [`confinement`] is a select) so the row loop
/// vectorises; the same operations in the same order as [`confinement`] +
/// [`buoyancy`] (glam's length and cross).
#[inline(always)]
fn force_cell(g: [f32; 3], om: [f32; 3], s: f32, t: f32, eh: f32, inv2h: f32, c: ForceCoefficients) -> [f32; 3] {
    let (gx, gy, gz) = (g[0] * inv2h, g[1] * inv2h, g[2] * inv2h);
    let l = ((gx * gx) + (gy * gy) + (gz * gz)).sqrt();
    let (nx, ny, nz) = (gx / l, gy / l, gz / l);
    let [wx, wy, wz] = om;
    let f = [eh * (ny * wz - wy * nz), eh * (nz * wx - wz * nx), eh * (nx * wy - wx * ny)];
    let f = if l < 1e-12 { [0.0; 3] } else { f };
    [f[0] + 0.0, f[1] + buoyancy(c.alpha_s, s, c.beta, t), f[2] + 0.0]
}

/// Confinement + buoyancy per cell of z-slab `k` into `fs`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn force_slab(
    omega: &[Vec<f32>; 3],
    mag: &[f32],
    ct: &[f32],
    cs: &[f32],
    d: Dims,
    k: usize,
    dx: f32,
    inv2h: f32,
    c: ForceCoefficients,
    fs: Rows3,
    on: &dyn Fn(usize) -> bool,
) {
    let nx = d.nx;
    let [fx, fy, fz] = fs;
    for j in 0..d.ny {
        let g0 = d.idx(0, j, k);
        let (ctr, csr) = (&ct[g0..g0 + nx], &cs[g0..g0 + nx]);
        let r = nx * j..nx * (j + 1);
        let out = [&mut fx[r.clone()], &mut fy[r.clone()], &mut fz[r]];
        if !on(j) {
            out.into_iter().for_each(|v| v.fill(0.0));
            continue;
        }
        let rows = RowInput { omega, mag, ctr, csr, d, j, k, dx, inv2h, c };
        // The buoyancy's ΔT: ideal gas or Boussinesq (one loop each).
        match c.ideal_gas {
            Some(inv) => force_row(rows, out, |t| ideal_gas_excess(t, inv)),
            None => force_row(rows, out, |t| t),
        }
    }
}

/// The inputs of one [`force_row`].
#[derive(Clone, Copy)]
struct RowInput<'a> {
    omega: &'a [Vec<f32>; 3],
    mag: &'a [f32],
    ctr: &'a [f32],
    csr: &'a [f32],
    d: Dims,
    j: usize,
    k: usize,
    dx: f32,
    inv2h: f32,
    c: ForceCoefficients,
}

/// One row of [`force_slab`]; `tb` maps the coarse ΔT to the buoyancy's ΔT.
#[inline(always)]
fn force_row(r: RowInput, out: Rows3, tb: impl Fn(f32) -> f32) {
    let RowInput { omega, mag, ctr, csr, d, j, k, dx, inv2h, c } = r;
    let nx = d.nx;
    let [fx, fy, fz] = out;
    if c.epsilon.is_nan() || c.epsilon <= 0.0 {
        for i in 0..nx {
            (fx[i], fy[i], fz[i]) = (0.0, buoyancy(c.alpha_s, csr[i], c.beta, tb(ctr[i])), 0.0);
        }
        return;
    }
    let eh = c.epsilon * dx;
    let g0 = d.idx(0, j, k);
    let [row, ym, yp, zm, zp] = nb_rows(mag, d, j, k);
    let (wx, wy, wz) = (&omega[0][g0..g0 + nx], &omega[1][g0..g0 + nx], &omega[2][g0..g0 + nx]);
    let cell = |i: usize, gx: f32| {
        let om = [wx[i], wy[i], wz[i]];
        force_cell([gx, yp[i] - ym[i], zp[i] - zm[i]], om, csr[i], tb(ctr[i]), eh, inv2h, c)
    };
    let mut put = |i: usize, f: [f32; 3]| (fx[i], fy[i], fz[i]) = (f[0], f[1], f[2]);
    put(0, cell(0, row[1.min(nx - 1)] - row[0]));
    if nx < 2 {
        return;
    }
    put(nx - 1, cell(nx - 1, row[nx - 1] - row[nx - 2]));
    // Interior on shifted slices of one length (no bounds checks, so the
    // loop vectorises).
    let n = nx - 2;
    let (xl, xr) = (&row[..n], &row[2..]);
    let (ym, yp, zm, zp) = (&ym[1..=n], &yp[1..=n], &zm[1..=n], &zp[1..=n]);
    let (wx, wy, wz, csr, ctr) = (&wx[1..=n], &wy[1..=n], &wz[1..=n], &csr[1..=n], &ctr[1..=n]);
    let (fx, fy, fz) = (&mut fx[1..=n], &mut fy[1..=n], &mut fz[1..=n]);
    for i in 0..n {
        let g = [xr[i] - xl[i], yp[i] - ym[i], zp[i] - zm[i]];
        let f = force_cell(g, [wx[i], wy[i], wz[i]], csr[i], tb(ctr[i]), eh, inv2h, c);
        (fx[i], fy[i], fz[i]) = (f[0], f[1], f[2]);
    }
}

/// Adds dt·f averaged onto the faces and damps (e^(−k·dt), `damp`): u-faces
/// from the cells left and right, v below and above, w behind and in front
/// (one cell at the walls). v and w run in one pass over the z-slabs. Face
/// rows whose cells beside them are all off (`on`) hold 0 and get no force:
/// they are skipped.
fn face_update(
    vel: &mut MacVelocity,
    force: &[Vec<f32>; 3],
    d: Dims,
    dt: f32,
    damp: f32,
    on: &(dyn Fn(usize, usize) -> bool + Sync),
) {
    let nx = d.nx;
    let hdt = 0.5 * dt;
    let ud = Dims::new(nx + 1, d.ny, d.nz);
    let [fx, fy, fz] = force;
    vel.u.par_chunks_mut(ud.slab()).enumerate().for_each(|(k, slab)| {
        with_avx2!(|| {
            for j in 0..d.ny {
                if !on(j, k) {
                    continue;
                }
                let f = &fx[d.idx(0, j, k)..d.idx(0, j, k) + nx];
                let u = &mut slab[ud.nx * j..ud.nx * (j + 1)];
                u[0] = (u[0] + dt * f[0]) * damp;
                for i in 1..nx {
                    u[i] = (u[i] + hdt * (f[i - 1] + f[i])) * damp;
                }
                u[nx] = (u[nx] + dt * f[nx - 1]) * damp;
            }
        })
    });
    let (vd, wd) = (Dims::new(nx, d.ny + 1, d.nz), Dims::new(nx, d.ny, d.nz + 1));
    let klo_max = d.nz - 1;
    let w_slab = |k: usize, slab: &mut [f32]| {
        let (kl, kh) = (k.saturating_sub(1).min(klo_max), k.min(klo_max));
        for j in 0..d.ny {
            if !on(j, kl) && !on(j, kh) {
                continue;
            }
            let lo = &fz[d.idx(0, j, kl)..][..nx];
            let hi = &fz[d.idx(0, j, kh)..][..nx];
            let w = &mut slab[nx * j..nx * (j + 1)];
            for i in 0..nx {
                w[i] = (w[i] + hdt * (lo[i] + hi[i])) * damp;
            }
        }
    };
    let (w_main, w_last) = vel.w.split_at_mut(d.nz * wd.slab());
    vel.v.par_chunks_mut(vd.slab()).zip(w_main.par_chunks_mut(wd.slab())).enumerate().for_each(|(k, (vs, ws))| {
        with_avx2!(|| {
            for j in 0..=d.ny {
                let (jl, jh) = (j.saturating_sub(1).min(d.ny - 1), j.min(d.ny - 1));
                if !on(jl, k) && !on(jh, k) {
                    continue;
                }
                let lo = &fy[d.idx(0, jl, k)..][..nx];
                let hi = &fy[d.idx(0, jh, k)..][..nx];
                let v = &mut vs[nx * j..nx * (j + 1)];
                for i in 0..nx {
                    v[i] = (v[i] + hdt * (lo[i] + hi[i])) * damp;
                }
            }
            w_slab(k, ws);
        })
    });
    with_avx2!(|| w_slab(d.nz, &mut w_last[..wd.slab()]));
}

#[cfg(test)]
mod tests;
