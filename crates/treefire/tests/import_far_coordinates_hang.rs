//! Regression (found by `cargo fuzz`, targets import_obj, import_treeqsm and
//! import_mtg): a node about 2e31 m from the origin was accepted, and building
//! the branch mesh (`treefire tree info`) never finished: the squared length of
//! the edge to it overflows f32, the chain's arc length became infinite and
//! `layout_chain` looped over `usize::MAX` ring bands.
//!
//! Expected: the importer refuses the file, naming the line and the node, with
//! a suggestion to recentre; a tree 100 km away is not a tree we can simulate in
//! single precision (1 cm resolution at 1e5 m).

use std::path::Path;
use std::time::{Duration, Instant};

use treefire::model::TreeModel;
use treefire::params::Params;
use treefire::tree::{load, GraphError, RawTree, TreeGraph, TreeNode};
use treefire::tree::{MAX_COORDINATE, MAX_RADIUS};

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz").join(name)
}

#[test]
fn far_node_is_refused_by_every_importer_with_its_line() {
    for (file, line) in [("far_node_hang.obj", ":5:"), ("far_node_hang_cyl_data.txt", ":3:"), ("far_node_hang.mtg", "")]
    {
        let started = Instant::now();
        let e = load(&data(file)).expect_err(file).to_string();
        assert!(started.elapsed() < Duration::from_secs(5), "{file}: took {:?}", started.elapsed());
        assert!(e.contains(file) && e.contains(line) && e.contains("recentre"), "{file}: {e}");
    }
}

#[test]
fn graph_refuses_far_nodes_and_huge_radii() {
    let node = |y: f32, r: f32| TreeNode { position: glam::Vec3::new(0.0, y, 0.0), radius: r };
    let raw = |b: TreeNode| RawTree { nodes: vec![node(0.0, 0.1), b], parents: vec![None, Some(0)], leaves: vec![] };
    let e = TreeGraph::from_parents(raw(node(2e31, 0.05))).unwrap_err();
    assert!(matches!(e, GraphError::TooFar { node: 1, .. }), "{e}");
    let e = TreeGraph::from_parents(raw(node(1.0, 1e30))).unwrap_err();
    assert!(matches!(e, GraphError::BadRadius { node: 1, .. }), "{e}");
    // The limits themselves are accepted, and the mesh of such a tree builds.
    let ok = TreeGraph::from_parents(raw(node(MAX_COORDINATE, MAX_RADIUS))).unwrap().graph;
    let p = Params::default();
    let started = Instant::now();
    TreeModel::build(ok, &p.mesh, p.combustion.rho).unwrap();
    assert!(started.elapsed() < Duration::from_secs(5), "mesh took {:?}", started.elapsed());
}
