//! A run whose state blew up (`treefire::health`): keep what was written,
//! mark the summary as failed, say where in one line, exit non-zero.

use std::path::Path;

use anyhow::Result;
use treefire::export::{write_atomic, Exporter};
use treefire::health::Blowup;
use treefire::metrics::{summarize, summarize_trees, MetricsRow, TreeRow, DEFAULT_FLAME_THRESHOLD_W};
use treefire::scene::Scene;

/// The error `main` prints for a blown-up run (one line).
#[derive(Debug, thiserror::Error)]
#[error("{blowup}; stopped after {frames_done} of {frames} frames, kept the {rows} output steps before it in {out} (summary.json marked failed)")]
pub struct BlewUp {
    pub blowup: Blowup,
    pub frames_done: u64,
    pub frames: u64,
    pub rows: usize,
    pub out: String,
}

/// Rewrites metrics.csv and trees.csv with every row written so far (all of
/// them checked before they were written), closes the exports (the USD stage
/// holds the frames before the blow-up), writes summary.json with `"failed":
/// true` and the failure, and returns [`BlewUp`].
pub fn finish_failed(
    out: &Path,
    (rows, tree_rows): (&[MetricsRow], &[TreeRow]),
    exporter: Exporter,
    (initial_mass, counts, tree_initial_mass, scene): (f64, [usize; 3], &[f64], &Scene),
    blowup: Blowup,
    frames: u64,
) -> Result<()> {
    write_atomic(&out.join("metrics.csv"), crate::run_checkpoint::metrics_csv(rows).as_bytes())?;
    write_atomic(&out.join("trees.csv"), crate::run_trees::trees_csv(tree_rows).as_bytes())?;
    exporter.finish()?;
    let mut summary = summarize(rows, DEFAULT_FLAME_THRESHOLD_W, initial_mass, counts);
    summary.trees = summarize_trees(
        tree_rows,
        DEFAULT_FLAME_THRESHOLD_W,
        tree_initial_mass,
        &crate::run_trees::tree_sources(scene),
    );
    let frames_done = blowup.frame.saturating_sub(1);
    let mut json = serde_json::to_value(&summary)?;
    if let Some(obj) = json.as_object_mut() {
        obj.insert("failed".into(), true.into());
        obj.insert("failure".into(), serde_json::to_value(&blowup)?);
        obj.insert("failure_message".into(), blowup.to_string().into());
        obj.insert("frames_done".into(), frames_done.into());
        obj.insert("frames_planned".into(), frames.into());
    }
    write_atomic(&out.join("summary.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    Err(BlewUp { blowup, frames_done, frames, rows: rows.len(), out: out.display().to_string() }.into())
}
