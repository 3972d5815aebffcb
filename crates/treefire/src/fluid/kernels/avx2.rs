//! AVX2 intrinsics of the advection row kernels (`super`): eight points per
//! group, the same IEEE operations in the same order as the scalar reference
//! (no fused multiply-add: `mul` then `add`), so bit-identical results.
//!
//! Every function is `#[target_feature(enable = "avx2")]`: callers must have
//! checked `simd::simd_enabled` (the dispatch in `super` does).

use std::arch::x86_64::*;

use crate::fluid::sample::Stencil;
use crate::fluid::simd::LANES;

/// See `super::single_valued8` (slices ≥ `LANES` long, checked there).
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn single_valued8(ba: &[[f32; 2]], bb: &[[f32; 2]], oa: &mut [f32], ob: &mut [f32]) -> bool {
    // SAFETY: each range slice holds 2·LANES floats, each output LANES (caller).
    let ld = |b: &[[f32; 2]], h: usize| unsafe { _mm256_loadu_ps(b.as_ptr().cast::<f32>().add(LANES * h)) };
    let (a0, a1, b0, b1) = (ld(ba, 0), ld(ba, 1), ld(bb, 0), ld(bb, 1));
    // lo == hi per range: compare each value with its pair partner.
    let eq = |v: __m256| _mm256_cmp_ps::<_CMP_EQ_OQ>(v, _mm256_permute_ps::<0b10_11_00_01>(v));
    let all = _mm256_and_ps(_mm256_and_ps(eq(a0), eq(a1)), _mm256_and_ps(eq(b0), eq(b1)));
    if _mm256_movemask_ps(all) != 0xff {
        return false;
    }
    // The lo of ranges 0 1 4 5 | 2 3 6 7, then in order.
    let order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
    let lo = |v0: __m256, v1: __m256| _mm256_permutevar8x32_ps(_mm256_shuffle_ps::<0b10_00_10_00>(v0, v1), order);
    // SAFETY: as above.
    unsafe {
        _mm256_storeu_ps(oa.as_mut_ptr(), lo(a0, a1));
        _mm256_storeu_ps(ob.as_mut_ptr(), lo(b0, b1));
    }
    true
}

/// Clamped cell of eight points: base indices and fractions (as `Stencil::clamped_cell`).
#[inline]
#[target_feature(enable = "avx2")]
fn cells(st: &Stencil, gx: __m256, gy: __m256, gz: __m256) -> (__m256i, [__m256; 3]) {
    let (hi, bmax, d) = st.geometry();
    let zero = _mm256_setzero_ps();
    let mut t = [zero; 3];
    let mut b = [_mm256_setzero_si256(); 3];
    for (a, g) in [gx, gy, gz].into_iter().enumerate() {
        let g = _mm256_min_ps(_mm256_max_ps(g, zero), _mm256_set1_ps(hi[a]));
        let bi = _mm256_min_epi32(_mm256_cvttps_epi32(g), _mm256_set1_epi32(bmax[a] as i32));
        t[a] = _mm256_sub_ps(g, _mm256_cvtepi32_ps(bi));
        b[a] = bi;
    }
    let (nx, ny) = (_mm256_set1_epi32(d.nx as i32), _mm256_set1_epi32(d.ny as i32));
    let q = _mm256_add_epi32(b[0], _mm256_mullo_epi32(nx, _mm256_add_epi32(b[1], _mm256_mullo_epi32(ny, b[2]))));
    (q, t)
}

/// The eight corner values of eight cells of an array of `f_len` values:
/// [`row_plan`]'s fast path when the cells are close along x, else
/// [`gather_general`]. The values are the same loads either way.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather(st: &Stencil, f: &[f32], q: __m256i) -> [__m256; 8] {
    match row_plan(st, f.len(), q) {
        // SAFETY (caller): q indexes cells of `f`; the plan checked the row reads.
        Some(plan) => unsafe { gather_rows(st, f, plan) },
        // SAFETY (caller): as above.
        None => unsafe { gather_general(st, f, q) },
    }
}

