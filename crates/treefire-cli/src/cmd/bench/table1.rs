//! `treefire bench`: the scenes of [P17 Table 1] (rows of Figs. 10, 1, 9 and 14) at
//! their sizes, burning, timed per stage (TF fire, TT tree dynamics, TC combustion:
//! median ms per 30 ms frame after warm-up, from `World::timings`) beside the
//! paper's Titan X figures, plus the memory bandwidth each hot kernel achieves
//! against this machine's STREAM triad bandwidth measured in the same run.
//!
//! Bytes per kernel are a compulsory-traffic model (every array the kernel reads
//! or writes, counted once per pass; gathers and cache misses not counted), so the
//! achieved GB/s is a lower bound on the traffic the kernel really moves.
//!
//! `--json` prints one object `{"machine": {"threads", "stream_gbs"}, "rows":
//! [{"figure", "np", "nv", "nl", "tf_ms", "tt_ms", "tc_ms", "paper": {"tf_ms",
//! "tt_ms", "tc_ms"}, "kernels": [{"name", "ms", "bytes", "gbs", "of_stream"}],
//! "tf_stages_ms": {"splat", "emitters", "advect_velocity", "forces", "project",
//! "advect_scalars", "diffuse_cool"}}]}` (TF's parts, each its own median; splat is
//! the trees' release into the grid, TF minus the fluid stages).

use std::time::Instant;

use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use treefire::glam::Vec3;
use treefire::scene::Scene;
use treefire::table1::{light_lower_fifth, table1_row, table1_scene, Table1Row as Row};
use treefire::world::World;

/// Options of `treefire bench` (no subcommand).
#[derive(clap::Args, Debug, Clone)]
pub struct BenchTableArgs {
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Table 1 rows to run, by figure.
    #[arg(long, value_delimiter = ',', default_value = "10,1,9,14")]
    pub figures: Vec<String>,
    /// Timed frames per row (after the warm-up); the median is reported.
    #[arg(long, default_value_t = 60)]
    pub frames: usize,
    /// Warm-up frames per row (the tree is lit before the first). The default
    /// 150 (4.5 s) times the established fire: TF grows as the fire spreads
    /// and its smoke fills the box (the Fig. 1 row: 1.5-2 times as much at
    /// frames 150-210 as at frames 20-40, the early fire).
    #[arg(long, default_value_t = 150)]
    pub warmup: usize,
    /// Size of the scenes as a fraction of Table 1 (particles, vertices, leaves; the
    /// grid by its cube root). Below 1 only for quick checks: the paper columns then
    /// do not compare.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
}

/// A measured kernel: name, median ms, bytes per call (compulsory-traffic model).
struct Kernel {
    name: &'static str,
    ms: f64,
    bytes: f64,
}

/// Result of one row.
struct Measured {
    row: Row,
    np: usize,
    nv: usize,
    nl: usize,
    tf: f64,
    tt: f64,
    tc: f64,
    /// Median ms of TF's parts: splat (the trees' release into the grid) and
    /// the fluid stages of [`TF_STAGES`].
    tf_stages: [f64; 7],
    kernels: Vec<Kernel>,
}

