//! Steps the Fig. 14 row of `treefire bench` (five `deciduous` trees, 22.8k particles,
//! 191k vertices, 43k leaves, burning) for a fixed number of frames, untimed: a harness
//! for instruction counts of TT (`valgrind --tool=callgrind
//! --toggle-collect='treefire::world::World::rod_dynamics' …`, and `skin_and_char`).
//!
//! `cargo run --release -p treefire --example tt_profile -- [frames] [threads] [scale]`
//! (defaults 3, 1, 1.0; 5 warm-up frames first). Prints the TT of each frame and a
//! checksum of the tree state, so two builds can be compared for identical results.

use treefire::scene::Scene;
use treefire::table1::{light_lower_fifth, table1_row, table1_scene};
use treefire::world::World;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let frames: usize = argv.first().map(|a| a.parse()).transpose()?.unwrap_or(3);
    let threads: usize = argv.get(1).map(|a| a.parse()).transpose()?.unwrap_or(1);
    let scale: f64 = argv.get(2).map(|a| a.parse()).transpose()?.unwrap_or(1.0);
    let row = table1_row("14").ok_or("no Table 1 row for Fig. 14")?;
    let scene = Scene::parse(&table1_scene(row, scale), std::path::Path::new("<tt_profile>"))?;
    let mut world = World::from_scene(&scene)?.world;
    light_lower_fifth(&mut world);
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
