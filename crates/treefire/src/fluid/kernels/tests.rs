//! Bit-for-bit tests of the AVX2 row kernels against the scalar reference.

use super::*;
use crate::fluid::grid::Dims;
use crate::fluid::sample;

#[test]
fn single_valued_ranges_match_the_scalar_test() {
    // Groups where all 16 ranges are single values, where one range is
    // redrawn (then usually not single), and where every range is drawn
    // freely (mostly not); ±0, ±∞ and NaN among the values. Both paths
    // are compared with the rule; the AVX2 one only where the CPU has it.
    let simd = avx2_present();
    let vals = [0.0f32, -0.0, 1.5, -2.25, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 3e-40];
    let mut seed = 0x7f4a_7c15u64;
    for case in 0..6000 {
        let mut r = || vals[(rng(&mut seed) * vals.len() as f32) as usize % vals.len()];
        let mut ranges = [[[0.0f32; 2]; LANES]; 2];
        for f in &mut ranges {
            for x in f.iter_mut() {
                let v = r();
                *x = if case % 3 == 2 { [v, r()] } else { [v, v] };
            }
        }
        if case % 3 == 1 {
            let (field, cell, end) = (case % 2, (case / 3) % LANES, (case / 6) % 2);
            ranges[field][cell][end] = r();
        }
        let want = ranges.iter().all(|f| f.iter().all(|x| x[0] == x[1]));
        let expect = |f: usize| if want { ranges[f].map(|x| x[0]) } else { [7.0; LANES] };
        type Shortcut = fn(&[[f32; 2]], &[[f32; 2]], &mut [f32], &mut [f32]) -> bool;
        let mut paths: Vec<(&str, Shortcut)> = vec![("scalar", single_valued8_scalar)];
        if simd {
            paths.push(("dispatch", single_valued8));
        }
        for (name, f) in paths {
            let (mut oa, mut ob) = ([7.0f32; LANES], [7.0f32; LANES]);
            assert_eq!(f(&ranges[0], &ranges[1], &mut oa, &mut ob), want, "{name}, case {case}: {ranges:?}");
            for (o, e) in [(oa, expect(0)), (ob, expect(1))] {
                assert_eq!(o.map(f32::to_bits), e.map(f32::to_bits), "{name}, case {case}");
            }
        }
    }
}

/// Deterministic pseudo-random numbers in [0, 1).
fn rng(seed: &mut u64) -> f32 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 40) as f32 / (1u64 << 24) as f32
}

/// A field of `d` with values uniform in [−2, 2).
fn field(d: Dims, seed: &mut u64) -> Vec<f32> {
    (0..d.len()).map(|_| rng(seed) * 4.0 - 2.0).collect()
}

thread_local! {
    /// Disables the fast path of the AVX2 gathers on this thread (the
    /// general gather is then the reference of the kernels).
    pub(super) static NO_FAST_GATHER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with the gather fast path off on this thread.
fn general_only<R>(f: impl FnOnce() -> R) -> R {
    NO_FAST_GATHER.with(|c| c.set(true));
    let r = f();
    NO_FAST_GATHER.with(|c| c.set(false));
    r
}

fn avx2_present() -> bool {
    let on = simd_enabled();
    if !on {
        println!("no AVX2 (or disabled): the gather tests check nothing here");
    }
    on
}

/// Base indices of eight cells of `d` (lane → (i, j, k)).
fn bases(d: Dims, cells: [[usize; 3]; LANES]) -> [i32; LANES] {
    cells.map(|[i, j, k]| d.idx(i, j, k) as i32)
}

/// The new gather, the general one and the scalar `Stencil::gather` at
/// base indices `q`; panics (naming `what`) unless all three agree bit
/// for bit. Returns whether the fast path applied.
#[cfg(target_arch = "x86_64")]
fn check_gather(st: &Stencil, f: &[f32], q: [i32; LANES], what: &str) -> bool {
    use std::arch::x86_64::*;
    let bits = |v: [__m256; 8]| {
        v.map(|r| {
            let mut a = [0f32; LANES];
            // SAFETY: `a` holds 8 floats.
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), r) };
            a.map(f32::to_bits)
        })
    };
    // SAFETY: AVX2 present (the callers check `avx2_present`); every base
    // indexes a cell of `f` (q + off[7] < f.len()).
    let (fast, new, old) = unsafe {
        let qv = _mm256_loadu_si256(q.as_ptr() as *const __m256i);
        (
            avx2::row_plan(st, f.len(), qv).is_some(),
            bits(avx2::gather(st, f, qv)),
            bits(avx2::gather_general(st, f, qv)),
        )
    };
    for l in 0..LANES {
        let c = st.gather(f, q[l] as usize);
        for (corner, v) in c.iter().enumerate() {
            assert_eq!(new[corner][l], v.to_bits(), "{what}: new gather, lane {l} corner {corner}");
            assert_eq!(old[corner][l], v.to_bits(), "{what}: general gather, lane {l} corner {corner}");
        }
    }
    fast
}

