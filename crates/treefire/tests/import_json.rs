//! treefire JSON tree importer: valid files load with the right nodes, axis
//! and unit conversion; broken files give an error naming file, line and node id.

mod import_support;

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use treefire::glam::Vec3;
use treefire::tree::import::{parse_as, ImportError, TreeFormat};
use treefire::tree::to_json_string;
use treefire::tree::{LoadedTree, RawTree, TreeGraph, TreeNode};

fn load(text: &str) -> Result<LoadedTree, ImportError> {
    parse_as(Path::new("dir/tree.json"), text, TreeFormat::Json)
}

fn err(text: &str) -> String {
    let e = load(text).expect_err("should be rejected").to_string();
    assert!(e.starts_with("dir/tree.json"), "error must name the file: {e}");
    e
}

fn find(g: &TreeGraph, p: Vec3) -> usize {
    g.nodes().iter().position(|n| n.position.distance(p) < 1e-5).unwrap_or_else(|| panic!("no node at {p}"))
}

const HEAD: &str = "{\"format\": \"treefire-tree\", \"version\": 1, \"units\": \"m\",\n\"nodes\": [\n";

fn doc(nodes: &[&str]) -> String {
    format!("{HEAD}{}\n]}}\n", nodes.join(",\n"))
}

#[test]
fn sample_file_loads_with_ids_mapped_and_leaf() {
    let t = treefire::tree::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tree.json"))).unwrap();
    let g = &t.graph;
    assert_eq!(t.format, TreeFormat::Json);
    assert_eq!(g.len(), 4);
    assert_eq!(g.node(0).radius, 0.1);
    let mid = find(g, Vec3::Y);
    let tip = find(g, Vec3::new(0.0, 2.0, 0.0));
    let side = find(g, Vec3::new(0.5, 1.5, 0.0));
    assert_eq!(g.parent(mid), Some(0));
    assert_eq!(g.parent(tip), Some(mid));
    assert_eq!(g.parent(side), Some(mid));
    assert_eq!(g.node(side).radius, 0.02);
    let leaf = g.leaves()[0];
    assert_eq!(leaf.node as usize, side);
    assert!((leaf.normal - Vec3::Y).length() < 1e-6, "normal is normalised");
    assert!((leaf.area - 0.002).abs() < 1e-9);
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
}

#[test]
fn z_up_and_centimetres_are_converted() {
    let text = r#"{"format": "treefire-tree", "version": 1, "units": "cm", "up": "z",
      "nodes": [{"id": 0, "position": [0, 0, 0], "radius": 10, "parent": null},
                {"id": 1, "position": [10, 20, 300], "radius": 5, "parent": 0}],
      "leaves": [{"node": 1, "position": [10, 20, 310], "normal": [0, 0, 1], "area": 100}]}"#;
    let g = load(text).unwrap().graph;
    // (x, y, z) Z-up → (x, z, −y) Y-up, cm → m.
    assert!(g.node(1).position.distance(Vec3::new(0.1, 3.0, -0.2)) < 1e-6);
    assert!((g.node(0).radius - 0.1).abs() < 1e-7);
    assert!((g.leaves()[0].normal - Vec3::Y).length() < 1e-6);
    assert!((g.leaves()[0].area - 0.01).abs() < 1e-8);
}

#[test]
fn round_trip_write_parse_is_identical() {
    let nodes = vec![
        TreeNode { position: Vec3::new(0.0, 0.0, 0.0), radius: 0.1 },
        TreeNode { position: Vec3::new(0.1234567, 1.0, -0.3), radius: 0.0712345 },
        TreeNode { position: Vec3::new(0.5, 1.7, 1e-3), radius: 0.011 },
        TreeNode { position: Vec3::new(-0.25, 2.2, 0.333333), radius: 0.0049 },
    ];
    let leaves = vec![treefire::tree::Leaf {
        node: 3,
        position: Vec3::new(-0.3, 2.25, 0.3),
        normal: Vec3::new(0.6, 0.8, 0.0),
        area: 1.5e-3,
    }];
    let raw = RawTree { nodes, parents: vec![None, Some(0), Some(1), Some(1)], leaves };
    let g = TreeGraph::from_parents(raw).unwrap().graph;
    let text = to_json_string(&g);
    let back = load(&text).unwrap().graph;
    assert_eq!(back.nodes(), g.nodes());
    assert_eq!(back.leaves(), g.leaves());
    for i in 0..g.len() {
        assert_eq!(back.parent(i), g.parent(i));
    }
}

