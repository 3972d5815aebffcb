//! Advection: MacCormack \[M69\] with the limiter of \[S08\], "An
//! Unconditionally Stable MacCormack Method" ([P17 §5]), and an RK2 backtrace.
//!
//! For a field φ and the step dt:
//! 1. φ̂ = φⁿ(x − dt·u) — semi-Lagrangian (backward) step, at the RK2 foot p_b;
//! 2. φ̃ = φ̂(x + dt·u) — the reverse (forward) step, at the RK2 head p_f;
//! 3. φⁿ⁺¹ = φ̂ + ½(φⁿ − φ̃);
//! 4. limiter: if φⁿ⁺¹ leaves [min, max] of the eight φⁿ values the backward
//!    step interpolated from, revert to φ̂ ([S08 §4]); the result is finally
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
//! The zero-ghost pass runs *fused* (`fused`): the z-slabs are split into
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

use glam::Vec3A;

use super::grid::Dims;
use super::sample::Stencil;
use super::tiles::{tile_dims, TileActivity, VelocityTiles};
use super::trace::{axis_lerp, rk2_displacements, rk2_displacements_rows, RowLerp};
use super::velocity::MacVelocity;

mod faces;
mod fused;
mod rows;
mod two_pass;

use fused::{reserve_rings, try_fused, Ring};
use rows::{soa_stride, PairCtx};
use two_pass::{two_pass, Buffers};

pub use super::tiles::TILE;
pub use super::trace::TraceVelocity;
pub use rows::Layout;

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
    /// One yz-blended displacement row buffer per field z-slab (x, y, z
    /// component rows, as the rings' of the fused pass).
    rows: Vec<f32>,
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
        s.reserve(trace.len(), rows_len(dims, trace), 0);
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
    /// (`TileActivity::give_quiet`).
    pub fn activity_mut(&mut self) -> Option<&mut TileActivity> {
        self.tiles.as_mut()
    }

    /// Gives this scratch's RK2 displacements of the last [`advect_pair`] to
    /// `next`, the scratch of an `advect_velocity` that would trace the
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
    /// velocity changed): the next `advect_velocity` computes its own.
    pub fn drop_traces(&mut self) {
        self.traces_ready = false;
    }

    /// Whether displacements were handed over and not used or dropped yet.
    pub fn traces_ready(&self) -> bool {
        self.traces_ready
    }

    /// Scratch for `advect_velocity` on a velocity grid of `dims` cells.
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
        if self.rows.len() < rows {
            self.rows.resize(rows, 0.0);
        }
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

/// Values of the blended row buffers of a pair pass on a field grid of `d`
/// samples traced on a velocity grid of `td` cells: one per field z-slab.
fn rows_len(d: Dims, td: Dims) -> usize {
    d.nz * 3 * soa_stride(td.nx)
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
    let (n, td) = (d.len(), tv.dims);
    s.reserve(td.len(), rows_len(d, td), n);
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
    let (st, rl) = (Stencil::new(d), RowLerp::new(lay.h, lay.offset.x, tv.dx, td.nx));
    let (back, fwd, scale) = (&s.back[..td.len()], &s.fwd[..td.len()], tv.dx * lay.inv_h);
    let cx = PairCtx { lay, tv, st, rl, scale, tiles, act, a, b, back, fwd };
    s.last_fused = Z && s.fused && try_fused(&cx, act.map(|_| &s.need[..]), &mut s.rings, a_out, b_out);
    if s.last_fused {
        return;
    }
    let [ha, hb] = &mut s.hat;
    let bufs = Buffers {
        hat: [&mut ha[..n], &mut hb[..n]],
        bounds: [&mut s.bounds_a[..n], &mut s.bounds_b[..n]],
        rows: &mut s.rows[..rows_len(d, td)],
        stride: soa_stride(td.nx),
    };
    two_pass::<Z>(&cx, dirty, bufs, a_out, b_out);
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
            0 => faces::advect_faces::<0>(td, a, out, &s.back, &s.fwd, &mut s.bounds_a, &mut s.hat[0], vt),
            1 => faces::advect_faces::<1>(td, a, out, &s.back, &s.fwd, &mut s.bounds_a, &mut s.hat[0], vt),
            _ => faces::advect_faces::<2>(td, a, out, &s.back, &s.fwd, &mut s.bounds_a, &mut s.hat[0], vt),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::fluid::kernels::selle_limit;

    #[test]
    fn limiter_reverts_outside_range() {
        assert_eq!(selle_limit(1.0, 0.5, 0.0, 0.0, 1.0), 1.0);
        assert_eq!(selle_limit(1.0, 0.9, -0.5, 0.0, 1.0), 0.9);
        assert_eq!(selle_limit(2.0, 2.0, 2.0, 2.0, 2.0), 2.0);
    }
}
