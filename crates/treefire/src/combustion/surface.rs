//! Surface-element state (SoA) and the per-frame combustion kernel over it:
//! [P17 Eq. 4–13] applied to every element, forward Euler ([P17 §6.2]).

use rayon::prelude::*;

use super::element::{self, ElementIn};
use super::pyrolysis;
use crate::params::CombustionParams;

/// Elements per rayon task of the surface kernel.
const GRAIN: usize = 2048;

/// Per-element combustion state of one tree's branch surface, structure of arrays.
/// Index i is the surface element (triangle) i of the tree's branch mesh.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct SurfaceState {
    /// Initial area A0, m².
    pub a0: Vec<f32>,
    /// Initial depth to the branch axis H0, m.
    pub h0: Vec<f32>,
    /// Initial virgin-wood mass M0 = A0·H0·ρ/2, kg.
    pub m0: Vec<f32>,
    /// Remaining virgin-wood mass M, kg.
    pub m: Vec<f32>,
    /// Surface temperature T_s, °C.
    pub t_s: Vec<f32>,
    /// Moisture fraction W.
    pub w: Vec<f32>,
    /// Pyrolysing-front height H, m.
    pub h: Vec<f32>,
    /// Char thickness H_c, m.
    pub h_c: Vec<f32>,
    /// Current burning area A, m².
    pub area: Vec<f32>,
    /// Reaction rate k of the last step, kg m⁻² s⁻¹ (> 0 means burning).
    pub k: Vec<f32>,
    /// Flaming fraction of the last step (0 = smouldering or cold, 1 = flaming).
    pub flame: Vec<f32>,
    /// Radiant temperature rise from nearby flames, °C (`combustion::radiation`;
    /// zeros when the tree's `radiant_fraction` is 0). Set by the world before `step`.
    #[serde(default)]
    pub radiant: Vec<f32>,
    /// Flame exposure: how much of a flame sheet covers the element, its own
    /// or one climbing from below (`combustion::flame_contact`), in [0, 1].
    pub exposure: Vec<f32>,
}

/// What the surface gives to the air in one step, per element.
#[derive(Debug, Clone, Default)]
pub struct SurfaceSources {
    /// Mass-loss rate dM/dt, kg s⁻¹ (≤ 0).
    pub dm_dt: Vec<f32>,
    /// Heat released into the air, W ([P17 Eq. 13]).
    pub heat_w: Vec<f32>,
    /// Smoke emission, density·m³ s⁻¹ ([P17 Eq. 11]).
    pub smoke: Vec<f32>,
}

impl SurfaceSources {
    /// Buffers for `n` elements.
    pub fn new(n: usize) -> Self {
        Self { dm_dt: vec![0.0; n], heat_w: vec![0.0; n], smoke: vec![0.0; n] }
    }
}

