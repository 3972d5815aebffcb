//! `treefire tree …` end to end: the binary on generated and real-format
//! files, and on broken ones (one clear line on stderr, non-zero exit).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn treefire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_treefire")).args(args).output().expect("run treefire")
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../treefire/tests/data").join(name)
}

fn info_json(path: &Path) -> serde_json::Value {
    let out = treefire(&["tree", "info", path.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("info --json prints one JSON object")
}

const KEYS: [&str; 12] = [
    "nodes",
    "particles",
    "elements",
    "vertices",
    "triangles",
    "leaves",
    "height_m",
    "bbox_min",
    "bbox_max",
    "wood_mass_kg",
    "surface_area_m2",
    "warnings",
];

#[test]
fn generate_then_info_on_every_preset() {
    let dir = tempfile::tempdir().unwrap();
    for (preset, particles) in [("fir", "900"), ("deciduous", "1200"), ("bush", "1300")] {
        let file = dir.path().join(format!("{preset}.json"));
        let out = treefire(&[
            "tree",
            "generate",
            "--preset",
            preset,
            "--seed",
            "4",
            "--particles",
            particles,
            "-o",
            file.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v = info_json(&file);
        for k in KEYS {
            assert!(v.get(k).is_some(), "{preset}: key {k} missing in {v}");
        }
        // Nodes whose edge is shorter than the branch radius are merged on import,
        // and tree info says how many.
        let nodes = v["nodes"].as_u64().unwrap();
        let want: u64 = particles.parse().unwrap();
        if nodes != want {
            let merged = format!("merged {} node(s) whose edge was shorter", want - nodes);
            let w = v["warnings"].to_string();
            assert!(w.contains(&merged), "{preset}: {nodes} of {want} nodes, repairs {w}");
        }
        assert_eq!(v["particles"], v["nodes"]);
        assert_eq!(v["elements"].as_u64().unwrap() + 1, v["nodes"].as_u64().unwrap());
        assert!(v["vertices"].as_u64().unwrap() > v["nodes"].as_u64().unwrap());
        assert!(v["wood_mass_kg"].as_f64().unwrap() > 0.0);
        assert!(v["height_m"].as_f64().unwrap() > 0.5);
    }
}

#[test]
fn stick_generation_honours_geometry() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("stick.json");
    let out = treefire(&[
        "tree",
        "generate",
        "--preset",
        "stick",
        "--particles",
        "5",
        "--length",
        "0.3",
        "--radius",
        "0.005",
        "--tilt",
        "0",
        "-o",
        file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = info_json(&file);
    assert_eq!(v["nodes"], 5);
    assert!((v["height_m"].as_f64().unwrap() - 0.3).abs() < 1e-4);
    let mass = v["wood_mass_kg"].as_f64().unwrap();
    // The wood mass is the branch mesh's (the run's initial mass). Its rings are
    // polygons inscribed in the circle: a hexagon holds 0.827 of the disk, and a
    // 5 mm stick has 6–8-vertex rings (docs/validation.md, "Doubts").
    let expect = std::f64::consts::PI * 0.005f64.powi(2) * 0.3 * 800.0;
    assert!(mass < expect && mass > 0.82 * expect, "{mass} vs the cylinder's {expect}");
}

#[test]
fn info_reads_treeqsm_mtg_and_obj() {
    for f in ["cyl_data_small.txt", "plant.mtg", "tree.obj", "tree.json"] {
        let v = info_json(&data(f));
        assert!(v["nodes"].as_u64().unwrap() >= 2, "{f}");
        assert!(v["triangles"].as_u64().unwrap() > 0, "{f}");
    }
    let out = treefire(&["tree", "info", data("plant.mtg").to_str().unwrap()]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("mesh vertices") && table.contains("wood mass"), "{table}");
}

#[test]
fn convert_round_trips_through_json() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("qsm.json");
    let out =
        treefire(&["tree", "convert", data("cyl_data_small.txt").to_str().unwrap(), "-o", out_file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let a = info_json(&data("cyl_data_small.txt"));
    let b = info_json(&out_file);
    assert_eq!(a["nodes"], b["nodes"]);
    assert_eq!(a["vertices"], b["vertices"]);
}

fn assert_one_line_error(out: &Output, needle: &str) {
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected, got: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(needle), "`{needle}` not in: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn broken_files_give_one_clear_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[u8], &str); 6] = [
        ("empty.json", b"", "empty.json"),
        ("trunc.json", b"{\"format\": \"treefire-tree\", \"version\": 1, \"nodes\": [", "trunc.json:1"),
        ("cyl_data_bad.txt", b"0.1\t1.0\t0\t0\t0\t0\t0\t1\t0\t0\t1\t0\t1\t0\tx\n", "cyl_data_bad.txt:1"),
        ("garbage.obj", &[0xff, 0xfe, 0x00, 0x41, 0x10, 0x80], "garbage.obj"),
        ("neg.obj", b"v 0 0 0 0.01\nv 0 1 0 -0.01\nl 1 2\n", "neg.obj"),
        ("cycle.mtg", b"CODE:\tFORM-A\nnot an mtg\n", "cycle.mtg"),
    ];
    for (name, bytes, needle) in cases {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        let out = treefire(&["tree", "info", p.to_str().unwrap()]);
        assert_one_line_error(&out, needle);
    }
    let out = treefire(&["tree", "info", dir.path().join("missing.json").to_str().unwrap()]);
    assert_one_line_error(&out, "missing.json");
    let out = treefire(&["tree", "info", dir.path().to_str().unwrap()]);
    assert_one_line_error(&out, "directory");
}

#[test]
fn unwritable_output_is_a_clear_error() {
    let out = treefire(&["tree", "generate", "--preset", "fir", "-o", "/nonexistent-dir/x/fir.json"]);
    assert_one_line_error(&out, "/nonexistent-dir/x/fir.json");
    let out = treefire(&["tree", "generate", "--preset", "oak", "-o", "/tmp/x.json"]);
    assert_one_line_error(&out, "preset");
}
