//! Material frames of rod elements ([P17 §4], Eq. 1; [KS16 §3]).
//!
//! A rod element's orientation is a unit quaternion q that rotates the world
//! basis {e1, e2, e3} onto the directors {d1, d2, d3}; d3 = q·e3·q̄ is the
//! tangent direction. We take e3 = +Z in the material frame.

use glam::{Quat, Vec3};

/// Below this |sin| two directions count as (anti)parallel.
const PARALLEL_EPS: f32 = 1e-6;

/// The k-th director d_k = q·e_k·q̄ of a material frame ([KS16 Eq. 3]): k = 0, 1, 2 for d1, d2, d3.
pub fn director(q: Quat, k: usize) -> Vec3 {
    q * [Vec3::X, Vec3::Y, Vec3::Z][k]
}

/// The tangent director d3 = q·e3·q̄ ([P17 §4], \[KS16\]).
pub fn d3(q: Quat) -> Vec3 {
    q * Vec3::Z
}

/// The minimal rotation (about `from × to`, by the angle between them) that takes the
/// unit vector `from` onto the unit vector `to`.
///
/// Robust at both ends: for tiny angles it uses the half-vector form (no `acos`),
/// and for antiparallel vectors it turns by 180° about an axis perpendicular to
/// `from` (any such axis is a minimal rotation).
pub fn minimal_rotation(from: Vec3, to: Vec3) -> Quat {
    let d = from.dot(to);
    let c = from.cross(to);
    if d >= 0.0 {
        // q = (cos θ/2, sin θ/2 · â) ∝ (1 + cos θ, from × to) — exact for small θ.
        return Quat::from_xyzw(c.x, c.y, c.z, 1.0 + d).normalize();
    }
    // Obtuse turn: 1 + cos θ loses precision, so use axis and angle. The axis is
    // re-orthogonalised against `from`: a rounding component along `from` would
    // add a spurious twist of up to ~1e-3 rad near 180°.
    let axis = c - c.dot(from) * from;
    let len = axis.length();
    let axis = if len < PARALLEL_EPS { from.any_orthonormal_vector() } else { axis / len };
    Quat::from_axis_angle(axis, c.length().atan2(d))
}

/// Initial orientation of a rod element from its parent's ([P17 Eq. 1]):
/// u_n = R(d3_{n−1} × ĥ_n, ∠(h_n, h_{n−1})) u_{n−1}.
///
/// `u_prev` is the parent element's unit quaternion u_{n−1}, `h_n` the new edge
/// (any length > 0). The rotation R is the minimal one taking d3_{n−1} onto ĥ_n,
/// so the frame is parallel-transported: no twist about the tangent is added,
/// and d3 of the result is parallel to `h_n`. Using d3_{n−1} (= ĥ_{n−1}) rather
/// than the stored edge keeps round-off from accumulating down long chains.
pub fn transported_frame(u_prev: Quat, h_n: Vec3) -> Quat {
    let r = minimal_rotation(d3(u_prev), h_n.normalize());
    (r * u_prev).normalize()
}

/// Orientation of a root element (no parent): the minimal rotation of e3 onto the edge ([P17 §4]).
pub fn root_frame(h: Vec3) -> Quat {
    minimal_rotation(Vec3::Z, h.normalize())
}

/// Discrete Darboux vector Ω = Im(q̄_parent · q_child) ([KS16 Eq. 29], without the 2/l̄ factor).
///
/// Components (x, y) are bending about d1, d2 and z is twist about d3, all in the
/// parent's material frame. Multiply by 2/l̄ (l̄ the mean rest length of the two
/// elements) for the curvature in m⁻¹ of \[KS16\].
pub fn darboux(q_parent: Quat, q_child: Quat) -> Vec3 {
    let w = q_parent.conjugate() * q_child;
    Vec3::new(w.x, w.y, w.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Angle between two vectors, accurate near 0 (unlike acos).
    fn angle(a: Vec3, b: Vec3) -> f32 {
        a.cross(b).length().atan2(a.dot(b))
    }

    #[test]
    fn minimal_rotation_maps_from_onto_to() {
        let cases = [
            (Vec3::Z, Vec3::Y),
            (Vec3::Z, Vec3::Z),
            (Vec3::Z, -Vec3::Z),
            (Vec3::X, Vec3::new(1.0, 1e-7, 0.0).normalize()),
            (Vec3::new(1.0, 2.0, 3.0).normalize(), -Vec3::new(1.0, 2.0, 3.0).normalize()),
            (Vec3::new(0.3, -0.2, 0.9).normalize(), Vec3::new(-0.3, 0.2, -0.9 + 1e-7).normalize()),
        ];
        for (a, b) in cases {
            let q = minimal_rotation(a, b);
            assert!((q.length() - 1.0).abs() < 1e-6);
            assert!((q * a).angle_between(b) < 1e-3, "{a} -> {b}: {}", q * a);
        }
    }

    #[test]
    fn transport_adds_no_twist() {
        let mut q = root_frame(Vec3::Y);
        let mut h = Vec3::Y;
        for k in 1..100 {
            let a = k as f32 * 0.05;
            let h_new = Vec3::new(a.sin(), a.cos(), 0.3 * (0.7 * a).sin());
            let q_new = transported_frame(q, h_new);
            assert!(angle(d3(q_new), h_new) < 1e-5);
            assert!(darboux(q, q_new).z.abs() < 1e-6);
            q = q_new;
            h = h_new;
        }
        let _ = h;
    }

    #[test]
    fn transport_handles_a_full_reversal() {
        let q = root_frame(Vec3::Y);
        let q2 = transported_frame(q, -Vec3::Y);
        assert!(angle(d3(q2), -Vec3::Y) < 1e-5);
        assert!((q2.length() - 1.0).abs() < 1e-6);
        assert!(darboux(q, q2).z.abs() < 1e-6);
    }
}
