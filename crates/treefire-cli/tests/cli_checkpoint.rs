//! `treefire run --checkpoint-every S` / `--resume DIR` end to end: a run cut
//! in two (checkpoint, then resume) writes the same metrics.csv as a run that
//! never stopped — every physical column bit-identical; only the wall-clock
//! columns tf_ms, tt_ms, tc_ms differ between any two runs. Bad resumes fail
//! with one clear line.

use std::path::Path;
use std::process::{Command, Output};

fn treefire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_treefire")).args(args).output().expect("run treefire")
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A small fir lit at its base; it ignites (heat release ≥ 5 W) at about 3.6 s.
const SCENE: &str = r#"
[simulation]
dt = 0.03
duration = 4.5
seed = 7
[fire]
velocity_resolution = 20
[domain]
margin = 0.6
headroom = 0.5
[combustion]
moisture = 0.04
[[tree]]
preset = "fir"
particles = 400
seed = 7
[[emitter]]
type = "fire"
position = [0.0, 0.3, 0.0]
radius = 0.35
temperature = 1100.0
speed = 2.0
end = 20.0
[output]
interval = 0.3
"#;

/// metrics.csv without the three wall-clock columns.
fn physical_columns(dir: &Path) -> Vec<String> {
    let csv = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len()).filter(|&i| !header[i].ends_with("_ms")).collect();
    assert_eq!(keep.len() + 3, header.len());
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| v[i]).collect::<Vec<_>>().join(",")
        })
        .collect()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn checkpoint_and_resume_equal_an_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let (whole, cut) = (dir.path().join("whole"), dir.path().join("cut"));
    ok(&treefire(&["run", s(&scene), "--out", s(&whole), "-q"]));
    // 3.99 s: 133 frames, off the output interval (10 frames), after ignition.
    ok(&treefire(&["run", s(&scene), "--out", s(&cut), "--duration", "3.99", "--checkpoint-every", "1.5", "-q"]));
    assert!(cut.join("checkpoint.tfck").is_file());
    ok(&treefire(&["run", "--resume", s(&cut), "--duration", "4.5", "-q"]));
    let (a, b) = (physical_columns(&whole), physical_columns(&cut));
    assert_eq!(a.len(), 16, "a row at t = 0 and one per 0.3 s");
    let hrr: Vec<f64> = a.iter().map(|l| l.split(',').nth(4).unwrap().parse().unwrap()).collect();
    assert!(hrr.iter().take(14).any(|&q| q >= 5.0), "the tree must be burning at the checkpoint: {hrr:?}");
    assert_eq!(a, b);
    let sa: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("summary.json")).unwrap()).unwrap();
    let sb: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cut.join("summary.json")).unwrap()).unwrap();
    for k in ["ignition_time_s", "peak_mass_loss_rate_kg_s", "final_mass_fraction"] {
        assert_eq!(sa[k], sb[k], "summary {k}");
    }
    // trees.csv has no wall-clock columns: the resumed file equals the whole run's.
    let trees = |d: &Path| std::fs::read_to_string(d.join("trees.csv")).unwrap();
    assert_eq!(trees(&whole), trees(&cut));
    assert_eq!(sa["trees"], sb["trees"], "summary trees");
}

fn one_line_error(o: &Output, needle: &str) {
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(err.contains(needle) && !err.contains("panicked"), "`{needle}` not in: {err}");
}

#[test]
fn bad_resumes_fail_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let run = dir.path().join("run");
    one_line_error(&treefire(&["run", "--resume", s(&run)]), "no checkpoint.tfck");
    ok(&treefire(&["run", s(&scene), "--out", s(&run), "--duration", "0.3", "--checkpoint-every", "0.3", "-q"]));
    let other = dir.path().join("other.toml");
    std::fs::write(&other, SCENE.replace("particles = 400", "particles = 500")).unwrap();
    one_line_error(&treefire(&["run", s(&other), "--resume", s(&run)]), "another scene");
    one_line_error(
        &treefire(&["run", s(&scene), "--out", s(&run), "--checkpoint-every", "0", "-q"]),
        "--checkpoint-every",
    );
    let ck = run.join("checkpoint.tfck");
    let bytes = std::fs::read(&ck).unwrap();
    std::fs::write(&ck, &bytes[..bytes.len() / 2]).unwrap();
    one_line_error(&treefire(&["run", "--resume", s(&run)]), "damaged checkpoint");
    std::fs::write(&ck, b"not a checkpoint at all").unwrap();
    one_line_error(&treefire(&["run", "--resume", s(&run)]), "not a treefire checkpoint");
}

#[test]
fn a_killed_run_resumes_from_its_last_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let (whole, killed) = (dir.path().join("whole"), dir.path().join("killed"));
    ok(&treefire(&["run", s(&scene), "--out", s(&whole), "-q"]));
    let mut child = Command::new(env!("CARGO_BIN_EXE_treefire"))
        .args(["run", s(&scene), "--out", s(&killed), "--checkpoint-every", "0.9", "-q"])
        .spawn()
        .unwrap();
    let ck = killed.join("checkpoint.tfck");
    let start = std::time::Instant::now();
    while !ck.is_file() && start.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(ck.is_file(), "no checkpoint within 120 s");
    ok(&treefire(&["run", "--resume", s(&killed), "-q"]));
    if status.success() {
        eprintln!("note: the run finished before it could be killed");
    }
    assert_eq!(physical_columns(&whole), physical_columns(&killed));
}
