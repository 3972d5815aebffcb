//! Advection: MacCormack (1969) with the limiter of Selle et al. 2008, "An
//! Unconditionally Stable MacCormack Method" ([P17] §5), and an RK2 backtrace.
//!
//! For a field φ and the step dt:
//! 1. φ̂ = φⁿ(x − dt·u) — semi-Lagrangian (backward) step, at the RK2 foot p_b;
//! 2. φ̃ = φ̂(x + dt·u) — the reverse (forward) step, at the RK2 head p_f;
//! 3. φⁿ⁺¹ = φ̂ + ½(φⁿ − φ̃);
//! 4. limiter: if φⁿ⁺¹ leaves [min, max] of the eight φⁿ values the backward
//!    step interpolated from, revert to φ̂ (Selle 2008 §4); the result is finally
//!    clamped to that range, which only removes round-off (so a constant field
//!    stays bit-exactly constant).
//!
//! The traces come from the RK2 displacement fields of `trace` (computed once
//! per pass at the velocity-cell centres and interpolated; see there). T and S
//! share one trace (fused pass). The limiter bounds are taken from the corners
//! pass 1 already loads, so pass 2 only samples φ̂. Where a limiter range is a
//! single value (ambient air) the result is exactly that value, so pass 2's
//! forward trace and samples are skipped there. Gathers use the index
//! geometry of `sample::Stencil`: interior cells take a branch-free fast path,
//! only zero-ghost cells that touch the outside take the general one.
//!
//! The zero-ghost pass runs *fused* (`fused_pair`): the z-slabs are split into
//! one contiguous chunk per thread (cut to hold equal shares of the active
//! tiles), and each chunk sweeps its slabs upwards,
//! computing pass 1 of slab k + z₊ just before pass 2 of slab k, where
//! [k + z₋, k + z₊] covers every slab that pass 2 of slab k reads (from the
//! range of the forward z-displacement). φ̂ and the limiter bounds live only
//! in a per-chunk ring of R = 2ᵐ ≥ z₊ − z₋ + 1 slabs (slab k in slot k mod R,
//! slot 0 copied after slot R − 1 so the eight corners of a cell stay at fixed
//! offsets), which stays in cache instead of four full-grid arrays that went
//! to memory and back. The values computed are the same as the two-pass
//! order's, bit for bit (only where they are stored changes; the slabs on
//! both sides of a chunk seam are computed by both chunks). A range wider than
//! the largest ring falls back to the two passes over the whole grid.

use glam::{Vec3, Vec3A};
use rayon::prelude::*;

use super::grid::{balanced_cuts, fclamp, Dims};
use super::sample::{corners2, corners2_zmask, lerp8a, min_max8, Stencil};
use super::simd::{
    correct_row, face_points8, hat_row, pair_correct8, pair_hat8, row_points8, single_valued8, with_avx2, LANES,
};
use super::trace::{axis_lerp, blend_row, blend_row_soa, rk2_displacements, rk2_displacements_rows, RowLerp};
use super::velocity::MacVelocity;

pub use super::trace::TraceVelocity;

/// Where the samples of an array sit: x = (index + offset)·h.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Array dims.
    pub dims: Dims,
    /// Sample spacing, m.
    pub h: f32,
    /// Offset of sample 0 in cells (0.5 for cell centres, 0 on the face axis).
    pub offset: Vec3,
    /// 1 / h.
    pub inv_h: f32,
}

impl Layout {
    /// Layout of samples spaced `h` with sample 0 at `offset·h`.
    pub fn new(dims: Dims, h: f32, offset: Vec3) -> Self {
        Self { dims, h, offset, inv_h: 1.0 / h }
    }
}

/// The Selle 2008 combination: MacCormack value, reverted to the
/// semi-Lagrangian one when outside `[lo, hi]`, then clamped.
#[inline(always)]
pub fn selle_limit(phi_n: f32, phi_hat: f32, phi_tilde: f32, lo: f32, hi: f32) -> f32 {
    let mc = phi_hat + 0.5 * (phi_n - phi_tilde);
    let v = if mc < lo || mc > hi { phi_hat } else { mc };
    fclamp(v, lo, hi)
}

pub use super::tiles::TILE;
use super::tiles::{tile_dims, TileActivity, VelocityTiles};

/// Scratch of the advection passes, sized once for a grid (the buffers grow
/// on first use if a caller passes larger grids; the solver never does).
#[derive(Debug, Clone)]
pub struct AdvectScratch {
    /// Limiter bounds per sample of field a: [min, max].
    bounds_a: Vec<[f32; 2]>,
    /// Limiter bounds per sample of field b.
    bounds_b: Vec<[f32; 2]>,
    /// Activity tiles of the fused scalar pass (`None`: every sample computed).
    tiles: Option<TileActivity>,
    /// Quiet thresholds of the two fields of [`advect_pair`]: a tile whose
    /// samples are all within them of 0 counts as ambient (0: exact, the dense
    /// solver; see `tiles`).
    pub quiet_eps: [f32; 2],
    /// φ̂ of both fields.
    hat: [Vec<f32>; 2],
    /// Backward RK2 displacement per trace cell, trace cells.
    back: Vec<Vec3A>,
    /// Forward RK2 displacement per trace cell, trace cells.
    fwd: Vec<Vec3A>,
    /// One yz-blended displacement row per field z-slab.
    rows: Vec<Vec3A>,
    /// Per trace row: 1 when an active tile interpolates from it.
    need: Vec<u8>,
    /// Slab rings of the fused zero-ghost pass, one per chunk.
    rings: Vec<Ring>,
    /// Whether the zero-ghost pair pass runs fused through the slab rings
    /// (default; `TREEFIRE_TS_TWO_PASS=1` in the environment or `false` here
    /// selects the two passes over the whole grid — same results, for tests
    /// and benchmarks).
    pub fused: bool,
    /// Whether the last [`advect_pair`] ran fused.
    last_fused: bool,
    /// [`advect_pair`] computes the RK2 displacements on every trace row, not
    /// only on those its active tiles read, so that they can be handed to
    /// the next velocity advection ([`Self::hand_traces_to`]).
    pub all_trace_rows: bool,
    /// `back` and `fwd` already hold the RK2 displacements the next
    /// [`advect_velocity`] would compute, on every trace row (set by
    /// [`Self::hand_traces_to`]; that advection uses them and clears it).
    traces_ready: bool,
    /// Largest speed of the centred velocity the displacements in `back` and
    /// `fwd` were traced with, m s⁻¹ (NaN: unknown).
    trace_vmax: f32,
}

/// Largest slab ring of the fused pass (slabs).
const RING_MAX: usize = 16;

