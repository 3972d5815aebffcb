//! Is the state of a running world still physical? A cheap check after every
//! frame (rods and surface state of every tree) and a fuller one before output
//! (the fire grids too), so that a run stops at the first non-finite or absurd
//! value instead of writing it (`docs/reliability.md`, "Blow-ups").
//!
//! Limits (generous: a healthy run is orders of magnitude inside them):
//! - particles inside the fire domain grown by [`BOX_MARGIN_FACTOR`] × its size
//!   (at least [`BOX_MARGIN_MIN`]) on every side — a branch that fell stays on the ground;
//! - particle speeds below [`MAX_PARTICLE_SPEED`] (sound speed in air; the fastest
//!   thing a tree does is a whipping twig at tens of m/s);
//! - surface temperatures within [[`MIN_TEMPERATURE`], [`MAX_TEMPERATURE`]] °C (the
//!   hottest flames are ~2,000 °C), masses finite and ≥ 0;
//! - fire grids: temperature excess, smoke and velocity finite, the excess below
//!   [`MAX_TEMPERATURE`], the velocity below [`MAX_GAS_SPEED`].

use rayon::prelude::*;

use crate::world::World;

/// Particles must stay inside the domain grown by this many times its size on every side.
pub const BOX_MARGIN_FACTOR: f32 = 2.0;
/// …and by at least this much, m.
pub const BOX_MARGIN_MIN: f32 = 10.0;
/// Fastest physical particle speed, m s⁻¹ (sound in air at 20 °C).
pub const MAX_PARTICLE_SPEED: f32 = 343.0;
/// Fastest physical gas speed in the fire grid, m s⁻¹.
pub const MAX_GAS_SPEED: f32 = 343.0;
/// Hottest physical temperature (surface, or air above ambient), °C.
pub const MAX_TEMPERATURE: f32 = 5000.0;
/// Coldest physical surface temperature, °C (absolute zero).
pub const MIN_TEMPERATURE: f32 = -273.15;

/// Where the state stopped being physical.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Blowup {
    /// Frame (1-based: the frame just stepped).
    pub frame: u64,
    /// Simulated time after that frame, s.
    pub time_s: f64,
    /// Tree index in the scene, if a tree's state failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tree: Option<usize>,
    /// What failed: `particle`, `element`, `surface element`, `leaf`, `fire grid`.
    pub part: &'static str,
    /// Its index (particle, rod element, surface element, leaf or grid cell).
    pub index: usize,
    /// The quantity and value, e.g. `position (NaN, 1.2, 0.3) m`.
    pub what: String,
}

impl std::fmt::Display for Blowup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "state blew up at frame {} (t = {:.3} s): ", self.frame, self.time_s)?;
        if let Some(t) = self.tree {
            write!(f, "tree[{t}] ")?;
        }
        write!(f, "{} {}: {}", self.part, self.index, self.what)
    }
}

fn v3(v: glam::Vec3) -> String {
    format!("({:.4e}, {:.4e}, {:.4e})", v.x, v.y, v.z)
}

/// The first index whose value fails `ok`, searched in parallel (lowest index wins).
fn first_bad<T: Sync>(v: &[T], ok: impl Fn(&T) -> bool + Sync) -> Option<usize> {
    v.par_iter().position_first(|x| !ok(x))
}

impl World {
    /// The box particles must stay in, m: the fire domain grown on every side.
    pub fn health_bounds(&self) -> (glam::Vec3, glam::Vec3) {
        let d = self.fluid.domain();
        let size = d.size();
        let grow = (size * BOX_MARGIN_FACTOR).max(glam::Vec3::splat(BOX_MARGIN_MIN));
        (d.origin - grow, d.max() + grow)
    }

