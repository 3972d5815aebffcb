//! Row kernels of the advection gathers, eight samples at a time with AVX2
//! where the CPU has it (runtime detection; the build stays baseline x86-64),
//! otherwise the scalar code of `sample::Stencil` (and, for zero-ghost cells
//! that touch the outside, of `sample::corners2` / `corners2_zmask`).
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
//!
//! Two helpers of the T+S pass work the same way: [`blend_soa`] blends the
//! `Vec3A` displacement rows into x, y, z component rows (tested against
//! `trace::blend_row` in `trace`), and [`single_valued8`] is pass 2's test
//! for groups whose limiter ranges are single values (tested below).
//! Kernels that read `Vec3A` arrays as packed floats (`blend_soa`,
//! `face_points8`, `rk2_simd`) rely on glam's SSE2 representation: 16 bytes,
//! x y z in lanes 0-2 and an initialised fourth lane (not glam's
//! `scalar-math` layout, whose padding is uninitialised).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

use super::advect::selle_limit;
use super::sample::{lerp8a, min_max8, Stencil};

// The packed-float reads of `Vec3A` (module doc) need its 16-byte layout.
const _: () = assert!(std::mem::size_of::<Vec3A>() == 16 && std::mem::align_of::<Vec3A>() == 16);
use glam::Vec3A;

/// Points per SIMD group.
pub(crate) const LANES: usize = 8;

/// Set by [`force_scalar`].
static FORCE_SCALAR: AtomicBool = AtomicBool::new(false);

/// Forces the scalar path process-wide (`true`) or returns to automatic
/// selection (`false`); for tests and benchmarks that compare both paths.
pub fn force_scalar(on: bool) {
    FORCE_SCALAR.store(on, Ordering::Relaxed);
}

/// Whether the AVX2 kernels run (CPU support, not disabled by
/// `TREEFIRE_NO_SIMD` or [`force_scalar`]).
pub fn simd_enabled() -> bool {
    static ON: OnceLock<bool> = OnceLock::new();
    !FORCE_SCALAR.load(Ordering::Relaxed)
        && *ON.get_or_init(|| {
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

/// Runs the closure body `$body` (a row or slab loop of plain scalar code)
/// compiled for AVX2 when [`simd_enabled`], else as is:
/// `with_avx2!(|| { … })`.
///
/// A macro, not a function: the body is expanded twice, once into an
/// `#[inline(always)]` closure handed to [`run_avx2`] and once for the
/// baseline path, so the AVX2 copy is always inlined into the
/// `#[target_feature(enable = "avx2")]` function, where its loops are
/// vectorised 8 wide. (A function taking the closure called it from both
/// paths; LLVM then kept the closure body out of line, compiled for the
/// baseline SSE2 target, and the AVX2 wrapper was only a jump to it: until
/// session 6 none of these loops ran 8 wide. Without the attribute LLVM
/// also kept large bodies — the 21 KB fused T/S chunk loop — out of line.
/// Both checked by disassembling the release binary, docs/benchmarks.md
/// "What changed (session 6)". The closure and `run_avx2` must share a
/// codegen unit: the workspace builds `treefire` with one.)
///
/// The closure is built outside the `unsafe` block, so the body gets no
/// unsafe context from the macro. The source is the same for both copies,
/// and the compiler never contracts mul + add into FMA nor reorders float
/// operations, so both give bit-identical results; AVX2 only widens the
/// loops it vectorises from 4 to 8 lanes. Helpers the closure calls must be
/// `#[inline(always)]` to be compiled for AVX2 with it.
macro_rules! with_avx2 {
    (|| $body:expr) => {{
        // The baseline copy stays a closure: `return` in the body returns from it.
        #[cfg(target_arch = "x86_64")]
        #[allow(clippy::redundant_closure_call)]
        let r = if $crate::fluid::simd::simd_enabled() {
            let f = $crate::fluid::simd::inline_closure(
                #[inline(always)]
                || $body,
            );
            // SAFETY: the CPU has AVX2 (checked by `simd_enabled`).
            unsafe { $crate::fluid::simd::run_avx2(f) }
        } else {
            (|| $body)()
        };
        #[cfg(not(target_arch = "x86_64"))]
        #[allow(clippy::redundant_closure_call)]
        let r = (|| $body)();
        r
    }};
}
pub(crate) use with_avx2;

/// Returns its argument: gives [`with_avx2!`] an expression position for an
/// attributed closure (`let f = #[inline(always)] || …` is not accepted).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn inline_closure<R, F: FnOnce() -> R>(f: F) -> F {
    f
}

/// [`with_avx2!`]'s AVX2 body.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn run_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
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

/// Pass 1 of the fused zero-ghost T/S advection on one group of [`LANES`]
/// points (`g[axis][lane]`): φ̂ of `a` and `b` and their limiter bounds,
/// with zero ghosts outside the array (the values of
/// `sample::corners2_zmask`; cells inside take the fast gathers, cells
/// that touch the outside masked gathers). Returns false (nothing written)
/// when SIMD is off or an index would not fit the 32-bit lanes (`fits_i32`):
/// the caller then takes the scalar path for the group.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_hat8(
    st: &Stencil,
    a: &[f32],
    b: &[f32],
    g: &[[f32; LANES]; 3],
    ha: &mut [f32],
    hb: &mut [f32],
    ba: &mut [[f32; 2]],
    bb: &mut [[f32; 2]],
) -> bool {
    assert!(ha.len() >= LANES && hb.len() >= LANES && ba.len() >= LANES && bb.len() >= LANES);
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() && fits_i32(st, a.len().min(b.len())) {
        // SAFETY: AVX2 present; lengths checked above; `a`, `b` cover the array.
        return unsafe { avx2::pair_hat8(st, a, b, g, ha, hb, ba, bb) };
    }
    false
}

/// Pass 2 of the fused zero-ghost T/S advection on one group of [`LANES`]
/// points: samples φ̂ (`hat_a`, `hat_b`) at the heads `g` and writes the
/// Selle-limited results; lanes whose two limiter ranges are single values get
/// those values (as the scalar pass); zero ghosts outside the grid, as
/// [`pair_hat8`] (with a ring, the ghost path reads a cell's upper z corners
/// from slot 0, the inner path from its copy in slot R: the same values).
/// Returns false (nothing written) when SIMD is off or the indices would not
/// fit (`fits_zmask`).
///
/// `zmask` maps slab k of the grid to slab `k & zmask` of `hat_a`/`hat_b`:
/// `usize::MAX` for whole arrays, `R − 1` for a ring of R slabs plus a copy of
/// slab 0 after slab R − 1 (`advect`'s fused pass), so a cell's upper z
/// corners are always the next slab in memory.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_correct8(
    st: &Stencil,
    hat_a: &[f32],
    hat_b: &[f32],
    g: &[[f32; LANES]; 3],
    n: [&[f32]; 2],
    h: [&[f32]; 2],
    bnd: [&[[f32; 2]]; 2],
    out: [&mut [f32]; 2],
    zmask: usize,
) -> bool {
    assert!(n.iter().chain(&h).all(|s| s.len() >= LANES) && bnd.iter().all(|s| s.len() >= LANES));
    assert!(out.iter().all(|s| s.len() >= LANES));
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() && fits_zmask(st, hat_a.len().min(hat_b.len()), zmask) {
        // SAFETY: as in `pair_hat8`; with a ring every index is below
        // (zmask + 2) slabs (`fits_zmask`).
        return unsafe { avx2::pair_correct8(st, hat_a, hat_b, g, n, h, bnd, out, zmask as i32) };
    }
    false
}

