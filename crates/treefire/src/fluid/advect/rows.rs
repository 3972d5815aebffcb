//! The row kernel of the T/S pair advection, shared by the two-pass order
//! (`two_pass`) and the fused slab-ring order (`fused`): per row (j, k) of
//! the field grid, the tile-skip / SIMD-group / scalar-tail loop of pass 1
//! ([`pass1_row`]: φ̂ and the limiter bounds) and of pass 2 ([`pass2_row`]:
//! the MacCormack correction and the Selle limiter). The two orders differ
//! only in where φ̂ and the bounds are stored (whole arrays, or a ring of
//! slabs addressed through `zmask`), so they give the same values bit for bit.

use glam::{Vec3, Vec3A};

use crate::fluid::grid::Dims;
use crate::fluid::kernels::{pair_correct8, pair_hat8, row_points8, selle_limit, single_valued8};
use crate::fluid::sample::{corners2, corners2_zmask, lerp8a, min_max8, Stencil};
use crate::fluid::simd::LANES;
use crate::fluid::tiles::{tile_segments, TILE};
use crate::fluid::trace::{blend_row_soa, RowLerp, TraceVelocity};

/// Where the samples of an array sit: x = (index + offset)·h.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Array dims.
    pub dims: Dims,
    /// Sample spacing, m.
    pub h: f32,
    /// Offset of sample 0 in cells (0.5 for cell centres, 0 on the face axis).
    pub offset: Vec3,
    /// 1 / h.
    pub inv_h: f32,
}

impl Layout {
    /// Layout of samples spaced `h` with sample 0 at `offset·h`.
    pub fn new(dims: Dims, h: f32, offset: Vec3) -> Self {
        Self { dims, h, offset, inv_h: 1.0 / h }
    }
}

/// Values per component row of a blended displacement row buffer: the
/// trace row of `trace_nx` values plus [`LANES`] of padding (the SIMD
/// interpolation loads eight values from any base).
#[inline(always)]
pub(super) fn soa_stride(trace_nx: usize) -> usize {
    trace_nx + LANES
}

/// What both passes of the pair advection read.
pub(super) struct PairCtx<'a> {
    pub(super) lay: Layout,
    pub(super) tv: TraceVelocity<'a>,
    pub(super) st: Stencil,
    pub(super) rl: RowLerp,
    /// Trace cells → field cells.
    pub(super) scale: f32,
    /// Activity tile dims.
    pub(super) tiles: Dims,
    /// Activity flags per tile (`None`: every sample computed).
    pub(super) act: Option<&'a [u8]>,
    pub(super) a: &'a [f32],
    pub(super) b: &'a [f32],
    /// Backward and forward RK2 displacements, trace cells.
    pub(super) back: &'a [Vec3A],
    pub(super) fwd: &'a [Vec3A],
}

impl PairCtx<'_> {
    /// Index of the tile of segment `seg` of row (j, k).
    #[inline(always)]
    pub(super) fn tile(&self, j: usize, k: usize, seg: usize) -> usize {
        let t = self.tiles;
        seg + t.nx * (j / TILE + t.ny * (k / TILE))
    }
    /// Whether tile segment `seg` of row (j, k) is computed.
    #[inline(always)]
    pub(super) fn is_active(&self, j: usize, k: usize, seg: usize) -> bool {
        self.act.is_none_or(|a| a[self.tile(j, k, seg)] != 0)
    }
    /// Whether some segment of row (j, k) is computed.
    #[inline(always)]
    pub(super) fn row_active(&self, j: usize, k: usize) -> bool {
        let r = self.tile(j, k, 0);
        self.act.is_none_or(|a| a[r..r + self.tiles.nx].contains(&1))
    }
    /// Blends row (j, k) of displacement field `disp` into the component
    /// rows of `buf` (stride `stride`).
    #[inline(always)]
    fn blend(&self, disp: &[Vec3A], j: usize, k: usize, buf: &mut [f32], stride: usize) {
        let c = self.lay.h * self.tv.inv_dx;
        let (gy, gz) = ((j as f32 + self.lay.offset.y) * c - 0.5, (k as f32 + self.lay.offset.z) * c - 0.5);
        let (x, yz) = buf.split_at_mut(stride);
        let (y, z) = yz.split_at_mut(stride);
        blend_row_soa(disp, self.tv.dims, gy, gz, self.scale, [x, y, z]);
    }
}