/// Safety margin (cells) on the forward z-displacement range: covers the
/// round-off of its interpolation, which is a convex combination.
const Z_MARGIN: f32 = 1.0 / 64.0;

/// One chunk's slab ring of the fused pass: φ̂ of both fields for
/// `RING_MAX + 1` slabs (the extra one holds the copy of slot 0), limiter
/// bounds for `RING_MAX` slabs, per slot and row whether φ̂ may be non-zero,
/// and the blended displacement rows of the two traces (x, y, z component
/// rows of `stride` values: the trace row plus [`LANES`] of padding).
#[derive(Debug, Clone)]
struct Ring {
    hat: [Vec<f32>; 2],
    bounds: [Vec<[f32; 2]>; 2],
    row_dirty: Vec<u8>,
    rows: [Vec<f32>; 2],
    stride: usize,
}

impl Ring {
    fn new(d: Dims, trace_nx: usize) -> Self {
        let (sl, stride) = (d.slab(), trace_nx + LANES);
        Self {
            hat: [vec![0.0; (RING_MAX + 1) * sl], vec![0.0; (RING_MAX + 1) * sl]],
            bounds: [vec![[0.0; 2]; RING_MAX * sl], vec![[0.0; 2]; RING_MAX * sl]],
            row_dirty: vec![1; (RING_MAX + 1) * d.ny],
            rows: [vec![0.0; 3 * stride], vec![0.0; 3 * stride]],
            stride,
        }
    }
    fn fits(&self, d: Dims, trace_nx: usize) -> bool {
        self.hat[0].len() == (RING_MAX + 1) * d.slab()
            && self.row_dirty.len() == (RING_MAX + 1) * d.ny
            && self.stride == trace_nx + LANES
    }
}

/// The x, y, z component rows of a ring's blended row buffer.
#[inline(always)]
fn soa_rows(buf: &[f32], stride: usize) -> [&[f32]; 3] {
    let (x, yz) = buf.split_at(stride);
    let (y, z) = yz.split_at(stride);
    [x, y, &z[..stride]]
}

/// Grid coordinates of the [`LANES`] samples `i0..` of row (j, k) moved by
/// `sign ×` the displacement interpolated from the component rows `row`:
/// AVX2 when it can, else the same values from [`RowLerp::at_soa`].
#[inline(always)]
#[allow(clippy::needless_range_loop)] // p indexes three coordinate arrays
fn seg_points_soa(rl: &RowLerp, row: [&[f32]; 3], i0: usize, j: usize, k: usize, sign: f32) -> [[f32; LANES]; 3] {
    let mut g = [[0.0; LANES]; 3];
    if row_points8(rl, row, i0, j, k, sign, &mut g) {
        return g;
    }
    for p in 0..LANES {
        let i = i0 + p;
        let v = Vec3A::new(i as f32, j as f32, k as f32);
        let d = rl.at_soa(row, i);
        let q = if sign < 0.0 { v - d } else { v + d };
        (g[0][p], g[1][p], g[2][p]) = (q.x, q.y, q.z);
    }
    g
}

/// Grows the fused pass's rings to `count` for a grid of `d` samples (only
/// allocates when too few or sized for another grid).
fn reserve_rings(rings: &mut Vec<Ring>, d: Dims, trace_nx: usize, count: usize) {
    if rings.first().is_some_and(|r| !r.fits(d, trace_nx)) {
        rings.clear();
    }
    while rings.len() < count {
        rings.push(Ring::new(d, trace_nx));
    }
}

/// `TREEFIRE_TS_TWO_PASS` (read once): the default of [`AdvectScratch::fused`].
fn fused_default() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| !std::env::var_os("TREEFIRE_TS_TWO_PASS").is_some_and(|v| !v.is_empty() && v != "0"))
}

impl AdvectScratch {
    /// Scratch for one grid of `dims` samples, including the activity tiles of
    /// the fused scalar pass.
    pub fn for_grid(dims: Dims) -> Self {
        let mut s = Self::new(dims.len());
        s.tiles = Some(TileActivity::for_grid(dims));
        s
    }

    /// [`Self::for_grid`] with the trace buffers for a velocity grid of
    /// `trace` cells preallocated (so no step allocates).
    pub fn for_grids(dims: Dims, trace: Dims) -> Self {
        let mut s = Self::for_grid(dims);
        s.reserve(trace.len(), dims.nz * trace.nx, 0);
        s.need = vec![0; trace.ny * trace.nz];
        reserve_rings(&mut s.rings, dims, trace.nx, rayon::current_num_threads().max(2));
        s
    }

    /// Makes sure the fused T/S pass has a slab ring for each of `chunks`
    /// chunks, on a grid of `dims` samples traced with a velocity grid
    /// `trace_nx` cells wide. Allocates: call it outside the step
    /// ([`Self::for_grids`] does it for the threads of the current pool; a step
    /// in a bigger pool shares the rings it has, with the same result).
    pub fn reserve_fused_rings(&mut self, dims: Dims, trace_nx: usize, chunks: usize) {
        reserve_rings(&mut self.rings, dims, trace_nx, chunks);
    }

    /// Scratch that computes every sample (no activity tiles); the reference
    /// the tiled pass is tested against.
    pub fn without_tiles(len: usize) -> Self {
        Self::new(len)
    }

    /// Scratch for arrays of up to `len` values, without activity tiles
    /// (every sample computed; [`Self::for_grid`] adds them).
    pub fn new(len: usize) -> Self {
        Self {
            bounds_a: vec![[0.0; 2]; len],
            bounds_b: vec![[0.0; 2]; len],
            tiles: None,
            quiet_eps: [0.0; 2],
            hat: [vec![0.0; len], vec![0.0; len]],
            back: Vec::new(),
            fwd: Vec::new(),
            rows: Vec::new(),
            need: Vec::new(),
            rings: Vec::new(),
            fused: fused_default(),
            last_fused: false,
            all_trace_rows: false,
            traces_ready: false,
            trace_vmax: f32::NAN,
        }
    }

    /// Whether the last [`advect_pair`] ran the fused slab-ring pass (false:
    /// the two passes over the whole grid).
    pub fn last_pass_fused(&self) -> bool {
        self.last_fused
    }

    /// The activity tiles of the last [`advect_pair`] (`None` without tiles).
    pub fn activity(&self) -> Option<&TileActivity> {
        self.tiles.as_ref()
    }

    /// The activity tiles, to give the next [`advect_pair`] its quiet flags
    /// ([`TileActivity::give_quiet`]).
    pub fn activity_mut(&mut self) -> Option<&mut TileActivity> {
        self.tiles.as_mut()
    }

