//! The plume model (docs/physics.md "Plume model"):
//! what the coarse fire grid does not resolve.
//!
//! - Sub-grid mixing: a Smagorinsky (1963) eddy diffusivity for T and S,
//!   α_t = (C_s Δ)²·|S̄| / Pr_t, with |S̄| = √(2 S̄ᵢⱼ S̄ᵢⱼ) the resolved strain
//!   rate of the velocity grid and Δ its cell size, added to the molecular α
//!   in a conservative (flux-form) explicit diffusion of T and S that also
//!   does the cooling and sources of `temperature::scalar_pass`.
//! - Ideal-gas buoyancy: the buoyant acceleration of a parcel is
//!   g·ΔT/T (T absolute), not the Boussinesq g·ΔT/T_amb.
//!
//! Departure from [P17]: §5 and Table 2 diffuse T with the molecular
//! α = 0.8e-4 m² s⁻¹ only and use the Boussinesq buoyancy of Fedkiw et al.
//! 2001, because [P17] runs at 64³ over a single tree; at that resolution the
//! plume's entrainment of cold air is sub-grid, and without a model of it
//! the plume stays at the flame temperature to the top of the domain
//! (measured for the default scene's ground fire: 1070 K excess at 4.7 m,
//! where Heskestad gives 520 K for the run's own Q_c = 2.3 MW;
//! tests/fluid_plume_correlation.rs).

use glam::Vec3A;
use rayon::prelude::*;

use super::grid::Dims;
use super::simd::with_avx2;
use super::temperature::{all_zero_bits, cool_and_flush_row, FLUSH_SMOKE, MAX_DIFFUSION_NUMBER};
use super::velocity::MacVelocity;

/// Upper limit of `fire.eddy_substeps`.
pub const MAX_EDDY_SUBSTEPS: u32 = 8;

/// Longest scalar row the pass supports (2 × the largest velocity resolution).
pub const MAX_ROW: usize = 512;

/// Celsius to kelvin offset.
pub const KELVIN: f32 = 273.15;

/// |S̄| = √(2 S̄ᵢⱼ S̄ᵢⱼ), s⁻¹, from the velocity gradient `g[i][j]` = ∂uᵢ/∂xⱼ
/// (S̄ᵢⱼ = ½(∂uᵢ/∂xⱼ + ∂uⱼ/∂xᵢ); Smagorinsky 1963).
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

/// Coefficients of one [`eddy_scalar_pass`].
#[derive(Debug, Clone, Copy)]
pub struct EddyPass {
    /// dt_sub / h², s m⁻² (r = α·k per cell, capped at 1/6).
    pub k: f32,
    /// Molecular diffusivity α, m² s⁻¹.
    pub alpha: f32,
    /// γ·dt on the last substep, else 0.
    pub gamma_dt: f32,
    /// 1/T_ref, K⁻¹.
    pub inv_t_ref: f32,
    /// Whether this is the last substep (cooling, flush and sources).
    pub last: bool,
}

/// The scalar fields of one pass: inputs, outputs and the splat sources
/// (consumed on the last substep).
pub struct EddyFields<'a> {
    /// ΔT in, K.
    pub t_in: &'a [f32],
    /// ΔT out, K.
    pub t_out: &'a mut [f32],
    /// S in.
    pub s_in: &'a [f32],
    /// S out.
    pub s_out: &'a mut [f32],
    /// Heat source, K per cell (reset to 0 on the last substep).
    pub heat_src: &'a mut [f32],
    /// Smoke source per cell (reset to 0 on the last substep).
    pub smoke_src: &'a mut [f32],
}

