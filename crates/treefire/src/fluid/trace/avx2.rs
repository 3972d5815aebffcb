//! AVX2 intrinsics of `trace`: the RK2 displacement field
//! (`super::rk2_displacements_rows`) and the blend of displacement rows
//! into component rows (`super::blend_row_soa`).
//!
//! The RK2 kernel runs
//! in two phases per batch of a row's cells:
//!
//! 1. eight cells at a time (x, y, z in separate 256-bit vectors, from a
//!    transpose of the `Vec3A` velocities): the midpoints g ∓ ½s·u(c), their
//!    clamp, truncation, base index and fractions, stored per sample;
//! 2. per cell, with the corner addresses known: the eight `Vec3A` corners
//!    of the backward and the forward sample (16-byte loads into the two
//!    halves of a 256-bit register) and the seven lerps a + (b − a)·t of
//!    `sample::lerp8v`, in its order, as sub, mul, add (no FMA), then the
//!    scale by s: both samples per instruction (the backward sample in the
//!    low 128 bits, the forward one in the high).
//!
//! The split is what makes it fast on Zen 1: computing each cell's chain
//! velocity → position → index → corner loads → lerps in one go kept the
//! out-of-order core waiting on that chain (a one-phase AVX2 version with
//! 2.5× fewer instructions than the scalar code was only 5–15 % faster).
//!
//! Every IEEE operation of the scalar reference (`trace`'s `slab_scalar`:
//! `Stencil::clamped_cell`, `lerp8v`) is performed on the same operands in
//! the same order, so the results are bit-identical (tested in `trace`).

use std::arch::x86_64::*;

use glam::Vec3A;

use crate::fluid::sample::Stencil;
use crate::fluid::simd::LANES;

/// Cells per batch: the base indices and fractions of a batch's samples
/// are computed first (eight cells at a time, short independent chains),
/// then its lerps run with the corner addresses already known, so the
/// out-of-order core overlaps many cells instead of waiting on each
/// cell's velocity → position → index → corner-load chain. A multiple of 8.
const BATCH: usize = 64;

/// Base indices and fractions of the backward (`[0]`) and forward (`[1]`)
/// samples of a batch: flat base index, fractions x, y, z (one array each).
struct Batch {
    q: [[i32; BATCH]; 2],
    t: [[[f32; BATCH]; 3]; 2],
}

/// The clamping geometry, one vector per axis (`Stencil::clamped_cell`).
#[derive(Clone, Copy)]
struct Geometry {
    hi: [__m256; 3],
    bmax: [__m256i; 3],
    /// Flat strides of y and z (x is 1).
    stride: [__m256i; 2],
}

/// `lerp8v` of the corners of two samples at once, the backward one
/// (corners at `pb + off[c]` in `Vec3A`s, fractions `tb`) in the low 128
/// bits and the forward one (`pf`, `tf`) in the high: its seven lerps
/// a + (b − a)·t in its order, as sub, mul, add.
#[inline(always)]
unsafe fn lerp8_pair(pb: *const f32, pf: *const f32, off: &[usize; 8], tb: [f32; 3], tf: [f32; 3]) -> __m256 {
    let c = |o: usize| _mm256_loadu2_m128(pf.add(4 * o), pb.add(4 * o));
    let t = |a: usize| _mm256_setr_m128(_mm_set1_ps(tb[a]), _mm_set1_ps(tf[a]));
    let lerp = |a: __m256, b: __m256, t: __m256| _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), t));
    let (tx, ty, tz) = (t(0), t(1), t(2));
    let x00 = lerp(c(off[0]), c(off[1]), tx);
    let x10 = lerp(c(off[2]), c(off[3]), tx);
    let x01 = lerp(c(off[4]), c(off[5]), tx);
    let x11 = lerp(c(off[6]), c(off[7]), tx);
    lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz)
}

/// `Stencil::clamped_cell` of eight points (one vector per axis): writes
/// the flat base indices into `q` and the fractions into `t`.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn cells8(geo: &Geometry, g: [__m256; 3], q: *mut i32, t: [*mut f32; 3]) {
    let mut b = [_mm256_setzero_si256(); 3];
    for a in 0..3 {
        // max(g, 0), min(·, hi), truncation, min(·, bmax), t = g − base.
        let gc = _mm256_min_ps(_mm256_max_ps(g[a], _mm256_setzero_ps()), geo.hi[a]);
        b[a] = _mm256_min_epi32(_mm256_cvttps_epi32(gc), geo.bmax[a]);
        _mm256_storeu_ps(t[a], _mm256_sub_ps(gc, _mm256_cvtepi32_ps(b[a])));
    }
    let qy = _mm256_mullo_epi32(b[1], geo.stride[0]);
    let qz = _mm256_mullo_epi32(b[2], geo.stride[1]);
    _mm256_storeu_si256(q as *mut __m256i, _mm256_add_epi32(_mm256_add_epi32(b[0], qy), qz));
}

