//! Branch surface mesh ([P17 §6.1], §7.0.2–7.0.3).
//!
//! [`BranchMesh::build`] turns a tree and its rod rest state into:
//! 1. chains of rod elements (`chains`), one generalized cylinder each;
//! 2. a uniform, closed tessellation of every cylinder (`tessellate`);
//! 3. one surface element per triangle with A0, H0, M0 (`surface_elements`);
//! 4. symmetric triangle adjacency plus child→parent links (`adjacency`) and
//!    finite-volume Laplacian weights on it (`laplacian`);
//! 5. linear-blend-skinning data per vertex and leaf attachments (`skinning`).

pub(crate) mod adjacency;
pub(crate) mod chains;
pub(crate) mod char_deformation;
pub(crate) mod laplacian;
pub(crate) mod skinning;
pub(crate) mod surface_elements;
pub(crate) mod tessellate;

use glam::Vec3;

pub use adjacency::Adjacency;
pub use chains::{Chains, NO_CHAIN};
pub use char_deformation::{char_offsets, deform, SunkPositions, VertexTriangles};
pub use laplacian::Laplacian;
pub use skinning::{LeafAttachments, Skinning};
pub use surface_elements::{ElementKind, SurfaceElements};
pub use tessellate::{edge_length_for_vertex_count, target_edge_length};

use crate::params::{MeshParams, ParamError};
use crate::rod::RodRestState;
use crate::tree::TreeGraph;
use surface_elements::{initial_mass, lateral_depth, triangle_geometry, CAP_DEPTH_FRACTION};
use tessellate::{layout_chain, ring_spacing, zipper, Ring};

/// Why a mesh could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A mesh parameter is out of range.
    #[error("mesh parameters: {0}")]
    Params(#[from] ParamError),
    /// The rod rest state was built from another tree.
    #[error("rod rest state has {rest} particles but the tree has {tree} nodes")]
    RestStateMismatch { rest: usize, tree: usize },
    /// The wood density is not a finite positive number.
    #[error("wood density must be finite and > 0 kg/m^3, got {0}")]
    BadDensity(f32),
    /// The tree has more nodes than [`MAX_NODES`].
    #[error("the tree has {nodes} nodes, more than the {limit} node limit for simulation (resample the skeleton more coarsely)")]
    TooManyNodes { nodes: usize, limit: usize },
    /// The edge length would make an unreasonably large mesh.
    #[error("edge length {edge_length} m would give up to {estimate} vertices (limit {limit}); use a larger mesh.target_edge_length")]
    TooLarge { edge_length: f32, estimate: u64, limit: u64 },
}

/// Most nodes (particles) a simulated tree may have: about 9× the largest tree
/// of [P17 Table 1] (22.8k particles). A 10⁶-node chain took minutes and
/// ≈ 3.5 GB to mesh; importers still read such files (`tree convert` works).
pub const MAX_NODES: usize = 200_000;

/// Most vertices a build may make (about 10 GB of mesh data).
pub const MAX_VERTICES: u64 = 100_000_000;

/// Cheap upper bound of the vertex count for edge length `e`, without laying out rings.
fn vertex_bound(graph: &TreeGraph, e: f32, params: &MeshParams) -> u64 {
    let h_min = 0.866_025_4 * e as f64;
    let rings: f64 = (1..graph.len())
        .map(|i| {
            let p = graph.parent(i).unwrap_or(0);
            graph.node(i).position.distance(graph.node(p).position) as f64 / h_min + 2.0
        })
        .sum();
    (rings * params.max_ring_vertices as f64).min(u64::MAX as f64 / 2.0) as u64
}

/// Where one cylinder's vertices and triangles lie in the mesh arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cylinder {
    /// First vertex.
    pub first_vertex: u32,
    /// Number of vertices (ring vertices plus the two cap centres).
    pub vertex_count: u32,
    /// First triangle.
    pub first_triangle: u32,
    /// Number of triangles (caps and lateral).
    pub triangle_count: u32,
    /// Number of rings.
    pub ring_count: u32,
}

