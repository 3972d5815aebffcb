//! A tree ready to simulate: its skeletal graph, the rod rest state built
//! from it ([P17 §4]) and its branch surface mesh ([P17 §6.1], §7.0.2).

use glam::Vec3;
use serde::Serialize;

use crate::mesh::{BranchMesh, MeshError};
use crate::params::MeshParams;
use crate::rod::RodRestState;
use crate::tree::TreeGraph;

/// Graph, rods and mesh of one tree, all at rest.
#[derive(Debug, Clone)]
pub struct TreeModel {
    /// The skeleton.
    pub graph: TreeGraph,
    /// Particles and rod elements at rest.
    pub rest: RodRestState,
    /// The branch surface mesh and its surface elements.
    pub mesh: BranchMesh,
    /// Wood density the masses were built with, kg m⁻³.
    pub rho: f32,
}

/// What `treefire tree info` reports.
#[derive(Debug, Clone, Serialize)]
pub struct TreeStats {
    /// Graph nodes.
    pub nodes: usize,
    /// Rod particles (one per node).
    pub particles: usize,
    /// Rod elements (one per edge).
    pub elements: usize,
    /// Branch-mesh vertices.
    pub vertices: usize,
    /// Branch-mesh triangles (= surface elements).
    pub triangles: usize,
    /// Leaves.
    pub leaves: usize,
    /// Height of the highest node above the root, m.
    pub height_m: f32,
    /// Lower corner of the bounds (with radii and leaves), m.
    pub bbox_min: [f32; 3],
    /// Upper corner, m.
    pub bbox_max: [f32; 3],
    /// Wood mass, kg: Σ M0 of the surface elements, ρ × the branch mesh's wood
    /// volume — the same number as the first row of a run's `wood_mass_kg`.
    pub wood_mass_kg: f64,
    /// Wood volume, m³ (`wood_mass_kg` / ρ).
    pub wood_volume_m3: f64,
    /// Wood density the mass was computed with, kg m⁻³.
    pub wood_density_kg_m3: f32,
    /// Branch-mesh surface area, m².
    pub surface_area_m2: f64,
    /// Repairs made while loading.
    pub warnings: Vec<String>,
}

impl TreeModel {
    /// Builds the rods and the mesh of `graph` with wood density `rho` (kg m⁻³).
    pub fn build(graph: TreeGraph, mesh: &MeshParams, rho: f32) -> Result<TreeModel, MeshError> {
        if graph.len() > crate::mesh::MAX_NODES {
            return Err(MeshError::TooManyNodes { nodes: graph.len(), limit: crate::mesh::MAX_NODES });
        }
        let mut rest = RodRestState::from_tree(&graph, rho);
        let mesh = BranchMesh::build(&graph, &rest, mesh, rho)?;
        // One wood mass for the tree: the rods carry exactly what the surface
        // elements burn (Σ M0). The cones and the mesh differ by the mesh's
        // inscribed rings: up to 17 % less wood on thin branches (docs/validation.md).
        rest.scale_mass(mesh.elements.total_mass() / rest.total_mass());
        Ok(TreeModel { graph, rest, mesh, rho })
    }

    /// Wood mass, kg: Σ M0 of the surface elements (the one definition used by
    /// `tree info`, the metrics and the summary).
    pub fn wood_mass(&self) -> f64 {
        self.mesh.elements.total_mass()
    }

    /// Counts and sizes.
    pub fn stats(&self, warnings: Vec<String>) -> TreeStats {
        let (lo, hi): (Vec3, Vec3) = self.graph.bounds_with_radius();
        TreeStats {
            nodes: self.graph.len(),
            particles: self.rest.particle_count(),
            elements: self.rest.element_count(),
            vertices: self.mesh.vertex_count(),
            triangles: self.mesh.triangle_count(),
            leaves: self.graph.leaves().len(),
            height_m: self.graph.height(),
            bbox_min: lo.to_array(),
            bbox_max: hi.to_array(),
            wood_mass_kg: self.wood_mass(),
            wood_volume_m3: self.wood_mass() / self.rho as f64,
            wood_density_kg_m3: self.rho,
            surface_area_m2: self.mesh.elements.total_area(),
            warnings,
        }
    }
}
