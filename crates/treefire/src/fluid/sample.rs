//! Trilinear samplers of the fire grids, with the two boundary treatments the
//! solver needs:
//! - *zero ghost* for scalars stored as excess over ambient (temperature
//!   T − T_amb, smoke S): a sample outside the box reads 0, i.e. T = T_amb and
//!   S = 0 just outside the outer faces ([P17 §5]);
//! - *clamped* for velocity: positions are clamped into the stored samples,
//!   which extrapolates with zero normal derivative, ∂u/∂n = 0 ([P17 §5]).
//!
//! Coordinates are *grid coordinates*: sample `i` of the array sits at `i`.

use glam::{Vec3, Vec3A};

use super::grid::{fclamp, fmax, fmin, split, Dims};

/// Corner values of the cell around grid coordinate `g` and the fractions.
#[inline(always)]
fn corners<const ZERO: bool>(f: &[f32], d: Dims, g: Vec3) -> ([f32; 8], Vec3) {
    let n = [d.nx as isize, d.ny as isize, d.nz as isize];
    let mut base = [0isize; 3];
    let mut frac = [0f32; 3];
    for a in 0..3 {
        let ga = if ZERO { fclamp(g[a], -1.0, n[a] as f32) } else { fclamp(g[a], 0.0, (n[a] - 1) as f32) };
        let (b, t) = split(ga);
        base[a] = b;
        frac[a] = t;
    }
    let mut c = [0f32; 8];
    let inside =
        base[0] >= 0 && base[1] >= 0 && base[2] >= 0 && base[0] + 1 < n[0] && base[1] + 1 < n[1] && base[2] + 1 < n[2];
    if inside {
        let (sx, sy) = (1usize, d.nx);
        let sz = d.slab();
        let i0 = d.idx(base[0] as usize, base[1] as usize, base[2] as usize);
        // All eight indices are in range: checked by `inside` above.
        let row = &f[i0..i0 + sz + sy + sx + 1];
        c = [row[0], row[sx], row[sy], row[sy + sx], row[sz], row[sz + sx], row[sz + sy], row[sz + sy + sx]];
    } else {
        for (n_c, slot) in c.iter_mut().enumerate() {
            let ii = [base[0] + (n_c & 1) as isize, base[1] + ((n_c >> 1) & 1) as isize, base[2] + (n_c >> 2) as isize];
            let mut ok = true;
            let mut q = [0usize; 3];
            for a in 0..3 {
                let v = if ZERO { ii[a] } else { ii[a].clamp(0, n[a] - 1) };
                ok &= v >= 0 && v < n[a];
                q[a] = v.max(0) as usize;
            }
            *slot = if ok { f[d.idx(q[0], q[1], q[2])] } else { 0.0 };
        }
    }
    (c, Vec3::from(frac))
}

/// Corners of two fields on the same grid around `g`, sharing the index work.
#[inline(always)]
pub fn corners2<const ZERO: bool>(a: &[f32], b: &[f32], d: Dims, g: Vec3) -> ([f32; 8], [f32; 8], Vec3) {
    let (nx, ny, nz) = (d.nx as isize, d.ny as isize, d.nz as isize);
    let c = |v: f32, n: isize| if ZERO { fclamp(v, -1.0, n as f32) } else { fclamp(v, 0.0, (n - 1) as f32) };
    let (i, tx) = split(c(g.x, nx));
    let (j, ty) = split(c(g.y, ny));
    let (k, tz) = split(c(g.z, nz));
    if i >= 0 && j >= 0 && k >= 0 && i + 1 < nx && j + 1 < ny && k + 1 < nz {
        let (sy, sz) = (d.nx, d.slab());
        let q = d.idx(i as usize, j as usize, k as usize);
        let ra = &a[q..q + sz + sy + 2];
        let rb = &b[q..q + sz + sy + 2];
        let o = [0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1];
        (o.map(|x| ra[x]), o.map(|x| rb[x]), Vec3::new(tx, ty, tz))
    } else {
        let (ca, t) = corners::<ZERO>(a, d, g);
        let (cb, _) = corners::<ZERO>(b, d, g);
        (ca, cb, t)
    }
}

