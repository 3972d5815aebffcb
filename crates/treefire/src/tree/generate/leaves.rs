//! Leaves on the terminal twigs ([P17 §6.3.3] burns them as separate fuel).
//!
//! Candidate nodes are those on branches that carry no other branch, in the
//! outer `zone` fraction of the twig (the tip included). Each leaf picks a
//! candidate at random, so the count is exactly the requested one. A broadleaf
//! sits on a short petiole beside the twig with its blade facing mostly up
//! (light interception); a fir "leaf" is a needle cluster close around the
//! shoot, facing any way but mostly up.

use glam::Vec3;

use super::resample::Sampled;
use super::rng::Rng;
use crate::tree::graph::Leaf;

/// What a leaf of the preset looks like.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeafKind {
    /// A flat blade on a petiole.
    Broadleaf,
    /// A cluster of needles around the shoot.
    Needles,
}

/// Places exactly `count` leaves of mean area `area` (m², ±25 %) on the
/// terminal twigs of `nodes`.
pub fn place_leaves(
    nodes: &Sampled,
    terminal: &[bool],
    count: usize,
    area: f32,
    zone: f32,
    kind: LeafKind,
    rng: &mut Rng,
) -> Vec<Leaf> {
    if count == 0 {
        return Vec::new();
    }
    let mut candidates: Vec<usize> = (1..nodes.positions.len())
        .filter(|&i| terminal[nodes.branch[i] as usize] && nodes.fraction[i] >= 1.0 - zone - 1e-6)
        .collect();
    if candidates.is_empty() {
        // Every twig is one segment long and the zone is short: use the tips.
        candidates = (1..nodes.positions.len()).filter(|&i| terminal[nodes.branch[i] as usize]).collect();
    }
    (0..count)
        .map(|_| {
            let node = candidates[rng.index(candidates.len())];
            let p = nodes.positions[node];
            let parent = nodes.parents[node].unwrap_or(0);
            let twig = (p - nodes.positions[parent]).normalize_or(Vec3::Y);
            // A random direction across the twig.
            let across = {
                let r = rng.unit_vector();
                (r - twig * r.dot(twig)).normalize_or(twig.any_orthonormal_vector())
            };
            let a = area * rng.range(0.75, 1.25);
            let (position, normal) = match kind {
                LeafKind::Broadleaf => {
                    // Blade centre one half blade length plus a petiole away.
                    let reach = 0.5 * (2.0 * a).sqrt() + 0.01;
                    let out = (across + twig * 0.3 - Vec3::Y * 0.2).normalize_or(across);
                    let n = (Vec3::Y + rng.unit_vector() * 0.5).normalize_or(Vec3::Y);
                    (p + out * reach, n)
                }
                LeafKind::Needles => {
                    let back = twig * rng.range(-0.02, 0.0);
                    let n = (across + Vec3::Y * 0.8).normalize_or(Vec3::Y);
                    (p + across * 0.012 + back, n)
                }
            };
            Leaf { node: node as u32, position, normal, area: a }
        })
        .collect()
}
