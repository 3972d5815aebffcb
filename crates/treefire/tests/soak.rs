//! Soak test: a bush under a torch, in a gusting wind, dragged by a
//! moving grab and breaking, stepped for many frames. After every frame no
//! state anywhere (rods, mesh, leaves, surface elements, fire grid) is NaN or
//! infinite and the total wood + leaf mass never increases (pyrolysis and
//! evaporation only remove mass); memory (RSS) is flat once warmed up, as
//! nothing may allocate inside the frame step.
//!
//! `soak_ci` runs 400 frames (seconds in release); `soak_10k_frames` is the
//! long run, ignored by default:
//! `cargo test --release -p treefire --test soak -- --ignored --nocapture`.
//! Its result is recorded in docs/reliability.md.

use std::path::Path;
use std::time::Instant;

use treefire::glam::Vec3;
use treefire::scene::Scene;
use treefire::world::World;

const SCENE: &str = r#"
[simulation]
dt = 0.03
seed = 11

[fire]
velocity_resolution = 16

[domain]
margin = 0.6
headroom = 0.6

[combustion]
moisture = 0.03
# Weak wood so that joints break under the pull and the wind.
c_d = 0.3

[[tree]]
preset = "bush"
particles = 400
leaves = 150
seed = 5

[[emitter]]
type = "fire"
position = [0.0, 0.12, 0.0]
radius = 0.18
temperature = 1100.0
speed = 2.0

[[emitter]]
type = "wind"
position = [0.0, 0.8, 0.0]
half_size = [1.0, 1.0, 1.0]
direction = [1.0, 0.0, 0.3]
speed = 3.0
start = 3.0
"#;

/// Resident set size of this process, bytes (`/proc/self/statm`, field 2).
fn rss_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

/// Name of the first non-finite state array of the world, if any.
fn non_finite(world: &World) -> Option<String> {
    let bad = |v: &[f32]| v.iter().any(|x| !x.is_finite());
    let bad3 = |v: &[Vec3]| v.iter().any(|x| !x.is_finite());
    let f = &world.fluid;
    for (name, arr) in [
        ("fire T", f.temperature_excess()),
        ("fire smoke", f.smoke()),
        ("fire u", &f.velocity().u[..]),
        ("fire v", &f.velocity().v[..]),
        ("fire w", &f.velocity().w[..]),
    ] {
        if bad(arr) {
            return Some(name.into());
        }
    }
    for (i, t) in world.trees.iter().enumerate() {
        let r = &t.rods;
        let s = &t.surface;
        let l = &t.leaves;
        let checks: [(&str, bool); 16] = [
            ("rods.x", bad3(&r.x)),
            ("rods.v", bad3(&r.v)),
            ("rods.omega", bad3(&r.omega)),
            ("rods.q", r.q.iter().any(|q| !q.is_finite())),
            ("rods.strain", bad(&r.strain)),
            ("vertices", bad3(&t.vertices)),
            ("leaf positions", bad3(&t.leaf_positions)),
            ("surface.m", bad(&s.m)),
            ("surface.t_s", bad(&s.t_s)),
            ("surface.w", bad(&s.w)),
            ("surface.h", bad(&s.h)),
            ("surface.h_c", bad(&s.h_c)),
            ("surface.area", bad(&s.area)),
            ("leaves.m", bad(&l.m)),
            ("leaves.t_s", bad(&l.t_s)),
            ("leaves.area", bad(&l.area)),
        ];
        if let Some((name, _)) = checks.iter().find(|(_, b)| *b) {
            return Some(format!("tree {i} {name}"));
        }
    }
    None
}

fn total_mass(world: &World) -> f64 {
    world
        .trees
        .iter()
        .map(|t| t.surface.m.iter().map(|&m| m as f64).sum::<f64>() + t.leaves.m.iter().map(|&m| m as f64).sum::<f64>())
        .sum()
}

/// What a soak run saw.
struct Soak {
    frames: u64,
    wall_s: f64,
    rss_start: u64,
    rss_end: u64,
    broken: usize,
    mass_fraction: f64,
}

/// Steps the soak scene `frames` times, dragging a tip around a circle in
/// bursts and re-lighting the torch, asserting the invariants after every frame.
fn soak(frames: u64) -> Soak {
    let scene = Scene::parse(SCENE, Path::new("soak.toml")).unwrap();
    let mut world = World::from_scene(&scene).unwrap().world;
    let dt = scene.simulation.dt;
    let n = world.trees[0].rods.particle_count();
    let m0 = total_mass(&world);
    let mut last_mass = m0;
    let warmup = 50.min(frames / 4);
    let mut rss_start = 0;
    let started = Instant::now();
    for f in 0..frames {
        // Drag: every 200 frames grab a different particle for 100 frames and
        // pull it around a 30 cm circle.
        let phase = f % 200;
        let t = &mut world.trees[0];
        if phase == 0 {
            let p = 1 + (f / 200) as usize * 37 % (n - 1);
            let target = t.rods.x[p] + Vec3::new(0.0, 0.1, 0.0);
            assert!(t.rods.grab(p, target, 200.0));
        } else if phase < 100 {
            let a = phase as f32 * 0.2;
            if let Some(g) = t.rods.grab {
                let p = g.particle as usize;
                t.rods.move_grab(t.rods.rest_x[p] + 0.3 * Vec3::new(a.cos(), 0.3, a.sin()));
            }
        } else if phase == 100 {
            t.rods.release();
        }
        world.step(dt);
        if let Some(what) = non_finite(&world) {
            panic!("frame {f}: {what} is not finite");
        }
        let m = total_mass(&world);
        assert!(m <= last_mass * (1.0 + 1e-9) + 1e-12, "frame {f}: mass grew from {last_mass} to {m} kg");
        last_mass = m;
        if f + 1 == warmup {
            rss_start = rss_bytes().unwrap_or(0);
        }
    }
    let rss_end = rss_bytes().unwrap_or(0);
    Soak {
        frames,
        wall_s: started.elapsed().as_secs_f64(),
        rss_start,
        rss_end,
        broken: world.trees[0].rods.broken.len(),
        mass_fraction: last_mass / m0,
    }
}

fn report(s: &Soak) {
    println!(
        "soak: {} frames in {:.1} s, RSS {:.1} → {:.1} MiB, {} joints broken, mass {:.3} % left",
        s.frames,
        s.wall_s,
        s.rss_start as f64 / 1048576.0,
        s.rss_end as f64 / 1048576.0,
        s.broken,
        s.mass_fraction * 100.0
    );
    // Flat memory: after warm-up, at most 4 MiB + 5 % of growth (allocator slack).
    if s.rss_start > 0 {
        let allowed = s.rss_start + s.rss_start / 20 + (4 << 20);
        assert!(s.rss_end <= allowed, "RSS grew from {} to {} bytes", s.rss_start, s.rss_end);
    }
}

#[test]
fn soak_ci() {
    let s = soak(400);
    report(&s);
    assert!(s.mass_fraction < 1.0, "the torch burns something");
}

#[test]
#[ignore = "long soak (10,000 frames); run in release with --ignored"]
fn soak_10k_frames() {
    let s = soak(10_000);
    report(&s);
}