/// The branch surface mesh of one tree.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchMesh {
    /// Target edge length e the mesh was built with, m.
    pub edge_length: f32,
    /// Triangles (vertex indices), outward (counter-clockwise) winding.
    pub triangles: Vec<[u32; 3]>,
    /// The chains of rod elements.
    pub chains: Chains,
    /// One cylinder per chain, same order.
    pub cylinders: Vec<Cylinder>,
    /// One surface element per triangle.
    pub elements: SurfaceElements,
    /// Triangle adjacency with conductances.
    pub adjacency: Adjacency,
    /// Laplacian weights on the adjacency.
    pub laplacian: Laplacian,
    /// Per-vertex skinning data (rest positions, normals, particles, weights).
    pub skin: Skinning,
    /// Leaves bound to particles.
    pub leaves: LeafAttachments,
}

/// Per-triangle bookkeeping during the build.
struct TriInfo {
    chain: u32,
    /// Band index within the chain (cap triangles: the band they close).
    band: u32,
    kind: ElementKind,
    /// True for lateral triangles of band 0 with an edge on the first ring.
    first_ring_edge: bool,
    /// Arc length of the triangle along the chain, m.
    s: f32,
}

impl BranchMesh {
    /// Builds the mesh of `graph` at rest. `rest` must come from the same graph.
    /// `wood_density` ρ (kg m⁻³) sets M0 = A0·H0·ρ/2.
    pub fn build(
        graph: &TreeGraph,
        rest: &RodRestState,
        params: &MeshParams,
        wood_density: f32,
    ) -> Result<BranchMesh, MeshError> {
        params.validate()?;
        if rest.particle_count() != graph.len() {
            return Err(MeshError::RestStateMismatch { rest: rest.particle_count(), tree: graph.len() });
        }
        if !(wood_density.is_finite() && wood_density > 0.0) {
            return Err(MeshError::BadDensity(wood_density));
        }
        if params.target_edge_length > 0.0 {
            let estimate = vertex_bound(graph, params.target_edge_length, params);
            if estimate > MAX_VERTICES {
                return Err(MeshError::TooLarge {
                    edge_length: params.target_edge_length,
                    estimate,
                    limit: MAX_VERTICES,
                });
            }
        }
        let chains = Chains::build(graph);
        let e = target_edge_length(graph, &chains, params);

        let mut skin = Skinning::default();
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        let mut info: Vec<TriInfo> = Vec::new();
        let mut cylinders = Vec::with_capacity(chains.len());
        // Arc length of every chain node (aligned with chains.nodes).
        let mut node_s = vec![0f32; chains.nodes.len()];
        // Per chain: ring arc lengths and first triangle of each band (global arrays).
        let mut chain_ring_start = Vec::with_capacity(chains.len() + 1);
        let mut ring_s: Vec<f32> = Vec::new();
        let mut band_first_tri: Vec<u32> = Vec::new();
        let mut rings: Vec<Ring> = Vec::new();
        let mut ring_first: Vec<u32> = Vec::new();

        for c in 0..chains.len() {
            let nodes = chains.chain(c);
            let base = chains.start[c] as usize;
            for k in 1..nodes.len() {
                let d = graph.node(nodes[k] as usize).position.distance(graph.node(nodes[k - 1] as usize).position);
                node_s[base + k] = node_s[base + k - 1] + d;
            }
            layout_chain(graph, nodes, c > 0, e, params, &mut rings);
            chain_ring_start.push(ring_s.len() as u32);
            let first_vertex = skin.len() as u32;
            let first_triangle = triangles.len() as u32;
            ring_first.clear();
            for (k, ring) in rings.iter().enumerate() {
                ring_first.push(skin.len() as u32);
                ring_s.push(ring.s);
                let q = rest.rest_q[ring.element as usize];
                let (d1, d2, d3) = (q * Vec3::X, q * Vec3::Y, q * Vec3::Z);
                let off = 0.5 * (k % 2) as f32;
                let pair = [rest.elem_a[ring.element as usize], rest.elem_b[ring.element as usize]];
                for j in 0..ring.m {
                    let phi = std::f32::consts::TAU * (j as f32 + off) / ring.m as f32;
                    let dir = phi.cos() * d1 + phi.sin() * d2;
                    push_vertex(
                        &mut skin,
                        ring.centre + ring.radius * dir,
                        (dir - ring.taper * d3).normalize(),
                        ring.centre,
                        ring.radius,
                        pair,
                        ring.t,
                        ring.element,
                    );
                }
            }
            // Cap centres: start, then tip.
            let (r0, rl) = (rings[0], rings[rings.len() - 1]);
            let c0 = skin.len() as u32;
            for (ring, sign) in [(r0, -1.0f32), (rl, 1.0)] {
                let q = rest.rest_q[ring.element as usize];
                let pair = [rest.elem_a[ring.element as usize], rest.elem_b[ring.element as usize]];
                push_vertex(&mut skin, ring.centre, sign * (q * Vec3::Z), ring.centre, 0.0, pair, ring.t, ring.element);
            }
            let c1 = c0 + 1;
            let bands = rings.len() - 1;
            // Start cap (normal −d3).
            let (a0, m0) = (ring_first[0], r0.m);
            for i in 0..m0 {
                triangles.push([c0, a0 + (i + 1) % m0, a0 + i]);
                info.push(TriInfo { chain: c as u32, band: 0, kind: ElementKind::Cap, first_ring_edge: false, s: 0.0 });
            }
            // Lateral bands.
            for k in 0..bands {
                band_first_tri.push(triangles.len() as u32);
                let (ra, rb) = (rings[k], rings[k + 1]);
                let s = 0.5 * (ra.s + rb.s);
                let oa = 0.5 * (k % 2) as f32;
                let ob = 0.5 * ((k + 1) % 2) as f32;
                zipper(ring_first[k], ra.m, oa, ring_first[k + 1], rb.m, ob, |tri, a_edge| {
                    triangles.push(tri);
                    info.push(TriInfo {
                        chain: c as u32,
                        band: k as u32,
                        kind: ElementKind::Lateral,
                        first_ring_edge: k == 0 && a_edge,
                        s,
                    });
                });
            }
            band_first_tri.push(triangles.len() as u32);
            // Tip cap (normal +d3).
            let (al, ml) = (ring_first[bands], rl.m);
            for i in 0..ml {
                triangles.push([c1, al + i, al + (i + 1) % ml]);
                info.push(TriInfo {
                    chain: c as u32,
                    band: (bands - 1) as u32,
                    kind: ElementKind::Cap,
                    first_ring_edge: false,
                    s: rl.s,
                });
            }
            cylinders.push(Cylinder {
                first_vertex,
                vertex_count: skin.len() as u32 - first_vertex,
                first_triangle,
                triangle_count: triangles.len() as u32 - first_triangle,
                ring_count: rings.len() as u32,
            });
        }
        chain_ring_start.push(ring_s.len() as u32);

        let elements = surface_elements(graph, &chains, &node_s, &skin, &triangles, &info, wood_density);
        let adjacency = build_adjacency(
            graph,
            &chains,
            &node_s,
            &chain_ring_start,
            &ring_s,
            &band_first_tri,
            &skin,
            &triangles,
            &info,
            &elements,
            e,
            params,
        );
        let laplacian = Laplacian::new(&adjacency, &elements.area);
        let leaves = attach_leaves(graph);
        Ok(BranchMesh { edge_length: e, triangles, chains, cylinders, elements, adjacency, laplacian, skin, leaves })
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.skin.len()
    }

