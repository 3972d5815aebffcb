use super::*;
use crate::fluid::emitter::{FireEmitter, WindEmitter};

/// A fast plume with a fire jet and a gust of wind that ends mid-run, on
/// a non-cubic grid (32 cells on the longest side).
fn solver() -> FluidSolver {
    let p = FluidParams { velocity_resolution: 32, ..Default::default() };
    let domain = FluidDomain::explicit(Vec3::new(-1.0, 0.0, -0.8), Vec3::new(2.0, 2.0, 1.5), &p).unwrap();
    let fire = Emitter::Fire(FireEmitter {
        position: Vec3::new(0.1, 0.25, -0.05),
        radius: 0.2,
        temperature: 1100.0,
        speed: 4.0,
        smoke_rate: 1.0,
        start: 0.0,
        end: 1e9,
    });
    let wind = Emitter::Wind(WindEmitter {
        position: Vec3::new(-0.9, 1.0, 0.0),
        half_size: Vec3::new(0.2, 0.3, 0.3),
        direction: Vec3::new(1.0, 0.2, 0.1),
        speed: 6.0,
        start: 0.3,
        end: 0.9,
    });
    FluidSolver::new(domain, &p, &SimulationParams::default(), vec![fire, wind]).unwrap()
}

fn bits(s: &FluidSolver) -> Vec<u32> {
    let v = s.velocity();
    [s.temperature_excess(), s.smoke(), &v.u[..], &v.v[..], &v.w[..]]
        .iter()
        .flat_map(|f| f.iter().map(|x| x.to_bits()))
        .collect()
}

#[test]
fn handed_traces_give_the_same_step_as_fresh_ones() {
    let (mut handed, mut fresh) = (solver(), solver());
    let mut refreshed = 0;
    for n in 0..50 {
        // Another dt for a few steps: the hand-over must be dropped.
        let dt = if (20..23).contains(&n) { 0.02 } else { 0.03 };
        refreshed += usize::from(handed.vel_scratch.traces_ready());
        handed.step(dt);
        fresh.vel_scratch.drop_traces();
        fresh.step(dt);
        assert!(bits(&handed) == bits(&fresh), "step {n}: handed-over traces changed the result");
    }
    // Every step but the first and the dt changes had a hand-over (the
    // jet writes faces every step, so each was a partial refresh).
    assert!(refreshed >= 45, "only {refreshed} steps used handed-over traces");
    let t_max = handed.temperature_excess().iter().fold(0.0f32, |m, &v| m.max(v));
    assert!(t_max > 100.0, "no plume: max ΔT {t_max}");
}

#[test]
fn a_written_velocity_drops_the_hand_over() {
    let mut s = solver();
    s.step(0.03);
    assert!(s.vel_scratch.traces_ready());
    s.velocity_mut().u[5] += 1.0;
    assert!(!s.vel_scratch.traces_ready());
    s.step(0.03);
    s.project_now();
    assert!(!s.vel_scratch.traces_ready());
}
