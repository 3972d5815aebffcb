//! Row kernels of the advection gathers, eight samples at a time with AVX2
//! where the CPU has it (runtime detection; the build stays baseline x86-64),
//! otherwise the scalar code of `sample::Stencil`.
//!
//! Both paths perform the same IEEE operations in the same order (trilinear
//! lerps as sub, mul, add — no FMA contraction; min/max with the operand order
//! of `grid::fmin`/`fmax`; truncation of clamped non-negative coordinates), so
//! their results are bit-identical (tested below). `TREEFIRE_NO_SIMD=1` in the
//! environment selects the scalar path (read once, for benchmarks).
//!
//! A row is given as three coordinate slices (grid coordinates of the array
//! the stencil describes, x, y and z) of equal length; rows of any length are
//! accepted (the last < 8 points take the scalar path).

use std::sync::OnceLock;

use super::advect::selle_limit;
use super::sample::{lerp8a, min_max8, Stencil};
use glam::Vec3A;

/// Points per SIMD group.
pub(crate) const LANES: usize = 8;

/// Whether the AVX2 kernels run (CPU support, and not disabled by `TREEFIRE_NO_SIMD`).
pub fn simd_enabled() -> bool {
    static ON: OnceLock<bool> = OnceLock::new();
    *ON.get_or_init(|| {
        let off = std::env::var_os("TREEFIRE_NO_SIMD").is_some_and(|v| !v.is_empty() && v != "0");
        !off && cpu_has_avx2()
    })
}

