//! Leaf combustion [P17 §6.3.3]: Eq. 7 without char insulation and Eq. 12
//! without surface diffusion; the area shrinks with the mass.

use rayon::prelude::*;

use super::element::{self, ElementIn};
use super::{pyrolysis, SurfaceSources};
use crate::params::CombustionParams;

/// Leaves per rayon task of the leaf kernel.
const GRAIN: usize = 2048;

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
        let n = self.len();
        if self.radiant.len() != n {
            // A state saved before radiation existed.
            self.radiant.resize(n, 0.0);
        }
        let lens = [
            &self.m0,
            &self.m,
            &self.area,
            &self.t_s,
            &self.w,
            &self.k,
            &self.flame,
            &out.dm_dt,
            &out.heat_w,
            &out.smoke,
        ];
        assert!(t_air.len() == n && air_speed.len() == n && lens.iter().all(|v| v.len() == n));
        let consts = element::FrameConstants::new(p, t_amb, dt);
        let c = GRAIN;
        (
            (
                self.m.par_chunks_mut(c),
                self.area.par_chunks_mut(c),
                self.t_s.par_chunks_mut(c),
                self.w.par_chunks_mut(c),
                self.k.par_chunks_mut(c),
                self.flame.par_chunks_mut(c),
            ),
            (
                self.a0.par_chunks(c),
                self.m0.par_chunks(c),
                t_air.par_chunks(c),
                air_speed.par_chunks(c),
                self.radiant.par_chunks(c),
            ),
            (out.dm_dt.par_chunks_mut(c), out.heat_w.par_chunks_mut(c), out.smoke.par_chunks_mut(c)),
        )
            .into_par_iter()
            .for_each(
                move |((m, area, t_s, w, k, flame), (a0, m0, t_air, speed, radiant), (dm, heat, smoke))| {
                    let consts = consts; // a local, kept in registers by the loop
                    let len = m.len();
                    let (area, t_s, w, k, flame) =
                        (&mut area[..len], &mut t_s[..len], &mut w[..len], &mut k[..len], &mut flame[..len]);
                    let (a0, m0, t_air, speed, radiant) =
                        (&a0[..len], &m0[..len], &t_air[..len], &speed[..len], &radiant[..len]);
                    let (dm, heat, smoke) = (&mut dm[..len], &mut heat[..len], &mut smoke[..len]);
                    for i in 0..len {
                        let input = ElementIn {
                            m: m[i],
                            w: w[i],
                            t_s: t_s[i],
                            exposure: flame[i],
                            t_air: t_air[i],
                            air_speed: speed[i],
                            radiant: radiant[i],
                            a: 0.0,
                            laplacian: 0.0,
                            a0: a0[i],
                            water_basis: m0[i],
                        };
                        let ar = area[i];
                        let o = element::advance(&consts, input, |k, _| pyrolysis::mass_loss_rate(k, 1.0, ar));
                        (m[i], w[i], t_s[i], k[i], dm[i], flame[i]) = (o.m, o.w, o.t_s, o.k, o.dm_dt, o.flame);
                        (heat[i], smoke[i]) = (o.heat_w, o.smoke);
                        area[i] = a0[i] * (o.m / m0[i]).clamp(0.0, 1.0);
                    }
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
