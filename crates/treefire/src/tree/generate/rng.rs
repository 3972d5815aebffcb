//! The generator's own pseudo-random numbers: SplitMix64 (Steele, Lea & Flood
//! 2014, "Fast splittable pseudorandom number generators").
//!
//! Written here rather than taken from a crate so that a given seed produces the
//! same tree forever: a dependency update can never change the stream. Streams
//! are *derived* per branch from a 64-bit key ([`Rng::derive`]), so a branch's
//! shape does not depend on how many random numbers its siblings consumed.

use glam::Vec3;

/// Golden-ratio increment of SplitMix64.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output mixer (a bijection on `u64`).
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Key of the `index`-th child stream of the stream keyed `key`.
pub fn child_key(key: u64, index: u64) -> u64 {
    mix64(key ^ mix64(index.wrapping_add(1).wrapping_mul(GAMMA)))
}

/// A SplitMix64 stream.
#[derive(Debug, Clone)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A stream from a seed.
    pub fn new(seed: u64) -> Self {
        Rng { state: mix64(seed ^ 0x5EED_7EE5_F1AE_0000) }
    }

    /// The stream of the `index`-th child of key `key` (see [`child_key`]).
    pub fn derive(key: u64, index: u64) -> Self {
        Rng::new(child_key(key, index))
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        mix64(self.state)
    }

    /// Uniform in [0, 1), 24 random bits.
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in [lo, hi] (inclusive).
    pub fn int(&mut self, lo: u32, hi: u32) -> u32 {
        debug_assert!(lo <= hi);
        lo + (((self.next_u64() >> 32) * u64::from(hi - lo + 1)) >> 32) as u32
    }

    /// Uniform index in [0, n), n > 0.
    pub fn index(&mut self, n: usize) -> usize {
        debug_assert!(n > 0);
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }

    /// Uniform direction on the unit sphere (Marsaglia 1972, no trigonometry).
    pub fn unit_vector(&mut self) -> Vec3 {
        loop {
            let (a, b) = (self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let s = a * a + b * b;
            if s < 1.0 && s > 1e-12 {
                let t = 2.0 * (1.0 - s).sqrt();
                return Vec3::new(a * t, 1.0 - 2.0 * s, b * t);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_and_seeds_differ() {
        let (mut a, mut b, mut c) = (Rng::new(7), Rng::new(7), Rng::new(8));
        let xa: Vec<u64> = (0..8).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..8).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..8).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
    }

    #[test]
    fn uniforms_stay_in_range_with_the_right_mean() {
        let mut r = Rng::new(1);
        let n = 100_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            sum += u as f64;
            let k = r.int(3, 5);
            assert!((3..=5).contains(&k));
            assert!(r.index(7) < 7);
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.01);
        let v = r.unit_vector();
        assert!((v.length() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn derived_streams_are_independent_of_order() {
        let a = Rng::derive(42, 3).next_u64();
        let _ = Rng::derive(42, 2).next_u64();
        assert_eq!(a, Rng::derive(42, 3).next_u64());
        assert_ne!(a, Rng::derive(42, 4).next_u64());
    }
}
