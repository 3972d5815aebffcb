//! `treefire bench fire`: times the grid fire solver on a plume scene
//! (64³ velocity + 128³ scalars, one fire emitter) or on the Fig. 1 scene of
//! [P17 Table 1] (`--scene tree`: a burning 8.7k-particle tree, TF = sources
//! splatted + fluid step) and prints the milliseconds per step of each stage,
//! for one thread and for all cores (or `--threads N`), for the dense solver
//! and with active tiles (`--mode dense|sparse|both`).
//!
//! Stage times are the thread's CPU time on one thread (a loaded machine
//! disturbs it less than the wall clock) and wall time on several; the step is
//! timed on the wall clock (best and median) and, on one thread, on CPU time.
//!
//! With `--json`, one JSON object per mode and thread count is printed, one per
//! line: `{"scene", "sparse", "threads", "velocity_res", "scalar_res" (cells
//! along the longest axis), "velocity_dims", "scalar_dims", "solver",
//! "jacobi_iterations", "stage_clock" ("thread_cpu" or "wall"), "stages_ms":
//! {emitters, advect_velocity, advect_scalars, forces, project, diffuse_cool},
//! "step_ms" (median), "step_best_ms", "step_cpu_ms" (median, one thread only,
//! else null), "active_tile_fraction" (mean), "active_velocity_tile_fraction" (mean;
//! 1 for the dense solver)}`.

use std::time::{Duration, Instant};

use anyhow::Context;
use treefire::fluid::{Emitter, FireEmitter, FluidDomain, FluidSolver, StageTimings};
use treefire::glam::Vec3;
use treefire::params::{FluidParams, ProjectionSolver, SimulationParams};

/// Arguments of `treefire bench fire`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchFireArgs {
    /// Print one JSON object per thread count (one per line) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Thread count to time (default: 1 and then all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Timed steps (after 10 warm-up steps).
    #[arg(long, default_value_t = 30)]
    pub steps: usize,
    /// Jacobi iterations of the projection.
    #[arg(long, default_value_t = 40)]
    pub jacobi_iterations: u32,
    /// Velocity cells along the longest axis (scalars get twice as many).
    #[arg(long, default_value_t = 64)]
    pub resolution: u32,
    /// Projection solver: jacobi, multigrid or mg_pcg.
    #[arg(long, default_value = "jacobi")]
    pub solver: String,
    /// Which solver to time: dense, sparse (active tiles) or both.
    #[arg(long, default_value = "both")]
    pub mode: String,
    /// Scene: plume (one fire emitter in an empty 3.2 m box) or tree (the Fig. 1 row
    /// of [P17 Table 1]: a burning 8.7k-particle deciduous tree).
    #[arg(long, default_value = "plume")]
    pub scene: String,
    /// Warm-up steps before timing (default 10 for the plume, 150 for the tree so it burns).
    #[arg(long)]
    pub warmup: Option<usize>,
    /// Also print every timed step (step index, wall ms, stage-clock ms, active tile fraction)
    /// on stderr, to see how the cost changes as the fire grows.
    #[arg(long)]
    pub per_step: bool,
    /// Quiet speed of the velocity tiles in sparse mode, m/s (`fire.sparse_velocity`; 0: off)
    #[arg(long, default_value_t = 0.0)]
    pub sparse_velocity: f32,
}

/// The CPU time of the calling thread.
fn thread_cpu() -> Duration {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_THREAD_CPUTIME_ID is
    // supported on Linux; on failure `ts` stays 0 (a zero duration).
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    Duration::new(ts.tv_sec.max(0) as u64, ts.tv_nsec.clamp(0, 999_999_999) as u32)
}

/// What is stepped: the fluid alone or a whole world (TF = its fire stage).
enum Subject {
    Fluid(Box<FluidSolver>),
    World(Box<treefire::world::World>),
}

impl Subject {
    fn fluid(&self) -> &FluidSolver {
        match self {
            Subject::Fluid(f) => f,
            Subject::World(w) => &w.fluid,
        }
    }
    fn fluid_mut(&mut self) -> &mut FluidSolver {
        match self {
            Subject::Fluid(f) => f,
            Subject::World(w) => &mut w.fluid,
        }
    }
    /// One step; returns the fire's time (wall) of it.
    fn step(&mut self, dt: f32) -> Duration {
        match self {
            Subject::Fluid(f) => {
                let t = Instant::now();
                f.step(dt);
                t.elapsed()
            }
            Subject::World(w) => {
                w.step(dt);
                Duration::from_secs_f64(w.timings.fire_ms * 1e-3)
            }
        }
    }
}