    /// Number of triangles (= surface elements).
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// out_i ≈ (∇²f)_i on the per-triangle field `field` (see `laplacian`).
    pub fn apply_laplacian(&self, field: &[f32], out: &mut [f32]) {
        self.laplacian.apply(field, out);
    }

    /// Enclosed volume of the whole mesh by the divergence theorem, m³ (overlaps of
    /// cylinders counted twice).
    pub fn enclosed_volume(&self) -> f64 {
        self.triangles.iter().map(|t| signed_volume(&self.skin.rest_position, t)).sum()
    }
}

/// Signed volume of the tetrahedron (0, a, b, c), m³ — one term of the divergence theorem.
pub fn signed_volume(p: &[Vec3], t: &[u32; 3]) -> f64 {
    let (a, b, c) = (p[t[0] as usize].as_dvec3(), p[t[1] as usize].as_dvec3(), p[t[2] as usize].as_dvec3());
    a.dot(b.cross(c)) / 6.0
}

#[allow(clippy::too_many_arguments)]
fn push_vertex(s: &mut Skinning, p: Vec3, n: Vec3, axis: Vec3, depth: f32, pair: [u32; 2], t: f32, element: u32) {
    s.rest_position.push(p);
    s.rest_normal.push(n);
    s.axis_point.push(axis);
    s.rest_depth.push(depth);
    s.particle.push(pair);
    s.weight.push(skinning::element_weights(t));
    s.element.push(element);
}

