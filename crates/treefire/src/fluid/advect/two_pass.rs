//! The two-pass order of the pair advection: pass 1 over the whole grid into
//! full-grid φ̂ and limiter-bound arrays, then pass 2. Taken with clamped
//! boundaries, when the fused order is off (`AdvectScratch::fused`) or when
//! the forward z-range does not fit a slab ring; the rows are computed by the
//! same row kernels as the fused order.

use rayon::prelude::*;

use super::rows::{pass1_row, pass2_row, PairCtx};

/// The whole-grid buffers of the two passes: φ̂ and the limiter bounds of
/// both fields, and one blended displacement row buffer per z-slab
/// (`stride` values per component row).
pub(super) struct Buffers<'s> {
    pub(super) hat: [&'s mut [f32]; 2],
    pub(super) bounds: [&'s mut [[f32; 2]]; 2],
    pub(super) rows: &'s mut [f32],
    pub(super) stride: usize,
}

/// Both passes into `a_out`, `b_out`. `dirty`: per activity tile, whether φ̂
/// may hold non-zero values there (only those inactive tiles are filled with
/// 0); it becomes the activity of this pass.
pub(super) fn two_pass<const Z: bool>(
    cx: &PairCtx,
    dirty: Option<&mut Vec<u8>>,
    bufs: Buffers,
    a_out: &mut [f32],
    b_out: &mut [f32],
) {
    let Buffers { hat: [ha, hb], bounds: [ba, bb], rows, stride } = bufs;
    pass1::<Z>(cx, dirty.as_deref().map(|v| &v[..]), [&mut *ha, &mut *hb], [&mut *ba, &mut *bb], (&mut *rows, stride));
    if let (Some(a), Some(d)) = (cx.act, dirty) {
        d.copy_from_slice(a);
    }
    pass2::<Z>(cx, [ha, hb], [ba, bb], (rows, stride), a_out, b_out);
}

/// Pass 1: backward semi-Lagrangian step and limiter bounds of every slab.
fn pass1<const Z: bool>(
    cx: &PairCtx,
    dirty_old: Option<&[u8]>,
    [ha, hb]: [&mut [f32]; 2],
    [ba, bb]: [&mut [[f32; 2]]; 2],
    (rows, stride): (&mut [f32], usize),
) {
    let d = cx.lay.dims;
    let (sl, nx) = (d.slab(), d.nx);
    let row_dirty = |j: usize, k: usize| {
        let r = cx.tile(j, k, 0);
        dirty_old.is_none_or(|a| a[r..r + cx.tiles.nx].contains(&1))
    };
    ba.par_chunks_mut(sl)
        .zip(bb.par_chunks_mut(sl))
        .zip(ha.par_chunks_mut(sl).zip(hb.par_chunks_mut(sl)))
        .zip(rows.par_chunks_mut(3 * stride))
        .enumerate()
        .for_each(|(k, (((bas, bbs), (has, hbs)), buf))| {
            for j in 0..d.ny {
                if !cx.row_active(j, k) && !row_dirty(j, k) {
                    continue;
                }
                let q = j * nx..(j + 1) * nx;
                let (h, b) = ([&mut has[q.clone()], &mut hbs[q.clone()]], [&mut bas[q.clone()], &mut bbs[q]]);
                // φ̂ is 0 in an inactive tile; only a tile active when φ̂ was last written needs the fill.
                let fill = |seg: usize| dirty_old.is_none_or(|v| v[cx.tile(j, k, seg)] != 0);
                pass1_row::<Z>(cx, j, k, h, b, buf, stride, fill);
            }
        });
}

/// Pass 2: sample φ̂ at the head, MacCormack correction, Selle limiter.
fn pass2<const Z: bool>(
    cx: &PairCtx,
    [ha, hb]: [&mut [f32]; 2],
    [ba, bb]: [&mut [[f32; 2]]; 2],
    (rows, stride): (&mut [f32], usize),
    a_out: &mut [f32],
    b_out: &mut [f32],
) {
    let d = cx.lay.dims;
    let (n, sl, nx) = (d.len(), d.slab(), d.nx);
    let (ha, hb, ba, bb) = (&*ha, &*hb, &*ba, &*bb);
    a_out[..n]
        .par_chunks_mut(sl)
        .zip(b_out[..n].par_chunks_mut(sl))
        .zip(rows.par_chunks_mut(3 * stride))
        .enumerate()
        .for_each(|(k, ((ao, bo), buf))| {
            for j in 0..d.ny {
                let r = j * nx..(j + 1) * nx;
                if !cx.row_active(j, k) {
                    ao[r.clone()].fill(0.0);
                    bo[r].fill(0.0);
                    continue;
                }
                let q = k * sl + r.start..k * sl + r.end;
                let (phi, hat) = ([&cx.a[q.clone()], &cx.b[q.clone()]], [&ha[q.clone()], &hb[q.clone()]]);
                let out = [&mut ao[r.clone()], &mut bo[r]];
                pass2_row::<Z>(
                    cx,
                    j,
                    k,
                    ([ha, hb], usize::MAX),
                    phi,
                    hat,
                    [&ba[q.clone()], &bb[q]],
                    out,
                    (buf, stride),
                );
            }
        });
}
