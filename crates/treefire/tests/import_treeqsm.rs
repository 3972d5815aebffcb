//! TreeQSM cylinder importer: Z-up → Y-up, continuations and branches on the
//! parent's surface (split nodes), disconnected pieces, errors with lines.

mod import_support;

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use treefire::glam::Vec3;
use treefire::tree::import::{parse_as, ImportError, TreeFormat};
use treefire::tree::{LoadedTree, TreeGraph};

fn load(text: &str) -> Result<LoadedTree, ImportError> {
    parse_as(Path::new("qsm/cyl_data_t.txt"), text, TreeFormat::TreeQsm)
}

fn err(text: &str) -> String {
    let e = load(text).expect_err("should be rejected").to_string();
    assert!(e.starts_with("qsm/cyl_data_t.txt"), "error must name the file: {e}");
    e
}

fn find(g: &TreeGraph, p: Vec3) -> usize {
    g.nodes().iter().position(|n| n.position.distance(p) < 1e-5).unwrap_or_else(|| panic!("no node at {p}"))
}

/// One row: radius, length, start (Z-up), axis, parent; the other columns filled in.
fn row(r: f64, l: f64, s: [f64; 3], a: [f64; 3], parent: usize) -> String {
    format!("{r}\t{l}\t{}\t{}\t{}\t{}\t{}\t{}\t{parent}\t0\t1\t0\t1\t0\t{r}\n", s[0], s[1], s[2], a[0], a[1], a[2])
}

#[test]
fn sample_file_has_split_node_and_continuation() {
    let t =
        treefire::tree::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cyl_data_small.txt"))).unwrap();
    let g = &t.graph;
    assert_eq!(t.format, TreeFormat::TreeQsm);
    assert_eq!(g.len(), 5);
    assert_eq!(g.node(0).position, Vec3::ZERO);
    assert_eq!(g.node(0).radius, 0.1);
    let split = find(g, Vec3::new(0.0, 0.5, 0.0));
    let end1 = find(g, Vec3::new(0.0, 1.0, 0.0));
    let end2 = find(g, Vec3::new(0.0, 2.0, 0.0));
    // Branch: start (0.1, 0, 0.5) Z-up on the trunk's surface, axis +x, length 0.5.
    let end3 = find(g, Vec3::new(0.6, 0.5, 0.0));
    assert_eq!(g.parent(split), Some(0));
    assert_eq!(g.parent(end1), Some(split));
    assert_eq!(g.parent(end2), Some(end1), "continuation starts at the parent's end");
    assert_eq!(g.parent(end3), Some(split), "branch hangs from the nearest axis point");
    assert_eq!(g.node(split).radius, 0.1);
    assert_eq!(g.node(end2).radius, 0.05);
    assert_eq!(g.node(end3).radius, 0.02);
}

#[test]
fn several_children_are_sorted_along_the_axis_and_snap_to_ends() {
    let z = [0.0, 0.0, 1.0];
    let x = [1.0, 0.0, 0.0];
    let text = [
        row(0.1, 1.0, [0.0, 0.0, 0.0], z, 0),
        row(0.01, 0.2, [0.1, 0.0, 0.7], x, 1),
        row(0.01, 0.2, [0.1, 0.0, 0.3], x, 1),
        row(0.01, 0.2, [0.1, 0.0, 0.999], x, 1),
        row(0.01, 0.2, [0.1, 0.0, 0.0005], x, 1),
        row(0.05, 1.0, [0.0, 0.0, 1.0], z, 1),
    ]
    .concat();
    let g = load(&text).unwrap().graph;
    assert_eq!(g.len(), 9, "root, two splits, trunk end, five child ends");
    let s3 = find(&g, Vec3::new(0.0, 0.3, 0.0));
    let s7 = find(&g, Vec3::new(0.0, 0.7, 0.0));
    let end = find(&g, Vec3::new(0.0, 1.0, 0.0));
    assert_eq!(g.parent(s3), Some(0));
    assert_eq!(g.parent(s7), Some(s3));
    assert_eq!(g.parent(end), Some(s7));
    assert_eq!(g.parent(find(&g, Vec3::new(0.3, 0.999, 0.0))), Some(end), "near the end → end node");
    assert_eq!(g.parent(find(&g, Vec3::new(0.3, 0.0005, 0.0))), Some(0), "near the start → start node");
    assert_eq!(g.parent(find(&g, Vec3::new(0.0, 2.0, 0.0))), Some(end));
}