/// [`fits_i32`] for arrays indexed through `zmask` (see [`pair_correct8`]):
/// a gather's largest index is below `(zmask + 2)` slabs.
fn fits_zmask(st: &Stencil, f_len: usize, zmask: usize) -> bool {
    if zmask == usize::MAX {
        return fits_i32(st, f_len);
    }
    let need = (zmask + 2).saturating_mul(st.dims().slab());
    f_len < i32::MAX as usize / 2 && st.dims().len() < i32::MAX as usize / 2 && f_len >= need
}

/// Grid coordinates of the [`LANES`] MAC faces `i0..` of axis `A` in face row
/// (j, k), moved by `sign ×` their displacement ½(lo + hi) (as
/// `advect::face_disp`: `lo`, `hi` are the displacement rows of the cells
/// beside the row; for A = 0 both are the same row and face i uses cells i − 1
/// and i). Returns false (nothing written) when SIMD is off or the group
/// touches a wall (face 0, or past the row), where the caller stages the
/// points itself.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn face_points8<const A: usize>(
    lo: &[Vec3A],
    hi: &[Vec3A],
    i0: usize,
    j: usize,
    k: usize,
    sign: f32,
    g: &mut [[f32; LANES]; 3],
) -> bool {
    let (a, b) = if A == 0 {
        if i0 == 0 || i0 + LANES > lo.len() {
            return false;
        }
        (&lo[i0 - 1..i0 - 1 + LANES], &lo[i0..i0 + LANES])
    } else {
        if i0 + LANES > lo.len().min(hi.len()) {
            return false;
        }
        (&lo[i0..i0 + LANES], &hi[i0..i0 + LANES])
    };
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() && i0 < i32::MAX as usize / 2 {
        // SAFETY: AVX2 present; `a` and `b` hold LANES values.
        unsafe { avx2::face_points8(a, b, [i0 as f32, j as f32, k as f32], sign < 0.0, g) };
        return true;
    }
    let _ = (a, b, j, k, g);
    false
}

