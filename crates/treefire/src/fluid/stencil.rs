//! The 7-point Poisson stencil with zero (Dirichlet, p = 0) ghost cells, as
//! row kernels shared by Jacobi, multigrid and CG.
//!
//! The operator is L ψ = 6ψ − Σ ψ_neighbour (the negative Laplacian times dx²);
//! neighbours outside the box are 0, which is the p = 0 outer boundary of
//! [P17 §5].

use rayon::prelude::*;

use super::grid::Dims;

/// The five neighbour rows of row (j, k) of `f` (zero rows outside the box)
/// and the row itself: (centre, y−, y+, z−, z+).
#[inline(always)]
pub fn rows<'a>(f: &'a [f32], d: Dims, j: usize, k: usize, zero: &'a [f32]) -> [&'a [f32]; 5] {
    let nx = d.nx;
    let r = |jj: usize, kk: usize| {
        let s = d.idx(0, jj, kk);
        &f[s..s + nx]
    };
    [
        r(j, k),
        if j > 0 { r(j - 1, k) } else { &zero[..nx] },
        if j + 1 < d.ny { r(j + 1, k) } else { &zero[..nx] },
        if k > 0 { r(j, k - 1) } else { &zero[..nx] },
        if k + 1 < d.nz { r(j, k + 1) } else { &zero[..nx] },
    ]
}

/// Applies `op(sum_of_neighbours, centre, rhs)` along one row; `out`, `rhs` and
/// the rows all have length nx ≥ 1. Written so the interior loop has no
/// bounds checks and vectorises.
#[inline(always)]
pub fn row_apply(out: &mut [f32], r: [&[f32]; 5], rhs: &[f32], op: impl Fn(f32, f32, f32) -> f32) {
    let n = out.len();
    let (c, ym, yp, zm, zp, rhs) = (&r[0][..n], &r[1][..n], &r[2][..n], &r[3][..n], &r[4][..n], &rhs[..n]);
    let side = |i: usize| ym[i] + yp[i] + zm[i] + zp[i];
    if n == 1 {
        out[0] = op(side(0), c[0], rhs[0]);
        return;
    }
    out[0] = op(side(0) + c[1], c[0], rhs[0]);
    out[n - 1] = op(side(n - 1) + c[n - 2], c[n - 1], rhs[n - 1]);
    // Interior: equal-length shifted slices, so no bounds checks and the loop vectorises.
    let m = n - 2;
    let (cl, cc, cr) = (&c[..m], &c[1..=m], &c[2..]);
    let (ym, yp, zm, zp, rhs, out) = (&ym[1..=m], &yp[1..=m], &zm[1..=m], &zp[1..=m], &rhs[1..=m], &mut out[1..=m]);
    for i in 0..m {
        let s = cl[i] + cr[i] + ym[i] + yp[i] + zm[i] + zp[i];
        out[i] = op(s, cc[i], rhs[i]);
    }
}

/// out = op(Σ neighbours of f, f, rhs) over the whole grid, z-slabs in
/// parallel; with AVX2 (`simd::simd_enabled`) the same code compiled for it
/// (8 lanes instead of 4; same operations, so bit-identical).
pub fn apply(f: &[f32], rhs: &[f32], out: &mut [f32], d: Dims, zero: &[f32], op: impl Fn(f32, f32, f32) -> f32 + Sync) {
    let simd = super::simd::simd_enabled();
    out[..d.len()].par_chunks_mut(d.slab()).enumerate().for_each(|(k, slab)| {
        #[cfg(target_arch = "x86_64")]
        if simd {
            // SAFETY: the CPU has AVX2 (checked by `simd_enabled`).
            unsafe { slab_apply_avx2(f, rhs, slab, d, zero, k, &op) };
            return;
        }
        let _ = simd;
        slab_apply(f, rhs, slab, d, zero, k, &op)
    });
}

/// [`apply`] on z-slab `k`.
#[inline(always)]
fn slab_apply(
    f: &[f32],
    rhs: &[f32],
    slab: &mut [f32],
    d: Dims,
    zero: &[f32],
    k: usize,
    op: &impl Fn(f32, f32, f32) -> f32,
) {
    for j in 0..d.ny {
        let r = rows(f, d, j, k, zero);
        let s = d.idx(0, j, k);
        row_apply(&mut slab[j * d.nx..(j + 1) * d.nx], r, &rhs[s..s + d.nx], op);
    }
}

