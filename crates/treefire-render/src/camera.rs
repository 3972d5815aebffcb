//! Orbit camera: a target point, a distance, yaw and pitch; +Y up, right-handed
//! (docs/architecture.md, "Conventions"). Used by the renderer and by the viewer for picking.

use glam::{Mat4, Vec3, Vec4};
use treefire::interact::Ray;
use treefire::world::World;

/// An orbit camera looking at `target` from `distance` metres away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The point looked at, m (world).
    pub target: Vec3,
    /// Eye-to-target distance, m (> 0).
    pub distance: f32,
    /// Rotation about +Y of the eye around the target, radians (0: eye on +Z).
    pub yaw: f32,
    /// Elevation of the eye above the target's horizontal plane, radians (−π/2..π/2).
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera { target: Vec3::new(0.0, 1.0, 0.0), distance: 5.0, yaw: 0.0, pitch: 0.15, fov_y: 45f32.to_radians() }
    }
}

/// Largest |pitch| kept, radians (just short of straight up or down, where the view basis degenerates).
const MAX_PITCH: f32 = 1.55;

/// Orbit speed, radians per pixel of mouse drag.
const ORBIT_RAD_PER_PX: f32 = 0.008;

/// Zoom rate per point of wheel scroll (e^0.002 per point: ≈ 10 % per 50-point notch).
const ZOOM_PER_POINT: f32 = 0.002;

impl Camera {
    /// Eye position, m.
    pub fn eye(&self) -> Vec3 {
        let p = self.pitch.clamp(-MAX_PITCH, MAX_PITCH);
        let dir = Vec3::new(p.cos() * self.yaw.sin(), p.sin(), p.cos() * self.yaw.cos());
        self.target + dir * self.distance.max(1e-3)
    }

    /// Near and far clip distances, m: scaled with the orbit distance so depth precision follows the zoom.
    pub fn clip_range(&self) -> (f32, f32) {
        let d = self.distance.max(1e-3);
        (d * 0.01, d * 50.0 + 100.0)
    }

