//! Steps the scene of one `treefire bench` row (a [P17 Table 1] figure) for a
//! fixed number of frames, untimed: a harness for instruction and cache-miss
//! counts of TC (`valgrind --tool=callgrind
//! --toggle-collect=treefire::world::BurningTree::combustion`).
//!
//! `cargo run --release -p treefire --example combustion_profile -- [figure] [frames] [threads]`
//! (defaults 14, 4, 1). The scene is `treefire bench`'s (`treefire::table1`:
//! trees 3 m apart, a ground fire at each trunk, the lower fifth of the bark lit at 400 °C),
//! with no warm-up beyond 2 frames. Prints the best and median TC wall time
//! (`World::timings`; the best frame is the least disturbed on a shared machine).

use treefire::scene::Scene;
use treefire::table1::{light_lower_fifth, table1_row, table1_scene};
use treefire::world::World;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let figure = argv.first().map_or("14", String::as_str);
    let frames: usize = argv.get(1).map(|a| a.parse()).transpose()?.unwrap_or(4);
    let threads: usize = argv.get(2).map(|a| a.parse()).transpose()?.unwrap_or(1);
    let row = table1_row(figure).ok_or_else(|| format!("no Table 1 row for figure {figure}"))?;
    let scene = Scene::parse(&table1_scene(row, 1.0), std::path::Path::new("<profile>"))?;
    let mut world: World = World::from_scene(&scene)?.world;
    light_lower_fifth(&mut world);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
    let dt = world.sim.dt;
    let mut tc: Vec<f64> = pool.install(|| {
        (0..2 + frames)
            .map(|_| {
                world.step(dt);
                world.timings.combustion_ms
            })
            .skip(2)
            .collect()
    });
    tc.sort_by(f64::total_cmp);
    let [np, nv, nl] = world.counts();
    let heat: f64 = world.trees.iter().map(|t| t.heat_release_rate()).sum();
    println!("Fig. {figure}: {np} particles, {nv} vertices, {nl} leaves, {frames} frames, heat release {heat:.6e} W");
    if let (Some(lo), Some(mid)) = (tc.first(), tc.get(tc.len() / 2)) {
        println!("TC (wall, {threads} threads): best {lo:.2} ms, median {mid:.2} ms");
    }
    Ok(())
}
