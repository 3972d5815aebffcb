//! The presets: what each grows and its documented defaults.
//!
//! Sizes fit the scenes of \[P17\]: the fire grid of §7.0.1 is 64³ velocity
//! cells at dx = 5–10 cm, i.e. a 3.2–6.4 m box, so the trees default to 4.5 m
//! (room for flames above them in a 6.4 m box) and the bush to 1.5 m.
//! Default particle and leaf counts are those of [P17 Table 1]: the fir of
//! Fig. 10 (0.9k particles, 4k leaves), the tree of Fig. 1 (8.7k, 11k), the
//! bush of Fig. 11 (1.3k, 2k) and the stick of Fig. 12 (5 particles, no
//! leaves); a different particle count scales the default leaf count in
//! proportion.

use std::f32::consts::PI;
use std::str::FromStr;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::growth::{grow, Bud, GrowthRule, TooMany};
use super::rng::{child_key, Rng};
use super::skeleton::Skeleton;

/// A kind of plant the generator grows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// A conifer ([P17 Fig. 10]): monopodial trunk, whorls of drooping branches.
    Fir,
    /// A broadleaf tree: a short trunk forking into a spreading, sympodial crown.
    Deciduous,
    /// A bush ([P17 Fig. 11]): many stems from the base, dense and low.
    Bush,
    /// A straight wooden dowel ([P17 Fig. 12]), see [`super::StickSpec`].
    Stick,
}

impl Preset {
    /// All presets.
    pub const ALL: [Preset; 4] = [Preset::Fir, Preset::Deciduous, Preset::Bush, Preset::Stick];

    /// Lower-case name, as in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Fir => "fir",
            Preset::Deciduous => "deciduous",
            Preset::Bush => "bush",
            Preset::Stick => "stick",
        }
    }

    /// The preset's defaults.
    pub fn defaults(self) -> PresetDefaults {
        match self {
            // [P17 Fig. 10]: 0.9k particles, 4k leaves (needle clusters).
            Preset::Fir => PresetDefaults {
                particles: 900,
                leaves_per_particle: 4000.0 / 900.0,
                height: 4.5,
                base_radius_per_height: 1.0 / 60.0,
                tip_radius: 0.0015,
                leaf_area: 8e-4,
                leaf_zone: 0.8,
            },
            // [P17 Fig. 1]: 8.7k particles, 11k leaves.
            Preset::Deciduous => PresetDefaults {
                particles: 8700,
                leaves_per_particle: 11_000.0 / 8700.0,
                height: 4.5,
                base_radius_per_height: 1.0 / 50.0,
                tip_radius: 0.002,
                leaf_area: 3e-3,
                leaf_zone: 0.4,
            },
            // [P17 Fig. 11]: 1.3k particles, 2k leaves.
            Preset::Bush => PresetDefaults {
                particles: 1300,
                leaves_per_particle: 2000.0 / 1300.0,
                height: 1.5,
                base_radius_per_height: 1.0 / 45.0,
                tip_radius: 0.0015,
                leaf_area: 1.5e-3,
                leaf_zone: 0.5,
            },
            // [P17 Fig. 12]: 5 particles, no leaves.
            Preset::Stick => PresetDefaults {
                particles: 5,
                leaves_per_particle: 0.0,
                height: 0.3,
                base_radius_per_height: 0.005 / 0.3,
                tip_radius: 0.005,
                leaf_area: 0.0,
                leaf_zone: 0.0,
            },
        }
    }
}

/// Defaults of one preset (the height of the stick is its length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetDefaults {
    /// Node (particle) count.
    pub particles: usize,
    /// Default leaves per particle ([P17 Table 1] NL / NP of the figure).
    pub leaves_per_particle: f32,
    /// Height, metres.
    pub height: f32,
    /// Trunk base radius over height: H/60 for a fir (DBH ≈ 15 cm at 4.5 m),
    /// H/50 for a broadleaf tree, H/45 for the base of a bush's stem clump.
    pub base_radius_per_height: f32,
    /// Radius at the twig tips, metres.
    pub tip_radius: f32,
    /// One-sided area of a leaf, m²: a broadleaf 30 cm² (e.g. beech, oak),
    /// a bush leaf 15 cm², a fir needle cluster 8 cm² (one leaf stands for the
    /// needles of a ~4 cm shoot, ≈ 80 needles of 0.1 cm²).
    pub leaf_area: f32,
    /// Leaves sit on the outer `leaf_zone` fraction of the terminal twigs.
    pub leaf_zone: f32,
}

