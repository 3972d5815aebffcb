//! Render test: a small generated fir, lit at its base (with the radiative
//! cooling of scenes/readme_frame.toml) and burnt for a fixed number of frames
//! (deterministic simulation, seeded sparks), rendered offscreen at 320×240
//! and compared with `tests/reference/small_fir_burning.png` by the mean
//! absolute difference per channel. Without a GPU adapter it prints
//! "skipped: no GPU adapter" and passes. `TREEFIRE_BLESS=1` rewrites the reference.

use std::path::{Path, PathBuf};

use treefire::scene::Scene;
use treefire::world::World;
use treefire_render::offscreen::decode_png;
use treefire_render::{Camera, Offscreen, RenderError};

const SCENE: &str = r#"
[simulation]
dt = 0.03
duration = 3.0
ambient_temperature = 20.0
seed = 3

[fire]
velocity_resolution = 32
# As scenes/readme_frame.toml (stronger cooling on top of the default plume
# model, which still leaves the plume ~3× hotter than Heskestad's correlation).
gamma = 3.0

[domain]
margin = 0.4
headroom = 0.6

[combustion]
moisture = 0.04

[[tree]]
preset = "fir"
particles = 300
seed = 3

[[emitter]]
type = "fire"
position = [0.0, 0.15, 0.0]
radius = 0.3
temperature = 1200.0
speed = 2.0
start = 0.0
end = 10.0
"#;

/// Frames simulated before the picture (2.4 s).
const FRAMES: usize = 80;
/// Largest mean absolute difference per channel, in 8-bit levels.
const TOLERANCE: f64 = 2.0;

fn reference() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/small_fir_burning.png")
}

fn render() -> Result<Vec<u8>, RenderError> {
    let mut off = Offscreen::new(320, 240)?;
    let scene = Scene::parse(SCENE, Path::new("render_reference.toml")).expect("test scene parses");
    let mut world = World::from_scene(&scene).expect("test scene builds").world;
    let camera = Camera::fit(&world);
    let dt = scene.simulation.dt;
    for _ in 0..FRAMES {
        world.step(dt);
        off.renderer_update(&world, dt);
    }
    off.render_rgba(&world, &camera, 0.0)
}

#[test]
fn small_fir_matches_reference() {
    let pixels = match render() {
        Ok(p) => p,
        Err(RenderError::NoAdapter) => {
            println!("skipped: no GPU adapter");
            return;
        }
        Err(e) => panic!("render failed: {e}"),
    };
    if std::env::var_os("TREEFIRE_BLESS").is_some() {
        let png = treefire_render::offscreen::encode_png(&pixels, 320, 240).unwrap();
        treefire::export::write_atomic(&reference(), &png).unwrap();
        println!("wrote {}", reference().display());
        return;
    }
    // The fire must be there: pixels much brighter and redder than sky or bark.
    let fire = pixels.chunks_exact(4).filter(|p| p[0] > 200 && p[0] as u16 > p[2] as u16 + 60).count();
    assert!(fire > 50, "only {fire} fire-coloured pixels");
    let bytes = std::fs::read(reference()).expect("reference image (TREEFIRE_BLESS=1 writes it)");
    let (want, w, h) = decode_png(&bytes).expect("reference decodes");
    assert_eq!((w, h), (320, 240), "reference size");
    let diff: f64 = pixels
        .chunks_exact(4)
        .zip(want.chunks_exact(4))
        .map(|(a, b)| (0..3).map(|c| (a[c] as f64 - b[c] as f64).abs()).sum::<f64>())
        .sum::<f64>()
        / (3.0 * 320.0 * 240.0);
    println!("mean absolute difference {diff:.3} levels (tolerance {TOLERANCE})");
    if diff > TOLERANCE {
        let out = std::env::temp_dir().join("small_fir_burning.actual.png");
        let png = treefire_render::offscreen::encode_png(&pixels, 320, 240).unwrap();
        let _ = std::fs::write(&out, png);
        panic!("render differs from the reference by {diff:.2} levels > {TOLERANCE}; actual image: {}", out.display());
    }
}
