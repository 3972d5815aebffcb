//! The side panel: run controls, tools, loading, the Table 2 sliders and the
//! timings. Each function draws one group and returns what the user asked for;
//! `app` carries it out.

use eframe::egui::{self, Color32, RichText};
use treefire::params::CombustionParams;
use treefire::world::World;

use super::table2::table2;
use super::tools::Tool;
use super::view3d;

/// What a control asked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Action {
    /// Nothing.
    None,
    /// Rebuild the world from the scene.
    Reset,
    /// Run one simulation step (while paused).
    Step,
    /// Load a scene (.toml) or a tree file.
    Load(String),
    /// Stop the user wind.
    StopWind,
}

/// Play / pause / step / reset, the tool buttons, the load field and the status line.
pub fn controls(
    ui: &mut egui::Ui,
    playing: &mut bool,
    tool: &mut Tool,
    load_path: &mut String,
    status: &str,
    error: Option<&str>,
) -> Action {
    let mut action = Action::None;
    ui.heading("treefire");
    ui.horizontal(|ui| {
        if ui.button(if *playing { "Pause" } else { "Play" }).clicked() {
            *playing = !*playing;
        }
        if ui.add_enabled(!*playing, egui::Button::new("Step")).clicked() {
            action = Action::Step;
        }
        if ui.button("Reset").clicked() {
            action = Action::Reset;
        }
    });
    ui.separator();
    ui.label("Tool (right drag orbits, middle or shift drag pans, wheel zooms)");
    ui.horizontal(|ui| {
        ui.selectable_value(tool, Tool::Orbit, "Orbit");
        ui.selectable_value(tool, Tool::Ignite, "Ignite").on_hover_text("click a branch");
        ui.selectable_value(tool, Tool::Drag, "Drag").on_hover_text("grab a branch and pull");
        ui.selectable_value(tool, Tool::Wind, "Wind").on_hover_text("drag along the ground: direction and strength");
    });
    if *tool == Tool::Wind && ui.button("Stop wind").clicked() {
        action = Action::StopWind;
    }
    ui.separator();
    ui.label("Scene (.toml) or tree file (json, obj, txt, mtg)");
    ui.horizontal(|ui| {
        let field = ui.add(egui::TextEdit::singleline(load_path).desired_width(190.0));
        let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("Load").clicked() || enter {
            action = Action::Load(load_path.trim().to_string());
        }
    });
    if let Some(e) = error {
        ui.label(RichText::new(e).color(Color32::from_rgb(255, 110, 90)));
    }
    ui.label(RichText::new(status).small());
    action
}

/// The 3D view's render scale: the fraction of the view's pixels the renderer draws (egui stretches the
/// image over the view). Lower is faster on a software adapter, whose volume ray march costs per pixel.
pub fn view_settings(ui: &mut egui::Ui, render_scale: &mut f32, image: (u32, u32)) {
    ui.horizontal(|ui| {
        ui.label("Render scale").on_hover_text("fraction of the view's pixels drawn by the renderer");
        ui.add(egui::Slider::new(render_scale, view3d::SCALE_RANGE).fixed_decimals(2));
    });
    ui.label(RichText::new(format!("3D view drawn at {} × {} px", image.0, image.1)).small());
}

/// The nine Table 2 sliders; true when one changed.
pub fn parameters(ui: &mut egui::Ui, p: &mut CombustionParams) -> bool {
    let mut changed = false;
    ui.label(RichText::new("Combustion ([P17] Table 2)").strong());
    egui::Grid::new("table2").num_columns(2).show(ui, |ui| {
        for s in &table2() {
            let mut v = s.get(p);
            ui.label(s.symbol()).on_hover_text(s.meaning());
            let mut slider = egui::Slider::new(&mut v, s.lo..=s.hi).logarithmic(s.log).suffix(format!(" {}", s.unit));
            if s.hi < 0.1 {
                slider = slider.custom_formatter(|x, _| format!("{x:.2e}"));
            }
            if ui.add(slider).changed() {
                s.set(p, v.clamp(s.lo, s.hi));
                changed = true;
            }
            ui.end_row();
        }
    });
    changed
}

/// TF, TT, TC of the last step ([P17 Table 1]), frames per second and the simulated time.
pub fn timings(ui: &mut egui::Ui, world: &World, fps: f32, steps_per_frame: f32) {
    let t = &world.timings;
    ui.label(RichText::new("Timings").strong());
    egui::Grid::new("timings").num_columns(2).show(ui, |ui| {
        for (name, v) in [("TF fire", t.fire_ms), ("TT tree", t.tree_ms), ("TC combustion", t.combustion_ms)] {
            ui.label(name);
            ui.label(format!("{v:7.1} ms"));
            ui.end_row();
        }
        ui.label("frames/s");
        ui.label(format!("{fps:7.1}"));
        ui.end_row();
        ui.label("steps/frame");
        ui.label(format!("{steps_per_frame:7.2}"));
        ui.end_row();
        ui.label("sim time");
        ui.label(format!("{:7.2} s", world.time));
        ui.end_row();
        ui.label("heat release");
        ui.label(format!("{:7.0} W", world.trees.iter().map(|t| t.heat_release_rate()).sum::<f64>()));
        ui.end_row();
    });
}
