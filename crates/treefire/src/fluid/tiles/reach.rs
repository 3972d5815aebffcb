//! The tile-distance helpers shared by the scalar and the velocity tiles:
//! the Chebyshev distance to the nearest loud tile, the max filter that
//! dilates per-tile speeds, and the hull of a tile row's active tiles.

use crate::fluid::grid::Dims;

/// Reach used when a bound is not finite (every tile active).
pub(super) const FAR: u8 = u8::MAX;

/// The first and the last non-zero flag of a tile row (`None`: all zero).
#[inline]
pub(super) fn active_hull(row: &[u8]) -> Option<(usize, usize)> {
    Some((row.iter().position(|&a| a != 0)?, row.iter().rposition(|&a| a != 0)?))
}

/// Chebyshev (L∞) distance in tiles from each tile to the nearest non-quiet
/// one, capped at 254 (separable: the L∞ distance is the max over axes, so
/// three 1D min-max passes give it exactly).
pub(super) fn chebyshev_distance(quiet: &[u8], t: Dims, dist: &mut [u8]) {
    let cap = (FAR - 1) as usize;
    for (d, &q) in dist.iter_mut().zip(quiet) {
        *d = if q == 0 { 0 } else { cap as u8 };
    }
    let (nx, ny, nz) = (t.nx, t.ny, t.nz);
    // At most 64 tiles per axis (256 velocity cells × 2 / 8, the parameter limits).
    debug_assert!(nx.max(ny).max(nz) <= 256);
    let mut line = [0u8; 256];
    let mut pass = |n: usize, stride: usize, starts: &mut dyn Iterator<Item = usize>| {
        for s in starts {
            for (i, l) in line[..n].iter_mut().enumerate() {
                *l = dist[s + i * stride];
            }
            for i in 0..n {
                let mut best = cap;
                for (j, &l) in line[..n].iter().enumerate() {
                    best = best.min((l as usize).max(i.abs_diff(j)));
                }
                dist[s + i * stride] = best as u8;
            }
        }
    };
    pass(nx, 1, &mut (0..ny * nz).map(|r| r * nx));
    pass(ny, nx, &mut (0..nx * nz).map(|r| (r % nx) + (r / nx) * nx * ny));
    pass(nz, nx * ny, &mut (0..nx * ny));
}

/// In-place max filter of radius `r` tiles (a box), three separable passes.
pub(super) fn dilate_max(f: &mut [f32], tmp: &mut [f32], t: Dims, r: usize) {
    let (nx, ny, nz) = (t.nx, t.ny, t.nz);
    let mut pass = |f: &mut [f32], n: usize, stride: usize, lines: usize, start: &dyn Fn(usize) -> usize| {
        for l in 0..lines {
            let s = start(l);
            for i in 0..n {
                let (lo, hi) = (i.saturating_sub(r), (i + r).min(n - 1));
                let mut m = 0.0f32;
                for j in lo..=hi {
                    let v = f[s + j * stride];
                    if v > m || v.is_nan() {
                        m = v;
                    }
                }
                tmp[s + i * stride] = m;
            }
        }
        f.copy_from_slice(&tmp[..f.len()]);
    };
    pass(f, nx, 1, ny * nz, &|l| l * nx);
    pass(f, ny, nx, nx * nz, &|l| (l % nx) + (l / nx) * nx * ny);
    pass(f, nz, nx * ny, nx * ny, &|l| l);
}
