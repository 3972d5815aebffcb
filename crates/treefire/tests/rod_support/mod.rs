//! Helpers shared by the rod tests: straight test rods and the default frame.

#![allow(dead_code)]

use treefire::glam::Vec3;
use treefire::params::{RodParams, SimulationParams};
use treefire::rod::{RodRestState, RodState};
use treefire::tree::{RawTree, TreeGraph, TreeNode};

/// Wood density of the test rods, kg m⁻³.
pub const RHO: f32 = 800.0;

/// A straight rod of `n` elements from the origin along `dir`, `len` m long
/// with radius `r` m, no ground.
pub fn rod(len: f32, r: f32, n: usize, dir: Vec3, params: &RodParams) -> RodState {
    let nodes = (0..=n).map(|i| TreeNode { position: dir * (len * i as f32 / n as f32), radius: r }).collect();
    let parents = (0..=n).map(|i| i.checked_sub(1)).collect();
    let graph = TreeGraph::from_parents(RawTree { nodes, parents, leaves: vec![] }).unwrap().graph;
    let mut s = RodState::new(&RodRestState::from_tree(&graph, RHO), params, RHO);
    s.ground.enabled = false;
    s
}

/// The default frame time, s.
pub fn dt() -> f32 {
    SimulationParams::default().dt
}

/// The default gravity vector, m s⁻².
pub fn g() -> Vec3 {
    Vec3::new(0.0, -SimulationParams::default().gravity, 0.0)
}