#[cfg(target_arch = "x86_64")]
#[test]
fn fast_gather_matches_the_general_gather_bit_for_bit() {
    if !avx2_present() {
        return;
    }
    let d = Dims::new(21, 6, 5);
    let st = Stencil::new(d);
    let mut seed = 11u64;
    let f: Vec<f32> = field(d, &mut seed);
    let (bx, by, bz) = (d.nx - 2, d.ny - 2, d.nz - 2);
    let mut fast = 0;
    for trial in 0..400 {
        let (j, k) = ((rng(&mut seed) * (by + 1) as f32) as usize, (rng(&mut seed) * (bz + 1) as f32) as usize);
        let i0 = (rng(&mut seed) * (bx - 8) as f32) as usize;
        // One row, x bases within a span of `w` values from i0, shuffled.
        let w = 1 + trial % 9;
        let mut cells = [[0; 3]; LANES];
        for (l, c) in cells.iter_mut().enumerate() {
            let dx = if l == 0 {
                0
            } else if l == 1 {
                w - 1
            } else {
                (rng(&mut seed) * w as f32) as usize
            };
            *c = [i0 + dx, j, k];
        }
        let got = check_gather(&st, &f, bases(d, cells), &format!("row span {w}"));
        // Spans of ≤ 8 values qualify unless the last row read passes the array's end.
        let q_min = d.idx(i0, j, k);
        assert_eq!(got, w <= LANES && q_min + st.offsets()[7] + LANES <= f.len(), "row span {w} at {:?}", cells[0]);
        fast += usize::from(got);
        // Consecutive cells (the no-permute case).
        let run = std::array::from_fn(|l| [i0 + l, j, k]);
        check_gather(&st, &f, bases(d, run), "consecutive");
        // Straddling a y or z boundary: one lane in the next row or slab.
        let mut cross = run;
        let l = (rng(&mut seed) * LANES as f32) as usize;
        if j < by {
            cross[l][1] += 1;
        } else if k < bz {
            cross[l][2] += 1;
        }
        if cross != run {
            assert!(!check_gather(&st, &f, bases(d, cross), "straddles y/z"), "straddle took the fast path");
        }
    }
    assert!(fast > 200, "fast path exercised {fast} times");
    // Exactly 8 and 9 values: the last base 7 or 8 past the first.
    let row = |span: usize| std::array::from_fn(|l| [2 + if l == 3 { span - 1 } else { l.min(span - 1) }, 1, 1]);
    assert!(check_gather(&st, &f, bases(d, row(8)), "span 8"));
    assert!(!check_gather(&st, &f, bases(d, row(9)), "span 9"));
    // The array's last cells: the fast path's reads of 8 + 1 values from
    // the smallest base end on the last sample, or would pass it.
    let last = std::array::from_fn(|l| [bx - l, by, bz]);
    assert!(check_gather(&st, &f, bases(d, last), "last 8 cells"));
    let last = std::array::from_fn(|l| [bx - l.min(6), by, bz]);
    assert!(!check_gather(&st, &f, bases(d, last), "last 7 cells"));
    let first = std::array::from_fn(|l| [l / 2, 0, 0]);
    assert!(check_gather(&st, &f, bases(d, first), "first cells"));
}

