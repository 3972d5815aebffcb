//! Sparks ([P17 §7.0.1]: "we advect point sprites with the fire simulation to
//! mimic the effect of sparks"): CPU particles spawned where wood or leaves are
//! flaming and inside active fire emitters, carried by the fluid velocity,
//! cooling as they fly. Seeded, so a render is reproducible.

use glam::Vec3;
use treefire::fluid::Emitter;
use treefire::world::World;

/// Most live sparks (fixed capacity: nothing is allocated per frame).
pub const MAX_SPARKS: usize = 1024;

/// One spark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spark {
    /// Position, m.
    pub position: Vec3,
    /// Velocity relative to the air, m s⁻¹ (the ejection kick, damped by drag).
    pub slip: Vec3,
    /// Seconds left to live.
    pub life: f32,
    /// Lifetime at birth, s.
    pub life0: f32,
}

/// Spark settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparkParams {
    /// Spawn attempts per second.
    pub attempts_per_s: f32,
    /// Surface temperature from which a burning element may throw sparks, °C.
    pub min_temperature: f32,
    /// Mean lifetime, s.
    pub lifetime: f32,
    /// Ejection speed, m s⁻¹.
    pub kick: f32,
    /// Relaxation time of the slip towards the air velocity, s.
    pub drag_time: f32,
}

impl Default for SparkParams {
    fn default() -> Self {
        // Hand-tuned for the look of [P17 Figs. 1 and 9]: a few hundred sparks in flight.
        SparkParams { attempts_per_s: 1200.0, min_temperature: 350.0, lifetime: 1.6, kick: 0.8, drag_time: 0.25 }
    }
}

/// A small deterministic generator (xorshift64*).
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in [0, 1).
    fn f(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    fn in_ball(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(self.f(), self.f(), self.f()) * 2.0 - Vec3::ONE;
            if v.length_squared() <= 1.0 {
                return v;
            }
        }
    }
}

/// The live sparks and their generator.
#[derive(Debug, Clone)]
pub struct Sparks {
    /// Live sparks (len ≤ [`MAX_SPARKS`]).
    pub live: Vec<Spark>,
    /// Settings.
    pub params: SparkParams,
    rng: Rng,
    carry: f32,
}

impl Sparks {
    /// No sparks, generator seeded by `seed`.
    pub fn new(seed: u64) -> Self {
        Sparks {
            live: Vec::with_capacity(MAX_SPARKS),
            params: SparkParams::default(),
            rng: Rng(seed ^ 0x9e37_79b9_7f4a_7c15 | 1),
            carry: 0.0,
        }
    }

    /// Restarts with no sparks and the generator seeded by `seed`.
    pub fn reset(&mut self, seed: u64) {
        self.live.clear();
        self.rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15 | 1);
        self.carry = 0.0;
    }

    /// Advances the sparks by `dt`: moves them with the air, ages them, spawns new ones.
    pub fn step(&mut self, world: &World, dt: f32) {
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        let p = self.params;
        let relax = 1.0 - (-dt / p.drag_time.max(1e-3)).exp();
        for s in &mut self.live {
            let air = world.fluid.sample_velocity(s.position);
            s.slip -= s.slip * relax;
            s.position += (air + s.slip) * dt;
            s.life -= dt;
            if !s.position.is_finite() {
                s.life = 0.0;
            }
        }
        self.live.retain(|s| s.life > 0.0 && s.position.y > -0.05);
        self.carry += p.attempts_per_s * dt;
        let attempts = self.carry.floor() as usize;
        self.carry -= attempts as f32;
        for _ in 0..attempts {
            if self.live.len() >= MAX_SPARKS {
                break;
            }
            if let Some(at) = self.spawn_point(world) {
                let life0 = p.lifetime * (0.5 + self.rng.f());
                let slip = self.rng.in_ball() * p.kick + Vec3::Y * 0.3 * p.kick;
                self.live.push(Spark { position: at, slip, life: life0, life0 });
            }
        }
    }

    /// A random hot place, or None when the drawn candidate is not hot enough.
    fn spawn_point(&mut self, world: &World) -> Option<Vec3> {
        let p = self.params;
        let pick = self.rng.f();
        let time = world.fluid.time();
        if pick < 0.25 {
            let fires: usize = world
                .fluid
                .emitters()
                .iter()
                .filter(|e| matches!(e, Emitter::Fire(f) if active(f.start, f.end, time)))
                .count();
            if fires == 0 {
                return None;
            }
            let n = self.rng.below(fires);
            let f = world
                .fluid
                .emitters()
                .iter()
                .filter_map(|e| match e {
                    Emitter::Fire(f) if active(f.start, f.end, time) => Some(f),
                    _ => None,
                })
                .nth(n)?;
            if self.rng.f() > 0.3 {
                return None;
            }
            return Some(f.position + self.rng.in_ball() * f.radius);
        }
        if world.trees.is_empty() {
            return None;
        }
        let tree = &world.trees[self.rng.below(world.trees.len())];
        let (temps, flames, centres) = if pick < 0.85 || tree.leaves.is_empty() {
            (&tree.surface.t_s, &tree.surface.flame, &tree.element_centres)
        } else {
            (&tree.leaves.t_s, &tree.leaves.flame, &tree.leaf_positions)
        };
        if temps.is_empty() || centres.len() != temps.len() {
            return None;
        }
        let i = self.rng.below(temps.len());
        let hot = ((temps[i] - p.min_temperature) / 400.0).clamp(0.0, 1.0) * (0.3 + 0.7 * flames[i].clamp(0.0, 1.0));
        (self.rng.f() < hot).then_some(centres[i])
    }
}

fn active(start: f32, end: f32, t: f32) -> bool {
    t >= start && t < end
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_uniform_enough_and_seeded() {
        let mut a = Rng(42);
        let mut b = Rng(42);
        let xs: Vec<f32> = (0..10_000).map(|_| a.f()).collect();
        assert!(xs.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mean = xs.iter().sum::<f32>() / xs.len() as f32;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
        assert_eq!(b.f(), xs[0]);
    }
}
