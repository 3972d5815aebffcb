//! Helpers shared by the export tests: find a Python interpreter that has the
//! reader module a test needs, and run a check script with it.
//!
//! Debian's `python3-openvdb` is only importable by the system interpreter
//! (`/usr/bin/python3`); pip-installed readers (usd-core, plyfile, numpy) may
//! live in another one (`python3` on PATH, e.g. pyenv). Each test tries both.

#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// Interpreters tried, in order.
const PYTHONS: [&str; 3] = ["python3", "/usr/bin/python3", "python"];

/// The first interpreter that can import every module in `modules`, if any.
pub fn python_with(modules: &[&str]) -> Option<&'static str> {
    let imports = modules.iter().map(|m| format!("import {m}")).collect::<Vec<_>>().join("; ");
    PYTHONS
        .into_iter()
        .find(|py| Command::new(py).args(["-c", &imports]).output().map(|o| o.status.success()).unwrap_or(false))
}

/// Runs `script` with `python` and the arguments; panics with its output unless
/// it exits 0 and prints "ok" on its last line. Returns its stdout.
pub fn run_check(python: &str, script: &str, args: &[&Path]) -> String {
    let o = Command::new(python).arg("-c").arg(script).args(args).output().expect("run python");
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && stdout.trim_end().lines().last() == Some("ok"),
        "python check failed ({python}):\nstdout:\n{stdout}\nstderr:\n{stderr}"
    );
    stdout
}