#[test]
fn keeps_the_piece_with_most_wood() {
    let z = [0.0, 0.0, 1.0];
    let text = [
        row(0.01, 1.0, [5.0, 0.0, 0.0], z, 0),
        row(0.1, 1.0, [0.0, 0.0, 0.0], z, 0),
        row(0.08, 1.0, [0.0, 0.0, 1.0], z, 2),
        row(0.01, 1.0, [5.0, 0.0, 1.0], z, 1),
    ]
    .concat();
    let t = load(&text).unwrap();
    assert_eq!(t.graph.len(), 3);
    assert_eq!(t.graph.node(0).radius, 0.1);
    assert!(t.warnings.iter().any(|w| w.contains("2 disconnected pieces") && w.contains("line 2")), "{:?}", t.warnings);
}

#[test]
fn spaces_commas_and_a_header_are_accepted() {
    let text = "radius length sx sy sz ax ay az parent ext branch order pos added unmod_radius\n\
                0.1 1 0 0 0 0 0 1 0 0 1 0 1 0 0.1\n\
                0.05,1,0,0,1,0,0,1,1,0,1,0,2,0,0.05\n";
    let t = load(text).unwrap();
    assert_eq!(t.graph.len(), 3);
    assert!(t.warnings.iter().any(|w| w.contains("header")));
}

#[test]
fn errors_name_the_line() {
    let z = [0.0, 0.0, 1.0];
    let good = row(0.1, 1.0, [0.0; 3], z, 0);
    let with = |second: &str| format!("{good}{second}");
    assert!(err("").contains("no cylinder rows"));
    assert!(err("\n\n  \n").contains("no cylinder rows"));
    let e = err(&with("0.1\t1\t0\t0\n"));
    assert!(e.starts_with("qsm/cyl_data_t.txt:2:") && e.contains("15 columns"), "truncated: {e}");
    let trunc = good.trim_end().rsplit_once('\t').unwrap().0.to_string();
    assert!(err(&trunc).starts_with("qsm/cyl_data_t.txt:1:"));
    let e = err(&with(&row(0.1, 1.0, [0.0; 3], z, 1).replace("0.1\t1\t", "0.1\tabc\t")));
    assert!(e.starts_with("qsm/cyl_data_t.txt:2:") && e.contains("length"), "{e}");
    assert!(err(&with(&row(f64::NAN, 1.0, [0.0; 3], z, 1))).starts_with("qsm/cyl_data_t.txt:2:"));
    assert!(err(&with(&row(0.1, 1.0, [0.0, 0.0, f64::INFINITY], z, 1))).starts_with("qsm/cyl_data_t.txt:2:"));
    let e = err(&with(&row(-0.1, 1.0, [0.0; 3], z, 1)));
    assert!(e.starts_with("qsm/cyl_data_t.txt:2:") && e.contains("radius must be > 0"), "{e}");
    assert!(err(&with(&row(0.1, -0.5, [0.0; 3], z, 1))).contains(":2: cylinder 2: length must be >= 0"));
    assert!(err(&with(&row(0.1, 1.0, [0.0; 3], [0.0; 3], 1))).contains(":2: cylinder 2: axis is zero"));
    let e = err(&with(&row(0.1, 1.0, [0.0; 3], z, 3)));
    assert!(e.starts_with("qsm/cyl_data_t.txt:2:") && e.contains("parent 3"), "missing parent: {e}");
    assert!(err(&with(&row(0.1, 1.0, [0.0; 3], z, 2))).contains(":2: cylinder 2 is its own parent"));
    assert!(err(&with(&row(0.1, 1.0, [0.0; 3], z, 1).replace("\t1\t0\t1\t0\t1\t0", "\t1.5\t0\t1\t0\t1\t0")))
        .starts_with("qsm/cyl_data_t.txt:2:"));
    // Rows 2 and 3 are each other's parent.
    let e = err(&format!("{good}{}{}", row(0.1, 1.0, [0.0; 3], z, 3), row(0.1, 1.0, [0.0; 3], z, 2)));
    assert!(e.contains("cycle") && (e.contains(":2:") || e.contains(":3:")), "{e}");
    // No parent-0 row at all.
    assert!(err(&row(0.1, 1.0, [0.0; 3], z, 1)).contains("its own parent"));
    // Duplicate ids cannot happen (ids are row numbers); garbage text:
    let e = err("Grüße aus dem Wald, kein Zylinder hier.\n");
    assert!(e.starts_with("qsm/cyl_data_t.txt:1:"), "{e}");
}