/// Zero-ghost corners of two fields around `g` (grid of `d`) read from arrays
/// that hold slab k of the grid at slab `k & zmask` (see `kernels::pair_correct8`;
/// `usize::MAX` for whole arrays): the per-corner path of [`corners`], with
/// the same fractions and values, for cells that touch the outside.
#[inline(always)]
pub(crate) fn corners2_zmask(a: &[f32], b: &[f32], d: Dims, g: Vec3A, zmask: usize) -> ([f32; 8], [f32; 8], Vec3A) {
    let n = [d.nx as isize, d.ny as isize, d.nz as isize];
    let mut base = [0isize; 3];
    let mut frac = [0f32; 3];
    for ax in 0..3 {
        (base[ax], frac[ax]) = split(fclamp(g[ax], -1.0, n[ax] as f32));
    }
    let (mut ca, mut cb) = ([0f32; 8], [0f32; 8]);
    for c in 0..8 {
        let ii = [base[0] + (c & 1) as isize, base[1] + ((c >> 1) & 1) as isize, base[2] + (c >> 2) as isize];
        if (0..3).all(|ax| ii[ax] >= 0 && ii[ax] < n[ax]) {
            let q = ii[0] as usize + d.nx * (ii[1] as usize + d.ny * (ii[2] as usize & zmask));
            (ca[c], cb[c]) = (a[q], b[q]);
        }
    }
    (ca, cb, Vec3A::from(frac))
}

/// Trilinear interpolation of eight corner values (x fastest) at fractions `t`.
#[inline(always)]
pub fn lerp8(c: &[f32; 8], t: Vec3) -> f32 {
    let x00 = c[0] + t.x * (c[1] - c[0]);
    let x10 = c[2] + t.x * (c[3] - c[2]);
    let x01 = c[4] + t.x * (c[5] - c[4]);
    let x11 = c[6] + t.x * (c[7] - c[6]);
    let y0 = x00 + t.y * (x10 - x00);
    let y1 = x01 + t.y * (x11 - x01);
    y0 + t.z * (y1 - y0)
}

/// Minimum and maximum of eight corner values.
#[inline(always)]
pub fn min_max8(c: &[f32; 8]) -> (f32, f32) {
    let mut lo = c[0];
    let mut hi = c[0];
    for &v in &c[1..] {
        lo = fmin(lo, v);
        hi = fmax(hi, v);
    }
    (lo, hi)
}

/// Trilinear sample with zero outside the array.
#[inline(always)]
pub fn sample_zero(f: &[f32], d: Dims, g: Vec3) -> f32 {
    let (c, t) = corners::<true>(f, d, g);
    lerp8(&c, t)
}

/// Trilinear sample with zero outside, plus the min and max of the eight
/// values it interpolated from (the scalar reference of the limiter's
/// corner bounds \[S08\], for tests).
#[cfg(test)]
pub fn sample_zero_minmax(f: &[f32], d: Dims, g: Vec3) -> (f32, f32, f32) {
    let (c, t) = corners::<true>(f, d, g);
    let (lo, hi) = min_max8(&c);
    (lerp8(&c, t), lo, hi)
}

/// Trilinear sample, position clamped into the array (∂/∂n = 0 outside).
#[inline(always)]
pub fn sample_clamped(f: &[f32], d: Dims, g: Vec3) -> f32 {
    let (c, t) = corners::<false>(f, d, g);
    lerp8(&c, t)
}