/// The x, y, z component rows of a blended row buffer.
#[inline(always)]
fn soa_rows(buf: &[f32], stride: usize) -> [&[f32]; 3] {
    let (x, yz) = buf.split_at(stride);
    let (y, z) = yz.split_at(stride);
    [x, y, &z[..stride]]
}

/// Grid coordinates of the [`LANES`] samples `i0..` of row (j, k) moved by
/// `sign ×` the displacement interpolated from the component rows `row`:
/// AVX2 when it can, else the same values from [`RowLerp::at_soa`].
#[inline(always)]
#[allow(clippy::needless_range_loop)] // p indexes three coordinate arrays
fn seg_points(rl: &RowLerp, row: [&[f32]; 3], i0: usize, j: usize, k: usize, sign: f32) -> [[f32; LANES]; 3] {
    let mut g = [[0.0; LANES]; 3];
    if row_points8(rl, row, i0, j, k, sign, &mut g) {
        return g;
    }
    for p in 0..LANES {
        let i = i0 + p;
        let v = Vec3A::new(i as f32, j as f32, k as f32);
        let d = rl.at_soa(row, i);
        let q = if sign < 0.0 { v - d } else { v + d };
        (g[0][p], g[1][p], g[2][p]) = (q.x, q.y, q.z);
    }
    g
}

/// Corners of both fields around field-grid coordinate `g` and the fractions:
/// with zero ghosts (`Z`) the branch-free gather inside and the general one
/// at the border, else the clamped gather.
#[inline(always)]
fn corners_pair<const Z: bool>(st: &Stencil, a: &[f32], b: &[f32], g: Vec3A) -> ([f32; 8], [f32; 8], Vec3A) {
    if Z {
        match st.inner_cell(g) {
            Some((q, t)) => (st.gather(a, q), st.gather(b, q), t),
            None => {
                let (ca, cb, t) = corners2::<true>(a, b, st.dims(), Vec3::from(g));
                (ca, cb, Vec3A::from(t))
            }
        }
    } else {
        let (q, t) = st.clamped_cell(g);
        (st.gather(a, q), st.gather(b, q), t)
    }
}

/// Zero-ghost corners of both fields around `g` read from arrays that hold
/// slab k of the grid at slab `k & zmask` (`usize::MAX`: whole arrays), and
/// the fractions.
#[inline(always)]
fn ring_corners(st: &Stencil, ra: &[f32], rb: &[f32], g: Vec3A, zmask: usize) -> ([f32; 8], [f32; 8], Vec3A) {
    match st.inner_cell(g) {
        Some((q, t)) => {
            let sl = st.dims().slab();
            let k = q / sl;
            let q = q - k * sl + (k & zmask) * sl;
            (st.gather(ra, q), st.gather(rb, q), t)
        }
        None => corners2_zmask(ra, rb, st.dims(), g, zmask),
    }
}

/// Writes 0 into a tile segment: inline stores for a whole segment (a call
/// to `memset` per 32 bytes cost more than the stores), `fill` otherwise.
#[inline(always)]
pub(super) fn zero_seg(s: &mut [f32]) {
    if s.len() == TILE {
        s.copy_from_slice(&[0.0; TILE]);
    } else {
        s.fill(0.0);
    }
}

