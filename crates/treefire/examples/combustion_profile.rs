//! Steps the scene of one `treefire bench` row (a [P17] Table 1 figure) for a
//! fixed number of frames, untimed: a harness for instruction and cache-miss
//! counts of TC (`valgrind --tool=callgrind
//! --toggle-collect=treefire::world::BurningTree::combust`).
//!
//! `cargo run --release -p treefire --example combustion_profile -- [figure] [frames] [threads]`
//! (defaults 14, 4, 1). The scene is `treefire bench`'s (crates/treefire-cli/src/bench_table1.rs:
//! trees 3 m apart, a ground fire at each trunk, the lower fifth of the bark lit at 400 °C),
//! with no warm-up beyond 2 frames. Prints the best and median TC wall time
//! (`World::timings`; the best frame is the least disturbed on a shared machine).

use treefire::scene::Scene;
use treefire::world::World;

/// (figure, preset, trees, particles, vertices, leaves) of [P17] Table 1.
const ROWS: [(&str, &str, usize, usize, usize, usize); 4] = [
    ("10", "fir", 1, 900, 9_000, 4_000),
    ("1", "deciduous", 1, 8_700, 78_000, 11_000),
    ("9", "deciduous", 1, 9_800, 117_000, 13_000),
    ("14", "deciduous", 5, 22_800, 191_000, 43_000),
];

fn scene_text(trees: usize, preset: &str, np: usize, nv: usize, nl: usize) -> String {
    let share = |n: usize| (n as f64 / trees as f64).round() as usize;
    let mut s = format!(
        "[simulation]\ndt = 0.03\nseed = 11\n[fire]\nvelocity_resolution = 64\n\
         [domain]\nmargin = 0.6\nheadroom = 0.5\n[combustion]\nmoisture = 0.04\n\
         [mesh]\ntarget_vertices = {}\n",
        share(nv)
    );
    for t in 0..trees {
        let x = 3.0 * (t as f64 - (trees as f64 - 1.0) / 2.0);
        s += &format!(
            "[[tree]]\npreset = \"{preset}\"\nparticles = {}\nleaves = {}\nseed = {}\nposition = [{x}, 0.0, 0.0]\n",
            share(np),
            share(nl),
            11 + t
        );
        s += &format!(
            "[[emitter]]\ntype = \"fire\"\nposition = [{x}, 0.3, 0.0]\nradius = 0.35\ntemperature = 1100.0\n\
             speed = 2.0\nstart = 0.0\nend = 1000.0\n"
        );
    }
    s
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let figure = argv.first().map_or("14", String::as_str);
    let frames: usize = argv.get(1).map(|a| a.parse()).transpose()?.unwrap_or(4);
    let threads: usize = argv.get(2).map(|a| a.parse()).transpose()?.unwrap_or(1);
    let &(_, preset, trees, np, nv, nl) =
        ROWS.iter().find(|r| r.0 == figure).ok_or_else(|| format!("no Table 1 row for figure {figure}"))?;
    let scene = Scene::parse(&scene_text(trees, preset, np, nv, nl), std::path::Path::new("<profile>"))?;
    let mut world: World = World::from_scene(&scene)?.world;
    for tree in &mut world.trees {
        let (lo, hi) = tree.model.graph.bounds_with_radius();
        let top = lo.y + 0.2 * (hi.y - lo.y);
        let s = &mut tree.surface;
        for (i, c) in tree.element_centres.iter().enumerate() {
            if c.y < top {
                s.t_s[i] = s.t_s[i].max(400.0);
                s.w[i] = 0.0;
            }
        }
    }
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
