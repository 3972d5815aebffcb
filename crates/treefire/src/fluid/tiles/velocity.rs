//! Activity of the velocity grid in tiles of [`VTILE`]³ velocity cells: the
//! reach bound of the scalar tiles (`super` module doc) applied to the MAC
//! velocity and the coarse scalars, so that the velocity advection, forces
//! and projection skip the still air.

use rayon::prelude::*;

use super::reach::{active_hull, chebyshev_distance, dilate_max};
use crate::fluid::grid::Dims;

/// Edge of the velocity tiles, in velocity cells (at the default 2×
/// upsampling one velocity tile covers one scalar tile).
pub const VTILE: usize = 4;

/// Extra tiles of halo around every loud velocity tile beyond the advection
/// reach: covers the force stencils (centred velocity, ω, ∇|ω|, face average:
/// 3 cells) and leaves the projection a margin of ≥ 1 cell before ψ = 0.
const VMARGIN: usize = 1;

/// Activity of the velocity grid in tiles of [`VTILE`]³ cells (module doc of
/// `tiles` for the reach bound; docs/physics.md "Active tiles" for the rules).
/// Velocity faces outside the active tiles are exactly 0 after the velocity
/// advection, which writes 0 there instead of tracing.
#[derive(Debug, Clone)]
pub struct VelocityTiles {
    /// Tile dims.
    pub tiles: Dims,
    /// 1 when the tile is stepped (within reach of a loud tile; gaps between
    /// the first and last active tile of a tile row are filled).
    pub active: Vec<u8>,
    /// 1 when every face and coarse scalar of the tile is quiet.
    quiet: Vec<u8>,
    dist: Vec<u8>,
    speed: Vec<f32>,
    tmp: Vec<f32>,
    /// Per velocity-cell row (j, k): the cells `lo..hi` of its active tiles.
    span: Vec<[u32; 2]>,
    /// Per velocity-cell row: 1 when a row within 2 rows (y and z) has a span.
    near: Vec<u8>,
    /// Per velocity-cell row: 1 when the RK2 displacements of the row are read
    /// by a face row with a span.
    trace_rows: Vec<u8>,
}

impl VelocityTiles {
    /// Buffers for a velocity grid of `d` cells (everything active until marked).
    pub fn for_grid(d: Dims) -> Self {
        let t = Dims::new(d.nx.div_ceil(VTILE), d.ny.div_ceil(VTILE), d.nz.div_ceil(VTILE));
        let (n, rows) = (t.len(), d.ny * d.nz);
        Self {
            tiles: t,
            active: vec![1; n],
            quiet: vec![0; n],
            dist: vec![0; n],
            speed: vec![0.0; n],
            tmp: vec![0.0; n],
            span: vec![[0, d.nx as u32]; rows],
            near: vec![1; rows],
            trace_rows: vec![1; rows],
        }
    }

    /// Number of active tiles (for reports).
    pub fn active_count(&self) -> usize {
        self.active.iter().filter(|&&a| a != 0).count()
    }

    /// Cells `lo..hi` of velocity row (j, k) that are stepped (`lo == hi`: none).
    #[inline(always)]
    pub fn span(&self, d: Dims, j: usize, k: usize) -> (usize, usize) {
        let [lo, hi] = self.span[j + d.ny * k];
        (lo as usize, hi as usize)
    }

    /// Per velocity row: 1 when the row is within 2 rows (in y and z) of a row
    /// with a span (the rows whose forces may be non-zero).
    pub fn near_rows(&self) -> &[u8] {
        &self.near
    }

    /// Per velocity row: 1 when a face row with a span reads the row's RK2
    /// displacements.
    pub fn trace_rows(&self) -> &[u8] {
        &self.trace_rows
    }

