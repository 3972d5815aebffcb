//! Geometric multigrid V-cycles for the pressure Poisson equation L ψ = b
//! (cell-centred, Dirichlet ψ = 0 outside), used alone or as the
//! preconditioner of conjugate gradients.
//!
//! Departure from \[P17\]: \[P17\] uses Jacobi iterations only; Jacobi leaves most
//! of the low-frequency divergence in place at practical iteration counts, so we
//! offer multigrid as an option (Briggs et al., "A Multigrid Tutorial").
//!
//! Coarsening halves every axis while all are even and ≥ 4; restriction is the
//! 8-cell average (scaled by 4 for the coarse operator with 2·dx), prolongation
//! is cell-centred trilinear (weights ¾, ¼ per axis, zero outside), smoothing
//! is red-black Gauss–Seidel (red then black before, black then red after, so
//! the cycle is a symmetric operator and can precondition CG); the coarsest
//! grid gets many sweeps.

use rayon::prelude::*;

use super::grid::Dims;
use super::stencil::{red_black_sweep, residual};

/// One grid of the hierarchy.
#[derive(Debug, Clone)]
pub struct Level {
    /// Dims of this level.
    pub dims: Dims,
    /// Solution.
    pub x: Vec<f32>,
    /// Right-hand side.
    pub b: Vec<f32>,
    /// Residual scratch.
    pub r: Vec<f32>,
}

/// The multigrid hierarchy with all buffers preallocated.
#[derive(Debug, Clone)]
pub struct Multigrid {
    /// Levels, finest first.
    pub levels: Vec<Level>,
    zero: Vec<f32>,
    /// Pre- and post-smoothing sweeps per level.
    pub smoothing: usize,
}

impl Multigrid {
    /// Builds the hierarchy for a fine grid of `dims`.
    pub fn new(dims: Dims) -> Self {
        let mut levels = Vec::new();
        let mut d = dims;
        loop {
            levels.push(Level { dims: d, x: vec![0.0; d.len()], b: vec![0.0; d.len()], r: vec![0.0; d.len()] });
            let can = [d.nx, d.ny, d.nz].iter().all(|&n| n.is_multiple_of(2) && n >= 4);
            if !can || levels.len() >= 10 {
                break;
            }
            d = Dims::new(d.nx / 2, d.ny / 2, d.nz / 2);
        }
        Self { levels, zero: vec![0.0; dims.nx.max(dims.ny).max(dims.nz)], smoothing: 2 }
    }

    /// One V-cycle on level `l` improving `levels[l].x` for `levels[l].b`.
    pub fn v_cycle(&mut self, l: usize) {
        let nu = self.smoothing;
        let last = self.levels.len() - 1;
        if l == last {
            let lev = &mut self.levels[l];
            let sweeps = 2 * (lev.dims.nx + lev.dims.ny + lev.dims.nz);
            for _ in 0..sweeps {
                red_black_sweep(&mut lev.x, &lev.b, lev.dims, 0);
                red_black_sweep(&mut lev.x, &lev.b, lev.dims, 1);
            }
            for _ in 0..sweeps {
                red_black_sweep(&mut lev.x, &lev.b, lev.dims, 1);
                red_black_sweep(&mut lev.x, &lev.b, lev.dims, 0);
            }
            return;
        }
        {
            let lev = &mut self.levels[l];
            for _ in 0..nu {
                red_black_sweep(&mut lev.x, &lev.b, lev.dims, 0);
                red_black_sweep(&mut lev.x, &lev.b, lev.dims, 1);
            }
            residual(&lev.x, &lev.b, &mut lev.r, lev.dims, &self.zero);
        }
        {
            let (fine, coarse) = self.levels.split_at_mut(l + 1);
            let (f, c) = (&fine[l], &mut coarse[0]);
            restrict(&f.r, f.dims, &mut c.b, c.dims);
            c.x.par_iter_mut().for_each(|v| *v = 0.0);
        }
        self.v_cycle(l + 1);
        {
            let (fine, coarse) = self.levels.split_at_mut(l + 1);
            prolongate_add(&coarse[0].x, coarse[0].dims, &mut fine[l].x, fine[l].dims);
        }
        let lev = &mut self.levels[l];
        for _ in 0..nu {
            red_black_sweep(&mut lev.x, &lev.b, lev.dims, 1);
            red_black_sweep(&mut lev.x, &lev.b, lev.dims, 0);
        }
    }
}

/// Coarse right-hand side: 4 × the average of the 8 fine residuals (the coarse
/// operator is the same stencil at twice the spacing, L_c = (2dx)²(−∇²)).
pub fn restrict(fine: &[f32], fd: Dims, coarse: &mut [f32], cd: Dims) {
    coarse.par_chunks_mut(cd.slab()).enumerate().for_each(|(k, slab)| {
        for j in 0..cd.ny {
            for i in 0..cd.nx {
                let mut s = 0.0;
                for c in 0..2 {
                    for b in 0..2 {
                        let q = fd.idx(2 * i, 2 * j + b, 2 * k + c);
                        s += fine[q] + fine[q + 1];
                    }
                }
                slab[i + cd.nx * j] = 0.5 * s;
            }
        }
    });
}

/// Adds the trilinear (cell-centred) interpolation of `coarse` to `fine`.
pub fn prolongate_add(coarse: &[f32], cd: Dims, fine: &mut [f32], fd: Dims) {
    let pick = |i: usize, n: usize| -> (usize, Option<usize>) {
        let p = i / 2;
        let nb = if i.is_multiple_of(2) { p.checked_sub(1) } else { Some(p + 1).filter(|&q| q < n) };
        (p, nb)
    };
    fine.par_chunks_mut(fd.slab()).enumerate().for_each(|(k, slab)| {
        let (kp, kn) = pick(k, cd.nz);
        for j in 0..fd.ny {
            let (jp, jn) = pick(j, cd.ny);
            for i in 0..fd.nx {
                let (ip, inb) = pick(i, cd.nx);
                let mut s = 0.0;
                for (kk, wk) in [(Some(kp), 0.75f32), (kn, 0.25)] {
                    let Some(kk) = kk else { continue };
                    for (jj, wj) in [(Some(jp), 0.75f32), (jn, 0.25)] {
                        let Some(jj) = jj else { continue };
                        for (ii, wi) in [(Some(ip), 0.75f32), (inb, 0.25)] {
                            let Some(ii) = ii else { continue };
                            s += wk * wj * wi * coarse[cd.idx(ii, jj, kk)];
                        }
                    }
                }
                slab[i + fd.nx * j] += s;
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::stencil::dot;

    #[test]
    fn v_cycles_reduce_residual_fast() {
        let d = Dims::new(32, 32, 16);
        let mut mg = Multigrid::new(d);
        assert!(mg.levels.len() >= 3);
        for (n, v) in mg.levels[0].b.iter_mut().enumerate() {
            *v = ((n * 7919) % 13) as f32 - 6.0;
        }
        let b = mg.levels[0].b.clone();
        let r0 = dot(&b, &b).sqrt();
        for _ in 0..4 {
            mg.v_cycle(0);
        }
        let mut r = vec![0.0; d.len()];
        residual(&mg.levels[0].x, &b, &mut r, d, &[0.0; 32]);
        let r1 = dot(&r, &r).sqrt();
        assert!(r1 < r0 * 1e-3, "{r0} -> {r1}");
    }
}