/// See [`super::slab`]; the caller checked the lengths and that flat
/// indices fit `i32`.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn slab(
    st: &Stencil,
    vel: &[Vec3A],
    s: f32,
    k: usize,
    need_k: Option<&[u8]>,
    bs: &mut [Vec3A],
    fs: &mut [Vec3A],
) {
    let (hi, bmax, d) = st.geometry();
    let off = st.offsets();
    let (nx, sl) = (d.nx, d.slab());
    let geo = Geometry {
        hi: [_mm256_set1_ps(hi[0]), _mm256_set1_ps(hi[1]), _mm256_set1_ps(hi[2])],
        bmax: [_mm256_set1_epi32(bmax[0] as i32), _mm256_set1_epi32(bmax[1] as i32), _mm256_set1_epi32(bmax[2] as i32)],
        stride: [_mm256_set1_epi32(nx as i32), _mm256_set1_epi32(sl as i32)],
    };
    let (hi4, bmax4) =
        (_mm_setr_ps(hi[0], hi[1], hi[2], hi[2]), _mm_setr_epi32(bmax[0] as i32, bmax[1] as i32, bmax[2] as i32, 0));
    let half = 0.5 * s;
    let (half4, half8, s8) = (_mm_set1_ps(half), _mm256_set1_ps(half), _mm256_set1_ps(s));
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let v = vel.as_ptr() as *const f32;
    let u = vel.as_ptr().add(k * sl) as *const f32;
    let (bp, fp) = (bs.as_mut_ptr() as *mut f32, fs.as_mut_ptr() as *mut f32);
    let mut bt = Batch { q: [[0; BATCH]; 2], t: [[[0.0; BATCH]; 3]; 2] };
    for j in 0..d.ny {
        if need_k.is_some_and(|m| m[j] == 0) {
            continue;
        }
        let row = j * nx;
        let (gy, gz) = (_mm256_set1_ps(j as f32), _mm256_set1_ps(k as f32));
        for i0 in (0..nx).step_by(BATCH) {
            let m = BATCH.min(nx - i0);
            let m8 = m / 8 * 8;
            for c in (0..m8).step_by(8) {
                // Velocities of cells i..i + 8 (AoS `Vec3A`s) to x, y, z vectors.
                let p = u.add(4 * (row + i0 + c));
                let l = |a: usize| _mm256_loadu2_m128(p.add(4 * (a + 4)), p.add(4 * a));
                let (c04, c15, c26, c37) = (l(0), l(1), l(2), l(3));
                let (xy01, zw01) = (_mm256_unpacklo_ps(c04, c15), _mm256_unpackhi_ps(c04, c15));
                let (xy23, zw23) = (_mm256_unpacklo_ps(c26, c37), _mm256_unpackhi_ps(c26, c37));
                let vx = _mm256_shuffle_ps::<0x44>(xy01, xy23);
                let vy = _mm256_shuffle_ps::<0xEE>(xy01, xy23);
                let vz = _mm256_shuffle_ps::<0x44>(zw01, zw23);
                // half = (½s)·u; g = (i, j, k); back g − half, forward g + half.
                let (hx, hy, hz) = (_mm256_mul_ps(half8, vx), _mm256_mul_ps(half8, vy), _mm256_mul_ps(half8, vz));
                let gx = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32((i0 + c) as i32), lane));
                let gb = [_mm256_sub_ps(gx, hx), _mm256_sub_ps(gy, hy), _mm256_sub_ps(gz, hz)];
                let gf = [_mm256_add_ps(gx, hx), _mm256_add_ps(gy, hy), _mm256_add_ps(gz, hz)];
                let [t0, t1] = &mut bt.t;
                let tb = [t0[0].as_mut_ptr().add(c), t0[1].as_mut_ptr().add(c), t0[2].as_mut_ptr().add(c)];
                let tf = [t1[0].as_mut_ptr().add(c), t1[1].as_mut_ptr().add(c), t1[2].as_mut_ptr().add(c)];
                cells8(&geo, gb, bt.q[0].as_mut_ptr().add(c), tb);
                cells8(&geo, gf, bt.q[1].as_mut_ptr().add(c), tf);
            }
            // The last < 8 cells of the row: the same operations, one cell at a time.
            for c in m8..m {
                let i = i0 + c;
                let h = _mm_mul_ps(half4, _mm_load_ps(u.add(4 * (row + i))));
                let g = _mm_setr_ps(i as f32, j as f32, k as f32, k as f32);
                for (side, gs) in [(0, _mm_sub_ps(g, h)), (1, _mm_add_ps(g, h))] {
                    let gc = _mm_min_ps(_mm_max_ps(gs, _mm_setzero_ps()), hi4);
                    let b = _mm_min_epi32(_mm_cvttps_epi32(gc), bmax4);
                    let mut t = [0f32; 4];
                    _mm_storeu_ps(t.as_mut_ptr(), _mm_sub_ps(gc, _mm_cvtepi32_ps(b)));
                    let mut bi = [0i32; 4];
                    _mm_storeu_si128(bi.as_mut_ptr() as *mut __m128i, b);
                    bt.q[side][c] = bi[0] + nx as i32 * bi[1] + sl as i32 * bi[2];
                    (bt.t[side][0][c], bt.t[side][1][c], bt.t[side][2][c]) = (t[0], t[1], t[2]);
                }
            }
            let (q, [tb, tf]) = (&bt.q, &bt.t);
            for c in 0..m {
                let (qb, qf) = (v.add(4 * q[0][c] as usize), v.add(4 * q[1][c] as usize));
                let (sb, sf) = ([tb[0][c], tb[1][c], tb[2][c]], [tf[0][c], tf[1][c], tf[2][c]]);
                let r = _mm256_mul_ps(s8, lerp8_pair(qb, qf, &off, sb, sf));
                _mm_store_ps(bp.add(4 * (row + i0 + c)), _mm256_castps256_ps128(r));
                _mm_store_ps(fp.add(4 * (row + i0 + c)), _mm256_extractf128_ps::<1>(r));
            }
        }
    }
}

