//! No data lost: a `treefire run` killed by SIGINT, SIGTERM or
//! SIGKILL at several moments leaves only complete, valid outputs (CSV with
//! consistent columns, JSON that parses, a PNG that decodes) and no temporary
//! file that could pass for an output; SIGINT/SIGTERM stop after the current
//! frame with exit 130/143 and a summary.json marked interrupted. An output
//! folder under a regular file and a full disk (RLIMIT_FSIZE via `prlimit
//! --fsize`) give one clear error line and keep the files written before.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const OUTPUTS: [&str; 5] = ["metrics.csv", "trees.csv", "summary.json", "scene.toml", "temperature_slice.png"];

fn scene(dir: &Path, duration: f32) -> PathBuf {
    let p = dir.join("long.toml");
    let body = format!(
        "[simulation]\nduration = {duration}\n[fire]\nvelocity_resolution = 8\n[[tree]]\npreset = \"stick\"\n\
         [[emitter]]\ntype = \"fire\"\nposition = [0, 0.05, 0]\nradius = 0.1\n[output]\ninterval = 0.03\n"
    );
    std::fs::write(&p, body).unwrap();
    p
}

fn spawn(args: &[&str], prefix: &[&str]) -> Child {
    let bin = env!("CARGO_BIN_EXE_treefire");
    let mut cmd = match prefix.split_first() {
        Some((p, rest)) => {
            let mut c = Command::new(p);
            c.args(rest).arg(bin);
            c
        }
        None => Command::new(bin),
    };
    cmd.args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

fn wait(child: Child, limit: Duration) -> (Option<i32>, Option<i32>, String) {
    use std::os::unix::process::ExitStatusExt;
    let started = Instant::now();
    let mut child = child;
    while child.try_wait().unwrap().is_none() {
        assert!(started.elapsed() < limit, "treefire did not stop within {limit:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
    let out = child.wait_with_output().unwrap();
    (out.status.code(), out.status.signal(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Every file in `dir` is a known output or an atomic writer's hidden temp
/// file; every output present is complete and valid. Returns the outputs found.
fn check_outputs(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            assert!(name.contains(".tmp") || name == ".treefire-write-test", "unexpected hidden file {name}");
            continue;
        }
        assert!(OUTPUTS.contains(&name.as_str()), "unexpected file {name} could pass for an output");
        let p = dir.join(&name);
        match name.as_str() {
            "metrics.csv" | "trees.csv" => {
                let text = std::fs::read_to_string(&p).unwrap();
                let mut lines = text.lines();
                let cols = lines.next().expect("header").split(',').count();
                let mut rows = 0;
                for l in lines {
                    assert_eq!(l.split(',').count(), cols, "ragged {name} row `{l}`");
                    assert!(l.split(',').all(|v| v.trim().parse::<f64>().is_ok()), "bad value in `{l}`");
                    rows += 1;
                }
                assert!(text.ends_with('\n') && rows >= 1, "{name} incomplete");
            }
            "summary.json" => {
                let _: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            }
            "scene.toml" => {
                treefire::scene::Scene::parse(&std::fs::read_to_string(&p).unwrap(), &p).unwrap();
            }
            "temperature_slice.png" => {
                let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&p).unwrap()));
                let mut r = dec.read_info().unwrap();
                let mut buf = vec![0; r.output_buffer_size().unwrap()];
                r.next_frame(&mut buf).unwrap();
            }
            _ => unreachable!(),
        }
        found.push(name);
    }
    found
}

fn wait_for(path: &Path, limit: Duration) {
    let started = Instant::now();
    while !path.exists() {
        assert!(started.elapsed() < limit, "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn killed_runs_leave_only_valid_files() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene(tmp.path(), 600.0);
    // Delays after metrics.csv first appears, ms (fixed "random" moments).
    let delays = [0u64, 37, 160, 450, 1100];
    for (k, (signal, code)) in [("INT", Some(130)), ("TERM", Some(143)), ("KILL", None)].into_iter().enumerate() {
        for (j, d) in delays.iter().enumerate() {
            let out = tmp.path().join(format!("out-{k}-{j}"));
            let child = spawn(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"], &[]);
            let pid = child.id().to_string();
            wait_for(&out.join("metrics.csv"), Duration::from_secs(60));
            std::thread::sleep(Duration::from_millis(*d));
            assert!(Command::new("kill").args([&format!("-{signal}"), &pid]).status().unwrap().success());
            let (status, sig, stderr) = wait(child, Duration::from_secs(60));
            let found = check_outputs(&out);
            match code {
                Some(c) => {
                    assert_eq!(status, Some(c), "SIG{signal} after {d} ms: {stderr}");
                    assert_eq!(stderr.lines().count(), 1, "{stderr}");
                    assert!(stderr.contains("interrupted by SIG"), "{stderr}");
                    let s: serde_json::Value =
                        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
                    assert_eq!(s["interrupted"], true);
                    assert!(found.contains(&"metrics.csv".to_string()));
                }
                None => assert_eq!(sig, Some(9), "SIGKILL: {stderr}"),
            }
        }
    }
}

#[test]
fn a_finished_run_writes_every_output_validly() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene(tmp.path(), 0.3);
    let out = tmp.path().join("out");
    let (code, _, stderr) = wait(
        spawn(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"], &[]),
        Duration::from_secs(120),
    );
    assert_eq!(code, Some(0), "{stderr}");
    let mut found = check_outputs(&out);
    found.sort();
    assert_eq!(found, ["metrics.csv", "scene.toml", "summary.json", "temperature_slice.png", "trees.csv"]);
}

#[test]
fn output_folder_under_a_file_is_one_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene(tmp.path(), 0.3);
    let file = tmp.path().join("a_file");
    std::fs::write(&file, b"x").unwrap();
    let out = file.join("out");
    let (code, _, stderr) = wait(
        spawn(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"], &[]),
        Duration::from_secs(60),
    );
    assert_eq!(code, Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("a_file/out") && stderr.contains("cannot create output folder"), "{stderr}");
}

#[test]
fn full_disk_is_one_clear_error_and_keeps_earlier_outputs() {
    if !Path::new("/usr/bin/prlimit").exists() {
        eprintln!("skipped: no /usr/bin/prlimit");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene(tmp.path(), 30.0);
    let out = tmp.path().join("out");
    // Files may grow to 6 kB: scene.toml fits, metrics.csv outgrows it.
    let (code, sig, stderr) = wait(
        spawn(
            &["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"],
            &["/usr/bin/prlimit", "--fsize=6000"],
        ),
        Duration::from_secs(120),
    );
    assert_eq!((code, sig), (Some(1), None), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("metrics.csv: cannot write") && stderr.contains("large"), "{stderr}");
    let found = check_outputs(&out);
    assert!(found.contains(&"metrics.csv".to_string()) && found.contains(&"scene.toml".to_string()), "{found:?}");
    assert!(!std::fs::read_dir(&out).unwrap().any(|e| e.unwrap().file_name().to_string_lossy().contains(".tmp")));
}