/// A ~50k-cylinder tree: each branch of 10 cylinders starts on the surface of
/// a random earlier cylinder, like a real TreeQSM export.
fn big_qsm(n: usize) -> String {
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut ends: Vec<([f64; 3], [f64; 3], f64, f64)> = Vec::with_capacity(n); // start, axis, length, radius
    let mut s = String::with_capacity(n * 120);
    for i in 0..n {
        let (start, parent, r) = if i == 0 {
            ([0.0, 0.0, 0.0], 0, 0.3)
        } else if i % 10 != 0 {
            let (ps, pa, pl, pr) = ends[i - 1];
            ([ps[0] + pa[0] * pl, ps[1] + pa[1] * pl, ps[2] + pa[2] * pl], i, pr * 0.98)
        } else {
            let p = (rnd() * i as f64) as usize;
            let (ps, pa, pl, pr) = ends[p];
            let t = 0.1 + 0.8 * rnd();
            ([ps[0] + pa[0] * pl * t + pr, ps[1] + pa[1] * pl * t, ps[2] + pa[2] * pl * t], p + 1, pr * 0.7)
        };
        let a = [rnd() - 0.5, rnd() - 0.5, 1.0];
        let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let a = [a[0] / na, a[1] / na, a[2] / na];
        let l = 0.05 + 0.1 * rnd();
        let r = r.max(0.002);
        ends.push((start, a, l, r));
        s.push_str(&row(r, l, start, a, parent));
    }
    s
}

#[test]
fn fifty_thousand_cylinders_load() {
    let n = 50_000;
    let text = big_qsm(n);
    let t0 = std::time::Instant::now();
    let t = load(&text).unwrap();
    eprintln!("treeqsm: {n} cylinders parsed in {:.3} s ({} nodes)", t0.elapsed().as_secs_f64(), t.graph.len());
    assert!(t.graph.len() > n, "one node per cylinder end, plus the root and split nodes");
}

#[test]
fn long_chain_loads() {
    let n = 200_000;
    // 1 cm cylinders of 4 mm radius: none is shorter than its radius, none is merged.
    let text: String = (0..n).map(|i| row(0.004, 0.01, [0.0, 0.0, i as f64 * 0.01], [0.0, 0.0, 1.0], i)).collect();
    assert_eq!(load(&text).unwrap().graph.len(), n + 1);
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
    fn numeric_rows_never_panic(s in "((-?[0-9](\\.[0-9])?[\t ,]){14}-?[0-9](\\.[0-9])?\n){1,8}") {
        if let Err(e) = load(&s) {
            prop_assert!(e.to_string().starts_with("qsm/cyl_data_t.txt"));
        }
    }

    #[test]
    fn mutated_valid_file_never_panics(pos in 0usize..400, cut in any::<bool>(), c in any::<char>()) {
        let s = import_support::mutated_data_file("cyl_data_small.txt", pos, cut, c);
        if let Err(e) = load(&s) {
            prop_assert!(e.to_string().starts_with("qsm/cyl_data_t.txt"));
        }
    }
}
