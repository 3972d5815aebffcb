//! What the renderer uploads each frame, gathered on the CPU from a
//! [`World`]: branch-mesh vertices with their combustion state and the
//! renderer's own glow and browning memories, leaf instances, spark instances.
//! Buffers are resized only when the world's layout (vertex, triangle or leaf
//! counts) changes.

use glam::Vec3;
use treefire::world::World;

use crate::glow::{step_glow, GlowParams};
use crate::passes::leaves::LeafInstance;
use crate::passes::mesh::MeshVertex;
use crate::passes::sparks::SparkInstance;
use crate::sparks::Sparks;

/// Char thickness that reads as fully black, m.
// [P17] darkens "proportional to the thickness of the char layer" without a
// scale. Charcoal absorbs visible light within micrometres, so a pyrolysed
// surface is black once a few tens of µm have charred. The simulated char layer
// of the default scene is 2–65 µm at 15 s (it grows slower than real wood's
// ~0.6–1 mm/min, see docs/architecture.md, "Renderer look"), so a 2 mm
// scale left every burnt branch bark-brown; 30 µm makes it black.
pub const CHAR_BLACK_THICKNESS: f32 = 30.0e-6;
/// Spark sprite radius, m.
const SPARK_RADIUS: f32 = 0.01;

/// Per-frame CPU copies of everything drawn, plus the renderer-side state
/// ([P17 §7.0.3] glow per vertex, leaf browning per leaf).
#[derive(Debug, Default)]
pub struct SceneData {
    /// (vertices, triangles, leaves) per tree of the last layout.
    layout: Vec<(usize, usize, usize)>,
    /// Branch-mesh vertices of all trees, concatenated.
    pub vertices: Vec<MeshVertex>,
    /// Triangle indices into `vertices`.
    pub indices: Vec<u32>,
    /// Leaf instances of all trees.
    pub leaves: Vec<LeafInstance>,
    /// Spark instances.
    pub sparks: Vec<SparkInstance>,
    /// Ember temperature per vertex, °C ([`crate::glow`]; −∞ until the first fill).
    glow: Vec<f32>,
    /// Browning per leaf, 0…1 (only grows).
    brown: Vec<f32>,
    normal_acc: Vec<Vec3>,
    state_acc: Vec<[f32; 4]>,
}

impl SceneData {
    /// Matches the buffers to the world's layout; true when it changed
    /// (indices rebuilt, glow and browning reset).
    pub fn sync_layout(&mut self, world: &World) -> bool {
        let same = self.layout.len() == world.trees.len()
            && self
                .layout
                .iter()
                .zip(&world.trees)
                .all(|(l, t)| *l == (t.vertices.len(), t.model.mesh.triangles.len(), t.leaf_positions.len()));
        if same {
            return false;
        }
        self.layout.clear();
        self.indices.clear();
        let mut base = 0u32;
        for t in &world.trees {
            self.layout.push((t.vertices.len(), t.model.mesh.triangles.len(), t.leaf_positions.len()));
            for tri in &t.model.mesh.triangles {
                self.indices.extend(tri.iter().map(|&i| i + base));
            }
            base += t.vertices.len() as u32;
        }
        let nv = base as usize;
        let nl: usize = world.trees.iter().map(|t| t.leaf_positions.len()).sum();
        self.vertices.clear();
        self.vertices.resize(nv, MeshVertex::default());
        self.glow.clear();
        self.glow.resize(nv, f32::NEG_INFINITY);
        self.normal_acc.clear();
        self.normal_acc.resize(nv, Vec3::ZERO);
        self.state_acc.clear();
        self.state_acc.resize(nv, [0.0; 4]);
        self.leaves.clear();
        self.leaves.resize(nl, LeafInstance::default());
        self.brown.clear();
        self.brown.resize(nl, 0.0);
        true
    }

