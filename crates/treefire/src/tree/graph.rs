//! The skeletal tree graph G = {N, H} of [P17 §4]: nodes with a position and a
//! radius, edges parent → child, one root.
//!
//! A [`TreeGraph`] is always valid: it can only be made through
//! [`TreeGraph::from_parents`], which checks the input (one root, acyclic,
//! connected, finite, radius > 0), merges coincident nodes so that no edge has
//! zero length, and stores the nodes in breadth-first order from the root, so
//! that every parent index is smaller than its children's.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Two nodes closer than this (m) are merged into one.
pub const MERGE_DISTANCE: f32 = 1e-6;

/// Largest coordinate magnitude a node or leaf may have, m (100 km). Beyond it,
/// single precision has under 1 cm resolution and squared distances between far
/// nodes overflow f32 (a node at 2e31 m made the tessellation loop forever, see
/// `tests/import_far_coordinates_hang.rs`). Georeferenced scans must be recentred.
pub const MAX_COORDINATE: f32 = 1e5;

/// Shortest edge [`TreeGraph::merged_short_edges`] keeps, whatever the radius, m.
pub const MIN_SEGMENT_LENGTH: f32 = 0.002;

/// Largest branch radius, m (the thickest trunks are ≈ 6 m in radius).
pub const MAX_RADIUS: f32 = 100.0;

/// Largest leaf blade area, m².
pub const MAX_LEAF_AREA: f32 = 100.0;

/// A node of the skeletal graph.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TreeNode {
    /// Position in metres, +Y up.
    pub position: Vec3,
    /// Branch radius at this node, metres (> 0).
    pub radius: f32,
}

/// A leaf attached to a node ([P17 §6.3.3], §7.0.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Leaf {
    /// Index of the node (particle) the leaf hangs on.
    pub node: u32,
    /// Centre of the leaf blade, metres.
    pub position: Vec3,
    /// Unit normal of the blade.
    pub normal: Vec3,
    /// Blade area, m² (> 0).
    pub area: f32,
}

/// Why a set of nodes and parents is not a valid tree. Node ids are indices
/// into the input as given (before merging and reordering).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// The input has no nodes.
    #[error("the tree has no nodes")]
    Empty,
    /// A position coordinate is NaN or infinite.
    #[error("node {node}: position is not finite ({position:?})")]
    NonFinitePosition { node: usize, position: [f32; 3] },
    /// A coordinate is farther than [`MAX_COORDINATE`] from the origin.
    #[error(
        "node {node}: position {position:?} m is more than {} m from the origin (recentre the model)",
        MAX_COORDINATE
    )]
    TooFar { node: usize, position: [f32; 3] },
    /// A radius is not finite, not positive or larger than [`MAX_RADIUS`].
    #[error("node {node}: radius must be a finite number in (0, {}] m, got {radius}", MAX_RADIUS)]
    BadRadius { node: usize, radius: f32 },
    /// A parent index points outside the node list.
    #[error("node {node}: parent {parent} does not exist")]
    MissingParent { node: usize, parent: usize },
    /// A node names itself as its parent.
    #[error("node {node} is its own parent")]
    SelfParent { node: usize },
    /// No node without a parent.
    #[error("no root: every node has a parent (the parent links form a cycle)")]
    NoRoot,
    /// More than one node without a parent.
    #[error("more than one root: nodes {first} and {second} have no parent")]
    MultipleRoots { first: usize, second: usize },
    /// A node is not reachable from the root: it lies on a cycle.
    #[error("node {node} is on a parent cycle and not connected to the root")]
    Cycle { node: usize },
    /// A leaf refers to a node that does not exist.
    #[error("leaf {leaf}: node {node} does not exist")]
    LeafNode { leaf: usize, node: usize },
    /// A leaf value is not finite or its area not positive.
    #[error(
        "leaf {leaf}: position, normal and area must be finite, |position| <= {} m, area in (0, {}] m^2",
        MAX_COORDINATE,
        MAX_LEAF_AREA
    )]
    BadLeaf { leaf: usize },
    /// After merging coincident nodes only the root is left.
    #[error("the tree has no edge of non-zero length")]
    Degenerate,
}

