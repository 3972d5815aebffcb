//! [P17 Fig. 8] f–i and the "fires die with the igniter" complaint: a dry
//! bush lit at its base keeps burning after the torch goes out; the same
//! bush soaked (W = 0.8) and lit the same way does not sustain a flame.

use std::path::Path;

use treefire::scene::Scene;
use treefire::world::World;

fn scene(moisture: f32) -> Scene {
    let text = format!(
        r#"
[simulation]
duration = 24.0
[fire]
velocity_resolution = 16
[domain]
margin = 0.3
headroom = 0.4
[combustion]
moisture = {moisture}
[[tree]]
preset = "bush"
particles = 300
leaves = 100
seed = 2
[[emitter]]
type = "fire"
position = [0.0, 0.1, 0.0]
radius = 0.15
temperature = 1000.0
speed = 1.5
end = 8.0
"#
    );
    Scene::parse(&text, Path::new("sustain.toml")).unwrap()
}

/// Heat release of the wood's own flames at each second, W.
fn heat_release(moisture: f32) -> Vec<f64> {
    let s = scene(moisture);
    let mut world = World::from_scene(&s).unwrap().world;
    let dt = s.simulation.dt;
    let frames = (s.simulation.duration / dt).round() as usize;
    let per_second = (1.0 / dt).round() as usize;
    let mut out = Vec::new();
    for f in 1..=frames {
        world.step(dt);
        if f % per_second == 0 {
            let m = world.metrics();
            assert!(m.wood_mass_kg.is_finite() && m.max_air_temp_c.is_finite());
            out.push(m.heat_release_rate_w);
        }
    }
    out
}

#[test]
fn dry_bush_keeps_burning_after_the_torch_stops() {
    let q = heat_release(0.05);
    let after = &q[14..];
    assert!(after.iter().all(|&w| w > 500.0), "dry bush went out after the torch: {q:?}");
}

#[test]
fn wet_bush_does_not_sustain_a_flame() {
    let q = heat_release(0.8);
    let after = &q[12..];
    assert!(after.iter().all(|&w| w < 5.0), "wet bush kept flaming: {q:?}");
}
