//! Mouse input over the 3D view: camera (orbit with the left button in the
//! orbit tool or the right button always, pan with the middle button or
//! shift + left, zoom with the wheel) and the ignite / drag / wind tools,
//! which call `treefire::interact` exactly as the tests do.
//!
//! Picking rays come from the camera the view is drawn with, through the
//! pixel of the drawn image under the mouse (`view3d::to_image`), so a tool
//! hits what is on the screen at any render scale.

use eframe::egui::{self, Color32, PointerButton, Pos2, Rect, Response, Stroke};
use treefire::glam::Vec3;
use treefire::interact::drag_on_ground;
use treefire::interact::{ignite, pick, Drag, Ray, UserWind, DRAG_STIFFNESS, IGNITE_SECONDS};
use treefire::world::World;

use treefire_render::Camera;

use super::view3d;

/// What a left click-drag in the view does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tool {
    /// Orbit the camera.
    Orbit,
    /// Click a branch: a torch burns there for a few seconds.
    Ignite,
    /// Grab a branch and pull; release and it sways back.
    Drag,
    /// Click-drag on the ground: wind along the drag, stronger the longer.
    Wind,
}

/// Tool state kept between frames.
#[derive(Debug, Default)]
pub struct Tools {
    /// A grab in progress.
    pub drag: Option<Drag>,
    /// The user's wind emitter.
    pub wind: UserWind,
    /// Where a wind drag started on the ground plane, m.
    pub wind_from: Option<Vec3>,
    /// Height of the wind drag plane, m.
    pub wind_y: f32,
}

/// Where the view is on the screen and the size of the image drawn into it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewRect {
    /// The view on the screen, points.
    pub rect: Rect,
    /// The drawn image (stretched over `rect`), pixels.
    pub image: (u32, u32),
}

/// The ray under screen point `p` of the view.
pub fn ray_at(camera: &Camera, view: ViewRect, p: Pos2) -> Option<Ray> {
    let (x, y) = view3d::to_image(view.rect, view.image, p);
    camera.pick_ray(x, y, view.image.0 as f32, view.image.1 as f32)
}

/// Screen point of world point `p` as drawn in the view, if in front of the camera.
pub fn screen_of(camera: &Camera, view: ViewRect, p: Vec3) -> Option<Pos2> {
    let (w, h) = (view.image.0 as f32, view.image.1 as f32);
    camera.project(p, w, h).map(|(x, y, _)| view3d::from_image(view.rect, view.image, x, y))
}

/// Handles this frame's pointer input over the view; returns a status line for what a tool did.
pub fn handle(
    ui: &egui::Ui,
    response: &Response,
    view: ViewRect,
    camera: &mut Camera,
    tool: Tool,
    tools: &mut Tools,
    world: &mut World,
) -> Option<String> {
    let shift = ui.input(|i| i.modifiers.shift);
    let delta = response.drag_delta();
    if response.dragged_by(PointerButton::Middle) || (shift && response.dragged_by(PointerButton::Primary)) {
        camera.pan(delta.x, delta.y, view.rect.height());
        return None;
    }
    if response.dragged_by(PointerButton::Secondary)
        || (tool == Tool::Orbit && response.dragged_by(PointerButton::Primary))
    {
        camera.orbit(delta.x, delta.y);
    }
    if response.hovered() {
        let wheel = ui.input(|i| i.smooth_scroll_delta.y);
        if wheel != 0.0 {
            camera.zoom(wheel);
        }
    }
    let pointer = response.interact_pointer_pos().or(response.hover_pos());
    let ray = pointer.and_then(|p| ray_at(camera, view, p));
    match tool {
        Tool::Orbit => None,
        Tool::Ignite if response.clicked_by(PointerButton::Primary) => {
            let hit = ray.as_ref().and_then(|r| pick(world, r))?;
            Some(match ignite(world, &hit, IGNITE_SECONDS) {
                Ok(_) => format!("torch on tree {} at {:.2?} for {IGNITE_SECONDS} s", hit.tree, hit.point.to_array()),
                Err(e) => format!("ignite: {e}"),
            })
        }
        Tool::Ignite => None,
        Tool::Drag => drag_tool(response, camera, tools, world, ray),
        Tool::Wind => wind_tool(ui, response, view, camera, tools, world, ray),
    }
}