/// Samples a cell-centred velocity stored as one `Vec3A` per cell (a single
/// 16-byte load per corner, lerps of all three components in one SIMD op),
/// position clamped (∂u/∂n = 0).
#[inline(always)]
pub fn sample_velocity(vel: &[Vec3A], d: Dims, g: Vec3) -> Vec3 {
    let gx = fclamp(g.x, 0.0, (d.nx - 1) as f32);
    let gy = fclamp(g.y, 0.0, (d.ny - 1) as f32);
    let gz = fclamp(g.z, 0.0, (d.nz - 1) as f32);
    let (i, tx) = split(gx);
    let (j, ty) = split(gy);
    let (k, tz) = split(gz);
    let (i, j, k) = (i as usize, j as usize, k as usize);
    let sx = usize::from(i + 1 < d.nx);
    let sy = if j + 1 < d.ny { d.nx } else { 0 };
    let sz = if k + 1 < d.nz { d.slab() } else { 0 };
    let b = d.idx(i, j, k);
    let r = &vel[b..=b + sz + sy + sx];
    let l = |a: Vec3A, c: Vec3A, t: f32| a + (c - a) * t;
    let x00 = l(r[0], r[sx], tx);
    let x10 = l(r[sy], r[sy + sx], tx);
    let x01 = l(r[sz], r[sz + sx], tx);
    let x11 = l(r[sz + sy], r[sz + sy + sx], tx);
    Vec3::from(l(l(x00, x10, ty), l(x01, x11, ty), tz))
}

/// `v` (finite, in `[0, 2³²)`) truncated to an index: one `cvttss2si`.
#[inline(always)]
fn trunc_index(v: f32) -> usize {
    debug_assert!((0.0..4.0e9).contains(&v));
    // SAFETY: callers pass values clamped into [0, n] (NaN is mapped to the
    // lower bound by `fclamp` / `Vec3A::max` first), so `v` is finite and fits.
    unsafe { v.to_int_unchecked::<u32>() as usize }
}

/// The index geometry of trilinear gathers from one array of dims `d`,
/// computed once per pass: the eight corner offsets of a cell and the largest
/// base index per axis. The fast samplers below have no per-corner bounds
/// checks and no per-sample boundary branches for clamped arrays.
#[derive(Debug, Clone, Copy)]
pub struct Stencil {
    d: Dims,
    /// Largest coordinate per axis (n − 1).
    hi: Vec3A,
    /// Largest base index per axis (n − 2, or 0 on an axis with one sample).
    bmax: [usize; 3],
    /// Flat offsets of the corners (x fastest), 0 on an axis with one sample.
    off: [usize; 8],
}

impl Stencil {
    /// The gather geometry of an array of dims `d` (every axis ≥ 1).
    pub fn new(d: Dims) -> Self {
        let n = d.as_array();
        let step = n.map(|v| usize::from(v > 1));
        let (sx, sy, sz) = (step[0], step[1] * d.nx, step[2] * d.slab());
        Self {
            d,
            hi: Vec3A::new(n[0] as f32 - 1.0, n[1] as f32 - 1.0, n[2] as f32 - 1.0),
            bmax: [0, 1, 2].map(|a| n[a] - 1 - step[a]),
            off: [0, sx, sy, sy + sx, sz, sz + sx, sz + sy, sz + sy + sx],
        }
    }

    /// The dims.
    pub fn dims(&self) -> Dims {
        self.d
    }

    /// Largest coordinate and largest base index per axis, and the dims (for
    /// the SIMD kernels of `simd`, which repeat [`Self::clamped_cell`]).
    pub(crate) fn geometry(&self) -> ([f32; 3], [usize; 3], Dims) {
        (self.hi.to_array(), self.bmax, self.d)
    }

    /// Flat offsets of the eight corners (x fastest).
    pub(crate) fn offsets(&self) -> [usize; 8] {
        self.off
    }

    /// Clamped sampling (∂/∂n = 0 outside): base flat index and fractions of
    /// the cell around grid coordinate `g`, which is first clamped into the
    /// array (NaN reads sample 0). The fraction is 1 on the last sample, so no
    /// boundary branch is needed.
    #[inline(always)]
    pub fn clamped_cell(&self, g: Vec3A) -> (usize, Vec3A) {
        let g = g.max(Vec3A::ZERO).min(self.hi);
        let b = [
            trunc_index(g.x).min(self.bmax[0]),
            trunc_index(g.y).min(self.bmax[1]),
            trunc_index(g.z).min(self.bmax[2]),
        ];
        let t = g - Vec3A::new(b[0] as f32, b[1] as f32, b[2] as f32);
        (self.d.idx(b[0], b[1], b[2]), t)
    }

