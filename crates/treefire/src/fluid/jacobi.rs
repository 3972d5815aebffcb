//! Jacobi sweeps of the pressure Poisson equation L ψ = b ([P17 §5]: the
//! projection uses Jacobi iterations), temporally blocked.
//!
//! One sweep is ψ' = (b + Σ neighbours of ψ)/6 with ψ = 0 outside the box
//! (`stencil::jacobi_sweep`). A sweep over the whole 64³ grid streams ψ, ψ'
//! and b (3 MB) through the caches while a core's L2 holds 512 KB, so doing
//! the iterations one full sweep after another moves ≈ 3 MB per iteration.
//! Here each thread owns a z-range and runs a wavefront over its slabs: when
//! level t − 1 (iteration t − 1) of slabs k − 1, k, k + 1 exists, level t of
//! slab k is made at once, so up to [`LEVELS`] iterations happen while their
//! slabs are still in L2 (a ring of 3 slabs per level). A thread also
//! computes, redundantly, the slabs of its neighbours' ranges that its own
//! last level needs (a halo of one slab per remaining level), so threads never
//! wait for each other inside a pass; passes of up to [`LEVELS`] iterations
//! read one full array and write the other. Measured on the project's Zen 1
//! machine (8 MB L3 holds the whole working set) the traffic was not the
//! bound: the speed-up comes from the slab kernel [`jacobi_slab`] (one long
//! aligned AVX2 run per slab instead of 64 short rows), docs/benchmarks.md
//! "Projection".
//!
//! Bit-identity: every cell of every iteration is computed by the same float
//! operations in the same order as `stencil::jacobi_sweep` (its row kernel
//! `row_apply`: interior cells (((((x− + x+) + y−) + y+) + z−) + z+), row-end
//! cells ((((y− + y+) + z−) + z+) + x±), ghost neighbours read as +0.0 and
//! added; then (b + s)·(1/6)), so the result does not depend on the blocking,
//! the thread count or the pass length (tested in `projection`).

use rayon::prelude::*;

use super::grid::Dims;
use super::stencil::row_apply;

/// Iterations per pass (the wavefront depth). 40 Jacobi iterations are ten
/// passes; one thread's rings hold 3 levels × 3 slabs (144 KB at 64²) plus the
/// 5 slabs of b in flight, well inside L2. On one thread the pass length
/// barely matters (2 to 16 measured within noise, docs/benchmarks.md
/// "Projection"): the sweep is bound by the loads of the kernel,
/// not by memory; with more threads each pass costs a halo of
/// LEVELS·(LEVELS − 1)/2 redundant slabs per neighbour (6 of 128 at 64³ on two
/// threads), so it is kept short.
pub const LEVELS: usize = 4;

/// The Jacobi update of one cell from its neighbour sum `s` and right-hand side `b`.
#[inline(always)]
fn update(s: f32, b: f32) -> f32 {
    (b + s) * (1.0 / 6.0)
}