/// Fills `r[..up·cd.nx]` with the per-cell diffusion numbers of the fine rows
/// over coarse row (jc, kc): `fine_alpha + α_t` of the coarse cell times
/// `kk`, capped at 1/6.
#[inline(always)]
fn expand_coarse(
    r: &mut [f32],
    alpha_t: &[f32],
    cd: Dims,
    up: usize,
    (jc, kc): (usize, usize),
    fine_alpha: f32,
    kk: f32,
) {
    let row = &alpha_t[cd.idx(0, jc, kc)..][..cd.nx];
    let v = |a: f32| ((fine_alpha + a) * kk).min(MAX_DIFFUSION_NUMBER);
    if up == 2 {
        for (o, &a) in r[..2 * cd.nx].chunks_exact_mut(2).zip(row) {
            let x = v(a);
            o[0] = x;
            o[1] = x;
        }
    } else {
        for (ci, &a) in row.iter().enumerate() {
            r[ci * up..(ci + 1) * up].fill(v(a));
        }
    }
}

/// One explicit substep of ∂φ/∂t = ∇·((α + α_t)∇φ) for φ = ΔT and φ = S
/// (the same diffusivity: Schmidt = Prandtl), in flux form: the flux between
/// neighbours p, q is ½(r_p + r_q)(φ_q − φ_p), so Σφ is conserved up to the
/// zero-ghost outer boundary. On the last substep ΔT is also cooled
/// (`temperature::radiative_cooling`) and both get their sources, exactly as
/// `temperature::scalar_pass` does.
///
/// `alpha_t`: α_t per velocity cell (dims `cd`), `up` scalar cells per
/// velocity cell, `d` the scalar dims (nx ≤ [`MAX_ROW`]), `zero` a zero row.
/// `rows_on` as in `scalar_pass`: the cells `[lo, hi)` of each row that may
/// be non-zero. A row without any has ΔT = S = 0 on it and its four
/// neighbour rows, so its result is its sources alone; in the others the
/// stencil and the cooling run on `lo..hi` only, the cells outside holding
/// zeros all around (bit-identical to the whole row: the stencil of zeros is
/// exactly 0 and cooling leaves 0 alone).
#[allow(clippy::too_many_arguments)]
pub fn eddy_scalar_pass(
    f: EddyFields,
    alpha_t: &[f32],
    cd: Dims,
    up: usize,
    d: Dims,
    c: EddyPass,
    zero: &[f32],
    rows_on: Option<&[[u32; 2]]>,
) {
    assert!(d.nx <= MAX_ROW && d.nx >= 2, "scalar rows of {} cells (2..={MAX_ROW} supported)", d.nx);
    let span = |j: usize, k: usize| {
        rows_on.map_or((0, d.nx), |r| {
            let [lo, hi] = r[j + d.ny * k];
            ((lo as usize).min(d.nx), (hi as usize).min(d.nx))
        })
    };
    let slab = d.slab();
    let EddyFields { t_in, t_out, s_in, s_out, heat_src, smoke_src } = f;
    let nx = d.nx;
    t_out[..d.len()]
        .par_chunks_mut(slab)
        .zip(s_out[..d.len()].par_chunks_mut(slab))
        .zip(heat_src[..d.len()].par_chunks_mut(slab).zip(smoke_src[..d.len()].par_chunks_mut(slab)))
        .enumerate()
        .for_each(|(k, ((to, so), (hs, ss)))| {
            with_avx2!(|| {
                // Per-cell r (molecular + eddy for T, eddy for S) of the
                // coarse rows the fine rows use, expanded to fine rows and
                // cached: consecutive fine rows share most of their coarse
                // rows (each is expanded about once per slab, not up to
                // five times per fine row); faces average two cells.
                let mut cache = RowCache::new();
                let kc = k / up;
                let nb_planes = [kc, k.saturating_sub(1) / up, (k + 1).min(d.nz - 1) / up];
                for j in 0..d.ny {
                    let rr = j * nx..(j + 1) * nx;
                    let (to, so, hs, ss) = (&mut to[rr.clone()], &mut so[rr.clone()], &mut hs[rr.clone()], &mut ss[rr]);
                    let (lo, hi) = span(j, k);
                    if lo >= hi {
                        // Zero fields around: the result is the sources (last
                        // substep) or zero.
                        if c.last {
                            sources_only(to, hs);
                            if all_zero_bits(ss) {
                                so.fill(0.0);
                            } else {
                                for (o, s) in so.iter_mut().zip(ss.iter_mut()) {
                                    *o = if *s >= FLUSH_SMOKE { *s } else { 0.0 };
                                    *s = 0.0;
                                }
                            }
                        } else {
                            to.fill(0.0);
                            so.fill(0.0);
                        }
                        continue;
                    }
                    let (jm, jp) = (j.saturating_sub(1), (j + 1).min(d.ny - 1));
                    // Slots: coarse row j/up of planes kc, below, above.
                    let want = [(j / up, 0), (jm / up, 0), (jp / up, 0), (j / up, 1), (j / up, 2)];
                    let mut slot = [0usize; 5];
                    for (q, &(jc, pl)) in want.iter().enumerate() {
                        let plane = nb_planes[pl];
                        slot[q] =
                            cache.fill(jc, plane, |r| expand_coarse(r, alpha_t, cd, up, (jc, plane), c.alpha, c.k));
                    }
                    let rt = slot.map(|q| &cache.rows[q][..nx]);
                    let tr = rows_zero(t_in, d, j, k, zero);
                    diffuse_row(to, tr, rt, nx, lo..hi);
                    let sr = rows_zero(s_in, d, j, k, zero);
                    diffuse_row(so, sr, rt, nx, lo..hi);
                    for out in [&mut *to, &mut *so] {
                        out[..lo].fill(0.0);
                        out[hi..].fill(0.0);
                    }
                    cool_and_flush_row(&mut to[lo..hi], c.last && c.gamma_dt > 0.0, c.gamma_dt, c.inv_t_ref);
                    if c.last {
                        // An all-+0.0 source row adds nothing (the flushed ΔT
                        // has no −0.0) and needs no zeroing: skipped.
                        if !all_zero_bits(hs) {
                            for (o, s) in to.iter_mut().zip(hs.iter_mut()) {
                                *o += *s;
                                *s = 0.0;
                            }
                        }
                        if all_zero_bits(ss) {
                            // flush(S + 0) = flush(S): −0.0 and NaN flush to 0 either way.
                            so.iter_mut().for_each(|v| *v = if *v >= FLUSH_SMOKE { *v } else { 0.0 });
                        } else {
                            for (o, s) in so.iter_mut().zip(ss.iter_mut()) {
                                let v = *o + *s;
                                *o = if v >= FLUSH_SMOKE { v } else { 0.0 };
                                *s = 0.0;
                            }
                        }
                    } else {
                        so.iter_mut().for_each(|v| *v = if *v >= FLUSH_SMOKE { *v } else { 0.0 });
                    }
                }
            })
        });
}

