//! Uniform tessellation of chains into generalized cylinders ([P17 §7.0.2]).
//!
//! Rule, for a target edge length e:
//! - a ring at local radius r has m = clamp(round(2πr/e), min, max) vertices;
//! - rings are spaced along the chain's arc length by h(r) = (√3/2)·max(e, 2πr/m),
//!   the height of an equilateral triangle on the ring edge, and consecutive rings
//!   are rotated by half a vertex spacing, so the bands are strips of nearly
//!   equilateral triangles (acute, which the Laplacian needs, see `laplacian`);
//! - the number of bands of a chain is round(∫ ds / h(r(s))) ≥ 1, rings at equal
//!   steps of that integral, so triangles keep roughly the same size over the
//!   whole tree, independent of how the skeleton is sampled;
//! - rings with different m are joined by a zipper that walks both rings by angle;
//! - each cylinder is closed by a flat fan at both ends (to the ring centre).
//!
//! Departure from the brief's "one ring per particle": rings follow arc length,
//! not particles, so short skeleton edges do not produce slivers. Skinning still
//! binds every vertex to the two particles of the element its ring lies on.

use glam::Vec3;

use super::chains::Chains;
use crate::params::MeshParams;
use crate::tree::TreeGraph;

/// One ring of a chain's layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ring {
    /// Element (child node − 1) the ring lies on.
    pub element: u32,
    /// Parameter along the element, 0 at its parent particle, 1 at its child particle.
    pub t: f32,
    /// Arc length from the chain start, m.
    pub s: f32,
    /// Ring centre on the axis, m.
    pub centre: Vec3,
    /// Ring radius, m.
    pub radius: f32,
    /// dr/ds along the element (taper), unitless.
    pub taper: f32,
    /// Vertex count.
    pub m: u32,
}

/// Vertices around a ring of radius `r` for edge length `e`: clamp(round(2πr/e), min, max).
pub fn ring_vertex_count(r: f32, e: f32, params: &MeshParams) -> u32 {
    let m = (std::f32::consts::TAU * r / e).round();
    let m = if m.is_finite() { m.min(1e6) as u32 } else { params.max_ring_vertices };
    m.clamp(params.min_ring_vertices, params.max_ring_vertices)
}

/// Ring spacing along the axis for radius `r`: (√3/2)·max(e, 2πr/m).
pub fn ring_spacing(r: f32, e: f32, params: &MeshParams) -> f32 {
    let m = ring_vertex_count(r, e, params) as f32;
    0.866_025_4 * e.max(std::f32::consts::TAU * r / m)
}

/// Radius of chain node `k` (index within the chain). A side chain starts inside its
/// parent branch at the branching particle, whose radius is the parent's; its first
/// ring takes min(r_start, r_next) so that a thin twig does not flare to the parent's girth.
pub fn chain_node_radius(graph: &TreeGraph, nodes: &[u32], k: usize, side_chain: bool) -> f32 {
    let r = graph.node(nodes[k] as usize).radius;
    if k == 0 && side_chain {
        r.min(graph.node(nodes[1] as usize).radius)
    } else {
        r
    }
}

/// Lays out the rings of one chain into `out` (cleared first).
pub fn layout_chain(
    graph: &TreeGraph,
    nodes: &[u32],
    side_chain: bool,
    e: f32,
    params: &MeshParams,
    out: &mut Vec<Ring>,
) {
    out.clear();
    let k = nodes.len() - 1; // elements
    let pos = |i: usize| graph.node(nodes[i] as usize).position;
    let rad = |i: usize| chain_node_radius(graph, nodes, i, side_chain);
    // Cumulative band integral G and arc length S at the nodes.
    let mut g_cum = Vec::with_capacity(k + 1);
    let mut s_cum = Vec::with_capacity(k + 1);
    g_cum.push(0.0f64);
    s_cum.push(0.0f32);
    for i in 0..k {
        let l = pos(i).distance(pos(i + 1));
        let h = ring_spacing(0.5 * (rad(i) + rad(i + 1)), e, params);
        g_cum.push(g_cum[i] + (l / h) as f64);
        s_cum.push(s_cum[i] + l);
    }
    let total = g_cum[k];
    let bands = (total.round() as usize).max(1);
    let mut i = 0usize;
    for j in 0..=bands {
        let target = total * j as f64 / bands as f64;
        while i + 1 < k && g_cum[i + 1] < target {
            i += 1;
        }
        let t = if j == 0 {
            0.0
        } else if j == bands {
            i = k - 1;
            1.0
        } else {
            let span = g_cum[i + 1] - g_cum[i];
            if span > 0.0 {
                ((target - g_cum[i]) / span).clamp(0.0, 1.0) as f32
            } else {
                0.0
            }
        };
        let (r0, r1) = (rad(i), rad(i + 1));
        let l = s_cum[i + 1] - s_cum[i];
        let radius = r0 + (r1 - r0) * t;
        out.push(Ring {
            element: nodes[i + 1] - 1,
            t,
            s: s_cum[i] + l * t,
            centre: pos(i).lerp(pos(i + 1), t),
            radius,
            taper: (r1 - r0) / l,
            m: ring_vertex_count(radius, e, params),
        });
    }
}

/// Vertex count of the whole mesh for edge length `e` (rings plus two cap centres per chain).
pub fn vertex_count(graph: &TreeGraph, chains: &Chains, e: f32, params: &MeshParams) -> u64 {
    let mut rings = Vec::new();
    let mut total = 0u64;
    for c in 0..chains.len() {
        layout_chain(graph, chains.chain(c), c > 0, e, params, &mut rings);
        total += rings.iter().map(|r| r.m as u64).sum::<u64>() + 2;
    }
    total
}

