//! `trees.csv` of `treefire run`: one row per tree per output step
//! ([`treefire::metrics::TreeRow`]), and the per-tree part of `summary.json`.

use std::path::Path;

use treefire::metrics::{TreeRow, TREES_HEADER};
use treefire::scene::Scene;

/// `trees.csv` text of `rows`.
pub fn trees_csv(rows: &[TreeRow]) -> String {
    let mut csv = format!("{TREES_HEADER}\n");
    for r in rows {
        push_row(&mut csv, r);
    }
    csv
}

/// Appends one row and its newline.
pub fn push_row(csv: &mut String, r: &TreeRow) {
    csv.push_str(&r.to_csv());
    csv.push('\n');
}

/// What each `[[tree]]` of the scene is: its `preset` or its `file`
/// (a tree with neither is the generator's default, `deciduous`).
pub fn tree_sources(scene: &Scene) -> Vec<String> {
    scene
        .trees
        .iter()
        .map(|t| match (&t.preset, &t.file) {
            (Some(p), _) => p.clone(),
            (None, Some(f)) => f.display().to_string(),
            (None, None) => "deciduous".to_string(),
        })
        .collect()
}

/// A resumed run's tree rows so far: the rows of `DIR/trees.csv` up to the
/// last restored metrics row's time `until_s` (the file may be ahead of the
/// checkpoint). Empty if the folder has no `trees.csv` (written by an older
/// treefire); unreadable lines are skipped.
pub fn resumed_tree_rows(dir: &Path, until_s: f64) -> Vec<TreeRow> {
    let Ok(text) = std::fs::read_to_string(dir.join("trees.csv")) else { return Vec::new() };
    // Times are written with 3 decimals.
    text.lines().skip(1).filter_map(TreeRow::from_csv).filter(|r| r.time_s <= until_s + 5e-4).collect()
}