/// One z-slab of a Jacobi sweep: `out` = (b + Σ neighbours)/6, where `c` is the
/// slab of ψ itself, `zm`/`zp` the slabs below/above (the zero slab outside
/// the box) and `zero` at least one zero row. All slabs have `nx·ny` values.
/// Same results as `stencil::jacobi_sweep` on this slab (see the module doc):
/// the first and last rows and the row ends take the reference row kernel's
/// operations; the other cells run as one long vectorised loop over the slab.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn jacobi_slab<'a>(
    c: &'a [f32],
    zm: &'a [f32],
    zp: &'a [f32],
    b: &'a [f32],
    out: &mut [f32],
    nx: usize,
    ny: usize,
    zero: &'a [f32],
) {
    let n = nx * ny;
    let (c, zm, zp, b, out) = (&c[..n], &zm[..n], &zp[..n], &b[..n], &mut out[..n]);
    let row = |f: &'a [f32], j: usize| -> &'a [f32] { &f[j * nx..(j + 1) * nx] };
    let op = |s: f32, _c: f32, b: f32| update(s, b);
    if nx < 3 || ny < 3 {
        for j in 0..ny {
            let ym = if j > 0 { row(c, j - 1) } else { &zero[..nx] };
            let yp = if j + 1 < ny { row(c, j + 1) } else { &zero[..nx] };
            let r = [row(c, j), ym, yp, row(zm, j), row(zp, j)];
            row_apply(&mut out[j * nx..(j + 1) * nx], r, row(b, j), op);
        }
        return;
    }
    // First and last rows: a zero row as y− / y+, exactly as the reference.
    for (j, ym, yp) in [(0, &zero[..nx], row(c, 1)), (ny - 1, row(c, ny - 2), &zero[..nx])] {
        let r = [row(c, j), ym, yp, row(zm, j), row(zp, j)];
        row_apply(&mut out[j * nx..(j + 1) * nx], r, row(b, j), op);
    }
    // Rows 1..ny−1 as one run of cells, starting at (0, 1) so that six of its
    // eight streams keep the alignment of the arrays; the row-end cells get
    // wrong x neighbours (across the row wrap) and are overwritten below.
    let lo = nx;
    let m = (ny - 2) * nx;
    {
        let (xm, xp) = (&c[lo - 1..lo - 1 + m], &c[lo + 1..lo + 1 + m]);
        let (ym, yp) = (&c[lo - nx..lo - nx + m], &c[lo + nx..lo + nx + m]);
        let (zm, zp, b, o) = (&zm[lo..lo + m], &zp[lo..lo + m], &b[lo..lo + m], &mut out[lo..lo + m]);
        for i in 0..m {
            let s = xm[i] + xp[i] + ym[i] + yp[i] + zm[i] + zp[i];
            o[i] = update(s, b[i]);
        }
    }
    // Row ends of rows 1..ny−1: (((y− + y+) + z−) + z+) + the one x neighbour.
    for j in 1..ny - 1 {
        for (q, x) in [(j * nx, j * nx + 1), (j * nx + nx - 1, j * nx + nx - 2)] {
            debug_assert!(q + nx < n && x < n);
            // SAFETY: 1 ≤ j ≤ ny − 2 and 0 ≤ q − j·nx < nx, so q − nx ≥ 0,
            // q + nx < nx·ny = n and x < n; every slice has n values.
            let (s, cx, bq) = unsafe {
                let g = |f: &[f32], i: usize| *f.get_unchecked(i);
                (g(c, q - nx) + g(c, q + nx) + g(zm, q) + g(zp, q), g(c, x), g(b, q))
            };
            // SAFETY: q < n = out.len() (as above).
            unsafe { *out.get_unchecked_mut(q) = update(s + cx, bq) };
        }
    }
}

/// Per-thread rings of the wavefront, made once.
#[derive(Debug, Clone)]
pub struct JacobiRings {
    dims: Dims,
    /// One ring per z-range: (LEVELS − 1) levels × 3 slabs.
    rings: Vec<Vec<f32>>,
    /// One zero slab (ψ outside the box, and ψ = 0 before the first iteration).
    zero: Vec<f32>,
}

impl JacobiRings {
    /// Rings for up to `threads` z-ranges of a grid of `dims`.
    pub fn new(dims: Dims, threads: usize) -> Self {
        let ring = (LEVELS - 1) * 3 * dims.slab();
        Self { dims, rings: vec![vec![0.0; ring]; threads.clamp(1, dims.nz.max(1))], zero: vec![0.0; dims.slab()] }
    }

