//! Steps the Fig. 14 row of `treefire bench` (five `deciduous` trees, 22.8k particles,
//! 191k vertices, 43k leaves, burning) for a fixed number of frames, untimed: a harness
//! for instruction counts of TT (`valgrind --tool=callgrind
//! --toggle-collect='treefire::world::World::tree_dynamics' …`, and `skin_and_char`).
//!
//! `cargo run --release -p treefire --example tt_profile -- [frames] [threads] [scale]`
//! (defaults 3, 1, 1.0; 5 warm-up frames first). Prints the TT of each frame and a
//! checksum of the tree state, so two builds can be compared for identical results.

use treefire::scene::Scene;
use treefire::world::World;

/// The Fig. 14 scene of `treefire bench` (crates/treefire-cli/src/bench_table1.rs).
fn scene_text(scale: f64) -> String {
    let share = |n: f64| ((n * scale / 5.0).round() as usize).max(1);
    let res = ((64.0 * scale.cbrt() / 4.0).round() as u32 * 4).clamp(8, 64);
    let mut s = format!(
        "[simulation]\ndt = 0.03\nseed = 11\n[fire]\nvelocity_resolution = {res}\n\
         [domain]\nmargin = 0.6\nheadroom = 0.5\n[combustion]\nmoisture = 0.04\n\
         [mesh]\ntarget_vertices = {}\n",
        share(191_000.0)
    );
    for t in 0..5 {
        let x = 3.0 * (t as f64 - 2.0);
        s += &format!(
            "[[tree]]\npreset = \"deciduous\"\nparticles = {}\nleaves = {}\nseed = {}\nposition = [{x}, 0.0, 0.0]\n",
            share(22_800.0),
            share(43_000.0),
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
    let frames: usize = argv.first().map(|a| a.parse()).transpose()?.unwrap_or(3);
    let threads: usize = argv.get(1).map(|a| a.parse()).transpose()?.unwrap_or(1);
    let scale: f64 = argv.get(2).map(|a| a.parse()).transpose()?.unwrap_or(1.0);
    let scene = Scene::parse(&scene_text(scale), std::path::Path::new("<tt_profile>"))?;
    let mut world = World::from_scene(&scene)?.world;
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
    let dt = world.sim.dt;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
    pool.install(|| {
        for _ in 0..5 {
            world.step(dt);
        }
        for f in 0..frames {
            let fact0: u64 = world.trees.iter().map(|t| t.rods.factorisations).sum();
            world.step(dt);
            let fact: u64 = world.trees.iter().map(|t| t.rods.factorisations).sum::<u64>() - fact0;
            println!("frame {f}: TT {:.2} ms, {fact} factorisations (5 trees)", world.timings.tree_ms);
        }
    });
    let hash = |xs: &mut dyn Iterator<Item = f32>| {
        xs.fold(0xcbf2_9ce4_8422_2325u64, |h, x| (h ^ x.to_bits() as u64).wrapping_mul(0x0100_0000_01b3))
    };
    let flat = |v: &[treefire::glam::Vec3]| v.iter().flat_map(|p| p.to_array()).collect::<Vec<f32>>();
    let mut verts = world.trees.iter().flat_map(|t| flat(&t.vertices));
    let hv = hash(&mut verts);
    let mut rest = world.trees.iter().flat_map(|t| {
        let mut a = flat(&t.element_centres);
        a.extend(flat(&t.leaf_positions));
        a.extend(flat(&t.rods.x));
        a.extend(t.rods.elem_radius.iter().chain(&t.rods.elem_mass).chain(&t.rods.strain));
        a.extend(t.surface.m.iter().chain(&t.surface.t_s));
        a
    });
    let hs = hash(&mut rest);
    let [np, nv, nl] = world.counts();
    println!("NP {np} NV {nv} NL {nl}; vertex checksum {hv:016x}, state checksum {hs:016x}");
    Ok(())
}
