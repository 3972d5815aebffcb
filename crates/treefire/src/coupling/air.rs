//! Air at the tree: the T_a of [P17 Eq. 12], and the air speed that blows
//! flames off (`combustion::blow_off`), sampled trilinearly from the fire
//! grid at each surface element's and leaf's current position.
//!
//! [`AirSampler`] reads the fire grid once per frame and samples T and the
//! velocity of a point in one go: the domain test and the offset from the
//! origin are shared, the three MAC components share their six fractions
//! (one staggered and one centred per axis), and the velocity corners are
//! gathered without bounds branches. Its results equal
//! [`FluidSolver::sample_temperature`] and [`FluidSolver::sample_velocity`]
//! bit for bit (same operations in the same order; tested below).

use glam::Vec3;
use rayon::prelude::*;

use crate::fluid::grid::{fclamp, Dims};
use crate::fluid::sample::lerp8;
use crate::fluid::FluidSolver;

mod avx2;

/// Points per rayon task of the sampling pass.
const GRAIN: usize = 2048;

/// One axis of a trilinear gather: the base index and the fraction.
#[derive(Debug, Clone, Copy)]
struct Axis {
    base: usize,
    frac: f32,
}

/// `fluid::grid::split` (base ⌊g⌋ and fraction g − ⌊g⌋) of a coordinate
/// already clamped into [−1, 2³⁰], with one truncation instead of a
/// saturating cast: the same base and fraction.
#[inline(always)]
fn split_clamped(g: f32) -> (i32, f32) {
    debug_assert!((-1.0..=(1u32 << 30) as f32).contains(&g));
    // SAFETY: callers clamp g into [−1, n] with `fclamp` (which maps NaN to
    // the lower bound) and grid sizes n are far below 2³⁰, so g + 1 is finite
    // and in [0, 2³¹).
    let f = unsafe { (g + 1.0).to_int_unchecked::<i32>() } - 1;
    (f, g - f as f32)
}

/// Base and fraction of a clamped coordinate `g` on an axis whose last
/// sample is at `hi` (`fluid::sample::sample_clamped`'s rule: g clamped into
/// [0, hi]).
#[inline(always)]
fn clamped_axis(g: f32, hi: f32) -> Axis {
    let (b, t) = split_clamped(fclamp(g, 0.0, hi));
    Axis { base: b as usize, frac: t }
}

/// The eight corners of the cell at flat index `b` of `f`, x fastest, for
/// steps `sx`, `sy`, `sz` to the next sample along x, y, z (0 where the
/// cell is the last one along that axis). One bounds check for all eight.
#[inline(always)]
fn gather8(f: &[f32], b: usize, sx: usize, sy: usize, sz: usize) -> [f32; 8] {
    let r = &f[b..=b + sz + sy + sx];
    let o = [0, sx, sy, sy + sx, sz, sz + sx, sz + sy, sz + sy + sx];
    // SAFETY: every offset is a sum of a subset of sx, sy, sz, so at most
    // sx + sy + sz = r.len() − 1.
    o.map(|o| unsafe { *r.get_unchecked(o) })
}

/// The eight corner values of a clamped gather from `f` (dims `d`) around
/// the cell of axes `x`, `y`, `z`: a corner past the last sample reads the
/// last sample, as `fluid::sample::sample_clamped` does, without a branch.
#[inline(always)]
fn clamped_corners(f: &[f32], d: Dims, x: Axis, y: Axis, z: Axis) -> [f32; 8] {
    let sx = usize::from(x.base + 1 < d.nx);
    let sy = if y.base + 1 < d.ny { d.nx } else { 0 };
    let sz = if z.base + 1 < d.nz { d.slab() } else { 0 };
    gather8(f, d.idx(x.base, y.base, z.base), sx, sy, sz)
}

