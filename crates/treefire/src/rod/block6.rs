//! Dense 6×6 blocks (f64) for the tree-structured direct solve ([`super::direct`]).
#![allow(clippy::needless_range_loop)]

/// A 6×6 matrix, row-major.
pub type M6 = [[f64; 6]; 6];

/// The zero matrix.
pub const ZERO6: M6 = [[0.0; 6]; 6];

/// A 6×6 matrix stored in f32 (halves the memory the solver streams per substep).
pub type M6f = [[f32; 6]; 6];
/// A 6-vector in f32.
pub type V6f = [f32; 6];

/// f64 → f32 storage.
#[inline]
pub fn to32(a: &M6) -> M6f {
    a.map(|r| r.map(|v| v as f32))
}

/// A symmetric 6×6 matrix in f32, upper triangle packed row by row (21 values
/// instead of 36: the solver streams these every substep).
pub type S6f = [f32; 21];

/// Index of entry (i, j) of a packed symmetric 6×6 matrix.
const fn sym_index(i: usize, j: usize) -> usize {
    let (r, c) = if i <= j { (i, j) } else { (j, i) };
    r * 6 - r * (r + 1) / 2 + c
}

const SYM: [[usize; 6]; 6] = {
    let mut t = [[0; 6]; 6];
    let mut i = 0;
    while i < 6 {
        let mut j = 0;
        while j < 6 {
            t[i][j] = sym_index(i, j);
            j += 1;
        }
        i += 1;
    }
    t
};

/// The upper triangle of `a` (assumed symmetric), packed, in f32.
pub fn pack_sym(a: &M6) -> S6f {
    let mut p = [0.0f32; 21];
    for i in 0..6 {
        for j in i..6 {
            p[SYM[i][j]] = a[i][j] as f32;
        }
    }
    p
}

/// y = A·x for a packed symmetric A, in f32.
#[inline(always)]
pub fn mul_sym(a: &S6f, x: &V6f) -> V6f {
    let mut y = [0.0f32; 6];
    for i in 0..6 {
        for j in 0..6 {
            y[i] += a[SYM[i][j]] * x[j];
        }
    }
    y
}

/// y = A·x in f32.
#[inline(always)]
pub fn mul_vf(a: &M6f, x: &V6f) -> V6f {
    let mut y = [0.0f32; 6];
    for i in 0..6 {
        for j in 0..6 {
            y[i] += a[i][j] * x[j];
        }
    }
    y
}

/// A·B.
#[inline]
pub fn mul(a: &M6, b: &M6) -> M6 {
    let mut c = ZERO6;
    for i in 0..6 {
        for k in 0..6 {
            let aik = a[i][k];
            for j in 0..6 {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

/// The 3×3 block of `m` at block row `bi`, block column `bj` (0 or 1).
#[inline]
pub fn block(m: &M6, bi: usize, bj: usize) -> glam::DMat3 {
    let (r, c) = (3 * bi, 3 * bj);
    glam::DMat3::from_cols(
        glam::DVec3::new(m[r][c], m[r + 1][c], m[r + 2][c]),
        glam::DVec3::new(m[r][c + 1], m[r + 1][c + 1], m[r + 2][c + 1]),
        glam::DVec3::new(m[r][c + 2], m[r + 1][c + 2], m[r + 2][c + 2]),
    )
}

/// Adds the 3×3 matrix `b` to the block of `m` at block row `bi`, block column `bj`.
#[inline]
pub fn add_block(m: &mut M6, bi: usize, bj: usize, b: glam::DMat3) {
    let (r, c) = (3 * bi, 3 * bj);
    for j in 0..3 {
        let col = b.col(j);
        for i in 0..3 {
            m[r + i][c + j] += col[i];
        }
    }
}

/// The symmetric 6×6 matrix [[a, b], [bᵀ, d]].
#[inline]
pub fn from_blocks(a: glam::DMat3, b: glam::DMat3, d: glam::DMat3) -> M6 {
    let mut m = ZERO6;
    add_block(&mut m, 0, 0, a);
    add_block(&mut m, 0, 1, b);
    add_block(&mut m, 1, 0, b.transpose());
    add_block(&mut m, 1, 1, d);
    m
}

/// The 6×6 matrix [[a, b], [c, d]] of four 3×3 blocks.
#[inline]
pub fn from_blocks4(a: glam::DMat3, b: glam::DMat3, c: glam::DMat3, d: glam::DMat3) -> M6 {
    let mut m = ZERO6;
    add_block(&mut m, 0, 0, a);
    add_block(&mut m, 0, 1, b);
    add_block(&mut m, 1, 0, c);
    add_block(&mut m, 1, 1, d);
    m
}

/// Inverse of a symmetric positive definite matrix; `None` if not SPD.
///
/// In-place Gauss–Jordan elimination without pivoting: for an SPD matrix every
/// pivot is a diagonal entry of a Schur complement, hence positive (a pivot ≤ 0 or
/// NaN means not SPD), and no pivoting is needed. Fixed 6×6 loop bounds so the
/// compiler unrolls and vectorises the row updates; the result is symmetrised.
pub fn spd_inverse(a: &M6) -> Option<M6> {
    let mut m = *a;
    for k in 0..6 {
        let p = m[k][k];
        if p.is_nan() || p <= 0.0 {
            return None;
        }
        let ip = 1.0 / p;
        let rk = m[k];
        for i in 0..6 {
            if i == k {
                continue;
            }
            let f = m[i][k] * ip;
            for j in 0..6 {
                m[i][j] -= f * rk[j];
            }
            m[i][k] = -f;
        }
        for j in 0..6 {
            m[k][j] = rk[j] * ip;
        }
        m[k][k] = ip;
    }
    for i in 0..6 {
        for j in 0..i {
            let v = 0.5 * (m[i][j] + m[j][i]);
            m[i][j] = v;
            m[j][i] = v;
        }
    }
    if m.iter().flatten().all(|v| v.is_finite()) {
        Some(m)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_times_matrix_is_identity() {
        let mut a = ZERO6;
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] = 1.0 / (1.0 + i as f64 + j as f64);
            }
            a[i][i] += 2.0;
        }
        let p = mul(&a, &spd_inverse(&a).unwrap());
        for i in 0..6 {
            for j in 0..6 {
                assert!((p[i][j] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        let mut neg = a;
        neg[0][0] = -1.0;
        assert!(spd_inverse(&neg).is_none());
    }

    #[test]
    fn packed_symmetric_product_matches_the_full_one() {
        let mut a = ZERO6;
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] = 1.0 + (i * j) as f64 + (i + j) as f64 * 0.5;
            }
        }
        let x = [1.0f32, -2.0, 0.5, 3.0, -1.5, 0.25];
        let y = mul_sym(&pack_sym(&a), &x);
        let full = mul_vf(&to32(&a), &x);
        for i in 0..6 {
            assert!((y[i] - full[i]).abs() < 1e-5 * full[i].abs().max(1.0), "{i}: {} vs {}", y[i], full[i]);
        }
    }
}
