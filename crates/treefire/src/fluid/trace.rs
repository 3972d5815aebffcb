//! The RK2 (midpoint) characteristic traces of the advection ([P17 §5]).
//!
//! Every pass traces from its own sample positions, but all passes trace
//! through the same cell-centred velocity u (velocity resolution). Instead of
//! three trilinear velocity samples per traced point (u(x), then u at the
//! backward and at the forward midpoint), the RK2 displacements are computed
//! once per pass at the velocity-cell centres c,
//!
//! d_b(c) = dt·u(c − ½dt·u(c)),   d_f(c) = dt·u(c + ½dt·u(c)),
//!
//! and a point x between the centres is traced with the trilinear
//! interpolation of d_b and d_f: foot x − d_b(x), head x + d_f(x).
//!
//! Departure from the textbook RK2 trace: the displacement field is
//! interpolated instead of being re-evaluated at x. Both are second order: the
//! difference is the trilinear interpolation error of the smooth field
//! dt·u(· ∓ ½dt·u), O(dt·dx²·|∇²u|) — the same order as the interpolation
//! error of u itself, which the exact RK2 trace already makes. It is exact for
//! uniform and for linear velocity fields, at the velocity-cell centres, and
//! on MAC faces it is the mean of the two cells beside the face (the trilinear
//! value there). It cuts the trace cost from ~3 gathers per traced point to
//! ~1 gather per velocity cell, shared by the three MAC components (0.8 M
//! faces) or by the 8 scalar cells of each velocity cell.

use glam::{Vec3, Vec3A};
use rayon::prelude::*;

use super::grid::Dims;
use super::sample::{lerp8v, sample_velocity, Stencil};
use super::simd::simd_enabled;

#[cfg(target_arch = "x86_64")]
mod avx2;

/// Cell-centred velocity and its grid, as the backtrace samples it.
#[derive(Clone, Copy)]
pub struct TraceVelocity<'a> {
    /// Cell-centred velocity (SIMD-aligned, one 16-byte load per corner), m s⁻¹.
    pub vel: &'a [Vec3A],
    /// Its dims.
    pub dims: Dims,
    /// Its cell size, m.
    pub dx: f32,
    /// 1 / dx (multiplications instead of divisions in the hot loops).
    pub inv_dx: f32,
}

impl<'a> TraceVelocity<'a> {
    /// A sampler of the cell-centred velocity `vel` on `dims` cells of size `dx`.
    pub fn new(vel: &'a [Vec3A], dims: Dims, dx: f32) -> Self {
        Self { vel, dims, dx, inv_dx: 1.0 / dx }
    }
    /// Velocity at `x` (m, relative to the domain origin), clamped outside.
    #[inline(always)]
    pub fn at(&self, x: Vec3) -> Vec3 {
        sample_velocity(self.vel, self.dims, x * self.inv_dx - Vec3::splat(0.5))
    }
    /// RK2 (midpoint) trace from `x` over `dt` (negative `dt` traces backward:
    /// the foot of the characteristic is `trace(x, dt)` with dt > 0 going back).
    #[inline(always)]
    pub fn trace(&self, x: Vec3, dt: f32) -> Vec3 {
        let v1 = self.at(x);
        let v2 = self.at(x - 0.5 * dt * v1);
        x - dt * v2
    }
    /// Both RK2 traces from `x`, sharing the first stage v(x): (foot over −dt, head over +dt).
    #[inline(always)]
    pub fn traces(&self, x: Vec3, dt: f32) -> (Vec3, Vec3) {
        let v1 = self.at(x);
        let back = x - dt * self.at(x - 0.5 * dt * v1);
        let fwd = x + dt * self.at(x + 0.5 * dt * v1);
        (back, fwd)
    }
}

/// Fills `back` and `fwd` (one value per cell of `tv.dims`) with the RK2
/// displacements d_b, d_f of the module doc, in cells of the trace grid
/// (multiply by `tv.dx` for metres).
pub fn rk2_displacements(tv: TraceVelocity, dt: f32, back: &mut [Vec3A], fwd: &mut [Vec3A]) {
    rk2_displacements_rows(tv, dt, back, fwd, None)
}

/// [`rk2_displacements`] for the trace rows (j, k) with `need[j + ny·k] != 0`
/// only (all rows when `need` is `None`); other rows are left as they are.
///
/// Runs the AVX2 kernel of `avx2` where [`simd_enabled`], else the scalar
/// reference; both give bit-identical values.
pub fn rk2_displacements_rows(tv: TraceVelocity, dt: f32, back: &mut [Vec3A], fwd: &mut [Vec3A], need: Option<&[u8]>) {
    rows_with(tv, dt, back, fwd, need, true)
}

