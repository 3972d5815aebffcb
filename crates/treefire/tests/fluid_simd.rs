//! The AVX2 kernels of the fluid (dispatched through `fluid::simd`) give
//! bit-identical results to the scalar path over whole solver steps (dense
//! and with active tiles). On a CPU without AVX2 both runs take the scalar
//! path and the test only checks that.

mod plume_support;

use treefire::fluid::FluidSolver;
use treefire::fluid::{force_scalar, simd_enabled};
use treefire::params::FluidParams;

fn run(sparse: bool, steps: usize) -> FluidSolver {
    let p = FluidParams { velocity_resolution: 24, sparse, ..Default::default() };
    let mut s = plume_support::small_plume(&p);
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
