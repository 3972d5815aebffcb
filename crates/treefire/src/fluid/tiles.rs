//! Activity tiles of the scalar grid: blocks of `TILE`³ samples that the fused
//! T/S advection (and the diffusion after it) computes, the others being
//! written as exactly 0 (ambient air, no smoke).
//!
//! A tile is *quiet* when every sample of both fields is within the quiet
//! threshold of 0 (exactly 0 for the dense solver; `fire.sparse_temperature`
//! / `fire.sparse_smoke` with active tiles). A tile is *active* when some
//! sample's backward trace, with the eight samples it interpolates from, can
//! reach a non-quiet tile. An inactive tile's MacCormack result is then 0
//! (every value it reads is quiet), so it is written as 0 without tracing.
//!
//! The reach is bounded per tile, not with the largest speed of the box: a
//! plume moves at metres per second while the air a metre away moves at
//! centimetres per second, and a global bound would make the whole ring of
//! slow air around the plume active. For a sample x of tile X the backward
//! foot is x − d_b(x), with d_b interpolated from the RK2 displacements
//! d_b(c) = dt·u(c − ½dt·u(c)) at the velocity centres c within one velocity
//! cell of x (see `trace`); u there is interpolated from nodes within one cell
//! of the midpoint, which is within ½dt·V of c (V the largest speed). So
//! |d_b(x)| ≤ dt·max|u| over the nodes within 2 + ½dt·V/dx velocity cells of
//! X: the largest node speed per tile, dilated by that radius, bounds the
//! reach of every tile.

use glam::Vec3A;
use rayon::prelude::*;

use super::grid::Dims;
use super::simd::with_avx2;

/// Edge of the activity tiles, in samples.
pub const TILE: usize = 8;

/// The tile segments of a row of `n` samples along x: (segment index,
/// sample range), [`TILE`] samples each but the last. The loops over a
/// row's tiles (skip the inactive ones, a SIMD group for a whole segment,
/// the scalar code for the ragged last one) all walk it.
#[inline(always)]
pub(crate) fn tile_segments(n: usize) -> impl Iterator<Item = (usize, std::ops::Range<usize>)> {
    (0..n.div_ceil(TILE)).map(move |s| (s, s * TILE..((s + 1) * TILE).min(n)))
}

/// Reach used when a bound is not finite (every tile active).
const FAR: u8 = u8::MAX;

/// The activity flags and their scratch, one value per tile, sized once.
#[derive(Debug, Clone)]
pub struct TileActivity {
    /// Tile dims.
    pub tiles: Dims,
    /// 1 when every sample of the tile is quiet.
    pub quiet: Vec<u8>,
    /// 1 when the tile is computed.
    pub active: Vec<u8>,
    /// 1 when the advection's φ̂ scratch may hold non-zero values in the tile
    /// (it was active when φ̂ was last written); inactive clean tiles need no fill.
    pub hat_dirty: Vec<u8>,
    /// Chebyshev distance (tiles) to the nearest non-quiet tile, capped.
    dist: Vec<u8>,
    /// Per tile: how many tiles a trace starting there may cross.
    reach: Vec<u8>,
    /// Per tile: largest squared node speed, then dilated.
    speed: Vec<f32>,
    /// Dilation scratch.
    tmp: Vec<f32>,
    /// Tile index of each velocity node along x, y, z (refilled per call).
    node_tile: [Vec<usize>; 3],
    /// Largest node speed of the last [`Self::mark`], m s⁻¹ (NaN if a speed was NaN).
    vmax: f32,
    /// Per tile row (ty, tz): the first active tile and one past the last
    /// (equal: none), refilled by [`Self::mark`].
    row_hull: Vec<[u16; 2]>,
    /// `quiet` already holds the quiet flags of the fields the next
    /// [`Self::mark`] is given, with its thresholds (set by
    /// [`Self::give_quiet`]; that mark uses them instead of reading the
    /// fields again, and clears it).
    quiet_given: Option<[f32; 2]>,
}

/// Tile dims of a grid of `d` samples.
pub fn tile_dims(d: Dims) -> Dims {
    Dims::new(d.nx.div_ceil(TILE), d.ny.div_ceil(TILE), d.nz.div_ceil(TILE))
}

