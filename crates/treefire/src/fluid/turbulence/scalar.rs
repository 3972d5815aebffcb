//! The sub-grid eddy diffusion of T and S: one explicit, conservative
//! (flux-form) substep with the cooling and sources of the last substep
//! (`temperature::scalar_pass`'s counterpart with the eddy diffusivity).

use rayon::prelude::*;

use super::super::grid::Dims;
use super::super::simd::with_avx2;
use super::super::temperature::{all_zero_bits, cool_and_flush_row, FLUSH_SMOKE, MAX_DIFFUSION_NUMBER};
use super::MAX_ROW;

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
                        quiet_row(to, so, hs, ss, c.last);
                        continue;
                    }
                    let rt = row_rates(&mut cache, alpha_t, cd, up, d, j, nb_planes, c);
                    let tr = rows_zero(t_in, d, j, k, zero);
                    diffuse_row(to, tr, rt, nx, lo..hi);
                    let sr = rows_zero(s_in, d, j, k, zero);
                    diffuse_row(so, sr, rt, nx, lo..hi);
                    finish_row(to, so, hs, ss, lo..hi, c);
                }
            })
        });
}

/// A row of [`eddy_scalar_pass`] with zero fields around it: the result is
/// the sources (last substep, consumed) or zero.
#[inline(always)]
fn quiet_row(to: &mut [f32], so: &mut [f32], hs: &mut [f32], ss: &mut [f32], last: bool) {
    if last {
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
}

/// The per-cell diffusion numbers of fine row (j, k) and its four
/// neighbour rows, from `cache` (filled on a miss); `nb_planes`: the coarse
/// planes of k, k − 1 and k + 1.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn row_rates<'c>(
    cache: &'c mut RowCache,
    alpha_t: &[f32],
    cd: Dims,
    up: usize,
    d: Dims,
    j: usize,
    nb_planes: [usize; 3],
    c: EddyPass,
) -> [&'c [f32]; 5] {
    let (jm, jp) = (j.saturating_sub(1), (j + 1).min(d.ny - 1));
    // Slots: coarse row j/up of planes kc, below, above.
    let want = [(j / up, 0), (jm / up, 0), (jp / up, 0), (j / up, 1), (j / up, 2)];
    let mut slot = [0usize; 5];
    for (q, &(jc, pl)) in want.iter().enumerate() {
        let plane = nb_planes[pl];
        slot[q] = cache.fill(jc, plane, |r| expand_coarse(r, alpha_t, cd, up, (jc, plane), c.alpha, c.k));
    }
    let cache = &*cache;
    slot.map(|q| &cache.rows[q][..d.nx])
}

/// The rest of a diffused row of [`eddy_scalar_pass`]: zeros outside
/// `cells`, then (last substep) cooling and the sources, and the smoke flush.
#[inline(always)]
fn finish_row(
    to: &mut [f32],
    so: &mut [f32],
    hs: &mut [f32],
    ss: &mut [f32],
    cells: std::ops::Range<usize>,
    c: EddyPass,
) {
    let (lo, hi) = (cells.start, cells.end);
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
    super::super::stencil::rows(f, d, j, k, zero)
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
