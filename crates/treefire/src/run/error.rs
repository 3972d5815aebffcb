//! Why a run could not start or go on, and the failure of a run whose state
//! blew up. Every message is one line naming the file, option or field.

use std::path::PathBuf;

use crate::checkpoint::{CheckpointError, CHECKPOINT_FILE};
use crate::export::npy::ExportError;
use crate::export::{UnknownExport, WriteError};
use crate::health::Blowup;
use crate::scene::SceneError;
use crate::world_builder::BuildError;

/// The error of a plots writer ([`super::Observer::write_plots`]).
pub type PlotError = Box<dyn std::error::Error + Send + Sync>;

/// Why a run could not start, go on or write its outputs.
///
/// Options are named as the `treefire run` flags that set them
/// (`--duration`, `--export`, `--checkpoint-every`, `--resume`).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The folder to resume has no checkpoint.
    #[error("--resume {}: no {CHECKPOINT_FILE} there (run with --checkpoint-every S first)", dir.display())]
    NoCheckpoint {
        /// The folder.
        dir: PathBuf,
    },
    /// The checkpoint to resume from could not be read, or its scene not parsed.
    #[error("--resume")]
    ReadCheckpoint(#[source] CheckpointError),
    /// The scene given with a resume is not the checkpoint's scene.
    #[error(
        "--resume {}: the checkpoint was written for another scene than {} (omit the scene to use the checkpoint's own)",
        dir.display(),
        file.display()
    )]
    OtherScene {
        /// The folder resumed.
        dir: PathBuf,
        /// The scene file given.
        file: PathBuf,
    },
    /// The checkpoint does not fit the world built from its scene.
    #[error("--resume {}", dir.display())]
    Restore {
        /// The folder resumed.
        dir: PathBuf,
        /// What did not fit.
        #[source]
        source: CheckpointError,
    },
    /// A scene file could not be loaded.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The duration override makes the scene invalid.
    #[error("--duration")]
    Duration(#[source] SceneError),
    /// An unknown export name.
    #[error("--export")]
    Export(#[source] UnknownExport),
    /// The checkpoint interval is out of range.
    #[error("--checkpoint-every {seconds}: must be between the time step ({dt} s) and 1e6 s")]
    CheckpointEvery {
        /// The interval given, s.
        seconds: f32,
        /// The scene's time step, s.
        dt: f32,
    },
    /// The output folder cannot be created or written.
    #[error("{}: {what}", path.display())]
    OutDir {
        /// The folder.
        path: PathBuf,
        /// `cannot create output folder` or `output folder is not writable`.
        what: &'static str,
        /// The file-system error.
        #[source]
        source: std::io::Error,
    },
    /// The scene could not be turned into a world.
    #[error("{scene}")]
    Build {
        /// The scene's file (or `default scene`).
        scene: String,
        /// Why.
        #[source]
        source: BuildError,
    },
    /// An output file could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// An export could not be written.
    #[error(transparent)]
    Output(#[from] ExportError),
    /// The checkpoint could not be written.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The front end's plots writer failed.
    #[error(transparent)]
    Plots(PlotError),
    /// A summary could not be serialised.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The run already ended (its state blew up).
    #[error("the run has ended (its state blew up)")]
    Ended,
    /// `finish` was called with frames still to step.
    #[error("{0} frames left: step them, or stop the run")]
    FramesLeft(u64),
}

/// A run whose state blew up (one line): it kept the output steps before the
/// blow-up and marked `summary.json` failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{blowup}; stopped after {frames_done} of {frames} frames, kept the {rows} output steps before it in {out} (summary.json marked failed)")]
pub struct BlewUp {
    /// Where the state stopped being physical.
    pub blowup: Blowup,
    /// Frames completed before the one that blew up.
    pub frames_done: u64,
    /// Frames planned.
    pub frames: u64,
    /// Output steps kept.
    pub rows: usize,
    /// The output folder.
    pub out: String,
}
