//! Bend–twist constraint between a parent and a child element ([KS16 §4.2],
//! Eq. 29–40), in XPBD form.
//!
//! The discrete Darboux vector Ω = Im(q̄_p·q_c) ([KS16 Eq. 29], without the 2/l̄
//! factor, which goes into the compliance) must equal its rest value Ω0 (up to
//! the double cover, see [`bend_twist_violation`]). Its
//! gradients are ∂(λ·Ω)/∂q_c = q_p·λ̂ and ∂(λ·Ω)/∂q_p = −q_c·λ̂ (λ̂ the pure
//! quaternion of λ), both of norm |λ| for unit quaternions, which gives the
//! corrections of [KS16 Eq. 40] with the XPBD compliance in the denominator.

use glam::{Quat, Vec3};

/// C = Ω − Ω0 in the parent's frame: x, y bending about d1, d2, z twist about d3. Unitless.
///
/// Double cover ([KS16 Eq. 34]): q_c and −q_c are the same frame. \[KS16\] picks
/// the closer of ±Ω0; departure from \[KS16\]: we flip Ω instead when the scalar
/// part of w = q̄_p·q_c is negative (w and −w are the same relative rotation, and
/// rest rotations are below 180°). The \[KS16\] test is ambiguous when Ω0 is small
/// (|Ω − Ω0| ≈ |Ω + Ω0| near Ω = 0), which silently undid the gravity preload
/// of straight branches.
#[inline]
pub fn bend_twist_violation(q_p: Quat, q_c: Quat, rest_darboux: Vec3) -> Vec3 {
    let w = q_p.conjugate() * q_c;
    let omega = Vec3::new(w.x, w.y, w.z);
    let omega = if w.w < 0.0 { -omega } else { omega };
    omega - rest_darboux
}

#[cfg(test)]
/// One XPBD projection of the bend–twist constraint ([KS16 Eq. 40]).
///
/// - `q_p`, `q_c`: parent and child orientations; `w_p`, `w_c`: their quaternion
///   inverse masses 1/(4·I), (kg m²)⁻¹;
/// - `rest_darboux`: Ω0;
/// - `alpha_tilde`: [bend, twist] compliance divided by the substep squared.
///
/// Returns (Δq_p, Δq_c, C before the projection); add and normalise.
#[inline]
pub fn project_bend_twist(
    q_p: Quat,
    w_p: f32,
    q_c: Quat,
    w_c: f32,
    rest_darboux: Vec3,
    alpha_tilde: [f32; 2],
) -> (Quat, Quat, Vec3) {
    let c = bend_twist_violation(q_p, q_c, rest_darboux);
    let w = w_p + w_c;
    let bend = -1.0 / (w + alpha_tilde[0]);
    let twist = -1.0 / (w + alpha_tilde[1]);
    // The gradient of the (possibly flipped) Ω carries the flip's sign.
    let sign = if (q_p.conjugate() * q_c).w < 0.0 { -1.0 } else { 1.0 };
    let lam = Quat::from_xyzw(c.x * bend, c.y * bend, c.z * twist, 0.0) * sign;
    ((q_c * lam) * -w_p, (q_p * lam) * w_c, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_correction_at_rest() {
        let qp = Quat::from_rotation_x(0.4);
        let qc = qp * Quat::from_rotation_y(0.3);
        let w = qp.conjugate() * qc;
        let (a, b, c) = project_bend_twist(qp, 1.0, qc, 1.0, Vec3::new(w.x, w.y, w.z), [0.0, 0.0]);
        assert!(a.length() < 1e-6 && b.length() < 1e-6 && c.length() < 1e-6);
    }

    #[test]
    fn projection_reduces_bend_and_twist_and_respects_the_double_cover() {
        let qp = Quat::from_rotation_z(0.1);
        let rest = Vec3::ZERO;
        for qc in [qp * Quat::from_rotation_x(0.3) * Quat::from_rotation_z(0.2), -(qp * Quat::from_rotation_y(0.25))] {
            let before = bend_twist_violation(qp, qc, rest).length();
            let (dp, dc, _) = project_bend_twist(qp, 1.0, qc, 2.0, rest, [0.0, 0.0]);
            let after = bend_twist_violation((qp + dp).normalize(), (qc + dc).normalize(), rest).length();
            assert!(after < 0.1 * before, "{before} -> {after}");
        }
    }

    #[test]
    fn a_pinned_parent_does_not_move() {
        let qp = Quat::IDENTITY;
        let qc = Quat::from_rotation_x(0.2);
        let (dp, dc, _) = project_bend_twist(qp, 0.0, qc, 1.0, Vec3::ZERO, [0.0, 0.0]);
        assert_eq!(dp.length(), 0.0);
        assert!(dc.length() > 0.0);
    }
}
