//! Rest state of the Cosserat rods built from a tree graph ([P17 §4], \[KS16\]).
//!
//! Graph nodes become particles, edges become rod elements. Element `e`
//! joins particle `a = parent(e + 1)` to particle `b = e + 1` (the element index
//! is the child node index − 1), so elements inherit the breadth-first order of
//! the graph: a parent element always has a smaller index than its children.

use glam::{Quat, Vec3};

use super::frame::{darboux, root_frame, transported_frame};
use crate::mesh::chains::NO_CHAIN;
use crate::tree::TreeGraph;

/// Marks "no parent element".
pub const NO_ELEMENT: u32 = u32::MAX;

/// Volume of a truncated cone of length `h` between radii `r1`, `r2`, m³.
fn frustum_volume(h: f64, r1: f64, r2: f64) -> f64 {
    std::f64::consts::PI * h * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0
}

/// Particles, elements and bend–twist pairs at rest, structure of arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct RodRestState {
    /// Rest position of each particle (= graph node), m.
    pub position: Vec<Vec3>,
    /// Branch radius at each particle, m.
    pub radius: Vec<f32>,
    /// Mass of each particle, kg: half the wood of every adjacent element,
    /// `elem_mass / 2` each.
    pub mass: Vec<f32>,
    /// Mass of each element, kg: ρ·V of its truncated cone from `elem_start_radius`
    /// to the child's radius (until [`RodRestState::scale_mass`] matches it to the mesh).
    pub elem_mass: Vec<f32>,
    /// Radius at the parent end of each element, m: the parent node's radius, except
    /// for the first element of a side branch (a child that does not continue the
    /// parent's chain, `mesh::chains`), which starts at min(r_parent, r_child): the
    /// branching node's radius is the parent branch's girth, and a twig does not
    /// flare to it (the branch mesh follows the same rule).
    pub elem_start_radius: Vec<f32>,
    /// 1 / mass; 0 for the pinned root (particle 0).
    pub inv_mass: Vec<f32>,
    /// First particle (parent node) of each element.
    pub elem_a: Vec<u32>,
    /// Second particle (child node) of each element; always `element + 1`.
    pub elem_b: Vec<u32>,
    /// Rest length |x_b − x_a| of each element, m.
    pub rest_length: Vec<f32>,
    /// Rest orientation (unit quaternion) of each element: d3 = q·e3·q̄ ∥ x_b − x_a ([P17 Eq. 1]).
    pub rest_q: Vec<Quat>,
    /// Parent element of each element, or [`NO_ELEMENT`] for elements leaving the root.
    pub parent_element: Vec<u32>,
    /// Bend–twist pairs: (parent element, child element), one per element with a parent.
    pub pair: Vec<[u32; 2]>,
    /// Rest Darboux vector Ω0 = Im(q̄_parent · q_child) of each pair ([KS16 Eq. 29]
    /// without the 2/l̄ factor; x, y bending, z twist, in the parent's frame).
    pub rest_darboux: Vec<Vec3>,
    /// Mean rest length l̄ = (l_parent + l_child)/2 of each pair, m; the \[KS16\]
    /// curvature is 2·Ω0 / l̄.
    pub pair_mean_length: Vec<f32>,
}

impl RodRestState {
    /// Builds the rest state of `graph` with wood density `wood_density` (kg m⁻³).
    ///
    /// Quaternions follow [P17 Eq. 1] from the root outward (the breadth-first node
    /// order guarantees the parent element is done first); elements leaving the root
    /// take the minimal rotation of e3 onto their edge.
    pub fn from_tree(graph: &TreeGraph, wood_density: f32) -> Self {
        let n = graph.len();
        let ne = n - 1;
        let nodes = graph.nodes();
        let position: Vec<Vec3> = nodes.iter().map(|n| n.position).collect();
        let radius: Vec<f32> = nodes.iter().map(|n| n.radius).collect();
        let mut mass64 = vec![0.0f64; n];
        let mut elem_a = Vec::with_capacity(ne);
        let mut elem_b = Vec::with_capacity(ne);
        let mut rest_length = Vec::with_capacity(ne);
        let mut rest_q: Vec<Quat> = Vec::with_capacity(ne);
        let mut parent_element = Vec::with_capacity(ne);
        let mut pair = Vec::with_capacity(ne);
        let mut rest_darboux = Vec::with_capacity(ne);
        let mut pair_mean_length = Vec::with_capacity(ne);
        let rho = wood_density as f64;
        let chains = crate::mesh::chains::Chains::build(graph);
        let mut elem_mass = Vec::with_capacity(ne);
        let mut elem_start_radius = Vec::with_capacity(ne);
        for b in 1..n {
            let a = graph.parent(b).expect("non-root node has a parent");
            let e = b - 1;
            let h = position[b] - position[a];
            let l = h.length();
            let side = chains.home_index[b] == 1 && chains.parent_chain[chains.home_chain[b] as usize] != NO_CHAIN;
            let ra = if side { radius[a].min(radius[b]) } else { radius[a] };
            let m = rho * frustum_volume(l as f64, ra as f64, radius[b] as f64);
            elem_mass.push(m as f32);
            elem_start_radius.push(ra);
            mass64[a] += 0.5 * m;
            mass64[b] += 0.5 * m;
            let (q, pe) = if a == 0 {
                (root_frame(h), NO_ELEMENT)
            } else {
                let pe = a - 1;
                (transported_frame(rest_q[pe], h), pe as u32)
            };
            if pe != NO_ELEMENT {
                pair.push([pe, e as u32]);
                rest_darboux.push(darboux(rest_q[pe as usize], q));
                pair_mean_length.push(0.5 * (rest_length[pe as usize] + l));
            }
            elem_a.push(a as u32);
            elem_b.push(b as u32);
            rest_length.push(l);
            rest_q.push(q);
            parent_element.push(pe);
        }
        let mass: Vec<f32> = mass64.iter().map(|&m| m as f32).collect();
        let mut inv_mass: Vec<f32> = mass.iter().map(|&m| if m > 0.0 { 1.0 / m } else { 0.0 }).collect();
        inv_mass[0] = 0.0; // the root is pinned
        RodRestState {
            position,
            radius,
            mass,
            elem_mass,
            elem_start_radius,
            inv_mass,
            elem_a,
            elem_b,
            rest_length,
            rest_q,
            parent_element,
            pair,
            rest_darboux,
            pair_mean_length,
        }
    }

    /// Number of particles.
    pub fn particle_count(&self) -> usize {
        self.position.len()
    }

    /// Number of rod elements.
    pub fn element_count(&self) -> usize {
        self.elem_a.len()
    }

    /// Scales every particle and element mass by `factor` (> 0, finite): used to
    /// make the rods carry exactly the wood of the branch mesh (`TreeModel::build`).
    pub fn scale_mass(&mut self, factor: f64) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        for m in self.mass.iter_mut().chain(self.elem_mass.iter_mut()) {
            *m = (*m as f64 * factor) as f32;
        }
        for (im, &m) in self.inv_mass.iter_mut().zip(&self.mass).skip(1) {
            *im = if m > 0.0 { 1.0 / m } else { 0.0 };
        }
    }

    /// Total particle mass, kg (f64 sum).
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().map(|&m| m as f64).sum()
    }
}