/// [`rk2_displacements_rows`], with the AVX2 kernel allowed (`simd`) or not.
fn rows_with(tv: TraceVelocity, dt: f32, back: &mut [Vec3A], fwd: &mut [Vec3A], need: Option<&[u8]>, simd: bool) {
    let d = tv.dims;
    let (n, sl) = (d.len(), d.slab());
    let s = dt * tv.inv_dx;
    let st = Stencil::new(d);
    back[..n].par_chunks_mut(sl).zip(fwd[..n].par_chunks_mut(sl)).enumerate().for_each(|(k, (bs, fs))| {
        let need_k = need.map(|m| &m[d.ny * k..d.ny * (k + 1)]);
        if !(simd && slab_avx2(&st, tv.vel, s, k, need_k, bs, fs)) {
            slab_scalar(&st, tv.vel, s, k, need_k, bs, fs);
        }
    });
}

/// The dispatch of the RK2 kernel: fills the rows of slab `k` (`need_k[j] != 0`,
/// all when `None`) of `bs`, `fs` (the slab's cells) with the RK2
/// displacements of [`slab_scalar`], with `avx2::slab`. Returns false (nothing written) when AVX2 is off or the
/// indices do not fit 32-bit lanes; the caller then runs the scalar slab.
#[allow(clippy::too_many_arguments)]
fn slab_avx2(
    st: &Stencil,
    vel: &[Vec3A],
    s: f32,
    k: usize,
    need_k: Option<&[u8]>,
    bs: &mut [Vec3A],
    fs: &mut [Vec3A],
) -> bool {
    let d = st.dims();
    let sl = d.slab();
    let fits = d.len() < i32::MAX as usize / 2 && vel.len() >= d.len();
    if !fits || k >= d.nz || bs.len() < sl || fs.len() < sl || need_k.is_some_and(|m| m.len() < d.ny) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() {
        // SAFETY: AVX2 is present (`simd_enabled`); `vel` covers the stencil's
        // array and the slab slices hold a slab (checked above).
        unsafe { avx2::slab(st, vel, s, k, need_k, bs, fs) };
        return true;
    }
    false
}

/// The scalar reference of the RK2 displacements of slab `k` (cells `bs`,
/// `fs`), rows `j` with `need_k[j] != 0` (all when `None`), `s = dt / dx`.
fn slab_scalar(
    st: &Stencil,
    vel: &[Vec3A],
    s: f32,
    k: usize,
    need_k: Option<&[u8]>,
    bs: &mut [Vec3A],
    fs: &mut [Vec3A],
) {
    let d = st.dims();
    let at = |g: Vec3A| {
        let (q, t) = st.clamped_cell(g);
        lerp8v(&st.gather(vel, q), t)
    };
    let vk = &vel[k * d.slab()..(k + 1) * d.slab()];
    for j in 0..d.ny {
        if need_k.is_some_and(|m| m[j] == 0) {
            continue;
        }
        let row = j * d.nx;
        for i in 0..d.nx {
            let half = (0.5 * s) * vk[row + i];
            let g = Vec3A::new(i as f32, j as f32, k as f32);
            bs[row + i] = s * at(g - half);
            fs[row + i] = s * at(g + half);
        }
    }
}

/// Clamped linear interpolation position along one axis: base, fraction.
#[inline(always)]
pub(crate) fn axis_lerp(g: f32, n: usize) -> (usize, f32) {
    let g = super::grid::fclamp(g, 0.0, (n - 1) as f32);
    let b = (g as usize).min(n.saturating_sub(2));
    (b, g - b as f32)
}

/// Row (j, k) of a field of `fd` samples at `x = (index + offset)·h`, traced
/// through a displacement field `disp` on the trace grid `td` (cells of size
/// `dx`): writes into `out[..td.nx]` the yz-interpolated displacement row,
/// scaled by `scale` (trace cells → field cells). The scalar reference of
/// [`blend_row_soa`] (tests), which the advection uses.
#[cfg(test)]
fn blend_row(disp: &[Vec3A], td: Dims, gy: f32, gz: f32, scale: f32, out: &mut [Vec3A]) {
    let (j0, ty) = axis_lerp(gy, td.ny);
    let (k0, tz) = axis_lerp(gz, td.nz);
    let j1 = (j0 + 1).min(td.ny - 1);
    let k1 = (k0 + 1).min(td.nz - 1);
    let r = |j: usize, k: usize| &disp[td.idx(0, j, k)..td.idx(0, j, k) + td.nx];
    let (r00, r10, r01, r11) = (r(j0, k0), r(j1, k0), r(j0, k1), r(j1, k1));
    let w = [(1.0 - ty) * (1.0 - tz), ty * (1.0 - tz), (1.0 - ty) * tz, ty * tz].map(|v| v * scale);
    for (i, o) in out[..td.nx].iter_mut().enumerate() {
        *o = w[0] * r00[i] + w[1] * r10[i] + w[2] * r01[i] + w[3] * r11[i];
    }
}

