//! Ray picking against the current tree geometry: every rod element is a
//! capsule (a segment between its two particles, swept by its current radius,
//! which shrinks as the branch burns).

use glam::Vec3;

use super::Ray;
use crate::world::World;

/// What a ray hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Index of the tree in `World::trees`.
    pub tree: usize,
    /// Rod element hit.
    pub element: usize,
    /// The element's particle nearest the hit that is not pinned (what a drag grabs).
    pub particle: usize,
    /// Hit point on the capsule surface, m.
    pub point: Vec3,
    /// Distance from the ray origin, m.
    pub distance: f32,
}

/// Smallest t ≥ 0 where `ray` enters the capsule of axis `a`–`b` and radius `r` (m), if any.
///
/// The capsule is the cylinder of the segment (points whose projection on the
/// axis falls between a and b) plus a sphere at each end; the answer is the
/// nearest valid root of the three quadrics.
pub fn ray_capsule(ray: &Ray, a: Vec3, b: Vec3, r: f32) -> Option<f32> {
    let mut best = f32::INFINITY;
    let mut take = |t: f32| {
        if t >= 0.0 && t < best {
            best = t;
        }
    };
    let ab = b - a;
    let len2 = ab.length_squared();
    let (d, oa) = (ray.dir, ray.origin - a);
    if len2 > 0.0 {
        // |w − (w·ab̂)ab̂|² = r² with w = oa + t·d.
        let (dd, od) = (d.dot(ab), oa.dot(ab));
        let qa = len2 - dd * dd;
        let qb = len2 * d.dot(oa) - od * dd;
        let qc = len2 * (oa.length_squared() - r * r) - od * od;
        let disc = qb * qb - qa * qc;
        if qa > 1e-12 * len2 && disc >= 0.0 {
            let s = disc.sqrt();
            for t in [(-qb - s) / qa, (-qb + s) / qa] {
                let y = od + t * dd;
                if (0.0..=len2).contains(&y) {
                    take(t);
                }
            }
        }
    }
    for c in [a, b] {
        let oc = ray.origin - c;
        let hb = d.dot(oc);
        let disc = hb * hb - (oc.length_squared() - r * r);
        if disc >= 0.0 {
            let s = disc.sqrt();
            take(-hb - s);
            take(-hb + s);
        }
    }
    best.is_finite().then_some(best)
}

/// Smallest radius a branch is picked with, m: a click within 5 mm of a twig's
/// axis takes it, so that twigs of a few mm can be grabbed and lit at any render
/// scale (a render-scale pixel spans several mm at a typical viewing distance).
pub const MIN_PICK_RADIUS: f32 = 0.005;

/// The nearest rod element of any tree that `ray` hits, with its current radius
/// (at least `MIN_PICK_RADIUS`).
pub fn pick(world: &World, ray: &Ray) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for (ti, tree) in world.trees.iter().enumerate() {
        let rods = &tree.rods;
        for e in 0..rods.element_count() {
            let (ia, ib) = (rods.elem_a[e] as usize, rods.elem_b[e] as usize);
            let (a, b) = (rods.x[ia], rods.x[ib]);
            let Some(t) = ray_capsule(ray, a, b, rods.elem_radius[e].max(MIN_PICK_RADIUS)) else { continue };
            if best.is_some_and(|h| h.distance <= t) {
                continue;
            }
            let point = ray.at(t);
            let nearer_a = point.distance_squared(a) < point.distance_squared(b);
            let particle = if nearer_a && rods.inv_mass[ia] > 0.0 { ia } else { ib };
            best = Some(Hit { tree: ti, element: e, particle, point, distance: t });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray::new(Vec3::from(o), Vec3::from(d)).unwrap()
    }

    #[test]
    fn side_hit_is_at_the_surface_and_a_near_miss_misses() {
        let (a, b) = (Vec3::ZERO, Vec3::Y);
        let t = ray_capsule(&ray([-1.0, 0.5, 0.0], [1.0, 0.0, 0.0]), a, b, 0.1).unwrap();
        assert!((t - 0.9).abs() < 1e-5, "{t}");
        assert!(ray_capsule(&ray([-1.0, 0.5, 0.11], [1.0, 0.0, 0.0]), a, b, 0.1).is_none());
        assert!(ray_capsule(&ray([1.0, 0.5, 0.0], [1.0, 0.0, 0.0]), a, b, 0.1).is_none(), "behind");
    }

    #[test]
    fn end_caps_and_axial_rays_hit_the_spheres() {
        let (a, b) = (Vec3::ZERO, Vec3::Y);
        let t = ray_capsule(&ray([0.0, 3.0, 0.0], [0.0, -1.0, 0.0]), a, b, 0.1).unwrap();
        assert!((t - 1.9).abs() < 1e-5, "{t}");
        let t = ray_capsule(&ray([-1.0, 1.05, 0.0], [1.0, 0.0, 0.0]), a, b, 0.1).unwrap();
        let expect = 1.0 - (0.01f32 - 0.0025).sqrt();
        assert!((t - expect).abs() < 1e-5, "{t} vs {expect}");
    }
}