    /// `iterations` Jacobi sweeps of L ψ = b from ψ = 0; `x` and `tmp` are
    /// the two full arrays (their contents are overwritten); returns true
    /// when the result is in `x`, false when it is in `tmp`. Bit-identical
    /// to `iterations` calls of `stencil::jacobi_sweep` from ψ = 0.
    pub fn solve(&mut self, iterations: u32, b: &[f32], x: &mut [f32], tmp: &mut [f32]) -> bool {
        let d = self.dims;
        if iterations == 0 {
            x[..d.len()].par_iter_mut().for_each(|v| *v = 0.0);
        }
        if d.is_empty() || iterations == 0 {
            return true;
        }
        let ranges = rayon::current_num_threads().clamp(1, self.rings.len());
        let chunk = d.nz.div_ceil(ranges);
        let mut left = iterations as usize;
        let mut in_x = true;
        let mut first = true;
        while left > 0 {
            let levels = left.min(LEVELS);
            let (src, dst) = if in_x { (&*x, &mut *tmp) } else { (&*tmp, &mut *x) };
            let src = if first { None } else { Some(src) };
            let (zero, rings) = (&self.zero, &mut self.rings);
            dst[..d.len()].par_chunks_mut(chunk * d.slab()).zip(rings.par_iter_mut()).enumerate().for_each(
                |(r, (out, ring))| {
                    #[cfg(target_arch = "x86_64")]
                    if super::simd::simd_enabled() {
                        // SAFETY: the CPU has AVX2 (checked by `simd_enabled`).
                        unsafe { wavefront_avx2(src, b, out, ring, zero, d, r * chunk, levels) };
                        return;
                    }
                    wavefront(src, b, out, ring, zero, d, r * chunk, levels)
                },
            );
            in_x = !in_x;
            first = false;
            left -= levels;
        }
        in_x
    }
}

/// [`wavefront`] compiled for AVX2 (8 lanes instead of 4; the same operations,
/// so bit-identical).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn wavefront_avx2(
    src: Option<&[f32]>,
    b: &[f32],
    out: &mut [f32],
    ring: &mut [f32],
    zero: &[f32],
    d: Dims,
    k0: usize,
    levels: usize,
) {
    wavefront(src, b, out, ring, zero, d, k0, levels)
}

/// `levels` Jacobi iterations over slabs `k0 .. k0 + out.len()/slab` (output
/// `out`), from ψ = `src` (None: ψ = 0), with the halo slabs recomputed.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn wavefront(
    src: Option<&[f32]>,
    b: &[f32],
    out: &mut [f32],
    ring: &mut [f32],
    zero: &[f32],
    d: Dims,
    k0: usize,
    levels: usize,
) {
    let n = d.slab();
    let k1 = k0 + out.len() / n;
    let nz = d.nz as isize;
    // Level t covers [lo(t), hi(t)): the output range widened by the levels still to come.
    let lo = |t: usize| k0.saturating_sub(levels - t);
    let hi = |t: usize| (k1 + levels - t).min(d.nz);
    let slot = |t: usize, k: usize| ((t - 1) * 3 + k % 3) * n;
    for s in lo(1)..hi(1) + levels - 1 {
        for t in 1..=levels {
            let Some(k) = s.checked_sub(t - 1) else { break };
            if k < lo(t) || k >= hi(t) {
                continue;
            }
            // Level t − 1 of slab kk: ring, the source array, or zero (outside the box / ψ = 0).
            let (below, above) = ring.split_at_mut((t - 1) * 3 * n);
            let get = |kk: isize| -> &[f32] {
                if kk < 0 || kk >= nz {
                    return &zero[..n];
                }
                let kk = kk as usize;
                if t == 1 {
                    return src.map_or(&zero[..n], |f| &f[kk * n..(kk + 1) * n]);
                }
                debug_assert!(kk >= lo(t - 1) && kk < hi(t - 1));
                let q = slot(t - 1, kk);
                &below[q..q + n]
            };
            let ki = k as isize;
            let (c, zm, zp) = (get(ki), get(ki - 1), get(ki + 1));
            let bk = &b[k * n..(k + 1) * n];
            let dst = if t == levels {
                &mut out[(k - k0) * n..(k - k0 + 1) * n]
            } else {
                &mut above[k % 3 * n..(k % 3 + 1) * n]
            };
            jacobi_slab(c, zm, zp, bk, dst, d.nx, d.ny, zero);
        }
    }
}
