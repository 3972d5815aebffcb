//! The averaging of the fine scalar grids (T, S at `up`× resolution) down
//! to the velocity cells, where the forces read them; with the activity
//! tiles' quiet test fused into the same read.

use rayon::prelude::*;

use super::super::grid::Dims;
use super::super::simd::with_avx2;
use super::super::tiles::{tile_dims, QuietTest, TILE};

/// Averages row `j` of fine z-slab `k` of a scalar field at `up`× resolution
/// into the velocity row `o` (sum of the up² fine rows' cell groups, then × w).
#[inline(always)]
fn downsample_row(fine: &[f32], fd: Dims, up: usize, o: &mut [f32], j: usize, k: usize, w: f32) {
    let nx = o.len();
    o.fill(0.0);
    for c in 0..up {
        for b in 0..up {
            let r = fd.idx(0, j * up + b, k * up + c);
            let row = &fine[r..r + nx * up];
            if up == 2 {
                for (o, p) in o.iter_mut().zip(row.chunks_exact(2)) {
                    *o += p[0] + p[1];
                }
            } else {
                for (o, p) in o.iter_mut().zip(row.chunks_exact(up)) {
                    *o += p.iter().sum::<f32>();
                }
            }
        }
    }
    o.iter_mut().for_each(|v| *v *= w);
}

/// [`downsample`] of two fields (T and S) in one parallel pass; the same
/// operations per field, so bit-identical to two calls.
pub fn downsample_pair(fine: [&[f32]; 2], fd: Dims, up: usize, out: [&mut [f32]; 2], d: Dims) {
    let w = 1.0 / (up * up * up) as f32;
    let [oa, ob] = out;
    oa[..d.len()].par_chunks_mut(d.slab()).zip(ob[..d.len()].par_chunks_mut(d.slab())).enumerate().for_each(
        |(k, (sa, sb))| {
            with_avx2!(|| {
                for j in 0..d.ny {
                    downsample_row(fine[0], fd, up, &mut sa[j * d.nx..(j + 1) * d.nx], j, k, w);
                    downsample_row(fine[1], fd, up, &mut sb[j * d.nx..(j + 1) * d.nx], j, k, w);
                }
            })
        },
    );
}

/// [`downsample_pair`] that also runs the activity tiles' quiet test
/// ([`QuietTest`]) on every fine row it reads, filling `quiet` (one flag per
/// tile of [`TILE`]³ fine samples, [`tile_dims`] of `fd`) as
/// `TileActivity::mark` would from the same fields: the fire step reads T
/// and S once for both instead of twice (each read of the pair is the size
/// of the fine grid, ≈ 8.7 MB for the Fig. 1 scene). One task per tile slab
/// (TILE/up coarse slabs). The same coarse values, bit for bit. False (and
/// nothing written) when the grids do not nest that way: `fd` not `up`×`d`,
/// or `up` not a divisor of [`TILE`]; the caller then runs the two passes.
pub fn downsample_pair_quiet(
    fine: [&[f32]; 2],
    fd: Dims,
    up: usize,
    out: [&mut [f32]; 2],
    d: Dims,
    test: QuietTest,
    quiet: &mut [u8],
) -> bool {
    let t = tile_dims(fd);
    let nests = up > 0 && TILE.is_multiple_of(up) && fd == Dims::new(d.nx * up, d.ny * up, d.nz * up);
    if !nests || quiet.len() < t.len() {
        return false;
    }
    let w = 1.0 / (up * up * up) as f32;
    let [oa, ob] = out;
    let m = TILE / up; // coarse slabs per tile slab
    let chunk = m * d.slab();
    let outs = oa[..d.len()].par_chunks_mut(chunk).zip(ob[..d.len()].par_chunks_mut(chunk));
    outs.zip(quiet[..t.len()].par_chunks_mut(t.slab())).enumerate().for_each(|(tk, ((sa, sb), qs))| {
        with_avx2!(|| {
            QuietTest::clear(qs);
            for (kl, (sa, sb)) in sa.chunks_mut(d.slab()).zip(sb.chunks_mut(d.slab())).enumerate() {
                let k = tk * m + kl;
                for j in 0..d.ny {
                    downsample_row(fine[0], fd, up, &mut sa[j * d.nx..(j + 1) * d.nx], j, k, w);
                    downsample_row(fine[1], fd, up, &mut sb[j * d.nx..(j + 1) * d.nx], j, k, w);
                    // The up² fine rows just read (still in L1), all in tile row (j·up)/TILE.
                    let q = &mut qs[t.nx * (j * up / TILE)..t.nx * (j * up / TILE + 1)];
                    let row = |f: usize, b: usize, c: usize| {
                        let r = fd.idx(0, j * up + b, k * up + c);
                        &fine[f][r..r + fd.nx]
                    };
                    if up == 2 {
                        let rows = |f| [row(f, 0, 0), row(f, 1, 0), row(f, 0, 1), row(f, 1, 1)];
                        test.rows(rows(0), rows(1), q);
                    } else {
                        for (b, c) in (0..up).flat_map(|c| (0..up).map(move |b| (b, c))) {
                            test.rows([row(0, b, c)], [row(1, b, c)], q);
                        }
                    }
                }
            }
        })
    });
    true
}