/// Grid coordinates of the [`LANES`] field samples `i0..` of row (j, k) moved
/// by `sign ×` their displacement, interpolated along x by `rl` from the
/// component rows `row` (x, y, z, from `trace::blend_row_soa`; each padded by
/// [`LANES`] values past the trace row of `hi + 1` values): the values of
/// `v ± rl.at_soa(row, i)`, v = (i, j, k). Returns false (nothing written)
/// when SIMD is off or the eight samples span more than eight trace values.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn row_points8(
    rl: &super::trace::RowLerp,
    row: [&[f32]; 3],
    i0: usize,
    j: usize,
    k: usize,
    sign: f32,
    g: &mut [[f32; LANES]; 3],
) -> bool {
    let (a, b, hi, bmax) = rl.params();
    // Every base is ≤ bmax, so rows of bmax + LANES values hold each load.
    let fits = bmax < i32::MAX as usize / 2 && i0 + LANES <= i32::MAX as usize / 2 && j.max(k) < i32::MAX as usize;
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() && fits && row.iter().all(|r| r.len() >= bmax + LANES) {
        let v = [i0 as i32, j as i32, k as i32, hi as i32, bmax as i32];
        // SAFETY: AVX2 present; every row holds bmax + LANES values (checked above).
        let ok = unsafe { avx2::row_points8(row.map(|r| r.as_ptr()), [a, b, hi], v, sign < 0.0, g) };
        // The kernel's span test is the scalar one on the first and last base (bases grow with i).
        debug_assert_eq!(ok, {
            let (b0, r7) = (rl.base(i0), (rl.base(i0 + LANES - 1) + 1).min(hi as usize));
            r7 >= b0 && r7 - b0 < LANES
        });
        return ok;
    }
    let _ = (a, b, hi, fits, i0, j, k, sign, g);
    false
}

/// `out[c][i] = (((w0·r0[i] + w1·r1[i]) + w2·r2[i]) + w3·r3[i]).c` for the
/// first `n` cells of four displacement rows, one component per output row
/// (`trace::blend_row_soa`): the same IEEE operations per value as its
/// scalar loop (glam's `f32 × Vec3A` then `+`, no fused multiply-add), eight
/// cells per step with the AoS → SoA transpose done in registers. Returns
/// false (nothing written) when SIMD is off.
#[inline(always)]
pub(crate) fn blend_soa(rows: [&[Vec3A]; 4], w: [f32; 4], n: usize, out: [&mut [f32]; 3]) -> bool {
    assert!(rows.iter().all(|r| r.len() >= n) && out.iter().all(|o| o.len() >= n));
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() {
        // SAFETY: AVX2 is present (checked); every row holds ≥ n values
        // (asserted) of glam's 16-byte SSE2 `Vec3A` (module doc).
        unsafe { avx2::blend_soa(rows, w, n, out) };
        return true;
    }
    let _ = (rows, w, n, out);
    false
}

/// Pass 2's shortcut for a group of [`LANES`] cells: when both limiter ranges
/// of every cell are single values (`lo == hi`; NaN never is), writes those
/// values to `oa`, `ob` and returns true (the MacCormack result is that value
/// whatever φ̃ is); else returns false and writes nothing.
#[inline(always)]
pub(crate) fn single_valued8(ba: &[[f32; 2]], bb: &[[f32; 2]], oa: &mut [f32], ob: &mut [f32]) -> bool {
    assert!(ba.len() >= LANES && bb.len() >= LANES && oa.len() >= LANES && ob.len() >= LANES);
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() {
        // SAFETY: AVX2 is present (checked); every slice holds ≥ LANES entries (asserted).
        return unsafe { avx2::single_valued8(ba, bb, oa, ob) };
    }
    single_valued8_scalar(ba, bb, oa, ob)
}