    /// Gives this scratch's RK2 displacements of the last [`advect_pair`] to
    /// `next`, the scratch of an [`advect_velocity`] that would trace the
    /// same centred velocity over the same dt (the fire step: the velocity
    /// the scalars were traced with is the next step's velocity, unless an
    /// emitter or a caller changes it in between). Requires
    /// [`Self::all_trace_rows`] in the last pass; the buffers are swapped, not
    /// copied, and `next` skips its RK2 evaluation once. The caller answers
    /// for the velocity and dt being the same; [`Self::drop_traces`] takes
    /// the hand-over back.
    pub fn hand_traces_to(&mut self, next: &mut AdvectScratch) {
        assert!(self.all_trace_rows, "hand_traces_to needs all_trace_rows in the last pass");
        std::mem::swap(&mut self.back, &mut next.back);
        std::mem::swap(&mut self.fwd, &mut next.fwd);
        next.traces_ready = true;
        next.trace_vmax = self.trace_vmax;
    }

    /// Largest speed of the centred velocity that the handed-over
    /// displacements were traced with (from the activity tiles' node scan),
    /// m s⁻¹; NaN when unknown.
    pub fn traces_max_speed(&self) -> f32 {
        self.trace_vmax
    }

    /// Recomputes the handed-over displacements on the trace rows (j, k)
    /// with `rows[j + ny·k] != 0`, for a velocity `tv` that differs from the
    /// traced one only where those rows' RK2 stencils read (the caller's
    /// bound); the other rows keep their values.
    pub fn refresh_traces(&mut self, tv: TraceVelocity, dt: f32, rows: &[u8]) {
        rk2_displacements_rows(tv, dt, &mut self.back, &mut self.fwd, Some(rows));
    }

    /// Forgets displacements handed over by [`Self::hand_traces_to`] (the
    /// velocity changed): the next [`advect_velocity`] computes its own.
    pub fn drop_traces(&mut self) {
        self.traces_ready = false;
    }

    /// Whether displacements were handed over and not used or dropped yet.
    pub fn traces_ready(&self) -> bool {
        self.traces_ready
    }

    /// Scratch for [`advect_velocity`] on a velocity grid of `dims` cells.
    pub fn for_velocity(dims: Dims) -> Self {
        let faces = (dims.nx + 1) * (dims.ny + 1) * (dims.nz + 1);
        let mut s = Self::without_tiles(0);
        s.bounds_a = vec![[0.0; 2]; faces];
        s.hat[0] = vec![0.0; faces];
        s.reserve(dims.len(), 0, 0);
        s
    }

    /// Grows the buffers to `trace` displacements, `rows` blended row values
    /// and `len` samples (only allocates when a buffer is too small).
    fn reserve(&mut self, trace: usize, rows: usize, len: usize) {
        let grow = |v: &mut Vec<Vec3A>, n: usize| {
            if v.len() < n {
                v.resize(n, Vec3A::ZERO);
            }
        };
        grow(&mut self.back, trace);
        grow(&mut self.fwd, trace);
        grow(&mut self.rows, rows);
        for b in [&mut self.bounds_a, &mut self.bounds_b] {
            if b.len() < len {
                b.resize(len, [0.0; 2]);
            }
        }
        for h in &mut self.hat {
            if h.len() < len {
                h.resize(len, 0.0);
            }
        }
    }
}

/// Advects two fields on the same layout with one shared trace (T and S).
/// `zero_ghost` selects the boundary: true reads 0 outside (scalars stored as
/// excess over ambient), false clamps (velocity components).
#[allow(clippy::too_many_arguments)]
pub fn advect_pair(
    tv: TraceVelocity,
    lay: Layout,
    dt: f32,
    a: &[f32],
    b: &[f32],
    a_out: &mut [f32],
    b_out: &mut [f32],
    s: &mut AdvectScratch,
    zero_ghost: bool,
) {
    if zero_ghost {
        advect_pair_impl::<true>(tv, lay, dt, a, b, a_out, b_out, s)
    } else {
        advect_pair_impl::<false>(tv, lay, dt, a, b, a_out, b_out, s)
    }
}

/// Corners of both fields around field-grid coordinate `g` and the fractions:
/// the branch-free gather inside, the general one (zero ghosts) at the border.
#[inline(always)]
fn corners_pair<const Z: bool>(st: &Stencil, a: &[f32], b: &[f32], g: Vec3A) -> ([f32; 8], [f32; 8], Vec3A) {
    if Z {
        match st.inner_cell(g) {
            Some((q, t)) => (st.gather(a, q), st.gather(b, q), t),
            None => {
                let (ca, cb, t) = corners2::<true>(a, b, st.dims(), Vec3::from(g));
                (ca, cb, Vec3A::from(t))
            }
        }
    } else {
        let (q, t) = st.clamped_cell(g);
        (st.gather(a, q), st.gather(b, q), t)
    }
}

/// Marks in `need` (one flag per trace row (j, k)) the trace rows that
/// [`blend_row`] reads for some field row (j, k) holding an active tile.
fn need_rows(lay: &Layout, tv: &TraceVelocity, tiles: Dims, active: &[u8], need: &mut Vec<u8>) {
    let (d, td) = (lay.dims, tv.dims);
    need.clear();
    need.resize(td.ny * td.nz, 0);
    let span = |t: usize, n_field: usize, n_trace: usize, off: f32| {
        let c = lay.h * tv.inv_dx;
        let lo = ((t * TILE) as f32 + off) * c - 0.5;
        let hi = (((t + 1) * TILE).min(n_field) as f32 - 1.0 + off) * c - 0.5;
        let (a, _) = axis_lerp(lo, n_trace);
        let (b, _) = axis_lerp(hi, n_trace);
        a..=(b + 1).min(n_trace - 1)
    };
    for tz in 0..tiles.nz {
        for ty in 0..tiles.ny {
            let r = tiles.nx * (ty + tiles.ny * tz);
            if active[r..r + tiles.nx].iter().all(|&a| a == 0) {
                continue;
            }
            for k in span(tz, d.nz, td.nz, lay.offset.z) {
                for j in span(ty, d.ny, td.ny, lay.offset.y) {
                    need[j + td.ny * k] = 1;
                }
            }
        }
    }
}

/// Grid coordinates of the [`LANES`] field samples `i0..` of row (j, k),
/// moved by `sign ×` the interpolated displacement of the blended `row`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // p indexes three coordinate arrays
fn seg_points(rl: &RowLerp, row: &[Vec3A], i0: usize, j: usize, k: usize, sign: f32) -> [[f32; LANES]; 3] {
    let mut g = [[0.0; LANES]; 3];
    for p in 0..LANES {
        let i = i0 + p;
        let v = Vec3A::new(i as f32, j as f32, k as f32);
        let q = if sign < 0.0 { v - rl.at(row, i) } else { v + rl.at(row, i) };
        (g[0][p], g[1][p], g[2][p]) = (q.x, q.y, q.z);
    }
    g
}

