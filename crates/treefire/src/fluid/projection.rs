//! Pressure projection ([P17] §5): divergence → solve → subtract gradient.
//!
//! We solve L ψ = −dx²·∇·u (L the 7-point stencil of `stencil`, ψ = p·dt/ρ)
//! and set u ← u − ∇ψ. Boundary treatment:
//! - p = 0 (Dirichlet) in the ghost cells outside the box, [P17] §5;
//! - every face is an unknown, including the faces on the outer boundary: the
//!   gradient there uses the ghost ψ = 0, so flow may leave or enter (an open
//!   box; [P17] does not model a ground). The discrete divergence after the
//!   update is then exactly the solver's residual;
//! - ∂u/∂n = 0 is applied when velocity is sampled outside the box (clamped
//!   samples, see `sample`).
//!
//! Solvers: Jacobi (count configurable, [P17]; start ψ = 0), multigrid V-cycles,
//! or conjugate gradients preconditioned by one V-cycle (MG-PCG).

use rayon::prelude::*;

use super::grid::Dims;
use super::multigrid::Multigrid;
use super::simd::with_avx2;
use super::stencil::{apply_operator, dot, jacobi_sweep, row_apply, rows};
use super::tiles::VelocityTiles;
use super::velocity::{divergence, MacVelocity};
use crate::params::ProjectionSolver;

/// How hard to solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Which solver.
    pub solver: ProjectionSolver,
    /// Jacobi iterations.
    pub jacobi_iterations: u32,
    /// V-cycles (multigrid) or CG iterations (MG-PCG).
    pub multigrid_cycles: u32,
}

/// Projection buffers, preallocated for one grid.
#[derive(Debug, Clone)]
pub struct Projection {
    dims: Dims,
    /// Divergence per cell, s⁻¹ (before the solve).
    pub div: Vec<f32>,
    mg: Multigrid,
    tmp: Vec<f32>,
    cg_x: Vec<f32>,
    cg_r: Vec<f32>,
    cg_p: Vec<f32>,
    cg_ap: Vec<f32>,
    zero: Vec<f32>,
}

impl Projection {
    /// Buffers for a velocity grid of `dims` cells.
    pub fn new(dims: Dims) -> Self {
        let n = dims.len();
        Self {
            dims,
            div: vec![0.0; n],
            mg: Multigrid::new(dims),
            tmp: vec![0.0; n],
            cg_x: vec![0.0; n],
            cg_r: vec![0.0; n],
            cg_p: vec![0.0; n],
            cg_ap: vec![0.0; n],
            zero: vec![0.0; dims.nx],
        }
    }

    /// Makes `vel` (approximately) divergence free.
    pub fn project(&mut self, vel: &mut MacVelocity, dx: f32, s: SolverSettings) {
        self.project_on(vel, dx, s, None)
    }

    /// [`Self::project`]; with velocity tiles `vt` and the Jacobi solver, ψ is
    /// solved on the cells of the active tiles only, with ψ = 0 in every
    /// other cell (the same p = 0 ghost condition as at the box boundary, now
    /// around the active region; docs/physics.md "Active tiles"). Multigrid
    /// and MG-PCG always solve on the whole grid.
    pub fn project_on(&mut self, vel: &mut MacVelocity, dx: f32, s: SolverSettings, vt: Option<&VelocityTiles>) {
        let d = self.dims;
        divergence(vel, d, dx, &mut self.div);
        let scale = -dx * dx;
        let div = &self.div;
        self.mg.levels[0].b.par_iter_mut().zip(div.par_iter()).for_each(|(b, &v)| *b = scale * v);
        let psi: &[f32] = match s.solver {
            // Every tile active: the dense sweeps compute the same values, faster.
            ProjectionSolver::Jacobi => match vt.filter(|v| v.active_count() < v.active.len()) {
                Some(vt) => self.solve_jacobi_tiles(s.jacobi_iterations, vt),
                None => self.solve_jacobi(s.jacobi_iterations),
            },
            ProjectionSolver::Multigrid => self.solve_multigrid(s.multigrid_cycles),
            ProjectionSolver::MgPcg => self.solve_mgpcg(s.multigrid_cycles),
        };
        subtract_gradient(vel, psi, d, dx);
    }

    fn solve_jacobi(&mut self, iterations: u32) -> &[f32] {
        let d = self.dims;
        let lev = &mut self.mg.levels[0];
        lev.x.par_iter_mut().for_each(|v| *v = 0.0);
        for _ in 0..iterations {
            jacobi_sweep(&lev.x, &mut self.tmp, &lev.b, d, &self.zero);
            std::mem::swap(&mut lev.x, &mut self.tmp);
        }
        &self.mg.levels[0].x
    }

    /// Jacobi sweeps on the spans of `vt` (ψ = 0 elsewhere): a span's row
    /// ends read 0 in x, which is the value of ψ outside the span; rows above,
    /// below, in front and behind are read as stored (0 outside their spans).
    fn solve_jacobi_tiles(&mut self, iterations: u32, vt: &VelocityTiles) -> &[f32] {
        let d = self.dims;
        let lev = &mut self.mg.levels[0];
        lev.x.par_iter_mut().for_each(|v| *v = 0.0);
        self.tmp.par_iter_mut().for_each(|v| *v = 0.0);
        let zero = &self.zero;
        for _ in 0..iterations {
            let (src, b) = (&lev.x, &lev.b);
            self.tmp[..d.len()].par_chunks_mut(d.slab()).enumerate().for_each(|(k, slab)| {
                with_avx2(|| {
                    for j in 0..d.ny {
                        let (lo, hi) = vt.span(d, j, k);
                        if lo == hi {
                            continue;
                        }
                        let r = rows(src, d, j, k, zero).map(|r| &r[lo..hi]);
                        let rhs = &b[d.idx(lo, j, k)..d.idx(hi, j, k)];
                        row_apply(&mut slab[j * d.nx + lo..j * d.nx + hi], r, rhs, |s, _c, b| (b + s) * (1.0 / 6.0));
                    }
                })
            });
            std::mem::swap(&mut lev.x, &mut self.tmp);
        }
        &self.mg.levels[0].x
    }