    /// Zero-ghost sampling: base flat index and fractions when the whole cell
    /// around `g` is inside the array, `None` when a corner is a ghost (or `g`
    /// is not finite) — the caller takes the slow path then.
    #[inline(always)]
    pub fn inner_cell(&self, g: Vec3A) -> Option<(usize, Vec3A)> {
        // Clamp to [−1, n] so the truncation of g + 1 is a floor; outside
        // cells then fail the unsigned range test below.
        let g1 = (g + Vec3A::ONE).max(Vec3A::ZERO).min(self.hi + Vec3A::splat(2.0));
        let f = [trunc_index(g1.x), trunc_index(g1.y), trunc_index(g1.z)];
        // Base b = f − 1 must satisfy 0 ≤ b ≤ n − 2 (unsigned wrap catches −1).
        let (d, b) = (self.d, [f[0].wrapping_sub(1), f[1].wrapping_sub(1), f[2].wrapping_sub(1)]);
        if !(b[0] < d.nx - 1 && b[1] < d.ny - 1 && b[2] < d.nz - 1) {
            return None;
        }
        let t = g - Vec3A::new(b[0] as f32, b[1] as f32, b[2] as f32);
        Some((self.d.idx(b[0], b[1], b[2]), t))
    }

    /// The eight values of the cell with base index `q` (from `clamped_cell`
    /// or `inner_cell`), x fastest.
    #[inline(always)]
    pub fn gather<T: Copy>(&self, f: &[T], q: usize) -> [T; 8] {
        let r = &f[q..=q + self.off[7]];
        // SAFETY: every offset is ≤ off[7] (they are sums of non-negative
        // strides of which off[7] is the total), and r.len() = off[7] + 1.
        self.off.map(|o| unsafe { *r.get_unchecked(o) })
    }
}

/// Trilinear value of eight `Vec3A` corners (x fastest) at fractions `t`.
#[inline(always)]
pub fn lerp8v(c: &[Vec3A; 8], t: Vec3A) -> Vec3A {
    let l = |a: Vec3A, b: Vec3A, s: f32| a + (b - a) * s;
    let x00 = l(c[0], c[1], t.x);
    let x10 = l(c[2], c[3], t.x);
    let x01 = l(c[4], c[5], t.x);
    let x11 = l(c[6], c[7], t.x);
    l(l(x00, x10, t.y), l(x01, x11, t.y), t.z)
}

/// Trilinear value of eight corners at fractions `t` (SIMD fractions).
#[inline(always)]
pub fn lerp8a(c: &[f32; 8], t: Vec3A) -> f32 {
    lerp8(c, Vec3::from(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_field_is_reproduced_and_ghost_is_zero() {
        let d = Dims::new(4, 5, 6);
        let f: Vec<f32> = (0..d.len()).map(|n| (n % 4) as f32 + 2.0 * ((n / 4) % 5) as f32).collect();
        let v = sample_zero(&f, d, Vec3::new(1.25, 2.5, 3.0));
        assert!((v - (1.25 + 5.0)).abs() < 1e-5);
        assert_eq!(sample_zero(&f, d, Vec3::new(-1.0, 2.0, 2.0)), 0.0);
        // Clamped: outside reads the boundary value.
        let v = sample_clamped(&f, d, Vec3::new(-3.0, 1.0, 1.0));
        assert!((v - 2.0).abs() < 1e-6);
        let (_, lo, hi) = sample_zero_minmax(&f, d, Vec3::new(0.5, 0.5, 0.5));
        assert_eq!((lo, hi), (0.0, 3.0));
    }
}