/// Coordinate rows of `groups` groups of eight points of `d`, mostly
/// neighbouring cells of a smooth flow (x spans of 1 to 10 bases),
/// some straddling y or z, some outside the array or NaN.
fn test_points(d: Dims, groups: usize, seed: &mut u64) -> [Vec<f32>; 3] {
    let mut g = [vec![], vec![], vec![]];
    let n = [d.nx, d.ny, d.nz].map(|v| v as f32);
    for grp in 0..groups {
        let start = [0, 1, 2].map(|a| rng(seed) * (n[a] + 2.0) - 1.5);
        let spread = (grp % 11) as f32 * 0.2;
        for l in 0..LANES {
            let jitter = |s: &mut u64| (rng(s) - 0.5) * spread;
            let mut p = [start[0] + l as f32 + jitter(seed), start[1], start[2]];
            match grp % 5 {
                // y or z straddles a sample in the group.
                1 => p[1] += rng(seed) * 0.3,
                2 => p[2] += rng(seed) * 0.3,
                3 => p[1] = p[1].floor() + 0.999 + 0.002 * rng(seed),
                _ => {}
            }
            if grp % 17 == 16 && l == 5 {
                p[0] = f32::NAN;
            }
            for a in 0..3 {
                g[a].push(p[a]);
            }
        }
    }
    g
}

#[test]
fn row_kernels_with_the_fast_gather_match_the_general_gather_bit_for_bit() {
    if !avx2_present() {
        return;
    }
    let d = Dims::new(19, 9, 7);
    let st = Stencil::new(d);
    let mut seed = 5u64;
    let f: Vec<f32> = field(d, &mut seed);
    let hat_f: Vec<f32> = field(d, &mut seed);
    let [gx, gy, gz] = test_points(d, 300, &mut seed);
    let n = gx.len();
    let phi_n: Vec<f32> = (0..n).map(|_| rng(&mut seed)).collect();
    let run = || {
        let (mut hat, mut bounds, mut out) = (vec![0.0; n], vec![[0.0; 2]; n], vec![0.0; n]);
        hat_row(&st, &f, &gx, &gy, &gz, &mut hat, &mut bounds);
        correct_row(&st, &hat_f, &gx, &gy, &gz, &phi_n, &hat, &bounds, &mut out);
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        (bits(&hat), bounds.iter().map(|b| b.map(f32::to_bits)).collect::<Vec<_>>(), bits(&out))
    };
    let (new, old) = (run(), general_only(run));
    assert_eq!(new.0, old.0, "hat");
    assert_eq!(new.1, old.1, "bounds");
    assert_eq!(new.2, old.2, "corrected");
    // Both paths occur: groups whose clamped bases lie within 8 samples.
    let near = (0..n / LANES)
        .filter(|grp| {
            let q = (0..LANES).map(|l| {
                let p = grp * LANES + l;
                st.clamped_cell(Vec3A::new(gx[p], gy[p], gz[p])).0
            });
            q.clone().max().unwrap() - q.min().unwrap() < LANES
        })
        .count();
    assert!(near > 30 && near < n / LANES - 30, "{near} of {} groups near", n / LANES);
    // And both agree with the scalar reference.
    for p in 0..n {
        let (h, b) = hat_one(&st, &f, Vec3A::new(gx[p], gy[p], gz[p]));
        assert_eq!((h.to_bits(), b.map(f32::to_bits)), (new.0[p], new.1[p]), "scalar hat {p}");
    }
}

