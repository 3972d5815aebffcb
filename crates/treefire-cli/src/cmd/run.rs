//! `treefire run [SCENE] [--out DIR] [--duration S]`: a headless run. The
//! arguments become a [`treefire::run::Run`]; this module prints what the
//! driver reports (warnings, the start line, progress, the result) and turns
//! its end into the exit status (a signal: 128 + its number; a blow-up: 1).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use treefire::metrics::MetricsRow;
use treefire::run::{Observer, Outcome, PlotError, Resume, Run, RunOptions};
use treefire::scene::{Scene, UpAxis};
use treefire::world::World;
use treefire::world_builder::default_scene;

use crate::interrupt::{Interrupted, StopFlags, StopSignal};
use crate::progress::Progress;

mod plots;

#[derive(Args, Clone)]
pub struct RunArgs {
    /// Scene file (TOML). Without it, the built-in default scene: a generated tree lit at its base.
    pub scene: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "treefire-out")]
    pub out: PathBuf,
    /// Simulated seconds (overrides the scene's simulation.duration).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f32>,
    /// No progress bar or lines on stderr.
    #[arg(long, short)]
    pub quiet: bool,
    /// Exports written at each output step, comma separated: vdb,usd,ply,npy,state,plots
    /// (replaces the scene's output.export; docs/formats.md "Exports").
    #[arg(long, value_name = "LIST")]
    pub export: Option<String>,
    /// Up axis of the USD stage: y (as simulated) or z (Blender); replaces the scene's output.up_axis.
    #[arg(long, value_name = "AXIS", value_parser = ["y", "z"])]
    pub up: Option<String>,
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
}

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

impl RunArgs {
    /// `treefire run SCENE --out DIR --quiet`.
    pub fn quiet(scene: &Path, out: &Path) -> Self {
        RunArgs {
            scene: Some(scene.to_path_buf()),
            out: out.to_path_buf(),
            duration: None,
            quiet: true,
            export: None,
            up: None,
            checkpoint: CheckpointArgs::default(),
        }
    }
}

/// The CLI's side of a run: stderr, the progress bar, signals, the plots
/// export and the test fault hook.
struct Cli {
    quiet: bool,
    stop: StopFlags,
    stopped_by: Option<StopSignal>,
    progress: Option<Progress>,
}

impl Observer for Cli {
    fn warning(&mut self, text: &str) {
        eprintln!("warning: {text}");
    }

    fn started(&mut self, world: &World, frames: u64, dt: f32) {
        if !self.quiet {
            let counts = world.counts();
            eprintln!(
                "treefire run: {} tree(s), {} particles, {} vertices, {} leaves; fire grid {}; {frames} frames of {dt} s",
                world.trees.len(),
                counts[0],
                counts[1],
                counts[2],
                grid_text(world.fluid.domain())
            );
        }
    }

    fn after_step(&mut self, world: &mut World) {
        crate::fault::inject(world);
    }

    fn frame_done(&mut self, frame: u64, row: &MetricsRow) {
        if let Some(p) = &mut self.progress {
            p.update(frame, row);
        }
    }

    fn should_stop(&mut self) -> Option<String> {
        self.stopped_by = self.stop.requested();
        self.stopped_by.map(|s| s.name().to_string())
    }

    fn write_plots(&mut self, dir: &Path, rows: &[MetricsRow]) -> Result<(), PlotError> {
        plots::write_plots(dir, rows).map_err(Into::into)
    }
}

/// What a run starts from.
enum From {
    Checkpoint(Resume),
    Scene(Scene),
}

pub fn run(args: &RunArgs) -> Result<()> {
    let scene_name = args.scene.clone().unwrap_or_else(|| PathBuf::from("default scene"));
    // A checkpoint to resume, or the scene to start.
    let from = match &args.checkpoint.resume {
        Some(dir) => From::Checkpoint(Resume::load(dir, args.scene.as_deref())?),
        None => From::Scene(match &args.scene {
            Some(p) => Scene::load(p)?,
            None => default_scene(),
        }),
    };
    let options = RunOptions {
        out: args.out.clone(),
        scene_name,
        duration: args.duration,
        export: args
            .export
            .as_ref()
            .map(|list| list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()),
        checkpoint_every: args.checkpoint.checkpoint_every,
        up_axis: args.up.as_deref().map(|a| if a == "z" { UpAxis::Z } else { UpAxis::Y }),
    };
    let mut cli = Cli { quiet: args.quiet, stop: StopFlags::install()?, stopped_by: None, progress: None };
    let run = match from {
        From::Checkpoint(r) => Run::resume(r, &options, &mut cli)?,
        From::Scene(s) => Run::start(s, &options, &mut cli)?,
    };
    let out = run.out().to_path_buf();
    cli.progress = Some(Progress::new(args.quiet, run.frames()));
    let started = Instant::now();
    let outcome = run.run_to_end(&mut cli);
    if let Some(p) = &cli.progress {
        p.finish();
    }
    match outcome? {
        Outcome::Finished(summary) => {
            if !args.quiet {
                eprintln!(
                    "done in {:.1} s: ignition {}, flame-out {}, final mass {:.1} %; wrote {}",
                    started.elapsed().as_secs_f64(),
                    seconds_or_never(summary.ignition_time_s),
                    seconds_or_never(summary.flame_out_time_s),
                    summary.final_mass_fraction * 100.0,
                    out.display()
                );
            }
            Ok(())
        }
        Outcome::Interrupted(i) => Err(Interrupted {
            signal: cli.stopped_by.unwrap_or(StopSignal::Int),
            frames_done: i.frames_done,
            frames: i.frames,
            out: i.out.display().to_string(),
        }
        .into()),
        Outcome::BlewUp(b) => Err(b.into()),
    }
}

/// `24 x 48 x 28 cells of 0.050 m` (scalars upsampled 2x), for the user.
pub(crate) fn grid_text(d: &treefire::fluid::FluidDomain) -> String {
    let up = if d.upsample > 1 { format!(", scalars {}x finer", d.upsample) } else { String::new() };
    format!("{} x {} x {} cells of {:.3} m{up}", d.dims.nx, d.dims.ny, d.dims.nz, d.dx)
}

/// `3.57 s`, or `never` for an event that did not happen.
fn seconds_or_never(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_string(), |t| format!("{t:.2} s"))
}
