//! Flame radiation to nearby fuel: the point-source model (\[M77\]; SFPE
//! Handbook, "Fire hazard calculations for large open hydrocarbon fires").
//!
//! A flame of heat release Q radiates χ_r·Q; at distance R it delivers the
//! irradiance q″ = χ_r·Q / (4π R²). We bin the heat the trees' flames gave the
//! air in the last frame into 0.25 m cells (one point source per cell, at the
//! heat-weighted centroid), and give every element of a receiving tree the
//! temperature rise that irradiance holds a thin fuel element at against its
//! convective film, ΔT_rad = α·q″ / h, capped so that radiation never heats
//! wood past the flame's own temperature.
// Departure from [P17]: the paper has no radiation; its fire heats wood only
// through the grid's air. A burning shrub radiates ~30 % of its heat
// (χ_r = 0.2–0.4 for vegetation fires), and that is how fire spreads through a
// shrub in still air and how it preheats the branches beside it: in our
// coarse grid the air 0.3 m beside a 100 kW column stays at ambient
// (scenes/README.md, fig11_bush). Off unless a tree's
// `combustion.radiant_fraction` > 0, so scenes without it are unchanged.

use glam::Vec3;
use rayon::prelude::*;

/// Convective film coefficient of a thin fuel element (twig, leaf, needle
/// cluster) in the slow air of a fire's surroundings, W m⁻² K⁻¹ (mixed
/// convection, 15–35 W m⁻² K⁻¹).
pub const FILM_COEFFICIENT: f32 = 25.0;
/// Absorptivity of bark and foliage for flame radiation (0.8–0.95).
pub const ABSORPTIVITY: f32 = 0.9;
/// Closest distance of the point-source model, m: inside a flame the
/// irradiance stops growing (and the cap to the flame temperature applies).
pub const MIN_DISTANCE: f32 = 0.1;
/// Edge of a source cell, m (independent of the fire grid).
pub const SOURCE_CELL: f32 = 0.25;

/// Irradiance of a point source radiating `radiated_w` (W) at `distance` (m):
/// q″ = P / (4π·max(R, R_min)²), W m⁻².
#[inline]
pub fn point_source_irradiance(radiated_w: f32, distance: f32) -> f32 {
    let r = distance.max(MIN_DISTANCE);
    radiated_w / (4.0 * std::f32::consts::PI * r * r)
}

/// Temperature rise, °C, at which a thin element's convective loss balances
/// the absorbed irradiance `irradiance` (W m⁻²): ΔT = α·q″ / h.
#[inline]
pub fn radiant_temperature_rise(irradiance: f32) -> f32 {
    ABSORPTIVITY * irradiance / FILM_COEFFICIENT
}

/// The temperature an element relaxes toward: its felt air temperature
/// `felt` (grid air and its own flame), or the grid air `t_air` raised by
/// the radiant rise `rise`, whichever is hotter; radiation alone never
/// goes past the flame temperature `t_flame`.
#[inline]
pub fn felt_with_radiation(felt: f32, t_air: f32, rise: f32, t_flame: f32) -> f32 {
    if rise <= 0.0 {
        return felt;
    }
    felt.max((t_air + rise).min(t_air.max(t_flame)))
}

/// The flames of the last frame, binned into point sources. Buffers are
/// allocated once; [`FlameSources::collect`] and [`FlameSources::rise`]
/// allocate nothing.
#[derive(Debug, Clone)]
pub struct FlameSources {
    origin: Vec3,
    dims: [usize; 3],
    power: Vec<f32>,
    moment: Vec<Vec3>,
    /// Non-empty cells: centroid and power (W).
    list: Vec<(Vec3, f32)>,
}

impl FlameSources {
    /// Source cells covering the box `[min, max]` (positions outside go to the edge cells).
    pub fn new(min: Vec3, max: Vec3) -> Self {
        let size = (max - min).max(Vec3::splat(SOURCE_CELL));
        let dims = [0, 1, 2].map(|a| ((size[a] / SOURCE_CELL).ceil() as usize).max(1));
        let n = dims[0] * dims[1] * dims[2];
        FlameSources {
            origin: min,
            dims,
            power: vec![0.0; n],
            moment: vec![Vec3::ZERO; n],
            list: Vec::with_capacity(n),
        }
    }

    fn cell(&self, p: Vec3) -> usize {
        let g = (p - self.origin) / SOURCE_CELL;
        let i = [0, 1, 2].map(|a| (g[a].max(0.0) as usize).min(self.dims[a] - 1));
        (i[2] * self.dims[1] + i[1]) * self.dims[0] + i[0]
    }

