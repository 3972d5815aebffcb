//! Per-vertex values for mesh exports: combustion state lives on surface
//! elements (one per triangle, [P17 §6.1]); a vertex shows the mean of the
//! triangles around it, as the char deformation does (`mesh::char_deformation`).
//! Leaves export as discs of their current blade area.

use crate::mesh::char_deformation::VertexTriangles;

/// Mean of `per_triangle` over the triangles around each vertex (0 for a
/// vertex without triangles), into `out` (one value per vertex).
pub fn vertex_means(around: &VertexTriangles, per_triangle: &[f32], out: &mut [f32]) {
    for (v, o) in out.iter_mut().enumerate() {
        let tris = around.of(v);
        *o = if tris.is_empty() {
            0.0
        } else {
            tris.iter().map(|&t| per_triangle[t as usize]).sum::<f32>() / tris.len() as f32
        };
    }
}

/// Diameter of a disc of area `a`, m: 2·√(A/π) (the width of a leaf drawn as a point).
pub fn disc_diameter(a: f32) -> f32 {
    2.0 * (a.max(0.0) / std::f32::consts::PI).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_over_adjacent_triangles() {
        // Two triangles sharing the edge 1–2; vertex 4 is isolated.
        let tris = [[0, 1, 2], [1, 3, 2]];
        let around = VertexTriangles::new(&tris, 5);
        let mut out = [9.0; 5];
        vertex_means(&around, &[10.0, 20.0], &mut out);
        assert_eq!(out, [10.0, 15.0, 15.0, 20.0, 0.0]);
        assert!((disc_diameter(std::f32::consts::PI) - 2.0).abs() < 1e-6);
        assert_eq!(disc_diameter(-1.0), 0.0);
    }
}