impl TileActivity {
    /// Buffers for a grid of `d` samples.
    pub fn for_grid(d: Dims) -> Self {
        let t = tile_dims(d);
        let n = t.len();
        Self {
            tiles: t,
            quiet: vec![0; n],
            active: vec![0; n],
            hat_dirty: vec![1; n],
            dist: vec![0; n],
            reach: vec![0; n],
            speed: vec![0.0; n],
            tmp: vec![0.0; n],
            node_tile: [Vec::new(), Vec::new(), Vec::new()],
            vmax: f32::NAN,
            row_hull: vec![[0, t.nx as u16]; t.ny * t.nz],
            quiet_given: None,
        }
    }

    /// The quiet flags (one per tile), for a pass that reads both fields
    /// anyway to fill with [`QuietTest`] (the fire step's coarse downsample
    /// of T and S); then [`Self::give_quiet`].
    pub fn quiet_mut(&mut self) -> &mut [u8] {
        let n = self.tiles.len();
        &mut self.quiet[..n]
    }

    /// Tells the next [`Self::mark`] that [`Self::quiet_mut`] was filled for
    /// the fields it will be given, with thresholds `eps`: it uses those
    /// flags (if its thresholds are the same, bit for bit) instead of
    /// reading the fields again. The caller answers for the fields not
    /// changing in between; [`Self::forget_quiet`] takes it back.
    pub fn give_quiet(&mut self, eps: [f32; 2]) {
        self.quiet_given = Some(eps);
    }

    /// Drops flags given by [`Self::give_quiet`] and not used yet.
    pub fn forget_quiet(&mut self) {
        self.quiet_given = None;
    }

    /// True when sized for a grid of `d` samples.
    pub fn fits(&self, d: Dims) -> bool {
        self.tiles == tile_dims(d) && self.active.len() == tile_dims(d).len()
    }

    /// Number of active tiles (for reports).
    pub fn active_count(&self) -> usize {
        self.active.iter().filter(|&&a| a != 0).count()
    }

    /// Fills `out` (one entry per row (j, k) of the grid of `d` samples) with
    /// the cells `lo..hi` of the row within `n` samples (in x, y and z) of an
    /// active tile: the hull of the active tiles of the tile rows within `n`
    /// samples in y and z, widened by `n` in x (`lo == hi`: none). Outside it
    /// both fields are 0 after the advection and stay 0 under `n` diffusion
    /// sweeps (each spreads a value by one sample).
    pub fn row_spans_near_active(&self, d: Dims, n: usize, out: &mut [[u32; 2]]) {
        let t = self.tiles;
        let hull = |ty: usize, tz: usize| {
            let [f, l] = self.row_hull[ty + t.ny * tz];
            (f < l).then(|| (f as usize * TILE, l as usize * TILE))
        };
        out[..d.ny * d.nz].par_chunks_mut(d.ny).enumerate().for_each(|(k, o)| {
            let (tz0, tz1) = (k.saturating_sub(n) / TILE, ((k + n).min(d.nz - 1)) / TILE);
            for (j, o) in o.iter_mut().enumerate() {
                let (ty0, ty1) = (j.saturating_sub(n) / TILE, ((j + n).min(d.ny - 1)) / TILE);
                let (mut lo, mut hi) = (usize::MAX, 0);
                for (a, b) in (tz0..=tz1).flat_map(|tz| (ty0..=ty1).filter_map(move |ty| hull(ty, tz))) {
                    (lo, hi) = (lo.min(a), hi.max(b));
                }
                *o = if lo < hi { [lo.saturating_sub(n) as u32, (hi + n).min(d.nx) as u32] } else { [0, 0] };
            }
        });
    }

