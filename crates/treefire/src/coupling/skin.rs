//! Linear blend skinning of the branch mesh, surface-element centres and leaves
//! to the rods ([P17] §7.0.3), on top of the char deformation of [P17] Eq. 14.
//!
//! A vertex bound to element e with particles (a, b) and weights (w_a, w_b) at
//! rest position p0 moves to Σ_k w_k·(x_k + R_e·(p0 − x0_k)), with R_e = q_e·q̄0_e the
//! element's rotation since rest. Char deformation is applied first in the rest
//! frame, so the sink follows the rotated normal. Vertices of an element whose
//! joint broke move rigidly with its child particle b (the element falls with
//! the detached part).

use glam::Vec3;
use rayon::prelude::*;

use crate::mesh::{LeafAttachments, Skinning, SurfaceElements};
use crate::rod::RodState;

/// Skins `vertices` (holding the char-deformed rest positions) in place.
pub fn skin_vertices(skin: &Skinning, rods: &RodState, vertices: &mut [Vec3]) {
    vertices.par_iter_mut().enumerate().with_min_len(4096).for_each(|(v, out)| {
        let e = skin.element[v] as usize;
        let r = rods.rotation(e);
        let p0 = *out;
        let [a, b] = skin.particle[v];
        let (a, b) = (a as usize, b as usize);
        *out = if rods.joint_alive[e] {
            let [wa, wb] = skin.weight[v];
            wa * (rods.x[a] + r * (p0 - rods.rest_x[a])) + wb * (rods.x[b] + r * (p0 - rods.rest_x[b]))
        } else {
            rods.x[b] + r * (p0 - rods.rest_x[b])
        };
    });
}

/// Surface-element centres: rigid with their element, about their nearest particle.
pub fn skin_element_centres(elements: &SurfaceElements, rods: &RodState, out: &mut [Vec3]) {
    out.par_iter_mut().enumerate().with_min_len(4096).for_each(|(i, o)| {
        let e = elements.element[i] as usize;
        let p = if rods.joint_alive[e] { elements.particle[i] as usize } else { rods.elem_b[e] as usize };
        *o = rods.x[p] + rods.rotation(e) * (elements.centre[i] - rods.rest_x[p]);
    });
}

/// Leaf centres: their particle plus the rest offset turned with their element.
pub fn skin_leaves(leaves: &LeafAttachments, rods: &RodState, out: &mut [Vec3]) {
    out.par_iter_mut().enumerate().with_min_len(4096).for_each(|(i, o)| {
        let p = leaves.particle[i] as usize;
        let e = leaves.element[i] as usize;
        *o = rods.x[p] + rods.rotation(e) * leaves.rest_offset[i];
    });
}
