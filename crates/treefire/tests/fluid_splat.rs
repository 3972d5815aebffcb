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

/// A box of velocity resolution `n` and `size`, centred on x and z at 0, from y = 0.
fn solver_box(n: u32, size: Vec3) -> FluidSolver {
    let p = FluidParams { velocity_resolution: n, ..Default::default() };
    let d = FluidDomain::explicit(Vec3::new(-0.5 * size.x, 0.0, -0.5 * size.z), size, &p).unwrap();
    FluidSolver::new(d, &p, &SimulationParams::default(), vec![]).unwrap()
}

/// Splats the points with `splat_sources` on `threads` threads (twice: the
/// whole batch, then its first 100 points, as sources accumulate) and with
/// per-point `splat_heat` / `splat_smoke` calls in order, and asserts the
/// same bits in both source buffers and the same landed joules to round-off.
/// Returns how many heat cells the serial splat reached.
fn assert_parallel_matches_serial(
    make: impl Fn() -> FluidSolver,
    pts: &[Vec3],
    heat: &[f32],
    smoke: &[f32],
    threads: &[usize],
) -> usize {
    let dt = 0.03;
    let serial_splat = |s: &mut FluidSolver, m: usize| {
        let mut landed = 0.0f64;
        for i in 0..m {
            if heat[i] > 0.0 && s.splat_heat(pts[i], heat[i] * dt) {
                landed += (heat[i] * dt) as f64;
            }
            if smoke[i] > 0.0 {
                s.splat_smoke(pts[i], smoke[i] * dt);
            }
        }
        landed
    };
    let mut serial = make();
    let landed_serial = serial_splat(&mut serial, pts.len());
    let first = pts.len().min(100);
    let mut reference = serial.clone();
    let landed_again = serial_splat(&mut reference, first);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for &t in threads {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap();
        let mut par = make();
        let landed = pool.install(|| par.splat_sources(pts, heat, smoke, dt));
        let again = pool.install(|| par.splat_sources(&pts[..first], &heat[..first], &smoke[..first], dt));
        // Landed joules: summed per half of the points, so equal to round-off.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(landed, landed_serial), "{t} threads: landed {landed} vs {landed_serial} J");
        assert!(close(again, landed_again), "{t} threads: second batch landed {again} vs {landed_again} J");
        let ((ph, ps), (rh, rs)) = (par.pending_sources(), reference.pending_sources());
        assert!(bits(ph) == bits(rh), "{t} threads: heat sources differ");
        assert!(bits(ps) == bits(rs), "{t} threads: smoke sources differ");
    }
    serial.pending_sources().0.iter().filter(|&&v| v != 0.0).count()
}

/// Points of a tree-like batch: clusters, anywhere in (and a little beyond)
/// a 2 m box, on its walls, a few NaN; heat and smoke with zeros and
/// negative values among them.
fn batch(n: usize, flat: f32) -> (Vec<Vec3>, Vec<f32>, Vec<f32>) {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 40) as f32 / (1u64 << 24) as f32
    };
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
        let p = Vec3::new(p.x, p.y, p.z * flat);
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
    (pts, heat, smoke)
}

/// The parallel `splat_sources` against per-point `splat_heat` /
/// `splat_smoke` calls in order: the same bits in both source buffers for
/// any thread count (runs of slabs split differently), with points that
/// share cells, straddle the run seams, sit on or outside the walls, are
/// NaN, or have nothing to give (and the landed joules to round-off).
#[test]
fn parallel_splat_matches_the_serial_splat_bit_for_bit() {
    let (pts, heat, smoke) = batch(4000, 1.0);
    let reached = assert_parallel_matches_serial(|| solver(24), &pts, &heat, &smoke, &[1, 2, 3, 5]);
    assert!(reached > 500, "the points reach only {reached} cells");
}

/// The same in a flat box of 8 scalar slabs, with more threads than slabs
/// (one run per slab), and a batch with nothing to give (no hot points:
/// the sources stay zero, nothing lands).
#[test]
fn parallel_splat_matches_with_more_threads_than_slabs_and_no_hot_points() {
    let flat = || solver_box(24, Vec3::new(2.0, 2.0, 0.05));
    assert_eq!(flat().domain().scalar_dims().nz, 8, "the flat box's scalar slabs");
    let (pts, heat, smoke) = batch(3000, 0.025);
    let reached = assert_parallel_matches_serial(flat, &pts, &heat, &smoke, &[2, 9, 16]);
    assert!(reached > 300, "the points reach only {reached} cells");
    let cold = vec![0.0; pts.len()];
    assert_eq!(assert_parallel_matches_serial(flat, &pts, &cold, &cold, &[1, 2, 9]), 0);
    let mut s = flat();
    assert_eq!(s.splat_sources(&pts, &cold, &cold, 0.03), 0.0);
    assert!(s.pending_sources().0.iter().chain(s.pending_sources().1).all(|&v| v == 0.0));
}