/// `super::blend_row_soa`'s eight-cell loop: `out[c][i] = (((w0·r0[i] + w1·r1[i]) + w2·r2[i]) + w3·r3[i]).c`
/// for the first `n` cells (rows and outputs ≥ `n` long, checked by the caller),
/// with the AoS → SoA transpose done in registers; glam's `f32 × Vec3A` then
/// `+` per value, no fused multiply-add.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn blend_soa(rows: [&[Vec3A]; 4], w: [f32; 4], n: usize, out: [&mut [f32]; 3]) {
    let wv = w.map(|x| _mm256_set1_ps(x));
    // Lanes of a shuffled component hold cells 0 2 4 6 | 1 3 5 7.
    let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
    let [ox, oy, oz] = out;
    let mut i = 0;
    while i + LANES <= n {
        let mut v = [_mm256_setzero_ps(); 4];
        for (q, v) in v.iter_mut().enumerate() {
            // Cells i + 2q and i + 2q + 1 (x y z pad x y z pad).
            // SAFETY: i + 2q + 1 < n ≤ each row's length.
            let ld = |r: &[Vec3A]| unsafe { _mm256_loadu_ps(r.as_ptr().add(i + 2 * q).cast::<f32>()) };
            let a = _mm256_mul_ps(wv[0], ld(rows[0]));
            let a = _mm256_add_ps(a, _mm256_mul_ps(wv[1], ld(rows[1])));
            let a = _mm256_add_ps(a, _mm256_mul_ps(wv[2], ld(rows[2])));
            *v = _mm256_add_ps(a, _mm256_mul_ps(wv[3], ld(rows[3])));
        }
        let t0 = _mm256_unpacklo_ps(v[0], v[1]); // x0 x2 y0 y2 | x1 x3 y1 y3
        let t1 = _mm256_unpackhi_ps(v[0], v[1]); // z0 z2 . . | z1 z3 . .
        let t2 = _mm256_unpacklo_ps(v[2], v[3]); // x4 x6 y4 y6 | x5 x7 y5 y7
        let t3 = _mm256_unpackhi_ps(v[2], v[3]); // z4 z6 . . | z5 z7 . .
        let x = _mm256_permutevar8x32_ps(_mm256_shuffle_ps::<0x44>(t0, t2), order);
        let y = _mm256_permutevar8x32_ps(_mm256_shuffle_ps::<0xEE>(t0, t2), order);
        let z = _mm256_permutevar8x32_ps(_mm256_shuffle_ps::<0x44>(t1, t3), order);
        // SAFETY: i + 7 < n ≤ each output's length.
        unsafe {
            _mm256_storeu_ps(ox.as_mut_ptr().add(i), x);
            _mm256_storeu_ps(oy.as_mut_ptr().add(i), y);
            _mm256_storeu_ps(oz.as_mut_ptr().add(i), z);
        }
        i += LANES;
    }
    for i in i..n {
        let v = w[0] * rows[0][i] + w[1] * rows[1][i] + w[2] * rows[2][i] + w[3] * rows[3][i];
        (ox[i], oy[i], oz[i]) = (v.x, v.y, v.z);
    }
}
