//! Char deformation of the branch mesh [P17 Eq. 14]: as the char layer
//! contracts, the bark sinks toward the axis by H_off = H0 − H − H_c.

use glam::Vec3;
use rayon::prelude::*;

use super::Skinning;

/// Fraction of a vertex's rest depth it may sink at most, so a ring never
/// collapses onto the axis and the mesh never degenerates.
pub const MAX_SINK_FRACTION: f32 = 0.95;

/// Char offset [P17 Eq. 14]: H_off = H0 − H − H_c, m (≥ 0 since H_c = κ(H0 − H), κ ≤ 1).
#[inline]
pub fn char_offset(h0: f32, h: f32, h_c: f32) -> f32 {
    (h0 - h - h_c).max(0.0)
}

/// Fills `out[i]` with the char offset of surface element i.
pub fn char_offsets(h0: &[f32], h: &[f32], h_c: &[f32], out: &mut [f32]) {
    (out, h0, h, h_c).into_par_iter().with_min_len(4096).for_each(|(o, &a, &b, &c)| *o = char_offset(a, b, c));
}

/// Which triangles touch each vertex (CSR), to turn per-triangle offsets
/// into per-vertex ones.
#[derive(Debug, Clone, Default)]
pub struct VertexTriangles {
    start: Vec<u32>,
    triangle: Vec<u32>,
}

impl VertexTriangles {
    /// Built once from the mesh's triangles.
    pub fn new(triangles: &[[u32; 3]], vertex_count: usize) -> Self {
        let mut start = vec![0u32; vertex_count + 1];
        for t in triangles {
            for &v in t {
                start[v as usize + 1] += 1;
            }
        }
        for i in 0..vertex_count {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut triangle = vec![0u32; start[vertex_count] as usize];
        for (ti, t) in triangles.iter().enumerate() {
            for &v in t {
                triangle[fill[v as usize] as usize] = ti as u32;
                fill[v as usize] += 1;
            }
        }
        VertexTriangles { start, triangle }
    }

    /// Triangles around vertex `v`.
    pub fn of(&self, v: usize) -> &[u32] {
        &self.triangle[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// Moves every vertex from its rest position inward along its rest normal by
/// the mean H_off of its triangles, at most [`MAX_SINK_FRACTION`] of its
/// depth to the axis ([P17] §6.3.1: "a vertex never moves further than to its
/// projection point on the branch").
pub fn deform(skin: &Skinning, around: &VertexTriangles, h_off: &[f32], out: &mut [Vec3]) {
    out.par_iter_mut().enumerate().with_min_len(4096).for_each(|(v, o)| *o = sunk_position(skin, around, h_off, v));
}

/// Rest position of vertex `v` after the char deformation of [`deform`].
#[inline]
pub fn sunk_position(skin: &Skinning, around: &VertexTriangles, h_off: &[f32], v: usize) -> Vec3 {
    let tris = around.of(v);
    let mean =
        if tris.is_empty() { 0.0 } else { tris.iter().map(|&t| h_off[t as usize]).sum::<f32>() / tris.len() as f32 };
    let sink = mean.min(MAX_SINK_FRACTION * skin.rest_depth[v]);
    skin.rest_position[v] - skin.rest_normal[v] * sink
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_is_zero_for_fresh_wood_and_bounded_by_h0() {
        assert_eq!(char_offset(0.01, 0.01, 0.0), 0.0);
        let (h0, kappa) = (0.01f32, 0.6f32);
        for i in 0..=100 {
            let h = h0 * i as f32 / 100.0;
            let off = char_offset(h0, h, kappa * (h0 - h));
            assert!((0.0..=h0).contains(&off));
        }
        // Everything pyrolysed with κ = 0.5: the surface sinks by half the depth.
        assert!((char_offset(0.01, 0.0, 0.005) - 0.005).abs() < 1e-9);
    }

    #[test]
    fn vertices_never_pass_the_axis() {
        let skin = Skinning {
            rest_position: vec![Vec3::new(0.01, 0.0, 0.0)],
            rest_normal: vec![Vec3::X],
            axis_point: vec![Vec3::ZERO],
            rest_depth: vec![0.01],
            particle: vec![[0, 1]],
            weight: vec![[1.0, 0.0]],
            element: vec![0],
        };
        let around = VertexTriangles::new(&[[0, 0, 0]], 1);
        let mut out = vec![Vec3::ZERO];
        deform(&skin, &around, &[1.0], &mut out);
        assert!(out[0].x > 0.0 && out[0].x <= 0.01);
        deform(&skin, &around, &[0.004], &mut out);
        assert!((out[0].x - 0.006).abs() < 1e-7);
    }
}
