//! Grid geometry of the fire solver: the domain box, the staggered (MAC)
//! velocity grid at resolution N and the cell-centred scalar grid (T, S) at
//! `scalar_upsample`·N ([P17 §7.0.1]: 64³ velocity, 128³ temperature/smoke).
//!
//! Storage convention everywhere in `fluid`: flat arrays, x fastest, then y,
//! then z (`i + nx·(j + ny·k)`), so a z-slab of `nx·ny` values is contiguous and
//! is the unit of rayon parallelism.

use glam::Vec3;

use crate::params::{FluidParams, ParamError};

/// Cell counts along x, y, z of one flat array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    /// Cells along x (fastest index).
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Cells along z (slowest index).
    pub nz: usize,
}

impl Dims {
    /// New dims.
    pub const fn new(nx: usize, ny: usize, nz: usize) -> Self {
        Self { nx, ny, nz }
    }
    /// Number of values.
    pub const fn len(&self) -> usize {
        self.nx * self.ny * self.nz
    }
    /// True when there are no cells.
    pub const fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Values per z-slab (`nx·ny`).
    pub const fn slab(&self) -> usize {
        self.nx * self.ny
    }
    /// Flat index of (i, j, k).
    #[inline(always)]
    pub const fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.nx * (j + self.ny * k)
    }
    /// As an array.
    pub const fn as_array(&self) -> [usize; 3] {
        [self.nx, self.ny, self.nz]
    }
}

/// The box the fire lives in and its two grids.
///
/// Velocity cells have size `dx`; there are `dims` of them. The MAC grid stores
/// u on x-faces (`(nx+1)·ny·nz` values), v on y-faces, w on z-faces. Scalars
/// (temperature, smoke) live at the centres of cells of size `dx / upsample`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidDomain {
    /// World position of the domain's minimum corner. m.
    pub origin: Vec3,
    /// Velocity cell size. m.
    pub dx: f32,
    /// Velocity cells along x, y, z.
    pub dims: Dims,
    /// Scalar cells per velocity cell along each axis (1 or 2).
    pub upsample: usize,
}

/// Smallest number of velocity cells along an axis.
pub const MIN_CELLS: usize = 4;

