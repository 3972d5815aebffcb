//! OpenAlea MTG importer: `<`, `+`, `/`, `^`, features, units, base point,
//! missing coordinates; errors with file and line.

mod import_support;

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use treefire::glam::Vec3;
use treefire::tree::import::{parse_as, ImportError, TreeFormat};
use treefire::tree::{LoadedTree, TreeGraph};

fn load(text: &str) -> Result<LoadedTree, ImportError> {
    parse_as(Path::new("m/plant.mtg"), text, TreeFormat::Mtg)
}

fn err(text: &str) -> String {
    let e = load(text).expect_err("should be rejected").to_string();
    assert!(e.starts_with("m/plant.mtg"), "error must name the file: {e}");
    e
}

fn find(g: &TreeGraph, p: Vec3) -> usize {
    g.nodes().iter().position(|n| n.position.distance(p) < 1e-5).unwrap_or_else(|| panic!("no node at {p}"))
}

/// Header with classes P (1), A (2), S (3), optional units comment; the table
/// header has `cols` entity-code columns and the given features.
fn header(units: Option<&str>, cols: usize, features: &[&str]) -> String {
    let mut s = String::from("CODE:\tFORM-A\n\nCLASSES:\nSYMBOL\tSCALE\tDECOMPOSITION\tINDEXATION\tDEFINITION\n");
    s += "$\t0\tFREE\tFREE\tIMPLICIT\nP\t1\tFREE\tFREE\tIMPLICIT\nA\t2\tFREE\tFREE\tIMPLICIT\nS\t3\tFREE\tFREE\tIMPLICIT\n\n";
    s += "DESCRIPTION:\nLEFT\tRIGHT\tRELTYPE\tMAX\nS\tS\t<\t?\nS\tS\t+\t?\n\nFEATURES:\nNAME\tTYPE\n";
    for f in features {
        s += &format!("{f}\tREAL\n");
    }
    if let Some(u) = units {
        s += &format!("# units: {u}\n");
    }
    s += &format!("\nMTG:\nENTITY-CODE{}{}\n", "\t".repeat(cols), features.join("\t"));
    s
}

/// A table row: entity code at column `col`, then the features.
fn line(col: usize, code: &str, cols: usize, vals: &[&str]) -> String {
    format!("{}{code}{}{}\n", "\t".repeat(col), "\t".repeat(cols - col), vals.join("\t"))
}

const XYZD: [&str; 4] = ["XX", "YY", "ZZ", "TopDia"];

#[test]
fn sample_file_successor_branch_and_caret() {
    let t = treefire::tree::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/plant.mtg"))).unwrap();
    let g = &t.graph;
    assert_eq!(t.format, TreeFormat::Mtg);
    assert_eq!(g.len(), 5, "base + 4 segments");
    assert_eq!(g.node(0).position, Vec3::ZERO, "base at the origin (no coarser coordinates)");
    // Z-up cm → Y-up m.
    let s1 = find(g, Vec3::new(0.0, 1.0, 0.0));
    let s2 = find(g, Vec3::new(0.0, 2.0, 0.0));
    let s3 = find(g, Vec3::new(0.5, 1.5, 0.0));
    let s4 = find(g, Vec3::new(0.0, 3.0, 0.0));
    assert_eq!(g.parent(s1), Some(0));
    assert_eq!(g.parent(s2), Some(s1));
    assert_eq!(g.parent(s3), Some(s2), "+A2/S3 branches from S2");
    assert_eq!(g.parent(s4), Some(s2), "^<S4 follows S2, the entity above in column 1");
    assert!((g.node(0).radius - 0.05).abs() < 1e-7);
    assert!((g.node(s2).radius - 0.03).abs() < 1e-7, "TopDia 6 cm → radius 3 cm");
    assert!((g.node(s3).radius - 0.01).abs() < 1e-7);
    assert!(t.warnings.iter().any(|w| w.contains("origin")), "{:?}", t.warnings);
    assert!(!t.warnings.iter().any(|w| w.contains("assumed")), "units were given: {:?}", t.warnings);
}

