//! The crate's source files import each other in layers, never in a circle:
//! a file's `crate::…` and `super::…` paths (outside comments and its test
//! module) name the files it depends on, and that graph has no cycle.
//! A child module's `x/avx2.rs` or `x/tests.rs` may use its parent freely.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Module path (`fluid/advect`) → file.
fn modules(dir: &Path, prefix: &str, out: &mut BTreeMap<String, PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if p.is_dir() {
            modules(&p, &format!("{prefix}{name}/"), out);
        } else if let Some(stem) = name.strip_suffix(".rs") {
            let m = match stem {
                "mod" | "lib" => prefix.trim_end_matches('/').to_string(),
                s => format!("{prefix}{s}"),
            };
            out.insert(m, p);
        }
    }
}

/// The code of a file without comments and without its `#[cfg(test)] mod tests`.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap_or(text);
    text.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// The longest module path among `mods` that `parts` starts with.
fn resolve(mods: &BTreeMap<String, PathBuf>, parts: &[&str]) -> Option<String> {
    (1..=parts.len()).rev().map(|k| parts[..k].join("/")).find(|m| mods.contains_key(m))
}

fn idents_after<'a>(code: &'a str, key: &str) -> Vec<&'a str> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(key) {
        let before = rest[..i].chars().next_back();
        let tail = &rest[i + key.len()..];
        let end = tail.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':')).unwrap_or(tail.len());
        if !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            out.push(tail[..end].trim_end_matches(':'));
        }
        rest = &tail[end..];
    }
    out
}

fn dependencies(mods: &BTreeMap<String, PathBuf>) -> BTreeMap<String, Vec<String>> {
    let mut deps = BTreeMap::new();
    for (m, path) in mods {
        let c = code(&std::fs::read_to_string(path).unwrap());
        // `super` of `a/b` is `a`, whether `a/b` is `a/b.rs` or `a/b/mod.rs`.
        let parts: Vec<&str> = m.split('/').filter(|s| !s.is_empty()).collect();
        let parent = &parts[..parts.len().saturating_sub(1)];
        let mut d: Vec<String> = Vec::new();
        for p in idents_after(&c, "crate::") {
            let parts: Vec<&str> = p.split("::").collect();
            d.extend(resolve(mods, &parts));
        }
        for p in idents_after(&c, "super::") {
            let mut parts: Vec<&str> = parent.to_vec();
            parts.extend(p.split("::"));
            d.extend(resolve(mods, &parts));
        }
        // A child may use its parent (and the parent's other items) freely.
        d.retain(|t| t != m && !m.starts_with(&format!("{t}/")) && !t.is_empty());
        d.sort();
        d.dedup();
        deps.insert(m.clone(), d);
    }
    deps
}

/// A cycle of the graph, if any (depth-first search).
fn cycle(deps: &BTreeMap<String, Vec<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        deps: &BTreeMap<String, Vec<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for t in deps.get(n).into_iter().flatten() {
            match state.get(t.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == t).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(t.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(t, deps, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in deps.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, deps, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn no_file_imports_in_a_circle() {
    let mut mods = BTreeMap::new();
    modules(&src(), "", &mut mods);
    assert!(mods.len() > 100, "found {} modules", mods.len());
    let deps = dependencies(&mods);
    assert!(deps["world"].contains(&"metrics".to_string()), "the scan finds no imports: {:?}", deps["world"]);
    if let Some(c) = cycle(&deps) {
        panic!("files import each other in a circle: {}", c.join(" → "));
    }
}

#[test]
fn the_scan_sees_a_circle() {
    let mut deps = BTreeMap::new();
    deps.insert("a".to_string(), vec!["b".to_string()]);
    deps.insert("b".to_string(), vec!["c".to_string()]);
    deps.insert("c".to_string(), vec!["a".to_string()]);
    assert_eq!(cycle(&deps).unwrap().len(), 4);
    deps.insert("c".to_string(), vec![]);
    assert!(cycle(&deps).is_none());
}