/// Fast-path plan of a gather: the smallest base index `q_min` of the
/// eight cells and each lane's distance `q − q_min` from it, when every
/// distance is below [`LANES`] (the cells lie in one run of 8 + 1 samples
/// along x: in practice one (y, z) row, neighbouring cells of a smooth
/// flow) and the x-neighbours of corners (off[1] = 1) and the last run
/// (`q_min + off[7] + LANES ≤ f_len`) are inside the array. `None`
/// otherwise (the general gather).
#[derive(Clone, Copy)]
pub(super) struct RowPlan {
    q_min: usize,
    dist: __m256i,
    /// Whether `dist` is 0, 1, …, 7 (consecutive cells: no permutes).
    iota: bool,
}

/// See [`RowPlan`].
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn row_plan(st: &Stencil, f_len: usize, q: __m256i) -> Option<RowPlan> {
    #[cfg(test)]
    if super::tests::NO_FAST_GATHER.with(|c| c.get()) {
        return None;
    }
    let off = st.offsets();
    // Horizontal minimum of the eight (non-negative) base indices.
    let m = _mm256_min_epi32(q, _mm256_permute2x128_si256::<0x01>(q, q));
    let m = _mm256_min_epi32(m, _mm256_shuffle_epi32::<0b01_00_11_10>(m));
    let m = _mm256_min_epi32(m, _mm256_shuffle_epi32::<0b10_11_00_01>(m));
    let dist = _mm256_sub_epi32(q, m);
    let far = _mm256_cmpgt_epi32(dist, _mm256_set1_epi32(LANES as i32 - 1));
    let q_min = _mm256_cvtsi256_si32(m) as usize;
    if off[1] != 1 || _mm256_movemask_ps(_mm256_castsi256_ps(far)) != 0 || q_min + off[7] + LANES > f_len {
        return None;
    }
    let iota = _mm256_cmpeq_epi32(dist, _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    Some(RowPlan { q_min, dist, iota: _mm256_movemask_ps(_mm256_castsi256_ps(iota)) == 0xff })
}

/// The gather of a [`RowPlan`]: per (y, z) corner row, the 8 samples
/// from `q_min` and the 8 from `q_min + 1` (two loads), permuted by each
/// lane's distance into the lower and upper x corners.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather_rows(st: &Stencil, f: &[f32], plan: RowPlan) -> [__m256; 8] {
    let off = st.offsets();
    let mut out = [_mm256_setzero_ps(); 8];
    for c in 0..4 {
        // SAFETY: q_min + off[2c] + 1 + 7 ≤ q_min + off[7] + 7 < f.len() (row_plan).
        let (l, r) = unsafe {
            let p = f.as_ptr().add(plan.q_min + off[2 * c]);
            (_mm256_loadu_ps(p), _mm256_loadu_ps(p.add(1)))
        };
        (out[2 * c], out[2 * c + 1]) = if plan.iota {
            (l, r)
        } else {
            (_mm256_permutevar8x32_ps(l, plan.dist), _mm256_permutevar8x32_ps(r, plan.dist))
        };
    }
    out
}

/// The eight corner values of eight cells, any cells. The x-neighbours of
/// a corner are adjacent, so each lane loads four 8-byte pairs which are
/// then de-interleaved: 32 loads instead of 8 hardware gathers, which are
/// microcoded and slow on some CPUs (Zen 1: measured no faster than the
/// scalar code). Arrays with one sample along x take the gathers.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn gather_general(st: &Stencil, f: &[f32], q: __m256i) -> [__m256; 8] {
    let off = st.offsets();
    let p = f.as_ptr();
    if off[1] != 1 {
        // SAFETY (caller): every q + off[c] ≤ q + off[7] indexes `f` (clamped base).
        return off.map(|o| unsafe { _mm256_i32gather_ps::<4>(p.add(o), q) });
    }
    let mut qa = [0i32; LANES];
    // SAFETY: qa holds 8 i32.
    unsafe { _mm256_storeu_si256(qa.as_mut_ptr() as *mut __m256i, q) };
    let mut out = [_mm256_setzero_ps(); 8];
    for c in 0..4 {
        let o = off[2 * c];
        // SAFETY (caller): q + off[2c] + 1 = q + off[2c + 1] ≤ q + off[7] indexes `f`.
        let ld = |l: usize| unsafe { (p.add(qa[l] as usize + o) as *const i64).read_unaligned() };
        let v1 = _mm256_castsi256_ps(_mm256_set_epi64x(ld(3), ld(2), ld(1), ld(0)));
        let v2 = _mm256_castsi256_ps(_mm256_set_epi64x(ld(7), ld(6), ld(5), ld(4)));
        // Lanes come out as (0 1 4 5 | 2 3 6 7): restore the order per 64-bit pair.
        let fix = |v: __m256| _mm256_castpd_ps(_mm256_permute4x64_pd::<0xD8>(_mm256_castps_pd(v)));
        out[2 * c] = fix(_mm256_shuffle_ps::<0b10_00_10_00>(v1, v2));
        out[2 * c + 1] = fix(_mm256_shuffle_ps::<0b11_01_11_01>(v1, v2));
    }
    out
}

