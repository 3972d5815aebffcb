//! The MAC velocity advection (`super::advect_velocity`): MacCormack with
//! the Selle limiter on each face component, clamped boundary, traced with
//! the displacements of the velocity-cell centres (a face takes the mean of
//! the two cells beside it). Face rows are staged in chunks of coordinates
//! for the row kernels of `kernels` (`hat_row`, `correct_row`).

use glam::Vec3A;
use rayon::prelude::*;

use crate::fluid::grid::Dims;
use crate::fluid::kernels::{correct_row, face_points8, hat_row};
use crate::fluid::sample::Stencil;
use crate::fluid::simd::{with_avx2, LANES};
use crate::fluid::tiles::VelocityTiles;

/// Faces `lo..hi` of face row (j, k) of axis `A` that are stepped: the span
/// of the cell row the faces belong to (a face belongs to the cell on its
/// high side, the last face to the last cell); all faces without tiles.
#[inline(always)]
fn face_span<const A: usize>(td: Dims, vt: Option<&VelocityTiles>, j: usize, k: usize, n: usize) -> (usize, usize) {
    let Some(vt) = vt else { return (0, n) };
    let (lo, hi) = match A {
        0 => vt.span(td, j, k),
        1 => vt.span(td, j.min(td.ny - 1), k),
        _ => vt.span(td, j, k.min(td.nz - 1)),
    };
    (lo, if A == 0 && hi == td.nx { n } else { hi })
}

/// Displacement (trace cells) at face (i, ·, ·) of axis `A` whose two
/// neighbouring cell rows are `lo` and `hi` (the same row for A = 0).
#[inline(always)]
fn face_disp<const A: usize>(lo: &[Vec3A], hi: &[Vec3A], i: usize) -> Vec3A {
    if A == 0 {
        let n = lo.len();
        0.5 * (lo[i.max(1) - 1] + lo[i.min(n - 1)])
    } else {
        0.5 * (lo[i] + hi[i])
    }
}

/// Start of the two cell rows beside face row (j, k) of axis `A` (clamped at the walls).
#[inline(always)]
fn face_rows<const A: usize>(td: Dims, j: usize, k: usize) -> (usize, usize) {
    match A {
        0 => (td.idx(0, j, k), td.idx(0, j, k)),
        1 => (td.idx(0, j.max(1) - 1, k), td.idx(0, j.min(td.ny - 1), k)),
        _ => (td.idx(0, j, k.max(1) - 1), td.idx(0, j, k.min(td.nz - 1))),
    }
}

/// Points per chunk of a face row whose coordinates are staged for the row kernels.
const CHUNK: usize = 64;

/// Grid coordinates of faces `i0..i0 + n` of face row (j, k), moved by
/// `sign ×` the face displacement, into `g` (x, y, z).
#[inline(always)]
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)] // p indexes three coordinate arrays
fn face_points<const A: usize>(
    lo: &[Vec3A],
    hi: &[Vec3A],
    i0: usize,
    j: usize,
    k: usize,
    sign: f32,
    g: &mut [[f32; CHUNK]; 3],
    n: usize,
) {
    for p0 in (0..n).step_by(LANES) {
        if p0 + LANES <= n {
            let mut g8 = [[0.0; LANES]; 3];
            if face_points8::<A>(lo, hi, i0 + p0, j, k, sign, &mut g8) {
                for a in 0..3 {
                    g[a][p0..p0 + LANES].copy_from_slice(&g8[a]);
                }
                continue;
            }
        }
        for p in p0..(p0 + LANES).min(n) {
            let i = i0 + p;
            let v = Vec3A::new(i as f32, j as f32, k as f32);
            let d = face_disp::<A>(lo, hi, i);
            let q = if sign < 0.0 { v - d } else { v + d };
            g[0][p] = q.x;
            g[1][p] = q.y;
            g[2][p] = q.z;
        }
    }
}

