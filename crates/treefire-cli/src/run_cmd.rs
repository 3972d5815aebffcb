//! `treefire run [SCENE] [--out DIR] [--duration S]`: a headless run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use treefire::export::{write_atomic, ExportSet, Exporter};
use treefire::metrics::{push_tree_rows, summarize, summarize_trees, MetricsRow, TreeRow, DEFAULT_FLAME_THRESHOLD_W};
use treefire::scene::Scene;
use treefire::world::World;
use treefire::world_builder::default_scene;

use crate::run_checkpoint::{metrics_csv, Checkpointer, Resume};
use crate::run_trees::{push_row, resumed_tree_rows, tree_sources, trees_csv};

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
    #[command(flatten)]
    pub checkpoint: crate::run_checkpoint::CheckpointArgs,
}

pub fn run(args: &RunArgs) -> Result<()> {
    let resume = Resume::load(&args.checkpoint, args.scene.as_deref())?;
    let args = &resume.as_ref().map_or_else(|| args.clone(), |r| RunArgs { out: r.dir.clone(), ..args.clone() });
    let mut scene = match (&resume, &args.scene) {
        (Some(r), _) => r.scene.clone(),
        (None, Some(p)) => Scene::load(p)?,
        (None, None) => default_scene(),
    };
    if let Some(d) = args.duration {
        scene.simulation.duration = d;
        let path = args.scene.clone().unwrap_or_else(|| PathBuf::from("default scene"));
        scene.validate(&path).context("--duration")?;
    }
    if let Some(list) = &args.export {
        scene.output.export = list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
    }
    let exports = ExportSet::parse(&scene.output.export).context("--export")?;
    // Every option refused before any work or output.
    crate::run_checkpoint::Checkpointer::check(&args.checkpoint, scene.simulation.dt)?;
    prepare_out_dir(&args.out)?;
    let stop = crate::interrupt::StopFlags::install()?;
    let scene_name = args.scene.as_deref().unwrap_or(Path::new("default scene")).display().to_string();
    let built = World::from_scene(&scene).with_context(|| scene_name.clone())?;
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    let mut world = built.world;
    write_atomic(&args.out.join("scene.toml"), scene.to_toml().as_bytes())?;

    let dt = scene.simulation.dt;
    let frames = (scene.simulation.duration / dt).round() as u64;
    let every = ((scene.output.interval / dt).round() as u64).max(1);
    let initial_mass = world.initial_mass();
    let counts = world.counts();
    let tree_initial_mass: Vec<f64> = world.trees.iter().map(|t| t.initial_mass()).collect();
    if !args.quiet {
        eprintln!(
            "treefire run: {} tree(s), {} particles, {} vertices, {} leaves; fire grid {}; {frames} frames of {dt} s",
            world.trees.len(),
            counts[0],
            counts[1],
            counts[2],
            grid_text(world.fluid.domain())
        );
    }
    let mut rows: Vec<MetricsRow> = match &resume {
        Some(r) => r.restore(&mut world, every, frames)?,
        None => vec![world.metrics()],
    };
    let mut tree_rows: Vec<TreeRow> = Vec::new();
    match &resume {
        Some(r) => tree_rows = resumed_tree_rows(&r.dir, &rows),
        None => push_tree_rows(&world, &mut tree_rows),
    }
    let checkpointer = Checkpointer::new(&args.checkpoint, dt, frames, &args.out)?;
    let mut csv = metrics_csv(&rows);
    let mut tcsv = trees_csv(&tree_rows);
    write_atomic(&args.out.join("metrics.csv"), csv.as_bytes())?;
    write_atomic(&args.out.join("trees.csv"), tcsv.as_bytes())?;
    let mut exporter = Exporter::new(&world, exports, &args.out, every as f64 * dt as f64)?;
    if resume.is_some() {
        // Exports go on numbering after the output steps already written; the
        // USD stage of a resumed run holds only the resumed part.
        exporter.start_at(rows.len());
    } else {
        exporter.write_step(&world)?;
    }
    let mut progress = crate::progress::Progress::new(args.quiet, frames);
    let started = Instant::now();
    let mut stopped = None;
    let mut last_csv_write = Instant::now();
    for f in world.frame + 1..=frames {
        if let Some(signal) = stop.requested() {
            stopped = Some((signal, f - 1));
            break;
        }
        world.step(dt);
        crate::fault::inject(&mut world);
        let output_step = f.is_multiple_of(every) || f == frames;
        // Every frame the rods and surfaces, before output the fire grids too:
        // a blown-up state stops the run before it reaches any file.
        let health = if output_step { world.check_state_full() } else { world.check_state() };
        if let Err(blowup) = health {
            progress.finish();
            return crate::blowup::finish_failed(
                &args.out,
                (&rows, &tree_rows),
                exporter,
                (initial_mass, counts, &tree_initial_mass, &scene),
                blowup,
                frames,
            );
        }
        if output_step {
            let row = world.metrics();
            csv.push_str(&row.to_csv());
            csv.push('\n');
            rows.push(row);
            let first = tree_rows.len();
            push_tree_rows(&world, &mut tree_rows);
            tree_rows[first..].iter().for_each(|r| push_row(&mut tcsv, r));
            exporter.write_step(&world)?;
            // Rewriting the whole file every row is quadratic in the run length:
            // at most once per wall-clock second, and always at the end.
            if f == frames || last_csv_write.elapsed().as_secs_f32() >= 1.0 {
                write_atomic(&args.out.join("metrics.csv"), csv.as_bytes())?;
                write_atomic(&args.out.join("trees.csv"), tcsv.as_bytes())?;
                last_csv_write = Instant::now();
            }
        }
        checkpointer.after_frame(f, &mut world, &scene, &rows)?;
        progress.update(f, rows.last().unwrap_or(&rows[0]));
    }
    progress.finish();
    exporter.finish()?;
    if exports.plots {
        crate::run_plots::write_plots(&args.out.join("plots"), &rows)?;
    }
    let mut summary = summarize(&rows, DEFAULT_FLAME_THRESHOLD_W, initial_mass, counts);
    summary.trees = summarize_trees(&tree_rows, DEFAULT_FLAME_THRESHOLD_W, &tree_initial_mass, &tree_sources(&scene));
    if let Some((signal, done)) = stopped {
        return crate::interrupt::finish_interrupted(
            &args.out,
            (&mut rows, &mut tree_rows),
            &world,
            &summary,
            signal,
            done,
            frames,
        );
    }
    world.fluid.write_temperature_slice(&args.out.join("temperature_slice.png"), 600.0, 4)?;
    write_atomic(&args.out.join("summary.json"), serde_json::to_string_pretty(&summary)?.as_bytes())?;
    if !args.quiet {
        eprintln!(
            "done in {:.1} s: ignition {}, flame-out {}, final mass {:.1} %; wrote {}",
            started.elapsed().as_secs_f64(),
            seconds_or_never(summary.ignition_time_s),
            seconds_or_never(summary.flame_out_time_s),
            summary.final_mass_fraction * 100.0,
            args.out.display()
        );
    }
    Ok(())
}

/// Creates the output folder and checks it is writable before any work.
pub(crate) fn prepare_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create output folder", dir.display()))?;
    let probe = dir.join(".treefire-write-test");
    std::fs::write(&probe, b"").with_context(|| format!("{}: output folder is not writable", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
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
