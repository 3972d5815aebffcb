//! A run's exports in a real Blender: `examples/blender/render_run.py`, run by
//! Blender as a Python module (`bpy`), imports the USD stage and the VDB
//! sequence of a short default-scene run, and renders a small Cycles CPU
//! frame in which there is fire (bright warm pixels) and a tree (bark
//! pixels); the VDB grids, the frame range and the mesh attributes are the
//! ones `docs/formats.md` documents.
//!
//! Needs a Python with `bpy` (`pip install bpy==4.5.18` into Python 3.11):
//! `TREEFIRE_BPY_PYTHON`, or `target/bpy-venv/bin/python` as `.ci/run` makes
//! it. Without one the test says so and passes.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn bpy_python() -> Option<PathBuf> {
    let candidates = std::env::var_os("TREEFIRE_BPY_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([root().join("target/bpy-venv/bin/python")]);
    candidates
        .into_iter()
        .find(|py| Command::new(py).args(["-c", "import bpy"]).output().map(|o| o.status.success()).unwrap_or(false))
}

fn field<'a>(json: &'a serde_json::Value, key: &str) -> &'a serde_json::Value {
    json.get(key).unwrap_or_else(|| panic!("no `{key}` in {json}"))
}

#[test]
fn blender_imports_and_renders_a_run() {
    let Some(py) = bpy_python() else {
        eprintln!("skipped: no Python with bpy (set TREEFIRE_BPY_PYTHON or make target/bpy-venv, see .ci/run)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let out = Command::new(env!("CARGO_BIN_EXE_treefire"))
        .args(["run", "--duration", "6", "--export", "vdb,usd", "-q", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let steps = std::fs::read_dir(run.join("vdb")).unwrap().count();
    assert!(steps >= 10, "{steps} VDB files");

    let png = dir.path().join("frame.png");
    let script = root().join("examples/blender/render_run.py");
    let frame = (steps - 2).to_string();
    let r = Command::new(&py)
        .arg(&script)
        .arg(&run)
        .arg(&png)
        .args(["--frame", &frame, "--size", "240", "180", "--samples", "8", "--check"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}\n{}", stdout, String::from_utf8_lossy(&r.stderr));
    let line = stdout.lines().find_map(|l| l.strip_prefix("render_run.py check: ")).expect("no check line");
    let check: serde_json::Value = serde_json::from_str(line).unwrap();
    assert!(png_is_image(&png), "{} not written", png.display());

    // What Blender loaded.
    let grids: Vec<String> =
        field(&check, "grids").as_array().unwrap().iter().map(|g| g[0].as_str().unwrap().to_string()).collect();
    for g in ["density", "temperature"] {
        assert!(grids.contains(&g.to_string()), "grid {g} missing: {grids:?}");
    }
    assert_eq!(field(&check, "vdb_frames").as_u64(), Some(steps as u64), "{check}");
    let frames = field(&check, "scene_frames").as_array().unwrap();
    assert_eq!(frames[0].as_i64(), Some(0), "{check}");
    assert_eq!(frames[1].as_i64(), Some(steps as i64 - 1), "USD time codes end on the last VDB file: {check}");
    let attrs: Vec<&str> =
        field(&check, "mesh_attributes").as_array().unwrap().iter().filter_map(|a| a.as_str()).collect();
    for a in ["char", "temperature"] {
        assert!(attrs.contains(&a), "mesh attribute {a} missing: {attrs:?}");
    }
    // What the frame shows: fire and bark.
    let fire = field(&check, "fire_fraction").as_f64().unwrap();
    let bark = field(&check, "bark_fraction").as_f64().unwrap();
    assert!(fire > 0.01, "too little fire in the frame: {check}");
    assert!(bark > 0.003, "too little bark in the frame: {check}");
}

fn png_is_image(p: &Path) -> bool {
    std::fs::read(p).map(|b| b.starts_with(b"\x89PNG")).unwrap_or(false)
}
