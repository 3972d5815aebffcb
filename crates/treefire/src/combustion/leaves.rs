//! Leaf combustion [P17] §6.3.3: Eq. 7 without char insulation and Eq. 12
//! without surface diffusion; the area shrinks with the mass.

use rayon::prelude::*;

use super::element::{self, ElementIn};
use super::{pyrolysis, SurfaceSources};
use crate::params::CombustionParams;

/// Per-leaf state, structure of arrays.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct LeafState {
    /// Initial blade area, m².
    pub a0: Vec<f32>,
    /// Initial mass, kg.
    pub m0: Vec<f32>,
    /// Remaining mass, kg.
    pub m: Vec<f32>,
    /// Current area A = A0·M/M0, m².
    pub area: Vec<f32>,
    /// Leaf temperature, °C.
    pub t_s: Vec<f32>,
    /// Moisture fraction.
    pub w: Vec<f32>,
    /// Reaction rate of the last step, kg m⁻² s⁻¹.
    pub k: Vec<f32>,
    /// Flaming fraction of the last step.
    pub flame: Vec<f32>,
    /// Radiant temperature rise from nearby flames, °C (`combustion::radiation`;
    /// zeros when off). Set by the world before `step`.
    #[serde(default)]
    pub radiant: Vec<f32>,
}

impl LeafState {
    /// Fresh leaves of the given areas with mass `areal_mass`·A0.
    pub fn new(a0: Vec<f32>, areal_mass: f32, t_amb: f32, moisture: f32) -> Self {
        let n = a0.len();
        let m0: Vec<f32> = a0.iter().map(|a| a * areal_mass).collect();
        LeafState {
            m: m0.clone(),
            m0,
            area: a0.clone(),
            a0,
            t_s: vec![t_amb; n],
            w: vec![moisture; n],
            k: vec![0.0; n],
            flame: vec![0.0; n],
            radiant: vec![0.0; n],
        }
    }

    /// Number of leaves.
    pub fn len(&self) -> usize {
        self.a0.len()
    }

    /// True when there are no leaves.
    pub fn is_empty(&self) -> bool {
        self.a0.is_empty()
    }

    /// Advances every leaf by `dt` under air temperatures `t_air` (°C) and air
    /// speeds `air_speed` (m s⁻¹, flame blow-off), writing
    /// dM/dt, heat (W) and smoke per leaf into `out`.
    pub fn step(
        &mut self,
        p: &CombustionParams,
        t_amb: f32,
        t_air: &[f32],
        air_speed: &[f32],
        dt: f32,
        out: &mut SurfaceSources,
    ) {
        assert!(t_air.len() == self.len() && air_speed.len() == self.len());
        if self.radiant.len() != self.len() {
            // A state saved before radiation existed.
            self.radiant.resize(self.len(), 0.0);
        }
        let (dm_out, heat_out, smoke_out) = (&mut out.dm_dt[..], &mut out.heat_w[..], &mut out.smoke[..]);
        (
            (
                &mut self.m[..],
                &mut self.area[..],
                &mut self.t_s[..],
                &mut self.w[..],
                &mut self.k[..],
                &mut self.flame[..],
            ),
            (&self.a0[..], &self.m0[..], t_air, air_speed, &self.radiant[..]),
            (dm_out, heat_out, smoke_out),
        )
            .into_par_iter()
            .with_min_len(2048)
            .for_each(
                |((m, area, t_s, w, k_out, flame), (&a0, &m0, &t_a, &speed, &radiant), (dm_o, heat_o, smoke_o))| {
                    let input = ElementIn {
                        m: *m,
                        w: *w,
                        t_s: *t_s,
                        exposure: *flame,
                        t_air: t_a,
                        air_speed: speed,
                        radiant,
                        a: 0.0,
                        laplacian: 0.0,
                        a0,
                        water_basis: m0,
                    };
                    let ar = *area;
                    let o = element::advance(p, t_amb, dt, input, |k, _| pyrolysis::mass_loss_rate(k, 1.0, ar));
                    (*m, *w, *t_s, *k_out, *dm_o, *flame) = (o.m, o.w, o.t_s, o.k, o.dm_dt, o.flame);
                    (*heat_o, *smoke_o) = (o.heat_w, o.smoke);
                    *area = a0 * (o.m / m0).clamp(0.0, 1.0);
                },
            );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leaf_area_shrinks_with_mass_and_burns_out() {
        let mut l = LeafState::new(vec![30e-4], 0.1, 20.0, 0.0);
        let p = CombustionParams::default();
        let mut out = SurfaceSources::new(1);
        for _ in 0..100_000 {
            l.step(&p, 20.0, &[900.0], &[0.0], 0.03, &mut out);
        }
        assert!(l.m[0] < 0.01 * l.m0[0]);
        assert!((l.area[0] / l.a0[0] - l.m[0] / l.m0[0]).abs() < 1e-6);
    }
}
