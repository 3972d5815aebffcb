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
/// the mean H_off of its triangles, at most `MAX_SINK_FRACTION` of its
/// depth to the axis ([P17 §6.3.1]: "a vertex never moves further than to its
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

/// Indices of the set flags, skipping clear blocks of 64 with one OR-reduction each
/// (most of a tree's bark does not change in a frame).
pub fn set_flags(flags: &[bool]) -> impl Iterator<Item = usize> + '_ {
    flags
        .chunks(64)
        .enumerate()
        .filter(|(_, c)| c.iter().fold(false, |a, &f| a | f))
        .flat_map(|(k, c)| c.iter().enumerate().filter(|(_, &f)| f).map(move |(i, _)| 64 * k + i))
}

/// Triangles per rayon task in [`SunkPositions::update`].
const CHAR_GRAIN: usize = 8192;

/// The char-deformed rest positions of [`deform`], kept from frame to frame: only the
/// vertices of triangles whose H_off changed (bit for bit) are recomputed, so a frame
/// in which 1 % of the bark pyrolyses touches about 1 % of the vertices. Same bits as
/// [`deform`] on the same offsets.
#[derive(Debug, Clone, Default)]
pub struct SunkPositions {
    /// H_off of every triangle that `position` was computed from, m.
    h_off: Vec<f32>,
    /// Per triangle: H_off changed in this update (scratch).
    changed: Vec<bool>,
    /// Per vertex: to be recomputed (scratch, all false between updates).
    dirty: Vec<bool>,
    /// Recompute every vertex at the next update (fresh, or after a checkpoint restore).
    all: bool,
    /// Sunk rest position of every vertex, m.
    position: Vec<Vec3>,
}

impl SunkPositions {
    /// Buffers for `triangle_count` triangles and `vertex_count` vertices; the first
    /// [`SunkPositions::update`] computes every vertex.
    pub fn new(triangle_count: usize, vertex_count: usize) -> Self {
        SunkPositions {
            h_off: vec![0.0; triangle_count],
            changed: vec![false; triangle_count],
            dirty: vec![false; vertex_count],
            all: true,
            position: vec![Vec3::ZERO; vertex_count],
        }
    }

    /// The next update recomputes every vertex.
    pub fn invalidate(&mut self) {
        self.all = true;
    }

    /// Sunk rest positions, one per vertex, m.
    pub fn positions(&self) -> &[Vec3] {
        &self.position
    }

    /// H_off from the surface state (`h0`, `h`, `h_c` per triangle, `char_offset`), then
    /// the sunk position of every vertex touching a triangle whose H_off changed.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        skin: &Skinning,
        around: &VertexTriangles,
        triangles: &[[u32; 3]],
        h0: &[f32],
        h: &[f32],
        h_c: &[f32],
    ) {
        let all = self.all;
        (&mut self.h_off[..], &mut self.changed[..], h0, h, h_c).into_par_iter().with_min_len(CHAR_GRAIN).for_each(
            |(o, c, &a, &b, &d)| {
                let new = char_offset(a, b, d);
                *c = new.to_bits() != o.to_bits();
                *o = new;
            },
        );
        let mut any = all;
        if !all {
            for t in set_flags(&self.changed) {
                triangles[t].iter().for_each(|&v| self.dirty[v as usize] = true);
                any = true;
            }
        }
        if !any {
            return;
        }
        let h_off = &self.h_off[..];
        (&mut self.position[..], &mut self.dirty[..]).into_par_iter().enumerate().with_min_len(CHAR_GRAIN).for_each(
            |(v, (p, d))| {
                if all || *d {
                    *p = sunk_position(skin, around, h_off, v);
                    *d = false;
                }
            },
        );
        self.all = false;
    }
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

    #[test]
    fn set_flags_lists_every_set_flag_in_order() {
        let mut f = vec![false; 200];
        for i in [0, 63, 64, 130, 199] {
            f[i] = true;
        }
        assert_eq!(set_flags(&f).collect::<Vec<_>>(), vec![0, 63, 64, 130, 199]);
        assert_eq!(set_flags(&[false; 70]).count(), 0);
    }

    #[test]
    fn kept_positions_match_a_full_deform() {
        // Two vertices on one triangle each, one shared: vertices 0-1-2 and 1-2-3.
        let n = 4;
        let skin = Skinning {
            rest_position: (0..n).map(|i| Vec3::new(0.01 + i as f32 * 1e-3, 0.0, 0.0)).collect(),
            rest_normal: vec![Vec3::X; n],
            axis_point: vec![Vec3::ZERO; n],
            rest_depth: vec![0.01; n],
            particle: vec![[0, 1]; n],
            weight: vec![[1.0, 0.0]; n],
            element: vec![0; n],
        };
        let triangles = [[0, 1, 2], [1, 2, 3]];
        let around = VertexTriangles::new(&triangles, n);
        let mut kept = SunkPositions::new(2, n);
        let h0 = [0.01f32, 0.01];
        let mut full = vec![Vec3::ZERO; n];
        for h in [[0.01f32, 0.01], [0.008, 0.01], [0.008, 0.01], [0.008, 0.004], [0.01, 0.01]] {
            let h_c = [0.0f32, 0.001];
            kept.update(&skin, &around, &triangles, &h0, &h, &h_c);
            let mut off = [0.0f32; 2];
            char_offsets(&h0, &h, &h_c, &mut off);
            deform(&skin, &around, &off, &mut full);
            assert_eq!(kept.positions(), &full[..]);
        }
        kept.invalidate();
        kept.update(&skin, &around, &triangles, &h0, &[0.002, 0.003], &[0.0, 0.0]);
        let mut off = [0.0f32; 2];
        char_offsets(&h0, &[0.002, 0.003], &[0.0, 0.0], &mut off);
        deform(&skin, &around, &off, &mut full);
        assert_eq!(kept.positions(), &full[..]);
    }
}