    fn solve_multigrid(&mut self, cycles: u32) -> &[f32] {
        self.mg.levels[0].x.par_iter_mut().for_each(|v| *v = 0.0);
        for _ in 0..cycles {
            self.mg.v_cycle(0);
        }
        &self.mg.levels[0].x
    }

    /// Preconditioned CG (Saad, "Iterative Methods", Alg. 9.1) with z = V-cycle(r).
    fn solve_mgpcg(&mut self, iterations: u32) -> &[f32] {
        let d = self.dims;
        let b = std::mem::take(&mut self.mg.levels[0].b);
        self.cg_x.par_iter_mut().for_each(|v| *v = 0.0);
        self.cg_r.copy_from_slice(&b);
        self.mg.levels[0].b = b;
        let mut rz = self.precondition();
        self.cg_p.copy_from_slice(&self.mg.levels[0].x);
        for _ in 0..iterations {
            if rz.abs() < 1e-30 {
                break;
            }
            apply_operator(&self.cg_p, &mut self.cg_ap, d, &self.zero);
            let pap = dot(&self.cg_p, &self.cg_ap);
            if pap.abs() < 1e-30 {
                break;
            }
            let alpha = (rz / pap) as f32;
            self.cg_x.par_iter_mut().zip(self.cg_p.par_iter()).for_each(|(x, &p)| *x += alpha * p);
            self.cg_r.par_iter_mut().zip(self.cg_ap.par_iter()).for_each(|(r, &ap)| *r -= alpha * ap);
            let rz_new = self.precondition();
            let beta = (rz_new / rz) as f32;
            rz = rz_new;
            let z = &self.mg.levels[0].x;
            self.cg_p.par_iter_mut().zip(z.par_iter()).for_each(|(p, &z)| *p = z + beta * *p);
        }
        &self.cg_x
    }

    /// z = M⁻¹ r (one V-cycle from zero) into `mg.levels[0].x`; returns r·z.
    fn precondition(&mut self) -> f64 {
        let lev = &mut self.mg.levels[0];
        lev.b.copy_from_slice(&self.cg_r);
        lev.x.par_iter_mut().for_each(|v| *v = 0.0);
        self.mg.v_cycle(0);
        dot(&self.cg_r, &self.mg.levels[0].x)
    }
}

/// u ← u − ∇ψ on every face (ghost ψ = 0 outside the box).
pub fn subtract_gradient(vel: &mut MacVelocity, psi: &[f32], d: Dims, dx: f32) {
    let inv = 1.0 / dx;
    let ud = Dims::new(d.nx + 1, d.ny, d.nz);
    vel.u.par_chunks_mut(ud.slab()).enumerate().for_each(|(k, slab)| {
        for j in 0..d.ny {
            let row = &psi[d.idx(0, j, k)..d.idx(0, j, k) + d.nx];
            let out = &mut slab[j * ud.nx..(j + 1) * ud.nx];
            out[0] -= row[0] * inv;
            for i in 1..d.nx {
                out[i] -= (row[i] - row[i - 1]) * inv;
            }
            out[d.nx] += row[d.nx - 1] * inv;
        }
    });
    // v and w faces row by row: out −= (ψ_hi − ψ_lo)/dx, ghost rows ψ = 0.
    let row = |j: usize, k: usize| &psi[d.idx(0, j, k)..d.idx(0, j, k) + d.nx];
    let face_row = |out: &mut [f32], lo: Option<&[f32]>, hi: Option<&[f32]>| match (lo, hi) {
        (Some(lo), Some(hi)) => out.iter_mut().zip(lo.iter().zip(hi)).for_each(|(o, (l, h))| *o -= (h - l) * inv),
        (None, Some(hi)) => out.iter_mut().zip(hi).for_each(|(o, h)| *o -= h * inv),
        (Some(lo), None) => out.iter_mut().zip(lo).for_each(|(o, l)| *o += l * inv),
        (None, None) => {}
    };
    let vd = Dims::new(d.nx, d.ny + 1, d.nz);
    vel.v.par_chunks_mut(vd.slab()).enumerate().for_each(|(k, slab)| {
        for j in 0..=d.ny {
            let lo = (j > 0).then(|| row(j - 1, k));
            let hi = (j < d.ny).then(|| row(j, k));
            face_row(&mut slab[j * d.nx..(j + 1) * d.nx], lo, hi);
        }
    });
    let wd = Dims::new(d.nx, d.ny, d.nz + 1);
    vel.w.par_chunks_mut(wd.slab()).enumerate().for_each(|(k, slab)| {
        for j in 0..d.ny {
            let lo = (k > 0).then(|| row(j, k - 1));
            let hi = (k < d.nz).then(|| row(j, k));
            face_row(&mut slab[j * d.nx..(j + 1) * d.nx], lo, hi);
        }
    });
}
