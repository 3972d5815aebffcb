//! A CPU sketch of the scene drawn with egui's painter: sky, ground grid,
//! branches as lines of their projected width coloured bark → char → ember,
//! leaves as dots, hot air as blackbody-coloured splats and smoke as grey
//! ones. It is what the view shows where the wgpu renderer
//! (`treefire-render`) is not used.

use eframe::egui::{self, Color32, Pos2, Rect, Stroke};
use treefire::glam::{Mat4, Vec3};
use treefire::world::World;

use super::camera::Camera;

/// Per-element colour inputs, reused every frame (allocated on resize only).
#[derive(Default)]
pub struct SketchScratch {
    hottest: Vec<f32>,
    burnt: Vec<f32>,
    count: Vec<u32>,
    splats: Vec<(f32, Pos2, f32, Color32)>,
}

/// Blackbody-like ramp of a flame at `t` °C: dark red at 500, orange at 900,
/// yellow-white above 1200 (after the look of Nguyen et al. 2002).
pub fn flame_colour(t: f32) -> Color32 {
    let s = ((t - 400.0) / 900.0).clamp(0.0, 1.0);
    let r = 255.0 * (0.55 + 0.45 * (s * 2.0).min(1.0));
    let g = 255.0 * (s * s).min(1.0) * 0.9 + 20.0 * s;
    let b = 255.0 * ((s - 0.7) / 0.3).clamp(0.0, 1.0) * 0.7;
    Color32::from_rgb(r as u8, g.min(255.0) as u8, b as u8)
}

/// Bark brown darkening to char black with the burnt fraction `f`, glowing as an ember above 350 °C.
pub fn bark_colour(burnt: f32, t_s: f32) -> Color32 {
    let f = burnt.clamp(0.0, 1.0);
    let (r, g, b) = (110.0 * (1.0 - f) + 25.0 * f, 75.0 * (1.0 - f) + 22.0 * f, 45.0 * (1.0 - f) + 20.0 * f);
    let glow = ((t_s - 350.0) / 500.0).clamp(0.0, 1.0);
    let e = flame_colour(t_s.max(600.0));
    let mix = |a: f32, c: u8| (a * (1.0 - glow) + c as f32 * glow) as u8;
    Color32::from_rgb(mix(r, e.r()), mix(g, e.g()), mix(b, e.b()))
}

/// Draws the world into `rect`.
pub fn draw(painter: &egui::Painter, rect: Rect, camera: &Camera, world: &World, s: &mut SketchScratch) {
    let (w, h) = (rect.width(), rect.height());
    let vp = camera.view_proj(w / h);
    let to_screen =
        |p: Vec3| camera.project(&vp, p, w, h).map(|(x, y, d)| (Pos2::new(rect.min.x + x, rect.min.y + y), d));
    sky_and_ground(painter, rect, camera, &to_screen);
    for tree in &world.trees {
        branches(painter, tree, camera, &vp, rect, s);
        for (i, &p) in tree.leaf_positions.iter().enumerate() {
            if let Some((q, _)) = to_screen(p) {
                let left = tree.leaves.m.get(i).zip(tree.leaves.m0.get(i)).map_or(1.0, |(m, m0)| m / m0.max(1e-12));
                let c = Color32::from_rgb((60.0 + 60.0 * (1.0 - left)) as u8, (110.0 * left + 30.0) as u8, 30);
                if left > 0.05 {
                    painter.circle_filled(q, 1.5 + 1.5 * left, c);
                }
            }
        }
    }
    fire(painter, world, &to_screen, camera, h, s);
}

fn sky_and_ground(
    painter: &egui::Painter,
    rect: Rect,
    camera: &Camera,
    to_screen: &dyn Fn(Vec3) -> Option<(Pos2, f32)>,
) {
    painter.rect_filled(rect, 0.0, Color32::from_rgb(28, 34, 48));
    let step = (camera.distance / 8.0).max(0.05);
    let n = 12;
    let c = Vec3::new((camera.target.x / step).round() * step, 0.0, (camera.target.z / step).round() * step);
    let stroke = Stroke::new(1.0, Color32::from_rgb(60, 66, 60));
    for i in -n..=n {
        let o = i as f32 * step;
        let e = n as f32 * step;
        for (a, b) in [(Vec3::new(o, 0.0, -e), Vec3::new(o, 0.0, e)), (Vec3::new(-e, 0.0, o), Vec3::new(e, 0.0, o))] {
            if let (Some((p, _)), Some((q, _))) = (to_screen(c + a), to_screen(c + b)) {
                painter.line_segment([p, q], stroke);
            }
        }
    }
}

