//! The fused zero-ghost pair pass (module doc of `advect`): the z-slabs are
//! split into one contiguous chunk per thread, and each chunk sweeps its
//! slabs upwards, pass 1 running ahead of pass 2 in a per-chunk ring of
//! slabs that stays in cache. The rows are computed by the shared row
//! kernels of `rows`, so the values are those of the two-pass order.

use glam::Vec3A;
use rayon::prelude::*;

use super::rows::{pass1_row, pass2_row, soa_stride, PairCtx};
use crate::fluid::grid::{balanced_cuts, Dims};
use crate::fluid::simd::with_avx2;
use crate::fluid::tiles::TILE;

/// Largest slab ring of the fused pass (slabs).
pub(super) const RING_MAX: usize = 16;

/// Safety margin (cells) on the forward z-displacement range: covers the
/// round-off of its interpolation, which is a convex combination.
const Z_MARGIN: f32 = 1.0 / 64.0;

/// Most chunks of the fused pass (more rings share the work of this many).
const FUSED_MAX_CHUNKS: usize = 64;

/// Relative cost of a slab's active tile against an inactive one in the
/// fused pass (traced and interpolated against written as 0): the chunk
/// cuts balance active tiles, with the inactive ones as a small base.
const ACTIVE_TILE_WEIGHT: u64 = 64;

/// One chunk's slab ring of the fused pass: φ̂ of both fields for
/// `RING_MAX + 1` slabs (the extra one holds the copy of slot 0), limiter
/// bounds for `RING_MAX` slabs, per slot and row whether φ̂ may be non-zero,
/// and the blended displacement rows of the two traces (x, y, z component
/// rows of `stride` values: the trace row plus `LANES` of padding).
#[derive(Debug, Clone)]
pub(super) struct Ring {
    hat: [Vec<f32>; 2],
    bounds: [Vec<[f32; 2]>; 2],
    row_dirty: Vec<u8>,
    rows: [Vec<f32>; 2],
    stride: usize,
}

impl Ring {
    fn new(d: Dims, trace_nx: usize) -> Self {
        let (sl, stride) = (d.slab(), soa_stride(trace_nx));
        Self {
            hat: [vec![0.0; (RING_MAX + 1) * sl], vec![0.0; (RING_MAX + 1) * sl]],
            bounds: [vec![[0.0; 2]; RING_MAX * sl], vec![[0.0; 2]; RING_MAX * sl]],
            row_dirty: vec![1; (RING_MAX + 1) * d.ny],
            rows: [vec![0.0; 3 * stride], vec![0.0; 3 * stride]],
            stride,
        }
    }
    pub(super) fn fits(&self, d: Dims, trace_nx: usize) -> bool {
        self.hat[0].len() == (RING_MAX + 1) * d.slab()
            && self.row_dirty.len() == (RING_MAX + 1) * d.ny
            && self.stride == soa_stride(trace_nx)
    }
}

/// Grows the fused pass's rings to `count` for a grid of `d` samples (only
/// allocates when too few or sized for another grid).
pub(super) fn reserve_rings(rings: &mut Vec<Ring>, d: Dims, trace_nx: usize, count: usize) {
    if rings.first().is_some_and(|r| !r.fits(d, trace_nx)) {
        rings.clear();
    }
    while rings.len() < count {
        rings.push(Ring::new(d, trace_nx));
    }
}

/// Runs the fused pass into `a_out`, `b_out` when it can: the forward
/// z-range over the trace rows pass 2 uses (`need`, all when `None`) fits
/// a ring, and the rings fit the grid. Returns false (nothing written)
/// otherwise; the caller then runs the two passes over the whole grid.
pub(super) fn try_fused(
    cx: &PairCtx,
    need: Option<&[u8]>,
    rings: &mut [Ring],
    a_out: &mut [f32],
    b_out: &mut [f32],
) -> bool {
    let (d, td) = (cx.lay.dims, cx.tv.dims);
    let Some((zlo, zhi)) = fwd_z_window(cx.fwd, td, need, cx.scale) else { return false };
    let r = ((zhi - zlo + 1) as usize).next_power_of_two().max(2);
    // The rings are made with the scratch (one per thread of the pool it
    // was built in); a bigger pool shares them in fewer chunks, and rings
    // for another grid fall back to the two passes: the step never
    // allocates. The chunking does not change the result.
    let chunks = rayon::current_num_threads().clamp(1, d.nz).min(rings.len());
    if r > RING_MAX || chunks == 0 || !rings[0].fits(d, td.nx) {
        return false;
    }
    fused_pair(cx, (zlo, zhi), r, &mut rings[..chunks], a_out, b_out);
    true
}