impl GraphError {
    /// The input node the error is about, if any (importers map it to a line).
    pub fn node(&self) -> Option<usize> {
        match *self {
            GraphError::NonFinitePosition { node, .. }
            | GraphError::TooFar { node, .. }
            | GraphError::BadRadius { node, .. }
            | GraphError::MissingParent { node, .. }
            | GraphError::SelfParent { node }
            | GraphError::Cycle { node } => Some(node),
            GraphError::MultipleRoots { second, .. } => Some(second),
            _ => None,
        }
    }
}

/// A valid skeletal tree: nodes in breadth-first order, `parent[i] < i` for
/// every node but the root (index 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "RawTree", try_from = "RawTree")]
pub struct TreeGraph {
    nodes: Vec<TreeNode>,
    /// Parent of each node; `u32::MAX` for the root.
    parent: Vec<u32>,
    /// Children of node i: `child_list[child_start[i]..child_start[i + 1]]`.
    child_start: Vec<u32>,
    child_list: Vec<u32>,
    leaves: Vec<Leaf>,
    /// Input index of each stored node (the first one, for merged nodes).
    source_index: Vec<u32>,
}

/// Unvalidated input for [`TreeGraph::from_parents`] (also the serde form).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RawTree {
    /// Nodes in any order.
    pub nodes: Vec<TreeNode>,
    /// Parent index per node, `None` for the root.
    pub parents: Vec<Option<usize>>,
    /// Leaves referring to input node indices.
    #[serde(default)]
    pub leaves: Vec<Leaf>,
}

impl From<TreeGraph> for RawTree {
    fn from(g: TreeGraph) -> Self {
        RawTree { parents: (0..g.len()).map(|i| g.parent(i)).collect(), nodes: g.nodes, leaves: g.leaves }
    }
}

impl TryFrom<RawTree> for TreeGraph {
    type Error = GraphError;
    fn try_from(raw: RawTree) -> Result<Self, GraphError> {
        TreeGraph::from_parents(raw).map(|b| b.graph)
    }
}

/// A graph built from input, with what had to be repaired on the way.
#[derive(Debug, Clone)]
pub struct BuiltTree {
    /// The valid tree.
    pub graph: TreeGraph,
    /// Human-readable notes about repairs (merged nodes, …).
    pub warnings: Vec<String>,
}

impl TreeGraph {
    /// Validates `raw` and builds the tree: checks values, finds the single
    /// root, rejects cycles and disconnected nodes, merges nodes closer than
    /// `MERGE_DISTANCE` to their parent (the merged node's children and leaves
    /// move to the parent), and orders nodes breadth-first.
    pub fn from_parents(raw: RawTree) -> Result<BuiltTree, GraphError> {
        let RawTree { nodes, parents, leaves } = raw;
        let n = nodes.len();
        if n == 0 {
            return Err(GraphError::Empty);
        }
        assert_eq!(parents.len(), n, "RawTree: one parent entry per node");
        check_nodes(&nodes)?;
        let root = find_root(&parents)?;
        check_leaves(&leaves, n)?;
        let (count, kids) = children_csr(&parents);
        let order = breadth_first(&nodes, root, &count, &kids);
        if order.visited < n {
            let node = order.rep.iter().position(|&r| r == NONE).unwrap_or(0);
            return Err(GraphError::Cycle { node });
        }
        if order.nodes.len() < 2 {
            return Err(GraphError::Degenerate);
        }
        let mut warnings = Vec::new();
        let merged = order.merged;
        if merged > 0 {
            warnings.push(format!("merged {merged} node(s) coincident with their parent (zero-length edges)"));
        }
        let rep = order.rep;
        let leaves = leaves.into_iter().map(|l| Leaf { node: rep[l.node as usize], ..l }).collect();
        let graph = Self::assemble(order.nodes, order.parent, leaves, order.source_index);
        Ok(BuiltTree { graph, warnings })
    }