/// Names of [`Measured::tf_stages`].
const TF_STAGES: [&str; 7] =
    ["splat", "emitters", "advect_velocity", "forces", "project", "advect_scalars", "diffuse_cool"];

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Builds, lights, warms up and times one row.
fn measure(row: &Row, args: &BenchTableArgs) -> Result<Measured> {
    let text = table1_scene(row, args.scale);
    let scene = Scene::parse(&text, std::path::Path::new("<bench>"))
        .map_err(|e| anyhow::anyhow!("Fig. {} bench scene: {e}", row.figure))?;
    let mut world =
        World::from_scene(&scene).map_err(|e| anyhow::anyhow!("Fig. {} bench scene: {e}", row.figure))?.world;
    let [np, nv, nl] = world.counts();
    light_lower_fifth(&mut world);
    let dt = world.sim.dt;
    for _ in 0..args.warmup {
        world.step(dt);
    }
    let frames = args.frames.max(1);
    let (mut tf, mut tt, mut tc) = (Vec::new(), Vec::new(), Vec::new());
    let (mut adv_v, mut adv_s) = (Vec::new(), Vec::new());
    let mut stages: [Vec<f64>; 7] = Default::default();
    for _ in 0..frames {
        world.step(dt);
        let t = world.timings;
        tf.push(t.fire_ms);
        tt.push(t.tree_ms);
        tc.push(t.combustion_ms);
        let ft = world.fluid.timings();
        adv_v.push(ft.advect_velocity.as_secs_f64() * 1e3);
        adv_s.push(ft.advect_scalars.as_secs_f64() * 1e3);
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let fluid = [ft.emitters, ft.advect_velocity, ft.forces, ft.project, ft.advect_scalars, ft.diffuse_cool];
        stages[0].push((t.fire_ms - ms(ft.total())).max(0.0));
        for (v, d) in stages[1..].iter_mut().zip(fluid) {
            v.push(ms(d));
        }
    }
    let tf_stages = stages.map(|mut v| median(&mut v));
    // The rod solve alone, on copies of the rods (the world's own stay untouched).
    let g = Vec3::new(0.0, -world.sim.gravity, 0.0);
    let mut rods: Vec<_> = world.trees.iter().map(|t| t.rods.clone()).collect();
    let mut rod_ms: Vec<f64> = (0..frames)
        .map(|_| {
            let t = Instant::now();
            rods.iter_mut().for_each(|r| r.step(dt, g));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let rod_bytes: f64 = rods.iter().map(|r| r.solve_bytes_per_frame() as f64).sum();
    let d = world.fluid.domain();
    let (vd, sd) = (d.dims, d.scalar_dims());
    let v_cells = (vd.nx * vd.ny * vd.nz) as f64;
    let s_cells = (sd.nx * sd.ny * sd.nz) as f64;
    // MacCormack: forward, backward and corrected passes; velocity reads the three
    // components and writes one per pass; T+S read T, S and write both per pass.
    let adv_v_bytes = 3.0 * 3.0 * (3.0 + 1.0) * 4.0 * v_cells;
    let adv_s_bytes = 3.0 * (2.0 + 2.0) * 4.0 * s_cells;
    // Combustion: every SoA array of the bark (12 state + 3 sources + T_air +
    // Laplacian, read; 8 written) and the leaves (8 + 3 + 1 read, 6 written), plus
    // the element centres (12 B) read by the air sampling.
    let (ne, nleaf): (usize, usize) =
        world.trees.iter().fold((0, 0), |(a, b), t| (a + t.surface.t_s.len(), b + t.leaves.t_s.len()));
    let tc_bytes = (ne as f64) * ((17.0 + 8.0) * 4.0 + 12.0) + (nleaf as f64) * ((12.0 + 6.0) * 4.0 + 12.0);
    let kernels = vec![
        Kernel { name: "fluid advect velocity", ms: median(&mut adv_v), bytes: adv_v_bytes },
        Kernel { name: "fluid advect T+S", ms: median(&mut adv_s), bytes: adv_s_bytes },
        Kernel { name: "combustion (TC)", ms: median(&mut tc.clone()), bytes: tc_bytes },
        Kernel { name: "rod solve", ms: median(&mut rod_ms), bytes: rod_bytes },
    ];
    Ok(Measured {
        row: *row,
        np,
        nv,
        nl,
        tf: median(&mut tf),
        tt: median(&mut tt),
        tc: median(&mut tc),
        tf_stages,
        kernels,
    })
}

/// STREAM triad a = b + s·c over three f64 arrays of 8 M entries (192 MB, far beyond
/// any cache), best of five, GB/s (24 bytes per entry; write-allocate not counted).
fn stream_triad_gbs() -> f64 {
    const N: usize = 8 << 20;
    let b = vec![1.0f64; N];
    let c = vec![2.0f64; N];
    let mut a = vec![0.0f64; N];
    let s = 3.0;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        a.par_chunks_mut(1 << 16).zip(b.par_chunks(1 << 16)).zip(c.par_chunks(1 << 16)).for_each(|((a, b), c)| {
            for i in 0..a.len() {
                a[i] = b[i] + s * c[i];
            }
        });
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(&a);
    24.0 * N as f64 / best / 1e9
}

/// Runs the benchmark and prints tables or JSON.
pub fn run(args: &BenchTableArgs) -> Result<()> {
    let threads = match args.threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if !(args.scale > 0.0 && args.scale <= 1.0) {
        bail!("--scale must be in (0, 1], got {}", args.scale);
    }
    let mut rows = Vec::new();
    for f in &args.figures {
        let row =
            table1_row(f).with_context(|| format!("--figures: no Table 1 row for Fig. `{f}` (have 10, 1, 9, 14)"))?;
        rows.push(*row);
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("building the thread pool")?;
    let (stream, measured) = pool.install(|| -> Result<(f64, Vec<Measured>)> {
        let stream = stream_triad_gbs();
        let m = rows.iter().map(|r| measure(r, args)).collect::<Result<Vec<_>>>()?;
        Ok((stream, m))
    })?;
    if args.json {
        let rows: Vec<_> = measured
            .iter()
            .map(|m| {
                let kernels: Vec<_> = m
                    .kernels
                    .iter()
                    .map(|k| {
                        let gbs = k.bytes / (k.ms * 1e-3).max(1e-12) / 1e9;
                        serde_json::json!({"name": k.name, "ms": k.ms, "bytes": k.bytes, "gbs": gbs, "of_stream": gbs / stream})
                    })
                    .collect();
                let stages: serde_json::Map<_, _> =
                    TF_STAGES.iter().zip(m.tf_stages).map(|(n, v)| (n.to_string(), serde_json::json!(v))).collect();
                serde_json::json!({
                    "figure": m.row.figure, "np": m.np, "nv": m.nv, "nl": m.nl,
                    "tf_ms": m.tf, "tt_ms": m.tt, "tc_ms": m.tc,
                    "paper": {"tf_ms": m.row.paper[0], "tt_ms": m.row.paper[1], "tc_ms": m.row.paper[2]},
                    "kernels": kernels,
                    "tf_stages_ms": stages,
                })
            })
            .collect();
        let out = serde_json::json!({
            "machine": {"threads": threads, "stream_gbs": stream},
            "rows": rows,
            "frames": args.frames, "warmup": args.warmup, "scale": args.scale,
        });
        println!("{out}");
        return Ok(());
    }
    println!(
        "[P17] Table 1 bench: {threads} threads, STREAM triad {stream:.1} GB/s, median of {} frames after {} warm-up, scale {}",
        args.frames, args.warmup, args.scale
    );
    for m in &measured {
        println!("Fig. {}: NP {} NV {} NL {}", m.row.figure, m.np, m.nv, m.nl);
        println!("  {:<6} {:>9} {:>9}", "", "ours ms", "paper ms");
        for (name, ours, paper) in
            [("TF", m.tf, m.row.paper[0]), ("TT", m.tt, m.row.paper[1]), ("TC", m.tc, m.row.paper[2])]
        {
            println!("  {name:<6} {ours:>9.2} {paper:>9.1}");
        }
        println!("  {:<6} {:>9.2} {:>9.1}", "sum", m.tf + m.tt + m.tc, m.row.paper.iter().sum::<f64>());
        let parts: Vec<String> = TF_STAGES.iter().zip(m.tf_stages).map(|(n, v)| format!("{n} {v:.2}")).collect();
        println!("  TF parts (median ms): {}", parts.join(", "));
        for k in &m.kernels {
            let gbs = k.bytes / (k.ms * 1e-3).max(1e-12) / 1e9;
            println!(
                "  {:<22} {:>8.2} ms {:>8.1} MB {:>6.1} GB/s ({:>3.0} % of STREAM)",
                k.name,
                k.ms,
                k.bytes / 1e6,
                gbs,
                100.0 * gbs / stream
            );
        }
    }
    Ok(())
}
