//! Whole-solver behaviour ([P17 §5]): buoyancy moves hot air up and cold air
//! down, a centred plume stays mirror-symmetric, heat above ambient never
//! grows without sources, and a strong fire runs 2,000 steps without NaN.

use treefire::fluid::{Emitter, FireEmitter, FluidDomain, FluidSolver};
use treefire::glam::Vec3;
use treefire::params::{FluidParams, SimulationParams};

fn solver(n: u32, emitters: Vec<Emitter>) -> FluidSolver {
    let p = FluidParams { velocity_resolution: n, ..Default::default() };
    let d = FluidDomain::explicit(Vec3::new(-0.8, 0.0, -0.8), Vec3::new(1.6, 1.6, 1.6), &p).unwrap();
    FluidSolver::new(d, &p, &SimulationParams::default(), emitters).unwrap()
}

fn set_blob(s: &mut FluidSolver, centre: Vec3, radius: f32, excess: f32) {
    let d = *s.domain();
    let (sd, h) = (d.scalar_dims(), d.scalar_dx());
    let t = s.temperature_excess_mut();
    for k in 0..sd.nz {
        for j in 0..sd.ny {
            for i in 0..sd.nx {
                let p = d.origin + (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * h;
                if (p - centre).length() < radius {
                    t[sd.idx(i, j, k)] = excess;
                }
            }
        }
    }
}

/// Height of the centroid of |T − T_amb|.
fn centroid_y(s: &FluidSolver) -> f32 {
    let d = *s.domain();
    let (sd, h) = (d.scalar_dims(), d.scalar_dx());
    let (mut m, mut my) = (0.0f64, 0.0f64);
    for (q, &t) in s.temperature_excess().iter().enumerate() {
        let j = (q / sd.nx) % sd.ny;
        let y = d.origin.y + (j as f32 + 0.5) * h;
        m += t.abs() as f64;
        my += (t.abs() * y) as f64;
    }
    (my / m) as f32
}

fn fire(radius: f32, temperature: f32, speed: f32, smoke_rate: f32) -> Emitter {
    Emitter::Fire(FireEmitter {
        position: Vec3::new(0.0, 0.15, 0.0),
        radius,
        temperature,
        speed,
        smoke_rate,
        start: 0.0,
        end: 1e9,
    })
}

#[test]
fn hot_blob_rises_and_cold_blob_sinks() {
    for (excess, sign) in [(300.0, 1.0), (-15.0, -1.0)] {
        let mut s = solver(24, vec![]);
        set_blob(&mut s, Vec3::new(0.0, 0.8, 0.0), 0.2, excess);
        let y0 = centroid_y(&s);
        for _ in 0..30 {
            s.step(0.03);
        }
        let dy = centroid_y(&s) - y0;
        println!("excess {excess} K: centroid moved {dy:+.4} m");
        assert!(sign * dy > 0.01, "excess {excess}: dy = {dy}");
    }
}

#[test]
fn centred_plume_stays_mirror_symmetric() {
    let mut s = solver(24, vec![fire(0.12, 1100.0, 2.0, 1.0)]);
    for _ in 0..60 {
        s.step(0.03);
    }
    let sd = s.domain().scalar_dims();
    let t = s.temperature_excess();
    let max = t.iter().fold(0.0f32, |m, &v| m.max(v.abs()));
    let mut worst = 0.0f32;
    for k in 0..sd.nz {
        for j in 0..sd.ny {
            for i in 0..sd.nx {
                let a = t[sd.idx(i, j, k)];
                worst = worst.max((a - t[sd.idx(sd.nx - 1 - i, j, k)]).abs());
                worst = worst.max((a - t[sd.idx(i, j, sd.nz - 1 - k)]).abs());
            }
        }
    }
    println!("max excess {max:.1} K, worst mirror difference {worst:.3e} K");
    assert!(max > 100.0);
    // Round-off differs between mirrored cells and the rising plume amplifies
    // it; after 60 steps it must still be within 2 % of the peak.
    assert!(worst <= 0.02 * max, "asymmetry {worst} of {max}");
}

#[test]
fn without_sources_peak_heat_only_decreases() {
    // Full dynamics: the limiter creates no new maxima, diffusion (r ≤ 1/6) is a
    // convex average and cooling only pulls towards ambient, so the peak falls.
    let mut s = solver(24, vec![]);
    set_blob(&mut s, Vec3::new(0.1, 0.6, -0.1), 0.25, 400.0);
    let mut max_prev = 400.0f32;
    for n in 0..80 {
        s.step(0.03);
        let max = s.temperature_excess().iter().fold(f32::MIN, |m, &v| m.max(v));
        assert!(max <= max_prev + 1e-3, "step {n}: max {max} > {max_prev}");
        max_prev = max;
    }
    println!("peak excess 400 -> {max_prev:.1} K");
}

#[test]
fn without_sources_or_motion_total_heat_only_decreases() {
    // Still air (no buoyancy): only diffusion (conservative inside, losing heat
    // through the T = T_amb walls) and cooling act, so total heat never grows.
    // (MacCormack advection itself is not conservative, so with motion the total
    // may wobble by a fraction of a percent; the peak test above covers that case.)
    let p = FluidParams {
        velocity_resolution: 24,
        buoyancy_temperature: 0.0,
        buoyancy_smoke: 0.0,
        alpha: 5e-3,
        ..Default::default()
    };
    let d = FluidDomain::explicit(Vec3::new(-0.8, 0.0, -0.8), Vec3::new(1.6, 1.6, 1.6), &p).unwrap();
    let mut s = FluidSolver::new(d, &p, &SimulationParams::default(), vec![]).unwrap();
    set_blob(&mut s, Vec3::new(0.5, 0.3, -0.1), 0.25, 400.0);
    let mut e_prev = s.thermal_energy();
    let e0 = e_prev;
    for n in 0..80 {
        s.step(0.03);
        let e = s.thermal_energy();
        assert!(e <= e_prev * (1.0 + 1e-6), "step {n}: energy {e} > {e_prev}");
        e_prev = e;
    }
    println!("energy {e0:.4e} J -> {e_prev:.4e} J");
    assert!(e_prev < e0);
}

#[test]
fn strong_fire_runs_2000_steps_without_nan() {
    // 20³ velocity + 40³ scalars keeps the 2,000 steps to about a minute on 2 cores.
    let mut s = solver(20, vec![fire(0.2, 1500.0, 6.0, 20.0)]);
    for n in 0..2000 {
        s.step(0.03);
        if n % 250 == 249 {
            assert!(s.velocity().is_finite(), "velocity NaN at step {n}");
            assert!(s.temperature_excess().iter().all(|v| v.is_finite()), "T NaN at step {n}");
            assert!(s.smoke().iter().all(|v| v.is_finite()), "S NaN at step {n}");
        }
    }
    let max = s.temperature_excess().iter().fold(f32::MIN, |m, &v| m.max(v));
    assert!(max <= 1500.0 - 20.0 + 1e-2, "max excess {max}");
}
