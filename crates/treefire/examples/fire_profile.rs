//! The Fig. 1 row of `treefire bench` (8.7k particles, 78k vertices, 11k leaves,
//! burning) for instruction counts of the fire stage (TF) of an established fire:
//! `save` steps it for the warm-up frames and writes a checkpoint; `run` restores
//! that checkpoint and steps more frames, so a profiler sees only those
//! (`valgrind --tool=callgrind --collect-atstart=no
//! --toggle-collect='treefire::fluid::advect_pair*' …`).
//!
//! `cargo run --release -p treefire --example fire_profile -- save PATH [warmup]`
//! (default 150 frames), then `… -- run PATH [frames] [threads]` (defaults 2, 1).
//! `run` prints TF and the T+S stage of each frame and a checksum of the
//! temperature, smoke and velocity fields, so two builds can be compared for
//! identical results.

use std::path::Path;

use treefire::checkpoint::Checkpoint;
use treefire::scene::Scene;
use treefire::table1::{light_lower_fifth, table1_row, table1_scene};
use treefire::world::World;

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fire_profile: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: fire_profile save PATH [warmup] | run PATH [frames] [threads]";
    // The mode and the argument count first, before the scene is built.
    let (mode, path) = match (argv.first().map(String::as_str), argv.get(1)) {
        (Some(m @ ("save" | "run")), Some(p)) if argv.len() <= if m == "save" { 3 } else { 4 } => (m, Path::new(p)),
        _ => return Err(usage.into()),
    };
    let number = |i: usize, what: &str, default: usize| -> Result<usize, String> {
        argv.get(i).map_or(Ok(default), |a| a.parse().map_err(|e| format!("bad {what} `{a}`: {e}\n{usage}")))
    };
    let row = table1_row("1").ok_or("no Table 1 row for Fig. 1")?;
    let scene = Scene::parse(&table1_scene(row, 1.0), Path::new("<fire_profile>"))?;
    let mut world = World::from_scene(&scene)?.world;
    let dt = world.sim.dt;
    match mode {
        "save" => {
            let warmup = number(2, "warm-up frame count", 150)?;
            light_lower_fifth(&mut world);
            for _ in 0..warmup {
                world.step(dt);
            }
            Checkpoint::capture(&mut world, &scene, &[]).write(path)?;
            println!("wrote {} after {warmup} frames", path.display());
        }
        "run" => {
            let (frames, threads) = (number(2, "frame count", 2)?, number(3, "thread count", 1)?);
            Checkpoint::read(path)?.restore(&mut world)?;
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
            pool.install(|| {
                for f in 0..frames {
                    world.step(dt);
                    let t = world.fluid.timings();
                    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
                    println!(
                        "frame {f}: TF {:.2} ms: vel {:.2}, forces {:.2}, project {:.2}, T+S {:.2}, diffuse {:.2}",
                        world.timings.fire_ms,
                        ms(t.advect_velocity),
                        ms(t.forces),
                        ms(t.project),
                        ms(t.advect_scalars),
                        ms(t.diffuse_cool)
                    );
                }
            });
            let fl = &world.fluid;
            let v = fl.velocity();
            let fields = [fl.temperature_excess(), fl.smoke(), &v.u[..], &v.v[..], &v.w[..]];
            let hash = fields
                .iter()
                .flat_map(|f| f.iter())
                .fold(0xcbf2_9ce4_8422_2325u64, |h, x| (h ^ x.to_bits() as u64).wrapping_mul(0x0100_0000_01b3));
            println!("checksum of T, S, u, v, w: {hash:016x}");
        }
        _ => unreachable!("mode checked above"),
    }
    Ok(())
}