/// The fire grid as the tree's air sampling sees it, read once per frame.
#[derive(Debug, Clone, Copy)]
pub struct AirSampler<'a> {
    fluid: &'a FluidSolver,
    temp: &'a [f32],
    vel: [&'a [f32]; 3],
    origin: Vec3,
    size: Vec3,
    dx: f32,
    scalar_dx: f32,
    scalar: Dims,
    /// Scalar cells per axis as f32 (the zero-ghost clamp bound).
    scalar_n: [f32; 3],
    cells: Dims,
    /// Velocity cells per axis minus one, as f32 (last centred sample).
    centred_hi: [f32; 3],
    /// Velocity cells per axis as f32 (last face sample).
    face_hi: [f32; 3],
    ambient: f32,
}

impl<'a> AirSampler<'a> {
    /// The sampler of `fluid`'s current temperature and velocity.
    pub fn new(fluid: &'a FluidSolver) -> Self {
        let d = fluid.domain();
        let v = fluid.velocity();
        let (s, n) = (d.scalar_dims().as_array(), d.dims.as_array());
        AirSampler {
            fluid,
            temp: fluid.temperature_excess(),
            vel: [&v.u, &v.v, &v.w],
            origin: d.origin,
            size: d.size(),
            dx: d.dx,
            scalar_dx: d.scalar_dx(),
            scalar: d.scalar_dims(),
            scalar_n: s.map(|n| n as f32),
            cells: d.dims,
            centred_hi: n.map(|n| (n - 1) as f32),
            face_hi: n.map(|n| n as f32),
            ambient: fluid.ambient(),
        }
    }

    /// Offset of `p` from the domain origin, None outside the domain
    /// (`FluidDomain::contains`).
    #[inline(always)]
    fn offset(&self, p: Vec3) -> Option<Vec3> {
        let q = p - self.origin;
        (q.cmpge(Vec3::ZERO).all() && q.cmplt(self.size).all()).then_some(q)
    }

    /// Air temperature (°C) at offset `q` inside the domain, trilinear with
    /// ambient outside the outer cells (`FluidSolver::sample_temperature`).
    #[inline(always)]
    fn temperature_at(&self, q: Vec3, p: Vec3) -> f32 {
        let g = q / self.scalar_dx - Vec3::splat(0.5);
        let d = self.scalar;
        let [hx, hy, hz] = self.scalar_n;
        let (i, tx) = split_clamped(fclamp(g.x, -1.0, hx));
        let (j, ty) = split_clamped(fclamp(g.y, -1.0, hy));
        let (k, tz) = split_clamped(fclamp(g.z, -1.0, hz));
        let (nx, ny, nz) = (d.nx as i32, d.ny as i32, d.nz as i32);
        if i < 0 || j < 0 || k < 0 || i + 1 >= nx || j + 1 >= ny || k + 1 >= nz {
            return self.edge_temperature(p);
        }
        let c = gather8(self.temp, d.idx(i as usize, j as usize, k as usize), 1, d.nx, d.slab());
        self.ambient + lerp8(&c, Vec3::new(tx, ty, tz))
    }

    /// The outermost half cell of the scalar grid, where corners read the zero
    /// ghost values: the solver's own sampler (rare, so kept out of line).
    #[cold]
    #[inline(never)]
    fn edge_temperature(&self, p: Vec3) -> f32 {
        self.fluid.sample_temperature(p)
    }

    /// Air velocity (m s⁻¹) at offset `q` inside the domain, trilinear per
    /// MAC component, clamped (`FluidSolver::sample_velocity`).
    #[inline(always)]
    fn velocity_at(&self, q: Vec3) -> Vec3 {
        let g = q / self.dx - Vec3::splat(0.5);
        let n = self.cells;
        // Per axis: the coordinate on the faces normal to it (staggered) and on
        // the faces of the other two components (centred).
        let ([cx, cy, cz], [fx, fy, fz]) = (self.centred_hi, self.face_hi);
        let (cx, cy, cz) = (clamped_axis(g.x, cx), clamped_axis(g.y, cy), clamped_axis(g.z, cz));
        let (fx, fy, fz) = (clamped_axis(g.x + 0.5, fx), clamped_axis(g.y + 0.5, fy), clamped_axis(g.z + 0.5, fz));
        let du = Dims::new(n.nx + 1, n.ny, n.nz);
        let dv = Dims::new(n.nx, n.ny + 1, n.nz);
        let dw = Dims::new(n.nx, n.ny, n.nz + 1);
        let u = lerp8(&clamped_corners(self.vel[0], du, fx, cy, cz), Vec3::new(fx.frac, cy.frac, cz.frac));
        let v = lerp8(&clamped_corners(self.vel[1], dv, cx, fy, cz), Vec3::new(cx.frac, fy.frac, cz.frac));
        let w = lerp8(&clamped_corners(self.vel[2], dw, cx, cy, fz), Vec3::new(cx.frac, cy.frac, fz.frac));
        Vec3::new(u, v, w)
    }

