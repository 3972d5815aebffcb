//! `treefire bench rods`: wall-clock cost of the rod solver per 30 ms frame for
//! generated trees of about 1k, 9k and 23k particles ([P17 Table 1] sizes), at
//! one and two threads.

use std::time::Instant;

use anyhow::{Context, Result};
use treefire::glam::Vec3;
use treefire::params::{Params, RodParams};
use treefire::rod::{RodRestState, RodState};
use treefire::tree::generate::{generate, GeneratorSpec, Preset};

/// Options of `treefire bench rods`.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchRodsArgs {
    /// Particle counts to time.
    #[arg(long, value_delimiter = ',', default_value = "1000,9000,23000")]
    pub particles: Vec<usize>,
    /// Thread counts to time (each gets its own rayon pool).
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Frames timed per size (after 5 warm-up frames); the median is reported.
    #[arg(long, default_value_t = 40)]
    pub frames: usize,
    /// Tree preset.
    #[arg(long, default_value = "deciduous")]
    pub preset: String,
    /// `RodState::refactor_angle` (rad): while calm, the factorisation is kept until an
    /// element turned this much. 0 refactorises every frame (the worst case).
    #[arg(long, default_value_t = treefire::rod::REFACTOR_ANGLE)]
    pub refactor_angle: f32,
    /// Print JSON: one `{"threads", "rows": [{"particles", "frame_ms"}]}` object per thread count, one per line.
    #[arg(long)]
    pub json: bool,
}

/// (particles, median ms per frame, factorisations per frame) of `frames` frames of
/// the rods of a `particles`-node tree.
fn time_rods(
    preset: Preset,
    particles: usize,
    frames: usize,
    rods: &RodParams,
    refactor_angle: f32,
) -> Result<(usize, f64, f64)> {
    let mut spec = GeneratorSpec::new(preset, 1);
    spec.particles = Some(particles);
    spec.leaves = Some(0);
    let graph = generate(&spec).context("generating the benchmark tree")?;
    let rho = Params::default().combustion.rho;
    let rest = RodRestState::from_tree(&graph, rho);
    let mut state = RodState::new(&rest, rods, rho);
    state.refactor_angle = refactor_angle;
    let g = Vec3::new(0.0, -9.81, 0.0);
    state.preload(g);
    let dt = Params::default().simulation.dt;
    for _ in 0..5 {
        state.step(dt, g);
    }
    let before = state.factorisations;
    let mut ms: Vec<f64> = (0..frames.max(1))
        .map(|_| {
            let t = Instant::now();
            state.step(dt, g);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let per_frame = (state.factorisations - before) as f64 / frames.max(1) as f64;
    ms.sort_by(f64::total_cmp);
    if std::env::var_os("TREEFIRE_BENCH_VERBOSE").is_some() {
        let (top, largest, tasks) = state.solver_partition();
        eprintln!("{particles} particles: serial top {top} elements, {tasks} tasks, largest {largest}");
    }
    Ok((state.particle_count(), ms[ms.len() / 2], per_frame))
}

/// Runs the benchmark and prints a table or JSON.
pub fn run(args: &BenchRodsArgs) -> Result<()> {
    let preset: Preset = args.preset.parse().map_err(|e| anyhow::anyhow!("preset: {e}"))?;
    let rods = RodParams::default();
    for &threads in &args.threads {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
        let rows: Vec<(usize, f64, f64)> = pool.install(|| {
            args.particles
                .iter()
                .map(|&n| time_rods(preset, n, args.frames, &rods, args.refactor_angle))
                .collect::<Result<_>>()
        })?;
        if args.json {
            let rows: Vec<_> = rows
                .iter()
                .map(|&(p, ms, f)| serde_json::json!({"particles": p, "frame_ms": ms, "factorisations_per_frame": f}))
                .collect();
            println!("{}", serde_json::json!({"threads": threads, "rows": rows}));
        } else {
            println!(
                "threads {threads} ({} substeps per 30 ms frame, refactor angle {} rad)",
                rods.substeps, args.refactor_angle
            );
            println!("{:>10} {:>10} {:>16}", "particles", "frame_ms", "factorisations");
            for (p, ms, f) in rows {
                println!("{p:>10} {ms:>10.2} {f:>16.2}");
            }
        }
    }
    Ok(())
}