#[test]
fn caret_in_deeper_column_and_base_from_plant_coordinates() {
    let c = 3;
    let mut s = header(Some("m"), c, &XYZD);
    s += &line(0, "/P1", c, &["1", "2", "0", ""]);
    s += &line(0, "^/A1/S1", c, &["1", "2", "1", "0.2"]);
    s += &line(0, "^<S2", c, &["1", "2", "2", "0.1"]);
    s += &line(1, "+A2/S3", c, &["1.5", "2", "1.5", "0.02"]);
    s += &line(1, "^<S4", c, &["2", "2", "1.5", "0.02"]);
    s += &line(2, "+A3/S5", c, &["2", "2.5", "1.5", "0.01"]);
    s += &line(0, "^<S6", c, &["1", "2", "3", "0.05"]);
    let t = load(&s).unwrap();
    let g = &t.graph;
    assert_eq!(g.len(), 7);
    // Units m, Z-up (x, y, z) → (x, z, −y): P1 at (1, 2, 0) → (1, 0, −2).
    assert!(g.node(0).position.distance(Vec3::new(1.0, 0.0, -2.0)) < 1e-6);
    let s2 = find(g, Vec3::new(1.0, 2.0, -2.0));
    let s3 = find(g, Vec3::new(1.5, 1.5, -2.0));
    let s4 = find(g, Vec3::new(2.0, 1.5, -2.0));
    let s5 = find(g, Vec3::new(2.0, 1.5, -2.5));
    let s6 = find(g, Vec3::new(1.0, 3.0, -2.0));
    assert_eq!(g.parent(s3), Some(s2));
    assert_eq!(g.parent(s4), Some(s3), "^ in column 2 follows the entity above in column 2");
    assert_eq!(g.parent(s5), Some(s4), "unmarked line in column 3 hangs from column 2's last entity");
    assert_eq!(g.parent(s6), Some(s2));
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
}

#[test]
fn missing_coordinates_diameter_and_units() {
    let c = 2;
    let mut s = header(None, c, &["XX", "YY", "ZZ", "Diameter"]);
    s += &line(0, "/P1/A1/S1", c, &["0", "0", "100", "20"]);
    s += &line(0, "^<S2", c, &["", "", "", ""]);
    s += &line(0, "^<S3", c, &["0", "0", "200", ""]);
    let t = load(&s).unwrap();
    let g = &t.graph;
    assert_eq!(g.len(), 3, "S2 without coordinates sits on S1 and is merged");
    let w = t.warnings.join(" | ");
    assert!(w.contains("assumed coordinates and diameters in centimetres"), "{w}");
    assert!(w.contains("without coordinates"), "{w}");
    assert!(w.contains("merged"), "{w}");
    assert!(w.contains("pipe model"), "{w}");
    assert!((g.node(find(g, Vec3::new(0.0, 1.0, 0.0))).radius - 0.1).abs() < 1e-7, "Diameter 20 cm");
    assert!((g.node(find(g, Vec3::new(0.0, 2.0, 0.0))).radius - 0.005).abs() < 1e-7, "tip → 5 mm");
}

#[test]
fn radius_feature_and_several_plants() {
    let c = 2;
    let mut s = header(Some("mm"), c, &["XX", "YY", "ZZ", "Radius"]);
    s += &line(0, "/P1/A1/S1", c, &["0", "0", "1000", "30"]);
    s += &line(0, "^<S2", c, &["0", "0", "2000", "20"]);
    s += &line(0, "/P2/A1/S1", c, &["5000", "0", "1000", "30"]);
    let t = load(&s).unwrap();
    assert_eq!(t.graph.len(), 3);
    assert!((t.graph.node(1).radius - 0.03).abs() < 1e-7);
    assert!(t.warnings.iter().any(|w| w.contains("2 separate plants")), "{:?}", t.warnings);
}

#[test]
fn errors_name_the_line() {
    let c = 2;
    let h = header(Some("cm"), c, &XYZD);
    let hl = h.lines().count(); // rows start at line hl + 1
    let ok = line(0, "/P1/A1/S1", c, &["0", "0", "100", "10"]);
    let with = |bad: String| format!("{h}{ok}{bad}");
    let at = |e: &str, l: usize| e.starts_with(&format!("m/plant.mtg:{l}:"));
    assert!(err("").contains("no `MTG:` section"));
    assert!(err("Ünïcödé garbage, not a plant\n").contains("no `MTG:` section"));
    assert!(err("MTG:\nENTITY-CODE\tXX\n").contains("no `CLASSES:`"));
    assert!(err(&h[..h.find("MTG:").unwrap() + 2]).contains("no `MTG:`"), "truncated header");
    let e = err(&h[..h.len() - 20]);
    assert!(e.contains("ENTITY-CODE"), "truncated table header: {e}");
    let e = err(&h[..h.rfind("ENTITY").unwrap()]);
    assert!(e.contains("ENTITY-CODE"), "{e}");
    assert!(err(&h).contains("no entities"));
    let e = err(&with(line(0, "^<S2", c, &["0", "x", "200", "5"])));
    assert!(at(&e, hl + 2) && e.contains("YY"), "{e}");
    assert!(at(&err(&with(line(0, "^<S2", c, &["0", "NaN", "200", "5"]))), hl + 2));
    assert!(at(&err(&with(line(0, "^<S2", c, &["0", "1e999", "200", "5"]))), hl + 2));
    let e = err(&with(line(0, "^<S2", c, &["0", "0", "200", "-5"])));
    assert!(at(&e, hl + 2) && e.contains("> 0"), "negative diameter: {e}");
    let t = load(&with(line(0, "^<Q2", c, &["0", "0", "200", "5"]))).unwrap();
    assert!(t.warnings.iter().any(|w| w.contains(&format!("line {}: class `Q`", hl + 2))), "{:?}", t.warnings);
    let e = err(&with(line(1, "^<S2", c, &["0", "0", "200", "5"])));
    assert!(at(&e, hl + 2) && e.contains("`^`"), "caret with nothing above: {e}");
    let e = err(&format!("{h}{}", line(1, "+S2", c, &["0", "0", "200", "5"])));
    assert!(at(&e, hl + 1), "indented first row: {e}");
    let e = err(&with(line(0, "^<S2", c, &["0", "", "200", "5"])));
    assert!(at(&e, hl + 2) && e.contains("together"), "{e}");
    let e = err(&with(line(0, "^/P2", c, &["", "", "", ""])));
    assert!(at(&e, hl + 2) && e.contains("finer scale"), "{e}");
    let e = err(&with(line(0, "<S2", c, &["0", "0", "200", "5"])));
    assert!(at(&e, hl + 2) && e.contains("no entity to follow"), "{e}");
    let e = err(&with(line(0, "^<S2<", c, &["0", "0", "200", "5"])));
    assert!(at(&e, hl + 2), "{e}");
    let e = err(&format!("{h}{}", line(0, "/P1/A1/S1", c, &["", "", "", ""])));
    assert!(e.contains("no entity has XX"), "{e}");
    let bad_units = h.replace("# units: cm", "# units: furlong");
    assert!(err(&format!("{bad_units}{ok}")).contains("furlong"));
    // A comment that merely mentions units is not a units hint.
    let prose = h.replace("# units: cm", "# units unknown, see notes");
    assert!(load(&format!("{prose}{ok}{}", line(0, "^<S2", c, &["0", "0", "200", "5"])))
        .unwrap()
        .warnings
        .iter()
        .any(|w| w.contains("assumed")));
}

