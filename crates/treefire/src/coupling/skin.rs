//! Linear blend skinning of the branch mesh, surface-element centres and leaves
//! to the rods ([P17 §7.0.3]), on top of the char deformation of [P17 Eq. 14].
//!
//! A vertex bound to element e with particles (a, b) and weights (w_a, w_b) at
//! rest position p0 moves to Σ_k w_k·(x_k + R_e·(p0 − x0_k)), with R_e = q_e·q̄0_e the
//! element's rotation since rest. Char deformation is applied first in the rest
//! frame (kept across frames, [`crate::mesh::char_deformation::SunkPositions`]), so the
//! sink follows the rotated normal. Vertices of an element whose
//! joint broke move rigidly with its child particle b (the element falls with
//! the detached part).

use glam::{Quat, Vec3};
use rayon::prelude::*;

use super::skin_runs::SkinRuns;
use crate::mesh::{LeafAttachments, Skinning, SurfaceElements};
use crate::rod::RodState;

/// Items per rayon task in the skinning loops.
const SKIN_GRAIN: usize = 8192;

/// `out[e]` = R_e = q_e·q̄0_e ([`RodState::rotation`]) of every rod element, computed
/// once per frame so that the vertices, centres and leaves of an element share it.
pub fn element_rotations(rods: &RodState, out: &mut [Quat]) {
    out.par_iter_mut().enumerate().with_min_len(SKIN_GRAIN).for_each(|(e, r)| *r = rods.rotation(e));
}

/// One skinned point: rest position `p0` on element `e` (rotation `r`), bound to
/// particles `[a, b]` with weights `w` (the per-item form of `skin_vertices`).
#[inline]
pub fn skin_point(rods: &RodState, r: Quat, e: usize, [a, b]: [u32; 2], w: [f32; 2], p0: Vec3) -> Vec3 {
    let (a, b) = (a as usize, b as usize);
    if rods.joint_alive[e] {
        let [wa, wb] = w;
        wa * (rods.x[a] + r * (p0 - rods.rest_x[a])) + wb * (rods.x[b] + r * (p0 - rods.rest_x[b]))
    } else {
        rods.x[b] + r * (p0 - rods.rest_x[b])
    }
}

/// Runs of the mesh vertices ([`Skinning`]: one per ring, mostly).
pub fn vertex_runs(skin: &Skinning) -> SkinRuns {
    SkinRuns::new(skin.len(), |v| skin.element[v], |v| skin.particle[v], |v| skin.weight[v])
}

/// Runs of the surface-element centres (one per half rod element, mostly).
pub fn centre_runs(elements: &SurfaceElements) -> SkinRuns {
    SkinRuns::new(elements.len(), |i| elements.element[i], |i| [elements.particle[i]; 2], |_| [1.0, 0.0])
}

/// Skins every vertex from its char-deformed rest position `rest[v]`
/// ([`crate::mesh::char_deformation::SunkPositions`]) into `vertices`; `runs` from
/// [`vertex_runs`], `rot` from [`element_rotations`]. Same values as [`skin_point`]
/// per vertex.
pub fn skin_vertices(runs: &SkinRuns, rods: &RodState, rot: &[Quat], rest: &[Vec3], vertices: &mut [Vec3]) {
    runs.for_each_piece(vertices, SKIN_GRAIN, |run, first, out| {
        let e = run.element;
        let (r, [a, b]) = (rot[e], run.particle);
        let p0s = &rest[first..first + out.len()];
        let (xb, rb) = (rods.x[b], rods.rest_x[b]);
        if rods.joint_alive[e] {
            let (xa, ra, [wa, wb]) = (rods.x[a], rods.rest_x[a], run.weight);
            for (o, &p0) in out.iter_mut().zip(p0s) {
                *o = wa * (xa + r * (p0 - ra)) + wb * (xb + r * (p0 - rb));
            }
        } else {
            for (o, &p0) in out.iter_mut().zip(p0s) {
                *o = xb + r * (p0 - rb);
            }
        }
    });
}

/// Surface-element centres: rigid with their element, about their nearest particle
/// (the child particle once the element's joint broke); `runs` from [`centre_runs`].
pub fn skin_element_centres(
    runs: &SkinRuns,
    elements: &SurfaceElements,
    rods: &RodState,
    rot: &[Quat],
    out: &mut [Vec3],
) {
    runs.for_each_piece(out, SKIN_GRAIN, |run, first, out| {
        let e = run.element;
        let p = if rods.joint_alive[e] { run.particle[0] } else { rods.elem_b[e] as usize };
        let (r, x, x0) = (rot[e], rods.x[p], rods.rest_x[p]);
        let centres = &elements.centre[first..first + out.len()];
        for (o, &c) in out.iter_mut().zip(centres) {
            *o = x + r * (c - x0);
        }
    });
}

/// Leaf centres: their particle plus the rest offset turned with their element.
pub fn skin_leaves(leaves: &LeafAttachments, rods: &RodState, rot: &[Quat], out: &mut [Vec3]) {
    out.par_iter_mut().enumerate().with_min_len(SKIN_GRAIN).for_each(|(i, o)| {
        let p = leaves.particle[i] as usize;
        let e = leaves.element[i] as usize;
        *o = rods.x[p] + rot[e] * leaves.rest_offset[i];
    });
}