    /// Fills the vertex and leaf arrays from the world and advances glow and browning by `dt`.
    pub fn fill(&mut self, world: &World, dt: f32, glow: &GlowParams) {
        let mut base = 0usize;
        let mut leaf_base = 0usize;
        let ambient = world.fluid.ambient();
        for t in &world.trees {
            let nv = t.vertices.len();
            let acc_n = &mut self.normal_acc[base..base + nv];
            let acc_s = &mut self.state_acc[base..base + nv];
            acc_n.fill(Vec3::ZERO);
            acc_s.fill([0.0; 4]);
            let s = &t.surface;
            for (e, tri) in t.model.mesh.triangles.iter().enumerate() {
                let [a, b, c] = tri.map(|i| i as usize);
                let (pa, pb, pc) = (t.vertices[a], t.vertices[b], t.vertices[c]);
                // Area-weighted face normal.
                let n = (pb - pa).cross(pc - pa);
                let burnt = if s.m0[e] > 0.0 { 1.0 - s.m[e] / s.m0[e] } else { 0.0 };
                let st = [s.h_c[e], s.t_s[e], burnt, 1.0];
                for v in [a, b, c] {
                    acc_n[v] += n;
                    for k in 0..4 {
                        acc_s[v][k] += st[k];
                    }
                }
            }
            for v in 0..nv {
                let [h_c, t_s, burnt, w] = acc_s[v];
                let inv = if w > 0.0 { 1.0 / w } else { 0.0 };
                let (h_c, t_s, burnt) = (h_c * inv, t_s * inv, burnt * inv);
                let g = &mut self.glow[base + v];
                *g = step_glow(*g, t_s, ambient, dt, glow);
                let n = acc_n[v].normalize_or(t.model.mesh.skin.rest_normal.get(v).copied().unwrap_or(Vec3::Y));
                let charred = (h_c / CHAR_BLACK_THICKNESS).clamp(0.0, 1.0).max(burnt.clamp(0.0, 1.0));
                self.vertices[base + v] = MeshVertex {
                    position: t.vertices[v].to_array(),
                    normal: n.to_array(),
                    state: [charred, *g, finite(t_s), finite(burnt).clamp(0.0, 1.0)],
                };
            }
            base += nv;

            let l = &t.leaves;
            let w0 = t.params.moisture;
            let att = &t.model.mesh.leaves;
            for (i, p) in t.leaf_positions.iter().enumerate() {
                let dry = if w0 > 0.0 { 1.0 - l.w[i] / w0 } else { 0.0 };
                let scorch = ((l.t_s[i] - 60.0) / 200.0).clamp(0.0, 1.0);
                let b = &mut self.brown[leaf_base + i];
                *b = b.max(dry.max(scorch).clamp(0.0, 1.0));
                let burnt = if l.m0[i] > 0.0 { 1.0 - l.m[i] / l.m0[i] } else { 0.0 };
                let normal = att.rest_normal.get(i).copied().unwrap_or(Vec3::Y);
                self.leaves[leaf_base + i] = LeafInstance {
                    position_size: [p.x, p.y, p.z, 0.5 * l.area[i].max(0.0).sqrt()],
                    normal_seed: [normal.x, normal.y, normal.z, unit_hash(leaf_base + i)],
                    state: [*b, finite(burnt).clamp(0.0, 1.0), l.flame[i].clamp(0.0, 1.0), finite(l.t_s[i])],
                };
            }
            leaf_base += t.leaf_positions.len();
        }
    }

    /// Fills the spark instances from the live sparks.
    pub fn fill_sparks(&mut self, sparks: &Sparks) {
        self.sparks.clear();
        for s in &sparks.live {
            let life = (s.life / s.life0.max(1e-3)).clamp(0.0, 1.0);
            let p = s.position;
            self.sparks.push(SparkInstance {
                position_size: [p.x, p.y, p.z, SPARK_RADIUS * (0.5 + 0.5 * life)],
                heat: [700.0 + 500.0 * life, 1.0, 0.0, 0.0],
            });
        }
    }
}

fn finite(x: f32) -> f32 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// A fixed pseudo-random number in [0, 1) for index `i`.
fn unit_hash(i: usize) -> f32 {
    let mut x = (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    x ^= x >> 31;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 29;
    (x >> 40) as f32 / (1u64 << 24) as f32
}