    fn assemble(nodes: Vec<TreeNode>, parent: Vec<u32>, leaves: Vec<Leaf>, source_index: Vec<u32>) -> Self {
        let n = nodes.len();
        let mut child_start = vec![0u32; n + 1];
        for &p in &parent[1..] {
            child_start[p as usize + 1] += 1;
        }
        for i in 0..n {
            child_start[i + 1] += child_start[i];
        }
        let mut fill = child_start.clone();
        let mut child_list = vec![0u32; n - 1];
        for (i, &p) in parent.iter().enumerate().skip(1) {
            child_list[fill[p as usize] as usize] = i as u32;
            fill[p as usize] += 1;
        }
        TreeGraph { nodes, parent, child_start, child_list, leaves, source_index }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a valid tree has at least two nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Number of edges (= nodes − 1).
    pub fn edge_count(&self) -> usize {
        self.nodes.len() - 1
    }

    /// All nodes, breadth-first from the root (index 0).
    pub fn nodes(&self) -> &[TreeNode] {
        &self.nodes
    }

    /// Node `i`.
    pub fn node(&self, i: usize) -> &TreeNode {
        &self.nodes[i]
    }

    /// Parent of node `i` (`None` for the root); always `< i`.
    pub fn parent(&self, i: usize) -> Option<usize> {
        let p = self.parent[i];
        (p != u32::MAX).then_some(p as usize)
    }

    /// Children of node `i`.
    pub fn children(&self, i: usize) -> &[u32] {
        &self.child_list[self.child_start[i] as usize..self.child_start[i + 1] as usize]
    }

    /// Leaves.
    pub fn leaves(&self) -> &[Leaf] {
        &self.leaves
    }

    /// Input index of stored node `i` (for error messages and provenance).
    pub fn source_index(&self, i: usize) -> usize {
        self.source_index[i] as usize
    }

    /// Axis-aligned bounds of the node positions (without radii), metres.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.nodes.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), n| {
            (lo.min(n.position), hi.max(n.position))
        })
    }

    /// Bounds including branch radii and leaves, metres.
    pub fn bounds_with_radius(&self) -> (Vec3, Vec3) {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for n in &self.nodes {
            lo = lo.min(n.position - Vec3::splat(n.radius));
            hi = hi.max(n.position + Vec3::splat(n.radius));
        }
        for l in &self.leaves {
            let r = (l.area / std::f32::consts::PI).sqrt();
            lo = lo.min(l.position - Vec3::splat(r));
            hi = hi.max(l.position + Vec3::splat(r));
        }
        (lo, hi)
    }

    /// Height above the root: max Y of any node minus the root's Y, metres.
    pub fn height(&self) -> f32 {
        let y0 = self.nodes[0].position.y;
        self.nodes.iter().map(|n| n.position.y - y0).fold(0.0, f32::max)
    }

    /// Wood volume of the skeleton as truncated cones, m³.
    pub fn wood_volume(&self) -> f64 {
        (1..self.len())
            .map(|i| {
                let p = self.parent[i] as usize;
                let (a, b) = (&self.nodes[p], &self.nodes[i]);
                let h = a.position.distance(b.position) as f64;
                let (r1, r2) = (a.radius as f64, b.radius as f64);
                std::f64::consts::PI * h * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0
            })
            .sum()
    }

    /// Lateral (bark) area of the skeleton as truncated cones, m².
    pub fn lateral_area(&self) -> f64 {
        (1..self.len())
            .map(|i| {
                let p = self.parent[i] as usize;
                let (a, b) = (&self.nodes[p], &self.nodes[i]);
                let h = a.position.distance(b.position) as f64;
                let (r1, r2) = (a.radius as f64, b.radius as f64);
                std::f64::consts::PI * (r1 + r2) * ((r1 - r2).powi(2) + h * h).sqrt()
            })
            .sum()
    }

    /// The tree with every edge shorter than its branch merged into its parent
    /// node: an edge parent → c is merged (c's children and leaves move to the
    /// parent, c's own point is dropped) when it is shorter than
    /// max(r_c, `MIN_SEGMENT_LENGTH`), r_c the radius at c. Walks from the root,
    /// measuring from the node kept, so a run of tiny segments is resampled at
    /// about that spacing. Returns the tree and the number of nodes merged.
    ///
    /// Why: a rod element shorter than its own radius is not a slender rod, and
    /// its strain (a displacement over its length) is dominated by single-precision
    /// rounding of the particle positions (|x|·2⁻²⁴ / l: 2 units of
    /// `RodParams::strain_unit` for a 0.35 mm element at 4 m). Laser-scan models
    /// (TreeQSM split points a few µm from a cylinder end) and digitised files
    /// have many such edges; they broke at rest. Wood volume changes by the
    /// volume of the merged slivers (reported by the importers).
    pub fn merged_short_edges(&self) -> (TreeGraph, usize) {
        let n = self.len();
        let mut rep = vec![0u32; n];
        let mut nodes = Vec::with_capacity(n);
        let mut parent = Vec::with_capacity(n);
        let mut source_index = Vec::with_capacity(n);
        nodes.push(self.nodes[0]);
        parent.push(u32::MAX);
        source_index.push(self.source_index[0]);
        let mut merged = 0;
        for i in 1..n {
            let p = rep[self.parent[i] as usize];
            let nd = self.nodes[i];
            let limit = nd.radius.max(MIN_SEGMENT_LENGTH);
            if nd.position.distance(nodes[p as usize].position) < limit {
                rep[i] = p;
                merged += 1;
            } else {
                rep[i] = nodes.len() as u32;
                nodes.push(nd);
                parent.push(p);
                source_index.push(self.source_index[i]);
            }
        }
        if merged == 0 || nodes.len() < 2 {
            return (self.clone(), 0);
        }
        let leaves = self.leaves.iter().map(|l| Leaf { node: rep[l.node as usize], ..*l }).collect();
        // Parents still precede children (kept nodes are appended in the old
        // breadth-first order), but the order is no longer breadth-first: rebuild.
        let raw = RawTree {
            nodes: nodes.clone(),
            parents: parent.iter().map(|&p| (p != u32::MAX).then_some(p as usize)).collect(),
            leaves,
        };
        match TreeGraph::from_parents(raw) {
            Ok(b) => {
                let mut g = b.graph;
                g.source_index = g.source_index.iter().map(|&s| source_index[s as usize]).collect();
                (g, merged)
            }
            Err(_) => (self.clone(), 0),
        }
    }

    /// The same tree scaled by `scale`, rotated by `rotation` about the root
    /// and moved so that the root lands on `root_at`. Radii and leaf areas scale too.
    pub fn transformed(&self, root_at: Vec3, rotation: glam::Quat, scale: f32) -> TreeGraph {
        let o = self.nodes[0].position;
        let map = |p: Vec3| root_at + rotation * ((p - o) * scale);
        let mut g = self.clone();
        for n in &mut g.nodes {
            n.position = map(n.position);
            n.radius *= scale;
        }
        for l in &mut g.leaves {
            l.position = map(l.position);
            l.normal = (rotation * l.normal).normalize_or(Vec3::Y);
            l.area *= scale * scale;
        }
        g
    }
}