/// [`slab_apply`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn slab_apply_avx2(
    f: &[f32],
    rhs: &[f32],
    slab: &mut [f32],
    d: Dims,
    zero: &[f32],
    k: usize,
    op: &impl Fn(f32, f32, f32) -> f32,
) {
    slab_apply(f, rhs, slab, d, zero, k, op)
}

/// One Jacobi sweep of L ψ = b: dst = (b + Σ neighbours of src)/6 ([P17 §5]).
pub fn jacobi_sweep(src: &[f32], dst: &mut [f32], b: &[f32], d: Dims, zero: &[f32]) {
    apply(src, b, dst, d, zero, |s, _c, b| (b + s) * (1.0 / 6.0));
}

/// Residual r = b − L ψ.
pub fn residual(x: &[f32], b: &[f32], r: &mut [f32], d: Dims, zero: &[f32]) {
    apply(x, b, r, d, zero, |s, c, b| b - (6.0 * c - s));
}

/// out = L x.
pub fn apply_operator(x: &[f32], out: &mut [f32], d: Dims, zero: &[f32]) {
    apply(x, x, out, d, zero, |s, c, _| 6.0 * c - s);
}

/// A raw pointer that may be shared between the threads of a red-black sweep.
#[derive(Clone, Copy)]
struct SharedPtr(*mut f32);
// SAFETY: only used by `red_black_sweep`, whose threads write disjoint cells of
// one colour and read only cells of the other colour (see there).
unsafe impl Send for SharedPtr {}
unsafe impl Sync for SharedPtr {}

/// One red-black Gauss–Seidel half-sweep of L ψ = b, in place, updating the
/// cells with (i + j + k) mod 2 = `colour`.
pub fn red_black_sweep(x: &mut [f32], b: &[f32], d: Dims, colour: usize) {
    assert!(x.len() >= d.len() && b.len() >= d.len());
    let p = SharedPtr(x.as_mut_ptr());
    let (nx, ny, nz) = (d.nx, d.ny, d.nz);
    (0..nz).into_par_iter().for_each(move |k| {
        let p = p;
        for j in 0..ny {
            let start = (colour + j + k) & 1;
            let mut i = start;
            while i < nx {
                let q = d.idx(i, j, k);
                // SAFETY: q and every neighbour index are inside the array (bounds
                // checked by the conditions); this thread writes only cell q of
                // colour `colour` in slab k, other threads write other slabs'
                // cells of the same colour, and every read is of a neighbour,
                // which has the other colour, so no read races with a write.
                unsafe {
                    let g = |o: usize| *p.0.add(o);
                    let mut s = 0.0;
                    if i > 0 {
                        s += g(q - 1);
                    }
                    if i + 1 < nx {
                        s += g(q + 1);
                    }
                    if j > 0 {
                        s += g(q - nx);
                    }
                    if j + 1 < ny {
                        s += g(q + nx);
                    }
                    if k > 0 {
                        s += g(q - nx * ny);
                    }
                    if k + 1 < nz {
                        s += g(q + nx * ny);
                    }
                    *p.0.add(q) = (b[q] + s) * (1.0 / 6.0);
                }
                i += 2;
            }
        }
    });
}

/// Parallel dot product, accumulated in f64.
pub fn dot(a: &[f32], b: &[f32]) -> f64 {
    a.par_chunks(1 << 14)
        .zip(b.par_chunks(1 << 14))
        .map(|(x, y)| x.iter().zip(y).map(|(&p, &q)| p as f64 * q as f64).sum::<f64>())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operator_of_constant_counts_missing_neighbours() {
        let d = Dims::new(3, 3, 3);
        let x = vec![1.0; d.len()];
        let mut out = vec![0.0; d.len()];
        apply_operator(&x, &mut out, d, &[0.0; 3]);
        assert_eq!(out[d.idx(1, 1, 1)], 0.0);
        assert_eq!(out[d.idx(0, 1, 1)], 1.0);
        assert_eq!(out[d.idx(0, 0, 0)], 3.0);
    }
}
