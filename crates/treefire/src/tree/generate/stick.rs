//! The `stick` preset ([P17 Fig. 12]): a straight wooden dowel, the sample
//! of the paper's comparison with real wood burnt by a Bunsen burner.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::tree::graph::{RawTree, TreeNode};

/// Geometry of the `stick` preset. Defaults: 0.3 m long, 5 mm radius, upright
/// (the sample of [P17 Fig. 12]; the paper's "skewed" sample is the same stick
/// tilted, e.g. `tilt_deg = 45`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StickSpec {
    /// Length, metres, in (0, 100].
    pub length: f32,
    /// Radius, metres, in (0, 1] and below the length; the same along the stick
    /// (a dowel has no taper, so the pipe model does not apply).
    pub radius: f32,
    /// Tilt from vertical toward +X, degrees, in [0, 90].
    pub tilt_deg: f32,
}

impl Default for StickSpec {
    fn default() -> Self {
        StickSpec { length: 0.3, radius: 0.005, tilt_deg: 0.0 }
    }
}

impl StickSpec {
    /// Unit axis from the bottom end (the root) to the top end.
    pub fn axis(&self) -> Vec3 {
        let t = self.tilt_deg.to_radians();
        Vec3::new(t.sin(), t.cos(), 0.0)
    }
}

/// The stick as `particles` evenly spaced nodes from the origin along its axis.
pub fn stick(spec: &StickSpec, particles: usize) -> RawTree {
    let axis = spec.axis();
    let n = particles.max(2);
    let nodes = (0..n)
        .map(|i| TreeNode { position: axis * (spec.length * i as f32 / (n - 1) as f32), radius: spec.radius })
        .collect();
    let parents = (0..n).map(|i| i.checked_sub(1)).collect();
    RawTree { nodes, parents, leaves: Vec::new() }
}