/// [`gather`] of two arrays at the same cells (one plan for both).
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn gather2(st: &Stencil, a: &[f32], b: &[f32], q: __m256i) -> ([__m256; 8], [__m256; 8]) {
    // SAFETY (caller): q indexes cells of `a` and `b`; the plan checked the row reads of both.
    unsafe {
        match row_plan(st, a.len().min(b.len()), q) {
            Some(plan) => (gather_rows(st, a, plan), gather_rows(st, b, plan)),
            None => (gather_general(st, a, q), gather_general(st, b, q)),
        }
    }
}

/// `a + t·(b − a)`, as the scalar lerps (no FMA).
#[inline]
#[target_feature(enable = "avx2")]
fn lerp(a: __m256, b: __m256, t: __m256) -> __m256 {
    _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a)))
}

#[inline]
#[target_feature(enable = "avx2")]
fn lerp8(c: &[__m256; 8], t: &[__m256; 3]) -> __m256 {
    let x00 = lerp(c[0], c[1], t[0]);
    let x10 = lerp(c[2], c[3], t[0]);
    let x01 = lerp(c[4], c[5], t[0]);
    let x11 = lerp(c[6], c[7], t[0]);
    lerp(lerp(x00, x10, t[1]), lerp(x01, x11, t[1]), t[2])
}

#[inline]
#[target_feature(enable = "avx2")]
unsafe fn load(s: &[f32], p: usize) -> __m256 {
    debug_assert!(p + LANES <= s.len());
    // SAFETY (caller): p + 8 ≤ s.len().
    unsafe { _mm256_loadu_ps(s.as_ptr().add(p)) }
}

/// See `super::hat_row`; handles the whole groups of eight.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn hat_row(
    st: &Stencil,
    f: &[f32],
    gx: &[f32],
    gy: &[f32],
    gz: &[f32],
    hat: &mut [f32],
    bounds: &mut [[f32; 2]],
) {
    for p in (0..gx.len() / LANES).map(|g| g * LANES) {
        // SAFETY: p + 8 ≤ len of every row slice (checked by the caller).
        unsafe {
            let (q, t) = cells(st, load(gx, p), load(gy, p), load(gz, p));
            let c = gather(st, f, q);
            let (mut lo, mut hi) = (c[0], c[0]);
            for v in &c[1..] {
                lo = _mm256_min_ps(lo, *v);
                hi = _mm256_max_ps(hi, *v);
            }
            _mm256_storeu_ps(hat.as_mut_ptr().add(p), lerp8(&c, &t));
            store_pairs(&mut bounds[p..p + LANES], lo, hi);
        }
    }
}

