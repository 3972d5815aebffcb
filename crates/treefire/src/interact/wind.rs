//! The wind tool: a click-drag vector sets the direction and strength of one
//! "user wind" emitter. The wind blows in a slab across the whole fire domain
//! on its upwind side (a fan wall), so the air downstream, and every tree in
//! it, is pushed along the drag direction; the fluid carries it from there.

use glam::Vec3;

use super::Ray;
use crate::fluid::emitter::FOREVER;
use crate::fluid::{Emitter, FluidDomain, WindEmitter};
use crate::params::ParamError;
use crate::world::World;

/// Wind speed per metre of drag, m s⁻¹ m⁻¹: a drag across a 2 m tree gives a
/// strong breeze (10 m s⁻¹, Beaufort 5).
pub const WIND_GAIN: f32 = 5.0;

/// Strongest user wind, m s⁻¹ (a gale; the solver's CFL-free advection
/// stays stable, the emitters accept up to 100).
pub const WIND_MAX_SPEED: f32 = 20.0;

/// The slab of the wind emitter for `dir` in `domain`: two velocity cells
/// thick, one cell in from the upwind face across the axis `dir` leans on
/// most, spanning the domain in the other two. (centre, half size), m.
pub fn wind_slab(domain: &FluidDomain, dir: Vec3) -> (Vec3, Vec3) {
    let size = domain.size();
    let mut centre = domain.origin + 0.5 * size;
    let mut half = 0.5 * size;
    let a = dir.abs();
    let k = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.z >= a.y {
        2
    } else {
        1
    };
    half[k] = domain.dx;
    centre[k] = if dir[k] >= 0.0 { domain.origin[k] + 2.0 * domain.dx } else { domain.max()[k] - 2.0 * domain.dx };
    (centre, half)
}

/// The two points where the rays of a click (`from`) and of the mouse now
/// (`to`) meet the horizontal plane at height `y` (m); `None` if either misses.
pub fn drag_on_ground(from: &Ray, to: &Ray, y: f32) -> Option<(Vec3, Vec3)> {
    let p = Vec3::new(0.0, y, 0.0);
    Some((from.hit_plane(p, Vec3::Y)?, to.hit_plane(p, Vec3::Y)?))
}

/// The one wind emitter the user controls (none until first set).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UserWind {
    /// Index of the emitter in the fire's emitter list.
    pub emitter: Option<usize>,
    /// Current direction (unit) and speed, m s⁻¹; speed 0 when off.
    pub direction: Vec3,
    /// Current speed, m s⁻¹.
    pub speed: f32,
}

impl UserWind {
    /// The wind of a drag from `from` to `to` (world points, m): along the
    /// drag, `WIND_GAIN` m s⁻¹ per metre, at most `WIND_MAX_SPEED`.
    pub fn from_drag(&mut self, world: &mut World, from: Vec3, to: Vec3) -> Result<(), ParamError> {
        let d = to - from;
        let speed = (WIND_GAIN * d.length()).min(WIND_MAX_SPEED);
        self.set(world, d, speed)
    }

    /// Blows along `direction` at `speed` m s⁻¹ from now on, creating the
    /// emitter the first time; a zero direction or speed turns it off.
    pub fn set(&mut self, world: &mut World, direction: Vec3, speed: f32) -> Result<(), ParamError> {
        let dir = direction.normalize_or_zero();
        if dir == Vec3::ZERO || speed.is_nan() || speed <= 0.0 {
            self.stop(world);
            return Ok(());
        }
        let (position, half_size) = wind_slab(world.fluid.domain(), dir);
        let e = Emitter::Wind(WindEmitter {
            position,
            half_size,
            direction: dir,
            speed: speed.min(WIND_MAX_SPEED),
            start: world.fluid.time(),
            end: FOREVER,
        });
        match self.emitter {
            Some(i) if world.fluid.set_emitter(i, e.clone()).is_ok() => {}
            _ => self.emitter = Some(world.fluid.add_emitter(e)?),
        }
        self.direction = dir;
        self.speed = speed.min(WIND_MAX_SPEED);
        Ok(())
    }

    /// Stops the wind (the emitter ends now; the air it moved keeps moving and decays).
    pub fn stop(&mut self, world: &mut World) {
        if let Some(i) = self.emitter {
            if let Some(Emitter::Wind(w)) = world.fluid.emitters().get(i).cloned() {
                let now = world.fluid.time();
                let off = WindEmitter { start: w.start.min(now), end: now.max(w.start.min(now) + 1e-3), ..w };
                let _ = world.fluid.set_emitter(i, Emitter::Wind(off));
            }
        }
        self.speed = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::FluidParams;

    #[test]
    fn slab_sits_upwind_across_the_leaning_axis() {
        let d = FluidDomain::explicit(Vec3::ZERO, Vec3::new(2.0, 1.0, 1.0), &FluidParams::default()).unwrap();
        let (c, h) = wind_slab(&d, Vec3::new(1.0, 0.0, 0.2));
        assert!((c.x - 2.0 * d.dx).abs() < 1e-6 && (h.x - d.dx).abs() < 1e-6);
        assert!((h.y - 0.5).abs() < 1e-6 && (h.z - 0.5).abs() < 1e-6);
        let (c, _) = wind_slab(&d, Vec3::new(0.0, 0.0, -1.0));
        assert!((c.z - (1.0 - 2.0 * d.dx)).abs() < 1e-5, "{c}");
    }
}
