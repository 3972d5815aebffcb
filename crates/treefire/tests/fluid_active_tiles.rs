//! Active tiles (docs/physics.md "Active tiles"): the per-tile trace reach is
//! exact (bit-identical to computing every sample) in a flow that is fast in
//! one place and slow elsewhere, the sparse fire solver agrees with the
//! dense one on a plume, and so does it with velocity tiles, within a
//! stated tolerance.

use treefire::fluid::{advect_pair, AdvectScratch, Layout, TraceVelocity};
use treefire::fluid::{Dims, Emitter, FireEmitter, FluidDomain, FluidSolver};
use treefire::glam::{Vec3, Vec3A};
use treefire::params::{FluidParams, SimulationParams};

#[test]
fn local_reach_is_exact_in_a_fast_jet() {
    // Scalars at 2× the velocity resolution, as in the solver. A narrow jet
    // moves 3 cells per step; the rest of the air moves 0.05 cells per step.
    let (n, up) = (96usize, 2usize);
    let (d, vd) = (Dims::new(n, n, n), Dims::new(n / up, n / up, n / up));
    let h = 1.0 / n as f32;
    let dx = h * up as f32;
    let dt = 0.01;
    let vel: Vec<Vec3A> = (0..vd.len())
        .map(|q| {
            let m = vd.nx;
            let p = (Vec3::new((q % m) as f32, ((q / m) % m) as f32, (q / (m * m)) as f32) + 0.5) * dx;
            let r = ((p.x - 0.5).powi(2) + (p.z - 0.5).powi(2)).sqrt();
            let jet = if r < 0.1 { 3.0 * h / dt } else { 0.0 };
            Vec3A::new(0.05 * h / dt, jet + 0.02 * h / dt, -0.03 * h / dt)
        })
        .collect();
    let pos = |q: usize| (Vec3::new((q % n) as f32, ((q / n) % n) as f32, (q / (n * n)) as f32) + 0.5) * h;
    let a0: Vec<f32> =
        (0..d.len()).map(|q| if (pos(q) - Vec3::new(0.5, 0.2, 0.5)).length() < 0.08 { 500.0 } else { 0.0 }).collect();
    let b0: Vec<f32> =
        (0..d.len()).map(|q| if (pos(q) - Vec3::new(0.2, 0.6, 0.3)).length() < 0.06 { 1.0 } else { 0.0 }).collect();
    let tv = TraceVelocity::new(&vel, vd, dx);
    let lay = Layout::new(d, h, Vec3::splat(0.5));
    let run = |mut s: AdvectScratch| {
        let (mut a, mut b) = (a0.clone(), b0.clone());
        let (mut a2, mut b2) = (vec![0.0; d.len()], vec![0.0; d.len()]);
        let mut active = Vec::new();
        for _ in 0..20 {
            advect_pair(tv, lay, dt, &a, &b, &mut a2, &mut b2, &mut s, true);
            std::mem::swap(&mut a, &mut a2);
            std::mem::swap(&mut b, &mut b2);
            active.push(s.activity().map_or(1.0, |t| t.active_count() as f64 / t.active.len() as f64));
        }
        (a, b, active)
    };
    let tiled = run(AdvectScratch::for_grids(d, vd));
    let full = run(AdvectScratch::without_tiles(d.len()));
    let mean = tiled.2.iter().sum::<f64>() / tiled.2.len() as f64;
    println!("active tiles: mean {:.1} %", 100.0 * mean);
    assert!(tiled.0.iter().any(|&v| v > 1.0) && tiled.1.iter().any(|&v| v > 0.1), "blobs vanished");
    assert!(mean < 0.5, "the local reach should leave most tiles inactive: {mean}");
    assert!(tiled.0 == full.0 && tiled.1 == full.1, "tiled pass differs from the full pass");
}

fn plume(sparse: bool, steps: usize) -> (FluidSolver, f64) {
    let p = FluidParams { velocity_resolution: 32, sparse, ..Default::default() };
    plume_with(p, steps)
}

fn plume_with(p: FluidParams, steps: usize) -> (FluidSolver, f64) {
    let domain = FluidDomain::explicit(Vec3::new(-1.0, 0.0, -1.0), Vec3::new(2.0, 2.0, 2.0), &p).unwrap();
    let fire = Emitter::Fire(FireEmitter {
        position: Vec3::new(0.1, 0.25, -0.05),
        radius: 0.15,
        temperature: 1000.0,
        speed: 1.5,
        smoke_rate: 1.0,
        start: 0.0,
        end: 1e9,
    });
    let mut s = FluidSolver::new(domain, &p, &SimulationParams::default(), vec![fire]).unwrap();
    let mut active = 0.0;
    for _ in 0..steps {
        s.step(0.03);
        let (a, n) = if p.sparse_velocity > 0.0 { s.active_velocity_tiles() } else { s.active_tiles() };
        active += a as f64 / n as f64;
    }
    (s, active / steps as f64)
}