    /// The per-frame check: every tree's rod particles (finite, inside
    /// [`World::health_bounds`], slower than [`MAX_PARTICLE_SPEED`]), element
    /// orientations, and surface and leaf state (finite temperatures in range,
    /// finite non-negative masses). O(particles + elements), in parallel.
    pub fn check_state(&self) -> Result<(), Blowup> {
        let (lo, hi) = self.health_bounds();
        let fail = |tree: usize, part: &'static str, index: usize, what: String| Blowup {
            frame: self.frame,
            time_s: self.time,
            tree: Some(tree),
            part,
            index,
            what,
        };
        for (t, tree) in self.trees.iter().enumerate() {
            let r = &tree.rods;
            let inside = |x: &glam::Vec3| x.is_finite() && x.cmpge(lo).all() && x.cmple(hi).all();
            if let Some(i) = first_bad(&r.x, inside) {
                let e = i.checked_sub(1).map_or(String::new(), |e| format!(" (end of rod element {e})"));
                let why = if r.x[i].is_finite() {
                    format!(", outside the box {} .. {} m", v3(lo), v3(hi))
                } else {
                    String::new()
                };
                return Err(fail(t, "particle", i, format!("position {} m{why}{e}", v3(r.x[i]))));
            }
            let max2 = MAX_PARTICLE_SPEED * MAX_PARTICLE_SPEED;
            if let Some(i) = first_bad(&r.v, |v| v.is_finite() && v.length_squared() <= max2) {
                return Err(fail(
                    t,
                    "particle",
                    i,
                    format!("speed {:.4e} m/s (limit {MAX_PARTICLE_SPEED} m/s)", r.v[i].length()),
                ));
            }
            if let Some(e) = first_bad(&r.q, |q| q.is_finite()) {
                return Err(fail(t, "rod element", e, format!("orientation {:?}", r.q[e].to_array())));
            }
            let s = &tree.surface;
            let temp_ok = |t: &f32| (MIN_TEMPERATURE..=MAX_TEMPERATURE).contains(t);
            if let Some(i) = first_bad(&s.t_s, temp_ok) {
                return Err(fail(t, "surface element", i, format!("temperature {:.4e} °C", s.t_s[i])));
            }
            if let Some(i) = first_bad(&s.m, |m| m.is_finite() && *m >= 0.0) {
                return Err(fail(t, "surface element", i, format!("mass {:.4e} kg", s.m[i])));
            }
            for (name, v) in [("front height", &s.h), ("char thickness", &s.h_c), ("area", &s.area)] {
                if let Some(i) = first_bad(v, |x| x.is_finite() && *x >= 0.0) {
                    return Err(fail(t, "surface element", i, format!("{name} {:.4e}", v[i])));
                }
            }
            let l = &tree.leaves;
            if let Some(i) = first_bad(&l.t_s, temp_ok) {
                return Err(fail(t, "leaf", i, format!("temperature {:.4e} °C", l.t_s[i])));
            }
        }
        Ok(())
    }

    /// [`World::check_state`] plus the fire grids: temperature excess and smoke
    /// finite (the excess below [`MAX_TEMPERATURE`]), face velocities finite and
    /// below [`MAX_GAS_SPEED`]. Reads every cell once: run it before writing output.
    pub fn check_state_full(&self) -> Result<(), Blowup> {
        self.check_state()?;
        let grid = |index: usize, what: String| Blowup {
            frame: self.frame,
            time_s: self.time,
            tree: None,
            part: "fire grid cell",
            index,
            what,
        };
        let temp = self.fluid.temperature_excess();
        if let Some(i) = first_bad(temp, |t| t.is_finite() && t.abs() <= MAX_TEMPERATURE) {
            return Err(grid(i, format!("temperature excess {:.4e} K", temp[i])));
        }
        let smoke = self.fluid.smoke();
        if let Some(i) = first_bad(smoke, |s| s.is_finite()) {
            return Err(grid(i, format!("smoke density {:.4e}", smoke[i])));
        }
        let vel = self.fluid.velocity();
        for (axis, f) in [(0usize, &vel.u), (1, &vel.v), (2, &vel.w)] {
            if let Some(i) = first_bad(f, |u| u.is_finite() && u.abs() <= MAX_GAS_SPEED) {
                let name = ["u", "v", "w"][axis];
                return Err(Blowup {
                    part: "fire grid face",
                    ..grid(i, format!("velocity {name} = {:.4e} m/s (limit {MAX_GAS_SPEED} m/s)", f[i]))
                });
            }
        }
        Ok(())
    }
}