/// Pass 1 of row (j, k) of both fields: φ̂ into `hat` and the limiter
/// bounds into `bounds` (each the row's `nx` samples) on the active tile
/// segments; an inactive segment gets 0 in φ̂ where `fill(seg)` (φ̂ may hold
/// non-zero values there). `buf` (component rows of `stride` values) gets
/// the row's blended backward displacements on its first active segment.
#[inline(always)] // into both copies of the callers' AVX2 regions
#[allow(clippy::too_many_arguments)]
pub(super) fn pass1_row<const Z: bool>(
    cx: &PairCtx,
    j: usize,
    k: usize,
    hat: [&mut [f32]; 2],
    bounds: [&mut [[f32; 2]]; 2],
    buf: &mut [f32],
    stride: usize,
    fill: impl Fn(usize) -> bool,
) {
    let ([ha, hb], [ba, bb]) = (hat, bounds);
    let (st, a, b) = (&cx.st, cx.a, cx.b);
    let mut blended = false;
    for (seg, q) in tile_segments(cx.lay.dims.nx) {
        if !cx.is_active(j, k, seg) {
            if fill(seg) {
                zero_seg(&mut ha[q.clone()]);
                zero_seg(&mut hb[q]);
            }
            continue;
        }
        if !blended {
            cx.blend(cx.back, j, k, buf, stride);
            blended = true;
        }
        if Z && q.len() == LANES {
            let g = seg_points(&cx.rl, soa_rows(buf, stride), q.start, j, k, -1.0);
            let (x, y) = (&mut ba[q.clone()], &mut bb[q.clone()]);
            if pair_hat8(st, a, b, &g, &mut ha[q.clone()], &mut hb[q.clone()], x, y) {
                continue;
            }
        }
        for i in q {
            let g = Vec3A::new(i as f32, j as f32, k as f32) - cx.rl.at_soa(soa_rows(buf, stride), i);
            let (ca, cb, t) = corners_pair::<Z>(st, a, b, g);
            let ((alo, ahi), (blo, bhi)) = (min_max8(&ca), min_max8(&cb));
            ba[i] = [alo, ahi];
            bb[i] = [blo, bhi];
            ha[i] = lerp8a(&ca, t);
            hb[i] = lerp8a(&cb, t);
        }
    }
}

/// Pass 2 of row (j, k) of both fields into `out`: samples φ̂ (`src`: the
/// arrays of both fields, slab k of the grid at slab `k & zmask`) at the
/// heads, then the MacCormack correction and the Selle limiter with the
/// row's φⁿ (`phi`), φ̂ (`hat`) and limiter bounds (`bounds`). Where both
/// limiter ranges are a single value (quiet, ambient air: most of the box)
/// the result is that value whatever φ̃ is: no head trace. Inactive segments
/// get 0. `buf` as in [`pass1_row`], with the forward displacements.
#[inline(always)] // into both copies of the callers' AVX2 regions
#[allow(clippy::too_many_arguments)]
pub(super) fn pass2_row<const Z: bool>(
    cx: &PairCtx,
    j: usize,
    k: usize,
    (src, zmask): ([&[f32]; 2], usize),
    phi: [&[f32]; 2],
    hat: [&[f32]; 2],
    bounds: [&[[f32; 2]]; 2],
    out: [&mut [f32]; 2],
    (buf, stride): (&mut [f32], usize),
) {
    let ([ra, rb], [a, b], [ha, hb], [ba, bb], [ao, bo]) = (src, phi, hat, bounds, out);
    let mut blended = false;
    for (seg, q) in tile_segments(cx.lay.dims.nx) {
        if !cx.is_active(j, k, seg) {
            zero_seg(&mut ao[q.clone()]);
            zero_seg(&mut bo[q]);
            continue;
        }
        if Z && q.len() == LANES {
            let (bqa, bqb) = (&ba[q.clone()], &bb[q.clone()]);
            if single_valued8(bqa, bqb, &mut ao[q.clone()], &mut bo[q.clone()]) {
                continue;
            }
            if !blended {
                cx.blend(cx.fwd, j, k, buf, stride);
                blended = true;
            }
            let g = seg_points(&cx.rl, soa_rows(buf, stride), q.start, j, k, 1.0);
            let (n2, h2) = ([&a[q.clone()], &b[q.clone()]], [&ha[q.clone()], &hb[q.clone()]]);
            let (oa, ob) = (&mut ao[q.clone()], &mut bo[q.clone()]);
            if pair_correct8(&cx.st, ra, rb, &g, n2, h2, [bqa, bqb], [oa, ob], zmask) {
                continue;
            }
        }
        for i in q {
            let ([alo, ahi], [blo, bhi]) = (ba[i], bb[i]);
            if alo == ahi && blo == bhi {
                (ao[i], bo[i]) = (alo, blo);
                continue;
            }
            if !blended {
                cx.blend(cx.fwd, j, k, buf, stride);
                blended = true;
            }
            let g = Vec3A::new(i as f32, j as f32, k as f32) + cx.rl.at_soa(soa_rows(buf, stride), i);
            let (ca, cb, t) =
                if Z { ring_corners(&cx.st, ra, rb, g, zmask) } else { corners_pair::<false>(&cx.st, ra, rb, g) };
            ao[i] = selle_limit(a[i], ha[i], lerp8a(&ca, t), alo, ahi);
            bo[i] = selle_limit(b[i], hb[i], lerp8a(&cb, t), blo, bhi);
        }
    }
}
