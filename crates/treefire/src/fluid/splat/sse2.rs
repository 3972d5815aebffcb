//! SSE2 intrinsics of the splats (`super`): the interior corner scatter and
//! the three-axis split, the same IEEE operations per value as the scalar
//! references `super::add_corners_scalar` and `super::split3_scalar`
//! (tested bit for bit in `super`).
//!
//! SSE2 is part of the x86-64 baseline the build targets, so these need no
//! run-time detection and no `#[target_feature]`; they inline into their
//! callers.

use std::arch::x86_64::{
    __m128, __m128i, _mm_add_ps, _mm_castpd_ps, _mm_castps_pd, _mm_cvtepi32_ps, _mm_cvttps_epi32, _mm_load_sd,
    _mm_movehl_ps, _mm_set1_ps, _mm_setr_ps, _mm_store_sd, _mm_storeu_ps, _mm_storeu_si128, _mm_sub_ps,
};

use glam::{Vec3, Vec4};

/// `super::add_corners`: the x-neighbours of each corner pair are adjacent,
/// so one two-lane add per pair (corners 0-1, 2-3, 4-5, 6-7).
///
/// # Safety
/// `off[2p] + 1 == off[2p + 1] ≤ off[7] < r.len()` for p = 0..4 (the offsets
/// of `super::interior_offsets`, `r` holding cells 0..=off[7]).
#[inline(always)]
pub(super) unsafe fn add_corners(r: &mut [f32], off: &[usize; 8], val: (Vec4, Vec4)) {
    debug_assert!(off[7] < r.len() && (0..4).all(|p| off[2 * p] + 1 == off[2 * p + 1] && off[2 * p + 1] <= off[7]));
    let (v0, v1) = (__m128::from(val.0), __m128::from(val.1));
    // SAFETY: SSE2 is part of x86-64; each pair o, o + 1 has o + 1 ≤ off[7] <
    // r.len() (caller), so every 8-byte access is inside `r`.
    unsafe {
        let r = r.as_mut_ptr();
        let add2 = |o: usize, v: __m128| {
            let q = r.add(o) as *mut f64;
            let sum = _mm_add_ps(_mm_castpd_ps(_mm_load_sd(q)), v);
            _mm_store_sd(q, _mm_castps_pd(sum));
        };
        add2(off[0], v0);
        add2(off[2], _mm_movehl_ps(v0, v0));
        add2(off[4], v1);
        add2(off[6], _mm_movehl_ps(v1, v1));
    }
}

/// `super::split3_inside`: one truncating conversion for the three axes.
#[inline(always)]
pub(super) fn split3(g: Vec3) -> ((isize, f32), (isize, f32), (isize, f32)) {
    let (mut f, mut t) = ([0i32; 4], [0.0f32; 4]);
    // SAFETY: SSE2 is part of x86-64; `f` and `t` hold four values each.
    unsafe {
        let v = _mm_setr_ps(g.x, g.y, g.z, 0.0);
        let one = _mm_set1_ps(1.0);
        // (g + 1) truncated − 1 = floor(g) for g ≥ −1, as `split`.
        let fi = _mm_cvttps_epi32(_mm_add_ps(v, one));
        let fl = _mm_sub_ps(_mm_cvtepi32_ps(fi), one);
        _mm_storeu_si128(f.as_mut_ptr() as *mut __m128i, fi);
        _mm_storeu_ps(t.as_mut_ptr(), _mm_sub_ps(v, fl));
    }
    ((f[0] as isize - 1, t[0]), (f[1] as isize - 1, t[1]), (f[2] as isize - 1, t[2]))
}