/// Grid coordinates (j, k) of row (j, k) of `lay` on the trace grid.
#[inline(always)]
fn trace_yz(lay: &Layout, tv: &TraceVelocity, j: usize, k: usize) -> (f32, f32) {
    let c = lay.h * tv.inv_dx;
    ((j as f32 + lay.offset.y) * c - 0.5, (k as f32 + lay.offset.z) * c - 0.5)
}

#[allow(clippy::too_many_arguments)]
fn advect_pair_impl<const Z: bool>(
    tv: TraceVelocity,
    lay: Layout,
    dt: f32,
    a: &[f32],
    b: &[f32],
    a_out: &mut [f32],
    b_out: &mut [f32],
    s: &mut AdvectScratch,
) {
    let d = lay.dims;
    let (n, sl, td) = (d.len(), d.slab(), tv.dims);
    s.reserve(td.len(), d.nz * td.nx, n);
    // Activity tiles (zero-ghost scalars only; see `tiles` for the reach bound).
    let tiles = tile_dims(d);
    let eps = s.quiet_eps;
    let (act, dirty) = match &mut s.tiles {
        Some(t) if Z && t.fits(d) => {
            t.mark(a, b, d, lay.h, Vec3A::from(lay.offset), tv.vel, td, tv.dx, dt, eps);
            s.trace_vmax = t.max_speed();
            (Some(&t.active[..]), Some(&mut t.hat_dirty))
        }
        _ => {
            s.trace_vmax = f32::NAN;
            (None, None)
        }
    };
    let dirty_old = dirty.as_deref().map(|v| &v[..]);
    // RK2 displacements, only on the trace rows that active tiles interpolate
    // from (every row when they are handed on to the velocity advection).
    match act {
        Some(active) => {
            need_rows(&lay, &tv, tiles, active, &mut s.need);
            let need = (!s.all_trace_rows).then_some(&s.need[..]);
            rk2_displacements_rows(tv, dt, &mut s.back, &mut s.fwd, need);
        }
        None => rk2_displacements(tv, dt, &mut s.back, &mut s.fwd),
    }
    let st = Stencil::new(d);
    let rl = RowLerp::new(lay.h, lay.offset.x, tv.dx, td.nx);
    let scale = tv.dx * lay.inv_h;
    s.last_fused = false;
    if Z && s.fused {
        let need = act.map(|_| &s.need[..]);
        if let Some((zlo, zhi)) = fwd_z_window(&s.fwd[..td.len()], td, need, scale) {
            let r = ((zhi - zlo + 1) as usize).next_power_of_two().max(2);
            // The rings are made with the scratch (one per thread of the pool it
            // was built in); a bigger pool shares them in fewer chunks, and rings
            // for another grid fall back to the two passes: the step never
            // allocates. The chunking does not change the result.
            let chunks = rayon::current_num_threads().clamp(1, d.nz).min(s.rings.len());
            if r <= RING_MAX && chunks > 0 && s.rings[0].fits(d, td.nx) {
                let back = &s.back[..td.len()];
                let fwd = &s.fwd[..td.len()];
                let cx = PairCtx { lay, tv, st, rl, scale, tiles, act, a, b, back, fwd };
                fused_pair(&cx, (zlo, zhi), r, &mut s.rings[..chunks], a_out, b_out);
                s.last_fused = true;
                return;
            }
        }
    }
    let is_active = |j: usize, k: usize, seg: usize| {
        act.is_none_or(|a| a[seg + tiles.nx * (j / TILE + tiles.ny * (k / TILE))] != 0)
    };
    let tile_row = |j: usize, k: usize| {
        let r = tiles.nx * (j / TILE + tiles.ny * (k / TILE));
        r..r + tiles.nx
    };
    let row_active = |j: usize, k: usize| act.is_none_or(|a| a[tile_row(j, k)].contains(&1));
    let row_dirty = |j: usize, k: usize| dirty_old.is_none_or(|a| a[tile_row(j, k)].contains(&1));
    let (back, fwd) = (&s.back[..td.len()], &s.fwd[..td.len()]);
    let [ha, hb] = &mut s.hat;
    let (ba, bb, ha, hb) = (&mut s.bounds_a[..n], &mut s.bounds_b[..n], &mut ha[..n], &mut hb[..n]);
    let rows = &mut s.rows[..d.nz * td.nx];
    // Pass 1: backward semi-Lagrangian step and limiter bounds.
    ba.par_chunks_mut(sl)
        .zip(bb.par_chunks_mut(sl))
        .zip(ha.par_chunks_mut(sl).zip(hb.par_chunks_mut(sl)))
        .zip(rows.par_chunks_mut(td.nx))
        .enumerate()
        .for_each(|(k, (((bas, bbs), (has, hbs)), row))| {
            for j in 0..d.ny {
                let r0 = j * d.nx;
                if !row_active(j, k) && !row_dirty(j, k) {
                    continue;
                }
                let mut blended = false;
                for seg in 0..tiles.nx {
                    let (i0, i1) = (seg * TILE, ((seg + 1) * TILE).min(d.nx));
                    if !is_active(j, k, seg) {
                        // φ̂ is 0 here; only a tile active when φ̂ was last written needs the fill.
                        if dirty_old.is_none_or(|v| v[seg + tiles.nx * (j / TILE + tiles.ny * (k / TILE))] != 0) {
                            has[r0 + i0..r0 + i1].fill(0.0);
                            hbs[r0 + i0..r0 + i1].fill(0.0);
                        }
                        continue;
                    }
                    if !blended {
                        let (gy, gz) = trace_yz(&lay, &tv, j, k);
                        blend_row(back, td, gy, gz, scale, row);
                        blended = true;
                    }
                    if Z && i1 - i0 == LANES {
                        let g = seg_points(&rl, row, i0, j, k, -1.0);
                        let r = r0 + i0..r0 + i1;
                        let (x, y) = (&mut bas[r.clone()], &mut bbs[r.clone()]);
                        if pair_hat8(&st, a, b, &g, &mut has[r.clone()], &mut hbs[r], x, y) {
                            continue;
                        }
                    }
                    for i in i0..i1 {
                        let g = Vec3A::new(i as f32, j as f32, k as f32) - rl.at(row, i);
                        let (ca, cb, t) = corners_pair::<Z>(&st, a, b, g);
                        let ((alo, ahi), (blo, bhi)) = (min_max8(&ca), min_max8(&cb));
                        bas[r0 + i] = [alo, ahi];
                        bbs[r0 + i] = [blo, bhi];
                        has[r0 + i] = lerp8a(&ca, t);
                        hbs[r0 + i] = lerp8a(&cb, t);
                    }
                }
            }
        });
    if let (Some(a), Some(d)) = (act, dirty) {
        d.copy_from_slice(a);
    }
    let (ba, bb, ha, hb) = (&*ba, &*bb, &*ha, &*hb);
    // Pass 2: sample φ̂ at the head, MacCormack correction, Selle limiter.
    // Where both limiter ranges are a single value (quiet, ambient air: most
    // of the box) the result is that value whatever φ̃ is: no head trace.
    a_out[..n]
        .par_chunks_mut(sl)
        .zip(b_out[..n].par_chunks_mut(sl))
        .zip(rows.par_chunks_mut(td.nx))
        .enumerate()
        .for_each(|(k, ((ao, bo), row))| {
            for j in 0..d.ny {
                let r0 = j * d.nx;
                if !row_active(j, k) {
                    ao[r0..r0 + d.nx].fill(0.0);
                    bo[r0..r0 + d.nx].fill(0.0);
                    continue;
                }
                let mut blended = false;
                for seg in 0..tiles.nx {
                    let (i0, i1) = (seg * TILE, ((seg + 1) * TILE).min(d.nx));
                    if !is_active(j, k, seg) {
                        ao[r0 + i0..r0 + i1].fill(0.0);
                        bo[r0 + i0..r0 + i1].fill(0.0);
                        continue;
                    }
                    if Z && i1 - i0 == LANES {
                        let q = k * sl + r0 + i0..k * sl + r0 + i1;
                        let (bqa, bqb) = (&ba[q.clone()], &bb[q.clone()]);
                        if single_valued8(bqa, bqb, &mut ao[r0 + i0..r0 + i1], &mut bo[r0 + i0..r0 + i1]) {
                            continue;
                        }
                        if !blended {
                            let (gy, gz) = trace_yz(&lay, &tv, j, k);
                            blend_row(fwd, td, gy, gz, scale, row);
                            blended = true;
                        }
                        let g = seg_points(&rl, row, i0, j, k, 1.0);
                        let (oa, ob) = (&mut ao[r0 + i0..r0 + i1], &mut bo[r0 + i0..r0 + i1]);
                        let (n2, h2) = ([&a[q.clone()], &b[q.clone()]], [&ha[q.clone()], &hb[q]]);
                        if pair_correct8(&st, ha, hb, &g, n2, h2, [bqa, bqb], [oa, ob], usize::MAX) {
                            continue;
                        }
                    }
                    for i in i0..i1 {
                        let q = k * sl + r0 + i;
                        let ([alo, ahi], [blo, bhi]) = (ba[q], bb[q]);
                        if alo == ahi && blo == bhi {
                            (ao[r0 + i], bo[r0 + i]) = (alo, blo);
                            continue;
                        }
                        if !blended {
                            let (gy, gz) = trace_yz(&lay, &tv, j, k);
                            blend_row(fwd, td, gy, gz, scale, row);
                            blended = true;
                        }
                        let g = Vec3A::new(i as f32, j as f32, k as f32) + rl.at(row, i);
                        let (ca, cb, t) = corners_pair::<Z>(&st, ha, hb, g);
                        ao[r0 + i] = selle_limit(a[q], ha[q], lerp8a(&ca, t), alo, ahi);
                        bo[r0 + i] = selle_limit(b[q], hb[q], lerp8a(&cb, t), blo, bhi);
                    }
                }
            }
        });
}

