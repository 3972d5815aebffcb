#![allow(dead_code)] // each test file uses part of the support module
//! Worlds for the interact tests: a vertical stick and a small dry bush,
//! neither with any emitter, so whatever burns or moves was done by a tool.

use std::path::Path;

use treefire::glam::Vec3;
use treefire::interact::Ray;
use treefire::scene::Scene;
use treefire::world::World;

/// A vertical stick of `length` and `radius` (m) at the origin in a still, cold
/// world; breaking off (a 0.2 m pull on a 1 m stick snaps it at the green-wood strain limit).
pub fn stick_world(length: f32, radius: f32) -> World {
    let text = format!(
        r#"
[fire]
velocity_resolution = 16
[rods]
breaking = false
[domain]
min = [-0.6, -0.1, -0.6]
max = [0.6, {top}, 0.6]
[[tree]]
preset = "stick"
particles = 10
length = {length}
radius = {radius}
tilt_deg = 0.0
"#,
        top = length + 0.3
    );
    World::from_scene(&Scene::parse(&text, Path::new("stick.toml")).unwrap()).unwrap().world
}

/// A dry bush (W = 0.05), 300 particles and 100 leaves, nothing burning.
pub fn bush_world() -> World {
    let text = r#"
[fire]
velocity_resolution = 16
[domain]
margin = 0.3
headroom = 0.4
[combustion]
moisture = 0.05
[[tree]]
preset = "bush"
particles = 300
leaves = 100
seed = 2
"#;
    World::from_scene(&Scene::parse(text, Path::new("bush.toml")).unwrap()).unwrap().world
}

/// A horizontal ray along +x from 2 m to the −x side of `p`.
pub fn ray_at(p: Vec3) -> Ray {
    Ray::new(p - Vec3::new(2.0, 0.0, 0.0), Vec3::X).unwrap()
}

/// Steps `world` for `seconds` at its dt.
pub fn run(world: &mut World, seconds: f32) {
    let dt = world.sim.dt;
    for _ in 0..(seconds / dt).round() as usize {
        world.step(dt);
    }
}
