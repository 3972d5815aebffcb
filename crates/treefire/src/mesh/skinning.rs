//! Linear blend skinning data ([P17 §7.0.3]) and leaf attachments.
//!
//! Every vertex is bound to the two particles of the rod element its ring lies on,
//! with weights (1 − t, t), t the ring's parameter along the element (0 at the
//! parent particle). Char deformation ([P17 Eq. 14]) moves a vertex inward along its
//! rest normal by H_off ≤ H0; each vertex also stores its axis point and rest depth
//! (distance to the axis point) so that the move can be clamped at the axis.

use glam::Vec3;

/// Per-vertex skinning data, structure of arrays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skinning {
    /// Rest position, m.
    pub rest_position: Vec<Vec3>,
    /// Rest unit normal (radial, tilted by the taper; ±d3 for cap centres).
    pub rest_normal: Vec<Vec3>,
    /// Closest point on the branch axis at rest (the ring centre), m.
    pub axis_point: Vec<Vec3>,
    /// Distance from the vertex to its axis point at rest (the ring radius; 0 at cap centres), m.
    pub rest_depth: Vec<f32>,
    /// The two particles (parent, child) of the vertex's element.
    pub particle: Vec<[u32; 2]>,
    /// Their weights, summing to 1.
    pub weight: Vec<[f32; 2]>,
    /// The element (child node − 1).
    pub element: Vec<u32>,
}

impl Skinning {
    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.rest_position.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.rest_position.is_empty()
    }
}

/// Skinning weights of a point at parameter t along an element: (1 − t, t) ([P17 §7.0.3]).
pub fn element_weights(t: f32) -> [f32; 2] {
    let t = t.clamp(0.0, 1.0);
    [1.0 - t, t]
}

/// Leaves bound to particles ([P17 §7.0.3]), structure of arrays, one per `graph.leaves()` entry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LeafAttachments {
    /// The particle (graph node) each leaf hangs on.
    pub particle: Vec<u32>,
    /// An element ending at (or, at the root, leaving) that particle, whose frame the leaf follows.
    pub element: Vec<u32>,
    /// Leaf centre minus particle position at rest, world frame, m.
    pub rest_offset: Vec<Vec3>,
    /// Rest unit normal of the blade.
    pub rest_normal: Vec<Vec3>,
    /// Blade area, m².
    pub area: Vec<f32>,
}
