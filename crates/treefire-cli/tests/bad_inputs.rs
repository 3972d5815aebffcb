//! The bad-input corpus (`tests/bad_inputs/`, manifest in its README.md and
//! `expectations.tsv`): every tree file goes through `treefire tree info` and
//! through `treefire run` with a scene that references it; every scene through
//! `treefire run`. Each must end as expected (error: exit ≠ 0 and exactly one
//! stderr line naming the file and the problem; repair: exit 0 and a warning),
//! never panic, within a time limit and a 2 GiB address-space limit
//! (`prlimit --as`). A generated 10⁶-node chain is refused the same way.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Per-file wall-clock limit.
const TIMEOUT: Duration = Duration::from_secs(60);
/// Address-space limit of each child, bytes.
const MEMORY: u64 = 2 << 30;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/bad_inputs")
}

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs the treefire binary under `prlimit --as` (when available) with a timeout.
fn treefire(args: &[&str], cwd: &Path) -> Outcome {
    let bin = env!("CARGO_BIN_EXE_treefire");
    let mut cmd = if Path::new("/usr/bin/prlimit").exists() {
        let mut c = Command::new("/usr/bin/prlimit");
        c.arg(format!("--as={MEMORY}")).arg(bin);
        c
    } else {
        Command::new(bin)
    };
    let mut child =
        cmd.args(args).current_dir(cwd).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn treefire");
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            panic!("treefire {args:?} took more than {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn expectations() -> Vec<(String, String, String)> {
    let text = std::fs::read_to_string(corpus().join("expectations.tsv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut f = l.splitn(3, '\t');
            let (a, b, c) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap_or(""));
            (a.to_string(), b.to_string(), c.to_string())
        })
        .collect()
}

/// Checks one outcome against the expectation; `name` must appear in an error.
fn check(what: &str, o: &Outcome, outcome: &str, needle: &str, name: &str) -> Result<(), String> {
    if o.stderr.contains("internal error") || o.stderr.contains("panicked") {
        return Err(format!("{what}: panicked: {}", o.stderr));
    }
    match outcome {
        "error" => {
            let lines: Vec<&str> = o.stderr.lines().collect();
            if o.code == Some(0) || o.code.is_none() {
                return Err(format!("{what}: expected a failure, got {:?}", o.code));
            }
            if lines.len() != 1 {
                return Err(format!("{what}: expected exactly one stderr line, got {}: {}", lines.len(), o.stderr));
            }
            let line = lines[0];
            if !(line.starts_with("error: ") && line.contains(name) && line.contains(needle)) {
                return Err(format!("{what}: stderr `{line}` should name `{name}` and say `{needle}`"));
            }
        }
        "repair" => {
            if o.code != Some(0) {
                return Err(format!("{what}: expected a repaired success, got {:?}: {}", o.code, o.stderr));
            }
            let all = format!("{}{}", o.stdout, o.stderr);
            if !(all.contains("warning") && all.contains(needle)) {
                return Err(format!("{what}: expected a warning saying `{needle}`: {all}"));
            }
        }
        other => return Err(format!("{what}: unknown outcome `{other}` in expectations.tsv")),
    }
    Ok(())
}

/// A two-frame scene on a coarse grid that loads `tree`.
fn scene_for(tree: &Path, dir: &Path) -> PathBuf {
    let p = dir.join("uses_tree.toml");
    let body = format!(
        "[simulation]\nduration = 0.06\n[fire]\nvelocity_resolution = 8\n[[tree]]\nfile = {:?}\n",
        tree.to_str().unwrap()
    );
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn corpus_is_complete_and_large_enough() {
    let listed: Vec<String> = expectations().into_iter().map(|e| e.0).collect();
    let mut present: Vec<String> = std::fs::read_dir(corpus())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "README.md" && n != "expectations.tsv")
        .collect();
    present.sort();
    for n in &present {
        assert!(listed.contains(n), "{n} is in tests/bad_inputs but not in expectations.tsv");
    }
    for n in &listed {
        assert!(present.contains(n), "{n} is in expectations.tsv but missing");
    }
    assert!(present.len() >= 30, "only {} files", present.len());
}

#[test]
fn every_bad_input_fails_cleanly_or_is_repaired_with_a_warning() {
    let dir = corpus();
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (name, outcome, needle) in expectations() {
        let path = dir.join(&name);
        let out = tmp.path().join("out");
        if name.starts_with("scene_") {
            let o = treefire(&["run", &name, "--out", out.to_str().unwrap(), "-q"], &dir);
            failures.extend(check(&format!("run {name}"), &o, &outcome, &needle, &name).err());
        } else {
            let o = treefire(&["tree", "info", &name], &dir);
            failures.extend(check(&format!("tree info {name}"), &o, &outcome, &needle, &name).err());
            let scene = scene_for(&path, tmp.path());
            let o = treefire(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"], &dir);
            failures.extend(check(&format!("run with {name}"), &o, &outcome, &needle, &name).err());
        }
    }
    assert!(failures.is_empty(), "{} failure(s):\n{}", failures.len(), failures.join("\n"));
}

/// A 10⁶-node chain (generated, 25 MB) is refused by the node limit in bounded
/// time and memory instead of being meshed for minutes in gigabytes.
#[test]
fn million_node_chain_is_refused_quickly() {
    use std::io::Write;
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("chain.obj");
    let mut w = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let n = 1_000_000;
    for i in 0..n {
        // 1 cm apart, 2 mm thick: no edge is short enough to be merged.
        writeln!(w, "v 0 {} 0 0.002", i as f64 * 1e-2).unwrap();
    }
    write!(w, "l").unwrap();
    for i in 1..=n {
        write!(w, " {i}").unwrap();
    }
    writeln!(w).unwrap();
    drop(w);
    let o = treefire(&["tree", "info", path.to_str().unwrap()], tmp.path());
    check("tree info chain.obj", &o, "error", "node limit", "chain.obj").unwrap();
}
