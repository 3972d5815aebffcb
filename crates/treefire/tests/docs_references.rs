//! Every reference to a section of the docs (`docs/physics.md, "Active
//! tiles"` in a comment, a doc or a scene) names a heading or a bold paragraph
//! title that exists, and every relative Markdown link in the docs points at a
//! file that exists. Sections get renamed; this keeps the pointers true.

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Headings and `**Bold title**` paragraph starts of a Markdown file, lower case.
fn sections(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines() {
        if let Some(h) = line.strip_prefix('#') {
            out.push(h.trim_start_matches('#').trim().to_lowercase());
        } else if let Some(rest) = line.strip_prefix("**") {
            if let Some(end) = rest.find("**") {
                out.push(rest[..end].trim_end_matches('.').to_lowercase());
            }
        }
    }
    out
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if p.is_dir() {
            if !matches!(name.as_str(), "target" | ".git" | "corpus" | "artifacts" | "images") {
                files(&p, out);
            }
        } else if name.ends_with(".rs") || name.ends_with(".md") || name.ends_with(".toml") {
            out.push(p);
        }
    }
}

/// `(docs/NAME.md, "Title")` pairs in `line`: the doc path, optionally a comma
/// or colon, then a quoted title.
fn section_refs(line: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("docs/") {
        let tail = &rest[i..];
        let Some(md) = tail.find(".md") else { break };
        let doc = &tail[..md + 3];
        let after = tail[md + 3..].trim_start_matches([',', ':']).trim_start();
        let after = after.strip_prefix('(').unwrap_or(after).trim_start();
        if let Some(q) = after.strip_prefix('"').or_else(|| after.strip_prefix('“')) {
            if let Some(end) = q.find(['"', '”']) {
                if doc[5..doc.len() - 3].chars().all(|c| c.is_ascii_lowercase() || c == '_') {
                    out.push((doc.to_string(), q[..end].to_string()));
                }
            }
        }
        rest = &tail[md + 3..];
    }
    out
}

#[test]
fn section_references_name_existing_sections() {
    let root = repo();
    let mut all = Vec::new();
    files(&root, &mut all);
    assert!(all.len() > 50, "found only {} files under {}", all.len(), root.display());
    let mut bad = Vec::new();
    for path in &all {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        for (n, line) in text.lines().enumerate() {
            for (doc, title) in section_refs(line) {
                let target = root.join(&doc);
                let Ok(md) = std::fs::read_to_string(&target) else {
                    bad.push(format!("{}:{}: {doc} does not exist", path.display(), n + 1));
                    continue;
                };
                let t = title.to_lowercase();
                if !sections(&md).iter().any(|s| s.contains(&t)) {
                    bad.push(format!("{}:{}: {doc} has no section \"{title}\"", path.display(), n + 1));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{} stale section references:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn relative_links_in_the_docs_resolve() {
    let root = repo();
    let mut docs: Vec<PathBuf> = ["README.md", "CHANGELOG.md", "scenes/README.md", "crates/treefire-render/README.md"]
        .map(|p| root.join(p))
        .to_vec();
    for e in std::fs::read_dir(root.join("docs")).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "md") {
            docs.push(e.path());
        }
    }
    let mut bad = Vec::new();
    for md in &docs {
        let Ok(text) = std::fs::read_to_string(md) else { continue };
        let dir = md.parent().unwrap();
        let mut rest = text.as_str();
        while let Some(i) = rest.find("](") {
            let tail = &rest[i + 2..];
            let end = tail.find(')').unwrap_or(tail.len());
            let link = tail[..end].split('#').next().unwrap_or("").split_whitespace().next().unwrap_or("");
            rest = &tail[end.min(tail.len())..];
            if link.is_empty() || link.contains("://") || link.starts_with("mailto:") {
                continue;
            }
            if !dir.join(link).exists() {
                bad.push(format!("{}: link to {link} does not resolve", md.display()));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