/// See `super::correct_row`; handles the whole groups of eight.
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn correct_row(
    st: &Stencil,
    hat_f: &[f32],
    gx: &[f32],
    gy: &[f32],
    gz: &[f32],
    phi_n: &[f32],
    hat: &[f32],
    bounds: &[[f32; 2]],
    out: &mut [f32],
) {
    let half = _mm256_set1_ps(0.5);
    for p in (0..gx.len() / LANES).map(|g| g * LANES) {
        // SAFETY: p + 8 ≤ len of every row slice (checked by the caller).
        unsafe {
            let (q, t) = cells(st, load(gx, p), load(gy, p), load(gz, p));
            let tilde = lerp8(&gather(st, hat_f, q), &t);
            let (lo, hi) = load_pairs(&bounds[p..p + LANES]);
            let (n, h) = (load(phi_n, p), load(hat, p));
            let mc = _mm256_add_ps(h, _mm256_mul_ps(half, _mm256_sub_ps(n, tilde)));
            let bad = _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(mc, lo), _mm256_cmp_ps::<_CMP_GT_OQ>(mc, hi));
            let v = _mm256_blendv_ps(mc, h, bad);
            _mm256_storeu_ps(out.as_mut_ptr().add(p), _mm256_min_ps(_mm256_max_ps(v, lo), hi));
        }
    }
}

/// Zero-ghost cells of eight points: base indices (slab `k & zmask`) and
/// fractions when every cell is inside (as `Stencil::inner_cell`), `None`
/// otherwise.
#[inline]
#[target_feature(enable = "avx2")]
fn inner_cells(st: &Stencil, g: &[[f32; LANES]; 3], zmask: i32) -> Option<(__m256i, [__m256; 3])> {
    let (hi, _, d) = st.geometry();
    let n = [d.nx, d.ny, d.nz];
    let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
    let mut t = [zero; 3];
    let mut b = [_mm256_setzero_si256(); 3];
    let mut ok = _mm256_set1_epi32(-1);
    for a in 0..3 {
        // SAFETY: g[a] holds LANES floats.
        let ga = unsafe { _mm256_loadu_ps(g[a].as_ptr()) };
        let g1 = _mm256_min_ps(_mm256_max_ps(_mm256_add_ps(ga, one), zero), _mm256_set1_ps(hi[a] + 2.0));
        let bi = _mm256_sub_epi32(_mm256_cvttps_epi32(g1), _mm256_set1_epi32(1));
        // 0 ≤ b ≤ n − 2 (b ≥ −1 after the clamp).
        let inside = _mm256_and_si256(
            _mm256_cmpgt_epi32(bi, _mm256_set1_epi32(-1)),
            _mm256_cmpgt_epi32(_mm256_set1_epi32(n[a] as i32 - 1), bi),
        );
        ok = _mm256_and_si256(ok, inside);
        t[a] = _mm256_sub_ps(ga, _mm256_cvtepi32_ps(bi));
        b[a] = bi;
    }
    if _mm256_movemask_ps(_mm256_castsi256_ps(ok)) != 0xff {
        return None;
    }
    let (nx, ny) = (_mm256_set1_epi32(d.nx as i32), _mm256_set1_epi32(d.ny as i32));
    let bz = _mm256_and_si256(b[2], _mm256_set1_epi32(zmask));
    let q = _mm256_add_epi32(b[0], _mm256_mullo_epi32(nx, _mm256_add_epi32(b[1], _mm256_mullo_epi32(ny, bz))));
    Some((q, t))
}