    /// Air temperature (°C) and speed |u| (m s⁻¹) at `p` (world, m); ambient
    /// and still air outside the domain.
    #[inline]
    pub fn temperature_and_speed(&self, p: Vec3) -> (f32, f32) {
        match self.offset(p) {
            Some(q) => (self.temperature_at(q, p), self.velocity_at(q).length()),
            None => (self.ambient, 0.0),
        }
    }

    /// Air velocity (m s⁻¹) at `p` (world, m); zero outside the domain.
    #[inline]
    pub fn velocity(&self, p: Vec3) -> Vec3 {
        self.offset(p).map_or(Vec3::ZERO, |q| self.velocity_at(q))
    }
}

/// Fills `t_out[i]` with the air temperature (°C) and `speed_out[i]` with the
/// air speed |u| (m s⁻¹) at `positions[i]`; outside the fire domain the air
/// is at ambient and still. One pass, parallel over points; eight points at a
/// time with AVX2 where the CPU has it (`avx2`, the same bits).
pub fn sample_air(fluid: &FluidSolver, positions: &[Vec3], t_out: &mut [f32], speed_out: &mut [f32]) {
    assert!(positions.len() == t_out.len() && positions.len() == speed_out.len());
    let air = AirSampler::new(fluid);
    let wide = crate::fluid::simd::simd_enabled() && avx2::fits(&air);
    (t_out.par_chunks_mut(GRAIN), speed_out.par_chunks_mut(GRAIN), positions.par_chunks(GRAIN))
        .into_par_iter()
        .for_each(move |(t, s, x)| {
            let air = air; // a local, kept in registers by the loop
            let done = if wide { air.sample_wide(x, t, s) } else { 0 };
            for ((t, s), &x) in t[done..].iter_mut().zip(s[done..].iter_mut()).zip(&x[done..]) {
                (*t, *s) = air.temperature_and_speed(x);
            }
        });
}

