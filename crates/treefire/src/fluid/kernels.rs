//! Row kernels of the advection gathers: the scalar reference of each kernel
//! and its dispatch to the AVX2 intrinsics of `avx2` (eight samples at a
//! time, where `simd::simd_enabled`), otherwise the scalar code of
//! `sample::Stencil` (and, for zero-ghost cells that touch the outside, of
//! `sample::corners2` / `corners2_zmask`).
//!
//! Both paths perform the same IEEE operations in the same order (trilinear
//! lerps as sub, mul, add — no FMA contraction; min/max with the operand order
//! of `grid::fmin`/`fmax`; truncation of clamped non-negative coordinates), so
//! their results are bit-identical (`tests`).
//!
//! A row is given as three coordinate slices (grid coordinates of the array
//! the stencil describes, x, y and z) of equal length; rows of any length are
//! accepted (the last < 8 points take the scalar path). The group kernels
//! (`pair_hat8`, `pair_correct8`, `face_points8`, `row_points8`) return false
//! when they do not apply, and the caller then runs the scalar code; pass 2's
//! [`single_valued8`] has its scalar reference here.

use glam::Vec3A;

use super::grid::fclamp;
use super::sample::{lerp8a, min_max8, Stencil};
use super::simd::{simd_enabled, LANES};
use super::trace::RowLerp;

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(test)]
mod tests;

/// The combination of \[S08\]: MacCormack value, reverted to the
/// semi-Lagrangian one when outside `[lo, hi]`, then clamped.
#[inline(always)]
pub fn selle_limit(phi_n: f32, phi_hat: f32, phi_tilde: f32, lo: f32, hi: f32) -> f32 {
    let mc = phi_hat + 0.5 * (phi_n - phi_tilde);
    let v = if mc < lo || mc > hi { phi_hat } else { mc };
    fclamp(v, lo, hi)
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
/// `advect::faces::face_disp`: `lo`, `hi` are the displacement rows of the cells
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
    rl: &RowLerp,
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
