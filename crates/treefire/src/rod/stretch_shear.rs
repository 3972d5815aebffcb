//! Stretch–shear constraint of one rod element ([KS16 §4.1], Eq. 31–37), in
//! XPBD form.
//!
//! C(x_a, x_b, q) = (x_b − x_a)/l − d3(q), d3 = q·e3·q̄ ([KS16 Eq. 31]): the
//! edge, scaled by the rest length, must equal the element's tangent director.
//! The corrections are [KS16 Eq. 37] with the XPBD compliance added to the
//! denominator: Δx_a = −w_a/l · Δλ, Δx_b = +w_b/l · Δλ, Δq = 2·w_q · Δλ̂·q·e3
//! (the "q·ē3" rotation term of Eq. 37; Δλ̂ the pure quaternion of Δλ).

use glam::{Quat, Vec3};

#[cfg(test)]
/// Result of one stretch–shear projection: position corrections of both
/// particles and the (unnormalised) quaternion correction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StretchShearCorrection {
    /// Δx_a, m.
    pub dx_a: Vec3,
    /// Δx_b, m.
    pub dx_b: Vec3,
    /// Δq (add to q, then normalise).
    pub dq: Quat,
    /// The constraint value before the projection, in the material frame
    /// (x, y shear, z stretch), unitless.
    pub violation: Vec3,
}

/// Constraint value C = (x_b − x_a)/l − d3(q) ([KS16 Eq. 31]), world frame, unitless.
#[inline]
pub fn stretch_shear_violation(x_a: Vec3, x_b: Vec3, q: Quat, l: f32) -> Vec3 {
    (x_b - x_a) / l - q * Vec3::Z
}

#[cfg(test)]
/// One XPBD projection of the stretch–shear constraint ([KS16 Eq. 37]).
///
/// - `x_a`, `x_b`: particle positions, m; `w_a`, `w_b`: their inverse masses, kg⁻¹;
/// - `q`: element orientation; `w_q`: its quaternion inverse mass 1/(4·I), (kg m²)⁻¹;
/// - `l`: rest length, m;
/// - `alpha_tilde`: [shear, stretch] compliance divided by the substep squared, α/Δt².
///
/// The constraint is solved component-wise in the material frame so that shear
/// (d1, d2; stiffness G·A) and stretch (d3; E·A) have their own compliance.
/// Departure from \[KS16\]: a unit quaternion cannot change |d3|, so the stretch
/// component gets no quaternion term (its 4·w_q is dropped from the denominator
/// and no Δq along d3 is made, which normalisation would discard anyway); this
/// keeps the effective stretch stiffness equal to E·A.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn project_stretch_shear(
    x_a: Vec3,
    x_b: Vec3,
    w_a: f32,
    w_b: f32,
    q: Quat,
    w_q: f32,
    l: f32,
    alpha_tilde: [f32; 2],
) -> StretchShearCorrection {
    let c_world = stretch_shear_violation(x_a, x_b, q, l);
    let c = q.conjugate() * c_world;
    let w_pos = (w_a + w_b) / (l * l);
    let shear = -1.0 / (w_pos + 4.0 * w_q + alpha_tilde[0]);
    let stretch = -1.0 / (w_pos + alpha_tilde[1]);
    let dl_perp = q * Vec3::new(c.x * shear, c.y * shear, 0.0);
    let dl = dl_perp + (q * Vec3::Z) * (c.z * stretch);
    let lam = Quat::from_xyzw(dl_perp.x, dl_perp.y, dl_perp.z, 0.0);
    let dq = lam * q * Quat::from_xyzw(0.0, 0.0, 1.0, 0.0) * (2.0 * w_q);
    StretchShearCorrection { dx_a: dl * (-w_a / l), dx_b: dl * (w_b / l), dq, violation: c }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_correction_at_rest() {
        let q = Quat::from_rotation_x(0.3);
        let xb = q * Vec3::Z * 0.2;
        let c = project_stretch_shear(Vec3::ZERO, xb, 1.0, 1.0, q, 1.0, 0.2, [0.0, 0.0]);
        assert!(c.dx_a.length() < 1e-6 && c.dx_b.length() < 1e-6 && c.dq.length() < 1e-6);
    }

    #[test]
    fn a_hard_projection_removes_the_violation() {
        let q = Quat::from_rotation_y(0.2);
        let (xa, xb) = (Vec3::new(0.0, 0.01, 0.0), Vec3::new(0.02, -0.01, 0.25));
        let l = 0.2;
        let c = project_stretch_shear(xa, xb, 2.0, 3.0, q, 5.0, l, [0.0, 0.0]);
        let q2 = (q + c.dq).normalize();
        let after = stretch_shear_violation(xa + c.dx_a, xb + c.dx_b, q2, l);
        let before = stretch_shear_violation(xa, xb, q, l);
        assert!(after.length() < 0.05 * before.length(), "{before} -> {after}");
    }

    #[test]
    fn compliance_softens_the_projection() {
        let q = Quat::IDENTITY;
        let xb = Vec3::new(0.0, 0.0, 0.3);
        let hard = project_stretch_shear(Vec3::ZERO, xb, 1.0, 1.0, q, 1.0, 0.2, [0.0, 0.0]);
        let soft = project_stretch_shear(Vec3::ZERO, xb, 1.0, 1.0, q, 1.0, 0.2, [0.0, 50.0]);
        assert!(soft.dx_b.length() < 0.5 * hard.dx_b.length());
    }
}
