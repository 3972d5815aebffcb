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

/// The constants of one frame's [`advance`] over many elements: the Table 2
/// parameters it reads, the ambient temperature and the time step, with
/// what derives from them computed once (b_wet, the blow-off check).
/// Kernels copy it into a local before their loop, so the compiler keeps it
/// in registers instead of reloading the parameters for every element.
#[derive(Debug, Clone, Copy)]
pub struct FrameConstants {
    b_dry: f32,
    b_wet: f32,
    blow_off: blow_off::BlowOff,
    t_flame: f32,
    w_e: f32,
    t_amb: f32,
    t0: f32,
    t1: f32,
    delta_m: f32,
    critical_mass_flux: f32,
    heat_of_combustion: f32,
    t_max: f32,
    s_m: f32,
    s_w: f32,
    dt: f32,
}

impl FrameConstants {
    /// The constants of a step of `dt` seconds under parameters `p` at ambient `t_amb` (°C).
    pub fn new(p: &CombustionParams, t_amb: f32, dt: f32) -> Self {
        FrameConstants {
            b_dry: p.b_dry,
            b_wet: p.b_wet_ratio * p.b_dry,
            blow_off: blow_off::BlowOff::new(p.blow_off_speed),
            t_flame: p.flame_temperature,
            w_e: p.evaporation_rate,
            t_amb,
            t0: p.t0,
            t1: p.t1,
            delta_m: p.delta_m,
            critical_mass_flux: p.critical_mass_flux,
            heat_of_combustion: p.heat_of_combustion,
            t_max: p.max_air_temperature,
            s_m: p.s_m,
            s_w: p.s_w,
            dt,
        }
    }
}

/// Advances one element by the frame's `dt`; `mass_rate(k, m)` is its dM/dt (≤ 0) for
/// reaction rate k and remaining mass m.
#[inline(always)]
pub fn advance(c: &FrameConstants, e: ElementIn, mass_rate: impl Fn(f32, f32) -> f32) -> ElementOut {
    let (t_amb, dt) = (c.t_amb, c.dt);
    let b = moisture::heat_transfer_coefficient(e.w, c.b_dry, c.b_wet);
    let kept = c.blow_off.factor(e.air_speed);
    let felt = heat_transfer::felt_air_temperature(e.t_air, e.exposure * kept, c.t_flame);
    let felt = radiation::felt_with_radiation(felt, e.t_air, e.radiant, c.t_flame);
    let dts = heat_transfer::surface_temperature_rate(e.a, e.laplacian, b, felt, e.t_s);
    let dw = if e.w > 0.0 { moisture::evaporation_rate(c.w_e, e.t_s, t_amb) } else { 0.0 };
    let k = if e.m > 0.0 { pyrolysis::reaction_rate(e.t_s, c.t0, c.t1, c.delta_m) } else { 0.0 };
    let m = (e.m + mass_rate(k, e.m) * dt).max(0.0);
    let dm_dt = (m - e.m) / dt;
    let w = moisture::step_moisture(e.w, dw, dt);
    let dw_dt = (w - e.w) / dt;
    let flame = sources::flaming_fraction(-dm_dt / e.a0, c.critical_mass_flux) * kept;
    ElementOut {
        m,
        w,
        t_s: moisture::evaporative_plateau(e.t_s + dts * dt, w),
        k,
        dm_dt,
        flame,
        heat_w: sources::heat_power(c.heat_of_combustion, dm_dt)
            * flame
            * sources::air_heating_fraction(e.t_air, t_amb, c.t_max),
        smoke: sources::smoke_source(c.s_m, c.s_w, dm_dt, dw_dt, e.water_basis),
    }
}
