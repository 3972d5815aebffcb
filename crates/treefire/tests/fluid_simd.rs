//! The AVX2 row kernels of `fluid::simd` give bit-identical results to the
//! scalar path over whole solver steps (dense and with active tiles). On a CPU
//! without AVX2 both runs take the scalar path and the test only checks that.

use treefire::fluid::simd::{force_scalar, simd_enabled};
use treefire::fluid::{Emitter, FireEmitter, FluidDomain, FluidSolver};
use treefire::glam::Vec3;
use treefire::params::{FluidParams, SimulationParams};

fn run(sparse: bool, steps: usize) -> FluidSolver {
    let p = FluidParams { velocity_resolution: 24, sparse, ..Default::default() };
    let domain = FluidDomain::explicit(Vec3::new(-1.0, 0.0, -0.8), Vec3::new(2.0, 2.0, 1.6), &p).unwrap();
    let fire = Emitter::Fire(FireEmitter {
        position: Vec3::new(0.15, 0.25, -0.1),
        radius: 0.2,
        temperature: 1000.0,
        speed: 2.0,
        smoke_rate: 1.0,
        start: 0.0,
        end: 1e9,
    });
    let mut s = FluidSolver::new(domain, &p, &SimulationParams::default(), vec![fire]).unwrap();
    for _ in 0..steps {
        s.step(0.03);
    }
    s
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn simd_and_scalar_paths_are_bit_identical() {
    // This is the only test of this binary: `force_scalar` is process-wide.
    let with_simd = simd_enabled();
    println!("AVX2 path available: {with_simd}");
    for sparse in [false, true] {
        force_scalar(false);
        let a = run(sparse, 60);
        force_scalar(true);
        let b = run(sparse, 60);
        force_scalar(false);
        assert!(a.temperature_excess().iter().any(|&t| t > 100.0), "no plume");
        assert!(bits(a.temperature_excess()) == bits(b.temperature_excess()), "T differs (sparse {sparse})");
        assert!(bits(a.smoke()) == bits(b.smoke()), "S differs (sparse {sparse})");
        let (u, v) = (a.velocity(), b.velocity());
        for axis in 0..3 {
            assert!(bits(u.component(axis)) == bits(v.component(axis)), "velocity {axis} differs (sparse {sparse})");
        }
    }
}
