//! The drag tool: grab a branch and pull. The hit particle is tied to a target
//! point by the rods' compliant zero-length constraint ([`crate::rod::grab`],
//! solved inside the rod step); the target moves on the plane through the
//! grabbed point that faces the camera, so the branch follows the mouse in
//! the view. Released, the constraint goes and the branch sways back under
//! its own stiffness.

use glam::Vec3;

use super::{Hit, Ray};
use crate::world::World;

/// Stiffness of the pull, N m⁻¹. A 3 mm twig (tip stiffness ≪ 1 N m⁻¹)
/// follows the mouse; a 1 m trunk of 1 cm radius (3EI/L³ ≈ 200 N m⁻¹) goes
/// about half way, as a hand pulling with a few newtons would.
pub const DRAG_STIFFNESS: f32 = 200.0;

/// A grab in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drag {
    /// Tree whose rods are grabbed.
    pub tree: usize,
    /// Grabbed particle.
    pub particle: usize,
    /// A point of the drag plane (the grabbed point when the drag started), m.
    pub plane_point: Vec3,
    /// Unit normal of the drag plane (toward the camera).
    pub plane_normal: Vec3,
    /// Hit point minus particle position at the start, m (kept so the branch does not jump).
    pub offset: Vec3,
}

impl Drag {
    /// Grabs `hit.particle` with `stiffness` (N m⁻¹), the drag plane facing
    /// `view_dir` (camera forward). `None` if the particle cannot be grabbed
    /// (pinned root, unknown tree) or the direction is zero.
    pub fn start(world: &mut World, hit: &Hit, view_dir: Vec3, stiffness: f32) -> Option<Drag> {
        let normal = -view_dir.normalize_or_zero();
        let rods = &mut world.trees.get_mut(hit.tree)?.rods;
        let x = *rods.x.get(hit.particle)?;
        if normal == Vec3::ZERO || !rods.grab(hit.particle, x, stiffness) {
            return None;
        }
        Some(Drag {
            tree: hit.tree,
            particle: hit.particle,
            plane_point: hit.point,
            plane_normal: normal,
            offset: hit.point - x,
        })
    }

    /// Where the grabbed particle is pulled when the mouse is on `ray`, m.
    pub fn target(&self, ray: &Ray) -> Option<Vec3> {
        ray.hit_plane(self.plane_point, self.plane_normal).map(|p| p - self.offset)
    }

    /// Moves the pull to where `ray` meets the drag plane; false if it misses the plane.
    pub fn update(&self, world: &mut World, ray: &Ray) -> bool {
        match (self.target(ray), world.trees.get_mut(self.tree)) {
            (Some(t), Some(tree)) => {
                tree.rods.move_grab(t);
                true
            }
            _ => false,
        }
    }

    /// Moves the pull straight to `target` (m).
    pub fn pull_to(&self, world: &mut World, target: Vec3) {
        if let Some(tree) = world.trees.get_mut(self.tree) {
            tree.rods.move_grab(target);
        }
    }

    /// Lets go: the branch sways back.
    pub fn release(self, world: &mut World) {
        if let Some(tree) = world.trees.get_mut(self.tree) {
            tree.rods.release();
        }
    }
}