    /// Marks the tiles of the MAC velocity (`u`, `v`, `w` on a grid of `d`
    /// cells of size `dx`) for a step of `dt`. A tile is loud when a face of
    /// one of its cells has |u| > `eps[0]` (m/s) or a coarse (velocity-cell
    /// averaged) |T − T_amb| > `eps[1]`/8 or S > `eps[2]`/8 (the average of 8
    /// fine cells is at least 1/8 of one loud cell's value); NaN is loud.
    #[allow(clippy::too_many_arguments)]
    pub fn mark(&mut self, faces: [&[f32]; 3], coarse: [&[f32]; 2], d: Dims, dx: f32, dt: f32, eps: [f32; 3]) {
        let t = self.tiles;
        let (eu, et, es) = (eps[0], eps[1] / 8.0, eps[2] / 8.0);
        let (ud, vd, wd) =
            (Dims::new(d.nx + 1, d.ny, d.nz), Dims::new(d.nx, d.ny + 1, d.nz), Dims::new(d.nx, d.ny, d.nz + 1));
        let [u, v, w] = faces;
        let [ct, cs] = coarse;
        self.quiet[..t.len()]
            .par_chunks_mut(t.slab())
            .zip(self.speed[..t.len()].par_chunks_mut(t.slab()))
            .enumerate()
            .for_each(|(tk, (qs, ss))| {
                qs.fill(1);
                ss.fill(0.0);
                for k in tk * VTILE..((tk + 1) * VTILE).min(d.nz) {
                    for j in 0..d.ny {
                        let ur = &u[ud.idx(0, j, k)..][..d.nx + 1];
                        let (v0, v1) = (&v[vd.idx(0, j, k)..][..d.nx], &v[vd.idx(0, j + 1, k)..][..d.nx]);
                        let (w0, w1) = (&w[wd.idx(0, j, k)..][..d.nx], &w[wd.idx(0, j, k + 1)..][..d.nx]);
                        let (ctr, csr) = (&ct[d.idx(0, j, k)..][..d.nx], &cs[d.idx(0, j, k)..][..d.nx]);
                        let row = t.nx * (j / VTILE);
                        for i in 0..d.nx {
                            let mu = ur[i].abs().max(ur[i + 1].abs());
                            let mv = v0[i].abs().max(v1[i].abs());
                            let mw = w0[i].abs().max(w1[i].abs());
                            let s = mu * mu + mv * mv + mw * mw;
                            let nan = (ur[i] + ur[i + 1] + v0[i] + v1[i] + w0[i] + w1[i] + ctr[i] + csr[i]).is_nan();
                            let loud = mu > eu || mv > eu || mw > eu || ctr[i].abs() > et || csr[i].abs() > es || nan;
                            let q = row + i / VTILE;
                            qs[q] &= u8::from(!loud);
                            if s > ss[q] || nan {
                                ss[q] = if nan { f32::NAN } else { s };
                            }
                        }
                    }
                }
            });
        chebyshev_distance(&self.quiet, t, &mut self.dist);
        self.activate(dx, dt);
        self.fill_rows(d);
    }

    /// `active` from the distances and the per-tile reach (as `local_reach`
    /// of the scalar tiles, in tiles of [`VTILE`] velocity cells, plus
    /// [`VMARGIN`]); gaps within a tile row are filled.
    fn activate(&mut self, dx: f32, dt: f32) {
        let t = self.tiles;
        let speed = &mut self.speed[..t.len()];
        let vmax = speed.iter().fold(0.0f32, |m, &s| if s > m || s.is_nan() { s } else { m }).sqrt();
        let r1 = (0.5 * dt.abs() * vmax / dx + 2.0) / VTILE as f32;
        if !r1.is_finite() {
            self.active.fill(1);
            return;
        }
        dilate_max(speed, &mut self.tmp, t, r1.ceil() as usize + 1);
        let scale = dt.abs() / dx;
        for ((a, &s), &dist) in self.active.iter_mut().zip(speed.iter()).zip(&self.dist) {
            let cells = scale * s.sqrt() + 2.0;
            let reach = if cells.is_finite() { (cells / VTILE as f32).ceil() as usize + VMARGIN } else { usize::MAX };
            *a = u8::from(dist as usize <= reach);
        }
        for r in self.active.chunks_mut(t.nx) {
            if let Some((a, b)) = active_hull(r) {
                r[a..=b].fill(1);
            }
        }
    }

    /// Spans, near rows and trace rows from `active`.
    fn fill_rows(&mut self, d: Dims) {
        let t = self.tiles;
        for k in 0..d.nz {
            for j in 0..d.ny {
                let r = &self.active[t.idx(0, j / VTILE, k / VTILE)..][..t.nx];
                self.span[j + d.ny * k] =
                    active_hull(r).map_or([0, 0], |(a, b)| [(a * VTILE) as u32, ((b + 1) * VTILE).min(d.nx) as u32]);
            }
        }
        let has = |j: usize, k: usize| {
            let [lo, hi] = self.span[j + d.ny * k];
            lo < hi
        };
        for k in 0..d.nz {
            for j in 0..d.ny {
                let (j0, j1, k0, k1) =
                    (j.saturating_sub(2), (j + 2).min(d.ny - 1), k.saturating_sub(2), (k + 2).min(d.nz - 1));
                self.near[j + d.ny * k] = u8::from((k0..=k1).any(|kk| (j0..=j1).any(|jj| has(jj, kk))));
                let tr = has(j, k) || (j + 1 < d.ny && has(j + 1, k)) || (k + 1 < d.nz && has(j, k + 1));
                self.trace_rows[j + d.ny * k] = u8::from(tr);
            }
        }
    }
}
