//! The state walk of [`World`] and [`BurningTree`] for checkpoints
//! ([`crate::checkpoint`]). A child module of `world` so it reaches the
//! trees' private buffers.

use super::{BurningTree, World};
use crate::checkpoint::state::{visit_leaves, visit_rods, visit_sources, visit_surface};
use crate::checkpoint::visit::{visit_f64, visit_u64, visit_vec3s, StateVisitor};

impl BurningTree {
    /// Walks every value of this tree that lives from one frame to the next.
    /// Scratch that each frame recomputes before reading (sampled air
    /// temperatures, the Laplacian, char offsets, the next exposure, the
    /// burnt-mechanics sums) is not walked.
    pub(crate) fn visit_state(&mut self, v: &mut dyn StateVisitor, p: &str) {
        visit_surface(v, &format!("{p}.surface"), &mut self.surface);
        visit_leaves(v, &format!("{p}.leaves"), &mut self.leaves);
        visit_sources(v, &format!("{p}.sources"), &mut self.sources);
        visit_sources(v, &format!("{p}.leaf_sources"), &mut self.leaf_sources);
        visit_vec3s(v, &format!("{p}.vertices"), &mut self.vertices);
        visit_vec3s(v, &format!("{p}.element_centres"), &mut self.element_centres);
        visit_vec3s(v, &format!("{p}.leaf_positions"), &mut self.leaf_positions);
        visit_rods(v, &format!("{p}.rods"), &mut self.rods);
    }
}

impl World {
    /// Walks the whole simulation state: time, frame, the fire, every tree.
    /// The same walk writes and reads a checkpoint ([`crate::checkpoint`]).
    pub fn visit_state(&mut self, v: &mut dyn StateVisitor) {
        visit_f64(v, "world.time", &mut self.time);
        visit_u64(v, "world.frame", &mut self.frame);
        self.fluid.visit_state(v, "fire");
        for (i, t) in self.trees.iter_mut().enumerate() {
            t.visit_state(v, &format!("tree[{i}]"));
        }
    }

    /// After a restore: the caches keyed on the surface state (char-deformed
    /// rest positions, burnt-mechanics sums) are recomputed in full next frame.
    pub(crate) fn state_restored(&mut self) {
        for t in &mut self.trees {
            t.sunk.invalidate();
            t.burnt.invalidate();
        }
    }
}
