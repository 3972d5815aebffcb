//! `treefire run --checkpoint-every S` and `--resume DIR`: the CLI side of
//! [`treefire::checkpoint`]. The run loop calls [`Checkpointer::after_frame`];
//! a resumed run rebuilds the world from the checkpoint's scene, restores its
//! state and rows, and continues with the next frame.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use treefire::checkpoint::{Checkpoint, CHECKPOINT_FILE};
use treefire::metrics::{MetricsRow, METRICS_HEADER};
use treefire::scene::Scene;
use treefire::world::World;

/// Checkpoint options of `treefire run`.
#[derive(Args, Clone, Debug, Default)]
pub struct CheckpointArgs {
    /// Write the full simulation state to OUT/checkpoint.tfck every S simulated seconds (and at the end).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub checkpoint_every: Option<f32>,
    /// Continue the run whose output folder DIR holds a checkpoint.tfck; outputs go to DIR.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
}

/// A checkpoint to continue from.
pub struct Resume {
    /// The run's output folder.
    pub dir: PathBuf,
    /// Its scene (from the checkpoint).
    pub scene: Scene,
    /// The state.
    pub checkpoint: Checkpoint,
}

impl Resume {
    /// Reads `--resume DIR`'s checkpoint; if a scene file is given too, it
    /// must be the checkpoint's scene (durations aside).
    pub fn load(args: &CheckpointArgs, scene_file: Option<&Path>) -> Result<Option<Resume>> {
        let Some(dir) = &args.resume else { return Ok(None) };
        let path = dir.join(CHECKPOINT_FILE);
        if !path.is_file() {
            bail!("--resume {}: no {CHECKPOINT_FILE} there (run with --checkpoint-every S first)", dir.display());
        }
        let checkpoint = Checkpoint::read(&path).context("--resume")?;
        let scene = checkpoint.scene(&path).context("--resume")?;
        if let Some(f) = scene_file {
            let mut given = Scene::load(f)?;
            given.simulation.duration = scene.simulation.duration;
            if given != scene {
                bail!(
                    "--resume {}: the checkpoint was written for another scene than {} (omit the scene to use the checkpoint's own)",
                    dir.display(),
                    f.display()
                );
            }
        }
        Ok(Some(Resume { dir: dir.clone(), scene, checkpoint }))
    }

    /// Restores the world (built from [`Resume::scene`]) and returns the rows
    /// so far. `every` is the output interval in frames, `frames` the frame
    /// count of the continued run: the extra row a finished run writes at its
    /// last frame is dropped when that frame is off the output interval and
    /// the run goes on, so the continued `metrics.csv` equals an uninterrupted run's.
    pub fn restore(&self, world: &mut World, every: u64, frames: u64) -> Result<Vec<MetricsRow>> {
        self.checkpoint.restore(world).with_context(|| format!("--resume {}", self.dir.display()))?;
        let mut rows = self.checkpoint.rows.clone();
        let f = self.checkpoint.frame();
        let end_row = rows.len() > 1 && rows.last().is_some_and(|r| r.time_s == self.checkpoint.time());
        if end_row && !f.is_multiple_of(every.max(1)) && frames > f {
            rows.pop();
        }
        Ok(rows)
    }
}

/// `metrics.csv` text of `rows`.
pub fn metrics_csv(rows: &[MetricsRow]) -> String {
    let mut csv = format!("{METRICS_HEADER}\n");
    for r in rows {
        csv.push_str(&r.to_csv());
        csv.push('\n');
    }
    csv
}

/// Writes a checkpoint every so many frames.
pub struct Checkpointer {
    every: Option<u64>,
    last: u64,
    path: PathBuf,
}

impl Checkpointer {
    /// From `--checkpoint-every S` with time step `dt` (s), into `out`.
    pub fn new(args: &CheckpointArgs, dt: f32, frames: u64, out: &Path) -> Result<Self> {
        let every = Self::check(args, dt)?;
        Ok(Checkpointer { every, last: frames, path: out.join(CHECKPOINT_FILE) })
    }

    /// Checks `--checkpoint-every` against the time step `dt` (s): frames between checkpoints.
    pub fn check(args: &CheckpointArgs, dt: f32) -> Result<Option<u64>> {
        Ok(match args.checkpoint_every {
            None => None,
            Some(s) if s.is_finite() && s >= dt && s <= 1e6 => Some(((s / dt).round() as u64).max(1)),
            Some(s) => bail!("--checkpoint-every {s}: must be between the time step ({dt} s) and 1e6 s"),
        })
    }

    /// After frame `f` (its metrics row, if any, already in `rows`): writes the
    /// checkpoint when due, and after the last frame.
    pub fn after_frame(&self, f: u64, world: &mut World, scene: &Scene, rows: &[MetricsRow]) -> Result<()> {
        let Some(every) = self.every else { return Ok(()) };
        if f.is_multiple_of(every) || f == self.last {
            Checkpoint::capture(world, scene, rows).write(&self.path)?;
        }
        Ok(())
    }
}