impl AirSampler<'_> {
    /// [`Self::temperature_and_speed`] of the leading groups of eight points
    /// with AVX2; returns how many it did. Only where `simd_enabled` and
    /// `avx2::fits` hold.
    #[inline]
    fn sample_wide(&self, x: &[Vec3], t: &mut [f32], s: &mut [f32]) -> usize {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: the caller checked AVX2 (`simd_enabled`) and `avx2::fits`.
            unsafe { avx2::sample_groups(self, x, t, s) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = (x, t, s);
            0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::grid::FluidDomain;
    use crate::params::{FluidParams, SimulationParams};

    /// A small fire with structured T and velocity fields (non-cubic dims).
    fn fire() -> FluidSolver {
        let p = FluidParams { velocity_resolution: 12, ..Default::default() };
        let d = FluidDomain::fit(Vec3::new(-0.4, 0.0, -0.3), Vec3::new(0.5, 1.1, 0.3), 0.1, &p).unwrap();
        let mut f = FluidSolver::new(d, &p, &SimulationParams::default(), vec![]).unwrap();
        for (i, t) in f.temperature_excess_mut().iter_mut().enumerate() {
            *t = ((i * 7919) % 1013) as f32 * 0.9 + 0.123;
        }
        let v = f.velocity_mut();
        for (axis, c) in [&mut v.u, &mut v.v, &mut v.w].into_iter().enumerate() {
            for (i, x) in c.iter_mut().enumerate() {
                *x = (((i * 104_729 + axis * 31) % 977) as f32 - 488.0) * 0.01;
            }
        }
        f
    }

    /// Points all over the domain, on its faces and corners, and outside it.
    fn points(f: &FluidSolver) -> Vec<Vec3> {
        let d = f.domain();
        let (lo, hi) = (d.origin, d.max());
        let mut out = Vec::new();
        let mut s = 12345u32;
        let mut r = || {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (s >> 8) as f32 / (1u32 << 24) as f32
        };
        for _ in 0..20_000 {
            let t = Vec3::new(r(), r(), r()) * 1.2 - Vec3::splat(0.1);
            out.push(lo + (hi - lo) * t);
        }
        for c in 0..8 {
            let pick = |bit: usize, a: f32, b: f32| if c >> bit & 1 == 1 { b } else { a };
            let corner = Vec3::new(pick(0, lo.x, hi.x), pick(1, lo.y, hi.y), pick(2, lo.z, hi.z));
            for eps in [-1e-6, 0.0, 1e-6, 0.01] {
                out.push(corner + (Vec3::splat(0.5) * (hi + lo) - corner).normalize() * eps);
            }
        }
        out.extend([Vec3::NAN, Vec3::INFINITY, Vec3::new(0.0, f32::NAN, 0.0)]);
        out
    }

    #[test]
    fn fused_samples_equal_the_solver_samplers_bit_for_bit() {
        let f = fire();
        let air = AirSampler::new(&f);
        let mut inside = 0;
        for p in points(&f) {
            let (t, s) = air.temperature_and_speed(p);
            let (t_ref, u_ref) = (f.sample_temperature(p), f.sample_velocity(p));
            assert_eq!(t.to_bits(), t_ref.to_bits(), "T at {p}: {t} vs {t_ref}");
            assert_eq!(s.to_bits(), u_ref.length().to_bits(), "|u| at {p}");
            let u = air.velocity(p);
            assert_eq!(u.to_array().map(f32::to_bits), u_ref.to_array().map(f32::to_bits), "u at {p}");
            inside += usize::from(f.domain().contains(p));
        }
        assert!(inside > 10_000, "the test must sample mostly inside the domain ({inside})");
    }

    #[test]
    fn sample_air_fills_every_point() {
        let f = fire();
        let x = points(&f);
        let (mut t, mut s) = (vec![f32::NAN; x.len()], vec![f32::NAN; x.len()]);
        sample_air(&f, &x, &mut t, &mut s);
        for i in 0..x.len() {
            assert_eq!(t[i].to_bits(), f.sample_temperature(x[i]).to_bits());
            assert_eq!(s[i].to_bits(), f.sample_velocity(x[i]).length().to_bits());
        }
    }

    #[test]
    fn avx2_groups_equal_the_scalar_path_bit_for_bit() {
        let f = fire();
        let air = AirSampler::new(&f);
        if !(crate::fluid::simd::simd_enabled() && avx2::fits(&air)) {
            eprintln!("no AVX2 on this CPU: only the scalar path runs, nothing to compare");
            return;
        }
        let x = points(&f);
        let (mut t, mut s) = (vec![f32::NAN; x.len()], vec![f32::NAN; x.len()]);
        let done = air.sample_wide(&x, &mut t, &mut s);
        assert_eq!(done, x.len() / avx2::LANES * avx2::LANES);
        let mut edge = 0;
        for i in 0..done {
            let (t_ref, s_ref) = air.temperature_and_speed(x[i]);
            assert_eq!(t[i].to_bits(), t_ref.to_bits(), "T at {}: {} vs {t_ref}", x[i], t[i]);
            assert_eq!(s[i].to_bits(), s_ref.to_bits(), "|u| at {}: {} vs {s_ref}", x[i], s[i]);
            let g = (x[i] - f.domain().origin) / f.domain().scalar_dx();
            edge += usize::from(f.domain().contains(x[i]) && g.min_element() < 0.5);
        }
        assert!(edge > 100, "the test must hit the zero-ghost edge lanes ({edge})");
    }
}
