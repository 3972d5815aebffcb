//! OBJ polyline importer: welding, rooting at the lowest vertex, radii from the
//! 4th `v` value or the pipe model, and errors that name file and line.

mod import_support;

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use treefire::glam::Vec3;
use treefire::tree::import::{parse_as, ImportError, TreeFormat, OBJ_TIP_RADIUS};
use treefire::tree::{LoadedTree, TreeGraph};

fn load(text: &str) -> Result<LoadedTree, ImportError> {
    parse_as(Path::new("dir/tree.obj"), text, TreeFormat::Obj)
}

fn err(text: &str) -> String {
    let e = load(text).expect_err("should be rejected").to_string();
    assert!(e.starts_with("dir/tree.obj"), "error must name the file: {e}");
    e
}

fn find(g: &TreeGraph, p: Vec3) -> usize {
    g.nodes().iter().position(|n| n.position.distance(p) < 1e-5).unwrap_or_else(|| panic!("no node at {p}"))
}

#[test]
fn sample_file_welds_separately_exported_polylines() {
    let t = treefire::tree::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tree.obj"))).unwrap();
    let g = &t.graph;
    assert_eq!(t.format, TreeFormat::Obj);
    assert_eq!(g.len(), 4, "the repeated vertex (0, 1, 0) is welded");
    assert_eq!(g.node(0).position, Vec3::ZERO);
    assert_eq!(g.node(0).radius, 0.08);
    let mid = find(g, Vec3::Y);
    let side = find(g, Vec3::new(0.5, 1.5, 0.0));
    assert_eq!(g.node(mid).radius, 0.05);
    assert_eq!(g.parent(side), Some(mid), "the branch connects through the welded vertex");
    assert!((g.node(side).radius - OBJ_TIP_RADIUS as f32).abs() < 1e-7, "missing radius → tip radius");
    assert!(t.warnings.iter().any(|w| w.contains("welded 1")), "{:?}", t.warnings);
    assert!(t.warnings.iter().any(|w| w.contains("pipe model")), "{:?}", t.warnings);
}

#[test]
fn roots_at_lowest_vertex_and_applies_pipe_model() {
    // A Y listed top-down: vertex 4 (lowest) is the root whatever the order.
    let text = "v -1 3 0\nv 1 3 0\nv 0 2 0\nv 0 -1 0\nl 1 3 4\nl 2 3\n";
    let g = load(text).unwrap().graph;
    assert_eq!(g.len(), 4);
    assert_eq!(g.node(0).position, Vec3::new(0.0, -1.0, 0.0));
    let fork = find(&g, Vec3::new(0.0, 2.0, 0.0));
    assert_eq!(g.parent(fork), Some(0));
    let tip = 0.005f32;
    assert!((g.node(find(&g, Vec3::new(1.0, 3.0, 0.0))).radius - tip).abs() < 1e-7);
    assert!((g.node(fork).radius - tip * 2f32.sqrt()).abs() < 1e-6, "r² = Σ r_child²");
    assert!((g.node(0).radius - tip * 2f32.sqrt()).abs() < 1e-6);
}

#[test]
fn relative_and_slashed_indices_and_ignored_records() {
    let text = "mtllib a.mtl\no stem\nv 0 0 0 0.1\nvt 0 0\nvn 0 1 0\nv 0 1 0 0.05\nusemtl bark\ns off\nl -2/1 -1/1\nv 0 2 0 0.02\nl 2//1 3\nf 1 2 3\n";
    let t = load(text).unwrap();
    assert_eq!(t.graph.len(), 3);
    assert_eq!(t.graph.node(2).position, Vec3::new(0.0, 2.0, 0.0));
    assert!(t.warnings.iter().any(|w| w.contains("face")));
}

#[test]
fn keeps_largest_piece_and_warns() {
    let text = "v 0 0 0\nv 0 1 0\nv 0 2 0\nv 5 0 0\nv 5 1 0\nl 1 2 3\nl 4 5\n";
    let t = load(text).unwrap();
    assert_eq!(t.graph.len(), 3);
    assert!(t.warnings.iter().any(|w| w.contains("2 separate pieces") && w.contains("dropped 2")), "{:?}", t.warnings);
}