/// [`blend_row`] into component rows `out[0..3]` (x, y, z; each ≥ `td.nx`
/// long): the same arithmetic, stored one component per row (for the SIMD
/// interpolation of `kernels::row_points8`).
#[inline(always)]
pub(crate) fn blend_row_soa(disp: &[Vec3A], td: Dims, gy: f32, gz: f32, scale: f32, out: [&mut [f32]; 3]) {
    let (j0, ty) = axis_lerp(gy, td.ny);
    let (k0, tz) = axis_lerp(gz, td.nz);
    let j1 = (j0 + 1).min(td.ny - 1);
    let k1 = (k0 + 1).min(td.nz - 1);
    let r = |j: usize, k: usize| &disp[td.idx(0, j, k)..td.idx(0, j, k) + td.nx];
    let (r00, r10, r01, r11) = (r(j0, k0), r(j1, k0), r(j0, k1), r(j1, k1));
    let w = [(1.0 - ty) * (1.0 - tz), ty * (1.0 - tz), (1.0 - ty) * tz, ty * tz].map(|v| v * scale);
    let [ox, oy, oz] = out;
    // Eight cells at a time where AVX2 is present (the same values).
    if blend_soa([r00, r10, r01, r11], w, td.nx, [&mut *ox, &mut *oy, &mut *oz]) {
        return;
    }
    for i in 0..td.nx {
        let v = w[0] * r00[i] + w[1] * r10[i] + w[2] * r01[i] + w[3] * r11[i];
        (ox[i], oy[i], oz[i]) = (v.x, v.y, v.z);
    }
}

/// `out[c][i] = (((w0·r0[i] + w1·r1[i]) + w2·r2[i]) + w3·r3[i]).c` for the
/// first `n` cells of four displacement rows, one component per output row
/// ([`blend_row_soa`]): the same IEEE operations per value as its
/// scalar loop (glam's `f32 × Vec3A` then `+`, no fused multiply-add), eight
/// cells per step with the AoS → SoA transpose done in registers. Returns
/// false (nothing written) when SIMD is off.
#[inline(always)]
fn blend_soa(rows: [&[Vec3A]; 4], w: [f32; 4], n: usize, out: [&mut [f32]; 3]) -> bool {
    assert!(rows.iter().all(|r| r.len() >= n) && out.iter().all(|o| o.len() >= n));
    #[cfg(target_arch = "x86_64")]
    if simd_enabled() {
        // SAFETY: AVX2 is present (checked); every row holds ≥ n values
        // (asserted) of glam's 16-byte SSE2 `Vec3A` (`simd` module doc).
        unsafe { avx2::blend_soa(rows, w, n, out) };
        return true;
    }
    let _ = (rows, w, n, out);
    false
}

/// The x interpolation of a blended row: trace-grid x of field sample i is
/// `i·a + b`.
#[derive(Clone, Copy)]
pub(crate) struct RowLerp {
    a: f32,
    b: f32,
    hi: f32,
    bmax: usize,
}