/// No stored node: the parent of the root and the `rep` of an unvisited node.
const NONE: u32 = u32::MAX;

/// [`TreeGraph::from_parents`]'s check of the nodes' positions and radii.
fn check_nodes(nodes: &[TreeNode]) -> Result<(), GraphError> {
    for (i, nd) in nodes.iter().enumerate() {
        if !nd.position.is_finite() {
            return Err(GraphError::NonFinitePosition { node: i, position: nd.position.to_array() });
        }
        if nd.position.abs().max_element() > MAX_COORDINATE {
            return Err(GraphError::TooFar { node: i, position: nd.position.to_array() });
        }
        if !(nd.radius.is_finite() && nd.radius > 0.0 && nd.radius <= MAX_RADIUS) {
            return Err(GraphError::BadRadius { node: i, radius: nd.radius });
        }
    }
    Ok(())
}

/// The single root of `parents` (the one node without a parent), after
/// checking that every parent index names another existing node.
fn find_root(parents: &[Option<usize>]) -> Result<usize, GraphError> {
    let n = parents.len();
    let mut root = None;
    for (i, p) in parents.iter().enumerate() {
        match *p {
            None => match root {
                None => root = Some(i),
                Some(first) => return Err(GraphError::MultipleRoots { first, second: i }),
            },
            Some(p) if p == i => return Err(GraphError::SelfParent { node: i }),
            Some(p) if p >= n => return Err(GraphError::MissingParent { node: i, parent: p }),
            Some(_) => {}
        }
    }
    root.ok_or(GraphError::NoRoot)
}