/// Slab window of pass 2: slab k reads φ̂ and bounds of slabs
/// `k + zlo ..= k + zhi` only, from the range of the forward z-displacement
/// (`fwd` in trace cells, ×`scale` field cells) over the trace rows pass 2
/// uses (`need`, all when `None`). `None` when a displacement is not finite.
fn fwd_z_window(fwd: &[Vec3A], td: Dims, need: Option<&[u8]>, scale: f32) -> Option<(isize, isize)> {
    let (lo, hi) = fwd
        .par_chunks(td.nx)
        .enumerate()
        .filter(|(r, _)| need.is_none_or(|m| m[*r] != 0))
        .map(|(_, row)| row.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), v| (l.min(v.z), h.max(v.z))))
        .reduce(|| (f32::INFINITY, f32::NEG_INFINITY), |x, y| (x.0.min(y.0), x.1.max(y.1)));
    if lo > hi {
        return Some((0, 1)); // nothing traced
    }
    let (lo, hi) = ((lo * scale - Z_MARGIN).floor(), (hi * scale + Z_MARGIN).floor());
    // Rejects NaN and ranges no ring holds (and keeps the casts exact).
    if !(lo > -(RING_MAX as f32) && hi < RING_MAX as f32) {
        return None;
    }
    // The cell's own slab, the head cell's base slab and the one above it.
    Some(((lo as isize).min(0), (hi as isize + 1).max(0)))
}

/// What both fused passes read.
struct PairCtx<'a> {
    lay: Layout,
    tv: TraceVelocity<'a>,
    st: Stencil,
    rl: RowLerp,
    scale: f32,
    tiles: Dims,
    act: Option<&'a [u8]>,
    a: &'a [f32],
    b: &'a [f32],
    back: &'a [Vec3A],
    fwd: &'a [Vec3A],
}

impl PairCtx<'_> {
    /// Whether tile segment `seg` of row (j, k) is computed.
    #[inline(always)]
    fn is_active(&self, j: usize, k: usize, seg: usize) -> bool {
        let t = self.tiles;
        self.act.is_none_or(|a| a[seg + t.nx * (j / TILE + t.ny * (k / TILE))] != 0)
    }
    /// Whether some segment of row (j, k) is computed.
    #[inline(always)]
    fn row_active(&self, j: usize, k: usize) -> bool {
        let t = self.tiles;
        let r = t.nx * (j / TILE + t.ny * (k / TILE));
        self.act.is_none_or(|a| a[r..r + t.nx].contains(&1))
    }
    /// Blends row (j, k) of displacement field `disp` into the component
    /// rows of `buf` (stride `stride`).
    #[inline(always)]
    fn blend(&self, disp: &[Vec3A], j: usize, k: usize, buf: &mut [f32], stride: usize) {
        let (gy, gz) = trace_yz(&self.lay, &self.tv, j, k);
        let (x, yz) = buf.split_at_mut(stride);
        let (y, z) = yz.split_at_mut(stride);
        blend_row_soa(disp, self.tv.dims, gy, gz, self.scale, [x, y, z]);
    }
}

/// Most chunks of the fused pass (more rings share the work of this many).
const FUSED_MAX_CHUNKS: usize = 64;