impl FluidDomain {
    /// Fits a domain around the box `[min, max]` grown by `margin` on every side.
    ///
    /// The longest axis gets `params.velocity_resolution` cells; the others get
    /// enough cells of the same size to cover their extent, rounded up to a
    /// multiple of 4 (so multigrid can coarsen twice), and the box is grown
    /// symmetrically to the covered size. Errors name the offending input.
    pub fn fit(min: Vec3, max: Vec3, margin: f32, params: &FluidParams) -> Result<Self, ParamError> {
        params.validate()?;
        for (name, v) in [("min", min), ("max", max)] {
            if !v.is_finite() {
                return Err(bad(&format!("domain.{name}"), format!("{v}"), "must be finite"));
            }
        }
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(bad("domain.margin", format!("{margin}"), "must be finite and >= 0 m"));
        }
        let lo = min.min(max) - Vec3::splat(margin);
        let hi = min.max(max) + Vec3::splat(margin);
        let extent = hi - lo;
        let longest = extent.max_element();
        if longest <= 0.0 {
            return Err(bad(
                "domain.margin",
                format!("{margin}"),
                "empty box: give bounds with extent or a margin > 0",
            ));
        }
        let n = params.velocity_resolution as usize;
        let dx = longest / n as f32;
        let mut dims = [0usize; 3];
        for a in 0..3 {
            let cells = (extent[a] / dx - 1e-4).ceil().max(1.0) as usize;
            dims[a] = cells.div_ceil(4).max(1) * 4;
            dims[a] = dims[a].clamp(MIN_CELLS, n.max(MIN_CELLS));
        }
        let covered = Vec3::new(dims[0] as f32, dims[1] as f32, dims[2] as f32) * dx;
        let centre = (lo + hi) * 0.5;
        Ok(Self {
            origin: centre - covered * 0.5,
            dx,
            dims: Dims::new(dims[0], dims[1], dims[2]),
            upsample: params.scalar_upsample as usize,
        })
    }

    /// A domain given explicitly by its minimum corner and size (m); the longest
    /// axis gets `params.velocity_resolution` cells, the others the nearest whole
    /// number of cells of the same size (the size is adjusted to match).
    pub fn explicit(origin: Vec3, size: Vec3, params: &FluidParams) -> Result<Self, ParamError> {
        params.validate()?;
        if !origin.is_finite() {
            return Err(bad("domain.origin", format!("{origin}"), "must be finite"));
        }
        if !(size.is_finite() && size.min_element() > 0.0) {
            return Err(bad("domain.size", format!("{size}"), "every component must be finite and > 0 m"));
        }
        let n = params.velocity_resolution as usize;
        let dx = size.max_element() / n as f32;
        let mut dims = [0usize; 3];
        for a in 0..3 {
            dims[a] = ((size[a] / dx).round() as usize).clamp(MIN_CELLS, n.max(MIN_CELLS));
        }
        Ok(Self { origin, dx, dims: Dims::new(dims[0], dims[1], dims[2]), upsample: params.scalar_upsample as usize })
    }

    /// Size of the box. m.
    pub fn size(&self) -> Vec3 {
        Vec3::new(self.dims.nx as f32, self.dims.ny as f32, self.dims.nz as f32) * self.dx
    }
    /// Maximum corner. m.
    pub fn max(&self) -> Vec3 {
        self.origin + self.size()
    }
    /// Scalar cell size. m.
    pub fn scalar_dx(&self) -> f32 {
        self.dx / self.upsample as f32
    }
    /// Scalar grid dims.
    pub fn scalar_dims(&self) -> Dims {
        let u = self.upsample;
        Dims::new(self.dims.nx * u, self.dims.ny * u, self.dims.nz * u)
    }
    /// Dims of the MAC array of component `axis` (0 = u on x-faces, …).
    pub fn face_dims(&self, axis: usize) -> Dims {
        let Dims { nx, ny, nz } = self.dims;
        match axis {
            0 => Dims::new(nx + 1, ny, nz),
            1 => Dims::new(nx, ny + 1, nz),
            _ => Dims::new(nx, ny, nz + 1),
        }
    }
    /// Volume of one scalar cell. m³.
    pub fn scalar_cell_volume(&self) -> f32 {
        self.scalar_dx().powi(3)
    }
    /// True when `p` (world, m) is inside the box.
    pub fn contains(&self, p: Vec3) -> bool {
        let q = p - self.origin;
        q.cmpge(Vec3::ZERO).all() && q.cmplt(self.size()).all()
    }
}

fn bad(field: &str, value: String, reason: &str) -> ParamError {
    ParamError { field: field.into(), value, reason: reason.into() }
}

/// Cuts slabs `0..n` into `parts` contiguous runs of about equal total
/// `weight` (the parallel passes that give each thread one run of slabs):
/// run r is `cuts[r]..cuts[r + 1]` (maybe empty), `cuts[0] = 0`,
/// `cuts[parts] = n`; run r − 1 ends after the slab where the running
/// weight reaches r/parts of the total. `cuts` holds `parts + 1` values.
pub(crate) fn balanced_cuts(n: usize, weight: impl Fn(usize) -> u64, parts: usize, cuts: &mut [usize]) {
    let total: u64 = (0..n).map(&weight).sum();
    cuts[0] = 0;
    let (mut acc, mut r) = (0u64, 1);
    for k in 0..n {
        acc += weight(k);
        while r < parts && acc * parts as u64 >= total * r as u64 {
            cuts[r] = (k + 1).max(cuts[r - 1]);
            r += 1;
        }
    }
    // (The running weight ends at the total, so every cut is set above.)
    for c in &mut cuts[r..parts] {
        *c = n;
    }
    cuts[parts] = n;
}

