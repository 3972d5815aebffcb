//! One burning element's frame, shared by bark surface elements and leaves:
//! heat transfer (Eq. 9, 12), drying (Eq. 10), reaction rate (Eq. 8), the
//! forward-Euler update and what goes to the air (Eq. 11, 13). Only how the
//! mass-loss rate follows from k (Eq. 7 with char insulation, the naive
//! model, or a leaf's blade) differs, and the caller passes it in.

use super::{blow_off, heat_transfer, moisture, pyrolysis, radiation, sources};
use crate::params::CombustionParams;

/// An element's state before the step.
#[derive(Debug, Clone, Copy)]
pub struct ElementIn {
    /// Remaining mass, kg.
    pub m: f32,
    /// Moisture fraction.
    pub w: f32,
    /// Surface temperature, °C.
    pub t_s: f32,
    /// Flame exposure (own flame or one climbing from below), [0, 1].
    pub exposure: f32,
    /// Air temperature of the grid at the element, °C.
    pub t_air: f32,
    /// Air speed of the grid at the element, m s⁻¹ (flame blow-off).
    pub air_speed: f32,
    /// Radiant temperature rise from nearby flames, °C (`radiation`; 0 when off).
    pub radiant: f32,
    /// Surface diffusion coefficient a, m² s⁻¹ (0 for leaves).
    pub a: f32,
    /// ∇²T_s from the mesh's graph Laplacian, °C m⁻² (0 for leaves).
    pub laplacian: f32,
    /// Initial area A0, m².
    pub a0: f32,
    /// Mass the moisture fraction refers to (M0), kg.
    pub water_basis: f32,
}

/// An element after the step, and what it gave to the air.
#[derive(Debug, Clone, Copy)]
pub struct ElementOut {
    /// Remaining mass, kg.
    pub m: f32,
    /// Moisture fraction.
    pub w: f32,
    /// Surface temperature, °C.
    pub t_s: f32,
    /// Reaction rate k, kg m⁻² s⁻¹.
    pub k: f32,
    /// Applied mass-loss rate, kg s⁻¹ (≤ 0).
    pub dm_dt: f32,
    /// Flaming fraction.
    pub flame: f32,
    /// Heat to the air, W.
    pub heat_w: f32,
    /// Smoke emission, density·m³ s⁻¹.
    pub smoke: f32,
}

/// Advances one element by `dt`; `mass_rate(k, m)` is its dM/dt (≤ 0) for
/// reaction rate k and remaining mass m.
#[inline]
pub fn advance(
    p: &CombustionParams,
    t_amb: f32,
    dt: f32,
    e: ElementIn,
    mass_rate: impl Fn(f32, f32) -> f32,
) -> ElementOut {
    let b = moisture::heat_transfer_coefficient(e.w, p.b_dry, p.b_wet_ratio * p.b_dry);
    let kept = blow_off::blow_off_factor(e.air_speed, p.blow_off_speed);
    let felt = heat_transfer::felt_air_temperature(e.t_air, e.exposure * kept, p.flame_temperature);
    let felt = radiation::felt_with_radiation(felt, e.t_air, e.radiant, p.flame_temperature);
    let dts = heat_transfer::surface_temperature_rate(e.a, e.laplacian, b, felt, e.t_s);
    let dw = if e.w > 0.0 { moisture::evaporation_rate(p.w, e.t_s, t_amb) } else { 0.0 };
    let k = if e.m > 0.0 { pyrolysis::reaction_rate(e.t_s, p.t0, p.t1, p.delta_m) } else { 0.0 };
    let m = (e.m + mass_rate(k, e.m) * dt).max(0.0);
    let dm_dt = (m - e.m) / dt;
    let w = moisture::step_moisture(e.w, dw, dt);
    let dw_dt = (w - e.w) / dt;
    let flame = sources::flaming_fraction(-dm_dt / e.a0, p.critical_mass_flux) * kept;
    ElementOut {
        m,
        w,
        t_s: moisture::evaporative_plateau(e.t_s + dts * dt, w),
        k,
        dm_dt,
        flame,
        heat_w: sources::heat_power(p.heat_of_combustion, dm_dt)
            * flame
            * sources::air_heating_fraction(e.t_air, t_amb, p.max_air_temperature),
        smoke: sources::smoke_source(p.s_m, p.s_w, dm_dt, dw_dt, e.water_basis),
    }
}