    /// View matrix (world → camera).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye(), self.target, Vec3::Y)
    }

    /// Projection (camera → clip), wgpu depth range 0..1.
    pub fn proj(&self, aspect: f32) -> Mat4 {
        let (near, far) = self.clip_range();
        glam::camera::rh::proj::directx::perspective(self.fov_y.clamp(0.05, 3.0), aspect.max(1e-6), near, far)
    }

    /// World → clip for a viewport of `aspect` = width / height.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.proj(aspect) * self.view()
    }

    /// A camera that frames every tree of `world` and the lower part of its
    /// fire domain (where the flames are), seen slightly from above.
    pub fn fit(world: &World) -> Camera {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for t in &world.trees {
            for v in &t.vertices {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
        }
        if !lo.is_finite() || !hi.is_finite() {
            let d = world.fluid.domain();
            lo = d.origin;
            hi = d.max();
        }
        // Frame the trees' height plus 20 % headroom for the flames and smoke above them,
        // for a landscape viewport (aspect ≈ 1.5); the near side of the trees' box sits at that distance.
        let fov_y = 40f32.to_radians();
        let height = (hi.y - lo.y).max(0.1) * 1.2;
        let width = (hi.x - lo.x).max(hi.z - lo.z).max(0.1);
        let t = (0.5 * fov_y).tan();
        let distance = (0.5 * height / t).max(0.5 * width / (t * 1.5)) * 1.05 + 0.5 * width;
        let target = Vec3::new(0.5 * (lo.x + hi.x), lo.y + 0.5 * height, 0.5 * (lo.z + hi.z));
        Camera { target, distance, yaw: 0.5, pitch: 0.12, fov_y }
    }

    /// The picking ray through pixel (`px`, `py`) of a `width` × `height`
    /// viewport (origin top left, y down): (origin at the eye, unit direction).
    pub fn ray(&self, px: f32, py: f32, width: f32, height: f32) -> (Vec3, Vec3) {
        let (w, h) = (width.max(1.0), height.max(1.0));
        let ndc_x = 2.0 * px / w - 1.0;
        let ndc_y = 1.0 - 2.0 * py / h;
        let inv = self.view_proj(w / h).inverse();
        let unproject = |z: f32| {
            let p = inv * Vec4::new(ndc_x, ndc_y, z, 1.0);
            p.truncate() / p.w
        };
        let (near, far) = (unproject(0.0), unproject(1.0));
        let dir = (far - near).normalize_or(-Vec3::Z);
        (self.eye(), dir)
    }

    /// [`Camera::ray`] as a [`treefire::interact::Ray`] for picking (`None` if degenerate).
    pub fn pick_ray(&self, px: f32, py: f32, width: f32, height: f32) -> Option<Ray> {
        let (origin, dir) = self.ray(px, py, width, height);
        Ray::new(origin, dir)
    }

    /// Pixel position (origin top left, y down) and clip w (depth in front of the eye, m) of `p` in a
    /// `width` × `height` viewport; `None` behind the eye.
    pub fn project(&self, p: Vec3, width: f32, height: f32) -> Option<(f32, f32, f32)> {
        let (w, h) = (width.max(1.0), height.max(1.0));
        let c = self.view_proj(w / h) * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let n = c.truncate() / c.w;
        Some(((n.x + 1.0) * 0.5 * w, (1.0 - n.y) * 0.5 * h, c.w))
    }

    /// Unit view direction (eye → target).
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye()).normalize_or(Vec3::NEG_Z)
    }

    /// Orbits by a mouse drag of (`dx`, `dy`) pixels (right: the eye moves left around the target; down: up).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * ORBIT_RAD_PER_PX;
        self.pitch = (self.pitch + dy * ORBIT_RAD_PER_PX).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Pans the target by a drag of (`dx`, `dy`) pixels in a viewport `height` pixels high, so that the
    /// point under the mouse at the target's depth follows it.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let f = self.forward();
        let right = f.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(f);
        let metres_per_px = 2.0 * self.distance.max(1e-3) * (0.5 * self.fov_y).tan() / height.max(1.0);
        self.target += (-dx * right + dy * up) * metres_per_px;
    }

    /// Zooms by a wheel delta in points (positive: closer), exponentially so each notch is the same ratio.
    pub fn zoom(&mut self, wheel: f32) {
        if wheel.is_finite() {
            self.distance = (self.distance * (-wheel * ZOOM_PER_POINT).exp()).clamp(0.05, 1e4);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_ray_points_at_target() {
        let c = Camera { target: Vec3::new(1.0, 2.0, -1.0), distance: 4.0, yaw: 0.7, pitch: 0.3, fov_y: 0.8 };
        let (o, d) = c.ray(320.0, 240.0, 640.0, 480.0);
        assert!((o - c.eye()).length() < 1e-5);
        let to_target = (c.target - o).normalize();
        assert!(d.dot(to_target) > 0.99999, "centre ray {d} vs {to_target}");
    }

    #[test]
    fn ray_hits_projected_point() {
        let c = Camera { target: Vec3::ZERO, distance: 3.0, yaw: -0.4, pitch: 0.2, fov_y: 0.9 };
        let p = Vec3::new(0.3, 0.5, -0.2);
        let clip = c.view_proj(2.0) * p.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let (px, py) = ((ndc.x + 1.0) * 0.5 * 800.0, (1.0 - ndc.y) * 0.5 * 400.0);
        let (o, d) = c.ray(px, py, 800.0, 400.0);
        let along = (p - o).dot(d);
        let miss = (o + d * along - p).length();
        assert!(miss < 1e-4, "ray misses by {miss} m");
    }

    #[test]
    fn project_inverts_the_picking_ray() {
        let c = Camera { target: Vec3::new(0.3, 1.0, -0.2), distance: 3.0, yaw: 0.7, pitch: 0.3, fov_y: 0.8 };
        let r = c.pick_ray(100.0, 50.0, 800.0, 600.0).unwrap();
        let (x, y, depth) = c.project(r.at(2.0), 800.0, 600.0).unwrap();
        assert!((x - 100.0).abs() < 0.05 && (y - 50.0).abs() < 0.05, "{x} {y}");
        assert!(depth > 0.0);
        assert!(c.project(c.eye() - c.forward(), 800.0, 600.0).is_none(), "a point behind the eye projects");
    }

    #[test]
    fn orbit_pan_and_zoom_move_the_camera_as_the_mouse_says() {
        let mut c = Camera::default();
        let before = c;
        c.orbit(0.0, 1e6);
        assert!(c.pitch <= MAX_PITCH && c.view_proj(1.5).is_finite(), "pitch {} not clamped", c.pitch);
        let mut c = before;
        c.zoom(100.0);
        assert!(c.distance < before.distance);
        c.zoom(f32::NAN);
        assert!(c.distance.is_finite());
        // A pan by a drag to the right moves the target to the left: the scene follows the mouse.
        let mut c = before;
        c.pan(50.0, 0.0, 600.0);
        let (x, _, _) = c.project(before.target, 800.0, 600.0).unwrap();
        assert!((x - 450.0).abs() < 0.5, "the old target is at x = {x}, not 50 px right of centre");
    }

    #[test]
    fn eye_is_at_distance() {
        let c = Camera { pitch: 3.0, ..Camera::default() };
        assert!(((c.eye() - c.target).length() - c.distance).abs() < 1e-4);
        assert!(c.view_proj(1.5).is_finite());
    }
}