/// out = src, src = 0 (a row with zero fields around it).
#[inline(always)]
fn sources_only(out: &mut [f32], src: &mut [f32]) {
    if all_zero_bits(src) {
        out.fill(0.0);
    } else {
        out.copy_from_slice(src);
        src.fill(0.0);
    }
}

/// Expanded diffusion-number rows of a few coarse rows (see
/// [`eddy_scalar_pass`]), keyed by (coarse row, coarse plane); a slot is
/// refilled when another row maps to it, so a lookup is always right.
struct RowCache {
    rows: [[f32; MAX_ROW]; 9],
    keys: [(usize, usize); 9],
}

impl RowCache {
    fn new() -> Self {
        Self { rows: [[0.0; MAX_ROW]; 9], keys: [(usize::MAX, usize::MAX); 9] }
    }

    /// The slot of coarse row `jc` of plane `plane`, filled by `make` unless
    /// it holds that row already. Slot = jc mod 3 and the plane mod 3, so
    /// the rows jc − 1, jc, jc + 1 of three consecutive planes never collide.
    #[inline(always)]
    fn fill(&mut self, jc: usize, plane: usize, make: impl FnOnce(&mut [f32])) -> usize {
        let q = jc % 3 + 3 * (plane % 3);
        if self.keys[q] != (jc, plane) {
            make(&mut self.rows[q]);
            self.keys[q] = (jc, plane);
        }
        q
    }
}