/// Element (child node − 1) and parameter t at arc length `s` on a chain.
fn element_at(nodes: &[u32], node_s: &[f32], s: f32) -> (u32, f32) {
    let k = node_s.partition_point(|&x| x <= s).clamp(1, nodes.len() - 1);
    let (s0, s1) = (node_s[k - 1], node_s[k]);
    let t = if s1 > s0 { ((s - s0) / (s1 - s0)).clamp(0.0, 1.0) } else { 0.0 };
    (nodes[k] - 1, t)
}

fn surface_elements(
    graph: &TreeGraph,
    chains: &Chains,
    node_s: &[f32],
    skin: &Skinning,
    triangles: &[[u32; 3]],
    info: &[TriInfo],
    rho: f32,
) -> SurfaceElements {
    let n = triangles.len();
    let mut el = SurfaceElements {
        centre: Vec::with_capacity(n),
        normal: Vec::with_capacity(n),
        area: Vec::with_capacity(n),
        depth: Vec::with_capacity(n),
        mass: Vec::with_capacity(n),
        element: Vec::with_capacity(n),
        particle: Vec::with_capacity(n),
        chain: Vec::with_capacity(n),
        kind: Vec::with_capacity(n),
    };
    let p = &skin.rest_position;
    for (tri, inf) in triangles.iter().zip(info) {
        let [a, b, c] = tri.map(|v| v as usize);
        let (area, normal, centre) = triangle_geometry(p[a], p[b], p[c]);
        let axis = (skin.axis_point[a] + skin.axis_point[b] + skin.axis_point[c]) / 3.0;
        let depth = match inf.kind {
            ElementKind::Lateral => lateral_depth(centre, axis, normal).max(0.0),
            ElementKind::Cap => CAP_DEPTH_FRACTION * skin.rest_depth[a].max(skin.rest_depth[b]).max(skin.rest_depth[c]),
        };
        let cn = chains.chain(inf.chain as usize);
        let cs = &node_s[chains.start[inf.chain as usize] as usize..chains.start[inf.chain as usize + 1] as usize];
        let (element, t) = element_at(cn, cs, inf.s);
        let particle = if t < 0.5 { graph.parent(element as usize + 1).unwrap_or(0) as u32 } else { element + 1 };
        el.centre.push(centre);
        el.normal.push(normal);
        el.area.push(area);
        el.depth.push(depth);
        el.element.push(element);
        el.particle.push(particle);
        el.chain.push(inf.chain);
        el.kind.push(inf.kind);
    }
    // Take each cap's nominal volume off the lateral band it closes (module docs of
    // `surface_elements`). Triangles of one chain are contiguous: caps, bands, cap.
    let mut i = 0;
    while i < n {
        let chain = info[i].chain;
        let mut j = i;
        while j < n && info[j].chain == chain {
            j += 1;
        }
        let caps: Vec<(u32, f64)> = {
            let mut v: Vec<(u32, f64)> = Vec::new();
            let mut k = i;
            while k < j {
                if info[k].kind == ElementKind::Cap {
                    let band = info[k].band;
                    let mut vol = 0.0;
                    while k < j && info[k].kind == ElementKind::Cap && info[k].band == band {
                        vol += 0.5 * el.area[k] as f64 * el.depth[k] as f64;
                        k += 1;
                    }
                    v.push((band, vol));
                } else {
                    k += 1;
                }
            }
            v
        };
        for (band, v_cap) in caps {
            let sel = (i..j).filter(|&k| info[k].kind == ElementKind::Lateral && info[k].band == band);
            let v_band: f64 = sel.clone().map(|k| 0.5 * el.area[k] as f64 * el.depth[k] as f64).sum();
            if v_band > 0.0 {
                let f = (1.0 - v_cap / v_band).max(0.5) as f32;
                for k in sel {
                    el.depth[k] *= f;
                }
            }
        }
        i = j;
    }
    el.mass = el.area.iter().zip(&el.depth).map(|(&a, &h)| initial_mass(a, h, rho)).collect();
    el
}