#[test]
fn syntax_errors_name_the_line() {
    assert!(err("").contains("empty"));
    let truncated = doc(&["{\"id\": 0, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": null}"]);
    let e = err(&truncated[..truncated.len() - 6]);
    assert!(e.contains("JSON"), "{e}");
    let e = err(&doc(&[
        "{\"id\": 0, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": null}",
        "{\"id\": 1, \"position\": [0, \"x\", 0], \"radius\": 0.1, \"parent\": 0}",
    ]));
    assert!(e.starts_with("dir/tree.json:4:"), "{e}");
    let e = err(&doc(&[
        "{\"id\": 0, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": null}",
        "{\"id\": 1, \"position\": [0, \"NaN\", 0], \"radius\": 0.1, \"parent\": 0}",
    ]));
    assert!(e.starts_with("dir/tree.json:4:"), "{e}");
    let e = err(&doc(&[
        "{\"id\": 0, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": null}",
        "{\"id\": 1, \"position\": [0, 1e999, 0], \"radius\": 0.1, \"parent\": 0}",
    ]));
    assert!(e.starts_with("dir/tree.json:4:"), "{e}");
    let e = err(&doc(&[
        "{\"id\": 0, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": null}",
        "{\"id\": 1, \"position\": [0, 1, 0], \"radius\": 0.1, \"parent\": 0, \"colour\": 3}",
    ]));
    assert!(e.starts_with("dir/tree.json:4:") && e.contains("colour"), "{e}");
    let e = err(&doc(&[
        "{\"id\": 0, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": null}",
        "{\"id\": 1, \"position\": [0, 1e300, 0], \"radius\": 0.1, \"parent\": 0}",
    ]));
    assert!(e.starts_with("dir/tree.json:4:") && e.contains("node 1"), "{e}");
    let e = err("{\"format\": \"treefire-tree\", \"version\": 1, \"nodez\": []}");
    assert!(e.contains("nodez"), "{e}");
    let e = err("\u{1F332} not json at all");
    assert!(e.starts_with("dir/tree.json:1:"), "{e}");
}

#[test]
fn header_errors() {
    let body = "\"nodes\": [{\"id\": 0, \"position\": [0,0,0], \"radius\": 0.1, \"parent\": null}]}";
    assert!(err(&format!("{{\"version\": 1, {body}")).contains("missing \"format\""));
    assert!(err(&format!("{{\"format\": \"tree\", \"version\": 1, {body}")).contains("expected \"treefire-tree\""));
    assert!(err(&format!("{{\"format\": \"treefire-tree\", \"version\": 2, {body}")).contains("unsupported version 2"));
    assert!(
        err(&format!("{{\"format\": \"treefire-tree\", \"version\": 1, \"units\": \"ft\", {body}")).contains("units")
    );
    assert!(err(&format!("{{\"format\": \"treefire-tree\", \"version\": 1, \"up\": \"x\", {body}")).contains("up"));
    assert!(err("{\"format\": \"treefire-tree\", \"version\": 1, \"nodes\": []}").contains("empty"));
}

