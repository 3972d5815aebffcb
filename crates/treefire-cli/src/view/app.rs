//! The viewer application: one thread, one loop. Every drawn frame:
//! 1. the clock turns the wall time since the last frame into 0…3 fixed
//!    simulation steps (`clock`), run on this thread before drawing;
//! 2. the side panel's controls and sliders change the world (`panels`,
//!    `table2`);
//! 3. the mouse over the view moves the camera or runs a tool (`tools` →
//!    `treefire::interact`);
//! 4. the view is drawn by `treefire_render::Renderer` on eframe's wgpu
//!    device into a texture (`view3d`), which egui shows as an image under
//!    the HUD; then egui draws its frame.
//!
//! UI actions reach the `World` only between steps, through the same
//! library calls the tests make.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use eframe::egui::{self, Color32, ColorImage, Sense};
use eframe::egui_wgpu::RenderState;
use treefire::params::CombustionParams;
use treefire::scene::{Scene, TreeSpec};
use treefire::world::World;
use treefire_render::Camera;

use super::clock::SimClock;
use super::panels::{self, Action};
use super::tools::{self, Tool, Tools, ViewRect};
use super::view3d::{self, View3d};
use super::{screenshot, table2};

/// Most simulation steps per drawn frame.
pub const MAX_STEPS_PER_FRAME: u32 = 3;

/// `--frames` / `--screenshot`.
#[derive(Debug, Clone, Default)]
pub struct Script {
    /// Drawn frames before exiting.
    pub frames: Option<u64>,
    /// Where to save the window after those frames.
    pub screenshot: Option<PathBuf>,
    /// Render scale of the 3D view at start (`--render-scale`).
    pub render_scale: f32,
}

/// How a scripted run ended (read by `view::run` after the window closed).
#[derive(Debug, Default)]
pub struct Outcome {
    /// The error that ended it, if any.
    pub error: Option<String>,
    /// Frames drawn and their wall time, s.
    pub frames: u64,
    /// Wall time of the frames after the first, s.
    pub seconds: f64,
    /// Simulation steps run.
    pub steps: u64,
    /// Wall time spent in those steps, s (the rest of `seconds` is drawing: the 3D view, egui, presenting).
    pub sim_seconds: f64,
}

/// Frames per second over the last second.
struct Fps {
    since: Instant,
    count: u32,
    value: f32,
}

impl Fps {
    fn tick(&mut self) {
        self.count += 1;
        let s = self.since.elapsed().as_secs_f32();
        if s >= 0.5 {
            self.value = self.count as f32 / s;
            self.count = 0;
            self.since = Instant::now();
        }
    }
}

/// The running viewer.
pub struct ViewerApp {
    scene: Scene,
    label: String,
    world: World,
    clock: SimClock,
    playing: bool,
    camera: Camera,
    tool: Tool,
    tools: Tools,
    params: CombustionParams,
    load_path: String,
    status: String,
    error: Option<String>,
    fps: Fps,
    last: Option<Instant>,
    steps_avg: f32,
    view: Option<View3d>,
    view_error: Option<String>,
    render_scale: f32,
    /// Simulated time since the view last drew, s (the renderer's glow and sparks advance by it).
    undrawn: f32,
    script: Script,
    drawn: u64,
    first_frame: Option<Instant>,
    steps: u64,
    sim_seconds: f64,
    shot: Option<Receiver<Arc<ColorImage>>>,
    outcome: Arc<Mutex<Outcome>>,
}

impl ViewerApp {
    /// A viewer of `world`, built from `scene` (named `label`).
    pub fn new(scene: Scene, label: String, world: World, script: Script, outcome: Arc<Mutex<Outcome>>) -> Self {
        let camera = Camera::fit(&world);
        ViewerApp {
            params: scene.combustion.clone(),
            clock: SimClock::new(scene.simulation.dt, MAX_STEPS_PER_FRAME),
            load_path: String::new(),
            status: format!("{label}: {} tree(s)", world.trees.len()),
            scene,
            label,
            world,
            playing: true,
            camera,
            tool: Tool::Orbit,
            tools: Tools::default(),
            error: None,
            fps: Fps { since: Instant::now(), count: 0, value: 0.0 },
            last: None,
            steps_avg: 0.0,
            view: None,
            view_error: None,
            render_scale: script.render_scale.clamp(*view3d::SCALE_RANGE.start(), *view3d::SCALE_RANGE.end()),
            undrawn: 0.0,
            script,
            drawn: 0,
            first_frame: None,
            steps: 0,
            sim_seconds: 0.0,
            shot: None,
            outcome,
        }
    }

