//! When the rods' direct solve refactorises: a calm tree keeps its factorisation
//! across frames, a turned element, a burnt radius or a break forces a new one,
//! and keeping it does not change a swinging beam's motion measurably.

use treefire::glam::{Quat, Vec3};
use treefire::params::RodParams;
use treefire::rod::RodState;

mod rod_support;

use rod_support::{dt, g, rod};

/// A horizontal 1 m rod of radius 1 cm, 20 elements, no ground.
fn beam(params: &RodParams) -> RodState {
    rod(1.0, 0.01, 20, Vec3::X, params)
}

#[test]
fn a_resting_rod_keeps_its_factorisation_until_something_changes() {
    let mut s = beam(&RodParams::default());
    s.preload(g());
    for _ in 0..20 {
        s.step(dt(), g());
    }
    assert_eq!(s.factorisations, 1, "at rest only the first frame factorises");
    // An element turned by 10 mrad: the next frame factorises again.
    s.q[10] = Quat::from_rotation_y(0.01) * s.q[10];
    s.step(dt(), g());
    assert!(s.factorisations >= 2, "{}", s.factorisations);
    for _ in 0..200 {
        s.step(dt(), g());
    }
    let settled = s.factorisations;
    s.step(dt(), g());
    assert_eq!(s.factorisations, settled, "settled again");
    // Burning: 0.1 % less radius is below the threshold, 1 % is above.
    let mass = s.elem_mass.clone();
    let mut radius = s.elem_radius.clone();
    radius[5] *= 0.999;
    s.set_burnt(&radius, &mass);
    s.step(dt(), g());
    assert_eq!(s.factorisations, settled);
    radius[5] *= 0.99;
    s.set_burnt(&radius, &mass);
    s.step(dt(), g());
    assert_eq!(s.factorisations, settled + 1);
    // A break factorises (twice when the broken-off piece has contact candidates: 10 substeps).
    s.break_joint(15);
    s.step(dt(), g());
    assert!(s.factorisations >= settled + 2, "{}", s.factorisations);
}

#[test]
fn refactor_angle_zero_factorises_every_frame() {
    let mut s = beam(&RodParams::default());
    s.refactor_angle = 0.0;
    s.preload(g());
    for _ in 0..10 {
        s.step(dt(), g());
    }
    assert_eq!(s.factorisations, 10);
    s.refactor_angle = f32::NAN;
    s.step(dt(), g());
    assert_eq!(s.factorisations, 11, "NaN is treated as 0");
}

#[test]
fn keeping_the_factorisation_does_not_change_a_swinging_beam() {
    // Released straight under gravity, undamped: it swings about its sag (≈ 5 mm).
    let params = RodParams { damping: 0.0, ..RodParams::default() };
    let (mut kept, mut every) = (beam(&params), beam(&params));
    every.refactor_angle = 0.0;
    let tip = kept.particle_count() - 1;
    let (mut worst, mut amplitude) = (0.0f32, 0.0f32);
    for _ in 0..(3.0 / dt()) as usize {
        kept.step(dt(), g());
        every.step(dt(), g());
        worst = worst.max(kept.x[tip].distance(every.x[tip]));
        amplitude = amplitude.max(-every.x[tip].y);
    }
    println!(
        "tip difference up to {worst:.2e} m of a {amplitude:.4} m swing; {} vs {} factorisations",
        kept.factorisations, every.factorisations
    );
    assert!(amplitude > 5e-3);
    assert!(worst < 0.01 * amplitude, "{worst} of {amplitude}");
}