#[test]
#[allow(clippy::needless_range_loop)] // l indexes three coordinate rows
fn pair_kernels_with_the_fast_gather_match_the_general_gather_bit_for_bit() {
    if !avx2_present() {
        return;
    }
    let d = Dims::new(23, 8, 6);
    let st = Stencil::new(d);
    let mut seed = 3u64;
    let (a, b) = (field(d, &mut seed), field(d, &mut seed));
    // A ring of R = 4 slots holding grid slabs 2..=5 at slot k & 3, plus
    // the copy of slot 0 (grid slab 4) after slot 3, as the fused pass.
    let (ring, sl) = (4usize, d.slab());
    let ring_of = |f: &[f32]| {
        let slab = |k: usize| f[k * sl..(k + 1) * sl].to_vec();
        [slab(4), slab(5), slab(2), slab(3), slab(4)].concat()
    };
    let (ra, rb) = (ring_of(&a), ring_of(&b));
    let [gx, gy, gz] = test_points(d, 400, &mut seed);
    let groups = gx.len() / LANES;
    let (mut inside, mut fast) = (0, 0);
    for grp in 0..groups {
        let r = grp * LANES..(grp + 1) * LANES;
        let mut g: [[f32; LANES]; 3] = [&gx, &gy, &gz].map(|c| c[r.clone()].try_into().unwrap());
        let run = |g: &[[f32; LANES]; 3], zmask: usize, (ha, hb): (&[f32], &[f32])| {
            let (mut h, mut bnd) = ([[0.0; LANES]; 2], [[[0.0; 2]; LANES]; 2]);
            let [h0, h1] = &mut h;
            let [b0, b1] = &mut bnd;
            let ok1 = pair_hat8(&st, &a, &b, g, h0, h1, b0, b1);
            let n = [&a[..LANES], &b[..LANES]];
            let (mut oa, mut ob) = ([0.0; LANES], [0.0; LANES]);
            let ok2 = pair_correct8(&st, ha, hb, g, n, [&h[0], &h[1]], [&bnd[0], &bnd[1]], [&mut oa, &mut ob], zmask);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (
                ok1,
                ok2,
                bits(&h.concat()),
                bnd.concat().concat().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                bits(&oa),
                bits(&ob),
            )
        };
        let new = run(&g, usize::MAX, (&a, &b));
        assert_eq!(new, general_only(|| run(&g, usize::MAX, (&a, &b))), "group {grp}, whole arrays");
        assert!(new.0 && new.1, "group {grp}: SIMD declined");
        // Zero-ghost cells of the pass-1 points, for the fast-path count.
        let q: Option<Vec<usize>> =
            (0..LANES).map(|l| st.inner_cell(Vec3A::new(g[0][l], g[1][l], g[2][l])).map(|c| c.0)).collect();
        if let Some(q) = q {
            inside += 1;
            fast += usize::from(q.iter().max().unwrap() - q.iter().min().unwrap() < LANES);
            // The pass-1 φ̂ and bounds against the scalar sampler.
            for l in 0..LANES {
                let (qb, t) = st.inner_cell(Vec3A::new(g[0][l], g[1][l], g[2][l])).unwrap();
                let (ca, cb) = (st.gather(&a, qb), st.gather(&b, qb));
                assert_eq!(new.2[l], lerp8a(&ca, t).to_bits(), "group {grp} lane {l}: φ̂ of a");
                assert_eq!(new.2[LANES + l], lerp8a(&cb, t).to_bits(), "group {grp} lane {l}: φ̂ of b");
                let (lo, hi) = min_max8(&cb);
                assert_eq!(new.3[2 * LANES + 2 * l..2 * LANES + 2 * l + 2], [lo.to_bits(), hi.to_bits()]);
            }
        }
        // The ring (zmask = R − 1): heads in the cells of slabs 2..=4 (the ring's).
        for z in &mut g[2] {
            *z = 2.0 + (z.abs() % 3.0).min(2.99);
        }
        let new = run(&g, ring - 1, (&ra, &rb));
        assert_eq!(new, general_only(|| run(&g, ring - 1, (&ra, &rb))), "group {grp}, ring");
        assert_eq!(new, run(&g, usize::MAX, (&a, &b)), "group {grp}: ring and whole array differ");
    }
    assert!(inside > 40 && inside < groups - 40 && fast > 20 && fast < inside, "{inside} groups inside, {fast} near");
}

