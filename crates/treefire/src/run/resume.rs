//! Continuing a run from the checkpoint in its output folder.

use std::path::{Path, PathBuf};

use crate::checkpoint::{Checkpoint, CHECKPOINT_FILE};
use crate::metrics::MetricsRow;
use crate::scene::Scene;
use crate::world::World;

use super::RunError;

/// A checkpoint to continue from ([`super::Run::resume`]).
pub struct Resume {
    /// The run's output folder (the resumed run writes there).
    pub dir: PathBuf,
    /// Its scene (from the checkpoint).
    pub scene: Scene,
    /// The state.
    pub checkpoint: Checkpoint,
}

impl Resume {
    /// Reads the checkpoint of the run in `dir`; if a scene file is given
    /// too, it must be the checkpoint's scene (durations aside).
    pub fn load(dir: &Path, scene_file: Option<&Path>) -> Result<Resume, RunError> {
        let path = dir.join(CHECKPOINT_FILE);
        if !path.is_file() {
            return Err(RunError::NoCheckpoint { dir: dir.to_path_buf() });
        }
        let checkpoint = Checkpoint::read(&path).map_err(RunError::ReadCheckpoint)?;
        let scene = checkpoint.scene(&path).map_err(RunError::ReadCheckpoint)?;
        if let Some(f) = scene_file {
            let mut given = Scene::load(f)?;
            given.simulation.duration = scene.simulation.duration;
            if given != scene {
                return Err(RunError::OtherScene { dir: dir.to_path_buf(), file: f.to_path_buf() });
            }
        }
        Ok(Resume { dir: dir.to_path_buf(), scene, checkpoint })
    }

    /// Restores the world (built from [`Resume::scene`]) and returns the rows
    /// so far. `kept` tells whether the checkpoint's moment is an output step
    /// of the continued run (an output time k·interval, or its end): if not,
    /// the extra row a finished run writes at its end is dropped, so the
    /// continued `metrics.csv` equals an uninterrupted run's.
    pub(crate) fn restore(&self, world: &mut World, kept: bool) -> Result<Vec<MetricsRow>, RunError> {
        self.checkpoint.restore(world).map_err(|source| RunError::Restore { dir: self.dir.clone(), source })?;
        let mut rows = self.checkpoint.rows.clone();
        let end_row = rows.len() > 1 && rows.last().is_some_and(|r| r.time_s == self.checkpoint.time());
        if end_row && !kept {
            rows.pop();
        }
        Ok(rows)
    }
}