/// Slab window of pass 2: slab k reads φ̂ and bounds of slabs
/// `k + zlo ..= k + zhi` only, from the range of the forward z-displacement
/// (`fwd` in trace cells, ×`scale` field cells) over the trace rows pass 2
/// uses (`need`, all when `None`). `None` when a displacement is not finite.
fn fwd_z_window(fwd: &[Vec3A], td: Dims, need: Option<&[u8]>, scale: f32) -> Option<(isize, isize)> {
    let (lo, hi) = fwd
        .par_chunks(td.nx)
        .enumerate()
        .filter(|(r, _)| need.is_none_or(|m| m[*r] != 0))
        .map(|(_, row)| row.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), v| (l.min(v.z), h.max(v.z))))
        .reduce(|| (f32::INFINITY, f32::NEG_INFINITY), |x, y| (x.0.min(y.0), x.1.max(y.1)));
    if lo > hi {
        return Some((0, 1)); // nothing traced
    }
    let (lo, hi) = ((lo * scale - Z_MARGIN).floor(), (hi * scale + Z_MARGIN).floor());
    // Rejects NaN and ranges no ring holds (and keeps the casts exact).
    if !(lo > -(RING_MAX as f32) && hi < RING_MAX as f32) {
        return None;
    }
    // The cell's own slab, the head cell's base slab and the one above it.
    Some(((lo as isize).min(0), (hi as isize + 1).max(0)))
}

/// The fused zero-ghost pair pass (module doc): one upward sweep per chunk of
/// slabs, pass 1 running `zhi` slabs ahead of pass 2 in the chunk's ring of
/// `r` slots (a power of two ≥ zhi − zlo + 1). The chunks are contiguous
/// runs of slabs cut so that each holds about the same number of active
/// tiles (the plume fills the box unevenly: equal slab counts left one of
/// two threads waiting 10-25 % of the pass in the Fig. 1 scene); where the
/// cuts fall does not change the values.
fn fused_pair(
    cx: &PairCtx,
    (zlo, zhi): (isize, isize),
    r: usize,
    rings: &mut [Ring],
    a_out: &mut [f32],
    b_out: &mut [f32],
) {
    let d = cx.lay.dims;
    let n = d.len();
    let chunks = rings.len().clamp(1, FUSED_MAX_CHUNKS).min(d.nz);
    let t = cx.tiles;
    // Work of slab k: its tile slab's active tiles, weighted, plus all its tiles.
    let work = |k: usize| {
        let tz = k / TILE;
        let active =
            cx.act.map_or(t.slab(), |a| a[tz * t.slab()..(tz + 1) * t.slab()].iter().filter(|&&x| x != 0).count());
        active as u64 * ACTIVE_TILE_WEIGHT + t.slab() as u64
    };
    let mut cuts = [0usize; FUSED_MAX_CHUNKS + 1];
    balanced_cuts(d.nz, work, chunks, &mut cuts[..=chunks]);
    fused_chunks(cx, (zlo, zhi), r, &mut rings[..chunks], &mut a_out[..n], &mut b_out[..n], &cuts[..=chunks]);
}

/// Runs the chunks of slabs `cuts[c]..cuts[c + 1]` of [`fused_pair`], one ring
/// each, side by side; `ao`, `bo` start at slab `cuts[0]`.
fn fused_chunks(
    cx: &PairCtx,
    z: (isize, isize),
    r: usize,
    rings: &mut [Ring],
    ao: &mut [f32],
    bo: &mut [f32],
    cuts: &[usize],
) {
    let sl = cx.lay.dims.slab();
    if cuts.len() > 2 {
        let mid = cuts.len() / 2;
        let at = (cuts[mid] - cuts[0]) * sl;
        let (al, ar) = ao.split_at_mut(at);
        let (bl, br) = bo.split_at_mut(at);
        let (rl, rr) = rings.split_at_mut(mid);
        rayon::join(
            || fused_chunks(cx, z, r, rl, al, bl, &cuts[..=mid]),
            || fused_chunks(cx, z, r, rr, ar, br, &cuts[mid..]),
        );
        return;
    }
    let (d, (zlo, zhi), ring) = (cx.lay.dims, z, &mut rings[0]);
    let (k0, k1) = (cuts[0], cuts[1]);
    with_avx2!(|| {
        let mut next = (k0 as isize + zlo).max(0) as usize;
        for k in k0..k1 {
            let top = ((k as isize + zhi) as usize).min(d.nz - 1);
            while next <= top {
                ring_pass1(cx, ring, next, r);
                next += 1;
            }
            let o = (k - k0) * sl..(k - k0 + 1) * sl;
            ring_pass2(cx, ring, k, r - 1, &mut ao[o.clone()], &mut bo[o]);
        }
    })
}

