//! MacCormack advection with the limiter of \[S08\] ([P17 §5]): a smooth blob
//! in uniform flow converges at second order, creates no new extrema, and a
//! constant field stays exactly constant.

use treefire::fluid::Dims;
use treefire::fluid::{advect_pair, AdvectScratch, Layout, TraceVelocity};
use treefire::glam::{Vec3, Vec3A};

const U: Vec3 = Vec3::new(0.3, 0.2, 0.1);
const C0: Vec3 = Vec3::new(0.35, 0.38, 0.4);
const SIGMA: f32 = 0.1;

fn gauss(p: Vec3, c: Vec3) -> f32 {
    (-(p - c).length_squared() / (2.0 * SIGMA * SIGMA)).exp()
}

/// Advects a Gaussian for 1 s of flow time at n³ and returns (L2 error, min, max).
fn run(n: usize) -> (f64, f32, f32) {
    let d = Dims::new(n, n, n);
    let h = 1.0 / n as f32;
    let lay = Layout::new(d, h, Vec3::splat(0.5));
    let pos = |q: usize| {
        let (i, j, k) = (q % n, (q / n) % n, q / (n * n));
        (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * h
    };
    let mut a: Vec<f32> = (0..d.len()).map(|q| gauss(pos(q), C0)).collect();
    let mut b = vec![0.0; d.len()];
    let (mut a2, mut b2) = (vec![0.0; d.len()], vec![0.0; d.len()]);
    let vel = vec![Vec3A::from(U); d.len()];
    let tv = TraceVelocity::new(&vel, d, h);
    let mut s = AdvectScratch::new(d.len());
    let total = 1.0f32;
    let steps = (total / (0.8 * h / U.max_element())).ceil() as usize;
    let dt = total / steps as f32;
    for _ in 0..steps {
        advect_pair(tv, lay, dt, &a, &b, &mut a2, &mut b2, &mut s, true);
        std::mem::swap(&mut a, &mut a2);
        std::mem::swap(&mut b, &mut b2);
    }
    let c1 = C0 + U * total;
    let mut e2 = 0.0f64;
    for (q, &v) in a.iter().enumerate() {
        let e = (v - gauss(pos(q), c1)) as f64;
        e2 += e * e;
    }
    let (lo, hi) = a.iter().fold((f32::MAX, f32::MIN), |(l, u), &v| (l.min(v), u.max(v)));
    ((e2 / d.len() as f64).sqrt(), lo, hi)
}

#[test]
fn maccormack_blob_converges_at_order_above_1_5_without_new_extrema() {
    let (e1, lo1, hi1) = run(24);
    let (e2, lo2, hi2) = run(48);
    let ratio = e1 / e2;
    println!("L2 error n=24: {e1:.3e}, n=48: {e2:.3e}, ratio {ratio:.2} (order {:.2})", ratio.log2());
    assert!(ratio > 2f64.powf(1.5), "ratio {ratio}");
    for (lo, hi) in [(lo1, hi1), (lo2, hi2)] {
        assert!(lo >= 0.0 && hi <= 1.0, "new extrema: [{lo}, {hi}]");
    }
}

#[test]
fn constant_field_stays_exactly_constant() {
    let n = 24;
    let d = Dims::new(n, n, n);
    let h = 1.0 / n as f32;
    // A swirl that vanishes within 4 cells of the walls, so no trace leaves the box.
    let vel: Vec<Vec3A> = (0..d.len())
        .map(|q| {
            let (i, j, k) = (q % n, (q / n) % n, q / (n * n));
            let inner = [i, j, k].iter().all(|&c| c >= 4 && c < n - 4);
            let p = (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * h - 0.5;
            if inner {
                Vec3A::new(-p.y, p.x + 0.3 * p.z, 0.2)
            } else {
                Vec3A::ZERO
            }
        })
        .collect();
    let tv = TraceVelocity::new(&vel, d, h);
    let lay = Layout::new(d, h, Vec3::splat(0.5));
    let mut a = vec![0.7f32; d.len()];
    let mut b = vec![3.25f32; d.len()];
    let (mut a2, mut b2) = (vec![0.0; d.len()], vec![0.0; d.len()]);
    let mut s = AdvectScratch::new(d.len());
    for _ in 0..20 {
        advect_pair(tv, lay, 0.05, &a, &b, &mut a2, &mut b2, &mut s, true);
        std::mem::swap(&mut a, &mut a2);
        std::mem::swap(&mut b, &mut b2);
    }
    assert!(a.iter().all(|&v| v == 0.7), "field a changed");
    assert!(b.iter().all(|&v| v == 3.25), "field b changed");
}

#[test]
fn skipping_quiet_tiles_is_exact() {
    // Two small blobs in a swirl: the tiled pass (which skips tiles whose traces
    // can only reach zeros) must give bit-identical results to the full pass.
    let n = 40;
    let d = Dims::new(n, n, n);
    let h = 1.0 / n as f32;
    let pos = |q: usize| (Vec3::new((q % n) as f32, ((q / n) % n) as f32, (q / (n * n)) as f32) + 0.5) * h;
    let vel: Vec<Vec3A> = (0..d.len())
        .map(|q| {
            let p = pos(q) - 0.5;
            Vec3A::new(-p.y * 2.0, p.x * 2.0 + 0.3, 0.4)
        })
        .collect();
    let a0: Vec<f32> =
        (0..d.len()).map(|q| if (pos(q) - Vec3::new(0.3, 0.4, 0.5)).length() < 0.08 { 2.0 } else { 0.0 }).collect();
    let b0: Vec<f32> =
        (0..d.len()).map(|q| if (pos(q) - Vec3::new(0.7, 0.6, 0.3)).length() < 0.1 { 1.0 } else { 0.0 }).collect();
    let tv = TraceVelocity::new(&vel, d, h);
    let lay = Layout::new(d, h, Vec3::splat(0.5));
    let run = |mut s: AdvectScratch| {
        let (mut a, mut b) = (a0.clone(), b0.clone());
        let (mut a2, mut b2) = (vec![0.0; d.len()], vec![0.0; d.len()]);
        for _ in 0..15 {
            advect_pair(tv, lay, 0.02, &a, &b, &mut a2, &mut b2, &mut s, true);
            std::mem::swap(&mut a, &mut a2);
            std::mem::swap(&mut b, &mut b2);
        }
        (a, b)
    };
    let tiled = run(AdvectScratch::for_grid(d));
    let full = run(AdvectScratch::without_tiles(d.len()));
    assert!(tiled.0.iter().any(|&v| v > 0.0), "blob vanished");
    assert!(tiled == full, "tiled pass differs from the full pass");
}

/// T and S of a swirl with a strong, varying z flow on an odd-sized grid
/// (partial tile segments, blobs touching the zero-ghost border), advected
/// `steps` times with scratch `s` inside a pool of `threads` threads.
fn swirl_run(mut s: AdvectScratch, threads: usize, dt: f32, steps: usize) -> (Vec<u32>, Vec<u32>, bool) {
    let d = Dims::new(37, 29, 41);
    let h = 1.0 / 40.0;
    let pos = |q: usize| (Vec3::new((q % 37) as f32, ((q / 37) % 29) as f32, (q / (37 * 29)) as f32) + 0.5) * h;
    // Trace grid at half resolution (as the solver's velocity grid).
    let vd = Dims::new(19, 15, 21);
    let vel: Vec<Vec3A> = (0..vd.len())
        .map(|q| {
            let p = Vec3::new((q % 19) as f32, ((q / 19) % 15) as f32, (q / (19 * 15)) as f32) * 2.0 * h - 0.5;
            Vec3A::new(-p.y * 3.0, p.x * 3.0 + 0.2, 1.5 * (6.0 * p.x).sin() - 0.4)
        })
        .collect();
    let blob = |q: usize, c: Vec3, r: f32, v: f32| if (pos(q) - c).length() < r { v } else { 0.0 };
    let a0: Vec<f32> = (0..d.len()).map(|q| blob(q, Vec3::new(0.3, 0.4, 0.5), 0.12, 2.0)).collect();
    let b0: Vec<f32> = (0..d.len()).map(|q| blob(q, Vec3::new(0.85, 0.6, 0.05), 0.15, 1.0)).collect();
    let tv = TraceVelocity::new(&vel, vd, 2.0 * h);
    let lay = Layout::new(d, h, Vec3::splat(0.5));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    // One ring per thread, made before the steps (the step never allocates).
    s.reserve_fused_rings(d, vd.nx, threads);
    let mut fused = true;
    let (a, b) = pool.install(|| {
        let (mut a, mut b) = (a0.clone(), b0.clone());
        let (mut a2, mut b2) = (vec![0.0; d.len()], vec![0.0; d.len()]);
        for _ in 0..steps {
            advect_pair(tv, lay, dt, &a, &b, &mut a2, &mut b2, &mut s, true);
            fused &= s.last_pass_fused();
            std::mem::swap(&mut a, &mut a2);
            std::mem::swap(&mut b, &mut b2);
        }
        (a, b)
    });
    if dt < 0.1 {
        assert!(a.iter().any(|&v| v > 0.1) && b.iter().any(|&v| v > 0.1), "blobs vanished (dt {dt})");
    }
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    (bits(&a), bits(&b), fused)
}

#[test]
fn fused_slab_ring_pass_is_bit_identical_to_the_two_passes() {
    let d = Dims::new(37, 29, 41);
    let two_pass = |tiles: bool| {
        let mut s = if tiles { AdvectScratch::for_grid(d) } else { AdvectScratch::without_tiles(d.len()) };
        s.fused = false;
        s
    };
    for dt in [0.01, 0.03] {
        for tiles in [false, true] {
            let (ra, rb, fused) = swirl_run(two_pass(tiles), 1, dt, 12);
            assert!(!fused);
            // (More chunks than busy tile slabs: empty chunks between the cuts.)
            for threads in [1, 2, 3, 5, 8] {
                let s = if tiles { AdvectScratch::for_grid(d) } else { AdvectScratch::without_tiles(d.len()) };
                let (a, b, fused) = swirl_run(s, threads, dt, 12);
                assert!(fused, "fused pass not taken (dt {dt})");
                assert!(a == ra && b == rb, "fused differs: dt {dt}, tiles {tiles}, {threads} threads");
            }
        }
    }
    // A z-displacement range wider than the largest ring: the two passes run.
    let s = AdvectScratch::for_grid(d);
    let (a, b, fused) = swirl_run(s, 2, 0.4, 2);
    let (ra, rb, _) = swirl_run(two_pass(true), 2, 0.4, 2);
    assert!(!fused && a == ra && b == rb);
}
