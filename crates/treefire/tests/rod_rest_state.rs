//! Rod rest state from a tree graph ([P17 §4] Eq. 1, \[KS16\]): directors follow the
//! edges, frames are twist-free, masses add up to ρ × skeleton volume.

mod mesh_support;

use mesh_support::{arc, random_tree, straight, y_tree};
use treefire::glam::Vec3;
use treefire::rod::{d3, director};

/// Angle between two vectors, accurate near 0 (unlike acos).
fn angle(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b))
}
use treefire::rod::{RodRestState, NO_ELEMENT};

const RHO: f32 = 800.0;

#[test]
fn rod_rest_directors_follow_edges_on_a_random_10k_tree() {
    let g = random_tree(10_000, 7);
    let rest = RodRestState::from_tree(&g, RHO);
    assert_eq!(rest.particle_count(), g.len());
    assert_eq!(rest.element_count(), g.len() - 1);
    let mut worst = 0f32;
    for e in 0..rest.element_count() {
        let (a, b) = (rest.elem_a[e] as usize, rest.elem_b[e] as usize);
        assert_eq!(b, e + 1);
        assert_eq!(Some(a), g.parent(b));
        let h = g.node(b).position - g.node(a).position;
        assert!((rest.rest_length[e] - h.length()).abs() < 1e-6);
        let q = rest.rest_q[e];
        assert!((q.length() - 1.0).abs() < 1e-5, "element {e}: |q| = {}", q.length());
        let ang = angle(d3(q), h);
        worst = worst.max(ang);
    }
    assert!(worst < 1e-5, "worst angle between d3 and the edge: {worst} rad");
}

#[test]
fn rod_rest_pairs_and_parents_are_consistent() {
    let g = random_tree(2_000, 3);
    let rest = RodRestState::from_tree(&g, RHO);
    let with_parent = (0..rest.element_count()).filter(|&e| rest.parent_element[e] != NO_ELEMENT).count();
    assert_eq!(rest.pair.len(), with_parent);
    for (k, &[p, c]) in rest.pair.iter().enumerate() {
        assert_eq!(rest.parent_element[c as usize], p);
        assert_eq!(rest.elem_b[p as usize], rest.elem_a[c as usize], "pair shares a particle");
        // Minimal rotations add no twist anywhere, even at branchings.
        assert!(rest.rest_darboux[k].z.abs() < 1e-5, "pair {k}: twist {}", rest.rest_darboux[k].z);
        let lbar = 0.5 * (rest.rest_length[p as usize] + rest.rest_length[c as usize]);
        assert!((rest.pair_mean_length[k] - lbar).abs() < 1e-6);
    }
    for e in 0..rest.element_count() {
        if rest.elem_a[e] == 0 {
            assert_eq!(rest.parent_element[e], NO_ELEMENT);
        }
    }
}

#[test]
fn rod_rest_straight_chain_has_no_twist_and_constant_frame() {
    let g = straight(50, 3.0, 0.1, 0.02);
    let rest = RodRestState::from_tree(&g, RHO);
    let d1_0 = director(rest.rest_q[0], 0);
    for (e, q) in rest.rest_q.iter().enumerate() {
        assert!(director(*q, 0).distance(d1_0) < 1e-6, "d1 rotates along a straight chain at {e}");
    }
    for om in &rest.rest_darboux {
        assert!(om.length() < 1e-6, "straight chain has curvature {om}");
    }
}

#[test]
fn rod_rest_planar_arc_bends_in_plane_without_twist() {
    let g = arc(100, 1.0, 2.5, 0.02);
    let rest = RodRestState::from_tree(&g, RHO);
    let step: f32 = 2.5 / 99.0;
    for om in &rest.rest_darboux {
        assert!(om.z.abs() < 1e-6, "twist {om}");
        // Im part of a rotation by `step` is sin(step/2) about the binormal.
        assert!((om.length() - (0.5 * step).sin()).abs() < 1e-4, "{om}");
    }
    // The binormal (plane normal, ±Z) stays the same material direction: d1 or d2 keeps
    // a fixed relation to +Z all along the chain.
    let rel: Vec<f32> = rest.rest_q.iter().map(|q| director(*q, 0).dot(Vec3::Z)).collect();
    for r in &rel {
        assert!((r - rel[0]).abs() < 1e-4, "d1·Z drifts: {} vs {}", r, rel[0]);
    }
}

#[test]
fn rod_rest_mass_is_density_times_the_cones_with_side_branches_at_their_own_radius() {
    for g in [random_tree(5_000, 11), y_tree(), straight(10, 1.0, 0.05, 0.05)] {
        let rest = RodRestState::from_tree(&g, RHO);
        // Truncated cones, a side branch's first one from min(r_parent, r_child).
        let chains = treefire::mesh::Chains::build(&g);
        let mut expected = 0.0f64;
        for b in 1..g.len() {
            let a = g.parent(b).unwrap();
            let (ra, rb) = (g.node(a).radius as f64, g.node(b).radius as f64);
            let side = chains.home_index[b] == 1 && chains.parent_chain[chains.home_chain[b] as usize] != u32::MAX;
            let ra = if side { ra.min(rb) } else { ra };
            let l = g.node(a).position.distance(g.node(b).position) as f64;
            expected += RHO as f64 * std::f64::consts::PI * l * (ra * ra + ra * rb + rb * rb) / 3.0;
            assert_eq!(rest.elem_start_radius[b - 1] as f64, ra);
        }
        let rel = (rest.total_mass() - expected).abs() / expected;
        assert!(rel < 1e-4, "mass {} vs {expected}: rel {rel}", rest.total_mass());
        assert_eq!(rest.inv_mass[0], 0.0, "root pinned");
        for i in 1..rest.particle_count() {
            assert!(rest.mass[i] > 0.0);
            assert!((rest.inv_mass[i] * rest.mass[i] - 1.0).abs() < 1e-5);
        }
    }
}

#[test]
fn rod_rest_reversed_edge_is_handled() {
    // Up, then straight back down (offset sideways a hair so nodes do not merge).
    use treefire::tree::{RawTree, TreeGraph, TreeNode};
    let nodes = vec![
        TreeNode { position: Vec3::ZERO, radius: 0.05 },
        TreeNode { position: Vec3::new(0.0, 1.0, 0.0), radius: 0.04 },
        TreeNode { position: Vec3::new(0.0, 0.5, 0.0), radius: 0.03 },
        TreeNode { position: Vec3::new(0.0, 0.5 + 1e-6, 1e-3), radius: 0.03 },
    ];
    let g = TreeGraph::from_parents(RawTree { nodes, parents: vec![None, Some(0), Some(1), Some(2)], leaves: vec![] })
        .unwrap()
        .graph;
    let rest = RodRestState::from_tree(&g, RHO);
    for e in 0..rest.element_count() {
        let h = g.node(e + 1).position - g.node(rest.elem_a[e] as usize).position;
        assert!(angle(d3(rest.rest_q[e]), h) < 1e-5);
        assert!(rest.rest_q[e].is_finite());
    }
}