/// Result of one timed configuration.
struct Report {
    threads: usize,
    sparse: bool,
    stages: StageTimings,
    best_step: Duration,
    median_step: Duration,
    median_cpu: Option<Duration>,
    active: f64,
    active_velocity: f64,
}

fn subject(args: &BenchFireArgs, sparse: bool) -> anyhow::Result<Subject> {
    match args.scene.as_str() {
        "plume" => {
            let mut f = scene(args)?;
            f.params_mut().sparse = sparse;
            Ok(Subject::Fluid(Box::new(f)))
        }
        "tree" => {
            let mut sc = treefire::scene::Scene::parse(
                treefire::table1::FIRE_TREE_SCENE,
                std::path::Path::new("<bench tree scene>"),
            )
            .context("parsing the built-in tree scene")?;
            sc.fire.velocity_resolution = args.resolution;
            sc.fire.jacobi_iterations = args.jacobi_iterations;
            sc.fire.sparse = sparse;
            sc.fire.sparse_velocity = args.sparse_velocity;
            sc.fire.solver = solver_of(args)?;
            let built = treefire::world::World::from_scene(&sc).context("building the tree scene")?;
            Ok(Subject::World(Box::new(built.world)))
        }
        other => anyhow::bail!("unknown --scene `{other}` (plume, tree)"),
    }
}

fn solver_of(args: &BenchFireArgs) -> anyhow::Result<ProjectionSolver> {
    serde_json::from_value(serde_json::Value::String(args.solver.clone()))
        .with_context(|| format!("unknown --solver `{}` (jacobi, multigrid, mg_pcg)", args.solver))
}

fn scene(args: &BenchFireArgs) -> anyhow::Result<FluidSolver> {
    let solver = solver_of(args)?;
    let p = FluidParams {
        velocity_resolution: args.resolution,
        jacobi_iterations: args.jacobi_iterations,
        solver,
        sparse_velocity: args.sparse_velocity,
        ..Default::default()
    };
    let domain = FluidDomain::explicit(Vec3::new(-1.6, 0.0, -1.6), Vec3::new(3.2, 3.2, 3.2), &p)?;
    let fire = Emitter::Fire(FireEmitter {
        position: Vec3::new(0.0, 0.3, 0.0),
        radius: 0.2,
        temperature: 1100.0,
        speed: 2.0,
        smoke_rate: 1.0,
        start: 0.0,
        end: 1e9,
    });
    Ok(FluidSolver::new(domain, &p, &SimulationParams::default(), vec![fire])?)
}