/// Zero-ghost corners of eight points of two arrays around any cells (as
/// `sample::corners2_zmask`, slab k at slab `k & zmask`): the fractions
/// of the coordinates clamped to [−1, n] and the corner values, 0 for
/// corners outside the grid (masked hardware gathers; taken by groups
/// with at least one cell that touches the outside, their inner lanes
/// included, which give the inner path's values).
///
/// # Safety
/// Every corner inside the grid, at slab `k & zmask`, indexes `a` and `b`.
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn ghost_gather2(
    st: &Stencil,
    a: &[f32],
    b: &[f32],
    g: &[[f32; LANES]; 3],
    zmask: i32,
) -> ([__m256; 8], [__m256; 8], [__m256; 3]) {
    let (_, _, d) = st.geometry();
    let n = [d.nx, d.ny, d.nz];
    let one = _mm256_set1_epi32(1);
    let mut t = [_mm256_setzero_ps(); 3];
    // Per axis, the coordinate of the lower and upper corner and whether it is inside.
    let mut at = [[_mm256_setzero_si256(); 2]; 3];
    let mut ok = [[_mm256_setzero_si256(); 2]; 3];
    for ax in 0..3 {
        // SAFETY: g[ax] holds LANES floats.
        let ga = unsafe { _mm256_loadu_ps(g[ax].as_ptr()) };
        // fclamp(g, −1, n) (NaN → −1), then `grid::split`: base and fraction.
        let gc = _mm256_min_ps(_mm256_max_ps(ga, _mm256_set1_ps(-1.0)), _mm256_set1_ps(n[ax] as f32));
        let bi = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(gc, _mm256_set1_ps(1.0))), one);
        t[ax] = _mm256_sub_ps(gc, _mm256_cvtepi32_ps(bi));
        let b1 = _mm256_add_epi32(bi, one);
        let nn = _mm256_set1_epi32(n[ax] as i32);
        // −1 ≤ base ≤ n: the lower corner is inside for 0 ≤ base < n, the upper for base + 1 < n.
        ok[ax] = [
            _mm256_and_si256(_mm256_cmpgt_epi32(bi, _mm256_set1_epi32(-1)), _mm256_cmpgt_epi32(nn, bi)),
            _mm256_cmpgt_epi32(nn, b1),
        ];
        at[ax] = [bi, b1];
    }
    let (nx, ny, zm) = (_mm256_set1_epi32(d.nx as i32), _mm256_set1_epi32(d.ny as i32), _mm256_set1_epi32(zmask));
    let zero = _mm256_setzero_ps();
    let (mut ca, mut cb) = ([zero; 8], [zero; 8]);
    for c in 0..8 {
        let (dx, dy, dz) = (c & 1, (c >> 1) & 1, c >> 2);
        let kz = _mm256_and_si256(at[2][dz], zm);
        let q = _mm256_add_epi32(
            at[0][dx],
            _mm256_mullo_epi32(nx, _mm256_add_epi32(at[1][dy], _mm256_mullo_epi32(ny, kz))),
        );
        let m = _mm256_castsi256_ps(_mm256_and_si256(ok[0][dx], _mm256_and_si256(ok[1][dy], ok[2][dz])));
        // SAFETY (caller): the unmasked lanes index corners inside the grid.
        unsafe {
            ca[c] = _mm256_mask_i32gather_ps::<4>(zero, a.as_ptr(), q, m);
            cb[c] = _mm256_mask_i32gather_ps::<4>(zero, b.as_ptr(), q, m);
        }
    }
    (ca, cb, t)
}

/// Stores eight [lo, hi] pairs (128-bit stores: no lane-crossing
/// permutes, which are slow on Zen 1).
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn store_pairs(out: &mut [[f32; 2]], lo: __m256, hi: __m256) {
    assert!(out.len() >= LANES);
    // Pairs (0 1 | 4 5) and (2 3 | 6 7).
    let (a, b) = (_mm256_unpacklo_ps(lo, hi), _mm256_unpackhi_ps(lo, hi));
    let p = out.as_mut_ptr() as *mut f32;
    // SAFETY: out holds ≥ 8 pairs (16 floats).
    unsafe {
        _mm256_storeu2_m128(p.add(8), p, a);
        _mm256_storeu2_m128(p.add(12), p.add(4), b);
    }
}

/// Loads eight [lo, hi] pairs as (lo, hi).
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn load_pairs(b: &[[f32; 2]]) -> (__m256, __m256) {
    assert!(b.len() >= LANES);
    let bp = b.as_ptr() as *const f32;
    // SAFETY: b holds ≥ 8 pairs; pairs (0 1 | 4 5) and (2 3 | 6 7).
    let (a, b) = unsafe { (_mm256_loadu2_m128(bp.add(8), bp), _mm256_loadu2_m128(bp.add(12), bp.add(4))) };
    (_mm256_shuffle_ps::<0b10_00_10_00>(a, b), _mm256_shuffle_ps::<0b11_01_11_01>(a, b))
}

#[inline]
#[target_feature(enable = "avx2")]
fn min_max(c: &[__m256; 8]) -> (__m256, __m256) {
    let (mut lo, mut hi) = (c[0], c[0]);
    for v in &c[1..] {
        lo = _mm256_min_ps(lo, *v);
        hi = _mm256_max_ps(hi, *v);
    }
    (lo, hi)
}