fn branches(
    painter: &egui::Painter,
    tree: &treefire::world::BurningTree,
    camera: &Camera,
    vp: &Mat4,
    rect: Rect,
    s: &mut SketchScratch,
) {
    let rods = &tree.rods;
    let ne = rods.element_count();
    s.hottest.clear();
    s.hottest.resize(ne, f32::MIN);
    s.burnt.clear();
    s.burnt.resize(ne, 0.0);
    s.count.clear();
    s.count.resize(ne, 0);
    let (el, surf) = (&tree.model.mesh.elements, &tree.surface);
    for i in 0..el.len() {
        let e = el.element[i] as usize;
        if e < ne {
            s.hottest[e] = s.hottest[e].max(surf.t_s[i]);
            s.burnt[e] += 1.0 - surf.m[i] / surf.m0[i].max(1e-12);
            s.count[e] += 1;
        }
    }
    let (w, h) = (rect.width(), rect.height());
    let px_per_m = h / (2.0 * (0.5 * camera.fov_y).tan());
    for e in 0..ne {
        let (a, b) = (rods.x[rods.elem_a[e] as usize], rods.x[rods.elem_b[e] as usize]);
        let (Some(pa), Some(pb)) = (camera.project(vp, a, w, h), camera.project(vp, b, w, h)) else { continue };
        let width = (2.0 * rods.elem_radius[e] * px_per_m / (0.5 * (pa.2 + pb.2))).clamp(1.0, 40.0);
        let burnt = if s.count[e] > 0 { s.burnt[e] / s.count[e] as f32 } else { 0.0 };
        let c = bark_colour(burnt, s.hottest[e]);
        let o = rect.min.to_vec2();
        painter.line_segment([Pos2::new(pa.0, pa.1) + o, Pos2::new(pb.0, pb.1) + o], Stroke::new(width, c));
    }
}

fn fire(
    painter: &egui::Painter,
    world: &World,
    to_screen: &dyn Fn(Vec3) -> Option<(Pos2, f32)>,
    camera: &Camera,
    h: f32,
    s: &mut SketchScratch,
) {
    let dom = world.fluid.domain();
    let sd = dom.scalar_dims();
    let hx = dom.scalar_dx();
    let stride = ((sd.nx.max(sd.ny).max(sd.nz) as f32 / 48.0).ceil() as usize).max(1);
    let (t, smoke) = (world.fluid.temperature_excess(), world.fluid.smoke());
    let amb = world.fluid.ambient();
    let px_per_m = h / (2.0 * (0.5 * camera.fov_y).tan());
    s.splats.clear();
    for k in (0..sd.nz).step_by(stride) {
        for j in (0..sd.ny).step_by(stride) {
            for i in (0..sd.nx).step_by(stride) {
                let q = sd.idx(i, j, k);
                let (te, sm) = (t[q], smoke[q]);
                if te < 150.0 && sm < 0.05 {
                    continue;
                }
                let p = dom.origin + (Vec3::new(i as f32, j as f32, k as f32) + 0.5) * hx;
                let Some((pos, depth)) = to_screen(p) else { continue };
                let r = (0.8 * stride as f32 * hx * px_per_m / depth).clamp(1.0, 60.0);
                let c = if te >= 150.0 {
                    let a = ((te - 150.0) / 400.0).clamp(0.15, 1.0);
                    flame_colour(amb + te).gamma_multiply(a)
                } else {
                    Color32::from_rgba_unmultiplied(40, 40, 44, (sm.min(1.0) * 90.0) as u8)
                };
                s.splats.push((depth, pos, r, c));
            }
        }
    }
    s.splats.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
    for &(_, pos, r, c) in &s.splats {
        painter.circle_filled(pos, r, c);
    }
}
