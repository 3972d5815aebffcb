//! The fused force / sub-grid passes (vorticity and strain in
//! one slab pass, the ideal-gas buoyancy inside the force slab, the eddy
//! viscosity fused with the face update, the source rows skipped when all
//! zero) reorder no floating-point operation, with and without splat sources: after 40 plume steps T, S and
//! u, v, w hash to the same bits as the code before them (commit d5c95c5,
//! hashes recorded from that build). A change of any bit in any field fails.
//! Regenerate (only after an intended change of the numerics) with
//! `TREEFIRE_PRINT_GOLDEN=1 cargo test --release -p treefire --test fluid_forces_golden -- --nocapture`.

mod plume_support;

use treefire::fluid::FluidSolver;
use treefire::glam::Vec3;
use treefire::params::FluidParams;

fn run(p: FluidParams, splat: bool, steps: usize) -> FluidSolver {
    let mut s = plume_support::small_plume(&p);
    for n in 0..steps {
        if splat {
            // Splat sources as the tree coupling makes them: near the plume,
            // and one far from it (a quiet tile's source row).
            let t = n as f32 * 0.01;
            let pts = [Vec3::new(-0.3 + t, 0.6, 0.2), Vec3::new(0.5, 1.1 - t, -0.4), Vec3::new(-0.9, 1.8, 0.7)];
            s.splat_heat_batch(&pts, &[4.0e3, 2.0e3, 1.0e3]);
            s.splat_smoke_batch(&pts, &[0.5, 0.2, 0.1]);
        }
        s.step(0.03);
    }
    s
}

/// FNV-1a over the bit patterns of T, S, u, v, w.
fn hash(s: &FluidSolver) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |v: &[f32]| {
        for x in v {
            h ^= x.to_bits() as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(s.temperature_excess());
    eat(s.smoke());
    for axis in 0..3 {
        eat(s.velocity().component(axis));
    }
    h
}

fn cases() -> Vec<(&'static str, FluidParams, bool)> {
    // `sparse: false` (the default is true) so that "dense" is the dense
    // solver; the quiet thresholds pinned (ε_T = 0.01 K, ε_S = 1e-4, not the
    // defaults) so that the hashes test the fusion alone and do not move with the defaults.
    let base = FluidParams {
        velocity_resolution: 24,
        sparse: false,
        sparse_temperature: 0.01,
        sparse_smoke: 1e-4,
        ..Default::default()
    };
    vec![
        ("dense", base.clone(), false),
        ("sparse", FluidParams { sparse: true, ..base.clone() }, false),
        ("sparse_velocity", FluidParams { sparse: true, sparse_velocity: 0.02, ..base.clone() }, false),
        ("no_eddy", FluidParams { smagorinsky: 0.0, ideal_gas_buoyancy: false, ..base.clone() }, false),
        ("no_vorticity", FluidParams { vorticity: 0.0, ..base.clone() }, false),
        ("neither", FluidParams { vorticity: 0.0, smagorinsky: 0.0, ..base.clone() }, false),
        ("dense_splat", base.clone(), true),
        ("sparse_splat", FluidParams { sparse: true, ..base }, true),
    ]
}

const GOLDEN: [(&str, u64); 8] = [
    ("dense", 0xc0924598237a2721),
    ("sparse", 0xc0924598237a2721),
    ("sparse_velocity", 0x6cc5bbae61a0020b),
    ("no_eddy", 0x994b56abb2aea60f),
    ("no_vorticity", 0x94c8f800c00c1e00),
    ("neither", 0x17a5ad424dda8d14),
    ("dense_splat", 0xa851cbd45a9987da),
    ("sparse_splat", 0xa851cbd45a9987da),
];

#[test]
fn plume_fields_match_the_pre_fusion_bits() {
    let print = std::env::var_os("TREEFIRE_PRINT_GOLDEN").is_some();
    for ((name, p, splat), (gname, want)) in cases().into_iter().zip(GOLDEN) {
        assert_eq!(name, gname);
        let s = run(p, splat, 40);
        assert!(s.temperature_excess().iter().any(|&t| t > 100.0), "{name}: no plume");
        let got = hash(&s);
        if print {
            println!("    (\"{name}\", {got:#018x}),");
        } else {
            assert_eq!(got, want, "{name}: fields differ from the pre-fusion code (hash {got:#018x})");
        }
    }
}
