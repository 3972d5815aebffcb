use super::*;

#[test]
fn buoyancy_signs() {
    assert!(buoyancy(0.05, 0.0, 0.03, 100.0) > 0.0);
    assert!(buoyancy(0.05, 0.0, 0.03, -10.0) < 0.0);
    assert!(buoyancy(0.05, 1.0, 0.03, 0.0) < 0.0);
}

#[test]
fn damping_is_exponential() {
    let f = damping_factor(0.5, 2.0);
    assert!((f - (-1.0f32).exp()).abs() < 1e-6);
    assert_eq!(damping_factor(0.0, 1.0), 1.0);
}

#[test]
fn confinement_is_zero_without_gradient() {
    assert_eq!(confinement(1.0, 0.1, Vec3::ZERO, Vec3::X), Vec3::ZERO);
}