/// Row (j, k) of `f` and its four neighbour rows, zero rows outside the box
/// (the ambient ghost: ΔT = 0, S = 0).
#[inline(always)]
fn rows_zero<'a>(f: &'a [f32], d: Dims, j: usize, k: usize, zero: &'a [f32]) -> [&'a [f32]; 5] {
    super::stencil::rows(f, d, j, k, zero)
}

/// out_i = φ_i + Σ_q ½(r_i + r_q)(φ_q − φ_i) over the six neighbours; the
/// ghost beyond the x ends is 0 with the cell's own r (`r[1..5]` at the y/z
/// walls are the clamped rows' r, whose average with r_i is the same kind of
/// face value). Only the cells `cells` of the row are written.
#[inline(always)]
fn diffuse_row(out: &mut [f32], p: [&[f32]; 5], r: [&[f32]; 5], n: usize, cells: std::ops::Range<usize>) {
    let (c, ym, yp, zm, zp) = (&p[0][..n], &p[1][..n], &p[2][..n], &p[3][..n], &p[4][..n]);
    let (rc, rym, ryp, rzm, rzp) = (&r[0][..n], &r[1][..n], &r[2][..n], &r[3][..n], &r[4][..n]);
    let out = &mut out[..n];
    // The y and z terms of an end cell (an `#[inline(always)]` fn, so that
    // it inlines into the AVX2 copy of the caller: called twice, a closure
    // stayed out of line).
    #[inline(always)]
    fn side(p: [&[f32]; 5], r: [&[f32]; 5], i: usize) -> f32 {
        let [c, ym, yp, zm, zp] = p;
        let [rc, rym, ryp, rzm, rzp] = r;
        let ci = c[i];
        0.5 * ((rc[i] + rym[i]) * (ym[i] - ci)
            + (rc[i] + ryp[i]) * (yp[i] - ci)
            + (rc[i] + rzm[i]) * (zm[i] - ci)
            + (rc[i] + rzp[i]) * (zp[i] - ci))
    }
    // Ends: the outside neighbour is the zero ghost across a face of r_i.
    let (lo, hi) = (cells.start, cells.end.min(n));
    if lo >= hi {
        return;
    }
    if lo == 0 {
        out[0] = c[0] + side(p, r, 0) + 0.5 * (rc[0] + rc[1]) * (c[1] - c[0]) - rc[0] * c[0];
    }
    if hi == n {
        out[n - 1] =
            c[n - 1] + side(p, r, n - 1) + 0.5 * (rc[n - 1] + rc[n - 2]) * (c[n - 2] - c[n - 1]) - rc[n - 1] * c[n - 1];
    }
    // Inner cells a..b.
    let (a, b) = (lo.max(1), hi.min(n - 1));
    if a >= b {
        return;
    }
    let (cl, cc, cr) = (&c[a - 1..b - 1], &c[a..b], &c[a + 1..b + 1]);
    let (rl, r0, rr) = (&rc[a - 1..b - 1], &rc[a..b], &rc[a + 1..b + 1]);
    let (ym, yp, zm, zp) = (&ym[a..b], &yp[a..b], &zm[a..b], &zp[a..b]);
    let (rym, ryp, rzm, rzp) = (&rym[a..b], &ryp[a..b], &rzm[a..b], &rzp[a..b]);
    let m = b - a;
    let out = &mut out[a..b];
    for i in 0..m {
        let ci = cc[i];
        let s = (r0[i] + rl[i]) * (cl[i] - ci)
            + (r0[i] + rr[i]) * (cr[i] - ci)
            + (r0[i] + rym[i]) * (ym[i] - ci)
            + (r0[i] + ryp[i]) * (yp[i] - ci)
            + (r0[i] + rzm[i]) * (zm[i] - ci)
            + (r0[i] + rzp[i]) * (zp[i] - ci);
        out[i] = ci + 0.5 * s;
    }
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
mod tests {
    use super::*;

    #[test]
    fn strain_of_shear_and_rotation() {
        // Simple shear u = γ̇·y: |S̄| = γ̇; solid rotation has no strain.
        let shear = [[0.0, 3.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
        assert!((strain_rate(shear) - 3.0).abs() < 1e-6);
        let rot = [[0.0, -2.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
        assert_eq!(strain_rate(rot), 0.0);
    }

    #[test]
    fn ideal_gas_buoyancy_is_g_dt_over_t() {
        // 1080 K above 293.15 K: g·ΔT/T = 9.81·1080/1373.15 = 7.72 m s⁻², with β = g/T_amb.
        let beta = 9.81 / 293.15;
        let a = beta * ideal_gas_excess(1080.0, 1.0 / 293.15);
        assert!((a - 7.716).abs() < 0.01, "{a}");
        // Small excess: Boussinesq.
        assert!((ideal_gas_excess(1.0, 1.0 / 293.15) - 1.0).abs() < 0.004);
    }

    /// One [`eddy_scalar_pass`] of ΔT and S (`fields`) with the sources
    /// `src` on the scalar grid `dims[1]` (velocity grid `dims[0]`, 2×
    /// upsampled); returns ΔT and S out.
    fn last_pass(
        fields: [&[f32]; 2],
        src: [&mut [f32]; 2],
        alpha_t: &[f32],
        dims: [Dims; 2],
        c: EddyPass,
        rows: Option<&[[u32; 2]]>,
    ) -> (Vec<f32>, Vec<f32>) {
        let [cd, d] = dims;
        let (mut t_out, mut s_out) = (vec![f32::NAN; d.len()], vec![f32::NAN; d.len()]);
        let [heat_src, smoke_src] = src;
        let f =
            EddyFields { t_in: fields[0], t_out: &mut t_out, s_in: fields[1], s_out: &mut s_out, heat_src, smoke_src };
        eddy_scalar_pass(f, alpha_t, cd, 2, d, c, &vec![0.0; d.nx], rows);
        (t_out, s_out)
    }

    #[test]
    fn eddy_diffusion_conserves_heat_and_smoke() {
        let d = Dims::new(8, 6, 5);
        let cd = Dims::new(4, 3, 3);
        let n = d.len();
        let t_in: Vec<f32> = (0..n).map(|q| if (q * 7919) % 13 < 4 { 100.0 + q as f32 } else { 0.0 }).collect();
        // Zero near the walls so no heat leaves through the zero ghost.
        let interior = |q: usize| {
            let (i, j, k) = (q % d.nx, (q / d.nx) % d.ny, q / d.slab());
            i > 0 && i + 1 < d.nx && j > 0 && j + 1 < d.ny && k > 0 && k + 1 < d.nz
        };
        let t_in: Vec<f32> = t_in.iter().enumerate().map(|(q, &v)| if interior(q) { v } else { 0.0 }).collect();
        let s_in: Vec<f32> = t_in.iter().map(|v| v * 0.01).collect();
        let alpha_t: Vec<f32> = (0..cd.len()).map(|q| 0.01 * (1 + q % 5) as f32).collect();
        let (mut hs, mut ss) = (vec![0.0; n], vec![0.0; n]);
        let c = EddyPass { k: 0.03 / (0.05 * 0.05), alpha: 1e-4, gamma_dt: 0.0, inv_t_ref: 1e-3, last: true };
        let (t_out, s_out) = last_pass([&t_in, &s_in], [&mut hs, &mut ss], &alpha_t, [cd, d], c, None);
        let sum = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>();
        assert!((sum(&t_out) - sum(&t_in)).abs() < 1e-3 * sum(&t_in), "{} vs {}", sum(&t_out), sum(&t_in));
        assert!((sum(&s_out) - sum(&s_in)).abs() < 1e-3 * sum(&s_in));
        // It did diffuse, and stayed within the input's bounds (r ≤ 1/6).
        assert!(t_out.iter().zip(&t_in).any(|(a, b)| (a - b).abs() > 1.0));
        let max_in = t_in.iter().fold(0.0f32, |m, &v| m.max(v));
        assert!(t_out.iter().all(|&v| (0.0..=max_in).contains(&v)));
    }

    #[test]
    fn row_spans_give_the_whole_rows_result() {
        // Fields non-zero in two boxes only; per row the span of cells within
        // one sample of them (in x, y and z). The pass on the spans must give
        // the whole-row pass's values bit for bit, sources and cooling included.
        let d = Dims::new(20, 10, 9);
        let cd = Dims::new(10, 5, 5);
        let n = d.len();
        let boxed = |i: usize, j: usize, k: usize| {
            ((3..7).contains(&i) && (2..5).contains(&j) && (1..4).contains(&k))
                || ((14..20).contains(&i) && (6..10).contains(&j) && (5..9).contains(&k))
        };
        let mut t_in = vec![0.0f32; n];
        for k in 0..d.nz {
            for j in 0..d.ny {
                for i in 0..d.nx {
                    if boxed(i, j, k) {
                        t_in[d.idx(i, j, k)] = 300.0 + ((i * 31 + j * 7 + k * 3) % 17) as f32 * 40.0;
                    }
                }
            }
        }
        let s_in: Vec<f32> = t_in.iter().map(|v| v * 0.003).collect();
        let alpha_t: Vec<f32> = (0..cd.len()).map(|q| 0.004 * (1 + q % 5) as f32).collect();
        let mut spans = vec![[0u32, 0]; d.ny * d.nz];
        for k in 0..d.nz {
            for j in 0..d.ny {
                let near = |i: usize| {
                    let r = |c: usize, m: usize| c.saturating_sub(1)..=(c + 1).min(m - 1);
                    r(k, d.nz).any(|kk| r(j, d.ny).any(|jj| r(i, d.nx).any(|ii| boxed(ii, jj, kk))))
                };
                let cells: Vec<usize> = (0..d.nx).filter(|&i| near(i)).collect();
                if let (Some(&lo), Some(&hi)) = (cells.first(), cells.last()) {
                    spans[j + d.ny * k] = [lo as u32, hi as u32 + 1];
                }
            }
        }
        assert!(spans.iter().any(|s| s[0] > 0) && spans.iter().any(|s| s[0] == s[1]));
        let run = |rows: Option<&[[u32; 2]]>| {
            let mut hs: Vec<f32> = (0..n).map(|q| if q % 23 == 0 { 50.0 } else { 0.0 }).collect();
            let mut ss: Vec<f32> = (0..n).map(|q| if q % 29 == 0 { 0.2 } else { 0.0 }).collect();
            let c = EddyPass { k: 0.03 / (0.05 * 0.05), alpha: 1e-4, gamma_dt: 0.05, inv_t_ref: 1e-3, last: true };
            let (t_out, s_out) = last_pass([&t_in, &s_in], [&mut hs, &mut ss], &alpha_t, [cd, d], c, rows);
            (t_out, s_out, hs, ss)
        };
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let (whole, spanned) = (run(None), run(Some(&spans)));
        assert!(bits(&whole.0) == bits(&spanned.0), "ΔT differs");
        assert!(bits(&whole.1) == bits(&spanned.1), "S differs");
        assert!(bits(&whole.2) == bits(&spanned.2) && bits(&whole.3) == bits(&spanned.3), "sources differ");
        // It did diffuse out of the boxes, and cooled.
        assert!((0..n).any(|q| t_in[q] == 0.0 && whole.0[q] > 1.0 && q % 23 != 0));
    }

    #[test]
    fn substeps_are_capped() {
        assert_eq!(eddy_substeps(0.0, 0.03, 0.07, 2), 1);
        assert_eq!(eddy_substeps(1.0, 0.03, 0.07, 2), 2);
        let n = eddy_substeps(0.05, 0.03, 0.073, 4);
        assert!(0.05 * 0.03 / n as f32 / (0.073 * 0.073) <= MAX_DIFFUSION_NUMBER + 1e-6);
    }
}