    /// Empties the cells.
    pub fn clear(&mut self) {
        self.power.iter_mut().for_each(|p| *p = 0.0);
        self.moment.iter_mut().for_each(|m| *m = Vec3::ZERO);
        self.list.clear();
    }

    /// Adds flames of `heat_w[i]` W at `positions[i]` (heat given to the air).
    pub fn add(&mut self, positions: &[Vec3], heat_w: &[f32]) {
        for (&p, &q) in positions.iter().zip(heat_w) {
            if q > 0.0 && p.is_finite() {
                let c = self.cell(p);
                self.power[c] += q;
                self.moment[c] += p * q;
            }
        }
    }

    /// Turns the filled cells into point sources; call after the last `add`.
    pub fn collect(&mut self) {
        self.list.clear();
        for (c, &q) in self.power.iter().enumerate() {
            if q > 0.0 {
                self.list.push((self.moment[c] / q, q));
            }
        }
    }

    #[cfg(test)]
    /// Total flame power binned, W.
    pub fn total_power(&self) -> f32 {
        self.list.iter().map(|s| s.1).sum()
    }

    /// Radiant temperature rise (°C) at each of `positions` from sources
    /// radiating `radiant_fraction` of their power, into `out` (the first
    /// min(len) entries).
    pub fn rise(&self, radiant_fraction: f32, positions: &[Vec3], out: &mut [f32]) {
        let list = &self.list;
        out.par_iter_mut().zip(positions.par_iter()).with_min_len(1024).for_each(|(o, &p)| {
            let q: f32 = list.iter().map(|&(c, w)| point_source_irradiance(radiant_fraction * w, c.distance(p))).sum();
            *o = radiant_temperature_rise(q);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn irradiance_falls_with_the_square_of_distance_and_is_bounded() {
        let a = point_source_irradiance(3e4, 1.0);
        assert!((a - 3e4 / (4.0 * std::f32::consts::PI)).abs() < 1e-2);
        assert!((point_source_irradiance(3e4, 2.0) - a / 4.0).abs() < 1e-3);
        assert_eq!(point_source_irradiance(3e4, 0.0), point_source_irradiance(3e4, MIN_DISTANCE));
        // 100 kW bush, χ_r = 0.3, at 0.5 m: ≈ 9.5 kW m⁻², the range where foliage ignites.
        let q = point_source_irradiance(0.3 * 1e5, 0.5);
        assert!(q > 9e3 && q < 1e4, "{q}");
        assert!((radiant_temperature_rise(q) - 0.9 * q / 25.0).abs() < 1e-3);
    }

    #[test]
    fn radiation_only_heats_and_never_past_the_flame() {
        assert_eq!(felt_with_radiation(300.0, 300.0, 0.0, 800.0), 300.0);
        assert_eq!(felt_with_radiation(300.0, 300.0, 200.0, 800.0), 500.0);
        assert_eq!(felt_with_radiation(300.0, 300.0, 2000.0, 800.0), 800.0);
        // Own flame hotter than the radiant equilibrium: the flame wins.
        assert_eq!(felt_with_radiation(800.0, 300.0, 100.0, 800.0), 800.0);
        // Air hotter than the flame: radiation adds nothing beyond the air.
        assert_eq!(felt_with_radiation(1000.0, 1000.0, 500.0, 800.0), 1000.0);
    }

    #[test]
    fn sources_bin_to_centroids_and_sum() {
        let mut s = FlameSources::new(Vec3::ZERO, Vec3::splat(2.0));
        s.clear();
        s.add(&[Vec3::new(0.1, 0.1, 0.1), Vec3::new(0.2, 0.1, 0.1), Vec3::new(1.9, 1.9, 1.9)], &[100.0, 300.0, 0.0]);
        s.add(&[Vec3::new(-5.0, 0.1, 0.1)], &[50.0]);
        s.collect();
        assert_eq!(s.list.len(), 1, "one cell; the zero-power flame and the outside one clamp in");
        assert!((s.total_power() - 450.0).abs() < 1e-3);
        let mut out = [0.0; 2];
        s.rise(0.3, &[Vec3::new(0.1, 1.0, 0.1), Vec3::new(0.1, 2.0, 0.1)], &mut out);
        assert!(out[0] > out[1] && out[1] > 0.0);
        s.clear();
        s.collect();
        s.rise(0.3, &[Vec3::ONE, Vec3::ZERO], &mut out);
        assert_eq!(out, [0.0, 0.0]);
    }
}