/// [`TreeGraph::from_parents`]'s check of the leaves (node index, finite
/// values, position range, area).
fn check_leaves(leaves: &[Leaf], n: usize) -> Result<(), GraphError> {
    for (l, leaf) in leaves.iter().enumerate() {
        if leaf.node as usize >= n {
            return Err(GraphError::LeafNode { leaf: l, node: leaf.node as usize });
        }
        let finite = leaf.position.is_finite() && leaf.normal.is_finite() && leaf.area.is_finite();
        let near = leaf.position.abs().max_element() <= MAX_COORDINATE;
        if !(finite && near && leaf.area > 0.0 && leaf.area <= MAX_LEAF_AREA) {
            return Err(GraphError::BadLeaf { leaf: l });
        }
    }
    Ok(())
}

/// Children lists over input indices (CSR), iteration-free of recursion:
/// the children of node i are `kids[count[i]..count[i + 1]]`.
fn children_csr(parents: &[Option<usize>]) -> (Vec<u32>, Vec<u32>) {
    let n = parents.len();
    let mut count = vec![0u32; n + 1];
    for p in parents.iter().flatten() {
        count[*p + 1] += 1;
    }
    for i in 0..n {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut kids = vec![0u32; n - 1];
    for (i, p) in parents.iter().enumerate() {
        if let Some(p) = *p {
            kids[fill[p] as usize] = i as u32;
            fill[p] += 1;
        }
    }
    (count, kids)
}

/// The stored nodes in breadth-first order, from [`breadth_first`].
struct BreadthFirst {
    nodes: Vec<TreeNode>,
    parent: Vec<u32>,
    source_index: Vec<u32>,
    /// `rep[i]`: the stored node that input node i became (itself, or the
    /// node it was merged into); [`NONE`] if never reached.
    rep: Vec<u32>,
    /// Nodes merged into their parent.
    merged: usize,
    /// Input nodes reached from the root.
    visited: usize,
}

/// Breadth-first from the root over the CSR children lists, merging nodes
/// closer than [`MERGE_DISTANCE`] to their (stored) parent.
fn breadth_first(nodes: &[TreeNode], root: usize, count: &[u32], kids: &[u32]) -> BreadthFirst {
    let n = nodes.len();
    let mut rep = vec![NONE; n];
    let mut out_nodes = Vec::with_capacity(n);
    let mut out_parent = Vec::with_capacity(n);
    let mut source_index = Vec::with_capacity(n);
    let mut queue = std::collections::VecDeque::with_capacity(n);
    rep[root] = 0;
    out_nodes.push(nodes[root]);
    out_parent.push(NONE);
    source_index.push(root as u32);
    queue.push_back(root);
    let mut merged = 0usize;
    let mut visited = 1usize;
    while let Some(i) = queue.pop_front() {
        for &c in &kids[count[i] as usize..count[i + 1] as usize] {
            let c = c as usize;
            visited += 1;
            let pr = rep[i];
            if nodes[c].position.distance(out_nodes[pr as usize].position) < MERGE_DISTANCE {
                rep[c] = pr;
                merged += 1;
            } else {
                rep[c] = out_nodes.len() as u32;
                out_nodes.push(nodes[c]);
                out_parent.push(pr);
                source_index.push(c as u32);
            }
            queue.push_back(c);
        }
    }
    BreadthFirst { nodes: out_nodes, parent: out_parent, source_index, rep, merged, visited }
}

#[cfg(test)]
mod tests;