/// The scalar path of [`single_valued8`] (same slices, checked there).
fn single_valued8_scalar(ba: &[[f32; 2]], bb: &[[f32; 2]], oa: &mut [f32], ob: &mut [f32]) -> bool {
    if !ba[..LANES].iter().zip(&bb[..LANES]).all(|(x, y)| x[0] == x[1] && y[0] == y[1]) {
        return false;
    }
    for p in 0..LANES {
        (oa[p], ob[p]) = (ba[p][0], bb[p][0]);
    }
    true
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    use super::super::sample::Stencil;
    use super::LANES;
    use glam::Vec3A;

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

    /// See `super::blend_soa` (rows and outputs ≥ `n` long, checked there).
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

    /// The eight corner values of eight cells of an array of `f_len` values:
    /// [`row_plan`]'s fast path when the cells are close along x, else
    /// [`gather_general`]. The values are the same loads either way.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
                store_pairs(&mut bounds[p..p + LANES], lo, hi);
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
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
    unsafe fn load_pairs(b: &[[f32; 2]]) -> (__m256, __m256) {
        assert!(b.len() >= LANES);
        let bp = b.as_ptr() as *const f32;
        // SAFETY: b holds ≥ 8 pairs; pairs (0 1 | 4 5) and (2 3 | 6 7).
        let (a, b) = unsafe { (_mm256_loadu2_m128(bp.add(8), bp), _mm256_loadu2_m128(bp.add(12), bp.add(4))) };
        (_mm256_shuffle_ps::<0b10_00_10_00>(a, b), _mm256_shuffle_ps::<0b11_01_11_01>(a, b))
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn min_max(c: &[__m256; 8]) -> (__m256, __m256) {
        let (mut lo, mut hi) = (c[0], c[0]);
        for v in &c[1..] {
            lo = _mm256_min_ps(lo, *v);
            hi = _mm256_max_ps(hi, *v);
        }
        (lo, hi)
    }

    /// Selle limiter of eight values (as `advect::selle_limit`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn selle(n: __m256, h: __m256, tilde: __m256, lo: __m256, hi: __m256) -> __m256 {
        let mc = _mm256_add_ps(h, _mm256_mul_ps(_mm256_set1_ps(0.5), _mm256_sub_ps(n, tilde)));
        let bad = _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(mc, lo), _mm256_cmp_ps::<_CMP_GT_OQ>(mc, hi));
        let v = _mm256_blendv_ps(mc, h, bad);
        _mm256_min_ps(_mm256_max_ps(v, lo), hi)
    }

    /// See `super::pair_hat8`.
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
    #[target_feature(enable = "avx2,fma")]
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
        let ir = _mm256_sub_epi32(
            _mm256_min_epi32(_mm256_add_epi32(base, _mm256_set1_epi32(1)), _mm256_set1_epi32(v[3])),
            b0v,
        );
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
    #[target_feature(enable = "avx2,fma")]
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
                let (a, b) =
                    (_mm256_loadu2_m128(pa.add(o + 16), pa.add(o)), _mm256_loadu2_m128(pb.add(o + 16), pb.add(o)));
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::grid::Dims;
    use crate::fluid::sample;

    #[test]
    fn single_valued_ranges_match_the_scalar_test() {
        // Groups where all 16 ranges are single values, where one range is
        // redrawn (then usually not single), and where every range is drawn
        // freely (mostly not); ±0, ±∞ and NaN among the values. Both paths
        // are compared with the rule; the AVX2 one only where the CPU has it.
        let simd = avx2_present();
        let vals = [0.0f32, -0.0, 1.5, -2.25, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 3e-40];
        let mut seed = 0x7f4a_7c15u64;
        for case in 0..6000 {
            let mut r = || vals[(rng(&mut seed) * vals.len() as f32) as usize % vals.len()];
            let mut ranges = [[[0.0f32; 2]; LANES]; 2];
            for f in &mut ranges {
                for x in f.iter_mut() {
                    let v = r();
                    *x = if case % 3 == 2 { [v, r()] } else { [v, v] };
                }
            }
            if case % 3 == 1 {
                let (field, cell, end) = (case % 2, (case / 3) % LANES, (case / 6) % 2);
                ranges[field][cell][end] = r();
            }
            let want = ranges.iter().all(|f| f.iter().all(|x| x[0] == x[1]));
            let expect = |f: usize| if want { ranges[f].map(|x| x[0]) } else { [7.0; LANES] };
            type Shortcut = fn(&[[f32; 2]], &[[f32; 2]], &mut [f32], &mut [f32]) -> bool;
            let mut paths: Vec<(&str, Shortcut)> = vec![("scalar", single_valued8_scalar)];
            if simd {
                paths.push(("dispatch", single_valued8));
            }
            for (name, f) in paths {
                let (mut oa, mut ob) = ([7.0f32; LANES], [7.0f32; LANES]);
                assert_eq!(f(&ranges[0], &ranges[1], &mut oa, &mut ob), want, "{name}, case {case}: {ranges:?}");
                for (o, e) in [(oa, expect(0)), (ob, expect(1))] {
                    assert_eq!(o.map(f32::to_bits), e.map(f32::to_bits), "{name}, case {case}");
                }
            }
        }
    }

    /// Deterministic pseudo-random numbers in [0, 1).
    fn rng(seed: &mut u64) -> f32 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A field of `d` with values uniform in [−2, 2).
    fn field(d: Dims, seed: &mut u64) -> Vec<f32> {
        (0..d.len()).map(|_| rng(seed) * 4.0 - 2.0).collect()
    }

    thread_local! {
        /// Disables the fast path of the AVX2 gathers on this thread (the
        /// general gather is then the reference of the kernels).
        pub(super) static NO_FAST_GATHER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }

    /// Runs `f` with the gather fast path off on this thread.
    fn general_only<R>(f: impl FnOnce() -> R) -> R {
        NO_FAST_GATHER.with(|c| c.set(true));
        let r = f();
        NO_FAST_GATHER.with(|c| c.set(false));
        r
    }

    fn avx2_present() -> bool {
        let on = simd_enabled();
        if !on {
            println!("no AVX2 (or disabled): the gather tests check nothing here");
        }
        on
    }

    /// Base indices of eight cells of `d` (lane → (i, j, k)).
    fn bases(d: Dims, cells: [[usize; 3]; LANES]) -> [i32; LANES] {
        cells.map(|[i, j, k]| d.idx(i, j, k) as i32)
    }

    /// The new gather, the general one and the scalar `Stencil::gather` at
    /// base indices `q`; panics (naming `what`) unless all three agree bit
    /// for bit. Returns whether the fast path applied.
    #[cfg(target_arch = "x86_64")]
    fn check_gather(st: &Stencil, f: &[f32], q: [i32; LANES], what: &str) -> bool {
        use std::arch::x86_64::*;
        let bits = |v: [__m256; 8]| {
            v.map(|r| {
                let mut a = [0f32; LANES];
                // SAFETY: `a` holds 8 floats.
                unsafe { _mm256_storeu_ps(a.as_mut_ptr(), r) };
                a.map(f32::to_bits)
            })
        };
        // SAFETY: AVX2 present (the callers check `avx2_present`); every base
        // indexes a cell of `f` (q + off[7] < f.len()).
        let (fast, new, old) = unsafe {
            let qv = _mm256_loadu_si256(q.as_ptr() as *const __m256i);
            (
                avx2::row_plan(st, f.len(), qv).is_some(),
                bits(avx2::gather(st, f, qv)),
                bits(avx2::gather_general(st, f, qv)),
            )
        };
        for l in 0..LANES {
            let c = st.gather(f, q[l] as usize);
            for (corner, v) in c.iter().enumerate() {
                assert_eq!(new[corner][l], v.to_bits(), "{what}: new gather, lane {l} corner {corner}");
                assert_eq!(old[corner][l], v.to_bits(), "{what}: general gather, lane {l} corner {corner}");
            }
        }
        fast
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn fast_gather_matches_the_general_gather_bit_for_bit() {
        if !avx2_present() {
            return;
        }
        let d = Dims::new(21, 6, 5);
        let st = Stencil::new(d);
        let mut seed = 11u64;
        let f: Vec<f32> = field(d, &mut seed);
        let (bx, by, bz) = (d.nx - 2, d.ny - 2, d.nz - 2);
        let mut fast = 0;
        for trial in 0..400 {
            let (j, k) = ((rng(&mut seed) * (by + 1) as f32) as usize, (rng(&mut seed) * (bz + 1) as f32) as usize);
            let i0 = (rng(&mut seed) * (bx - 8) as f32) as usize;
            // One row, x bases within a span of `w` values from i0, shuffled.
            let w = 1 + trial % 9;
            let mut cells = [[0; 3]; LANES];
            for (l, c) in cells.iter_mut().enumerate() {
                let dx = if l == 0 {
                    0
                } else if l == 1 {
                    w - 1
                } else {
                    (rng(&mut seed) * w as f32) as usize
                };
                *c = [i0 + dx, j, k];
            }
            let got = check_gather(&st, &f, bases(d, cells), &format!("row span {w}"));
            // Spans of ≤ 8 values qualify unless the last row read passes the array's end.
            let q_min = d.idx(i0, j, k);
            assert_eq!(got, w <= LANES && q_min + st.offsets()[7] + LANES <= f.len(), "row span {w} at {:?}", cells[0]);
            fast += usize::from(got);
            // Consecutive cells (the no-permute case).
            let run = std::array::from_fn(|l| [i0 + l, j, k]);
            check_gather(&st, &f, bases(d, run), "consecutive");
            // Straddling a y or z boundary: one lane in the next row or slab.
            let mut cross = run;
            let l = (rng(&mut seed) * LANES as f32) as usize;
            if j < by {
                cross[l][1] += 1;
            } else if k < bz {
                cross[l][2] += 1;
            }
            if cross != run {
                assert!(!check_gather(&st, &f, bases(d, cross), "straddles y/z"), "straddle took the fast path");
            }
        }
        assert!(fast > 200, "fast path exercised {fast} times");
        // Exactly 8 and 9 values: the last base 7 or 8 past the first.
        let row = |span: usize| std::array::from_fn(|l| [2 + if l == 3 { span - 1 } else { l.min(span - 1) }, 1, 1]);
        assert!(check_gather(&st, &f, bases(d, row(8)), "span 8"));
        assert!(!check_gather(&st, &f, bases(d, row(9)), "span 9"));
        // The array's last cells: the fast path's reads of 8 + 1 values from
        // the smallest base end on the last sample, or would pass it.
        let last = std::array::from_fn(|l| [bx - l, by, bz]);
        assert!(check_gather(&st, &f, bases(d, last), "last 8 cells"));
        let last = std::array::from_fn(|l| [bx - l.min(6), by, bz]);
        assert!(!check_gather(&st, &f, bases(d, last), "last 7 cells"));
        let first = std::array::from_fn(|l| [l / 2, 0, 0]);
        assert!(check_gather(&st, &f, bases(d, first), "first cells"));
    }

    /// Coordinate rows of `groups` groups of eight points of `d`, mostly
    /// neighbouring cells of a smooth flow (x spans of 1 to 10 bases),
    /// some straddling y or z, some outside the array or NaN.
    fn test_points(d: Dims, groups: usize, seed: &mut u64) -> [Vec<f32>; 3] {
        let mut g = [vec![], vec![], vec![]];
        let n = [d.nx, d.ny, d.nz].map(|v| v as f32);
        for grp in 0..groups {
            let start = [0, 1, 2].map(|a| rng(seed) * (n[a] + 2.0) - 1.5);
            let spread = (grp % 11) as f32 * 0.2;
            for l in 0..LANES {
                let jitter = |s: &mut u64| (rng(s) - 0.5) * spread;
                let mut p = [start[0] + l as f32 + jitter(seed), start[1], start[2]];
                match grp % 5 {
                    // y or z straddles a sample in the group.
                    1 => p[1] += rng(seed) * 0.3,
                    2 => p[2] += rng(seed) * 0.3,
                    3 => p[1] = p[1].floor() + 0.999 + 0.002 * rng(seed),
                    _ => {}
                }
                if grp % 17 == 16 && l == 5 {
                    p[0] = f32::NAN;
                }
                for a in 0..3 {
                    g[a].push(p[a]);
                }
            }
        }
        g
    }

    #[test]
    fn row_kernels_with_the_fast_gather_match_the_general_gather_bit_for_bit() {
        if !avx2_present() {
            return;
        }
        let d = Dims::new(19, 9, 7);
        let st = Stencil::new(d);
        let mut seed = 5u64;
        let f: Vec<f32> = field(d, &mut seed);
        let hat_f: Vec<f32> = field(d, &mut seed);
        let [gx, gy, gz] = test_points(d, 300, &mut seed);
        let n = gx.len();
        let phi_n: Vec<f32> = (0..n).map(|_| rng(&mut seed)).collect();
        let run = || {
            let (mut hat, mut bounds, mut out) = (vec![0.0; n], vec![[0.0; 2]; n], vec![0.0; n]);
            hat_row(&st, &f, &gx, &gy, &gz, &mut hat, &mut bounds);
            correct_row(&st, &hat_f, &gx, &gy, &gz, &phi_n, &hat, &bounds, &mut out);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (bits(&hat), bounds.iter().map(|b| b.map(f32::to_bits)).collect::<Vec<_>>(), bits(&out))
        };
        let (new, old) = (run(), general_only(run));
        assert_eq!(new.0, old.0, "hat");
        assert_eq!(new.1, old.1, "bounds");
        assert_eq!(new.2, old.2, "corrected");
        // Both paths occur: groups whose clamped bases lie within 8 samples.
        let near = (0..n / LANES)
            .filter(|grp| {
                let q = (0..LANES).map(|l| {
                    let p = grp * LANES + l;
                    st.clamped_cell(Vec3A::new(gx[p], gy[p], gz[p])).0
                });
                q.clone().max().unwrap() - q.min().unwrap() < LANES
            })
            .count();
        assert!(near > 30 && near < n / LANES - 30, "{near} of {} groups near", n / LANES);
        // And both agree with the scalar reference.
        for p in 0..n {
            let (h, b) = hat_one(&st, &f, Vec3A::new(gx[p], gy[p], gz[p]));
            assert_eq!((h.to_bits(), b.map(f32::to_bits)), (new.0[p], new.1[p]), "scalar hat {p}");
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // l indexes three coordinate rows
    fn pair_kernels_with_the_fast_gather_match_the_general_gather_bit_for_bit() {
        if !avx2_present() {
            return;
        }
        let d = Dims::new(23, 8, 6);
        let st = Stencil::new(d);
        let mut seed = 3u64;
        let (a, b) = (field(d, &mut seed), field(d, &mut seed));
        // A ring of R = 4 slots holding grid slabs 2..=5 at slot k & 3, plus
        // the copy of slot 0 (grid slab 4) after slot 3, as the fused pass.
        let (ring, sl) = (4usize, d.slab());
        let ring_of = |f: &[f32]| {
            let slab = |k: usize| f[k * sl..(k + 1) * sl].to_vec();
            [slab(4), slab(5), slab(2), slab(3), slab(4)].concat()
        };
        let (ra, rb) = (ring_of(&a), ring_of(&b));
        let [gx, gy, gz] = test_points(d, 400, &mut seed);
        let groups = gx.len() / LANES;
        let (mut inside, mut fast) = (0, 0);
        for grp in 0..groups {
            let r = grp * LANES..(grp + 1) * LANES;
            let mut g: [[f32; LANES]; 3] = [&gx, &gy, &gz].map(|c| c[r.clone()].try_into().unwrap());
            let run = |g: &[[f32; LANES]; 3], zmask: usize, (ha, hb): (&[f32], &[f32])| {
                let (mut h, mut bnd) = ([[0.0; LANES]; 2], [[[0.0; 2]; LANES]; 2]);
                let [h0, h1] = &mut h;
                let [b0, b1] = &mut bnd;
                let ok1 = pair_hat8(&st, &a, &b, g, h0, h1, b0, b1);
                let n = [&a[..LANES], &b[..LANES]];
                let (mut oa, mut ob) = ([0.0; LANES], [0.0; LANES]);
                let ok2 =
                    pair_correct8(&st, ha, hb, g, n, [&h[0], &h[1]], [&bnd[0], &bnd[1]], [&mut oa, &mut ob], zmask);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                (
                    ok1,
                    ok2,
                    bits(&h.concat()),
                    bnd.concat().concat().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    bits(&oa),
                    bits(&ob),
                )
            };
            let new = run(&g, usize::MAX, (&a, &b));
            assert_eq!(new, general_only(|| run(&g, usize::MAX, (&a, &b))), "group {grp}, whole arrays");
            assert!(new.0 && new.1, "group {grp}: SIMD declined");
            // Zero-ghost cells of the pass-1 points, for the fast-path count.
            let q: Option<Vec<usize>> =
                (0..LANES).map(|l| st.inner_cell(Vec3A::new(g[0][l], g[1][l], g[2][l])).map(|c| c.0)).collect();
            if let Some(q) = q {
                inside += 1;
                fast += usize::from(q.iter().max().unwrap() - q.iter().min().unwrap() < LANES);
                // The pass-1 φ̂ and bounds against the scalar sampler.
                for l in 0..LANES {
                    let (qb, t) = st.inner_cell(Vec3A::new(g[0][l], g[1][l], g[2][l])).unwrap();
                    let (ca, cb) = (st.gather(&a, qb), st.gather(&b, qb));
                    assert_eq!(new.2[l], lerp8a(&ca, t).to_bits(), "group {grp} lane {l}: φ̂ of a");
                    assert_eq!(new.2[LANES + l], lerp8a(&cb, t).to_bits(), "group {grp} lane {l}: φ̂ of b");
                    let (lo, hi) = min_max8(&cb);
                    assert_eq!(new.3[2 * LANES + 2 * l..2 * LANES + 2 * l + 2], [lo.to_bits(), hi.to_bits()]);
                }
            }
            // The ring (zmask = R − 1): heads in the cells of slabs 2..=4 (the ring's).
            for z in &mut g[2] {
                *z = 2.0 + (z.abs() % 3.0).min(2.99);
            }
            let new = run(&g, ring - 1, (&ra, &rb));
            assert_eq!(new, general_only(|| run(&g, ring - 1, (&ra, &rb))), "group {grp}, ring");
            assert_eq!(new, run(&g, usize::MAX, (&a, &b)), "group {grp}: ring and whole array differ");
        }
        assert!(
            inside > 40 && inside < groups - 40 && fast > 20 && fast < inside,
            "{inside} groups inside, {fast} near"
        );
    }

    /// The pair kernels on cells that touch the outside (at and past every
    /// wall, far outside, ±∞, NaN), mixed with inside cells in a group,
    /// against the scalar zero-ghost corners (`sample::corners2_zmask`),
    /// the scalar limiter and the ring layout.
    #[test]
    #[allow(clippy::needless_range_loop)] // l indexes three coordinate rows
    fn pair_kernels_read_zero_ghosts_as_the_scalar_corners() {
        if !avx2_present() {
            return;
        }
        let d = Dims::new(17, 6, 9);
        let st = Stencil::new(d);
        let mut seed = 21u64;
        let (a, b, ha, hb) = (field(d, &mut seed), field(d, &mut seed), field(d, &mut seed), field(d, &mut seed));
        // Rings of R = 4 slots (slab k in slot k & 3, slot 0 copied after slot
        // 3, as the fused pass) of the 9 slabs: the upper one holds slabs
        // 5..=8 (wrapped: slab 8 in slot 0), the lower one slabs 0..=3.
        let (ring, sl) = (4usize, d.slab());
        let ring_of = |f: &[f32], upper: bool| {
            let k0 = if upper { 5 } else { 0 };
            let slab = |slot: usize| (k0..k0 + ring).find(|k| k % ring == slot % ring).unwrap();
            (0..=ring).flat_map(|r| f[slab(r) * sl..(slab(r) + 1) * sl].to_vec()).collect::<Vec<f32>>()
        };
        let n = [d.nx, d.ny, d.nz].map(|v| v as f32);
        let special = [-1.0, -0.5, -1e-7, 0.0, f32::NEG_INFINITY, f32::INFINITY, f32::NAN, -3.0, 1e9];
        let (mut ghost_groups, mut lanes_out, mut low_ring) = (0, 0, 0);
        for grp in 0..600 {
            let mut g = [[0.0f32; LANES]; 3];
            for l in 0..LANES {
                for ax in 0..3 {
                    let r = rng(&mut seed);
                    g[ax][l] = match (grp + l + ax) % 7 {
                        // Near the low and high walls.
                        0 => r * 1.5 - 1.2,
                        1 => n[ax] - 2.0 + r * 1.8,
                        2 => special[(grp * 3 + l * 5 + ax) % special.len()],
                        3 => n[ax] - 1.0 + [0.0, 1e-6, 0.5, 1.0, 1.5][(grp + l) % 5],
                        _ => r * (n[ax] - 1.0),
                    };
                }
                // Ring groups: cells whose inside corners are the ring's
                // slabs (base 5..=8 for the upper ring, −1..=2 for the lower
                // one: the low wall, NaN and −∞ there) or past the top (+∞).
                let z = g[2][l];
                match grp % 4 {
                    1 => g[2][l] = if z.is_nan() { 6.0 } else { z.clamp(5.0, 9.5) },
                    3 if z.is_finite() => g[2][l] = z.clamp(-3.0, 2.99),
                    _ => {}
                }
                low_ring += usize::from(grp % 4 == 3 && (g[2][l] < 0.0 || g[2][l].is_nan()));
            }
            let inner = (0..LANES).all(|l| st.inner_cell(Vec3A::new(g[0][l], g[1][l], g[2][l])).is_some());
            ghost_groups += usize::from(!inner);
            let (mut h, mut bnd) = ([[0.0; LANES]; 2], [[[0.0; 2]; LANES]; 2]);
            {
                let [h0, h1] = &mut h;
                let [b0, b1] = &mut bnd;
                assert!(pair_hat8(&st, &a, &b, &g, h0, h1, b0, b1));
            }
            for l in 0..LANES {
                let p = Vec3A::new(g[0][l], g[1][l], g[2][l]);
                lanes_out += usize::from(st.inner_cell(p).is_none());
                let (ca, cb, t) = sample::corners2_zmask(&a, &b, d, p, usize::MAX);
                assert_eq!(h[0][l].to_bits(), lerp8a(&ca, t).to_bits(), "group {grp} lane {l} at {p}: φ̂ of a");
                assert_eq!(h[1][l].to_bits(), lerp8a(&cb, t).to_bits(), "group {grp} lane {l} at {p}: φ̂ of b");
                let ((alo, ahi), (blo, bhi)) = (min_max8(&ca), min_max8(&cb));
                assert_eq!(bnd[0][l].map(f32::to_bits), [alo.to_bits(), ahi.to_bits()], "group {grp} lane {l}");
                assert_eq!(bnd[1][l].map(f32::to_bits), [blo.to_bits(), bhi.to_bits()], "group {grp} lane {l}");
            }
            // Pass 2 at the same points as heads, on whole arrays and (odd
            // groups) on the ring; some lanes quiet.
            if grp % 3 == 0 {
                bnd[0][grp % LANES] = [0.25; 2];
                bnd[1][grp % LANES] = [0.25; 2];
            }
            let (na, nb) = (&a[grp % 40..grp % 40 + LANES], &b[grp % 40..grp % 40 + LANES]);
            let layouts: &[(usize, Vec<f32>, Vec<f32>)] = match grp % 4 {
                1 | 3 => &[
                    (usize::MAX, ha.clone(), hb.clone()),
                    (ring - 1, ring_of(&ha, grp % 4 == 1), ring_of(&hb, grp % 4 == 1)),
                ],
                _ => &[(usize::MAX, ha.clone(), hb.clone())],
            };
            for (zmask, fa, fb) in layouts {
                let (mut oa, mut ob) = ([0.0; LANES], [0.0; LANES]);
                let hs = [&h[0][..], &h[1][..]];
                assert!(pair_correct8(&st, fa, fb, &g, [na, nb], hs, [&bnd[0], &bnd[1]], [&mut oa, &mut ob], *zmask));
                for l in 0..LANES {
                    let p = Vec3A::new(g[0][l], g[1][l], g[2][l]);
                    let (ca, cb, t) = sample::corners2_zmask(&ha, &hb, d, p, usize::MAX);
                    let ([alo, ahi], [blo, bhi]) = (bnd[0][l], bnd[1][l]);
                    let (ea, eb) = if alo == ahi && blo == bhi {
                        (alo, blo)
                    } else {
                        (
                            selle_limit(na[l], h[0][l], lerp8a(&ca, t), alo, ahi),
                            selle_limit(nb[l], h[1][l], lerp8a(&cb, t), blo, bhi),
                        )
                    };
                    let what = format!("group {grp} lane {l} at {p}, zmask {zmask}");
                    assert_eq!((oa[l].to_bits(), ob[l].to_bits()), (ea.to_bits(), eb.to_bits()), "{what}");
                }
            }
        }
        assert!(ghost_groups > 400 && lanes_out > 1000, "{ghost_groups} groups touch the outside, {lanes_out} lanes");
        assert!(low_ring > 100, "{low_ring} lanes below the lower ring's first slab");
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // l indexes three coordinate rows
    fn row_points8_matches_the_scalar_row_lerp_bit_for_bit() {
        if !avx2_present() {
            return;
        }
        let mut seed = 9u64;
        let (mut simd, mut declined) = (0, 0);
        // Field-to-trace spacing ratios: finer scalars (½), equal, coarser (> 1: wide spans).
        for (h, offset, nx) in [(0.5, 0.5, 20), (1.0, 0.0, 20), (1.0, 0.5, 9), (1.3, 0.5, 20), (0.25, 0.5, 3)] {
            let rl = super::super::trace::RowLerp::new(h, offset, 1.0, nx);
            let stride = nx + LANES;
            let rows: Vec<Vec<f32>> =
                (0..3).map(|_| (0..stride).map(|_| rng(&mut seed) * 2.0 - 1.0).collect()).collect();
            let row = [&rows[0][..], &rows[1][..], &rows[2][..]];
            // Field samples up to past the trace row's end (clamped).
            for i0 in 0..(nx as f32 / h) as usize + 4 {
                for sign in [1.0, -1.0] {
                    let mut g = [[0.0; LANES]; 3];
                    if !row_points8(&rl, row, i0, 3, 5, sign, &mut g) {
                        declined += 1;
                        let (b0, b7) = (rl.base(i0), rl.base(i0 + LANES - 1));
                        assert!((b7 + 1).min(nx - 1) - b0 >= LANES, "declined a span of ≤ 8 at {i0} (h {h})");
                        continue;
                    }
                    simd += 1;
                    for l in 0..LANES {
                        let v = Vec3A::new((i0 + l) as f32, 3.0, 5.0);
                        let d = rl.at_soa(row, i0 + l);
                        let q = if sign < 0.0 { v - d } else { v + d };
                        let got = Vec3A::new(g[0][l], g[1][l], g[2][l]);
                        assert_eq!(
                            got.to_array().map(f32::to_bits),
                            q.to_array().map(f32::to_bits),
                            "{i0} + {l} (h {h})"
                        );
                    }
                }
            }
        }
        assert!(simd > 100 && declined > 4, "{simd} groups by SIMD, {declined} declined");
    }

    #[test]
    fn simd_rows_match_the_scalar_reference_bit_for_bit() {
        let d = Dims::new(13, 7, 5);
        let st = Stencil::new(d);
        let mut seed = 7u64;
        let f: Vec<f32> = field(d, &mut seed);
        let hat_f: Vec<f32> = field(d, &mut seed);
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
