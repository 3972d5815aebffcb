//! Graph Laplacian on the per-triangle field ([P17 Eq. 12], §6.2.1).
//!
//! Finite-volume form: each triangle i is a control volume of area A_i; the flux
//! through an edge of length ℓ shared with triangle j is ℓ·(f_j − f_i)/d_ij, so
//!
//!   (∇²f)_i ≈ (1/A_i) Σ_j g_ij (f_j − f_i),   g_ij = ℓ_ij / d_ij.
//!
//! d_ij is the distance between the two circumcentres measured across the edge in
//! the unfolded pair, d_ij = (ℓ/2)(cot θ_i + cot θ_j), θ the angles opposite the edge.
//! The segment joining the circumcentres is perpendicular to the shared edge (both
//! lie on its bisector), so the two-point flux is consistent — the admissible-mesh
//! finite-volume scheme of Eymard, Gallouët & Herbin (2000), which converges to the
//! Laplace–Beltrami operator as the mesh is refined, provided the triangles are
//! acute (circumcentres inside). The tessellation makes nearly equilateral
//! triangles for that reason. Where a pair is badly shaped (d_ij < ¼ of the
//! centroid distance) we fall back to the centroid distance.
//! Links between child and parent cylinders use g = ℓ/d with ℓ the child's
//! first-ring edge and d the centroid distance (floored at ℓ/4).
//!
//! Properties: the Laplacian of a constant is exactly 0, g is symmetric, so
//! Σ_i A_i (∇²f)_i = 0 (heat is conserved) and the operator is negative
//! semi-definite in the A-weighted inner product; explicit Euler for
//! ∂f/∂t = a∇²f is stable for dt ≤ 1 / (a · max_i Σ_j g_ij / A_i).

use glam::Vec3;
use rayon::prelude::*;

use super::adjacency::Adjacency;

/// Conductance g = ℓ/d across edge (p, q) shared by triangles with opposite vertices
/// `r_i` and `r_j`, with centroid distance `centroid_distance` for the fallback.
pub fn edge_conductance(p: Vec3, q: Vec3, r_i: Vec3, r_j: Vec3, centroid_distance: f32) -> f32 {
    let l = p.distance(q);
    let half_cot = |r: Vec3| {
        let (u, v) = (p - r, q - r);
        0.5 * u.dot(v) / u.cross(v).length().max(f32::MIN_POSITIVE)
    };
    let d = l * (half_cot(r_i) + half_cot(r_j));
    let d = if d >= 0.25 * centroid_distance { d } else { centroid_distance };
    l / d.max(f32::MIN_POSITIVE)
}

/// Laplacian weights w_ij = g_ij / A_i aligned with an [`Adjacency`]'s entries.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Laplacian {
    /// Row offsets (same as the adjacency's).
    pub start: Vec<u32>,
    /// Column (neighbour) of each entry.
    pub neighbor: Vec<u32>,
    /// w_ij in m⁻².
    pub weight: Vec<f32>,
}

impl Laplacian {
    /// Weights from conductances and triangle areas.
    pub fn new(adj: &Adjacency, area: &[f32]) -> Self {
        let mut weight = adj.conductance.clone();
        for (i, &a) in area.iter().enumerate() {
            let inv = 1.0 / a;
            for w in &mut weight[adj.start[i] as usize..adj.start[i + 1] as usize] {
                *w *= inv;
            }
        }
        Laplacian { start: adj.start.clone(), neighbor: adj.neighbor.clone(), weight }
    }

    /// out_i = Σ_j w_ij (f_j − f_i) ≈ (∇²f)_i, m⁻² times the unit of f. Parallel over triangles.
    pub fn apply(&self, field: &[f32], out: &mut [f32]) {
        assert_eq!(field.len(), out.len());
        assert_eq!(field.len() + 1, self.start.len());
        // Chunks of 4096 triangles per rayon task: one task per triangle costs
        // more in scheduling than the few multiply-adds it does.
        assert!(self.neighbor.len() == self.weight.len());
        out.par_chunks_mut(4096).enumerate().for_each(|(c, out)| {
            for (i, o) in (c * 4096..).zip(out.iter_mut()) {
                let fi = field[i];
                let mut acc = 0.0f32;
                let (a, b) = (self.start[i] as usize, self.start[i + 1] as usize);
                for (&w, &j) in self.weight[a..b].iter().zip(&self.neighbor[a..b]) {
                    acc += w * (field[j as usize] - fi);
                }
                *o = acc;
            }
        });
    }

    /// Largest Σ_j w_ij over all triangles (m⁻²): explicit diffusion with coefficient a
    /// is stable for dt ≤ 1/(a · this).
    pub fn max_row_sum(&self) -> f32 {
        (0..self.start.len() - 1)
            .map(|i| self.weight[self.start[i] as usize..self.start[i + 1] as usize].iter().sum::<f32>())
            .fold(0.0, f32::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilateral_pair_conductance_is_the_dual_edge_ratio() {
        // Two unit equilateral triangles sharing edge (p, q): circumcentres are
        // 1/(2√3) from the edge each, so g = ℓ/d = 1/(1/√3) = √3.
        let (p, q) = (Vec3::ZERO, Vec3::X);
        let h = 3f32.sqrt() / 2.0;
        let (ri, rj) = (Vec3::new(0.5, h, 0.0), Vec3::new(0.5, -h, 0.0));
        let g = edge_conductance(p, q, ri, rj, ri.distance(rj) / 3.0);
        assert!((g - 3f32.sqrt()).abs() < 1e-5, "{g}");
    }

    #[test]
    fn right_angle_pair_falls_back_to_centroid_distance() {
        // Opposite angles of 90° put both circumcentres on the edge: d = 0, so fall back.
        let (p, q) = (Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        let (ri, rj) = (Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, -1.0, 0.0));
        let g = edge_conductance(p, q, ri, rj, 2.0 / 3.0);
        assert!((g - 2.0 / (2.0 / 3.0)).abs() < 1e-5, "{g}");
    }
}