/// The pair kernels on cells that touch the outside (at and past every
/// wall, far outside, ±∞, NaN), mixed with inside cells in a group,
/// against the scalar zero-ghost corners (`sample::corners2_zmask`),
/// the scalar limiter and the ring layout.
#[test]
#[allow(clippy::needless_range_loop)] // l indexes three coordinate rows
fn pair_kernels_read_zero_ghosts_as_the_scalar_corners() {
    if !avx2_present() {
        return;
    }
    let d = Dims::new(17, 6, 9);
    let st = Stencil::new(d);
    let mut seed = 21u64;
    let (a, b, ha, hb) = (field(d, &mut seed), field(d, &mut seed), field(d, &mut seed), field(d, &mut seed));
    // Rings of R = 4 slots (slab k in slot k & 3, slot 0 copied after slot
    // 3, as the fused pass) of the 9 slabs: the upper one holds slabs
    // 5..=8 (wrapped: slab 8 in slot 0), the lower one slabs 0..=3.
    let (ring, sl) = (4usize, d.slab());
    let ring_of = |f: &[f32], upper: bool| {
        let k0 = if upper { 5 } else { 0 };
        let slab = |slot: usize| (k0..k0 + ring).find(|k| k % ring == slot % ring).unwrap();
        (0..=ring).flat_map(|r| f[slab(r) * sl..(slab(r) + 1) * sl].to_vec()).collect::<Vec<f32>>()
    };
    let n = [d.nx, d.ny, d.nz].map(|v| v as f32);
    let special = [-1.0, -0.5, -1e-7, 0.0, f32::NEG_INFINITY, f32::INFINITY, f32::NAN, -3.0, 1e9];
    let (mut ghost_groups, mut lanes_out, mut low_ring) = (0, 0, 0);
    for grp in 0..600 {
        let mut g = [[0.0f32; LANES]; 3];
        for l in 0..LANES {
            for ax in 0..3 {
                let r = rng(&mut seed);
                g[ax][l] = match (grp + l + ax) % 7 {
                    // Near the low and high walls.
                    0 => r * 1.5 - 1.2,
                    1 => n[ax] - 2.0 + r * 1.8,
                    2 => special[(grp * 3 + l * 5 + ax) % special.len()],
                    3 => n[ax] - 1.0 + [0.0, 1e-6, 0.5, 1.0, 1.5][(grp + l) % 5],
                    _ => r * (n[ax] - 1.0),
                };
            }
            // Ring groups: cells whose inside corners are the ring's
            // slabs (base 5..=8 for the upper ring, −1..=2 for the lower
            // one: the low wall, NaN and −∞ there) or past the top (+∞).
            let z = g[2][l];
            match grp % 4 {
                1 => g[2][l] = if z.is_nan() { 6.0 } else { z.clamp(5.0, 9.5) },
                3 if z.is_finite() => g[2][l] = z.clamp(-3.0, 2.99),
                _ => {}
            }
            low_ring += usize::from(grp % 4 == 3 && (g[2][l] < 0.0 || g[2][l].is_nan()));
        }
        let inner = (0..LANES).all(|l| st.inner_cell(Vec3A::new(g[0][l], g[1][l], g[2][l])).is_some());
        ghost_groups += usize::from(!inner);
        let (mut h, mut bnd) = ([[0.0; LANES]; 2], [[[0.0; 2]; LANES]; 2]);
        {
            let [h0, h1] = &mut h;
            let [b0, b1] = &mut bnd;
            assert!(pair_hat8(&st, &a, &b, &g, h0, h1, b0, b1));
        }
        for l in 0..LANES {
            let p = Vec3A::new(g[0][l], g[1][l], g[2][l]);
            lanes_out += usize::from(st.inner_cell(p).is_none());
            let (ca, cb, t) = sample::corners2_zmask(&a, &b, d, p, usize::MAX);
            assert_eq!(h[0][l].to_bits(), lerp8a(&ca, t).to_bits(), "group {grp} lane {l} at {p}: φ̂ of a");
            assert_eq!(h[1][l].to_bits(), lerp8a(&cb, t).to_bits(), "group {grp} lane {l} at {p}: φ̂ of b");
            let ((alo, ahi), (blo, bhi)) = (min_max8(&ca), min_max8(&cb));
            assert_eq!(bnd[0][l].map(f32::to_bits), [alo.to_bits(), ahi.to_bits()], "group {grp} lane {l}");
            assert_eq!(bnd[1][l].map(f32::to_bits), [blo.to_bits(), bhi.to_bits()], "group {grp} lane {l}");
        }
        // Pass 2 at the same points as heads, on whole arrays and (odd
        // groups) on the ring; some lanes quiet.
        if grp % 3 == 0 {
            bnd[0][grp % LANES] = [0.25; 2];
            bnd[1][grp % LANES] = [0.25; 2];
        }
        let (na, nb) = (&a[grp % 40..grp % 40 + LANES], &b[grp % 40..grp % 40 + LANES]);
        let layouts: &[(usize, Vec<f32>, Vec<f32>)] = match grp % 4 {
            1 | 3 => &[
                (usize::MAX, ha.clone(), hb.clone()),
                (ring - 1, ring_of(&ha, grp % 4 == 1), ring_of(&hb, grp % 4 == 1)),
            ],
            _ => &[(usize::MAX, ha.clone(), hb.clone())],
        };
        for (zmask, fa, fb) in layouts {
            let (mut oa, mut ob) = ([0.0; LANES], [0.0; LANES]);
            let hs = [&h[0][..], &h[1][..]];
            assert!(pair_correct8(&st, fa, fb, &g, [na, nb], hs, [&bnd[0], &bnd[1]], [&mut oa, &mut ob], *zmask));
            for l in 0..LANES {
                let p = Vec3A::new(g[0][l], g[1][l], g[2][l]);
                let (ca, cb, t) = sample::corners2_zmask(&ha, &hb, d, p, usize::MAX);
                let ([alo, ahi], [blo, bhi]) = (bnd[0][l], bnd[1][l]);
                let (ea, eb) = if alo == ahi && blo == bhi {
                    (alo, blo)
                } else {
                    (
                        selle_limit(na[l], h[0][l], lerp8a(&ca, t), alo, ahi),
                        selle_limit(nb[l], h[1][l], lerp8a(&cb, t), blo, bhi),
                    )
                };
                let what = format!("group {grp} lane {l} at {p}, zmask {zmask}");
                assert_eq!((oa[l].to_bits(), ob[l].to_bits()), (ea.to_bits(), eb.to_bits()), "{what}");
            }
        }
    }
    assert!(ghost_groups > 400 && lanes_out > 1000, "{ghost_groups} groups touch the outside, {lanes_out} lanes");
    assert!(low_ring > 100, "{low_ring} lanes below the lower ring's first slab");
}

