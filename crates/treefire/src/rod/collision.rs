//! Contacts of rod particles (PBD, \[M07\]): with the ground plane,
//! and between particles of different branches.
//!
//! Particles are spheres of the current branch radius. A contact is an
//! inequality constraint |x_i − x_j| ≥ r_i + r_j (or y ≥ y_ground + r), projected
//! hard once per substep; friction removes a fraction of the tangential motion
//! of the substep.

use glam::Vec3;

/// The ground: the plane y = `height`, +Y up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// Height of the plane, m (default 0).
    pub height: f32,
    /// Fraction of the tangential substep motion a touching particle loses, in [0, 1] (default 0.5).
    pub friction: f32,
    /// Contacts on or off (default on).
    pub enabled: bool,
}

impl Default for Ground {
    fn default() -> Self {
        Ground { height: 0.0, friction: 0.5, enabled: true }
    }
}

impl Ground {
    /// Pushes every free particle out of the ground and applies friction.
    ///
    /// A particle's floor is `height + r`, or its rest height if that is lower:
    /// the base of a trunk stands in the soil closer than one radius to the ground.
    pub fn project(&self, x: &mut [Vec3], x_old: &[Vec3], rest_x: &[Vec3], radius: &[f32], inv_mass: &[f32]) {
        if !self.enabled {
            return;
        }
        for i in 0..x.len() {
            let floor = (self.height + radius[i]).min(rest_x[i].y);
            if x[i].y < floor && inv_mass[i] > 0.0 {
                let p = ground_contact(x[i], x_old[i], floor, self.friction);
                x[i] = p;
            }
        }
    }
}

/// Projection of one particle at `x` (previous substep `x_old`) onto y ≥ `floor`,
/// with `friction` ∈ [0, 1] of the tangential substep motion removed.
#[inline]
pub fn ground_contact(x: Vec3, x_old: Vec3, floor: f32, friction: f32) -> Vec3 {
    let mut p = x;
    p.y = floor;
    p.x -= friction * (x.x - x_old.x);
    p.z -= friction * (x.z - x_old.z);
    p
}

/// Position corrections of a sphere–sphere contact between particles i and j
/// (inverse masses `w_i`, `w_j`, radii summed to `r_sum`): (Δx_i, Δx_j), zero when apart.
#[inline]
pub fn sphere_contact(x_i: Vec3, x_j: Vec3, w_i: f32, w_j: f32, r_sum: f32) -> (Vec3, Vec3) {
    let d = x_j - x_i;
    let dist2 = d.length_squared();
    let w = w_i + w_j;
    if dist2 >= r_sum * r_sum || w == 0.0 || dist2 == 0.0 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    let dist = dist2.sqrt();
    let n = d / dist;
    let pen = r_sum - dist;
    (-n * (pen * w_i / w), n * (pen * w_j / w))
}

/// Largest contact correction of one particle in one substep, as a fraction of
/// the two radii summed.
pub const MAX_CONTACT_PUSH: f32 = 0.5;

/// Contacts between branches, found once per frame and projected every substep.
///
/// Only particles of detached pieces (beyond a broken joint) are tested, against
/// every particle: an intact tree is stiff enough that its own branches do not
/// meet, while falling pieces must not pass through it. Pairs that overlap at rest
/// (neighbours along a branch, forks) are skipped. Brute force, O(detached × all).
#[derive(Debug, Clone, Default)]
pub struct Contacts {
    /// Candidate pairs (detached particle, other particle) for this frame.
    pub pairs: Vec<(u32, u32)>,
    /// Per element: its joint or one above it is broken.
    detached: Vec<bool>,
    /// The detached particles.
    list: Vec<u32>,
}

impl Contacts {
    /// Finds the candidate pairs: within `margin` (m) of touching now.
    #[allow(clippy::too_many_arguments)]
    pub fn find(&mut self, x: &[Vec3], rest_x: &[Vec3], radius: &[f32], parent: &[u32], alive: &[bool], margin: f32) {
        self.pairs.clear();
        self.list.clear();
        let ne = parent.len();
        self.detached.resize(ne, false);
        for e in 0..ne {
            let up = parent[e] != super::direct::GROUND && self.detached[parent[e] as usize];
            self.detached[e] = !alive[e] || up;
            if self.detached[e] {
                self.list.push(e as u32 + 1);
            }
        }
        for &i in &self.list {
            let i = i as usize;
            for j in 0..x.len() {
                // Pairs of two detached particles are found once (from the smaller index).
                let j_detached = j > 0 && self.detached[j - 1];
                if j == i || (j_detached && j < i) {
                    continue;
                }
                let r = radius[i] + radius[j];
                if rest_x[i].distance_squared(rest_x[j]) < r * r {
                    continue;
                }
                let reach = r + margin;
                if x[i].distance_squared(x[j]) < reach * reach {
                    self.pairs.push((i as u32, j as u32));
                }
            }
        }
    }

    /// The particles of detached pieces (from the last [`Contacts::find`]).
    pub fn detached_particles(&self) -> &[u32] {
        &self.list
    }

    /// Projects every candidate pair once.
    ///
    /// The intact tree is held kinematic in a contact with a detached piece (its
    /// inverse mass taken as 0): it is stiff and rooted, and a push on one of its
    /// particles is undone by the stiff rod solve of the next substep, which
    /// fought the contact until the state blew up (a 4 m scan-like tree, 2026-12-22:
    /// 1,600 m/s within 30 frames of a falling branch landing on the crown). A
    /// correction moves a particle by at most [`MAX_CONTACT_PUSH`] of the summed
    /// radii per substep, so a deep overlap is resolved over a few substeps.
    pub fn project(&self, x: &mut [Vec3], radius: &[f32], inv_mass: &[f32]) {
        for &(i, j) in &self.pairs {
            let (i, j) = (i as usize, j as usize);
            let j_detached = j > 0 && self.detached.get(j - 1).copied().unwrap_or(false);
            let wj = if j_detached { inv_mass[j] } else { 0.0 };
            let r_sum = radius[i] + radius[j];
            let (di, dj) = sphere_contact(x[i], x[j], inv_mass[i], wj, r_sum);
            let cap = MAX_CONTACT_PUSH * r_sum;
            x[i] += di.clamp_length_max(cap);
            x[j] += dj.clamp_length_max(cap);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_particle_under_the_ground_is_lifted_onto_it() {
        let p = ground_contact(Vec3::new(1.0, -0.1, 0.0), Vec3::new(0.9, 0.1, 0.0), 0.01, 0.5);
        assert!((p.y - 0.01).abs() < 1e-7);
        assert!((p.x - 0.95).abs() < 1e-6);
    }

    #[test]
    fn overlapping_spheres_are_separated_and_momentum_is_kept() {
        let (a, b) = (Vec3::ZERO, Vec3::new(0.01, 0.0, 0.0));
        let (da, db) = sphere_contact(a, b, 1.0, 3.0, 0.03);
        assert!((((b + db) - (a + da)).length() - 0.03).abs() < 1e-6);
        assert!((da / 1.0 + db / 3.0).length() < 1e-6, "mass-weighted corrections cancel");
        assert_eq!(sphere_contact(a, b, 1.0, 1.0, 0.005), (Vec3::ZERO, Vec3::ZERO));
    }
}