/// Relative cost of a slab's active tile against an inactive one in the
/// fused pass (traced and interpolated against written as 0): the chunk
/// cuts balance active tiles, with the inactive ones as a small base.
const ACTIVE_TILE_WEIGHT: u64 = 64;

/// The fused zero-ghost pair pass (module doc): one upward sweep per chunk of
/// slabs, pass 1 running `zhi` slabs ahead of pass 2 in the chunk's ring of
/// `r` slots (a power of two ≥ zhi − zlo + 1). The chunks are contiguous
/// runs of slabs cut so that each holds about the same number of active
/// tiles (the plume fills the box unevenly: equal slab counts left one of
/// two threads waiting 10-25 % of the pass in the Fig. 1 scene); where the
/// cuts fall does not change the values.
fn fused_pair(
    cx: &PairCtx,
    (zlo, zhi): (isize, isize),
    r: usize,
    rings: &mut [Ring],
    a_out: &mut [f32],
    b_out: &mut [f32],
) {
    let d = cx.lay.dims;
    let n = d.len();
    let chunks = rings.len().clamp(1, FUSED_MAX_CHUNKS).min(d.nz);
    let t = cx.tiles;
    // Work of slab k: its tile slab's active tiles, weighted, plus all its tiles.
    let work = |k: usize| {
        let tz = k / TILE;
        let active =
            cx.act.map_or(t.slab(), |a| a[tz * t.slab()..(tz + 1) * t.slab()].iter().filter(|&&x| x != 0).count());
        active as u64 * ACTIVE_TILE_WEIGHT + t.slab() as u64
    };
    let mut cuts = [0usize; FUSED_MAX_CHUNKS + 1];
    balanced_cuts(d.nz, work, chunks, &mut cuts[..=chunks]);
    fused_chunks(cx, (zlo, zhi), r, &mut rings[..chunks], &mut a_out[..n], &mut b_out[..n], &cuts[..=chunks]);
}

/// Runs the chunks of slabs `cuts[c]..cuts[c + 1]` of [`fused_pair`], one ring
/// each, side by side; `ao`, `bo` start at slab `cuts[0]`.
fn fused_chunks(
    cx: &PairCtx,
    z: (isize, isize),
    r: usize,
    rings: &mut [Ring],
    ao: &mut [f32],
    bo: &mut [f32],
    cuts: &[usize],
) {
    let sl = cx.lay.dims.slab();
    if cuts.len() > 2 {
        let mid = cuts.len() / 2;
        let at = (cuts[mid] - cuts[0]) * sl;
        let (al, ar) = ao.split_at_mut(at);
        let (bl, br) = bo.split_at_mut(at);
        let (rl, rr) = rings.split_at_mut(mid);
        rayon::join(
            || fused_chunks(cx, z, r, rl, al, bl, &cuts[..=mid]),
            || fused_chunks(cx, z, r, rr, ar, br, &cuts[mid..]),
        );
        return;
    }
    let (d, (zlo, zhi), ring) = (cx.lay.dims, z, &mut rings[0]);
    let (k0, k1) = (cuts[0], cuts[1]);
    with_avx2!(|| {
        let mut next = (k0 as isize + zlo).max(0) as usize;
        for k in k0..k1 {
            let top = ((k as isize + zhi) as usize).min(d.nz - 1);
            while next <= top {
                ring_pass1(cx, ring, next, r);
                next += 1;
            }
            let o = (k - k0) * sl..(k - k0 + 1) * sl;
            ring_pass2(cx, ring, k, r - 1, &mut ao[o.clone()], &mut bo[o]);
        }
    })
}

/// Pass 1 of slab k into ring slot k mod r: φ̂ and the limiter bounds of the
/// active segments, 0 in φ̂ elsewhere (only where the slot may hold non-zero
/// values); slot 0 is then copied to slot r.
#[allow(clippy::needless_range_loop)] // j indexes rows of four arrays and the flags
#[inline(always)] // into both copies of `fused_pair`'s AVX2 region
fn ring_pass1(cx: &PairCtx, ring: &mut Ring, k: usize, r: usize) {
    let d = cx.lay.dims;
    let (sl, nx, slot) = (d.slab(), d.nx, k & (r - 1));
    let Ring { hat: [ha, hb], bounds: [ba, bb], row_dirty, rows: [row, _], stride } = ring;
    let stride = *stride;
    let o = slot * sl..(slot + 1) * sl;
    let (has, hbs, bas, bbs) = (&mut ha[o.clone()], &mut hb[o.clone()], &mut ba[o.clone()], &mut bb[o]);
    let dirty = &mut row_dirty[slot * d.ny..(slot + 1) * d.ny];
    let (st, a, b) = (&cx.st, cx.a, cx.b);
    for j in 0..d.ny {
        let r0 = j * nx;
        if !cx.row_active(j, k) {
            if dirty[j] != 0 {
                has[r0..r0 + nx].fill(0.0);
                hbs[r0..r0 + nx].fill(0.0);
                dirty[j] = 0;
            }
            continue;
        }
        dirty[j] = 1;
        let mut blended = false;
        for seg in 0..cx.tiles.nx {
            let (i0, i1) = (seg * TILE, ((seg + 1) * TILE).min(nx));
            if !cx.is_active(j, k, seg) {
                zero_seg(&mut has[r0 + i0..r0 + i1]);
                zero_seg(&mut hbs[r0 + i0..r0 + i1]);
                continue;
            }
            if !blended {
                cx.blend(cx.back, j, k, row, stride);
                blended = true;
            }
            if i1 - i0 == LANES {
                let g = seg_points_soa(&cx.rl, soa_rows(row, stride), i0, j, k, -1.0);
                let q = r0 + i0..r0 + i1;
                let (x, y) = (&mut bas[q.clone()], &mut bbs[q.clone()]);
                if pair_hat8(st, a, b, &g, &mut has[q.clone()], &mut hbs[q], x, y) {
                    continue;
                }
            }
            for i in i0..i1 {
                let g = Vec3A::new(i as f32, j as f32, k as f32) - cx.rl.at_soa(soa_rows(row, stride), i);
                let (ca, cb, t) = corners_pair::<true>(st, a, b, g);
                let ((alo, ahi), (blo, bhi)) = (min_max8(&ca), min_max8(&cb));
                bas[r0 + i] = [alo, ahi];
                bbs[r0 + i] = [blo, bhi];
                has[r0 + i] = lerp8a(&ca, t);
                hbs[r0 + i] = lerp8a(&cb, t);
            }
        }
    }
    if slot == 0 {
        let (top, src) = (r * d.ny, &mut row_dirty[..]);
        for j in 0..d.ny {
            if src[j] != 0 || src[top + j] != 0 {
                let (o, c) = (j * nx, r * sl + j * nx);
                ha.copy_within(o..o + nx, c);
                hb.copy_within(o..o + nx, c);
                src[top + j] = src[j];
            }
        }
    }
}