#[test]
fn sparse_and_dense_solvers_agree_on_a_plume() {
    let steps = 80;
    let (dense, act_d) = plume(false, steps);
    let (sparse, act_s) = plume(true, steps);
    let (td, ts) = (dense.temperature_excess(), sparse.temperature_excess());
    let t_max = td.iter().fold(0.0f32, |m, &v| m.max(v));
    let dt_max = td.iter().zip(ts).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    let (sd, ss) = (dense.smoke(), sparse.smoke());
    let s_max = sd.iter().fold(0.0f32, |m, &v| m.max(v));
    let ds_max = sd.iter().zip(ss).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    let (ud, us) = (dense.speed(), sparse.speed());
    let u_max = ud.iter().fold(0.0f32, |m, &v| m.max(v));
    let du_max = ud.iter().zip(&us).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    println!(
        "after {steps} steps: max|dT|/maxT = {:.3e}, max|dS|/maxS = {:.3e}, max|d|u||/max|u| = {:.3e}; \
         active tiles dense {:.1} %, sparse {:.1} %",
        dt_max / t_max,
        ds_max / s_max,
        du_max / u_max,
        100.0 * act_d,
        100.0 * act_s
    );
    assert!(t_max > 100.0, "no plume: max dT {t_max}");
    assert!(dt_max / t_max < 0.01, "temperature differs by {} of its peak", dt_max / t_max);
    assert!(ds_max / s_max < 0.01, "smoke differs by {} of its peak", ds_max / s_max);
    assert!(act_s <= act_d, "sparse stepped more tiles ({act_s}) than dense ({act_d})");
    // The default thresholds (1 K, 0.01) must keep the fields
    // within 1e-4 relative L2 and total of the dense ones (measured 0 here; on
    // the Fig. 1 tree scene 3e-8 / 4e-8, docs/physics.md "Active tiles").
    let (l2_t, sum_t) = rel_l2_and_sum(td, ts);
    let (l2_s, sum_s) = rel_l2_and_sum(sd, ss);
    println!("relative L2 dT {l2_t:.2e}, dS {l2_s:.2e}; totals dT {sum_t:.2e}, dS {sum_s:.2e}");
    for (what, v) in [("L2 T", l2_t), ("total T", sum_t), ("L2 S", l2_s), ("total S", sum_s)] {
        assert!(v < 1e-4, "sparse {what} differs from dense by {v:.3e} (relative)");
    }
}

/// Relative L2 difference ‖a − b‖ / ‖a‖ and relative difference of the sums.
fn rel_l2_and_sum(a: &[f32], b: &[f32]) -> (f64, f64) {
    let n = a.iter().map(|&v| (v as f64).powi(2)).sum::<f64>().sqrt();
    let d = a.iter().zip(b).map(|(&x, &y)| ((x - y) as f64).powi(2)).sum::<f64>().sqrt();
    let (sa, sb) = (a.iter().map(|&v| v as f64).sum::<f64>(), b.iter().map(|&v| v as f64).sum::<f64>());
    (d / n, (sa - sb).abs() / sa.abs())
}

#[test]
fn velocity_tiles_agree_with_dense_within_tolerance() {
    // The plume is chaotic: a 1 mm/s kick on one face of the dense solver
    // after step 1 already changes T by 0.7 % (relative L2) at step 80
    // (docs/physics.md "Active tiles"), so the comparison is in L2 and in the
    // totals, not pointwise.
    let dense = |steps| plume_with(FluidParams { velocity_resolution: 32, sparse: false, ..Default::default() }, steps);
    let tiled =
        |steps| plume_with(FluidParams { velocity_resolution: 32, sparse_velocity: 0.01, ..Default::default() }, steps);
    for (steps, tol_l2) in [(20usize, 1e-3), (80, 0.05)] {
        let ((d, _), (s, act)) = (dense(steps), tiled(steps));
        let (t, sm) =
            (rel_l2_and_sum(d.temperature_excess(), s.temperature_excess()), rel_l2_and_sum(d.smoke(), s.smoke()));
        let u = rel_l2_and_sum(&d.speed(), &s.speed());
        println!(
            "after {steps} steps: relative L2 dT {:.2e}, dS {:.2e}, d|u| {:.2e}; totals dT {:.2e}, dS {:.2e}; \
             active velocity tiles {:.1} %",
            t.0,
            sm.0,
            u.0,
            t.1,
            sm.1,
            100.0 * act
        );
        assert!(d.temperature_excess().iter().any(|&v| v > 100.0), "no plume");
        assert!(t.0 < tol_l2 && sm.0 < tol_l2 && u.0 < tol_l2, "L2 differences {t:?} {sm:?} {u:?} over {tol_l2}");
        assert!(t.1 < 5e-3 && sm.1 < 5e-3, "heat or smoke totals differ: {t:?} {sm:?}");
        assert!(act < 1.0, "no velocity tile was ever inactive");
    }
}