fn time_with(threads: usize, sparse: bool, args: &BenchFireArgs) -> anyhow::Result<Report> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("building the thread pool")?;
    let mut s = subject(args, sparse)?;
    let dt = SimulationParams::default().dt;
    let warmup = args.warmup.unwrap_or(if args.scene == "tree" { 150 } else { 10 });
    pool.install(|| {
        // On one thread the pool's worker runs every stage: its CPU time is the work.
        if threads == 1 {
            s.fluid_mut().set_stage_clock(Some(thread_cpu));
        }
        for _ in 0..warmup {
            s.step(dt);
        }
        let mut sum = StageTimings::default();
        let mut steps = Vec::with_capacity(args.steps);
        let mut cpu = Vec::with_capacity(args.steps);
        let mut active = 0.0;
        let mut active_v = 0.0;
        for step in 0..args.steps.max(1) {
            steps.push(s.step(dt));
            let st = s.fluid().timings();
            cpu.push(st.total());
            let (a, n) = s.fluid().active_tiles();
            active += a as f64 / n.max(1) as f64;
            let (va, vn) = s.fluid().active_velocity_tiles();
            active_v += va as f64 / vn.max(1) as f64;
            if args.per_step {
                let (w, c) = (ms(steps[steps.len() - 1]), ms(st.total()));
                let f = a as f64 / n.max(1) as f64;
                let fv = va as f64 / vn.max(1) as f64;
                eprintln!(
                    "threads {threads} sparse {sparse} step {} wall {w:.2} ms stages {c:.2} ms active {f:.3} velocity {fv:.3}",
                    warmup + step
                );
            }
            sum.emitters += st.emitters;
            sum.advect_velocity += st.advect_velocity;
            sum.forces += st.forces;
            sum.project += st.project;
            sum.advect_scalars += st.advect_scalars;
            sum.diffuse_cool += st.diffuse_cool;
        }
        let n = steps.len() as u32;
        let mean = StageTimings {
            emitters: sum.emitters / n,
            advect_velocity: sum.advect_velocity / n,
            forces: sum.forces / n,
            project: sum.project / n,
            advect_scalars: sum.advect_scalars / n,
            diffuse_cool: sum.diffuse_cool / n,
        };
        steps.sort();
        cpu.sort();
        Ok(Report {
            threads,
            sparse,
            stages: mean,
            best_step: steps[0],
            median_step: steps[steps.len() / 2],
            median_cpu: (threads == 1).then(|| cpu[cpu.len() / 2]),
            active: active / n as f64,
            active_velocity: active_v / n as f64,
        })
    })
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Runs the benchmark and prints the table or the JSON lines.
pub fn run(args: &BenchFireArgs) -> anyhow::Result<()> {
    let counts = match args.threads {
        Some(0) => anyhow::bail!("--threads must be at least 1"),
        Some(n) => vec![n],
        None => {
            let all = std::thread::available_parallelism().map_or(1, |n| n.get());
            if all > 1 {
                vec![1, all]
            } else {
                vec![1]
            }
        }
    };
    let modes: &[bool] = match args.mode.as_str() {
        "dense" => &[false],
        "sparse" => &[true],
        "both" => &[false, true],
        other => anyhow::bail!("unknown --mode `{other}` (dense, sparse, both)"),
    };
    let probe = subject(args, false)?;
    let (vd, sd) = (probe.fluid().domain().dims, probe.fluid().domain().scalar_dims());
    drop(probe);
    let stage_list = |s: &StageTimings| {
        [
            ("emitters", s.emitters),
            ("advect_velocity", s.advect_velocity),
            ("advect_scalars", s.advect_scalars),
            ("forces", s.forces),
            ("project", s.project),
            ("diffuse_cool", s.diffuse_cool),
        ]
    };
    if !args.json {
        println!(
            "fire bench ({} scene): velocity {}x{}x{}, scalars {}x{}x{}, solver {}, {} Jacobi iterations, {} steps \
             (mean per stage: thread CPU time on 1 thread, wall on more; step wall best/median)",
            args.scene, vd.nx, vd.ny, vd.nz, sd.nx, sd.ny, sd.nz, args.solver, args.jacobi_iterations, args.steps
        );
    }
    for (threads, &sparse) in counts.iter().flat_map(|&t| modes.iter().map(move |m| (t, m))) {
        let r = time_with(threads, sparse, args)?;
        if args.json {
            let stages: serde_json::Map<String, serde_json::Value> =
                stage_list(&r.stages).iter().map(|(k, v)| (k.to_string(), serde_json::json!(ms(*v)))).collect();
            let obj = serde_json::json!({
                "scene": args.scene,
                "sparse": r.sparse,
                "threads": r.threads,
                "velocity_res": vd.nx.max(vd.ny).max(vd.nz),
                "scalar_res": sd.nx.max(sd.ny).max(sd.nz),
                "velocity_dims": [vd.nx, vd.ny, vd.nz],
                "scalar_dims": [sd.nx, sd.ny, sd.nz],
                "solver": args.solver,
                "jacobi_iterations": args.jacobi_iterations,
                "stages_ms": stages,
                "step_ms": ms(r.median_step),
                "step_best_ms": ms(r.best_step),
                "step_cpu_ms": r.median_cpu.map(ms),
                "stage_clock": if r.threads == 1 { "thread_cpu" } else { "wall" },
                "active_tile_fraction": r.active,
                "active_velocity_tile_fraction": r.active_velocity,
            });
            println!("{obj}");
        } else {
            let mode = if r.sparse { "sparse (active tiles)" } else { "dense" };
            println!(
                "threads = {}, {mode}, active tiles {:.1} %, velocity tiles {:.1} %",
                r.threads,
                100.0 * r.active,
                100.0 * r.active_velocity
            );
            for (name, d) in stage_list(&r.stages) {
                println!("  {name:<16} {:8.2} ms", ms(d));
            }
            println!("  {:<16} {:8.2} ms (best {:.2} ms)", "step (median)", ms(r.median_step), ms(r.best_step));
            if let Some(c) = r.median_cpu {
                println!("  {:<16} {:8.2} ms", "step CPU (median)", ms(c));
            }
        }
    }
    Ok(())
}