/// Advects MAC component `A` (`a`, on the face grid of the velocity grid
/// `td`) into `a_out` through the displacements `back`, `fwd`: pass 1 into
/// `hat` and `bounds`, then pass 2 (faces outside the tiles' spans: 0).
#[allow(clippy::too_many_arguments)]
pub(super) fn advect_faces<const A: usize>(
    td: Dims,
    a: &[f32],
    a_out: &mut [f32],
    back: &[Vec3A],
    fwd: &[Vec3A],
    bounds: &mut [[f32; 2]],
    hat: &mut [f32],
    vt: Option<&VelocityTiles>,
) {
    let mut e = td.as_array();
    e[A] += 1;
    let d = Dims::new(e[0], e[1], e[2]);
    let n = d.len();
    let (bounds, hat) = (&mut bounds[..n], &mut hat[..n]);
    faces_pass1::<A>(td, d, a, back, bounds, hat, vt);
    faces_pass2::<A>(td, d, a, fwd, bounds, hat, &mut a_out[..n], vt);
}

/// Pass 1 of [`advect_faces`] on the face grid `d`: φ̂ and the limiter bounds.
#[allow(clippy::too_many_arguments)]
fn faces_pass1<const A: usize>(
    td: Dims,
    d: Dims,
    a: &[f32],
    back: &[Vec3A],
    bounds: &mut [[f32; 2]],
    hat: &mut [f32],
    vt: Option<&VelocityTiles>,
) {
    let (st, sl) = (Stencil::new(d), d.slab());
    bounds.par_chunks_mut(sl).zip(hat.par_chunks_mut(sl)).enumerate().for_each(|(k, (bs, hs))| {
        with_avx2!(|| {
            let mut g = [[0.0f32; CHUNK]; 3];
            for j in 0..d.ny {
                let (s0, s1) = face_span::<A>(td, vt, j, k, d.nx);
                let (bs, hs) = (&mut bs[j * d.nx..(j + 1) * d.nx], &mut hs[j * d.nx..(j + 1) * d.nx]);
                hs[..s0].fill(0.0);
                hs[s1..].fill(0.0);
                if s0 == s1 {
                    continue;
                }
                let (lo, hi) = face_rows::<A>(td, j, k);
                let (lo, hi) = (&back[lo..lo + td.nx], &back[hi..hi + td.nx]);
                for i0 in (s0..s1).step_by(CHUNK) {
                    let m = CHUNK.min(s1 - i0);
                    face_points::<A>(lo, hi, i0, j, k, -1.0, &mut g, m);
                    let r = i0..i0 + m;
                    hat_row(&st, a, &g[0][..m], &g[1][..m], &g[2][..m], &mut hs[r.clone()], &mut bs[r]);
                }
            }
        })
    });
}

/// Pass 2 of [`advect_faces`]: MacCormack correction and Selle limiter.
#[allow(clippy::too_many_arguments)]
fn faces_pass2<const A: usize>(
    td: Dims,
    d: Dims,
    a: &[f32],
    fwd: &[Vec3A],
    bounds: &[[f32; 2]],
    hat: &[f32],
    a_out: &mut [f32],
    vt: Option<&VelocityTiles>,
) {
    let (st, sl) = (Stencil::new(d), d.slab());
    a_out.par_chunks_mut(sl).enumerate().for_each(|(k, out)| {
        with_avx2!(|| {
            let mut g = [[0.0f32; CHUNK]; 3];
            for j in 0..d.ny {
                let (s0, s1) = face_span::<A>(td, vt, j, k, d.nx);
                let out = &mut out[j * d.nx..(j + 1) * d.nx];
                out[..s0].fill(0.0);
                out[s1..].fill(0.0);
                if s0 == s1 {
                    continue;
                }
                let (lo, hi) = face_rows::<A>(td, j, k);
                let (lo, hi) = (&fwd[lo..lo + td.nx], &fwd[hi..hi + td.nx]);
                let r0 = k * sl + j * d.nx;
                let (a, hr, br) = (&a[r0..r0 + d.nx], &hat[r0..r0 + d.nx], &bounds[r0..r0 + d.nx]);
                for i0 in (s0..s1).step_by(CHUNK) {
                    let m = CHUNK.min(s1 - i0);
                    face_points::<A>(lo, hi, i0, j, k, 1.0, &mut g, m);
                    let r = i0..i0 + m;
                    let (gx, gy, gz) = (&g[0][..m], &g[1][..m], &g[2][..m]);
                    correct_row(&st, hat, gx, gy, gz, &a[r.clone()], &hr[r.clone()], &br[r.clone()], &mut out[r]);
                }
            }
        })
    });
}