    /// Marks quiet and active tiles of the fields `a`, `b` (dims `d`, samples
    /// at `(i + offset)·h`) for a backward trace over `dt` through `tv`
    /// (velocity centres at `(c + ½)·dx`). `eps` are the quiet thresholds of
    /// `a` and `b` (0 for exact). Flags given by [`Self::give_quiet`] with
    /// the same thresholds are used instead of testing `a` and `b` again.
    #[allow(clippy::too_many_arguments)]
    pub fn mark(
        &mut self,
        a: &[f32],
        b: &[f32],
        d: Dims,
        h: f32,
        offset: Vec3A,
        vel: &[Vec3A],
        vd: Dims,
        dx: f32,
        dt: f32,
        eps: [f32; 2],
    ) {
        let t = self.tiles;
        let given = self.quiet_given.take().is_some_and(|g| g.map(f32::to_bits) == eps.map(f32::to_bits));
        if !given {
            mark_quiet(a, b, d, eps, &mut self.quiet[..t.len()]);
        } else if cfg!(debug_assertions) {
            // Debug builds (and the tests) check the hand-over: the given
            // flags are those of these fields (`dist` is scratch until the
            // distance pass below overwrites it).
            mark_quiet(a, b, d, eps, &mut self.dist[..t.len()]);
            assert!(self.dist[..t.len()] == self.quiet[..t.len()], "given quiet flags differ from the fields' own");
        }
        chebyshev_distance(&self.quiet, t, &mut self.dist);
        self.local_reach(h, offset, vel, vd, dx, dt);
        let (dist, reach) = (&self.dist, &self.reach);
        self.active.par_iter_mut().zip(dist.par_iter().zip(reach.par_iter())).for_each(|(a, (&d, &r))| {
            *a = u8::from(r == FAR || d <= r);
        });
        for (h, row) in self.row_hull.iter_mut().zip(self.active.chunks_exact(t.nx)) {
            *h = match (row.iter().position(|&a| a != 0), row.iter().rposition(|&a| a != 0)) {
                (Some(f), Some(l)) => [f as u16, l as u16 + 1],
                _ => [0, 0],
            };
        }
    }

    /// The largest speed of the velocity nodes the last [`Self::mark`] traced
    /// with, m s⁻¹ (NaN before the first, or if a speed was NaN).
    pub fn max_speed(&self) -> f32 {
        self.vmax
    }