#[allow(clippy::too_many_arguments)]
fn build_adjacency(
    graph: &TreeGraph,
    chains: &Chains,
    node_s: &[f32],
    chain_ring_start: &[u32],
    ring_s: &[f32],
    band_first_tri: &[u32],
    skin: &Skinning,
    triangles: &[[u32; 3]],
    info: &[TriInfo],
    el: &SurfaceElements,
    e: f32,
    params: &MeshParams,
) -> Adjacency {
    let p = &skin.rest_position;
    let (shared, open) = adjacency::shared_edges(triangles);
    let mut pairs: Vec<(u32, u32, f32)> = shared
        .iter()
        .map(|&(t1, t2, a, b)| {
            let opp = |t: u32| {
                let tri = triangles[t as usize];
                tri.into_iter().find(|&v| v != a && v != b).unwrap_or(tri[0])
            };
            let cd = el.centre[t1 as usize].distance(el.centre[t2 as usize]);
            let g =
                laplacian::edge_conductance(p[a as usize], p[b as usize], p[opp(t1) as usize], p[opp(t2) as usize], cd);
            (t1, t2, g)
        })
        .collect();
    // Child → parent links. Band index b of chain c is global band `chain_ring_start[c] − c + b`
    // (a chain with R rings has R − 1 bands; band_first_tri has one extra end entry per chain).
    let mut links = Vec::new();
    for c in 1..chains.len() {
        let parent = chains.parent_chain[c] as usize;
        let b = chains.chain(c)[0] as usize;
        let s_b = node_s[chains.start[parent] as usize + chains.home_index[b] as usize];
        let r_b = graph.node(b).radius;
        let w = 2.0 * r_b + 2.0 * ring_spacing(r_b, e, params);
        let (rs, re) = (chain_ring_start[parent] as usize, chain_ring_start[parent + 1] as usize);
        let rings = &ring_s[rs..re];
        let band_base = rs; // chain `parent` has its bands at band_first_tri[rs..re] (re − rs − 1 bands + end)
        let lo = rings.partition_point(|&s| s < s_b - w).saturating_sub(1).min(rings.len() - 2);
        let hi = rings.partition_point(|&s| s <= s_b + w).min(rings.len() - 1).max(lo + 1);
        let (t_lo, t_hi) = (band_first_tri[band_base + lo] as usize, band_first_tri[band_base + hi] as usize);
        let (cs, ce) = chain_tri_range(info, c);
        for t in cs..ce {
            if !info[t].first_ring_edge {
                continue;
            }
            let ct = el.centre[t];
            let mut best = (f32::INFINITY, u32::MAX);
            for (u, cu) in el.centre[t_lo..t_hi].iter().enumerate() {
                let d = ct.distance_squared(*cu);
                if d < best.0 {
                    best = (d, (t_lo + u) as u32);
                }
            }
            if best.1 == u32::MAX {
                continue;
            }
            let tri = triangles[t];
            let l = p[tri[0] as usize].distance(p[tri[1] as usize]);
            let d = best.0.sqrt().max(0.25 * l);
            pairs.push((t as u32, best.1, l / d));
            links.push([t as u32, best.1]);
        }
    }
    Adjacency::from_pairs(triangles.len(), &pairs, links, open)
}

/// Triangle range of chain `c` (triangles of a chain are contiguous and chains in order).
fn chain_tri_range(info: &[TriInfo], c: usize) -> (usize, usize) {
    let c = c as u32;
    let s = info.partition_point(|i| i.chain < c);
    let e = info.partition_point(|i| i.chain <= c);
    (s, e)
}

fn attach_leaves(graph: &TreeGraph) -> LeafAttachments {
    let mut out = LeafAttachments::default();
    for leaf in graph.leaves() {
        let n = leaf.node as usize;
        let element = if n > 0 { n as u32 - 1 } else { graph.children(0)[0] - 1 };
        out.particle.push(leaf.node);
        out.element.push(element);
        out.rest_offset.push(leaf.position - graph.node(n).position);
        out.rest_normal.push(leaf.normal);
        out.area.push(leaf.area);
    }
    out
}
