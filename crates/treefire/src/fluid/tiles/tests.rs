//! Tests of the activity tiles against plain references.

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
            (0..vn[a]).map(|n| ((((n as f32 + 0.5) * c - off[a]).max(0.0) as usize) / TILE).min(tn[a] - 1)).collect()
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
