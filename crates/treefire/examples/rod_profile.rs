//! Runs the rods of the `treefire bench rods` tree for a fixed number of frames,
//! untimed: a harness for instruction counts (`valgrind --tool=callgrind`).
//!
//! `cargo run --release -p treefire --example rod_profile -- [particles] [frames] [threads] [refactor_angle]`
//! (defaults 23000, 7, 1, `REFACTOR_ANGLE`; angle 0 refactorises every frame).

use treefire::glam::Vec3;
use treefire::params::{Params, RodParams};
use treefire::rod::{RodRestState, RodState};
use treefire::tree::generate::{generate, GeneratorSpec, Preset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<usize> = argv.iter().take(3).map(|a| a.parse()).collect::<Result<_, _>>()?;
    let angle: f32 = argv.get(3).map(|a| a.parse()).transpose()?.unwrap_or(treefire::rod::REFACTOR_ANGLE);
    let particles = args.first().copied().unwrap_or(23000);
    let frames = args.get(1).copied().unwrap_or(7);
    let threads = args.get(2).copied().unwrap_or(1);
    let mut spec = GeneratorSpec::new(Preset::Deciduous, 1);
    spec.particles = Some(particles);
    spec.leaves = Some(0);
    let graph = generate(&spec)?;
    let rho = Params::default().combustion.rho;
    let rest = RodRestState::from_tree(&graph, rho);
    let mut state = RodState::new(&rest, &RodParams::default(), rho);
    let g = Vec3::new(0.0, -9.81, 0.0);
    state.refactor_angle = angle;
    state.preload(g);
    let dt = Params::default().simulation.dt;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
    pool.install(|| {
        for _ in 0..5 + frames {
            state.step(dt, g);
        }
    });
    let tip = state.x.iter().map(|x| x.y).fold(f32::MIN, f32::max);
    println!(
        "{} particles, {frames} frames, {} factorisations, highest particle at y = {tip:.6} m",
        state.particle_count(),
        state.factorisations
    );
    Ok(())
}