#[test]
fn errors_name_the_line() {
    assert!(err("").contains("no vertices"));
    assert!(err("# only a comment\nv 0 0 0\n").contains("no `l` polylines"));
    assert!(err("v 0 0 0\nv 0 1\n").starts_with("dir/tree.obj:2:"), "truncated v");
    assert!(err("v 0 0 0\nv 0 x 0\nl 1 2\n").starts_with("dir/tree.obj:2:"));
    assert!(err("v 0 0 0\nv 0 NaN 0\nl 1 2\n").starts_with("dir/tree.obj:2:"));
    assert!(err("v 0 0 0\nv 0 1e999 0\nl 1 2\n").starts_with("dir/tree.obj:2:"));
    let e = err("v 0 0 0\nv 0 1 0 -0.1\nl 1 2\n");
    assert!(e.starts_with("dir/tree.obj:2:") && e.contains("radius"), "{e}");
    let e = err("v 0 0 0\nv 0 1 0\nl 1 3\n");
    assert!(e.starts_with("dir/tree.obj:3:") && e.contains("out of range"), "{e}");
    assert!(err("v 0 0 0\nv 0 1 0\nl 0 1\n").starts_with("dir/tree.obj:3:"));
    assert!(err("v 0 0 0\nv 0 1 0\nl 1\n").starts_with("dir/tree.obj:3:"));
    let e = err("v 0 0 0\nv 0 1 0\nv 1 1 0\nl 1 2\nl 2 3\nl 3 1\n");
    assert!(e.contains("cycle") && e.starts_with("dir/tree.obj:"), "{e}");
    assert!(e.starts_with("dir/tree.obj:6:") || e.starts_with("dir/tree.obj:5:"), "line of a closing `l`: {e}");
    let e = err("Ça n'est pas un fichier OBJ\n");
    assert!(e.starts_with("dir/tree.obj:1:") && e.contains("unknown OBJ record"), "{e}");
    // All segments collapse onto one point.
    assert!(err("v 0 0 0\nv 0 0 0\nl 1 2\n").contains("zero length"));
}

#[test]
fn million_vertex_polyline_loads() {
    let n = 1_000_000;
    let mut s = String::with_capacity(n * 24);
    for i in 0..n {
        // 1 cm apart: longer than the 5 mm tip radius, so no edge is merged.
        s.push_str(&format!("v 0 {} 0\n", i as f64 * 0.01));
    }
    s.push('l');
    for i in 1..=n {
        s.push_str(&format!(" {i}"));
    }
    s.push('\n');
    let t0 = std::time::Instant::now();
    let g = load(&s).unwrap().graph;
    eprintln!("obj: 1e6-vertex polyline parsed in {:.3} s", t0.elapsed().as_secs_f64());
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
    fn obj_like_text_never_panics(s in "([vlf#o] ?(-?[0-9]{1,3}(\\.[0-9])? ?){0,5}\n){0,20}") {
        if let Err(e) = load(&s) {
            prop_assert!(e.to_string().starts_with("dir/tree.obj"));
        }
    }

    #[test]
    fn mutated_valid_file_never_panics(pos in 0usize..400, cut in any::<bool>(), c in any::<char>()) {
        let s = import_support::mutated_data_file("tree.obj", pos, cut, c);
        if let Err(e) = load(&s) {
            prop_assert!(e.to_string().starts_with("dir/tree.obj"));
        }
    }
}

/// Regression: exporters that write the OBJ weight w = 1 on every vertex
/// must not give a tree of 1 m radii.
#[test]
fn all_one_fourth_values_are_read_as_obj_weight() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("weights.obj");
    std::fs::write(&p, "v 0 0 0 1.0\nv 0 1 0 1.0\nv 0 2 0 1.0\nl 1 2 3\n").unwrap();
    let t = treefire::tree::load(&p).unwrap();
    assert!(t.graph.nodes().iter().all(|n| n.radius < 0.1), "{:?}", t.graph.nodes());
    assert!(t.warnings.iter().any(|w| w.contains("weight")), "{:?}", t.warnings);
}
