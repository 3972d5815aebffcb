//! `treefire view [SCENE] [--frames N] [--screenshot PATH]`: the interactive
//! viewer ([P17 §7]). A window (winit 0.30 through eframe 0.37, drawn with
//! wgpu) with the 3D view, the ignite / drag / wind tools, play / pause /
//! step / reset, loading, the Table 2 sliders and the timings.
//!
//! - `app`: the application and its frame loop;
//! - `clock`: fixed simulation steps decoupled from drawing;
//! - `tools`: mouse → `treefire_render::Camera` (orbit, pan, zoom, picking
//!   rays) and `treefire::interact`;
//! - `panels`, `table2`: the side panel and its sliders;
//! - `view3d`: the 3D view drawn by `treefire_render::Renderer` on eframe's
//!   wgpu device into a texture egui shows;
//! - `screenshot`: PNG of the window.

mod app;
mod clock;
mod panels;
mod screenshot;
mod table2;
mod tools;
mod view3d;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::{bail, Context, Result};
use clap::Args;
use eframe::egui;
use treefire::scene::Scene;
use treefire::world::World;
use treefire::world_builder::default_scene;

use app::{Outcome, Script, ViewerApp};

/// What to tell a user without a GPU adapter.
const NO_ADAPTER_HINT: &str =
    "no usable GPU adapter (for a software one install Mesa's Vulkan driver: apt-get install mesa-vulkan-drivers)";

#[derive(Args)]
pub struct ViewArgs {
    /// Scene file (TOML). Without it, the built-in default scene.
    pub scene: Option<PathBuf>,
    /// Draw this many frames, then exit (with --screenshot: after saving it).
    #[arg(long)]
    pub frames: Option<u64>,
    /// Save the window as a PNG after --frames frames (default 60), then exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Window width, logical pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Window height, logical pixels.
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    /// Fraction (0.1–1) of the 3D view's pixels the renderer draws, stretched over the view; also a slider
    /// in the panel. Below 1 on a software adapter, where the volume ray march costs per pixel.
    #[arg(long, default_value_t = DEFAULT_RENDER_SCALE, allow_negative_numbers = true)]
    pub render_scale: f32,
}

/// Default `--render-scale`.
const DEFAULT_RENDER_SCALE: f32 = 0.5;

pub fn run(args: &ViewArgs) -> Result<()> {
    if !(args.render_scale.is_finite() && view3d::SCALE_RANGE.contains(&args.render_scale)) {
        bail!("--render-scale {}: must be between 0.1 and 1", args.render_scale);
    }
    let (scene, label) = match &args.scene {
        Some(p) => (Scene::load(p)?, p.display().to_string()),
        None => (default_scene(), "default scene".to_string()),
    };
    let built = World::from_scene(&scene)?;
    for w in &built.warnings {
        eprintln!("warning: {w}");
    }
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        bail!(
            "cannot open a window: neither DISPLAY nor WAYLAND_DISPLAY is set (headless? try xvfb-run treefire view …)"
        );
    }
    let script = Script {
        frames: args.frames.or(args.screenshot.as_ref().map(|_| 60)),
        screenshot: args.screenshot.clone(),
        render_scale: args.render_scale,
    };
    let scripted = script.frames.is_some();
    let outcome = Arc::new(Mutex::new(Outcome::default()));
    let mut options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(format!("treefire — {label}"))
            .with_inner_size([args.width as f32, args.height as f32]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    // Draw as fast as the machine can (the fps the timing panel reports), not at the display rate.
    options.wgpu_options.surface.present_mode = eframe::wgpu::PresentMode::AutoNoVsync;
    vulkan_device(&mut options.wgpu_options.wgpu_setup);
    let world = built.world;
    let out = outcome.clone();
    let result = eframe::run_native(
        "treefire",
        options,
        Box::new(move |cc| {
            if cc.wgpu_render_state.is_none() {
                return Err(NO_ADAPTER_HINT.into());
            }
            Ok(Box::new(ViewerApp::new(scene, label, world, script, out)))
        }),
    );
    if let Err(e) = result {
        let msg = e.to_string();
        let adapter = msg.to_lowercase().contains("adapter") || matches!(e, eframe::Error::Wgpu(_));
        if adapter {
            bail!("cannot start the viewer: {msg}; {NO_ADAPTER_HINT}");
        }
        if matches!(e, eframe::Error::Winit(_) | eframe::Error::WinitEventLoop(_))
            || msg.contains("EventLoopError")
            || msg.contains("os error at")
        {
            let display = std::env::var("DISPLAY").or_else(|_| std::env::var("WAYLAND_DISPLAY")).unwrap_or_default();
            bail!(
                "cannot open a window: no display server answers at `{display}` (check DISPLAY, or run headless with \
                 xvfb-run treefire view …, or use treefire render)"
            );
        }
        bail!("cannot open a window: {msg}");
    }
    let o = outcome.lock().map_err(|_| anyhow::anyhow!("viewer state poisoned"))?;
    if let Some(e) = &o.error {
        bail!("{e}");
    }
    if scripted {
        if let Some(p) = &args.screenshot {
            std::fs::metadata(p).with_context(|| format!("{}: screenshot missing after the run", p.display()))?;
            eprintln!("treefire view: wrote {}", p.display());
        }
        let fps = if o.seconds > 0.0 { (o.frames.saturating_sub(1)) as f64 / o.seconds } else { 0.0 };
        eprintln!(
            "treefire view: {} frames in {:.1} s ({fps:.1} frames/s), {} simulation steps taking {:.1} s",
            o.frames, o.seconds, o.steps, o.sim_seconds
        );
    }
    Ok(())
}

/// eframe's device as the renderer needs it: Vulkan only (a software adapter such as Mesa's lavapipe
/// allowed), as `treefire_render::Offscreen` (its volume pass reads the scene depth with `textureLoad`,
/// which wgpu cannot translate to GL), with the adapter's own limits rather than the portable defaults.
fn vulkan_device(setup: &mut eframe::egui_wgpu::WgpuSetup) {
    if let eframe::egui_wgpu::WgpuSetup::CreateNew(new) = setup {
        new.instance_descriptor.backends = eframe::wgpu::Backends::VULKAN;
        new.device_descriptor = Arc::new(|adapter| eframe::wgpu::DeviceDescriptor {
            label: Some("treefire view"),
            required_limits: adapter.limits(),
            ..Default::default()
        });
    }
}
