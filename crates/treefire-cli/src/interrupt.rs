//! Graceful stop of `treefire run` on SIGINT (Ctrl-C) and SIGTERM: the signal
//! only sets a flag; the run driver (`treefire::run`) asks for it between
//! frames, writes what it has (metrics.csv, summary.json marked
//! `"interrupted": true`) and the process exits with 128 + the signal number
//! (130, 143). SIGXFSZ (file size limit reached) is
//! caught too, so a write past the limit fails with an error instead of
//! killing the process before it can say what happened.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};
use signal_hook::consts::{SIGINT, SIGTERM, SIGXFSZ};

/// Flags set by the signal handlers.
pub struct StopFlags {
    int: Arc<AtomicBool>,
    term: Arc<AtomicBool>,
}

/// The signal that stopped a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopSignal {
    /// SIGINT (Ctrl-C), exit 130.
    Int,
    /// SIGTERM, exit 143.
    Term,
}

impl StopSignal {
    /// Name as in `kill -l`.
    pub fn name(self) -> &'static str {
        match self {
            StopSignal::Int => "SIGINT",
            StopSignal::Term => "SIGTERM",
        }
    }

    /// Exit status of a process stopped by this signal: 128 + its number.
    pub fn exit_code(self) -> u8 {
        match self {
            StopSignal::Int => 130,
            StopSignal::Term => 143,
        }
    }
}

/// A run stopped by a signal after writing its outputs; `main` exits with
/// [`StopSignal::exit_code`].
#[derive(Debug, thiserror::Error)]
#[error("interrupted by {} after {frames_done} of {frames} frames; wrote metrics.csv and summary.json (marked interrupted) to {out}", signal.name())]
pub struct Interrupted {
    /// Which signal.
    pub signal: StopSignal,
    /// Frames completed.
    pub frames_done: u64,
    /// Frames planned.
    pub frames: u64,
    /// The output folder.
    pub out: String,
}

impl StopFlags {
    /// Installs the handlers (SIGINT, SIGTERM set flags; SIGXFSZ is ignored).
    pub fn install() -> Result<Self> {
        let int = Arc::new(AtomicBool::new(false));
        let term = Arc::new(AtomicBool::new(false));
        signal_hook::flag::register(SIGINT, int.clone()).context("installing the SIGINT handler")?;
        signal_hook::flag::register(SIGTERM, term.clone()).context("installing the SIGTERM handler")?;
        signal_hook::flag::register(SIGXFSZ, Arc::new(AtomicBool::new(false)))
            .context("installing the SIGXFSZ handler")?;
        Ok(StopFlags { int, term })
    }

    /// The signal received so far, if any.
    pub fn requested(&self) -> Option<StopSignal> {
        if self.int.load(Ordering::Relaxed) {
            Some(StopSignal::Int)
        } else if self.term.load(Ordering::Relaxed) {
            Some(StopSignal::Term)
        } else {
            None
        }
    }
}
