use super::*;

fn node(x: f32, y: f32, z: f32, r: f32) -> TreeNode {
    TreeNode { position: Vec3::new(x, y, z), radius: r }
}

fn raw(nodes: Vec<TreeNode>, parents: Vec<Option<usize>>) -> RawTree {
    RawTree { nodes, parents, leaves: vec![] }
}

#[test]
fn builds_breadth_first_with_parents_first() {
    // Input in reverse order: node 2 is the root.
    let t = raw(
        vec![node(0.0, 2.0, 0.0, 0.05), node(0.0, 1.0, 0.0, 0.1), node(0.0, 0.0, 0.0, 0.2), node(1.0, 1.5, 0.0, 0.04)],
        vec![Some(1), Some(2), None, Some(1)],
    );
    let g = TreeGraph::from_parents(t).unwrap().graph;
    assert_eq!(g.len(), 4);
    assert_eq!(g.node(0).radius, 0.2);
    for i in 1..g.len() {
        assert!(g.parent(i).unwrap() < i);
    }
    assert_eq!(g.children(1).len(), 2);
    assert_eq!(g.source_index(0), 2);
    assert!((g.height() - 2.0).abs() < 1e-6);
}

#[test]
fn rejects_bad_input_naming_the_node() {
    let ok = || raw(vec![node(0.0, 0.0, 0.0, 0.1), node(0.0, 1.0, 0.0, 0.1)], vec![None, Some(0)]);
    let mut t = ok();
    t.nodes[1].radius = -1.0;
    assert_eq!(TreeGraph::from_parents(t).unwrap_err(), GraphError::BadRadius { node: 1, radius: -1.0 });
    let mut t = ok();
    t.nodes[1].position.x = f32::NAN;
    assert!(matches!(TreeGraph::from_parents(t).unwrap_err(), GraphError::NonFinitePosition { node: 1, .. }));
    let mut t = ok();
    t.parents[1] = Some(7);
    assert_eq!(TreeGraph::from_parents(t).unwrap_err(), GraphError::MissingParent { node: 1, parent: 7 });
    let mut t = ok();
    t.parents[1] = Some(1);
    assert_eq!(TreeGraph::from_parents(t).unwrap_err(), GraphError::SelfParent { node: 1 });
    let mut t = ok();
    t.parents[1] = None;
    assert_eq!(TreeGraph::from_parents(t).unwrap_err(), GraphError::MultipleRoots { first: 0, second: 1 });
    let mut t = ok();
    t.parents[0] = Some(1);
    assert_eq!(TreeGraph::from_parents(t).unwrap_err(), GraphError::NoRoot);
    assert_eq!(TreeGraph::from_parents(RawTree::default()).unwrap_err(), GraphError::Empty);
}

#[test]
fn detects_cycle_beside_a_valid_root() {
    // 0 is root; 1 -> 2 -> 3 -> 1 is a cycle not reachable from 0.
    let t = raw(
        vec![
            node(0.0, 0.0, 0.0, 0.1),
            node(0.0, 1.0, 0.0, 0.1),
            node(0.0, 2.0, 0.0, 0.1),
            node(0.0, 3.0, 0.0, 0.1),
            node(1.0, 0.0, 0.0, 0.1),
        ],
        vec![None, Some(3), Some(1), Some(2), Some(0)],
    );
    assert!(matches!(TreeGraph::from_parents(t).unwrap_err(), GraphError::Cycle { .. }));
}

#[test]
fn merges_coincident_nodes_and_keeps_their_children() {
    let t = RawTree {
        nodes: vec![
            node(0.0, 0.0, 0.0, 0.1),
            node(0.0, 1.0, 0.0, 0.1),
            node(0.0, 1.0, 0.0, 0.09),
            node(0.0, 2.0, 0.0, 0.05),
        ],
        parents: vec![None, Some(0), Some(1), Some(2)],
        leaves: vec![Leaf { node: 2, position: Vec3::new(0.1, 1.0, 0.0), normal: Vec3::Y, area: 1e-3 }],
    };
    let b = TreeGraph::from_parents(t).unwrap();
    assert_eq!(b.graph.len(), 3);
    assert_eq!(b.graph.parent(2), Some(1));
    assert_eq!(b.graph.leaves()[0].node, 1);
    assert_eq!(b.warnings.len(), 1);
    for i in 1..b.graph.len() {
        let p = b.graph.parent(i).unwrap();
        assert!(b.graph.node(i).position.distance(b.graph.node(p).position) >= MERGE_DISTANCE);
    }
}

#[test]
fn degenerate_tree_is_rejected() {
    let t = raw(vec![node(0.0, 0.0, 0.0, 0.1), node(0.0, 0.0, 0.0, 0.1)], vec![None, Some(0)]);
    assert_eq!(TreeGraph::from_parents(t).unwrap_err(), GraphError::Degenerate);
}

#[test]
fn long_chain_does_not_recurse() {
    let n = 200_000;
    let nodes = (0..n).map(|i| node(0.0, i as f32 * 0.01, 0.0, 0.01)).collect();
    let parents = (0..n).map(|i| if i == 0 { None } else { Some(i - 1) }).collect();
    let g = TreeGraph::from_parents(raw(nodes, parents)).unwrap().graph;
    assert_eq!(g.len(), n);
}

#[test]
fn cylinder_volume_and_area() {
    let g = TreeGraph::from_parents(raw(vec![node(0.0, 0.0, 0.0, 0.1), node(0.0, 2.0, 0.0, 0.1)], vec![None, Some(0)]))
        .unwrap()
        .graph;
    let pi = std::f64::consts::PI;
    assert!((g.wood_volume() - pi * 0.01 * 2.0).abs() < 1e-6);
    assert!((g.lateral_area() - 2.0 * pi * 0.1 * 2.0).abs() < 1e-5);
}

#[test]
fn serde_round_trip_validates() {
    let g = TreeGraph::from_parents(raw(vec![node(0.0, 0.0, 0.0, 0.1), node(0.0, 2.0, 0.0, 0.1)], vec![None, Some(0)]))
        .unwrap()
        .graph;
    let s = serde_json::to_string(&g).unwrap();
    let h: TreeGraph = serde_json::from_str(&s).unwrap();
    assert_eq!(g.nodes(), h.nodes());
}
