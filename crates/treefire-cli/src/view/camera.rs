//! The orbit camera of the viewer: a point `target` looked at from `distance`
//! along a direction given by `yaw` (about +Y) and `pitch` (above the ground
//! plane). Right-handed, +Y up, wgpu clip depth 0..1.
//!
//! Same fields and methods as `treefire_render::Camera`, so the view can hand
//! it to the renderer once that lands.

use treefire::glam::{Mat4, Vec3, Vec4};
use treefire::interact::Ray;
use treefire::world::World;

/// An orbiting perspective camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Point looked at, m.
    pub target: Vec3,
    /// Distance from the target, m.
    pub distance: f32,
    /// Angle about +Y, rad (0 looks along −Z from +Z).
    pub yaw: f32,
    /// Angle above the horizontal, rad, in (−π/2, π/2).
    pub pitch: f32,
    /// Vertical field of view, rad.
    pub fov_y: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera { target: Vec3::new(0.0, 1.0, 0.0), distance: 4.0, yaw: 0.5, pitch: 0.25, fov_y: 45f32.to_radians() }
    }
}

impl Camera {
    /// Eye position, m.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(cp * sy, sp, cp * cy)
    }

    /// Unit view direction (eye → target).
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye()).normalize_or(Vec3::NEG_Z)
    }

    /// Projection × view for a viewport of `aspect` = width / height.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let near = (self.distance * 0.01).max(1e-3);
        let far = self.distance * 100.0 + 10.0;
        perspective(self.fov_y, aspect.max(1e-3), near, far) * look_at(self.eye(), self.target)
    }

    /// Frames every tree (their current particles) and the fire domain's lower half.
    pub fn fit(&mut self, world: &World) {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for t in &world.trees {
            for &x in &t.rods.x {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        if !lo.is_finite() {
            let d = world.fluid.domain();
            (lo, hi) = (d.origin, d.max());
        }
        let radius = (0.5 * (hi - lo).length()).max(0.1);
        self.target = 0.5 * (lo + hi);
        self.distance = 1.6 * radius / (0.5 * self.fov_y).sin();
    }

    /// The ray under pixel (`px`, `py`) of a `w` × `h` viewport (origin top left).
    pub fn ray(&self, px: f32, py: f32, w: f32, h: f32) -> Option<Ray> {
        let inv = self.view_proj(w / h).inverse();
        let ndc = (2.0 * px / w - 1.0, 1.0 - 2.0 * py / h);
        let unproject = |z: f32| {
            let p = inv * Vec4::new(ndc.0, ndc.1, z, 1.0);
            p.truncate() / p.w
        };
        let near = unproject(0.0);
        Ray::new(near, unproject(1.0) - near)
    }

    /// Pixel position and depth of `p` in a `w` × `h` viewport, if in front of the camera.
    pub fn project(&self, view_proj: &Mat4, p: Vec3, w: f32, h: f32) -> Option<(f32, f32, f32)> {
        let c = *view_proj * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let n = c.truncate() / c.w;
        Some(((n.x + 1.0) * 0.5 * w, (1.0 - n.y) * 0.5 * h, c.w))
    }

    /// Orbits by a mouse drag of (`dx`, `dy`) pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.5, 1.5);
    }

    /// Pans the target by a drag of (`dx`, `dy`) pixels in a viewport `h` pixels high.
    pub fn pan(&mut self, dx: f32, dy: f32, h: f32) {
        let f = self.forward();
        let right = f.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(f);
        let metres_per_px = 2.0 * self.distance * (0.5 * self.fov_y).tan() / h.max(1.0);
        self.target += (-dx * right + dy * up) * metres_per_px;
    }

    /// Zooms by a wheel delta (positive = closer).
    pub fn zoom(&mut self, wheel: f32) {
        self.distance = (self.distance * (-wheel * 0.002).exp()).clamp(0.05, 1e4);
    }
}

/// Right-handed perspective projection to wgpu clip space (depth 0 at `near`, 1 at `far`).
fn perspective(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let h = 1.0 / (0.5 * fov_y).tan();
    let r = far / (near - far);
    Mat4::from_cols(
        Vec4::new(h / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, h, 0.0, 0.0),
        Vec4::new(0.0, 0.0, r, -1.0),
        Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

/// Right-handed view matrix from `eye` toward `target`, +Y up.
fn look_at(eye: Vec3, target: Vec3) -> Mat4 {
    let f = (target - eye).normalize_or(Vec3::NEG_Z);
    let s = f.cross(Vec3::Y).normalize_or(Vec3::X);
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_ray_goes_through_the_target_and_projection_inverts_it() {
        let c = Camera { target: Vec3::new(0.3, 1.0, -0.2), distance: 3.0, yaw: 0.7, pitch: 0.3, ..Default::default() };
        let r = c.ray(400.0, 300.0, 800.0, 600.0).unwrap();
        let to_target = (c.target - r.origin).normalize();
        assert!(r.dir.dot(to_target) > 0.99999, "{:?}", r);
        let vp = c.view_proj(800.0 / 600.0);
        let p = r.at(5.0);
        let (x, y, _) = c.project(&vp, p, 800.0, 600.0).unwrap();
        assert!((x - 400.0).abs() < 0.05 && (y - 300.0).abs() < 0.05, "{x} {y}");
        let off = c.ray(100.0, 50.0, 800.0, 600.0).unwrap();
        let (x, y, _) = c.project(&vp, off.at(2.0), 800.0, 600.0).unwrap();
        assert!((x - 100.0).abs() < 0.05 && (y - 50.0).abs() < 0.05, "{x} {y}");
    }
}
