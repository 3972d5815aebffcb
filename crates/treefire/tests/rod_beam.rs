//! Beam theory against the XPBD Cosserat rods at the default frame step and
//! substeps: a horizontal cantilever's sag under its own weight (δ = wL⁴/8EI),
//! its first natural frequency (f = 1.875²/2π·√(EI/ρAL⁴)), a twisted rod
//! untwisting, and energy that does not grow without forces.

use treefire::glam::{Quat, Vec3};
use treefire::params::RodParams;
use treefire::rod::{area, second_moment, RodState};

mod rod_support;

use rod_support::{dt, g, rod, RHO};

/// (length, radius) of the test beams: a 1 m branch of 1 cm radius and a 2 m one of 1.5 cm.
const BEAMS: [(f32, f32); 2] = [(1.0, 0.01), (2.0, 0.015)];

#[test]
fn cantilever_sag_matches_beam_theory() {
    for (len, r) in BEAMS {
        let params = RodParams { damping: 8.0, ..RodParams::default() };
        let mut s = rod(len, r, 20, Vec3::X, &params);
        let tip = s.particle_count() - 1;
        for _ in 0..(8.0 / dt()) as usize {
            s.step(dt(), g());
        }
        let sag = -s.x[tip].y;
        let ei = params.young_modulus * second_moment(r);
        let w = RHO * area(r) * 9.81;
        let theory = w * len.powi(4) / (8.0 * ei);
        let err = (sag - theory).abs() / theory;
        println!("L={len} r={r}: sag {sag:.5} m, theory {theory:.5} m, error {:.2} %", 100.0 * err);
        assert!(err < 0.05, "sag {sag} vs {theory}");
    }
}

#[test]
fn cantilever_first_frequency_matches_beam_theory() {
    for (len, r) in BEAMS {
        let params = RodParams { damping: 0.0, ..RodParams::default() };
        let mut s = rod(len, r, 20, Vec3::X, &params);
        let tip = s.particle_count() - 1;
        let ei = params.young_modulus * second_moment(r);
        let rho_a = RHO * area(r);
        let theory = 1.875f32.powi(2) / std::f32::consts::TAU * (ei / (rho_a * len.powi(4))).sqrt();
        let steps = (6.0 / dt()) as usize;
        let ys: Vec<f32> = (0..steps)
            .map(|_| {
                s.step(dt(), g());
                s.x[tip].y
            })
            .collect();
        let mean = ys.iter().sum::<f32>() / ys.len() as f32;
        // Upward zero crossings of y − mean, linearly interpolated.
        let mut crossings = Vec::new();
        for k in 1..ys.len() {
            let (a, b) = (ys[k - 1] - mean, ys[k] - mean);
            if a < 0.0 && b >= 0.0 {
                crossings.push((k as f32 - 1.0 + a / (a - b)) * dt());
            }
        }
        assert!(crossings.len() > 5, "no oscillation: {crossings:?}");
        let f = (crossings.len() - 1) as f32 / (crossings[crossings.len() - 1] - crossings[0]);
        let err = (f - theory).abs() / theory;
        println!("L={len} r={r}: f {f:.3} Hz, theory {theory:.3} Hz, error {:.2} %", 100.0 * err);
        assert!(err < 0.05, "f {f} vs {theory}");
    }
}

#[test]
fn twisted_rod_untwists_to_rest() {
    let params = RodParams::default();
    let mut s = rod(1.0, 0.01, 20, Vec3::Y, &params);
    for e in 0..s.element_count() {
        s.q[e] *= Quat::from_rotation_z(0.05 * e as f32);
    }
    let twist = |s: &RodState| (0..s.element_count()).map(|e| s.bend_twist_strain(e).z.abs()).fold(0.0, f32::max);
    let before = twist(&s);
    for _ in 0..(3.0 / dt()) as usize {
        s.step(dt(), Vec3::ZERO);
    }
    let after = twist(&s);
    println!("max twist violation {before:.4} -> {after:.2e}");
    assert!(before > 0.02);
    assert!(after < 1e-3 * before, "{before} -> {after}");
    assert!(s.kinetic_energy() < 1e-6);
}

#[test]
fn energy_does_not_grow_without_forces() {
    let params = RodParams { damping: 0.0, ..RodParams::default() };
    let mut s = rod(1.0, 0.01, 20, Vec3::X, &params);
    // Kick: a bending and a twisting velocity field.
    for i in 1..s.particle_count() {
        let t = i as f32 / 20.0;
        s.v[i] = Vec3::new(0.0, 0.5 * t * t, 0.2 * t);
    }
    for e in 0..s.element_count() {
        s.omega[e] = Vec3::new(3.0, 0.0, 0.0);
    }
    let mut e0 = None;
    let mut peak = 0.0f64;
    for _ in 0..(5.0 / dt()) as usize {
        s.step(dt(), Vec3::ZERO);
        let e = s.kinetic_energy() + s.elastic_energy();
        e0.get_or_insert(e);
        peak = peak.max(e);
    }
    let e0 = e0.unwrap();
    println!("energy after first frame {e0:.4e} J, peak {peak:.4e} J");
    assert!(e0 > 0.0);
    assert!(peak <= 1.02 * e0, "energy grew: {e0} -> {peak}");
}