/// Writes 0 into a tile segment: inline stores for a whole segment (a call
/// to `memset` per 32 bytes cost more than the stores), `fill` otherwise.
#[inline(always)]
fn zero_seg(s: &mut [f32]) {
    if s.len() == TILE {
        s.copy_from_slice(&[0.0; TILE]);
    } else {
        s.fill(0.0);
    }
}

/// Corners of both ring fields around `g` (slab k of the grid in ring slab
/// `k & zmask`) and the fractions, zero outside the grid.
#[inline(always)]
fn ring_corners(st: &Stencil, ra: &[f32], rb: &[f32], g: Vec3A, zmask: usize) -> ([f32; 8], [f32; 8], Vec3A) {
    match st.inner_cell(g) {
        Some((q, t)) => {
            let sl = st.dims().slab();
            let k = q / sl;
            let q = q - k * sl + (k & zmask) * sl;
            (st.gather(ra, q), st.gather(rb, q), t)
        }
        None => corners2_zmask(ra, rb, st.dims(), g, zmask),
    }
}

/// Pass 2 of slab k (ring slot `k & zmask`) into the output slabs `ao`, `bo`.
#[inline(always)] // into both copies of `fused_pair`'s AVX2 region
fn ring_pass2(cx: &PairCtx, ring: &mut Ring, k: usize, zmask: usize, ao: &mut [f32], bo: &mut [f32]) {
    let d = cx.lay.dims;
    let (sl, nx) = (d.slab(), d.nx);
    let Ring { hat: [ra, rb], bounds: [ba, bb], rows: [_, row], stride, .. } = ring;
    let stride = *stride;
    let (ra, rb) = (&ra[..], &rb[..]);
    let o = (k & zmask) * sl..((k & zmask) + 1) * sl;
    let (ha, hb, ba, bb) = (&ra[o.clone()], &rb[o.clone()], &ba[o.clone()], &bb[o]);
    let (st, a, b) = (&cx.st, &cx.a[k * sl..(k + 1) * sl], &cx.b[k * sl..(k + 1) * sl]);
    for j in 0..d.ny {
        let r0 = j * nx;
        if !cx.row_active(j, k) {
            ao[r0..r0 + nx].fill(0.0);
            bo[r0..r0 + nx].fill(0.0);
            continue;
        }
        let mut blended = false;
        for seg in 0..cx.tiles.nx {
            let (i0, i1) = (seg * TILE, ((seg + 1) * TILE).min(nx));
            if !cx.is_active(j, k, seg) {
                zero_seg(&mut ao[r0 + i0..r0 + i1]);
                zero_seg(&mut bo[r0 + i0..r0 + i1]);
                continue;
            }
            let q = r0 + i0..r0 + i1;
            if i1 - i0 == LANES {
                let (bqa, bqb) = (&ba[q.clone()], &bb[q.clone()]);
                if single_valued8(bqa, bqb, &mut ao[q.clone()], &mut bo[q.clone()]) {
                    continue;
                }
                if !blended {
                    cx.blend(cx.fwd, j, k, row, stride);
                    blended = true;
                }
                let g = seg_points_soa(&cx.rl, soa_rows(row, stride), i0, j, k, 1.0);
                let (n2, h2) = ([&a[q.clone()], &b[q.clone()]], [&ha[q.clone()], &hb[q.clone()]]);
                let (oa, ob) = (&mut ao[q.clone()], &mut bo[q.clone()]);
                if pair_correct8(st, ra, rb, &g, n2, h2, [bqa, bqb], [oa, ob], zmask) {
                    continue;
                }
            }
            for i in q {
                let ([alo, ahi], [blo, bhi]) = (ba[i], bb[i]);
                if alo == ahi && blo == bhi {
                    (ao[i], bo[i]) = (alo, blo);
                    continue;
                }
                if !blended {
                    cx.blend(cx.fwd, j, k, row, stride);
                    blended = true;
                }
                let g = Vec3A::new((i - r0) as f32, j as f32, k as f32) + cx.rl.at_soa(soa_rows(row, stride), i - r0);
                let (ca, cb, t) = ring_corners(st, ra, rb, g, zmask);
                ao[i] = selle_limit(a[i], ha[i], lerp8a(&ca, t), alo, ahi);
                bo[i] = selle_limit(b[i], hb[i], lerp8a(&cb, t), blo, bhi);
            }
        }
    }
}

/// Advects the MAC velocity `src` into `dst` (MacCormack + Selle limiter on
/// each component, clamped boundary), traced with the centred velocity `tv`
/// on the velocity grid. The RK2 displacements are computed once for the
/// three components; a face takes the mean of the two cells beside it.
///
/// With velocity tiles (`vt`, see `tiles::VelocityTiles`) only the faces in
/// the spans of active tiles are traced; the others are written as exactly 0
/// (their φ̂ too, which the corrector may sample), and the RK2 displacements
/// are only evaluated on the rows those faces read.
pub fn advect_velocity(
    tv: TraceVelocity,
    dt: f32,
    src: &MacVelocity,
    dst: &mut MacVelocity,
    s: &mut AdvectScratch,
    vt: Option<&VelocityTiles>,
) {
    let td = tv.dims;
    let faces = (td.nx + 1) * (td.ny + 1) * (td.nz + 1);
    s.reserve(td.len(), 0, 0);
    if s.bounds_a.len() < faces {
        s.bounds_a.resize(faces, [0.0; 2]);
    }
    if s.hat[0].len() < faces {
        s.hat[0].resize(faces, 0.0);
    }
    if !std::mem::take(&mut s.traces_ready) {
        rk2_displacements_rows(tv, dt, &mut s.back, &mut s.fwd, vt.map(|v| v.trace_rows()));
    }
    // φ̂ of field a is overwritten here: a later tiled pass must refill it.
    if let Some(t) = &mut s.tiles {
        t.hat_dirty.fill(1);
    }
    for axis in 0..3 {
        let (a, out) = (src.component(axis), dst.component_mut(axis));
        match axis {
            0 => advect_faces::<0>(td, a, out, &s.back, &s.fwd, &mut s.bounds_a, &mut s.hat[0], vt),
            1 => advect_faces::<1>(td, a, out, &s.back, &s.fwd, &mut s.bounds_a, &mut s.hat[0], vt),
            _ => advect_faces::<2>(td, a, out, &s.back, &s.fwd, &mut s.bounds_a, &mut s.hat[0], vt),
        }
    }
}

