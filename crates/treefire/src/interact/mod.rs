//! The viewer's tools without a window ([P17 §7], "interactive"): a user sets a
//! tree on fire, drags a branch and blows wind at the flames. The viewer and
//! the tests call the same functions; the viewer only turns the mouse into
//! [`Ray`]s and world points.
//!
//! - `pick`: a ray against the current rod elements (capsules of their
//!   current, burnt radius) → [`Hit`];
//! - `ignite`: a fire emitter at the hit point for a few seconds;
//! - `drag`: the hit particle pulled by the rods' compliant grab
//!   constraint toward a point on a plane facing the camera; released, the
//!   branch sways back;
//! - `wind`: a click-drag vector → the direction and strength of one "user
//!   wind" emitter.
//!
//! Tools change the [`World`](crate::world::World) between steps (emitters of
//! the fluid, the grab of a tree's rods); `World::step` applies them.

pub(crate) mod drag;
pub(crate) mod ignite;
pub(crate) mod pick;
pub(crate) mod wind;

pub use drag::{Drag, DRAG_STIFFNESS};
pub use ignite::{ignite, IGNITE_SECONDS};
pub use pick::{pick, ray_capsule, Hit};
pub use wind::drag_on_ground;
pub use wind::{UserWind, WIND_GAIN, WIND_MAX_SPEED};

use glam::Vec3;

/// A half-line in world space, m: `origin + t·dir`, t ≥ 0, `dir` of unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Start, m.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir` (normalised); `None` for a zero or non-finite input.
    pub fn new(origin: Vec3, dir: Vec3) -> Option<Ray> {
        let d = dir.normalize_or_zero();
        (origin.is_finite() && d != Vec3::ZERO).then_some(Ray { origin, dir: d })
    }

    /// The point at distance `t`, m.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }

    /// Where the ray meets the plane through `point` with normal `normal`
    /// (distance ≥ 0), or `None` when parallel or behind.
    pub fn hit_plane(&self, point: Vec3, normal: Vec3) -> Option<Vec3> {
        let denom = self.dir.dot(normal);
        if denom.abs() < 1e-6 {
            return None;
        }
        let t = (point - self.origin).dot(normal) / denom;
        (t >= 0.0 && t.is_finite()).then(|| self.at(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_hit_in_front_and_none_behind_or_parallel() {
        let r = Ray::new(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, -2.0, 0.0)).unwrap();
        assert!((r.hit_plane(Vec3::ZERO, Vec3::Y).unwrap() - Vec3::ZERO).length() < 1e-6);
        assert!(r.hit_plane(Vec3::new(0.0, 2.0, 0.0), Vec3::Y).is_none());
        assert!(r.hit_plane(Vec3::ZERO, Vec3::X).is_none());
        assert!(Ray::new(Vec3::ZERO, Vec3::ZERO).is_none());
    }
}