    /// Fills `reach` with the per-tile bound of the module doc.
    #[allow(clippy::too_many_arguments)]
    fn local_reach(&mut self, h: f32, offset: Vec3A, vel: &[Vec3A], vd: Dims, dx: f32, dt: f32) {
        let t = self.tiles;
        let speed = &mut self.speed[..t.len()];
        speed.fill(0.0);
        // Node → tile along each axis: field coordinate of the centre / TILE
        // (the tables only allocate on the first call for a grid).
        let c = dx / h;
        let (vn, tn, off) = ([vd.nx, vd.ny, vd.nz], [t.nx, t.ny, t.nz], [offset.x, offset.y, offset.z]);
        for a in 0..3 {
            let tab = &mut self.node_tile[a];
            tab.clear();
            tab.extend((0..vn[a]).map(|n| ((((n as f32 + 0.5) * c - off[a]).max(0.0) as usize) / TILE).min(tn[a] - 1)));
        }
        let [tx, ty, tz] = &self.node_tile;
        // One tile slab per task: every plane kc belongs to exactly one slab
        // (tz[kc]), so each task writes only its slab of `speed`, visiting
        // its nodes in the serial kc → jc → i order (the same values, also
        // which NaN is kept).
        speed.par_chunks_mut(t.slab()).enumerate().for_each(|(tk, sp)| {
            for kc in (0..vd.nz).filter(|&kc| tz[kc] == tk) {
                for jc in 0..vd.ny {
                    let base = t.nx * ty[jc];
                    let row = &vel[vd.idx(0, jc, kc)..vd.idx(0, jc, kc) + vd.nx];
                    for (v, &ti) in row.iter().zip(tx) {
                        let s = v.length_squared();
                        // NaN is kept (a NaN speed makes every tile active below).
                        if s > sp[base + ti] || s.is_nan() {
                            sp[base + ti] = s;
                        }
                    }
                }
            }
        });
        let vmax = speed.iter().fold(0.0f32, |m, &s| if s > m || s.is_nan() { s } else { m }).sqrt();
        self.vmax = vmax;
        let r1 = (0.5 * dt.abs() * vmax / dx + 2.0) * c / TILE as f32;
        if !r1.is_finite() {
            self.reach.fill(FAR);
            return;
        }
        let r1 = r1.ceil() as usize + 1;
        dilate_max(speed, &mut self.tmp, t, r1);
        let scale = dt.abs() / h;
        for (r, &s) in self.reach.iter_mut().zip(speed.iter()) {
            let cells = scale * s.sqrt() + 2.0;
            *r = if cells.is_finite() { (cells / TILE as f32).ceil().min((FAR - 1) as f32) as u8 } else { FAR };
        }
    }
}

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
            if let (Some(a), Some(b)) = (r.iter().position(|&x| x != 0), r.iter().rposition(|&x| x != 0)) {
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
                self.span[j + d.ny * k] = match (r.iter().position(|&x| x != 0), r.iter().rposition(|&x| x != 0)) {
                    (Some(a), Some(b)) => [(a * VTILE) as u32, ((b + 1) * VTILE).min(d.nx) as u32],
                    _ => [0, 0],
                };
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

/// Integer form of the quiet test |v| ≤ eps: |v| ≤ eps ⇔ the magnitude bits
/// of v (sign cleared, as i32 ≥ 0) are ≤ the limit returned here, because
/// the bits of non-negative floats are ordered like the floats and a NaN's
/// magnitude bits exceed +∞'s. A NaN eps admits every non-NaN value (as
/// `|v| > NaN` is false), i.e. the limit of +∞; a negative eps admits none.
#[inline]
fn quiet_limit(eps: f32) -> i32 {
    if eps.is_nan() {
        f32::INFINITY.to_bits() as i32
    } else if eps < 0.0 {
        -1
    } else {
        eps.abs().to_bits() as i32 // −0 → 0
    }
}

/// True when some value of `a` is not within its limit (`quiet_limit`) or some
/// value of `b` not within its one (NaN is loud). Branch-free (vectorises).
#[inline(always)]
fn seg_loud(a: &[f32], b: &[f32], la: i32, lb: i32) -> bool {
    let m = |v: f32, l: i32| i32::from((v.to_bits() & 0x7fff_ffff) as i32 > l);
    let fa = a.iter().fold(0, |acc, &v| acc | m(v, la));
    let fb = b.iter().fold(0, |acc, &v| acc | m(v, lb));
    (fa | fb) != 0
}

/// The quiet test of [`TileActivity::mark`] on a few rows of both fields at
/// a time, for a pass that reads the fields anyway: [`QuietTest::rows`] clears
/// the flag of every tile whose segment of the row is loud; the flags start
/// at 1 ([`QuietTest::clear`]) and end as `mark` would compute them once
/// every row has been tested.
#[derive(Debug, Clone, Copy)]
pub struct QuietTest {
    la: i32,
    lb: i32,
}

impl QuietTest {
    /// The test for thresholds `eps` (of fields a and b).
    pub fn new(eps: [f32; 2]) -> Self {
        Self { la: quiet_limit(eps[0]), lb: quiet_limit(eps[1]) }
    }

    /// Sets the flags of a tile slab (or any tiles) to quiet before the rows.
    pub fn clear(flags: &mut [u8]) {
        flags.fill(1);
    }

    /// Tests `N` rows of the same tile row of both fields (`ra[r]`, `rb[r]`:
    /// the same row of a and b, all of it; e.g. the up² fine rows under one
    /// coarse row) against `q`, the flags of that tile row (one per tile
    /// along x): per tile segment the largest magnitude of each lane over
    /// the rows is compared, one compare per segment and field.
    #[inline(always)]
    pub fn rows<const N: usize>(&self, ra: [&[f32]; N], rb: [&[f32]; N], q: &mut [u8]) {
        let n = ra[0].len();
        debug_assert!(ra.iter().chain(&rb).all(|r| r.len() == n));
        let whole = n / TILE;
        let (ca, cb) = (ra.map(|r| &r.as_chunks::<TILE>().0[..whole]), rb.map(|r| &r.as_chunks::<TILE>().0[..whole]));
        for (s, q) in q[..whole].iter_mut().enumerate() {
            let (ma, mb) = (lane_max(&ca, s), lane_max(&cb, s));
            let mut loud = 0;
            for (&a, &b) in ma.iter().zip(&mb) {
                loud |= i32::from(a > self.la) | i32::from(b > self.lb);
            }
            *q &= u8::from(loud == 0);
        }
        if n > whole * TILE {
            for (a, b) in ra.iter().zip(&rb) {
                q[whole] &= u8::from(!seg_loud(&a[whole * TILE..], &b[whole * TILE..], self.la, self.lb));
            }
        }
    }
}

/// Largest magnitude bits (sign cleared, as i32) per lane of segment `s`
/// over the rows `rows` (whole segments).
#[inline(always)]
fn lane_max<const N: usize>(rows: &[&[[f32; TILE]]; N], s: usize) -> [i32; TILE] {
    let mut m = [0i32; TILE];
    for r in rows {
        for (m, v) in m.iter_mut().zip(&r[s]) {
            *m = (*m).max((v.to_bits() & 0x7fff_ffff) as i32);
        }
    }
    m
}

/// quiet[tile] = 1 when every sample of the tile has |a| ≤ eps[0] and
/// |b| ≤ eps[1] (NaN is never quiet).
fn mark_quiet(a: &[f32], b: &[f32], d: Dims, eps: [f32; 2], quiet: &mut [u8]) {
    let t = tile_dims(d);
    let test = QuietTest::new(eps);
    quiet.par_chunks_mut(t.slab()).enumerate().for_each(|(tk, qs)| {
        // In an AVX2 region: the segment tests widen to one 8-lane compare per field.
        with_avx2!(|| mark_quiet_slab(a, b, d, t, tk, test, qs))
    });
}

/// [`mark_quiet`] of tile slab `tk` into its flags `qs`.
#[inline(always)]
fn mark_quiet_slab(a: &[f32], b: &[f32], d: Dims, t: Dims, tk: usize, test: QuietTest, qs: &mut [u8]) {
    QuietTest::clear(qs);
    for k in tk * TILE..((tk + 1) * TILE).min(d.nz) {
        for j in 0..d.ny {
            let r0 = d.idx(0, j, k);
            // Whole tile segments as fixed-size arrays (the loop vectorises).
            test.rows([&a[r0..r0 + d.nx]], [&b[r0..r0 + d.nx]], &mut qs[t.nx * (j / TILE)..t.nx * (j / TILE + 1)]);
        }
    }
}

/// Chebyshev (L∞) distance in tiles from each tile to the nearest non-quiet
/// one, capped at 254 (separable: the L∞ distance is the max over axes, so
/// three 1D min-max passes give it exactly).
fn chebyshev_distance(quiet: &[u8], t: Dims, dist: &mut [u8]) {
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
fn dilate_max(f: &mut [f32], tmp: &mut [f32], t: Dims, r: usize) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_spans_hold_every_cell_near_an_active_tile() {
        // A grid whose sides are not multiples of the tile; a few scattered
        // active tiles, marked through `mark` on fields that are loud in them
        // and a still velocity (reach 1 tile: the loud tiles and their ring).
        let d = Dims::new(29, 21, 18);
        let t = tile_dims(d);
        let mut a = vec![0.0f32; d.len()];
        for (i, j, k) in [(3, 2, 1), (25, 5, 9), (12, 19, 17)] {
            a[d.idx(i, j, k)] = 5.0;
        }
        let b = vec![0.0f32; d.len()];
        let vd = Dims::new(15, 11, 9);
        let vel = vec![Vec3A::ZERO; vd.len()];
        let mut act = TileActivity::for_grid(d);
        act.mark(&a, &b, d, 0.05, Vec3A::splat(0.5), &vel, vd, 0.1, 0.03, [1.0, 0.01]);
        assert!(act.active_count() > 0 && act.active_count() < t.len());
        for n in [1usize, 2, 9] {
            let mut spans = vec![[7u32, 3]; d.ny * d.nz];
            act.row_spans_near_active(d, n, &mut spans);
            for k in 0..d.nz {
                for j in 0..d.ny {
                    let [lo, hi] = spans[j + d.ny * k].map(|v| v as usize);
                    assert!(lo <= hi && hi <= d.nx, "row ({j}, {k}): span {lo}..{hi}");
                    for i in 0..d.nx {
                        // A cell within n samples (Chebyshev) of an active tile's cell.
                        let near = (0..t.len()).any(|q| {
                            let (tx, ty, tz) = (q % t.nx, (q / t.nx) % t.ny, q / t.slab());
                            let gap = |c: usize, tc: usize| {
                                let (a, b) = (tc * TILE, tc * TILE + TILE - 1);
                                if c < a {
                                    a - c
                                } else {
                                    c.saturating_sub(b)
                                }
                            };
                            act.active[q] != 0 && gap(i, tx).max(gap(j, ty)).max(gap(k, tz)) <= n
                        });
                        assert!(!near || (lo..hi).contains(&i), "n {n}: cell ({i}, {j}, {k}) near, span {lo}..{hi}");
                    }
                }
            }
        }
    }

    #[test]
    fn distance_is_chebyshev() {
        let t = Dims::new(5, 4, 3);
        let mut quiet = vec![1u8; t.len()];
        quiet[t.idx(1, 1, 1)] = 0;
        let mut dist = vec![0u8; t.len()];
        chebyshev_distance(&quiet, t, &mut dist);
        for k in 0..3usize {
            for j in 0..4usize {
                for i in 0..5usize {
                    let e = i.abs_diff(1).max(j.abs_diff(1)).max(k.abs_diff(1));
                    assert_eq!(dist[t.idx(i, j, k)] as usize, e, "({i},{j},{k})");
                }
            }
        }
    }

    /// The plain float form of the quiet test (float compares per value).
    fn mark_quiet_reference(a: &[f32], b: &[f32], d: Dims, eps: [f32; 2]) -> Vec<u8> {
        let t = tile_dims(d);
        let loud = |v: f32, e: f32| v.abs() > e || v.is_nan();
        let mut q = vec![1u8; t.len()];
        for k in 0..d.nz {
            for j in 0..d.ny {
                for i in 0..d.nx {
                    let v = d.idx(i, j, k);
                    if loud(a[v], eps[0]) || loud(b[v], eps[1]) {
                        q[t.idx(i / TILE, j / TILE, k / TILE)] = 0;
                    }
                }
            }
        }
        q
    }

    #[test]
    fn integer_quiet_test_matches_the_float_one() {
        // Partial tiles on every axis; values at, just above and below the
        // thresholds, ±0, ±inf, NaN, negatives, denormals, one per sparse tile.
        let d = Dims::new(29, 19, 21);
        let specials = [
            0.01f32,
            -0.01,
            f32::from_bits(0.01f32.to_bits() + 1),
            -f32::from_bits(0.01f32.to_bits() + 1),
            f32::from_bits(0.01f32.to_bits() - 1),
            1e-4,
            f32::from_bits(1e-4f32.to_bits() + 1),
            -0.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            1e-42,
            -3.0,
            7.5,
        ];
        let mut seed = 0x9e37_79b9u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        for trial in 0..40 {
            let (mut a, mut b) = (vec![0.0f32; d.len()], vec![0.0f32; d.len()]);
            // A few tiles get one special value each (most tiles stay 0).
            for _ in 0..12 {
                let q = rnd() as usize % d.len();
                let v = specials[rnd() as usize % specials.len()];
                if rnd() % 2 == 0 {
                    a[q] = v;
                } else {
                    b[q] = v;
                }
            }
            let eps_list = [[0.0, 0.0], [0.01, 1e-4], [-0.0, 7.5], [f32::INFINITY, 0.01], [f32::NAN, -1.0]];
            let eps = eps_list[trial % eps_list.len()];
            let mut got = vec![0u8; tile_dims(d).len()];
            mark_quiet(&a, &b, d, eps, &mut got);
            assert_eq!(got, mark_quiet_reference(&a, &b, d, eps), "trial {trial}, eps {eps:?}");
        }
    }

    #[test]
    fn downsample_with_the_quiet_test_gives_marks_flags_and_the_same_averages() {
        use crate::fluid::forces::{downsample_pair, downsample_pair_quiet};
        let mut seed = 0x1234_5677u32;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        // Coarse grids whose fine tiles are partial on every axis, and one of
        // whole tiles; both upsamplings; tiles seeded with a loud value.
        for (up, cd) in
            [(2, Dims::new(7, 5, 9)), (2, Dims::new(12, 8, 4)), (1, Dims::new(29, 19, 21)), (2, Dims::new(1, 1, 1))]
        {
            let fd = Dims::new(cd.nx * up, cd.ny * up, cd.nz * up);
            for eps in [[0.0, 0.0], [0.01, 1e-4], [f32::NAN, -1.0]] {
                let (mut a, mut b) = (vec![0.0f32; fd.len()], vec![0.0f32; fd.len()]);
                for _ in 0..6 {
                    let q = rnd() as usize % fd.len();
                    let v = [0.005f32, 0.02, -3.0, f32::NAN, 1e-5][rnd() as usize % 5];
                    if rnd() % 2 == 0 {
                        a[q] = v;
                    } else {
                        b[q] = v;
                    }
                }
                let (mut ca, mut cb) = (vec![7.0f32; cd.len()], vec![7.0f32; cd.len()]);
                let (mut ra, mut rb) = (vec![0.0f32; cd.len()], vec![0.0f32; cd.len()]);
                let mut quiet = vec![9u8; tile_dims(fd).len()];
                let test = QuietTest::new(eps);
                assert!(downsample_pair_quiet([&a, &b], fd, up, [&mut ca, &mut cb], cd, test, &mut quiet));
                downsample_pair([&a, &b], fd, up, [&mut ra, &mut rb], cd);
                assert_eq!(quiet, mark_quiet_reference(&a, &b, fd, eps), "up {up}, {cd:?}, eps {eps:?}");
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!((bits(&ca), bits(&cb)), (bits(&ra), bits(&rb)), "up {up}, {cd:?}");
            }
        }
        // Grids that do not nest: refused, nothing written.
        let (fd, cd) = (Dims::new(9, 8, 8), Dims::new(4, 4, 4));
        let (a, mut o, mut q) = (vec![1.0f32; fd.len()], vec![3.0f32; cd.len()], vec![5u8; tile_dims(fd).len()]);
        let mut o2 = o.clone();
        assert!(!downsample_pair_quiet([&a, &a], fd, 2, [&mut o, &mut o2], cd, QuietTest::new([0.0; 2]), &mut q));
        assert!(o.iter().all(|&v| v == 3.0) && q.iter().all(|&v| v == 5));
    }

    #[test]
    fn given_quiet_flags_are_used_once_and_only_with_the_same_thresholds() {
        // A loud sample the given flags do not show: a mark that uses them
        // leaves its tile (and the ring) inactive (release; a debug build
        // checks the flags and stops), one that reads the fields does not.
        let d = Dims::new(24, 24, 24);
        let mut a = vec![0.0f32; d.len()];
        a[d.idx(12, 12, 12)] = 5.0;
        let b = vec![0.0f32; d.len()];
        let vd = Dims::new(12, 12, 12);
        let vel = vec![Vec3A::ZERO; vd.len()];
        let mut act = TileActivity::for_grid(d);
        let mark = |act: &mut TileActivity, eps: [f32; 2]| {
            act.mark(&a, &b, d, 0.05, Vec3A::splat(0.5), &vel, vd, 0.1, 0.03, eps);
            act.active_count()
        };
        let eps = [1.0, 0.01];
        let loud = mark(&mut act, eps);
        assert!(loud > 0);
        act.quiet_mut().fill(1);
        act.give_quiet(eps);
        if cfg!(debug_assertions) {
            // Debug builds test given flags against the fields: wrong ones stop.
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| mark(&mut act, eps)));
            assert!(r.is_err(), "wrong given flags not caught");
        } else {
            assert_eq!(mark(&mut act, eps), 0, "given flags used");
        }
        assert_eq!(mark(&mut act, eps), loud, "only once");
        act.quiet_mut().fill(1);
        act.give_quiet([1.0, 0.02]);
        assert_eq!(mark(&mut act, eps), loud, "other thresholds: fields read");
        act.quiet_mut().fill(1);
        act.give_quiet(eps);
        act.forget_quiet();
        assert_eq!(mark(&mut act, eps), loud, "forgotten");
    }

    /// The per-tile reach, written out plainly (a reference for `local_reach`).
    fn reach_reference(t: Dims, h: f32, off: [f32; 3], vel: &[Vec3A], vd: Dims, dx: f32, dt: f32) -> Vec<u8> {
        let mut speed = vec![0.0f32; t.len()];
        let c = dx / h;
        let (vn, tn) = ([vd.nx, vd.ny, vd.nz], [t.nx, t.ny, t.nz]);
        let tab: Vec<Vec<usize>> = (0..3)
            .map(|a| {
                (0..vn[a])
                    .map(|n| ((((n as f32 + 0.5) * c - off[a]).max(0.0) as usize) / TILE).min(tn[a] - 1))
                    .collect()
            })
            .collect();
        for kc in 0..vd.nz {
            for jc in 0..vd.ny {
                for ic in 0..vd.nx {
                    let s = vel[vd.idx(ic, jc, kc)].length_squared();
                    let q = t.idx(tab[0][ic], tab[1][jc], tab[2][kc]);
                    if s > speed[q] || s.is_nan() {
                        speed[q] = s;
                    }
                }
            }
        }
        let vmax = speed.iter().fold(0.0f32, |m, &s| if s > m || s.is_nan() { s } else { m }).sqrt();
        let r1 = (0.5 * dt.abs() * vmax / dx + 2.0) * c / TILE as f32;
        if !r1.is_finite() {
            return vec![FAR; t.len()];
        }
        let mut tmp = vec![0.0; t.len()];
        dilate_max(&mut speed, &mut tmp, t, r1.ceil() as usize + 1);
        let scale = dt.abs() / h;
        speed
            .iter()
            .map(|&s| {
                let cells = scale * s.sqrt() + 2.0;
                if cells.is_finite() {
                    (cells / TILE as f32).ceil().min((FAR - 1) as f32) as u8
                } else {
                    FAR
                }
            })
            .collect()
    }

    #[test]
    fn local_reach_matches_a_plain_reference() {
        // Odd velocity grid (partial tiles, 2.5 scalar cells per velocity cell
        // so runs have 2 and 3 nodes), a fast spot, and NaN in one case.
        let (d, vd) = (Dims::new(45, 37, 29), Dims::new(18, 15, 12));
        let (h, dx, dt) = (0.04f32, 0.1f32, 0.03f32);
        let mut seed = 0x2545_f491u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        for case in 0..4 {
            let mut vel: Vec<Vec3A> = (0..vd.len()).map(|_| Vec3A::new(rnd(), rnd(), rnd()) * 0.2).collect();
            vel[vd.idx(9, 7, 5)] = Vec3A::new(0.0, 12.0 + case as f32, 0.0);
            if case == 3 {
                vel[vd.idx(3, 11, 2)].y = f32::NAN;
            }
            let mut act = TileActivity::for_grid(d);
            act.local_reach(h, Vec3A::splat(0.5), &vel, vd, dx, dt);
            let want = reach_reference(act.tiles, h, [0.5; 3], &vel, vd, dx, dt);
            assert_eq!(act.reach, want, "case {case}");
            assert!(act.reach.iter().any(|&r| r > 1), "the fast spot should widen the reach");
        }
    }

    #[test]
    fn all_quiet_grid_is_inactive_and_nan_is_loud() {
        let d = Dims::new(16, 16, 16);
        let vd = Dims::new(8, 8, 8);
        let vel = vec![Vec3A::new(1.0, 0.0, 0.0); vd.len()];
        let mut a = vec![0.0f32; d.len()];
        let b = vec![0.0f32; d.len()];
        let mut act = TileActivity::for_grid(d);
        act.mark(&a, &b, d, 0.1, Vec3A::splat(0.5), &vel, vd, 0.2, 0.01, [0.0; 2]);
        assert_eq!(act.active_count(), 0);
        a[5] = f32::NAN;
        act.mark(&a, &b, d, 0.1, Vec3A::splat(0.5), &vel, vd, 0.2, 0.01, [0.0; 2]);
        assert!(act.active[0] == 1);
    }
}