/// Pass 1 of slab k into ring slot k mod r: φ̂ and the limiter bounds of the
/// active segments, 0 in φ̂ elsewhere (only where the slot may hold non-zero
/// values); slot 0 is then copied to slot r.
#[allow(clippy::needless_range_loop)] // j indexes rows of four arrays and the flags
#[inline(always)] // into both copies of `fused_chunks`' AVX2 region
fn ring_pass1(cx: &PairCtx, ring: &mut Ring, k: usize, r: usize) {
    let d = cx.lay.dims;
    let (sl, nx, slot) = (d.slab(), d.nx, k & (r - 1));
    let Ring { hat: [ha, hb], bounds: [ba, bb], row_dirty, rows: [row, _], stride } = ring;
    let stride = *stride;
    let o = slot * sl..(slot + 1) * sl;
    let (has, hbs, bas, bbs) = (&mut ha[o.clone()], &mut hb[o.clone()], &mut ba[o.clone()], &mut bb[o]);
    let dirty = &mut row_dirty[slot * d.ny..(slot + 1) * d.ny];
    for j in 0..d.ny {
        let q = j * nx..(j + 1) * nx;
        if !cx.row_active(j, k) {
            if dirty[j] != 0 {
                has[q.clone()].fill(0.0);
                hbs[q].fill(0.0);
                dirty[j] = 0;
            }
            continue;
        }
        dirty[j] = 1;
        let (h, b) = ([&mut has[q.clone()], &mut hbs[q.clone()]], [&mut bas[q.clone()], &mut bbs[q]]);
        pass1_row::<true>(cx, j, k, h, b, row, stride, |_| true);
    }
    if slot == 0 {
        let (top, src) = (r * d.ny, &mut row_dirty[..]);
        for j in 0..d.ny {
            if src[j] != 0 || src[top + j] != 0 {
                let (o, c) = (j * nx, r * sl + j * nx);
                ha.copy_within(o..o + nx, c);
                hb.copy_within(o..o + nx, c);
                src[top + j] = src[j];
            }
        }
    }
}

/// Pass 2 of slab k (ring slot `k & zmask`) into the output slabs `ao`, `bo`.
#[inline(always)] // into both copies of `fused_chunks`' AVX2 region
fn ring_pass2(cx: &PairCtx, ring: &mut Ring, k: usize, zmask: usize, ao: &mut [f32], bo: &mut [f32]) {
    let d = cx.lay.dims;
    let (sl, nx) = (d.slab(), d.nx);
    let Ring { hat: [ra, rb], bounds: [ba, bb], rows: [_, row], stride, .. } = ring;
    let stride = *stride;
    let (ra, rb) = (&ra[..], &rb[..]);
    let o = (k & zmask) * sl..((k & zmask) + 1) * sl;
    let (ha, hb, ba, bb) = (&ra[o.clone()], &rb[o.clone()], &ba[o.clone()], &bb[o]);
    let (a, b) = (&cx.a[k * sl..(k + 1) * sl], &cx.b[k * sl..(k + 1) * sl]);
    for j in 0..d.ny {
        let q = j * nx..(j + 1) * nx;
        if !cx.row_active(j, k) {
            ao[q.clone()].fill(0.0);
            bo[q].fill(0.0);
            continue;
        }
        let (phi, hat, bounds) =
            ([&a[q.clone()], &b[q.clone()]], [&ha[q.clone()], &hb[q.clone()]], [&ba[q.clone()], &bb[q.clone()]]);
        let out = [&mut ao[q.clone()], &mut bo[q]];
        pass2_row::<true>(cx, j, k, ([ra, rb], zmask), phi, hat, bounds, out, (row, stride));
    }
}
