//! Per-triangle surface elements for combustion ([P17 §6.1]).
//!
//! Each triangle stands for the wood between it and the branch axis, traced out
//! by projecting its points onto the closest axis point ([P17 §6.1], Fig. 4).
//! - A0: triangle area.
//! - H0: depth to the axis measured along the rest normal, H0 = (c − p)·n, with c the
//!   centroid, n the unit normal and p the mean of the vertices' axis points. On a
//!   cylinder this is the apothem; on a tapering branch it is r·cos α (α the taper
//!   angle), which is what makes A0·H0/2 the volume of the wedge under the triangle.
//! - M0 = A0·H0·ρ/2 ([P17 §6.1], "M0 = A0/2·H0·ρ").
//!
//! Caps: a cap triangle lies on the end disk whose axis point is the disk centre,
//! so its wedge has no volume; the wood behind it is already counted by the lateral
//! triangles. Departure from \[P17\]: to keep Eq. 4 (H = √(2MH0/(ρA0))) and A = A0·H/H0
//! well defined, caps get a nominal depth H0 = [`CAP_DEPTH_FRACTION`]·r (r the ring
//! radius) and the same volume is taken off the adjacent band of lateral triangles
//! (their H0 scaled down uniformly, at most halved), so Σ M0 still equals ρ times
//! the wedge volume of the lateral triangles.

use glam::Vec3;

/// Cap depth as a fraction of the cap ring's radius.
pub const CAP_DEPTH_FRACTION: f32 = 0.05;

/// What kind of triangle a surface element is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementKind {
    /// On the side of a cylinder.
    Lateral,
    /// On the flat disk closing a cylinder's start or tip.
    Cap,
}

/// Surface elements, structure of arrays, one entry per triangle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SurfaceElements {
    /// Centroid, m.
    pub centre: Vec<Vec3>,
    /// Outward unit normal at rest.
    pub normal: Vec<Vec3>,
    /// Area A0, m².
    pub area: Vec<f32>,
    /// Depth to the branch axis H0, m.
    pub depth: Vec<f32>,
    /// Initial virgin-wood mass M0 = A0·H0·ρ/2, kg.
    pub mass: Vec<f32>,
    /// Rod element (child node − 1) the triangle lies on.
    pub element: Vec<u32>,
    /// Particle nearest along the element (its parent or child node).
    pub particle: Vec<u32>,
    /// Chain (cylinder) the triangle belongs to.
    pub chain: Vec<u32>,
    /// Lateral or cap.
    pub kind: Vec<ElementKind>,
}

impl SurfaceElements {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.area.len()
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.area.is_empty()
    }

    /// Σ M0 in kg (f64 sum).
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().map(|&m| m as f64).sum()
    }

    /// Σ A0 in m² (f64 sum).
    pub fn total_area(&self) -> f64 {
        self.area.iter().map(|&a| a as f64).sum()
    }
}

/// Area, unit normal and centroid of triangle (a, b, c).
pub fn triangle_geometry(a: Vec3, b: Vec3, c: Vec3) -> (f32, Vec3, Vec3) {
    let n = (b - a).cross(c - a);
    let len = n.length();
    let normal = if len > 0.0 { n / len } else { Vec3::ZERO };
    (0.5 * len, normal, (a + b + c) / 3.0)
}

/// Depth of a lateral element to the axis along its normal, H0 = (c − p)·n ([P17 §6.1]).
pub fn lateral_depth(centroid: Vec3, axis_point: Vec3, normal: Vec3) -> f32 {
    (centroid - axis_point).dot(normal)
}

/// Initial mass of a surface element, M0 = A0·H0·ρ/2 ([P17 §6.1]).
pub fn initial_mass(area: f32, depth: f32, rho: f32) -> f32 {
    // The same operations as `SurfaceState::new` (M0 = A0·H0·ρ/2), so the mesh's
    // mass and the run's initial mass agree to the bit.
    area * depth * rho / 2.0
}
