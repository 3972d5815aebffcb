//! The 3D view drawn by `treefire_render::Renderer` (the renderer of
//! `treefire render`) on eframe's own wgpu device, into a texture that egui
//! shows as an image.
//!
//! The texture is `Rgba8Unorm` (what egui samples: gamma-encoded bytes, like
//! its own textures) with an `Rgba8UnormSrgb` view that the renderer draws
//! into, so the renderer's linear output is sRGB-encoded by the hardware and
//! egui shows it unchanged. Its size is the view's rectangle in physical
//! pixels times the render scale (egui stretches it with linear filtering):
//! the renderer's volume ray march costs time per pixel, which matters on a
//! software adapter.

use eframe::egui::{self, Rect, TextureId};
use eframe::egui_wgpu::RenderState;
use eframe::wgpu;
use treefire::world::World;
use treefire_render::{Camera, RenderError, Renderer};

/// Format egui samples user textures in.
const EGUI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Format the renderer draws in (the same bytes, sRGB-encoded on write).
const RENDER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Smallest and largest render scale.
pub const SCALE_RANGE: std::ops::RangeInclusive<f32> = 0.1..=1.0;

/// The renderer and the texture it draws the view into.
pub struct View3d {
    renderer: Renderer,
    texture: wgpu::Texture,
    render_view: wgpu::TextureView,
    id: TextureId,
    size: (u32, u32),
}

impl View3d {
    /// A view of `size` pixels on eframe's device, its texture registered with egui.
    pub fn new(rs: &RenderState, size: (u32, u32)) -> Result<View3d, RenderError> {
        let renderer = Renderer::new(&rs.device, &rs.queue, RENDER_FORMAT, size.0, size.1)?;
        let (texture, egui_view, render_view) = target(&rs.device, size);
        let id = rs.renderer.write().register_native_texture(&rs.device, &egui_view, wgpu::FilterMode::Linear);
        Ok(View3d { renderer, texture, render_view, id, size })
    }

    /// The egui texture the view is drawn into.
    pub fn texture_id(&self) -> TextureId {
        self.id
    }

    /// Size of the drawn image, pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Forgets the renderer's own state (glow, browning, sparks): after a reset or a load.
    pub fn reset(&mut self) {
        self.renderer.reset();
    }

    /// Resizes the texture and the renderer's targets to `size` (a no-op when unchanged or invalid).
    pub fn resize(&mut self, rs: &RenderState, size: (u32, u32)) -> Result<(), RenderError> {
        if size == self.size {
            return Ok(());
        }
        let max = rs.device.limits().max_texture_dimension_2d;
        if size.0 > max || size.1 > max {
            return Err(RenderError::BadSize { width: size.0, height: size.1, max });
        }
        self.renderer.resize(&rs.device, size.0, size.1);
        let (texture, egui_view, render_view) = target(&rs.device, size);
        rs.renderer.write().update_egui_texture_from_wgpu_texture(
            &rs.device,
            &egui_view,
            wgpu::FilterMode::Linear,
            self.id,
        );
        self.texture.destroy();
        (self.texture, self.render_view, self.size) = (texture, render_view, size);
        Ok(())
    }

    /// Uploads `world` (advancing glow and sparks by `dt`, the simulated time since the last call)
    /// and draws it from `camera`. The work is submitted to eframe's queue before egui's, so the
    /// image is complete when egui samples it.
    pub fn draw(&mut self, rs: &RenderState, world: &World, camera: &Camera, dt: f32) {
        self.renderer.update(&rs.device, &rs.queue, world, dt);
        self.renderer.render(&rs.device, &rs.queue, &self.render_view, camera);
    }
}

/// Pixel size of the image for a view `rect` (points) at `pixels_per_point` and render `scale`.
pub fn image_size(rect: Rect, pixels_per_point: f32, scale: f32) -> (u32, u32) {
    let s = pixels_per_point.max(0.1) * scale.clamp(*SCALE_RANGE.start(), *SCALE_RANGE.end());
    let px = |v: f32| ((v * s).round() as u32).max(1);
    (px(rect.width()), px(rect.height()))
}

/// Screen point `p` in the view `rect` → pixel of a `size` image stretched over it (origin top left).
pub fn to_image(rect: Rect, size: (u32, u32), p: egui::Pos2) -> (f32, f32) {
    let (w, h) = (size.0 as f32, size.1 as f32);
    ((p.x - rect.min.x) / rect.width().max(1e-3) * w, (p.y - rect.min.y) / rect.height().max(1e-3) * h)
}

/// Pixel of a `size` image stretched over `rect` → screen point.
pub fn from_image(rect: Rect, size: (u32, u32), x: f32, y: f32) -> egui::Pos2 {
    let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
    rect.min + egui::vec2(x / w * rect.width(), y / h * rect.height())
}

/// The texture (sampled by egui) and its two views: egui's (`Rgba8Unorm`) and the renderer's (sRGB).
fn target(device: &wgpu::Device, (w, h): (u32, u32)) -> (wgpu::Texture, wgpu::TextureView, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("viewer 3d view"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: EGUI_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[RENDER_FORMAT],
    });
    let egui_view = texture.create_view(&Default::default());
    let render_view =
        texture.create_view(&wgpu::TextureViewDescriptor { format: Some(RENDER_FORMAT), ..Default::default() });
    (texture, egui_view, render_view)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_pixels_and_screen_points_map_both_ways() {
        let rect = Rect::from_min_size(egui::pos2(10.0, 20.0), egui::vec2(960.0, 780.0));
        let size = image_size(rect, 1.0, 0.5);
        assert_eq!(size, (480, 390));
        assert_eq!(image_size(rect, 2.0, 5.0), (1920, 1560), "scale is clamped to 1");
        assert_eq!(image_size(Rect::from_min_size(egui::Pos2::ZERO, egui::Vec2::ZERO), 1.0, 0.5), (1, 1));
        let p = egui::pos2(500.0, 123.0);
        let (x, y) = to_image(rect, size, p);
        assert!((x - 245.0).abs() < 1e-3 && (y - 51.5).abs() < 1e-3, "{x} {y}");
        let back = from_image(rect, size, x, y);
        assert!((back - p).length() < 1e-3, "{back:?}");
    }
}
