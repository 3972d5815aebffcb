//! Aerodynamic drag of the air on rod elements ([P17 §6.3.2]: the fire's
//! updraft and wind move the branches).
//!
//! Each element is a cylinder of diameter 2r and length l in cross flow. With
//! u the air velocity at its centre relative to the element (the mean of its two
//! particles' velocities) and u⊥ its component normal to the axis, the drag is
//! F = ½·ρ_air·C_d·(2r·l)·|u⊥|·u⊥ (pressure drag of a cylinder; the axial
//! skin friction is neglected), split equally between the two particles.

use glam::Vec3;
use rayon::prelude::*;

use crate::rod::RodState;

/// Drag on one cylinder: ½·ρ·C_d·(2r·l)·|u⊥|·u⊥, N.
///
/// `u_rel`: air minus element velocity, m s⁻¹; `axis`: unit element direction;
/// `rho_air` kg m⁻³; `c_d` unitless; `r`, `l` m.
#[inline]
pub fn cylinder_drag(u_rel: Vec3, axis: Vec3, rho_air: f32, c_d: f32, r: f32, l: f32) -> Vec3 {
    let u_n = u_rel - u_rel.dot(axis) * axis;
    0.5 * rho_air * c_d * (2.0 * r * l) * u_n.length() * u_n
}

/// Elements per rayon task in [`apply_drag_with`].
const DRAG_GRAIN: usize = 1024;

/// Sets `rods.force` to the drag of the air whose velocity at a point is
/// `air(p)` (m s⁻¹), with air density `rho_air` and drag coefficient `c_d`.
/// A closure so that tests can prescribe a wind without a fluid solver.
/// Allocates its scratch; the frame step uses [`apply_drag_with`].
pub fn apply_drag(rods: &mut RodState, air: impl Fn(Vec3) -> Vec3 + Sync, rho_air: f32, c_d: f32) {
    let mut scratch = vec![Vec3::ZERO; rods.element_count()];
    apply_drag_with(rods, air, rho_air, c_d, &mut scratch);
}

/// [`apply_drag`] with a scratch of one force per rod element: the drag of every
/// element is computed in parallel, then added to its particles in element order
/// (the same sums as a serial loop).
pub fn apply_drag_with(
    rods: &mut RodState,
    air: impl Fn(Vec3) -> Vec3 + Sync,
    rho_air: f32,
    c_d: f32,
    elem_force: &mut [Vec3],
) {
    rods.force.iter_mut().for_each(|f| *f = Vec3::ZERO);
    if rho_air == 0.0 || c_d == 0.0 {
        return;
    }
    let n = rods.element_count();
    let r: &RodState = rods;
    elem_force[..n].par_iter_mut().enumerate().with_min_len(DRAG_GRAIN).for_each(|(e, out)| {
        let (a, b) = (r.elem_a[e] as usize, r.elem_b[e] as usize);
        let centre = 0.5 * (r.x[a] + r.x[b]);
        let v = 0.5 * (r.v[a] + r.v[b]);
        let axis = (r.x[b] - r.x[a]).normalize_or_zero();
        *out = cylinder_drag(air(centre) - v, axis, rho_air, c_d, r.elem_radius[e], r.rest_length[e]);
    });
    for (e, &f) in elem_force[..n].iter().enumerate() {
        if f.is_finite() {
            let (a, b) = (rods.elem_a[e] as usize, rods.elem_b[e] as usize);
            rods.force[a] += 0.5 * f;
            rods.force[b] += 0.5 * f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_is_quadratic_and_normal_to_the_axis() {
        let f1 = cylinder_drag(Vec3::X * 5.0, Vec3::Y, 1.2, 1.2, 0.01, 1.0);
        let f2 = cylinder_drag(Vec3::X * 10.0, Vec3::Y, 1.2, 1.2, 0.01, 1.0);
        assert!((f2.x / f1.x - 4.0).abs() < 1e-4);
        assert!((f1.x - 0.5 * 1.2 * 1.2 * 0.02 * 25.0).abs() < 1e-5);
        assert_eq!(cylinder_drag(Vec3::Y * 5.0, Vec3::Y, 1.2, 1.2, 0.01, 1.0), Vec3::ZERO);
    }
}
