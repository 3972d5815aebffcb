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

mod reach;
mod velocity;

use reach::{active_hull, chebyshev_distance, dilate_max, FAR};
pub use velocity::VelocityTiles;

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
            *h = active_hull(row).map_or([0, 0], |(f, l)| [f as u16, l as u16 + 1]);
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

#[cfg(test)]
mod tests;