impl RowLerp {
    /// Field samples at `(i + offset)·h` on a trace grid of `nx` cells of size `dx`.
    pub(crate) fn new(h: f32, offset: f32, dx: f32, nx: usize) -> Self {
        Self { a: h / dx, b: offset * h / dx - 0.5, hi: (nx - 1) as f32, bmax: nx.saturating_sub(2) }
    }
    /// (a, b, largest coordinate, largest base index) for the SIMD kernels.
    pub(crate) fn params(&self) -> (f32, f32, f32, usize) {
        (self.a, self.b, self.hi, self.bmax)
    }
    /// Interpolated value at field sample `i` of a row blended by
    /// [`blend_row_soa`] into `row` (x, y, z component rows of `hi + 1`
    /// values or more): the lerp between the two trace values around it.
    #[inline(always)]
    pub(crate) fn at_soa(&self, row: [&[f32]; 3], i: usize) -> Vec3A {
        let g = super::grid::fclamp(i as f32 * self.a + self.b, 0.0, self.hi);
        let b = (g as usize).min(self.bmax);
        let t = g - b as f32;
        let r = (b + 1).min(self.hi as usize);
        let (l, r) = (Vec3A::new(row[0][b], row[1][b], row[2][b]), Vec3A::new(row[0][r], row[1][r], row[2][r]));
        l + t * (r - l)
    }
    /// Base index of field sample `i` (as [`Self::at_soa`]).
    #[inline(always)]
    pub(crate) fn base(&self, i: usize) -> usize {
        let g = super::grid::fclamp(i as f32 * self.a + self.b, 0.0, self.hi);
        (g as usize).min(self.bmax)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simd_blend_matches_the_scalar_rows() {
        // Rows of 1..=21 cells (full groups of eight and tails), values
        // spanning magnitudes, signed zeros, ±∞ and NaN, weights at and
        // between the row lines.
        let mut seed = 0x1234_5677u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        let specials = [0.0f32, -0.0, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 1e-40, -3.5e7];
        for nx in 1..=21 {
            let td = Dims::new(nx, 3, 2);
            let disp: Vec<Vec3A> = (0..td.len())
                .map(|_| {
                    let mut v = [0.0f32; 3];
                    for c in &mut v {
                        let r = rnd();
                        *c = if r % 11 == 0 {
                            specials[(r as usize / 11) % specials.len()]
                        } else {
                            (r as f32 / u32::MAX as f32 - 0.5) * 7.0
                        };
                    }
                    Vec3A::from_array(v)
                })
                .collect();
            for (gy, gz, scale) in
                [(0.0, 0.0, 1.0), (0.3, 0.7, 2.0), (1.0, 1.0, 0.5), (1.6, 0.25, 1.7), (-1.0, 5.0, 3.0)]
            {
                let mut aos = vec![Vec3A::ZERO; nx];
                blend_row(&disp, td, gy, gz, scale, &mut aos);
                let mut soa = vec![f32::NAN; 3 * nx];
                let (x, yz) = soa.split_at_mut(nx);
                let (y, z) = yz.split_at_mut(nx);
                blend_row_soa(&disp, td, gy, gz, scale, [x, y, z]);
                for (i, v) in aos.iter().enumerate() {
                    for c in 0..3 {
                        // Bit for bit; NaN as NaN (its sign and payload are not
                        // specified: the compiler may swap the operands of + and ×).
                        let (s, r) = (soa[c * nx + i], v[c]);
                        assert!(
                            s.to_bits() == r.to_bits() || (s.is_nan() && r.is_nan()),
                            "nx {nx}, cell {i}, component {c}, at ({gy}, {gz}): {s} vs {r}"
                        );
                    }
                }
            }
        }
    }

    /// Largest distance, in cells, between the foot from the interpolated
    /// displacement and the per-point RK2 foot, over off-centre points of an
    /// n³ grid of a smooth non-uniform flow.
    fn max_foot_error(n: usize) -> f32 {
        let d = Dims::new(n, n, n);
        let dx = 1.0 / n as f32;
        let tau = std::f32::consts::TAU;
        let vel: Vec<Vec3A> = (0..d.len())
            .map(|q| {
                let p = (Vec3::new((q % n) as f32, ((q / n) % n) as f32, (q / (n * n)) as f32) + 0.5) * dx;
                0.5 * Vec3A::new((tau * p.y).sin(), (tau * p.z).sin(), (tau * p.x).sin())
            })
            .collect();
        let tv = TraceVelocity::new(&vel, d, dx);
        let dt = 0.5 * dx / 0.5;
        let (mut back, mut fwd) = (vec![Vec3A::ZERO; d.len()], vec![Vec3A::ZERO; d.len()]);
        rk2_displacements(tv, dt, &mut back, &mut fwd);
        let st = Stencil::new(d);
        let mut worst = 0.0f32;
        for k in n / 4..3 * n / 4 {
            for j in n / 4..3 * n / 4 {
                for i in n / 4..3 * n / 4 {
                    let g = Vec3A::new(i as f32 + 0.25, j as f32 + 0.5, k as f32 + 0.75);
                    let x = Vec3::from((g + 0.5) * dx);
                    let exact = tv.trace(x, dt);
                    let (q, t) = st.clamped_cell(g);
                    let interp = x - Vec3::from(lerp8v(&st.gather(&back, q), t) * dx);
                    worst = worst.max((exact - interp).length() / dx);
                }
            }
        }
        worst
    }

    #[test]
    fn interpolated_displacement_matches_per_point_rk2_at_second_order() {
        let (e16, e32) = (max_foot_error(16), max_foot_error(32));
        println!("foot difference, cells: n=16 {e16:.2e}, n=32 {e32:.2e}");
        assert!(e16 < 0.05, "n=16: {e16} cells");
        // Half a cell of motion per step at both sizes: the difference in cells
        // falls like dx² (ratio ≈ 4).
        assert!(e16 / e32 > 3.0, "ratio {}", e16 / e32);
    }

    #[test]
    fn uniform_flow_displacement_is_exact() {
        let d = Dims::new(6, 5, 4);
        let u = Vec3A::new(0.3, -0.2, 0.1);
        let vel = vec![u; d.len()];
        let tv = TraceVelocity::new(&vel, d, 0.1);
        let (mut back, mut fwd) = (vec![Vec3A::ZERO; d.len()], vec![Vec3A::ZERO; d.len()]);
        rk2_displacements(tv, 0.2, &mut back, &mut fwd);
        for (b, f) in back.iter().zip(&fwd) {
            assert!((*b - u * 2.0).abs().max_element() < 1e-6 && (*f - u * 2.0).abs().max_element() < 1e-6);
        }
    }

    /// A deterministic pseudo-random value in [−1, 1) (64-bit LCG).
    fn rand(state: &mut u64) -> f32 {
        *state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (*state >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }

    /// The x, y, z bits of a `Vec3A` (the padding lane is no part of the value).
    fn bits(v: Vec3A) -> [u32; 3] {
        v.to_array().map(f32::to_bits)
    }

    /// The AVX2 kernel against the scalar reference, bit for bit: random
    /// velocities of up to `cfl` cells per step (midpoints far outside the
    /// grid), odd dims and axes of one cell, every `need` pattern (all rows,
    /// none, random rows); rows not needed keep their previous values.
    #[test]
    fn simd_displacements_are_bit_identical_to_the_scalar_reference() {
        if !simd_enabled() {
            println!("no AVX2 on this CPU (or TREEFIRE_NO_SIMD): both runs take the scalar path");
        }
        let mut state = 0x5eed_u64;
        for (dims, cfl) in
            [((13, 7, 9), 6.0), ((17, 1, 5), 3.0), ((1, 9, 4), 2.5), ((64, 33, 3), 12.0), ((130, 3, 2), 8.0)]
        {
            let d = Dims::new(dims.0, dims.1, dims.2);
            let dx = 0.07;
            let mut vel: Vec<Vec3A> =
                (0..d.len()).map(|_| Vec3A::new(rand(&mut state), rand(&mut state), rand(&mut state))).collect();
            // A few special values: zero velocity, exact cell-boundary hits.
            vel[0] = Vec3A::ZERO;
            vel[d.len() / 2] = Vec3A::new(1.0, -1.0, 0.5);
            let dt = cfl * dx;
            let tv = TraceVelocity::new(&vel, d, dx);
            let rows = d.ny * d.nz;
            let patterns: [Option<Vec<u8>>; 3] =
                [None, Some(vec![0; rows]), Some((0..rows).map(|_| u8::from(rand(&mut state) > 0.0)).collect())];
            for need in &patterns {
                let fill = Vec3A::new(7.0, -7.0, 3.5);
                let mut out = [(); 4].map(|_| vec![fill; d.len()]);
                let [b0, f0, b1, f1] = &mut out;
                rows_with(tv, dt, b0, f0, need.as_deref(), false);
                rows_with(tv, dt, b1, f1, need.as_deref(), true);
                for q in 0..d.len() {
                    let (i, j, k) = (q % d.nx, (q / d.nx) % d.ny, q / d.slab());
                    let at = format!("dims {dims:?}, cell ({i}, {j}, {k}), need {:?}", need.as_ref().map(|m| m.len()));
                    assert_eq!(bits(b0[q]), bits(b1[q]), "back, {at}: {} vs {}", b0[q], b1[q]);
                    assert_eq!(bits(f0[q]), bits(f1[q]), "fwd, {at}: {} vs {}", f0[q], f1[q]);
                    let needed = need.as_ref().is_none_or(|m| m[j + d.ny * k] != 0);
                    assert_eq!(b0[q] == fill && f0[q] == fill, !needed, "{at}: rows not needed are left as they are");
                }
            }
        }
    }
}
