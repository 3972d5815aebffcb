//! [`AirSampler`] for eight points at a time with AVX2 (runtime detection
//! through `fluid::simd::simd_enabled`; the build stays baseline x86-64).
//!
//! The same IEEE operations in the same order as the scalar path, lane by
//! lane: sub, div, sub for the grid coordinate; `max` then `min` with the
//! operand order of `grid::fmax`/`fmin` (NaN → the bound), truncation of the
//! clamped coordinate + 1; lerps as sub, mul, add (no FMA); |u|² summed x,
//! y, z, then a correctly rounded square root. So every lane equals
//! [`AirSampler::temperature_and_speed`] bit for bit (tested in `air`). Each
//! of the 32 corner values per point (T and the three MAC components) comes
//! from one hardware gather per group of eight; the outermost half cell of
//! the T grid (zero ghost) takes the scalar path per lane, as there.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

use glam::Vec3;

use super::AirSampler;

/// Points per group.
pub(super) const LANES: usize = 8;

/// Whether the index arithmetic of `air` fits 32-bit lanes (grids far below
/// 2³¹ values; always true for the grids `FluidDomain` builds).
pub(super) fn fits(air: &AirSampler) -> bool {
    let lim = (i32::MAX / 4) as usize;
    air.temp.len() < lim && air.vel.iter().all(|v| v.len() < lim)
}

/// One axis of eight points: base indices and fractions.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Axis8 {
    base: __m256i,
    frac: __m256,
}

/// `split_clamped` of eight coordinates already clamped into [−1, 2³⁰].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn split8(g: __m256) -> Axis8 {
    let one = _mm256_set1_ps(1.0);
    let f = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(g, one)), _mm256_set1_epi32(1));
    Axis8 { base: f, frac: _mm256_sub_ps(g, _mm256_cvtepi32_ps(f)) }
}

/// `grid::fclamp(g, lo, hi)` = fmin(fmax(g, lo), hi), lane by lane: `maxps`
/// and `minps` return their second operand when the first is NaN or equal,
/// exactly as `fmax`/`fmin` do.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn clamp8(g: __m256, lo: f32, hi: f32) -> __m256 {
    _mm256_min_ps(_mm256_max_ps(g, _mm256_set1_ps(lo)), _mm256_set1_ps(hi))
}

/// Cell corners and fractions of eight points: flat indices `b` of the
/// first corner, per-lane steps to the next sample along x, y, z (0 past
/// the last), fractions along x, y, z.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Cells8 {
    b: __m256i,
    s: [__m256i; 3],
    t: [__m256; 3],
}

/// `fluid::sample::lerp8` of the corners of `c` in `f` (x fastest), each
/// corner one 8-lane hardware gather, in the order the lerps consume them
/// (fewer live registers than gathering all eight first).
///
/// # Safety
/// Every `c.b + c.s[0] + c.s[1] + c.s[2]` must index `f`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn trilinear8(f: &[f32], c: Cells8) -> __m256 {
    let p = f.as_ptr();
    let g = |i: __m256i| _mm256_i32gather_ps::<4>(p, i);
    let add = |a, b| _mm256_add_epi32(a, b);
    let l = |a: __m256, b: __m256, t: __m256| _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a)));
    let ([sx, sy, sz], [tx, ty, tz]) = (c.s, c.t);
    let (y, z) = (add(c.b, sy), add(c.b, sz));
    let yz = add(y, sz);
    let x00 = l(g(c.b), g(add(c.b, sx)), tx);
    let x10 = l(g(y), g(add(y, sx)), tx);
    let y0 = l(x00, x10, ty);
    let x01 = l(g(z), g(add(z, sx)), tx);
    let x11 = l(g(yz), g(add(yz, sx)), tx);
    let y1 = l(x01, x11, ty);
    l(y0, y1, tz)
}

/// Flat index `i + nx·(j + ny·k)` per lane.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn idx8(i: __m256i, j: __m256i, k: __m256i, nx: usize, ny: usize) -> __m256i {
    let (nx, ny) = (_mm256_set1_epi32(nx as i32), _mm256_set1_epi32(ny as i32));
    _mm256_add_epi32(i, _mm256_mullo_epi32(nx, _mm256_add_epi32(j, _mm256_mullo_epi32(ny, k))))
}

/// `step` where `base + 1 < n` (another sample follows along the axis), else 0.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn step8(base: __m256i, n: usize, step: usize) -> __m256i {
    let more = _mm256_cmpgt_epi32(_mm256_set1_epi32(n as i32 - 1), base);
    _mm256_and_si256(more, _mm256_set1_epi32(step as i32))
}

/// The trilinear value of MAC component `f` (dims `n` + 1 along its own
/// axis) at axes `x`, `y`, `z` (clamped gathers, `clamped_corners`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn component8(f: &[f32], n: [usize; 3], x: Axis8, y: Axis8, z: Axis8) -> __m256 {
    let [nx, ny, nz] = n;
    let s = [step8(x.base, nx, 1), step8(y.base, ny, nx), step8(z.base, nz, nx * ny)];
    trilinear8(f, Cells8 { b: idx8(x.base, y.base, z.base, nx, ny), s, t: [x.frac, y.frac, z.frac] })
}