/// Selle limiter of eight values (as `super::selle_limit`).
#[inline]
#[target_feature(enable = "avx2")]
fn selle(n: __m256, h: __m256, tilde: __m256, lo: __m256, hi: __m256) -> __m256 {
    let mc = _mm256_add_ps(h, _mm256_mul_ps(_mm256_set1_ps(0.5), _mm256_sub_ps(n, tilde)));
    let bad = _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(mc, lo), _mm256_cmp_ps::<_CMP_GT_OQ>(mc, hi));
    let v = _mm256_blendv_ps(mc, h, bad);
    _mm256_min_ps(_mm256_max_ps(v, lo), hi)
}

/// See `super::pair_hat8`.
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn pair_hat8(
    st: &Stencil,
    a: &[f32],
    b: &[f32],
    g: &[[f32; LANES]; 3],
    ha: &mut [f32],
    hb: &mut [f32],
    ba: &mut [[f32; 2]],
    bb: &mut [[f32; 2]],
) -> bool {
    // SAFETY: with `inner_cells` every cell is inside the array, else the
    // masked gathers read only corners inside it (`a`, `b` cover the
    // grid: checked by the caller, as the output lengths).
    unsafe {
        let (ca, cb, t) = match inner_cells(st, g, -1) {
            Some((q, t)) => {
                let (ca, cb) = gather2(st, a, b, q);
                (ca, cb, t)
            }
            None => ghost_gather2(st, a, b, g, -1),
        };
        let ((alo, ahi), (blo, bhi)) = (min_max(&ca), min_max(&cb));
        store_pairs(ba, alo, ahi);
        store_pairs(bb, blo, bhi);
        _mm256_storeu_ps(ha.as_mut_ptr(), lerp8(&ca, &t));
        _mm256_storeu_ps(hb.as_mut_ptr(), lerp8(&cb, &t));
    }
    true
}

/// See `super::pair_correct8`.
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn pair_correct8(
    st: &Stencil,
    hat_a: &[f32],
    hat_b: &[f32],
    g: &[[f32; LANES]; 3],
    n: [&[f32]; 2],
    h: [&[f32]; 2],
    bnd: [&[[f32; 2]]; 2],
    out: [&mut [f32]; 2],
    zmask: i32,
) -> bool {
    // SAFETY: as in `pair_hat8`; the arrays hold the slabs `k & zmask`
    // (checked by the caller with `fits_zmask`).
    unsafe {
        let ((alo, ahi), (blo, bhi)) = (load_pairs(bnd[0]), load_pairs(bnd[1]));
        let quiet = _mm256_and_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(alo, ahi), _mm256_cmp_ps::<_CMP_EQ_OQ>(blo, bhi));
        let (ca, cb, t) = match inner_cells(st, g, zmask) {
            Some((q, t)) => {
                let (ca, cb) = gather2(st, hat_a, hat_b, q);
                (ca, cb, t)
            }
            None => ghost_gather2(st, hat_a, hat_b, g, zmask),
        };
        let (ta, tb) = (lerp8(&ca, &t), lerp8(&cb, &t));
        let va = selle(load(n[0], 0), load(h[0], 0), ta, alo, ahi);
        let vb = selle(load(n[1], 0), load(h[1], 0), tb, blo, bhi);
        let [oa, ob] = out;
        _mm256_storeu_ps(oa.as_mut_ptr(), _mm256_blendv_ps(va, alo, quiet));
        _mm256_storeu_ps(ob.as_mut_ptr(), _mm256_blendv_ps(vb, blo, quiet));
    }
    true
}