#[test]
#[allow(clippy::needless_range_loop)] // l indexes three coordinate rows
fn row_points8_matches_the_scalar_row_lerp_bit_for_bit() {
    if !avx2_present() {
        return;
    }
    let mut seed = 9u64;
    let (mut simd, mut declined) = (0, 0);
    // Field-to-trace spacing ratios: finer scalars (½), equal, coarser (> 1: wide spans).
    for (h, offset, nx) in [(0.5, 0.5, 20), (1.0, 0.0, 20), (1.0, 0.5, 9), (1.3, 0.5, 20), (0.25, 0.5, 3)] {
        let rl = super::super::trace::RowLerp::new(h, offset, 1.0, nx);
        let stride = nx + LANES;
        let rows: Vec<Vec<f32>> = (0..3).map(|_| (0..stride).map(|_| rng(&mut seed) * 2.0 - 1.0).collect()).collect();
        let row = [&rows[0][..], &rows[1][..], &rows[2][..]];
        // Field samples up to past the trace row's end (clamped).
        for i0 in 0..(nx as f32 / h) as usize + 4 {
            for sign in [1.0, -1.0] {
                let mut g = [[0.0; LANES]; 3];
                if !row_points8(&rl, row, i0, 3, 5, sign, &mut g) {
                    declined += 1;
                    let (b0, b7) = (rl.base(i0), rl.base(i0 + LANES - 1));
                    assert!((b7 + 1).min(nx - 1) - b0 >= LANES, "declined a span of ≤ 8 at {i0} (h {h})");
                    continue;
                }
                simd += 1;
                for l in 0..LANES {
                    let v = Vec3A::new((i0 + l) as f32, 3.0, 5.0);
                    let d = rl.at_soa(row, i0 + l);
                    let q = if sign < 0.0 { v - d } else { v + d };
                    let got = Vec3A::new(g[0][l], g[1][l], g[2][l]);
                    assert_eq!(got.to_array().map(f32::to_bits), q.to_array().map(f32::to_bits), "{i0} + {l} (h {h})");
                }
            }
        }
    }
    assert!(simd > 100 && declined > 4, "{simd} groups by SIMD, {declined} declined");
}