/// Fills `t_out[i]`, `speed_out[i]` for `positions[i]` in groups of eight;
/// returns how many points it did (a multiple of [`LANES`]; the caller does
/// the rest with the scalar path).
///
/// # Safety
/// The CPU must have AVX2 and [`fits`]`(air)` must hold.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn sample_groups(
    air: &AirSampler,
    positions: &[Vec3],
    t_out: &mut [f32],
    speed_out: &mut [f32],
) -> usize {
    let n = positions.len().min(t_out.len()).min(speed_out.len()) / LANES * LANES;
    let s = air.scalar;
    let c = air.cells;
    let [hx, hy, hz] = air.scalar_n;
    let ([cx, cy, cz], [fx, fy, fz]) = (air.centred_hi, air.face_hi);
    let ones = _mm256_set1_epi32(1);
    let lim = [s.nx, s.ny, s.nz].map(|n| _mm256_set1_epi32(n as i32 - 1));
    let (half, zero) = (_mm256_set1_ps(0.5), _mm256_setzero_ps());
    let (sdx, dx, amb) = (_mm256_set1_ps(air.scalar_dx), _mm256_set1_ps(air.dx), _mm256_set1_ps(air.ambient));
    for g0 in (0..n).step_by(LANES) {
        let p = &positions[g0..g0 + LANES];
        let coord = |a: usize, o: f32| {
            let v: [f32; LANES] = std::array::from_fn(|l| p[l][a]);
            _mm256_sub_ps(_mm256_loadu_ps(v.as_ptr()), _mm256_set1_ps(o))
        };
        let q = [coord(0, air.origin.x), coord(1, air.origin.y), coord(2, air.origin.z)];
        let size = air.size.to_array();
        let mut inside = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
        for (a, &qa) in q.iter().enumerate() {
            let ge = _mm256_cmp_ps::<_CMP_GE_OQ>(qa, zero);
            let lt = _mm256_cmp_ps::<_CMP_LT_OQ>(qa, _mm256_set1_ps(size[a]));
            inside = _mm256_and_ps(inside, _mm256_and_ps(ge, lt));
        }
        // Temperature: zero-ghost cell, the edge lanes to the scalar path.
        let gt = |a: usize| _mm256_sub_ps(_mm256_div_ps(q[a], sdx), half);
        let (ti, tj, tk) =
            (split8(clamp8(gt(0), -1.0, hx)), split8(clamp8(gt(1), -1.0, hy)), split8(clamp8(gt(2), -1.0, hz)));
        let mut edge = _mm256_setzero_si256();
        for (a, b) in [ti.base, tj.base, tk.base].into_iter().enumerate() {
            let below = _mm256_cmpgt_epi32(_mm256_setzero_si256(), b);
            let above = _mm256_cmpgt_epi32(_mm256_add_epi32(b, ones), lim[a]);
            edge = _mm256_or_si256(edge, _mm256_or_si256(below, above));
        }
        let inside_i = _mm256_castps_si256(inside);
        // Lanes that gather: inside and not on the edge; the others read cell 0.
        let ok = _mm256_andnot_si256(edge, inside_i);
        let tb = _mm256_and_si256(ok, idx8(ti.base, tj.base, tk.base, s.nx, s.ny));
        let steps = [ones, _mm256_set1_epi32(s.nx as i32), _mm256_set1_epi32(s.slab() as i32)];
        let t = trilinear8(air.temp, Cells8 { b: tb, s: steps, t: [ti.frac, tj.frac, tk.frac] });
        let t = _mm256_add_ps(amb, t);
        // Velocity: clamped MAC gathers, valid for any lane.
        let gv = |a: usize| _mm256_sub_ps(_mm256_div_ps(q[a], dx), half);
        let (gx, gy, gz) = (gv(0), gv(1), gv(2));
        let axis = |g: __m256, hi: f32| split8(clamp8(g, 0.0, hi));
        let (ax, ay, az) = (axis(gx, cx), axis(gy, cy), axis(gz, cz));
        let (bx, by, bz) =
            (axis(_mm256_add_ps(gx, half), fx), axis(_mm256_add_ps(gy, half), fy), axis(_mm256_add_ps(gz, half), fz));
        let (nx, ny, nz) = (c.nx, c.ny, c.nz);
        let u = component8(air.vel[0], [nx + 1, ny, nz], bx, ay, az);
        let v = component8(air.vel[1], [nx, ny + 1, nz], ax, by, az);
        let w = component8(air.vel[2], [nx, ny, nz + 1], ax, ay, bz);
        let uu = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(u, u), _mm256_mul_ps(v, v)), _mm256_mul_ps(w, w));
        let speed = _mm256_and_ps(inside, _mm256_sqrt_ps(uu));
        let t = _mm256_blendv_ps(amb, t, inside);
        _mm256_storeu_ps(t_out[g0..g0 + LANES].as_mut_ptr(), t);
        _mm256_storeu_ps(speed_out[g0..g0 + LANES].as_mut_ptr(), speed);
        let mut edge_lanes = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_and_si256(edge, inside_i))) as u32;
        while edge_lanes != 0 {
            let l = edge_lanes.trailing_zeros() as usize;
            t_out[g0 + l] = air.edge_temperature(p[l]);
            edge_lanes &= edge_lanes - 1;
        }
    }
    n
}
