//! `treefire run` per-tree outputs: `trees.csv` and summary.json's `"trees"`.
//! Two sticks, only tree 0 under a fire emitter: tree 0 ignites, tree 1 never
//! does, and the per-tree heat release and masses add up to metrics.csv's.

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// Two 1 m apart sticks; the emitter reaches tree 0 only. Tree 0 ignites
/// (own heat release ≥ 5 W) at about 4.1 s.
const SCENE: &str = r#"
[simulation]
duration = 8.0
[fire]
velocity_resolution = 12
[[tree]]
preset = "stick"
[[tree]]
preset = "stick"
position = [1.0, 0.0, 0.0]
[[emitter]]
type = "fire"
position = [0, 0.05, 0]
radius = 0.1
temperature = 1100.0
[output]
interval = 0.3
"#;

/// Rows of a CSV file as column name → value maps.
fn read_csv(p: &Path) -> Vec<HashMap<String, f64>> {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), header.len(), "ragged row {l}");
            assert!(v.iter().all(|x| x.is_finite()), "non-finite value in {l}");
            header.iter().cloned().zip(v).collect()
        })
        .collect()
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-5 * a.abs().max(b.abs()) + 1e-12, "{what}: trees sum to {a}, world has {b}");
}

#[test]
fn only_the_lit_tree_ignites_and_trees_sum_to_the_world() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("two.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_treefire"))
        .args(["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let world = read_csv(&out.join("metrics.csv"));
    let trees = read_csv(&out.join("trees.csv"));
    assert_eq!(trees.len(), 2 * world.len(), "one row per tree per metrics row");
    for (i, w) in world.iter().enumerate() {
        let pair = &trees[2 * i..2 * i + 2];
        for (k, r) in pair.iter().enumerate() {
            assert_eq!(r["tree"], k as f64);
            assert!((r["time_s"] - w["time_s"]).abs() < 1e-9, "same times as metrics.csv");
            assert!((0.0..=1.0).contains(&r["burning_fraction"]));
        }
        let sum = |c: &str| pair.iter().map(|r| r[c]).sum::<f64>();
        close(sum("heat_release_rate_w"), w["heat_release_rate_w"], "heat release");
        close(sum("wood_mass_kg"), w["wood_mass_kg"], "wood mass");
        close(sum("leaf_mass_kg"), w["leaf_mass_kg"], "leaf mass");
        close(sum("mass_loss_rate_kg_s"), w["mass_loss_rate_kg_s"], "mass-loss rate");
    }
    assert!(trees.iter().filter(|r| r["tree"] == 1.0).all(|r| r["heat_release_rate_w"] < 5.0));

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let t = summary["trees"].as_array().expect("summary.json has a trees array");
    assert_eq!(t.len(), 2);
    assert_eq!(t[0]["source"], "stick");
    let ignition = t[0]["ignition_time_s"].as_f64().expect("tree 0 ignites");
    assert!(ignition > 0.0 && ignition < 8.0, "{ignition}");
    assert_eq!(t[0]["ignition_time_s"], summary["ignition_time_s"], "tree 0 alone lights the scene");
    assert!(t[1]["ignition_time_s"].is_null(), "tree 1 must never ignite: {}", t[1]);
    assert!(t[0]["peak_heat_release_rate_w"].as_f64().unwrap() >= 5.0);
    assert!(t[0]["final_mass_fraction"].as_f64().unwrap() < 1.0);
    assert_eq!(t[1]["final_mass_fraction"], 1.0);
}