/// ~50k segments: a main axis, a one-segment branch every tenth segment.
fn big_mtg(n: usize) -> String {
    let c = 2;
    let mut s = header(Some("cm"), c, &XYZD);
    s.reserve(n * 40);
    for i in 0..n {
        let z = (i + 1) as f64;
        let a = i as f64 * 0.1;
        let (x, y) = (10.0 * a.cos(), 10.0 * a.sin());
        let d = format!("{:.3}", 20.0 * (1.0 - i as f64 / n as f64) + 0.5);
        if i == 0 {
            s += &line(0, "/P1/A1/S1", c, &[&format!("{x:.3}"), &format!("{y:.3}"), &format!("{z}"), &d]);
        } else if i % 10 == 0 {
            s += &line(
                1,
                &format!("+A{i}/S{i}"),
                c,
                &[&format!("{:.3}", x + 5.0), &format!("{y:.3}"), &format!("{z}"), "0.5"],
            );
        } else {
            s += &line(0, &format!("^<S{i}"), c, &[&format!("{x:.3}"), &format!("{y:.3}"), &format!("{z}"), &d]);
        }
    }
    s
}

#[test]
fn fifty_thousand_segments_load() {
    let n = 50_000;
    let text = big_mtg(n);
    let t0 = std::time::Instant::now();
    let t = load(&text).unwrap();
    eprintln!("mtg: {n} segments parsed in {:.3} s ({} nodes)", t0.elapsed().as_secs_f64(), t.graph.len());
    assert!(t.graph.len() > n / 4, "{} nodes", t.graph.len());
    // Segments shorter than their radius are merged, and the repair is reported.
    if t.graph.len() < n + 1 {
        assert!(t.warnings.iter().any(|w| w.contains("shorter than its branch radius")), "{:?}", t.warnings);
    }
}

#[test]
fn million_segment_chain_loads() {
    let n = 1_000_000;
    let mut s = header(Some("m"), 1, &["XX", "YY", "ZZ"]);
    s.reserve(n * 20);
    // 1 cm segments: longer than the 5 mm pipe-model radius, so none is merged.
    s += "/P1/A1/S0\t0\t0\t0.01\n";
    for i in 1..n {
        s += &format!("^<S{i}\t0\t0\t{}\n", (i + 1) as f64 * 0.01);
    }
    let g = load(&s).unwrap().graph;
    assert_eq!(g.len(), n + 1);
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
    fn arbitrary_tables_never_panic(rows in proptest::collection::vec("\t{0,3}\\^?([/<+][PASQ][0-9]?){1,3}(\t{0,3}-?[0-9]{0,3}){0,5}", 0..12)) {
        let s = format!("{}{}", header(None, 3, &XYZD), rows.join("\n"));
        if let Err(e) = load(&s) {
            prop_assert!(e.to_string().starts_with("m/plant.mtg"));
        }
    }

    #[test]
    fn mutated_valid_file_never_panics(pos in 0usize..2000, cut in any::<bool>(), c in any::<char>()) {
        let s = import_support::mutated_data_file("plant.mtg", pos, cut, c);
        if let Err(e) = load(&s) {
            prop_assert!(e.to_string().starts_with("m/plant.mtg"));
        }
    }
}