/// Faces `lo..hi` of face row (j, k) of axis `A` that are stepped: the span
/// of the cell row the faces belong to (a face belongs to the cell on its
/// high side, the last face to the last cell); all faces without tiles.
#[inline(always)]
fn face_span<const A: usize>(td: Dims, vt: Option<&VelocityTiles>, j: usize, k: usize, n: usize) -> (usize, usize) {
    let Some(vt) = vt else { return (0, n) };
    let (lo, hi) = match A {
        0 => vt.span(td, j, k),
        1 => vt.span(td, j.min(td.ny - 1), k),
        _ => vt.span(td, j, k.min(td.nz - 1)),
    };
    (lo, if A == 0 && hi == td.nx { n } else { hi })
}

/// Displacement (trace cells) at face (i, ·, ·) of axis `A` whose two
/// neighbouring cell rows are `lo` and `hi` (the same row for A = 0).
#[inline(always)]
fn face_disp<const A: usize>(lo: &[Vec3A], hi: &[Vec3A], i: usize) -> Vec3A {
    if A == 0 {
        let n = lo.len();
        0.5 * (lo[i.max(1) - 1] + lo[i.min(n - 1)])
    } else {
        0.5 * (lo[i] + hi[i])
    }
}

/// Start of the two cell rows beside face row (j, k) of axis `A` (clamped at the walls).
#[inline(always)]
fn face_rows<const A: usize>(td: Dims, j: usize, k: usize) -> (usize, usize) {
    match A {
        0 => (td.idx(0, j, k), td.idx(0, j, k)),
        1 => (td.idx(0, j.max(1) - 1, k), td.idx(0, j.min(td.ny - 1), k)),
        _ => (td.idx(0, j, k.max(1) - 1), td.idx(0, j, k.min(td.nz - 1))),
    }
}

/// Points per chunk of a face row whose coordinates are staged for the row kernels.
const CHUNK: usize = 64;

/// Grid coordinates of faces `i0..i0 + n` of face row (j, k), moved by
/// `sign ×` the face displacement, into `g` (x, y, z).
#[inline(always)]
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)] // p indexes three coordinate arrays
fn face_points<const A: usize>(
    lo: &[Vec3A],
    hi: &[Vec3A],
    i0: usize,
    j: usize,
    k: usize,
    sign: f32,
    g: &mut [[f32; CHUNK]; 3],
    n: usize,
) {
    for p0 in (0..n).step_by(LANES) {
        if p0 + LANES <= n {
            let mut g8 = [[0.0; LANES]; 3];
            if face_points8::<A>(lo, hi, i0 + p0, j, k, sign, &mut g8) {
                for a in 0..3 {
                    g[a][p0..p0 + LANES].copy_from_slice(&g8[a]);
                }
                continue;
            }
        }
        for p in p0..(p0 + LANES).min(n) {
            let i = i0 + p;
            let v = Vec3A::new(i as f32, j as f32, k as f32);
            let d = face_disp::<A>(lo, hi, i);
            let q = if sign < 0.0 { v - d } else { v + d };
            g[0][p] = q.x;
            g[1][p] = q.y;
            g[2][p] = q.z;
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn advect_faces<const A: usize>(
    td: Dims,
    a: &[f32],
    a_out: &mut [f32],
    back: &[Vec3A],
    fwd: &[Vec3A],
    bounds: &mut [[f32; 2]],
    hat: &mut [f32],
    vt: Option<&VelocityTiles>,
) {
    let mut e = td.as_array();
    e[A] += 1;
    let d = Dims::new(e[0], e[1], e[2]);
    let (n, sl) = (d.len(), d.slab());
    let st = Stencil::new(d);
    let (bounds, hat) = (&mut bounds[..n], &mut hat[..n]);
    bounds.par_chunks_mut(sl).zip(hat.par_chunks_mut(sl)).enumerate().for_each(|(k, (bs, hs))| {
        with_avx2!(|| {
            let mut g = [[0.0f32; CHUNK]; 3];
            for j in 0..d.ny {
                let (s0, s1) = face_span::<A>(td, vt, j, k, d.nx);
                let (bs, hs) = (&mut bs[j * d.nx..(j + 1) * d.nx], &mut hs[j * d.nx..(j + 1) * d.nx]);
                hs[..s0].fill(0.0);
                hs[s1..].fill(0.0);
                if s0 == s1 {
                    continue;
                }
                let (lo, hi) = face_rows::<A>(td, j, k);
                let (lo, hi) = (&back[lo..lo + td.nx], &back[hi..hi + td.nx]);
                for i0 in (s0..s1).step_by(CHUNK) {
                    let m = CHUNK.min(s1 - i0);
                    face_points::<A>(lo, hi, i0, j, k, -1.0, &mut g, m);
                    let r = i0..i0 + m;
                    hat_row(&st, a, &g[0][..m], &g[1][..m], &g[2][..m], &mut hs[r.clone()], &mut bs[r]);
                }
            }
        })
    });
    let (bounds, hat) = (&*bounds, &*hat);
    a_out[..n].par_chunks_mut(sl).enumerate().for_each(|(k, out)| {
        with_avx2!(|| {
            let mut g = [[0.0f32; CHUNK]; 3];
            for j in 0..d.ny {
                let (s0, s1) = face_span::<A>(td, vt, j, k, d.nx);
                let out = &mut out[j * d.nx..(j + 1) * d.nx];
                out[..s0].fill(0.0);
                out[s1..].fill(0.0);
                if s0 == s1 {
                    continue;
                }
                let (lo, hi) = face_rows::<A>(td, j, k);
                let (lo, hi) = (&fwd[lo..lo + td.nx], &fwd[hi..hi + td.nx]);
                let r0 = k * sl + j * d.nx;
                let (a, hr, br) = (&a[r0..r0 + d.nx], &hat[r0..r0 + d.nx], &bounds[r0..r0 + d.nx]);
                for i0 in (s0..s1).step_by(CHUNK) {
                    let m = CHUNK.min(s1 - i0);
                    face_points::<A>(lo, hi, i0, j, k, 1.0, &mut g, m);
                    let r = i0..i0 + m;
                    let (gx, gy, gz) = (&g[0][..m], &g[1][..m], &g[2][..m]);
                    correct_row(&st, hat, gx, gy, gz, &a[r.clone()], &hr[r.clone()], &br[r.clone()], &mut out[r]);
                }
            }
        })
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limiter_reverts_outside_range() {
        assert_eq!(selle_limit(1.0, 0.5, 0.0, 0.0, 1.0), 1.0);
        assert_eq!(selle_limit(1.0, 0.9, -0.5, 0.0, 1.0), 0.9);
        assert_eq!(selle_limit(2.0, 2.0, 2.0, 2.0, 2.0), 2.0);
    }
}
