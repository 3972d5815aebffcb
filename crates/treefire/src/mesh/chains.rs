//! Chains of rod elements that become one generalized cylinder each ([P17 §7.0.2]).
//!
//! Rule: at a particle with several children, the child whose edge direction
//! changes least from the incoming edge (largest cosine) continues the current
//! chain; every other child starts a new chain at that particle. At the root the
//! "incoming" direction is +Y (up), so the most upright child continues the trunk.

use glam::Vec3;

use crate::tree::TreeGraph;

/// Marks "no chain" (the parent of the root chain).
pub const NO_CHAIN: u32 = u32::MAX;

/// All chains of a tree, CSR over node indices.
#[derive(Debug, Clone, PartialEq)]
pub struct Chains {
    /// Node indices of every chain, concatenated; chain c is `nodes[start[c]..start[c + 1]]`,
    /// beginning at the particle it grows from and ending at a terminal node.
    pub nodes: Vec<u32>,
    /// Offsets into `nodes`, one per chain plus one.
    pub start: Vec<u32>,
    /// The chain each chain branches off ([`NO_CHAIN`] for the first chain, which starts at the root).
    pub parent_chain: Vec<u32>,
    /// For every node: the chain on which it is not the first node (the root: chain 0).
    pub home_chain: Vec<u32>,
    /// For every node: its position within `home_chain`'s node list.
    pub home_index: Vec<u32>,
}

impl Chains {
    /// Splits `graph` into chains by the rule in the module docs. O(n).
    pub fn build(graph: &TreeGraph) -> Self {
        let n = graph.len();
        let pos = |i: usize| graph.node(i).position;
        // Continuing child of each node (u32::MAX for terminal nodes).
        let mut next = vec![u32::MAX; n];
        for (i, nx) in next.iter_mut().enumerate() {
            let kids = graph.children(i);
            if kids.is_empty() {
                continue;
            }
            let incoming = match graph.parent(i) {
                Some(p) => (pos(i) - pos(p)).normalize(),
                None => Vec3::Y,
            };
            let mut best = (f32::NEG_INFINITY, kids[0]);
            for &c in kids {
                let d = (pos(c as usize) - pos(i)).normalize().dot(incoming);
                if d > best.0 {
                    best = (d, c);
                }
            }
            *nx = best.1;
        }
        let mut chains = Chains {
            nodes: Vec::with_capacity(2 * n),
            start: vec![0],
            parent_chain: Vec::new(),
            home_chain: vec![0; n],
            home_index: vec![0; n],
        };
        // Pending chain starts: (start node, first child, parent chain).
        let mut pending = std::collections::VecDeque::new();
        pending.push_back((0u32, next[0], NO_CHAIN));
        while let Some((s, first, parent)) = pending.pop_front() {
            let c = chains.parent_chain.len() as u32;
            chains.parent_chain.push(parent);
            if parent == NO_CHAIN {
                chains.home_chain[s as usize] = c;
                chains.home_index[s as usize] = 0;
            }
            chains.nodes.push(s);
            let mut cur = first;
            let mut k = 1u32;
            while cur != u32::MAX {
                chains.nodes.push(cur);
                chains.home_chain[cur as usize] = c;
                chains.home_index[cur as usize] = k;
                k += 1;
                cur = next[cur as usize];
            }
            // Side branches along this chain, including at its start node if the
            // chain is the root chain (other children of the root).
            let range = chains.start[c as usize] as usize..chains.nodes.len();
            let own: Vec<u32> = chains.nodes[range].to_vec();
            let last = own.len() - 1;
            for (j, &v) in own.iter().enumerate() {
                if j == last || (j == 0 && parent != NO_CHAIN) {
                    continue;
                }
                for &kid in graph.children(v as usize) {
                    if kid != next[v as usize] {
                        pending.push_back((v, kid, c));
                    }
                }
            }
            chains.start.push(chains.nodes.len() as u32);
        }
        chains
    }

    /// Number of chains.
    pub fn len(&self) -> usize {
        self.parent_chain.len()
    }

    /// Always false for a valid tree.
    pub fn is_empty(&self) -> bool {
        self.parent_chain.is_empty()
    }

    /// Node indices of chain `c`.
    pub fn chain(&self, c: usize) -> &[u32] {
        &self.nodes[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::{RawTree, TreeNode};

    #[test]
    fn least_turning_child_continues_the_chain() {
        let n = |x: f32, y: f32| TreeNode { position: Vec3::new(x, y, 0.0), radius: 0.05 };
        // 0 → 1 up; at 1 three children: 60° left, 10° right, 80° right.
        let (s60, c60) = (60f32.to_radians().sin(), 60f32.to_radians().cos());
        let (s10, c10) = (10f32.to_radians().sin(), 10f32.to_radians().cos());
        let (s80, c80) = (80f32.to_radians().sin(), 80f32.to_radians().cos());
        let nodes = vec![n(0.0, 0.0), n(0.0, 1.0), n(-s60, 1.0 + c60), n(s10, 1.0 + c10), n(s80, 1.0 + c80)];
        let raw = RawTree { nodes, parents: vec![None, Some(0), Some(1), Some(1), Some(1)], leaves: vec![] };
        let g = TreeGraph::from_parents(raw).unwrap().graph;
        let ch = Chains::build(&g);
        assert_eq!(ch.len(), 3);
        let main: Vec<Vec3> = ch.chain(0).iter().map(|&i| g.node(i as usize).position).collect();
        assert_eq!(main.len(), 3);
        assert!((main[2] - Vec3::new(s10, 1.0 + c10, 0.0)).length() < 1e-6, "{main:?}");
        for c in 1..3 {
            assert_eq!(ch.parent_chain[c], 0);
            assert_eq!(
                g.node(ch.chain(c)[0] as usize).position,
                Vec3::Y,
                "side chains start at the branching particle"
            );
        }
        // Every node except chain starts is on exactly one chain as a non-start node.
        let mut seen = vec![0; g.len()];
        for c in 0..ch.len() {
            for &v in &ch.chain(c)[1..] {
                seen[v as usize] += 1;
            }
        }
        assert_eq!(seen[0], 0);
        assert!(seen[1..].iter().all(|&s| s == 1));
    }
}