fn drag_tool(
    response: &Response,
    camera: &Camera,
    tools: &mut Tools,
    world: &mut World,
    ray: Option<Ray>,
) -> Option<String> {
    if response.drag_started_by(PointerButton::Primary) {
        let hit = ray.as_ref().and_then(|r| pick(world, r))?;
        tools.drag = Drag::start(world, &hit, camera.forward(), DRAG_STIFFNESS);
        return tools.drag.map(|d| format!("grabbed particle {} of tree {}", d.particle, d.tree));
    }
    if let (Some(d), Some(r)) = (tools.drag, ray) {
        if response.dragged_by(PointerButton::Primary) {
            d.update(world, &r);
        }
    }
    if response.drag_stopped() {
        if let Some(d) = tools.drag.take() {
            d.release(world);
            return Some("released".into());
        }
    }
    None
}

fn wind_tool(
    ui: &egui::Ui,
    response: &Response,
    view: ViewRect,
    camera: &Camera,
    tools: &mut Tools,
    world: &mut World,
    ray: Option<Ray>,
) -> Option<String> {
    if response.drag_started_by(PointerButton::Primary) {
        tools.wind_y = ray.as_ref().and_then(|r| pick(world, r)).map_or(camera.target.y, |h| h.point.y);
        let p = Vec3::new(0.0, tools.wind_y, 0.0);
        tools.wind_from = ray.and_then(|r| r.hit_plane(p, Vec3::Y));
    }
    let from = tools.wind_from?;
    let start = ui.ctx().input(|i| i.pointer.press_origin());
    let (a, b) = match (start.and_then(|s| ray_at(camera, view, s)), ray) {
        (Some(s), Some(r)) => drag_on_ground(&s, &r, tools.wind_y).unwrap_or((from, from)),
        _ => (from, from),
    };
    // The arrow of the wind being set.
    if let (Some(p), Some(q)) = (screen_of(camera, view, a), screen_of(camera, view, b)) {
        ui.painter().arrow(p, q - p, Stroke::new(3.0, Color32::from_rgb(120, 200, 255)));
    }
    if response.drag_stopped() {
        tools.wind_from = None;
        return Some(match tools.wind.from_drag(world, a, b) {
            Ok(()) if tools.wind.speed > 0.0 => {
                let d = tools.wind.direction;
                format!("wind {:.1} m/s toward ({:.2}, {:.2}, {:.2})", tools.wind.speed, d.x, d.y, d.z)
            }
            Ok(()) => "wind off".into(),
            Err(e) => format!("wind: {e}"),
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use treefire::world_builder::default_scene;

    /// The picking ray through the screen point where a branch is drawn hits that branch, at half render scale
    /// in a view that does not start at the window's corner and has another aspect than the fitted camera's.
    #[test]
    fn the_ray_under_a_drawn_branch_hits_it_at_any_render_scale() {
        let world = World::from_scene(&default_scene()).unwrap().world;
        let camera = Camera::fit(&world);
        let rect = Rect::from_min_size(egui::pos2(30.0, 12.0), egui::vec2(960.0, 780.0));
        let rods = &world.trees[0].rods;
        let mut hits = 0;
        for scale in [1.0, 0.5, 0.25] {
            let view = ViewRect { rect, image: view3d::image_size(rect, 1.0, scale) };
            for e in (0..rods.element_count()).step_by(97) {
                let (a, b) = (rods.x[rods.elem_a[e] as usize], rods.x[rods.elem_b[e] as usize]);
                let mid = 0.5 * (a + b);
                let p = screen_of(&camera, view, mid).expect("the fitted camera sees the tree");
                assert!(rect.contains(p), "element {e} drawn at {p:?}, outside the view");
                let ray = ray_at(&camera, view, p).unwrap();
                let hit = pick(&world, &ray).expect("the ray through a drawn branch hits the tree");
                // What is hit is on the ray through that point, no farther than the branch itself.
                let back = screen_of(&camera, view, hit.point).unwrap();
                assert!((back - p).length() < 0.5, "hit drawn at {back:?}, the mouse at {p:?}");
                assert!(hit.distance <= (mid - ray.origin).length() + 1e-3, "hit beyond the branch");
                hits += (hit.element == e) as usize;
            }
        }
        assert!(hits > 0, "no ray hit the very element it was aimed at");
    }
}
