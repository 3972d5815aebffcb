//! `treefire render [SCENE] --out DIR [--fps N] [--width W --height H] [--duration S]`:
//! simulates at the scene's fixed dt and writes `frame_00000.png`, … at the
//! requested frame rate with the offscreen renderer, then `render.mp4` when
//! `ffmpeg` is on the PATH.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use treefire::scene::Scene;
use treefire::world::World;
use treefire::world_builder::default_scene;
use treefire_render::{Camera, Offscreen};

#[derive(Args)]
pub struct RenderArgs {
    /// Scene file (TOML). Without it, the built-in default scene.
    pub scene: Option<PathBuf>,
    /// Output folder for the frames and the MP4.
    #[arg(long, default_value = "treefire-render")]
    pub out: PathBuf,
    /// Frames per second of simulated time.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub fps: f32,
    /// Image width, px.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Image height, px.
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Simulated seconds (overrides the scene's simulation.duration).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f32>,
    /// No progress lines on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: &RenderArgs) -> Result<()> {
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 1000.0) {
        bail!("--fps must be in (0, 1000], got {}", args.fps);
    }
    let mut scene = match &args.scene {
        Some(p) => Scene::load(p)?,
        None => default_scene(),
    };
    if let Some(d) = args.duration {
        scene.simulation.duration = d;
        let path = args.scene.clone().unwrap_or_else(|| PathBuf::from("default scene"));
        scene.validate(&path).context("--duration")?;
    }
    // The adapter first: without one, fail before simulating anything.
    let mut off = Offscreen::new(args.width, args.height)?;
    treefire::run::prepare_out_dir(&args.out)?;
    let built = World::from_scene(&scene)?;
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    let mut world = built.world;
    let camera = Camera::fit(&world);
    let dt = scene.simulation.dt;
    let steps = (scene.simulation.duration / dt).round() as u64;
    let frame_dt = 1.0 / args.fps as f64;
    if !args.quiet {
        let images = (scene.simulation.duration as f64 * args.fps as f64).floor() as u64 + 1;
        eprintln!(
            "treefire render: {images} image(s) ({:.1} s at {:.1} frames/s; change with --duration and --fps), {} \
             step(s) of {dt} s, {}x{} on {}, into {}",
            scene.simulation.duration,
            args.fps,
            steps,
            args.width,
            args.height,
            off.adapter_name(),
            args.out.display()
        );
    }
    let (mut frame, mut next_t, mut last_t) = (0u32, 0.0f64, 0.0f64);
    let (mut render_s, started) = (0.0f64, Instant::now());
    let mut last_report = Instant::now();
    for step in 0..=steps {
        if step > 0 {
            world.step(dt);
            // No image of a blown-up state: stop with the frames drawn so far.
            if let Err(b) = world.check_state() {
                anyhow::bail!("{b}; stopped, kept the {frame} image(s) before it in {}", args.out.display());
            }
        }
        // Half a step of slack: f32 steps do not add up to the frame times exactly.
        if world.time + 0.5 * (dt as f64) < next_t {
            continue;
        }
        let t = Instant::now();
        off.render_rgba(&world, &camera, (world.time - last_t) as f32)?;
        let path = args.out.join(format!("frame_{frame:05}.png"));
        off.save_png(&path)?;
        render_s += t.elapsed().as_secs_f64();
        last_t = world.time;
        frame += 1;
        next_t = frame as f64 * frame_dt;
        if !args.quiet && last_report.elapsed().as_secs_f32() > 5.0 {
            last_report = Instant::now();
            eprintln!("  t = {:7.2} s  frame {frame}  ({:.0} s elapsed)", world.time, started.elapsed().as_secs_f64());
        }
    }
    if !args.quiet {
        eprintln!(
            "wrote {frame} frame(s) to {}; rendering {:.1} ms per frame (upload, draw, read back, PNG)",
            args.out.display(),
            1e3 * render_s / frame.max(1) as f64
        );
    }
    encode_mp4(&args.out, args.fps, args.quiet)
}

/// `render.mp4` from the frames with ffmpeg when it is on the PATH (written to a
/// temporary name, then renamed); a note otherwise.
fn encode_mp4(dir: &Path, fps: f32, quiet: bool) -> Result<()> {
    let tmp = dir.join(".render.mp4.tmp.mp4");
    let out = dir.join("render.mp4");
    let status = Command::new("ffmpeg")
        .args(["-y", "-loglevel", "error", "-framerate", &format!("{fps}"), "-i"])
        .arg(dir.join("frame_%05d.png"))
        .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .arg(&tmp)
        .status();
    match status {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("note: ffmpeg is not on the PATH; skipped render.mp4 (the PNG frames are written)");
            Ok(())
        }
        Err(e) => Err(e).context("running ffmpeg"),
        Ok(s) if !s.success() => {
            let _ = std::fs::remove_file(&tmp);
            bail!("ffmpeg failed ({s}) encoding {}", out.display())
        }
        Ok(_) => {
            std::fs::rename(&tmp, &out).with_context(|| format!("{}: cannot write", out.display()))?;
            if !quiet {
                eprintln!("wrote {}", out.display());
            }
            Ok(())
        }
    }
}