/// Trilinear interpolation position: base index and fraction, in a grid
/// whose sample `i` sits at coordinate `i` (caller subtracts the offset).
/// Requires `g ≥ −1` (callers clamp): the floor is then a truncation of
/// `g + 1`, which avoids a libm `floorf` call on baseline x86-64.
#[inline(always)]
pub(crate) fn split(g: f32) -> (isize, f32) {
    debug_assert!(g >= -1.0 || g.is_nan());
    let f = (g + 1.0) as isize - 1;
    (f, g - f as f32)
}

/// min without NaN handling: one `minss` (f32::min's NaN rules cost a blend).
#[inline(always)]
pub(crate) fn fmin(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// max without NaN handling: one `maxss`.
#[inline(always)]
pub(crate) fn fmax(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// Clamp to [lo, hi] with two instructions (NaN maps to `lo`).
#[inline(always)]
pub(crate) fn fclamp(v: f32, lo: f32, hi: f32) -> f32 {
    fmin(fmax(v, lo), hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_cuts_split_the_weight_evenly_and_cover_every_slab() {
        let check = |n: usize, w: &dyn Fn(usize) -> u64, parts: usize| {
            let mut cuts = vec![usize::MAX; parts + 1];
            balanced_cuts(n, w, parts, &mut cuts);
            assert_eq!((cuts[0], cuts[parts]), (0, n));
            assert!(cuts.windows(2).all(|c| c[0] <= c[1]), "{cuts:?}");
            cuts
        };
        // Even weights: equal runs.
        assert_eq!(check(12, &|_| 1, 3), [0, 4, 8, 12]);
        // All the weight in slabs 9 and 10: the cuts fall there.
        assert_eq!(check(12, &|k| u64::from(k == 9 || k == 10), 2), [0, 10, 12]);
        // More parts than slabs, and no weight at all: empty runs, still covering.
        check(3, &|_| 5, 8);
        check(7, &|_| 0, 4);
        // Each run's weight within one slab's weight of total/parts.
        let w = |k: usize| ((k * 37) % 11) as u64;
        let cuts = check(100, &w, 4);
        let total: u64 = (0..100).map(w).sum();
        for r in 0..4 {
            let run: u64 = (cuts[r]..cuts[r + 1]).map(w).sum();
            assert!(run.abs_diff(total / 4) <= 10 + 1, "run {r}: {run} of {total}");
        }
    }

    #[test]
    fn fit_gives_longest_axis_n_and_covers_bounds() {
        let p = FluidParams::default();
        let d = FluidDomain::fit(Vec3::new(-1.0, 0.0, -0.5), Vec3::new(1.0, 3.0, 0.5), 0.1, &p).unwrap();
        assert_eq!(d.dims.ny, 64);
        assert!((d.dx - 3.2 / 64.0).abs() < 1e-6);
        assert!(d.dims.nx.is_multiple_of(4) && d.dims.nz.is_multiple_of(4));
        assert!(d.origin.x <= -1.1 + 1e-5 && d.max().x >= 1.1 - 1e-5);
        assert!(d.origin.z <= -0.6 + 1e-5 && d.max().z >= 0.6 - 1e-5);
        assert_eq!(d.scalar_dims().ny, 128);
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let p = FluidParams::default();
        let e = FluidDomain::fit(Vec3::ZERO, Vec3::ZERO, 0.0, &p).unwrap_err();
        assert_eq!(e.field, "domain.margin");
        let e = FluidDomain::explicit(Vec3::ZERO, Vec3::new(1.0, -1.0, 1.0), &p).unwrap_err();
        assert_eq!(e.field, "domain.size");
        let e = FluidDomain::fit(Vec3::NAN, Vec3::ONE, 0.0, &p).unwrap_err();
        assert_eq!(e.field, "domain.min");
    }
}