/// See `super::row_points8`: `p` are the component rows; `f` = (a, b,
/// hi) of the `RowLerp`, `v` = (i0, j, k, last index, largest base).
/// Returns false (nothing written) when the lanes' trace values are not
/// within the eight from lane 0's base.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn row_points8(
    p: [*const f32; 3],
    f: [f32; 3],
    v: [i32; 5],
    back: bool,
    g: &mut [[f32; LANES]; 3],
) -> bool {
    let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let iv = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(v[0]), iota));
    let x = _mm256_add_ps(_mm256_mul_ps(iv, _mm256_set1_ps(f[0])), _mm256_set1_ps(f[1]));
    let x = _mm256_min_ps(_mm256_max_ps(x, _mm256_setzero_ps()), _mm256_set1_ps(f[2]));
    let base = _mm256_min_epi32(_mm256_cvttps_epi32(x), _mm256_set1_epi32(v[4]));
    let t = _mm256_sub_ps(x, _mm256_cvtepi32_ps(base));
    let b0 = _mm256_cvtsi256_si32(base);
    let b0v = _mm256_set1_epi32(b0);
    let il = _mm256_sub_epi32(base, b0v);
    let ir =
        _mm256_sub_epi32(_mm256_min_epi32(_mm256_add_epi32(base, _mm256_set1_epi32(1)), _mm256_set1_epi32(v[3])), b0v);
    // Both indices of every lane in 0..8 (unsigned: a negative one is large).
    let span = _mm256_max_epu32(il, ir);
    let far = _mm256_cmpgt_epi32(span, _mm256_set1_epi32(LANES as i32 - 1));
    if _mm256_movemask_ps(_mm256_castsi256_ps(far)) != 0 {
        return false;
    }
    let c = [iv, _mm256_set1_ps(v[1] as f32), _mm256_set1_ps(v[2] as f32)];
    for axis in 0..3 {
        // SAFETY (caller): p[axis] holds ≥ largest base + LANES ≥ b0 + LANES values.
        let row = unsafe { _mm256_loadu_ps(p[axis].add(b0 as usize)) };
        let (l, r) = (_mm256_permutevar8x32_ps(row, il), _mm256_permutevar8x32_ps(row, ir));
        let d = _mm256_add_ps(l, _mm256_mul_ps(t, _mm256_sub_ps(r, l)));
        let q = if back { _mm256_sub_ps(c[axis], d) } else { _mm256_add_ps(c[axis], d) };
        // SAFETY: g[axis] holds LANES floats.
        unsafe { _mm256_storeu_ps(g[axis].as_mut_ptr(), q) };
    }
    true
}

/// See `super::face_points8`: g = v ∓ 0.5·(a + b), v = (i0 + lane, j, k).
#[target_feature(enable = "avx2")]
pub(super) unsafe fn face_points8(
    a: &[glam::Vec3A],
    b: &[glam::Vec3A],
    v: [f32; 3],
    back: bool,
    g: &mut [[f32; LANES]; 3],
) {
    // SAFETY: a, b hold LANES values (caller); g[·] holds LANES floats.
    unsafe {
        let (pa, pb) = (a.as_ptr() as *const f32, b.as_ptr() as *const f32);
        let half = _mm256_set1_ps(0.5);
        // Displacements of faces (l, l + 4) per register: 128-bit loads
        // instead of lane-crossing permutes (slow on Zen 1).
        let d = [0, 4, 8, 12].map(|o| {
            let (a, b) = (_mm256_loadu2_m128(pa.add(o + 16), pa.add(o)), _mm256_loadu2_m128(pb.add(o + 16), pb.add(o)));
            _mm256_mul_ps(half, _mm256_add_ps(a, b))
        });
        let [p0, p1, p2, p3] = d;
        let (t0, t1) = (_mm256_unpacklo_ps(p0, p1), _mm256_unpackhi_ps(p0, p1));
        let (t2, t3) = (_mm256_unpacklo_ps(p2, p3), _mm256_unpackhi_ps(p2, p3));
        let x = _mm256_shuffle_ps::<0b01_00_01_00>(t0, t2);
        let y = _mm256_shuffle_ps::<0b11_10_11_10>(t0, t2);
        let z = _mm256_shuffle_ps::<0b01_00_01_00>(t1, t3);
        let iota = _mm256_cvtepi32_ps(_mm256_add_epi32(
            _mm256_set1_epi32(v[0] as i32),
            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        ));
        let c = [iota, _mm256_set1_ps(v[1]), _mm256_set1_ps(v[2])];
        for (axis, dv) in [x, y, z].into_iter().enumerate() {
            let r = if back { _mm256_sub_ps(c[axis], dv) } else { _mm256_add_ps(c[axis], dv) };
            _mm256_storeu_ps(g[axis].as_mut_ptr(), r);
        }
    }
}