impl SurfaceState {
    /// Fresh wood: M = M0 = A0·H0·ρ/2 ([P17 §6.1.3]), T_s = `t_amb`, W = `moisture`.
    pub fn new(a0: Vec<f32>, h0: Vec<f32>, rho: f32, t_amb: f32, moisture: f32) -> Self {
        assert_eq!(a0.len(), h0.len());
        let n = a0.len();
        let m0: Vec<f32> = a0.iter().zip(&h0).map(|(a, h)| a * h * rho / 2.0).collect();
        SurfaceState {
            m: m0.clone(),
            m0,
            t_s: vec![t_amb; n],
            w: vec![moisture; n],
            h: h0.clone(),
            h_c: vec![0.0; n],
            area: a0.clone(),
            k: vec![0.0; n],
            flame: vec![0.0; n],
            radiant: vec![0.0; n],
            exposure: vec![0.0; n],
            a0,
            h0,
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.a0.len()
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.a0.is_empty()
    }

    /// Advances every element by `dt` under air temperatures `t_air` (°C, one per
    /// element), air speeds `air_speed` (m s⁻¹, one per element, for flame
    /// blow-off, `combustion::blow_off`) and the surface Laplacian of T_s `laplacian` (°C m⁻², one per
    /// element), writing what goes to the air into `out`.
    ///
    /// Per element: b (Eq. 9), ∂T_s/∂t (Eq. 12), dW/dt (Eq. 10), k (Eq. 8),
    /// c (Eq. 6), dM/dt (Eq. 7), then forward Euler and H (Eq. 4), H_c (Eq. 5),
    /// A = A0·H/H0, and the sources s_T (Eq. 13), s_S (Eq. 11). An element with
    /// no virgin wood left stops losing mass and emitting.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        p: &CombustionParams,
        t_amb: f32,
        t_air: &[f32],
        air_speed: &[f32],
        laplacian: &[f32],
        dt: f32,
        out: &mut SurfaceSources,
    ) {
        let n = self.len();
        let lens = [&self.h0, &self.m, &self.t_s, &self.w, &self.h, &self.h_c, &self.area, &self.k, &self.flame];
        let lens = lens.into_iter().chain([&self.exposure, &out.dm_dt, &out.heat_w, &out.smoke]);
        if self.radiant.len() != n {
            // A state saved before radiation existed.
            self.radiant.resize(n, 0.0);
        }
        assert!(
            t_air.len() == n && air_speed.len() == n && laplacian.len() == n && lens.into_iter().all(|v| v.len() == n)
        );
        let consts = element::FrameConstants::new(p, t_amb, dt);
        let (rho, a, naive, c_min, c_r, kappa) = (p.rho, p.a, p.naive, p.c_min, p.c_r, p.kappa);
        let c = GRAIN;
        (
            (
                self.m.par_chunks_mut(c),
                self.t_s.par_chunks_mut(c),
                self.w.par_chunks_mut(c),
                self.h.par_chunks_mut(c),
                self.h_c.par_chunks_mut(c),
                self.area.par_chunks_mut(c),
                self.k.par_chunks_mut(c),
                self.flame.par_chunks_mut(c),
            ),
            (
                self.exposure.par_chunks(c),
                self.radiant.par_chunks(c),
                self.a0.par_chunks(c),
                self.h0.par_chunks(c),
                t_air.par_chunks(c),
                air_speed.par_chunks(c),
                laplacian.par_chunks(c),
            ),
            (out.dm_dt.par_chunks_mut(c), out.heat_w.par_chunks_mut(c), out.smoke.par_chunks_mut(c)),
        )
            .into_par_iter()
            .for_each(
                move |(
                    (m, t_s, w, h, h_c, area, k, flame),
                    (exposure, radiant, a0, h0, t_air, speed, lap),
                    (dm, heat, smoke),
                )| {
                    // Locals, so that the loop keeps them in registers.
                    let (consts, rho, a, naive, c_min, c_r, kappa) = (consts, rho, a, naive, c_min, c_r, kappa);
                    let len = m.len();
                    let (t_s, w, h, h_c, area, k, flame) = (
                        &mut t_s[..len],
                        &mut w[..len],
                        &mut h[..len],
                        &mut h_c[..len],
                        &mut area[..len],
                        &mut k[..len],
                        &mut flame[..len],
                    );
                    let (exposure, a0, h0, t_air, speed, lap) =
                        (&exposure[..len], &a0[..len], &h0[..len], &t_air[..len], &speed[..len], &lap[..len]);
                    let radiant = &radiant[..len];
                    let (dm, heat, smoke) = (&mut dm[..len], &mut heat[..len], &mut smoke[..len]);
                    for i in 0..len {
                        let (a0, h0) = (a0[i], h0[i]);
                        let input = ElementIn {
                            m: m[i],
                            w: w[i],
                            t_s: t_s[i],
                            exposure: exposure[i].max(flame[i]),
                            t_air: t_air[i],
                            air_speed: speed[i],
                            radiant: radiant[i],
                            a,
                            laplacian: lap[i],
                            a0,
                            water_basis: a0 * h0 * rho * 0.5,
                        };
                        let (hc, ar) = (h_c[i], area[i]);
                        let o = element::advance(&consts, input, |k, m| {
                            if naive {
                                pyrolysis::naive_mass_loss_rate(k, m, rho, pyrolysis::NAIVE_REFERENCE_DEPTH)
                            } else if k == 0.0 {
                                // No reaction: −0·c·A whatever the insulation c (≥ 0), so skip its exp.
                                pyrolysis::mass_loss_rate(k, 1.0, ar)
                            } else {
                                pyrolysis::mass_loss_rate(k, pyrolysis::insulation(c_min, c_r, hc), ar)
                            }
                        });
                        (m[i], w[i], t_s[i], k[i], dm[i], flame[i]) = (o.m, o.w, o.t_s, o.k, o.dm_dt, o.flame);
                        (heat[i], smoke[i]) = (o.heat_w, o.smoke);
                        h[i] = pyrolysis::front_height(o.m, h0, rho, a0);
                        if !naive {
                            h_c[i] = pyrolysis::char_thickness(kappa, h0, h[i]);
                        }
                        area[i] = pyrolysis::front_area(a0, h[i], h0);
                    }
                },
            );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(h0: f32) -> SurfaceState {
        SurfaceState::new(vec![1e-4], vec![h0], 800.0, 20.0, 0.0)
    }

    #[test]
    fn cold_wood_does_nothing() {
        let mut s = one(0.01);
        let mut out = SurfaceSources::new(1);
        let p = CombustionParams::default();
        for _ in 0..100 {
            s.step(&p, 20.0, &[20.0], &[0.0], &[0.0], 0.03, &mut out);
        }
        assert_eq!(s.m[0], s.m0[0]);
        assert_eq!(s.h[0], 0.01);
        assert_eq!(out.heat_w[0], 0.0);
    }

    #[test]
    fn hot_air_burns_wood_and_mass_is_conserved_into_sources() {
        let mut s = one(0.002);
        let mut out = SurfaceSources::new(1);
        let p = CombustionParams { delta_m: 5e-3, ..Default::default() };
        let dt = 0.03;
        let mut lost = 0.0f64;
        let mut prev_c = 1.0;
        for _ in 0..20_000 {
            s.step(&p, 20.0, &[900.0], &[0.0], &[0.0], dt, &mut out);
            lost -= (out.dm_dt[0] * dt) as f64;
            assert!(out.heat_w[0] >= 0.0 && out.smoke[0] >= 0.0);
            let c = pyrolysis::insulation(p.c_min, p.c_r, s.h_c[0]);
            assert!(c <= prev_c);
            prev_c = c;
            assert!(s.m[0] >= 0.0 && s.h[0] <= s.h0[0]);
        }
        assert!((lost - (s.m0[0] - s.m[0]) as f64).abs() < 1e-9);
        assert!(s.m[0] < 0.5 * s.m0[0], "wood burns under 900 °C air");
        assert!(s.area[0] < s.a0[0]);
        assert!(s.h_c[0] > 0.0);
    }

    #[test]
    fn naive_model_has_no_char() {
        let mut s = one(0.01);
        let mut out = SurfaceSources::new(1);
        let p = CombustionParams { naive: true, ..Default::default() };
        for _ in 0..1000 {
            s.step(&p, 20.0, &[900.0], &[0.0], &[0.0], 0.03, &mut out);
        }
        assert!(s.m[0] < s.m0[0]);
        assert_eq!(s.h_c[0], 0.0);
    }
}
