//! Triangle adjacency for surface heat diffusion ([P17 §7.0.2]), CSR, symmetric.
//!
//! Two kinds of neighbours:
//! - across a shared edge (within one cylinder: the cylinders are closed, so every
//!   edge has exactly two triangles);
//! - links from a side chain to its parent: the meshes are not connected
//!   ([P17 §7.0.2]), so every triangle of a child cylinder that has an edge on its
//!   first ring is linked to the nearest lateral triangle of the parent chain near
//!   the branching particle ("the closest vertex of the closest branch"), and the
//!   parent triangle gets the reverse link. The search only looks at the parent
//!   chain's bands around the branching point (no global search).
//!
//! Each neighbour entry carries a conductance g_ij = g_ji (m/m, unitless) used by
//! [`super::laplacian`].

use rayon::prelude::*;

/// Symmetric neighbour lists with conductances.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Adjacency {
    /// Neighbours of triangle i: `neighbor[start[i]..start[i + 1]]`.
    pub start: Vec<u32>,
    /// Neighbour triangle indices.
    pub neighbor: Vec<u32>,
    /// Conductance g_ij of each entry (same value stored for i→j and j→i).
    pub conductance: Vec<f32>,
    /// Child→parent links (child triangle, parent triangle), each also present in the CSR both ways.
    pub links: Vec<[u32; 2]>,
    /// Edges not shared by exactly two triangles (0 for a valid build).
    pub open_edges: usize,
}

impl Adjacency {
    /// Builds the CSR from undirected pairs (i, j, g); both directions are stored.
    pub fn from_pairs(n: usize, pairs: &[(u32, u32, f32)], links: Vec<[u32; 2]>, open_edges: usize) -> Self {
        let mut start = vec![0u32; n + 1];
        for &(i, j, _) in pairs {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let m = start[n] as usize;
        let mut neighbor = vec![0u32; m];
        let mut conductance = vec![0f32; m];
        for &(i, j, g) in pairs {
            for (a, b) in [(i, j), (j, i)] {
                let k = fill[a as usize] as usize;
                neighbor[k] = b;
                conductance[k] = g;
                fill[a as usize] += 1;
            }
        }
        Adjacency { start, neighbor, conductance, links, open_edges }
    }

    /// Neighbours of triangle `i`.
    pub fn neighbors(&self, i: usize) -> &[u32] {
        &self.neighbor[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Conductances of triangle `i`'s neighbours, in the order of [`Self::neighbors`].
    pub fn conductances(&self, i: usize) -> &[f32] {
        &self.conductance[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// Edge pairs of a triangle list: for every undirected edge, the triangles using it.
/// Returns (pairs (t1, t2, edge a, edge b) for edges with exactly two triangles, open-edge count).
pub fn shared_edges(triangles: &[[u32; 3]]) -> (Vec<(u32, u32, u32, u32)>, usize) {
    let mut keys: Vec<(u64, u32)> = Vec::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
            keys.push((key, t as u32));
        }
    }
    keys.par_sort_unstable();
    let mut pairs = Vec::with_capacity(keys.len() / 2);
    let mut open = 0usize;
    let mut i = 0;
    while i < keys.len() {
        let mut j = i + 1;
        while j < keys.len() && keys[j].0 == keys[i].0 {
            j += 1;
        }
        if j - i == 2 {
            let key = keys[i].0;
            pairs.push((keys[i].1, keys[i + 1].1, (key >> 32) as u32, key as u32));
        } else {
            open += 1;
        }
        i = j;
    }
    (pairs, open)
}