#[cfg(target_arch = "x86_64")]
fn cpu_has_avx2() -> bool {
    is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn cpu_has_avx2() -> bool {
    false
}

/// Whether index arithmetic of `st` fits the 32-bit lanes of the gathers.
fn fits_i32(st: &Stencil, f_len: usize) -> bool {
    f_len < i32::MAX as usize / 2 && st.dims().len() <= f_len
}

/// The scalar reference of [`hat_row`] for point `p`.
#[inline(always)]
fn hat_one(st: &Stencil, f: &[f32], g: Vec3A) -> (f32, [f32; 2]) {
    let (q, t) = st.clamped_cell(g);
    let c = st.gather(f, q);
    let (lo, hi) = min_max8(&c);
    (lerp8a(&c, t), [lo, hi])
}

/// Pass 1 of MacCormack on a clamped array `f` for one row of points: the
/// trilinear value (φ̂) into `hat` and the min and max of the eight corners
/// (the Selle limiter bounds) into `bounds`.
pub(crate) fn hat_row(
    st: &Stencil,
    f: &[f32],
    gx: &[f32],
    gy: &[f32],
    gz: &[f32],
    hat: &mut [f32],
    bounds: &mut [[f32; 2]],
) {
    let n = gx.len();
    assert!(gy.len() == n && gz.len() == n && hat.len() >= n && bounds.len() >= n);
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() && fits_i32(st, f.len()) {
        // SAFETY: AVX2 is present (checked by `simd_enabled`); the lengths are
        // checked above and `f` covers the stencil's array (`fits_i32`).
        unsafe { avx2::hat_row(st, f, gx, gy, gz, hat, bounds) };
        done = n / LANES * LANES;
    }
    for p in done..n {
        (hat[p], bounds[p]) = hat_one(st, f, Vec3A::new(gx[p], gy[p], gz[p]));
    }
}

/// Pass 2 of MacCormack on a clamped array for one row: samples φ̂ (`hat_f`,
/// the whole array) at the row's head points and writes the Selle-limited
/// result `selle_limit(phi_n, hat, φ̃, lo, hi)` into `out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn correct_row(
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
    let n = gx.len();
    assert!(gy.len() == n && gz.len() == n && phi_n.len() >= n && hat.len() >= n);
    assert!(bounds.len() >= n && out.len() >= n);
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() && fits_i32(st, hat_f.len()) {
        // SAFETY: as in `hat_row`.
        unsafe { avx2::correct_row(st, hat_f, gx, gy, gz, phi_n, hat, bounds, out) };
        done = n / LANES * LANES;
    }
    for p in done..n {
        let (q, t) = st.clamped_cell(Vec3A::new(gx[p], gy[p], gz[p]));
        let [lo, hi] = bounds[p];
        out[p] = selle_limit(phi_n[p], hat[p], lerp8a(&st.gather(hat_f, q), t), lo, hi);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    use super::super::sample::Stencil;
    use super::LANES;

    /// Clamped cell of eight points: base indices and fractions (as `Stencil::clamped_cell`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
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

    /// The eight corner values of eight cells.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn gather(st: &Stencil, f: &[f32], q: __m256i) -> [__m256; 8] {
        let off = st.offsets();
        let p = f.as_ptr();
        // SAFETY (caller): every q + off[c] ≤ q + off[7] indexes `f` (clamped base).
        off.map(|o| unsafe { _mm256_i32gather_ps::<4>(p.add(o), q) })
    }

    /// `a + t·(b − a)`, as the scalar lerps (no FMA).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn lerp(a: __m256, b: __m256, t: __m256) -> __m256 {
        _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a)))
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn lerp8(c: &[__m256; 8], t: &[__m256; 3]) -> __m256 {
        let x00 = lerp(c[0], c[1], t[0]);
        let x10 = lerp(c[2], c[3], t[0]);
        let x01 = lerp(c[4], c[5], t[0]);
        let x11 = lerp(c[6], c[7], t[0]);
        lerp(lerp(x00, x10, t[1]), lerp(x01, x11, t[1]), t[2])
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn load(s: &[f32], p: usize) -> __m256 {
        debug_assert!(p + LANES <= s.len());
        // SAFETY (caller): p + 8 ≤ s.len().
        unsafe { _mm256_loadu_ps(s.as_ptr().add(p)) }
    }

    /// See `super::hat_row`; handles the whole groups of eight.
    #[target_feature(enable = "avx2,fma")]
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
                // Interleave into [lo, hi] pairs.
                let (a, b) = (_mm256_unpacklo_ps(lo, hi), _mm256_unpackhi_ps(lo, hi));
                let out = bounds.as_mut_ptr().add(p) as *mut f32;
                _mm256_storeu_ps(out, _mm256_permute2f128_ps::<0x20>(a, b));
                _mm256_storeu_ps(out.add(LANES), _mm256_permute2f128_ps::<0x31>(a, b));
            }
        }
    }

    /// See `super::correct_row`; handles the whole groups of eight.
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2,fma")]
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
                // De-interleave the [lo, hi] pairs.
                let bp = bounds.as_ptr().add(p) as *const f32;
                let (b0, b1) = (_mm256_loadu_ps(bp), _mm256_loadu_ps(bp.add(LANES)));
                let (a, b) = (_mm256_permute2f128_ps::<0x20>(b0, b1), _mm256_permute2f128_ps::<0x31>(b0, b1));
                let lo = _mm256_shuffle_ps::<0b10_00_10_00>(a, b);
                let hi = _mm256_shuffle_ps::<0b11_01_11_01>(a, b);
                let (n, h) = (load(phi_n, p), load(hat, p));
                let mc = _mm256_add_ps(h, _mm256_mul_ps(half, _mm256_sub_ps(n, tilde)));
                let bad = _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(mc, lo), _mm256_cmp_ps::<_CMP_GT_OQ>(mc, hi));
                let v = _mm256_blendv_ps(mc, h, bad);
                _mm256_storeu_ps(out.as_mut_ptr().add(p), _mm256_min_ps(_mm256_max_ps(v, lo), hi));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::grid::Dims;

    /// Deterministic pseudo-random numbers in [0, 1).
    fn rng(seed: &mut u64) -> f32 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 40) as f32 / (1u64 << 24) as f32
    }

    #[test]
    fn simd_rows_match_the_scalar_reference_bit_for_bit() {
        let d = Dims::new(13, 7, 5);
        let st = Stencil::new(d);
        let mut seed = 7u64;
        let f: Vec<f32> = (0..d.len()).map(|_| rng(&mut seed) * 4.0 - 2.0).collect();
        let hat_f: Vec<f32> = (0..d.len()).map(|_| rng(&mut seed) * 4.0 - 2.0).collect();
        // Points inside, outside (clamped), on the last sample, and NaN.
        let n = 8 * 9 + 5;
        let coord = |seed: &mut u64, m: usize| rng(seed) * (m as f32 + 4.0) - 2.0;
        let mut gx: Vec<f32> = (0..n).map(|_| coord(&mut seed, d.nx)).collect();
        let gy: Vec<f32> = (0..n).map(|_| coord(&mut seed, d.ny)).collect();
        let gz: Vec<f32> = (0..n).map(|_| coord(&mut seed, d.nz)).collect();
        gx[3] = f32::NAN;
        gx[4] = (d.nx - 1) as f32;
        let (mut hat, mut bounds) = (vec![0.0; n], vec![[0.0; 2]; n]);
        hat_row(&st, &f, &gx, &gy, &gz, &mut hat, &mut bounds);
        let phi_n: Vec<f32> = (0..n).map(|_| rng(&mut seed)).collect();
        let mut out = vec![0.0; n];
        correct_row(&st, &hat_f, &gx, &gy, &gz, &phi_n, &hat, &bounds, &mut out);
        for p in 0..n {
            let g = Vec3A::new(gx[p], gy[p], gz[p]);
            let (h, b) = hat_one(&st, &f, g);
            assert_eq!((h.to_bits(), b.map(f32::to_bits)), (hat[p].to_bits(), bounds[p].map(f32::to_bits)), "hat {p}");
            let (q, t) = st.clamped_cell(g);
            let o = selle_limit(phi_n[p], h, lerp8a(&st.gather(&hat_f, q), t), b[0], b[1]);
            assert_eq!(o.to_bits(), out[p].to_bits(), "corrected {p}");
        }
        println!("SIMD path: {}", simd_enabled());
    }
}