    /// Rebuilds the world from the scene, keeping the sliders' values.
    fn reset(&mut self) {
        match World::from_scene(&self.scene) {
            Ok(b) => {
                self.world = b.world;
                table2::apply(&mut self.world, &self.params);
                self.tools = Tools::default();
                self.clock = SimClock::new(self.scene.simulation.dt, MAX_STEPS_PER_FRAME);
                self.forget_view_state();
                self.status = format!("{}: reset", self.label);
                self.error = None;
            }
            Err(e) => self.error = Some(format!("reset: {e}")),
        }
    }

    /// Loads a scene or a tree file; on failure the error is shown and the current world kept.
    fn load(&mut self, path: &str) {
        match load_scene(Path::new(path), &self.scene) {
            Ok((scene, world, warnings)) => {
                self.params = scene.combustion.clone();
                self.scene = scene;
                self.world = world;
                self.tools = Tools::default();
                self.clock = SimClock::new(self.scene.simulation.dt, MAX_STEPS_PER_FRAME);
                self.forget_view_state();
                self.camera = Camera::fit(&self.world);
                self.label = path.to_string();
                self.status = format!("loaded {path}: {} tree(s){}", self.world.trees.len(), warn_note(&warnings));
                self.error = None;
            }
            Err(e) => self.error = Some(format!("{e:#}").replace('\n', " ")),
        }
    }

    /// After a reset or a load: the renderer's glow, browning and sparks belong to the old world.
    fn forget_view_state(&mut self) {
        if let Some(v) = &mut self.view {
            v.reset();
        }
        self.undrawn = 0.0;
    }

    fn step_simulation(&mut self, n: u32) {
        let dt = self.scene.simulation.dt;
        let t = Instant::now();
        let mut done = 0u32;
        for _ in 0..n {
            self.world.step(dt);
            done += 1;
            // A blown-up state is not stepped on: pause and say where (reset or load to go on).
            if let Err(b) = self.world.check_state() {
                self.playing = false;
                self.status = format!("{b}; paused (reset or load another scene)");
                eprintln!("warning: {b}");
                break;
            }
        }
        self.sim_seconds += t.elapsed().as_secs_f64();
        self.steps += done as u64;
        self.undrawn += done as f32 * dt;
    }

    /// Draws the world into the view's texture (making or resizing it to `size` first);
    /// `None` (and the reason in `view_error`) when the renderer cannot draw.
    fn draw_view(&mut self, rs: &RenderState, size: (u32, u32)) -> Option<&View3d> {
        let ready = match &mut self.view {
            Some(v) => v.resize(rs, size),
            None => View3d::new(rs, size).map(|v| self.view = Some(v)),
        };
        if let Err(e) = ready {
            self.view_error = Some(format!("the 3D view cannot be drawn: {e}"));
            return None;
        }
        self.view_error = None;
        let view = self.view.as_mut()?;
        view.draw(rs, &self.world, &self.camera, self.undrawn);
        self.undrawn = 0.0;
        Some(view)
    }

    /// `--frames` / `--screenshot`: after N frames, capture, save, close.
    fn script(&mut self, ctx: &egui::Context) {
        let Some(n) = self.script.frames else { return };
        if self.drawn == n {
            if self.script.screenshot.is_some() {
                let (tx, rx) = channel();
                ctx.request_screenshot(move |img| {
                    let _ = tx.send(img);
                });
                self.shot = Some(rx);
            } else {
                self.finish(ctx, None);
            }
        }
        if let (Some(rx), Some(path)) = (&self.shot, &self.script.screenshot) {
            if let Ok(img) = rx.try_recv() {
                let err = screenshot::save_png(path, &img).err().map(|e| crate::one_line(&e));
                self.finish(ctx, err);
            } else if self.drawn > n + 300 {
                self.finish(ctx, Some("the window system returned no screenshot after 300 frames".into()));
            }
        }
    }