#[test]
fn simd_rows_match_the_scalar_reference_bit_for_bit() {
    let d = Dims::new(13, 7, 5);
    let st = Stencil::new(d);
    let mut seed = 7u64;
    let f: Vec<f32> = field(d, &mut seed);
    let hat_f: Vec<f32> = field(d, &mut seed);
    // Points inside, outside (clamped), on the last sample, and NaN.
    let n = 8 * 9 + 5;
    let coord = |seed: &mut u64, m: usize| rng(seed) * (m as f32 + 4.0) - 2.0;
    let mut gx: Vec<f32> = (0..n).map(|_| coord(&mut seed, d.nx)).collect();
    let gy: Vec<f32> = (0..n).map(|_| coord(&mut seed, d.ny)).collect();
    let gz: Vec<f32> = (0..n).map(|_| coord(&mut seed, d.nz)).collect();
    gx[3] = f32::NAN;
    gx[4] = (d.nx - 1) as f32;
    let (mut hat, mut bounds) = (vec![0.0; n], vec![[0.0; 2]; n]);
    hat_row(&st, &f, &gx, &gy, &gz, &mut hat, &mut bounds);
    let phi_n: Vec<f32> = (0..n).map(|_| rng(&mut seed)).collect();
    let mut out = vec![0.0; n];
    correct_row(&st, &hat_f, &gx, &gy, &gz, &phi_n, &hat, &bounds, &mut out);
    for p in 0..n {
        let g = Vec3A::new(gx[p], gy[p], gz[p]);
        let (h, b) = hat_one(&st, &f, g);
        assert_eq!((h.to_bits(), b.map(f32::to_bits)), (hat[p].to_bits(), bounds[p].map(f32::to_bits)), "hat {p}");
        let (q, t) = st.clamped_cell(g);
        let o = selle_limit(phi_n[p], h, lerp8a(&st.gather(&hat_f, q), t), b[0], b[1]);
        assert_eq!(o.to_bits(), out[p].to_bits(), "corrected {p}");
    }
    println!("SIMD path: {}", simd_enabled());
}
