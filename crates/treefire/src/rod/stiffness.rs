//! Physical stiffness of a round wooden rod element and the XPBD compliances
//! built from it ([P17 §6.3.2], [KS16 §4]; XPBD: \[MMC16\]).
//!
//! A rod of radius r has cross-section A = πr², second moment I = πr⁴/4 and
//! polar moment J = πr⁴/2. Its elastic energy per unit length is
//! ½(G·A·γ₁² + G·A·γ₂² + E·A·γ₃²) for the stretch–shear strain γ and
//! ½(E·I·κ₁² + E·I·κ₂² + G·J·κ₃²) for the bend–twist strain κ ([KS16 §4]).
//! XPBD writes an energy ½·Cᵀα⁻¹C in the constraint C, so the compliance α of
//! each constraint follows from the stiffness and the discretisation below.

use std::f32::consts::PI;

/// Cross-section area A = π r², m².
#[inline]
pub fn area(r: f32) -> f32 {
    PI * r * r
}

/// Second moment of area of a disk about a diameter, I = π r⁴ / 4, m⁴.
#[inline]
pub fn second_moment(r: f32) -> f32 {
    0.25 * PI * r * r * r * r
}

/// Polar moment of a disk, J = π r⁴ / 2, m⁴.
#[inline]
pub fn polar_moment(r: f32) -> f32 {
    0.5 * PI * r * r * r * r
}

/// Compliances [shear, stretch] of a stretch–shear constraint C = (x_b − x_a)/l − d3
/// ([KS16 Eq. 31]) of rest length `l` (m) and radius `r` (m), in (N m)⁻¹:
/// the element's energy is ½·l·Σ K_k γ_k², so α_k = 1 / (l · K_k) with K = (G·A, G·A, E·A).
#[inline]
pub fn stretch_shear_compliance(e: f32, g: f32, r: f32, l: f32) -> [f32; 2] {
    let a = area(r);
    [1.0 / (l * g * a), 1.0 / (l * e * a)]
}

/// Compliances [bend, twist] of a bend–twist constraint C = Ω − Ω0 on the
/// (curvature-free) Darboux vector Ω = Im(q̄_p q_c) ([KS16 Eq. 29–32]).
///
/// The curvature is κ = 2Ω/l̄ (l̄ the mean rest length of the two elements, m), and
/// the joint's energy is ½·l̄·Σ K_k κ_k² = ½·(4/l̄)·Σ K_k Ω_k², so α_k = l̄ / (4 K_k)
/// with K = (E·I, E·I, G·J), in (N m)⁻¹.
#[inline]
pub fn bend_twist_compliance(e: f32, g: f32, r: f32, mean_length: f32) -> [f32; 2] {
    [mean_length / (4.0 * e * second_moment(r)), mean_length / (4.0 * g * polar_moment(r))]
}

/// Moment of inertia of a solid cylinder segment of mass `m` (kg), radius `r`
/// and length `l` (m) about a diameter through its centre, m(3r² + l²)/12, kg m².
///
/// The quaternion of an element carries this inertia (a scalar: \[KS16\] treats q
/// with one inverse mass). The l²/12 part is the rigid-segment inertia; it keeps
/// the orientation from being much lighter than the particles it is coupled to
/// (which would slow Gauss–Seidel down badly) and adds only ≈ (l/L)²·0.3 to the
/// kinetic energy of a beam's first bending mode (< 0.1 % with 20 elements).
#[inline]
pub fn element_inertia(m: f32, r: f32, l: f32) -> f32 {
    m * (3.0 * r * r + l * l) / 12.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_of_a_unit_disk() {
        assert!((area(1.0) - PI).abs() < 1e-6);
        assert!((second_moment(1.0) - PI / 4.0).abs() < 1e-6);
        assert!((polar_moment(2.0) - 8.0 * PI).abs() < 1e-4);
    }

    #[test]
    fn compliance_falls_with_radius_as_the_beam_formulas_say() {
        let (e, g) = (8e9, 6e8);
        let a = bend_twist_compliance(e, g, 0.01, 0.1);
        let b = bend_twist_compliance(e, g, 0.02, 0.1);
        assert!((a[0] / b[0] - 16.0).abs() < 1e-3);
        let s = stretch_shear_compliance(e, g, 0.01, 0.1);
        let t = stretch_shear_compliance(e, g, 0.02, 0.1);
        assert!((s[1] / t[1] - 4.0).abs() < 1e-4);
        assert!(s[0] > s[1], "shear is softer than stretch");
    }
}