/// Edge length e that makes the mesh of `graph` have about `target_nv` vertices.
///
/// The vertex count falls monotonically (up to rounding) as e grows, so we halve e
/// from the tree's size until the count exceeds the target and then bisect on log e.
/// Returns the e whose count is closest to the target; if the target lies outside
/// what `params.min/max_ring_vertices` allow, the nearest reachable end.
pub fn edge_length_for_vertex_count(graph: &TreeGraph, params: &MeshParams, target_nv: u64) -> f32 {
    let chains = Chains::build(graph);
    edge_length_for_chains(graph, &chains, params, target_nv)
}

/// [`edge_length_for_vertex_count`] with the chains already built.
pub fn edge_length_for_chains(graph: &TreeGraph, chains: &Chains, params: &MeshParams, target_nv: u64) -> f32 {
    let (lo, hi) = graph.bounds_with_radius();
    let mut hi_e = (hi - lo).length().max(1e-3);
    let count = |e: f32| vertex_count(graph, chains, e, params);
    let mut best = (u64::MAX, hi_e);
    let mut consider = |e: f32, n: u64| {
        let d = n.abs_diff(target_nv);
        if d < best.0 {
            best = (d, e);
        }
    };
    let mut n = count(hi_e);
    consider(hi_e, n);
    if n >= target_nv {
        return hi_e;
    }
    let mut lo_e = hi_e;
    while n < target_nv && lo_e > 1e-6 {
        hi_e = lo_e;
        lo_e *= 0.5;
        n = count(lo_e);
        consider(lo_e, n);
    }
    if n < target_nv {
        return best.1; // the ring-vertex maximum caps the count
    }
    for _ in 0..30 {
        let mid = (lo_e * hi_e).sqrt();
        let nm = count(mid);
        consider(mid, nm);
        if nm >= target_nv {
            lo_e = mid;
        } else {
            hi_e = mid;
        }
        if hi_e / lo_e < 1.0 + 1e-5 {
            break;
        }
    }
    best.1
}

/// Vertices per particle used when neither `target_edge_length` nor `target_vertices`
/// is set: 9, the mean ratio NV/NP of [P17 Table 1] (9k/0.9k, 78k/8.7k, 191k/22.8k).
pub const AUTO_VERTICES_PER_PARTICLE: u64 = 9;

/// The edge length a build with `params` uses: `target_edge_length` if > 0, else the e
/// hitting `target_vertices` if > 0, else the e hitting 9 vertices per particle.
pub fn target_edge_length(graph: &TreeGraph, chains: &Chains, params: &MeshParams) -> f32 {
    if params.target_edge_length > 0.0 {
        params.target_edge_length
    } else if params.target_vertices > 0 {
        edge_length_for_chains(graph, chains, params, params.target_vertices as u64)
    } else {
        edge_length_for_chains(graph, chains, params, AUTO_VERTICES_PER_PARTICLE * graph.len() as u64)
    }
}

/// Appends the zipper triangles joining ring A (`a0`, `ma` vertices, angular offset
/// `oa` in vertex spacings) to the next ring B along the axis. Outward winding for
/// rings whose angle increases counter-clockwise about the axis direction A → B.
/// Calls `push(tri, a_edge)` where `a_edge` is true for triangles with an edge on ring A.
pub fn zipper(a0: u32, ma: u32, oa: f32, b0: u32, mb: u32, ob: f32, mut push: impl FnMut([u32; 3], bool)) {
    let (mut i, mut j) = (0u32, 0u32);
    let va = |i: u32| a0 + i % ma;
    let vb = |j: u32| b0 + j % mb;
    while i < ma || j < mb {
        let next_a = (i as f32 + 1.0 + oa) / ma as f32;
        let next_b = (j as f32 + 1.0 + ob) / mb as f32;
        if j == mb || (i < ma && next_a <= next_b) {
            push([va(i), va(i + 1), vb(j)], true);
            i += 1;
        } else {
            push([va(i), vb(j + 1), vb(j)], false);
            j += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_count_follows_circumference_and_clamps() {
        let p = MeshParams::default();
        assert_eq!(ring_vertex_count(1.0, std::f32::consts::TAU / 12.0, &p), 12);
        assert_eq!(ring_vertex_count(1e-4, 0.1, &p), p.min_ring_vertices);
        assert_eq!(ring_vertex_count(10.0, 0.01, &p), p.max_ring_vertices);
    }

    #[test]
    fn zipper_closes_both_rings() {
        for (ma, mb, oa, ob) in [(6, 6, 0.0, 0.5), (7, 12, 0.5, 0.0), (32, 6, 0.0, 0.5), (5, 5, 0.0, 0.0)] {
            let mut tris = Vec::new();
            zipper(0, ma, oa, 100, mb, ob, |t, _| tris.push(t));
            assert_eq!(tris.len() as u32, ma + mb);
            // Every ring edge is used exactly once.
            for i in 0..ma {
                let e = [i, (i + 1) % ma];
                assert_eq!(tris.iter().filter(|t| t[0] == e[0] && t[1] == e[1]).count(), 1, "A edge {i}");
            }
            for j in 0..mb {
                let e = [100 + (j + 1) % mb, 100 + j];
                assert_eq!(tris.iter().filter(|t| t[1] == e[0] && t[2] == e[1]).count(), 1, "B edge {j}");
            }
        }
    }
}