    fn finish(&mut self, ctx: &egui::Context, error: Option<String>) {
        if let Ok(mut o) = self.outcome.lock() {
            o.error = error;
            o.frames = self.drawn;
            o.seconds = self.first_frame.map_or(0.0, |t| t.elapsed().as_secs_f64());
            o.steps = self.steps;
            o.sim_seconds = self.sim_seconds;
        }
        self.shot = None;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}

fn warn_note(w: &[String]) -> String {
    if w.is_empty() {
        String::new()
    } else {
        format!(" ({} warning(s): {})", w.len(), w[0])
    }
}

/// A scene file as is, or a tree file placed alone in `current`'s settings
/// (no emitters: light it with the ignite tool).
fn load_scene(path: &Path, current: &Scene) -> anyhow::Result<(Scene, World, Vec<String>)> {
    if path.as_os_str().is_empty() {
        anyhow::bail!("type the path of a scene (.toml) or tree file first");
    }
    let scene = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        Scene::load(path)?
    } else {
        if !path.is_file() {
            anyhow::bail!("{}: no such file", path.display());
        }
        let mut s = current.clone();
        s.trees = vec![TreeSpec { file: Some(path.to_path_buf()), ..Default::default() }];
        s.emitters.clear();
        s.domain.min = None;
        s.domain.max = None;
        s
    };
    let built = World::from_scene(&scene)?;
    Ok((scene, built.world, built.warnings))
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let now = Instant::now();
        let real_dt = self.last.map_or(0.0, |t| (now - t).as_secs_f32());
        self.last = Some(now);
        self.first_frame.get_or_insert(now);
        let n = if self.playing { self.clock.advance(real_dt) } else { 0 };
        self.step_simulation(n);
        self.steps_avg = 0.9 * self.steps_avg + 0.1 * n as f32;

        let mut action = Action::None;
        let image = self.view.as_ref().map_or((0, 0), |v| v.size());
        egui::Panel::right("controls").resizable(false).exact_size(320.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                action = panels::controls(
                    ui,
                    &mut self.playing,
                    &mut self.tool,
                    &mut self.load_path,
                    &self.status,
                    self.error.as_deref(),
                );
                ui.separator();
                panels::view_settings(ui, &mut self.render_scale, image);
                ui.separator();
                if panels::parameters(ui, &mut self.params) {
                    table2::apply(&mut self.world, &self.params);
                }
                ui.separator();
                panels::timings(ui, &self.world, self.fps.value, self.steps_avg);
            });
        });
        match action {
            Action::None => {}
            Action::Reset => self.reset(),
            Action::Step => self.step_simulation(1),
            Action::Load(p) => self.load(&p),
            Action::StopWind => {
                self.tools.wind.stop(&mut self.world);
                self.status = "wind off".into();
            }
        }

        egui::CentralPanel::no_frame().show(ui, |ui| {
            let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
            let painter = ui.painter_at(rect);
            // The image goes under the HUD and the tools' marks, but is drawn after the tools have moved the
            // camera, so that this frame shows this frame's camera.
            let image_slot = painter.add(egui::Shape::Noop);
            let size = view3d::image_size(rect, ctx.pixels_per_point(), self.render_scale);
            let hud =
                format!("{}   t = {:.2} s   {}", self.label, self.world.time, if self.playing { "" } else { "paused" });
            painter.text(
                rect.min + egui::vec2(8.0, 8.0),
                egui::Align2::LEFT_TOP,
                hud,
                egui::FontId::monospace(13.0),
                Color32::WHITE,
            );
            let view = ViewRect { rect, image: size };
            if let Some(msg) =
                tools::handle(ui, &response, view, &mut self.camera, self.tool, &mut self.tools, &mut self.world)
            {
                self.status = msg;
            }
            let drawn = match frame.wgpu_render_state() {
                Some(rs) => self.draw_view(rs, size).map(|v| v.texture_id()),
                None => {
                    self.view_error = Some("the 3D view needs eframe's wgpu renderer".into());
                    None
                }
            };
            match drawn {
                Some(id) => {
                    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                    painter.set(image_slot, egui::Shape::image(id, rect, uv, Color32::WHITE));
                }
                None => {
                    let msg = self.view_error.as_deref().unwrap_or("the 3D view is not drawn");
                    painter.set(image_slot, egui::Shape::rect_filled(rect, 0.0, Color32::from_gray(20)));
                    painter.text(
                        rect.center(),
                        egui::Align2::CENTER_CENTER,
                        msg,
                        egui::FontId::proportional(16.0),
                        Color32::from_rgb(255, 110, 90),
                    );
                }
            }
        });

        self.fps.tick();
        self.drawn += 1;
        self.script(&ctx);
        ctx.request_repaint();
    }
}
