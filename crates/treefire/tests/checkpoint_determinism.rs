//! Checkpoints and determinism of the whole world:
//! - the same scene and seed on a rayon pool of a fixed size, run twice,
//!   ends in bit-identical state (every array of the checkpoint walk);
//! - 1 thread and 2 threads end in bit-identical state (measured: the kernels
//!   partition work, never reduce floats in a thread-dependent order into the state);
//! - capture → bytes → restore into a freshly built world, then stepping on,
//!   equals the world that never stopped;
//! - a checkpoint refuses a world built from another scene, naming the array.

use std::path::Path;

use treefire::checkpoint::{Checkpoint, CheckpointError};
use treefire::scene::Scene;
use treefire::world::World;

/// A small fir lit hard at its base, so that it burns within a second.
const SCENE: &str = r#"
[simulation]
dt = 0.03
duration = 2.0
seed = 11
[fire]
velocity_resolution = 16
[combustion]
moisture = 0.02
[[tree]]
preset = "fir"
particles = 300
[[emitter]]
type = "fire"
position = [0.0, 0.25, 0.0]
radius = 0.3
temperature = 1200.0
speed = 2.0
end = 1.5
"#;

fn scene(text: &str) -> Scene {
    Scene::parse(text, Path::new("test.toml")).unwrap()
}

fn world(s: &Scene) -> World {
    World::from_scene(s).unwrap().world
}

fn run(w: &mut World, frames: u64) {
    for _ in 0..frames {
        w.step(0.03);
    }
}

/// The state of `w` as checkpoint bytes (no metrics rows).
fn state(w: &mut World, s: &Scene) -> Vec<u8> {
    Checkpoint::capture(w, s, &[]).to_bytes()
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

#[test]
fn same_seed_and_thread_count_give_identical_state() {
    let s = scene(SCENE);
    let go = || {
        in_pool(2, || {
            let mut w = world(&s);
            run(&mut w, 40);
            (state(&mut w, &s), w.metrics().max_surface_temp_c)
        })
    };
    let (a, ma) = go();
    let (b, mb) = go();
    assert!(ma > 80.0, "the bark must heat up for the test to mean something: {ma} °C");
    assert_eq!(ma, mb);
    assert!(a == b, "two runs on 2 threads differ");
}

#[test]
fn one_and_two_threads_give_identical_state() {
    let s = scene(SCENE);
    let go = |n| {
        in_pool(n, || {
            let mut w = world(&s);
            run(&mut w, 30);
            state(&mut w, &s)
        })
    };
    assert!(go(1) == go(2), "1 and 2 threads differ");
}

#[test]
fn restore_then_step_equals_an_uninterrupted_world() {
    let s = scene(SCENE);
    let mut straight = world(&s);
    run(&mut straight, 40);

    let mut first = world(&s);
    run(&mut first, 20);
    let rows = vec![first.metrics()];
    let bytes = Checkpoint::capture(&mut first, &s, &rows).to_bytes();
    drop(first);
    let ck = Checkpoint::from_bytes(&bytes).unwrap();
    assert_eq!(ck.frame(), 20);
    assert_eq!(ck.rows, rows);
    let s2 = ck.scene(Path::new("checkpoint")).unwrap();
    assert_eq!(s2, s);
    let mut resumed = world(&s2);
    ck.restore(&mut resumed).unwrap();
    assert_eq!(resumed.frame, 20);
    run(&mut resumed, 20);
    assert!(state(&mut resumed, &s) == state(&mut straight, &s), "resumed world differs from the uninterrupted one");
    let (a, b) = (resumed.metrics(), straight.metrics());
    assert_eq!(
        (a.wood_mass_kg, a.max_air_temp_c, a.burning_fraction),
        (b.wood_mass_kg, b.max_air_temp_c, b.burning_fraction)
    );
}

#[test]
fn checkpoint_refuses_a_world_of_another_scene() {
    let s = scene(SCENE);
    let mut w = world(&s);
    let ck = Checkpoint::capture(&mut w, &s, &[]);
    let other = scene(&SCENE.replace("particles = 300", "particles = 500"));
    let e = ck.restore(&mut world(&other)).unwrap_err();
    assert!(matches!(e, CheckpointError::Mismatch(_)), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("tree[0].") && msg.contains("values"), "{msg}");
    let finer = scene(&SCENE.replace("velocity_resolution = 16", "velocity_resolution = 20"));
    let msg = ck.restore(&mut world(&finer)).unwrap_err().to_string();
    assert!(msg.contains("fire.vel.u"), "{msg}");
}

#[test]
fn damaged_or_foreign_files_are_refused() {
    let s = scene(SCENE);
    let mut w = world(&s);
    let bytes = Checkpoint::capture(&mut w, &s, &[]).to_bytes();
    let e = Checkpoint::from_bytes(&bytes[..bytes.len() - 100]).unwrap_err().to_string();
    assert!(e.contains("damaged"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.tfck");
    std::fs::write(&p, b"{\"json\": true}").unwrap();
    let e = Checkpoint::read(&p).unwrap_err().to_string();
    assert!(e.contains("x.tfck") && e.contains("not a treefire checkpoint"), "{e}");
}
