//! Coupling API: heat splats give the same joules at any resolution, and the
//! samplers read ambient / zero outside the domain.

use treefire::fluid::{FluidDomain, FluidSolver};
use treefire::glam::Vec3;
use treefire::params::{FluidParams, SimulationParams};

fn solver(n: u32) -> FluidSolver {
    let p = FluidParams { velocity_resolution: n, ..Default::default() };
    let d = FluidDomain::explicit(Vec3::new(-1.0, 0.0, -1.0), Vec3::new(2.0, 2.0, 2.0), &p).unwrap();
    FluidSolver::new(d, &p, &SimulationParams::default(), vec![]).unwrap()
}

#[test]
fn splatted_heat_is_conserved_across_resolutions() {
    let pts = [Vec3::new(0.013, 0.71, -0.29), Vec3::new(-0.5, 1.2, 0.33), Vec3::new(0.9, 0.4, 0.1)];
    let energy = [2.0e3, 5.0e2, 1.0e3];
    let total: f64 = energy.iter().map(|&e| e as f64).sum();
    for n in [16, 32, 48] {
        let mut s = solver(n);
        assert_eq!(s.splat_heat_batch(&pts, &energy), 0);
        assert!(!s.splat_heat(Vec3::new(5.0, 0.0, 0.0), 1e6), "outside must be dropped");
        let pending = s.pending_heat();
        s.step(0.03);
        let e = s.thermal_energy();
        println!("n = {n}: pending {pending:.2} J, in grid after a step {e:.2} J");
        assert!((pending - total).abs() < 0.01 * total);
        assert!((e - total).abs() < 0.01 * total, "n = {n}: {e} J vs {total} J");
    }
}

#[test]
fn samplers_read_ambient_and_zero_outside() {
    let mut s = solver(16);
    assert_eq!(s.sample_temperature(Vec3::new(0.0, -1.0, 0.0)), 20.0);
    assert_eq!(s.sample_velocity(Vec3::new(0.0, 5.0, 0.0)), Vec3::ZERO);
    s.velocity_mut().v.iter_mut().for_each(|v| *v = 1.5);
    let v = s.sample_velocity(Vec3::new(0.1, 1.0, 0.2));
    assert!((v - Vec3::new(0.0, 1.5, 0.0)).length() < 1e-5);
    s.splat_smoke(Vec3::new(0.0, 1.0, 0.0), 0.5);
    s.splat_heat(Vec3::new(0.0, 1.0, 0.0), 1000.0);
    s.step(0.01);
    assert!(s.sample_temperature(Vec3::new(0.0, 1.0, 0.0)) > 20.0);
    let amount: f32 = s.smoke().iter().sum::<f32>() * s.domain().scalar_cell_volume();
    assert!((amount - 0.5).abs() < 0.01 * 0.5, "smoke {amount}");
}

/// The parallel `splat_sources` against per-point `splat_heat` /
/// `splat_smoke` calls in order: the same bits in both source buffers for
/// any thread count (runs of slabs split differently), with points that
/// share cells, straddle the run seams, sit on or outside the walls, are
/// NaN, or have nothing to give (and the landed joules to round-off).
#[test]
fn parallel_splat_matches_the_serial_splat_bit_for_bit() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 40) as f32 / (1u64 << 24) as f32
    };
    let n = 4000;
    let mut pts = Vec::with_capacity(n);
    let (mut heat, mut smoke) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let p = match i % 5 {
            // A tight cluster: many points per cell.
            0 | 1 => Vec3::new(0.1 * rnd(), 0.8 + 0.1 * rnd(), 0.05 * rnd() - 0.2),
            // Anywhere in the box, and a little beyond it.
            2 => Vec3::new(2.2 * rnd() - 1.1, 2.2 * rnd() - 0.1, 2.2 * rnd() - 1.1),
            // On the walls.
            3 => Vec3::new(-1.0, 2.0 * rnd(), if rnd() < 0.5 { -1.0 } else { 0.999_99 }),
            _ => Vec3::new(2.0 * rnd() - 1.0, 2.0 * rnd(), 2.0 * rnd() - 1.0),
        };
        pts.push(if i % 97 == 0 { Vec3::new(f32::NAN, 1.0, 0.0) } else { p });
        heat.push(if i % 7 == 0 {
            0.0
        } else if i % 11 == 0 {
            -5.0
        } else {
            3.0e3 * rnd()
        });
        smoke.push(if i % 3 == 0 { 0.0 } else { rnd() });
    }
    let dt = 0.03;
    let mut serial = solver(24);
    let mut landed_serial = 0.0f64;
    for i in 0..n {
        if heat[i] > 0.0 && serial.splat_heat(pts[i], heat[i] * dt) {
            landed_serial += (heat[i] * dt) as f64;
        }
        if smoke[i] > 0.0 {
            serial.splat_smoke(pts[i], smoke[i] * dt);
        }
    }
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (sh, ss) = serial.pending_sources();
    assert!(sh.iter().filter(|&&v| v != 0.0).count() > 500, "the points reach many cells");
    for threads in [1, 2, 3, 5] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut par = solver(24);
        let landed = pool.install(|| par.splat_sources(&pts, &heat, &smoke, dt));
        // Twice: sources accumulate.
        let again = pool.install(|| par.splat_sources(&pts[..100], &heat[..100], &smoke[..100], dt));
        let mut reference = serial.clone();
        let mut landed_again = 0.0f64;
        for i in 0..100 {
            if heat[i] > 0.0 && reference.splat_heat(pts[i], heat[i] * dt) {
                landed_again += (heat[i] * dt) as f64;
            }
            if smoke[i] > 0.0 {
                reference.splat_smoke(pts[i], smoke[i] * dt);
            }
        }
        // Landed joules: summed per half of the points, so equal to round-off.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(landed, landed_serial), "{threads} threads: landed {landed} vs {landed_serial} J");
        assert!(close(again, landed_again), "{threads} threads: second batch landed {again} vs {landed_again} J");
        let ((ph, ps), (rh, rs)) = (par.pending_sources(), reference.pending_sources());
        assert!(bits(ph) == bits(rh), "{threads} threads: heat sources differ");
        assert!(bits(ps) == bits(rs), "{threads} threads: smoke sources differ");
        let _ = (sh, ss);
    }
}