/// Error of `Preset::from_str`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown tree preset {0:?} (expected fir, deciduous, bush or stick)")]
pub struct ParsePresetError(pub String);

impl FromStr for Preset {
    type Err = ParsePresetError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Preset::ALL.into_iter().find(|p| p.name().eq_ignore_ascii_case(s.trim())).ok_or(ParsePresetError(s.to_string()))
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Growth rule of the deciduous tree: the trunk forks into 3–4 leaders, then
/// 2–3-way forks at 30°, laterals at 50°, gentle
/// phototropism of the main axes and droop of the thin ones.
const DECIDUOUS: GrowthRule = GrowthRule {
    max_order: 6,
    lateral_start: [0.55, 0.3],
    lateral_angle: 0.87,
    lateral_ratio: 0.5,
    forks: [(3, 4), (2, 3)],
    fork_angle: 0.5,
    fork_ratio: 0.72,
    tropism: [0.25, -0.1],
    wobble: 0.06,
    min_length_factor: 0.6,
    major_length: 0.15,
    clearance: 0.07,
};

/// Growth rule of the bush: stems with laterals at 40°, short forks at 23°,
/// stems and their laterals turning up a little.
const BUSH: GrowthRule = GrowthRule {
    max_order: 5,
    lateral_start: [0.15, 0.15],
    lateral_angle: 0.7,
    lateral_ratio: 0.45,
    forks: [(2, 3), (2, 3)],
    fork_angle: 0.4,
    fork_ratio: 0.6,
    tropism: [0.15, 0.0],
    wobble: 0.08,
    min_length_factor: 0.6,
    major_length: 0.2,
    clearance: 0.04,
};

/// A deciduous tree about `height` tall (scaled to it exactly later).
pub fn deciduous(key: u64, height: f32, spacing: f32, cap: usize) -> Result<Skeleton, TooMany> {
    let mut rng = Rng::derive(key, 0);
    // A slight lean, then a trunk of ~30 % of the height that forks into the crown.
    let lean = rng.unit_vector() * 0.04;
    let dir = (Vec3::Y + Vec3::new(lean.x, 0.0, lean.z)).normalize();
    let root =
        Bud { parent: None, attach: 0.0, start: Vec3::ZERO, dir, length: 0.3 * height, order: 0, key, axis: Vec3::Y };
    let mut sk = Skeleton::default();
    grow(&mut sk, vec![root], &DECIDUOUS, spacing, cap)?;
    Ok(sk)
}

/// A bush about `height` tall: 9–14 stems from the base.
pub fn bush(key: u64, height: f32, spacing: f32, cap: usize) -> Result<Skeleton, TooMany> {
    let mut rng = Rng::derive(key, 0);
    let n = rng.int(9, 14);
    let phi0 = rng.range(0.0, 2.0 * PI);
    let stems = (0..n)
        .map(|j| {
            let phi = phi0 + j as f32 * 2.0 * PI / n as f32 + rng.range(-0.06, 0.06);
            // Two rings, alternating, so that neighbouring stems diverge: inner
            // stems 16°–20° off vertical, outer ones 32°–38°.
            let theta = if j % 2 == 0 { rng.range(0.28, 0.35) } else { rng.range(0.56, 0.66) };
            let dir = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            let length = 0.55 * height * rng.range(0.7, 1.1);
            Bud {
                parent: None,
                attach: 0.0,
                start: Vec3::ZERO,
                dir,
                length,
                order: 0,
                key: child_key(key, 100 + u64::from(j)),
                axis: Vec3::Y,
            }
        })
        .collect();
    let mut sk = Skeleton::default();
    grow(&mut sk, stems, &BUSH, spacing, cap)?;
    Ok(sk)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_is_an_error() {
        for p in Preset::ALL {
            assert_eq!(p.name().parse::<Preset>().unwrap(), p);
            assert_eq!(serde_json::to_string(&p).unwrap(), format!("\"{}\"", p.name()));
        }
        assert_eq!("Fir".parse::<Preset>().unwrap(), Preset::Fir);
        assert!("oak".parse::<Preset>().is_err());
    }
}