#[test]
fn semantic_errors_name_line_and_id() {
    let root = "{\"id\": 7, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": null}";
    let cases: [(&str, &str); 5] = [
        ("{\"id\": 8, \"position\": [0, 1, 0], \"radius\": -0.1, \"parent\": 7}", "node 8: radius must be > 0"),
        (
            "{\"id\": 7, \"position\": [0, 1, 0], \"radius\": 0.1, \"parent\": 7}",
            "node 7: duplicate id (first used at line 3)",
        ),
        ("{\"id\": 8, \"position\": [0, 1, 0], \"radius\": 0.1, \"parent\": 99}", "node 8: parent 99 does not exist"),
        ("{\"id\": 8, \"position\": [0, 1, 0], \"radius\": 0.1, \"parent\": 8}", "node 8: is its own parent"),
        ("{\"id\": 8, \"position\": [0, 1, 0], \"radius\": 0.1, \"parent\": null}", "node 8: a second root"),
    ];
    for (node, want) in cases {
        let e = err(&doc(&[root, node]));
        assert!(e.starts_with("dir/tree.json:4:") && e.contains(want), "{e} / want {want}");
    }
    // A cycle 8 → 9 → 8 beside the root.
    let e = err(&doc(&[
        root,
        "{\"id\": 8, \"position\": [0, 1, 0], \"radius\": 0.1, \"parent\": 9}",
        "{\"id\": 9, \"position\": [0, 2, 0], \"radius\": 0.1, \"parent\": 8}",
    ]));
    assert!(e.contains("cycle") && (e.starts_with("dir/tree.json:4:") || e.starts_with("dir/tree.json:5:")), "{e}");
    // Only coincident nodes: degenerate tree, reported by the graph check.
    let e = err(&doc(&[root, "{\"id\": 8, \"position\": [0, 0, 0], \"radius\": 0.1, \"parent\": 7}"]));
    assert!(e.contains("invalid tree"), "{e}");
    // Leaves.
    let leaf = |l: &str| {
        format!(
            "{HEAD}{root},\n{}\n], \"leaves\": [\n{l}\n]}}",
            "{\"id\": 8, \"position\": [0, 1, 0], \"radius\": 0.1, \"parent\": 7}"
        )
    };
    let e = err(&leaf("{\"node\": 3, \"position\": [0, 1, 0], \"normal\": [0, 1, 0], \"area\": 0.1}"));
    assert!(e.starts_with("dir/tree.json:6:") && e.contains("node 3 does not exist"), "{e}");
    let e = err(&leaf("{\"node\": 8, \"position\": [0, 1, 0], \"normal\": [0, 0, 0], \"area\": 0.1}"));
    assert!(e.starts_with("dir/tree.json:6:") && e.contains("normal"), "{e}");
    let e = err(&leaf("{\"node\": 8, \"position\": [0, 1, 0], \"normal\": [0, 1, 0], \"area\": 0}"));
    assert!(e.starts_with("dir/tree.json:6:") && e.contains("area"), "{e}");
}

#[test]
fn million_node_chain_loads() {
    let n = 1_000_000;
    let mut s = String::with_capacity(n * 64);
    s.push_str(HEAD);
    for i in 0..n {
        let parent = if i == 0 { "null".to_string() } else { (i - 1).to_string() };
        s.push_str(&format!(
            "{{\"id\": {i}, \"position\": [0, {}, 0], \"radius\": 0.004, \"parent\": {parent}}}",
            i as f32 * 0.01
        ));
        s.push_str(if i + 1 < n { ",\n" } else { "\n" });
    }
    s.push_str("]}");
    let t0 = std::time::Instant::now();
    let g = load(&s).unwrap().graph;
    eprintln!("json: 1e6-node chain parsed in {:.3} s", t0.elapsed().as_secs_f64());
    assert_eq!(g.len(), n);
}

proptest! {
    // Failing cases are saved beside this file (`*.proptest-regressions`); commit them.
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC*") {
        let _ = load(&s);
    }

    #[test]
    fn mutated_valid_file_never_panics(pos in 0usize..400, cut in any::<bool>(), c in any::<char>()) {
        let s = import_support::mutated_data_file("tree.json", pos, cut, c);
        if let Err(e) = load(&s) {
            prop_assert!(e.to_string().starts_with("dir/tree.json"));
        }
    }
}
