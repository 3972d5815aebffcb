//! Every parameter of treefire: [P17 Table 2] plus solver settings.
//!
//! One plain struct per subsystem with public fields, each parameter declared
//! once in [`declare_params!`](crate::declare_params!) with its symbol, unit,
//! range, default, equation and source. From that declaration come the
//! field's doc comment, `Default`, `validate()` (which rejects NaN, infinities
//! and out-of-range values naming the field, e.g. `combustion.c_min`), the
//! viewer's sliders and the parameter reference in `docs/formats.md`
//! ([`reference::markdown`]). Units are SI except temperatures (°C, as in
//! \[P17\]). Where [P17 Table 2] is not dimensionally consistent, the field's
//! notes say what we use instead and why; `docs/physics.md` has the full story.

mod declare;
pub mod reference;

use serde::{Deserialize, Serialize};

pub use declare::{check_count, check_range, Kind, ParamDecl, ParamError, Slider};

use crate::declare_params;

declare_params! {
    /// Combustion parameters: [P17 Table 2] (user-controlled upper half and the
    /// constants of the lower half), Eq. 4–13.
    pub struct CombustionParams in "combustion", then cross_checks {
        kappa: f32 = 0.6 => real(0.5, 1.0), unit "" {
            symbol: "κ", eq: "[P17 Eq. 5]", source: "[P17 Table 2]",
            slider: Linear, meaning: "char contraction factor",
        }
        c_min: f32 = 0.25 => real(0.0, 1.0), unit "" {
            symbol: "c_min", eq: "[P17 Eq. 6]", source: "[P17 Table 2]",
            slider: Linear, meaning: "minimum insulation factor under a thick char layer (lower = more insulation)",
        }
        /// Calibrated (Table 1 uses 50–80): with c_min = 0.25, 250 m⁻¹ halves the
        /// heat reaching the front under a 3–4 mm char layer, as the thermal
        /// resistance of char (k ≈ 0.1 W m⁻¹ K⁻¹) against a flame's convective
        /// film (h ≈ 25 W m⁻² K⁻¹) predicts; 50 m⁻¹ would need 2 cm of char.
        c_r: f32 = 250.0 => real(50.0, 250.0), unit "m^-1" {
            symbol: "c_r", eq: "[P17 Eq. 6]", source: "[P17 Table 2] range; value calibrated on char resistance",
            slider: Linear, meaning: "rate at which char insulates",
        }
        /// Calibrated, not Table 1's 0.25e-3: with Eq. 4–7 the pyrolysis front
        /// recedes at Δm·c/ρ, and 8 g m⁻² s⁻¹ gives 0.6 mm/min at ρ = 800, the
        /// charring rate measured for wood in fire (EN 1995-1-2: 0.5–0.8 mm/min),
        /// and a flux above the critical flux for flaming.
        delta_m: f32 = 8e-3 => real(0.01e-3, 10e-3), unit "kg m^-2 s^-1" {
            symbol: "Δm", eq: "[P17 Eq. 8]", source: "[P17 Table 2] range; value calibrated on charring rates [EN 1995-1-2]",
            slider: Log, meaning: "mass-loss rate per unit area of a fully pyrolysing surface",
        }
        /// Table 1 prints W·10 = 2.0 and 2.6 in two rows; we treat those as typos.
        moisture: f32 = 0.04 => real(0.0, 1.0), unit "" {
            symbol: "W", eq: "[P17 Eq. 9–10]", source: "[P17 Table 2]",
            slider: Linear, meaning: "initial moisture, as a fraction (live in the viewer: scales the water left in every element)",
        }
        /// Table 2 states [0.03, 0.1] but Table 1 uses up to 0.6 (Fig. 1), so we
        /// accept the wider range.
        b_dry: f32 = 0.1 => real(0.03, 1.0), unit "s^-1" {
            symbol: "b_dry", eq: "[P17 Eq. 9, 12]", source: "[P17 Table 2], widened to [P17 Table 1]",
            slider: Log, meaning: "heat-transfer coefficient of dry wood",
        }
        s_m: f32 = 16.0 => real(0.0, 400.0), unit "kg^-1" {
            symbol: "S_M", eq: "[P17 Eq. 11]", source: "[P17 Table 2]",
            slider: Linear, meaning: "smoke produced per kg of pyrolysed wood",
        }
        a: f32 = 0.2e-7 => real(0.1e-7, 1.0e-7), unit "m^2 s^-1" {
            symbol: "a", eq: "[P17 Eq. 12]", source: "[P17 Table 2]",
            slider: Log, meaning: "tangential heat diffusion along the bark",
        }
        /// ε_max = c_d/d, scaled by the wood left ([P17 Eq. 15]; `rod::breaking`).
        breaking_coefficient: f32 = 1.0 => real(0.0, 1.0), unit "m" {
            symbol: "c_d", eq: "[P17 Eq. 15]", source: "[P17 Table 2]",
            alias: "c_d",
            slider: Linear, meaning: "maximum-strain coefficient for breaking",
        }
        rho: f32 = 800.0 => real(100.0, 1500.0), unit "kg m^-3" {
            symbol: "ρ", eq: "[P17 Eq. 4]", source: "[P17 Table 2]",
            slider: None, meaning: "density of virgin wood",
        }
        b_wet_ratio: f32 = 0.1 => real(0.0, 1.0), unit "" {
            symbol: "b_wet/b_dry", eq: "[P17 Eq. 9]", source: "[P17 Table 2]",
            slider: None, meaning: "heat-transfer coefficient of wet wood as a fraction of b_dry",
        }
        evaporation_rate: f32 = 0.3e-3 => real(0.0, 1e-2), unit "s^-1 degC^-1" {
            symbol: "w", eq: "[P17 Eq. 10]", source: "[P17 Table 2]",
            alias: "w",
            slider: None, meaning: "water evaporation rate",
        }
        /// Table 2 prints S_W unitless; it is smoke per kg of water like S_M
        /// (see `combustion::sources::smoke_source`).
        s_w: f32 = 200.0 => real(0.0, 1000.0), unit "kg^-1" {
            symbol: "S_W", eq: "[P17 Eq. 11]", source: "[P17 Table 2]",
            slider: None, meaning: "smoke produced per kg of evaporated water",
        }
        /// Departure from [P17 Eq. 13]: Table 2's T_M = 1.2e-6 °C/kg would make the heat
        /// source negligible; we use the heat of combustion of wood volatiles
        /// (≈ 15–18 MJ/kg) deposited into the air mass of the cells it lands in, so the
        /// temperature rise does not depend on the grid resolution.
        heat_of_combustion: f32 = 1.6e7 => real(0.0, 5e7), unit "J kg^-1" {
            symbol: "ΔH_c", eq: "[P17 Eq. 13]", source: "heat of combustion of wood volatiles, 15–18 MJ/kg [D11]",
            slider: None, meaning: "heat released into the air per kg of pyrolysed wood (replaces T_M of [P17 Eq. 13])",
        }
        t0: f32 = 150.0 => real(0.0, 1000.0), unit "degC" {
            symbol: "T_0", eq: "[P17 Eq. 8]", source: "[P17 Table 2]",
            slider: None, meaning: "temperature where pyrolysis starts",
        }
        t1: f32 = 450.0 => real(0.0, 1500.0), unit "degC" {
            symbol: "T_1", eq: "[P17 Eq. 8]", source: "[P17 Table 2]",
            slider: None, meaning: "temperature of the full pyrolysis rate (above T_0)",
        }
        /// Below it the volatiles leaving the wood are too lean to burn in the gas
        /// phase: the wood smoulders (smoke, no heat to the air). Between half of it
        /// and it the flame fades in smoothly. 2–4 g m⁻² s⁻¹ is the measured range
        /// for wood at ignition and extinction (Drysdale, *An Introduction to Fire
        /// Dynamics* [D11 §6.3]; \[LQ07\]).
        critical_mass_flux: f32 = 2.5e-3 => real(0.0, 0.1), unit "kg m^-2 s^-1" {
            symbol: "", eq: "", source: "measured 2–4 g m⁻² s⁻¹ [D11 §6.3; LQ07]",
            slider: None, meaning: "critical mass flux for flaming",
        }
        /// Departure from [P17 §6]: the surface sees max(T_a, T_flame) weighted by its
        /// flaming fraction. A flame sheet is millimetres thick; a 5–10 cm grid cell
        /// smears it to a few hundred °C, so without this sub-grid feedback a
        /// burning branch cannot keep itself burning once the igniter stops, and
        /// whether it does would depend on the cell size.
        flame_temperature: f32 = 800.0 => real(0.0, 2000.0), unit "degC" {
            symbol: "T_flame", eq: "", source: "mean luminous-flame temperature of wood fires, 700–900 °C [D11]",
            slider: None, meaning: "temperature of the flame a flaming element sits in",
        }
        /// Calibrated on the Bunsen-burner sticks of [P17 §8.1.1] (`treefire
        /// validate`); the same order as the visible flame of the 100–300 W a
        /// burning stick releases (Heskestad: L = 0.235·Q^0.4 − 1.02·D ≈ 0.1 m).
        /// 0 disables flame contact.
        flame_length: f32 = 0.06 => real(0.0, 10.0), unit "m" {
            symbol: "L_f", eq: "", source: "calibrated on the sticks of [P17 §8.1.1]; checked against the flame length of [H84]",
            slider: None, meaning: "length of the flame sheet that climbs the bark above a flaming spot (`combustion::flame_contact`)",
        }
        /// An element's sub-grid flame (its felt flame temperature and its heat to
        /// the air) is scaled by `combustion::blow_off::blow_off_factor`: whole up to
        /// half this speed of the grid air at the element, gone at this speed.
        ///
        /// Departure from [P17 §6]: the paper has no blow-off. Small diffusion
        /// flames on thin fuels blow off in air streams of a few to ~10–15 m/s
        /// (Damköhler-number extinction; \[FH83\]), while
        /// fire plumes of 1–3 m/s keep them; 10 m/s leaves every plume speed of
        /// our scenes alone and lets a strong gust put a fire out ([P17 Fig. 11]).
        blow_off_speed: f32 = 10.0 => real(0.0, 200.0), unit "m s^-1" {
            symbol: "", eq: "", source: "blow-off of small diffusion flames, ~10–15 m/s [FH83; Q06]",
            slider: None, meaning: "blow-off speed of the wood's flames (0 disables blow-off)",
        }
        /// The heat an element gives the air falls linearly to zero as the grid air
        /// around it approaches this (`combustion::sources::air_heating_fraction`).
        ///
        /// Departure from [P17 Eq. 13]: the grid has no oxygen and no flame radiation, so
        /// many elements releasing into one cell would heat it past any real flame
        /// (adiabatic flame temperature of wood volatiles ≈ 1900 °C; measured wood
        /// flames 800–1300 °C). The heat not given to the air is what a real flame
        /// radiates away or cannot burn for lack of oxygen.
        max_air_temperature: f32 = 1300.0 => real(100.0, 3000.0), unit "degC" {
            symbol: "", eq: "", source: "measured wood flames, 800–1300 °C [D11]",
            slider: None, meaning: "hottest air the wood's flames can make",
        }
        /// Point-source model (`combustion::radiation`); 0.2–0.4 is measured for
        /// vegetation fires; `scenes/fig11_bush.toml` uses 0.3.
        ///
        /// Departure from [P17 §6]: the paper has no radiation. Off by default, so
        /// every scene calibrated without it is unchanged.
        radiant_fraction: f32 = 0.0 => real(0.0, 0.6), unit "" {
            symbol: "χ_r", eq: "", source: "0.2–0.4 measured for vegetation fires [M77]",
            slider: None, meaning: "fraction of the flames' heat release that reaches the tree's wood as radiation (0 = off)",
        }
        leaf_areal_mass: f32 = 0.1 => real(0.01, 2.0), unit "kg m^-2" {
            symbol: "", eq: "", source: "fresh broadleaf",
            slider: None, meaning: "mass per unit area of a leaf",
        }
        naive: bool = false => any, unit "" {
            symbol: "", eq: "[P17 §8.1.2]", source: "[P17 §8.1.2]",
            slider: None, meaning: "use the naive model (no char insulation, mass loss proportional to total mass) instead of the pyrolysing front",
        }
    }
}

impl CombustionParams {
    fn cross_checks(&self) -> Result<(), ParamError> {
        if self.t1 <= self.t0 {
            return Err(ParamError {
                field: "combustion.t1".into(),
                value: format!("{}", self.t1),
                reason: format!("must be greater than combustion.t0 = {}", self.t0),
            });
        }
        Ok(())
    }
}

/// How the pressure Poisson equation is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionSolver {
    /// Jacobi iterations, \[P17\]'s method (leaves divergence at low counts).
    #[default]
    Jacobi,
    /// Geometric multigrid V-cycles.
    Multigrid,
    /// Conjugate gradients preconditioned by one multigrid V-cycle.
    MgPcg,
}

declare_params! {
    /// Fire (fluid) parameters, [P17 §5, Eq. 2–3, §7.0.1].
    pub struct FluidParams in "fire" {
        velocity_resolution: u32 = 64 => count(8, 256), unit "" {
            symbol: "N", eq: "", source: "[P17 §7.0.1] (64³)",
            slider: None, meaning: "velocity cells along the longest domain axis",
        }
        scalar_upsample: u32 = 2 => count(1, 2), unit "" {
            symbol: "", eq: "", source: "[P17 §7.0.1] (128³ scalars over 64³ velocities)",
            slider: None, meaning: "scalar (T, S) cells per velocity cell along each axis",
        }
        alpha: f32 = 0.8e-4 => real(0.0, 1e-2), unit "m^2 s^-1" {
            symbol: "α", eq: "[P17 Eq. 2]", source: "[P17 Table 2]",
            slider: None, meaning: "air temperature diffusion",
        }
        /// Applied to the normalised temperature θ = (T − T_amb)/T_ref as
        /// dθ/dt = −γ θ⁴.
        ///
        /// Departure from [P17 Table 2]: Table 2 prints γ = −0.008 s⁻¹ on (T − T_amb)⁴ in °C,
        /// which is not dimensionally consistent; we follow \[NFJ02\] and cool a
        /// normalised temperature. The sign is carried by the equation.
        gamma: f32 = 0.008 => real(0.0, 10.0), unit "s^-1" {
            symbol: "|γ|", eq: "[P17 Eq. 2]", source: "[P17 Table 2]; normalised after [NFJ02]",
            slider: None, meaning: "radiative cooling coefficient",
        }
        cooling_reference: f32 = 1000.0 => real(1.0, 5000.0), unit "degC" {
            symbol: "T_ref", eq: "[P17 Eq. 2]", source: "solver setting",
            slider: None, meaning: "temperature scale of the normalised cooling",
        }
        buoyancy_temperature: f32 = 0.03 => real(0.0, 1.0), unit "m s^-2 K^-1" {
            symbol: "β", eq: "[P17 Eq. 3]", source: "[FSJ01]",
            slider: None, meaning: "buoyancy per kelvin above ambient",
        }
        buoyancy_smoke: f32 = 0.05 => real(0.0, 10.0), unit "m s^-2" {
            symbol: "α_s", eq: "[P17 Eq. 3]", source: "[FSJ01]",
            slider: None, meaning: "weight of smoke, per unit smoke density",
        }
        vorticity: f32 = 0.3 => real(0.0, 10.0), unit "" {
            symbol: "ε", eq: "", source: "vorticity confinement [FSJ01]",
            slider: None, meaning: "vorticity confinement strength",
        }
        damping: f32 = 0.1 => real(0.0, 100.0), unit "s^-1" {
            symbol: "k", eq: "", source: "solver setting",
            slider: None, meaning: "velocity damping rate k in u·e^(−k·dt)",
        }
        solver: ProjectionSolver = ProjectionSolver::Jacobi => any, unit "" {
            symbol: "", eq: "", source: "Jacobi as [P17 §7.0.1]; [BHM00; S03]",
            slider: None, meaning: "pressure solver: `jacobi`, `multigrid` or `mg_pcg`",
        }
        jacobi_iterations: u32 = 40 => count(1, 10_000), unit "" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "Jacobi iterations per step",
        }
        multigrid_cycles: u32 = 4 => count(1, 100), unit "" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "multigrid V-cycles (or MG-PCG iterations) per step",
        }
        sparse: bool = true => any, unit "" {
            symbol: "", eq: "", source: "measured: docs/physics.md, \"Active tiles\"",
            slider: None, meaning: "active tiles: step only the 8³ tiles with heat, smoke or motion and their neighbours",
        }
        /// docs/physics.md "Active tiles" gives the measured cost in accuracy.
        sparse_temperature: f32 = 1.0 => real(0.0, 10.0), unit "K" {
            symbol: "", eq: "", source: "measured: docs/physics.md, \"Active tiles\"",
            slider: None, meaning: "quiet threshold of |T − T_amb| for active tiles",
        }
        sparse_smoke: f32 = 0.01 => real(0.0, 1.0), unit "" {
            symbol: "", eq: "", source: "measured: docs/physics.md, \"Active tiles\"",
            slider: None, meaning: "quiet threshold of the smoke density for active tiles",
        }
        /// α_t = (C_s Δ)²|S̄|/Pr_t (docs/physics.md, "Plume model").
        smagorinsky: f32 = 0.2 => real(0.0, 1.0), unit "" {
            symbol: "C_s", eq: "", source: "[S63; M13]",
            slider: None, meaning: "Smagorinsky constant of the sub-grid eddy diffusivity of T and S (0 = off, as in [P17 §5])",
        }
        turbulent_prandtl: f32 = 0.5 => real(0.1, 10.0), unit "" {
            symbol: "Pr_t", eq: "", source: "[M13]; docs/physics.md, \"Sub-grid plume model\"",
            slider: None, meaning: "turbulent Prandtl (and Schmidt) number of the eddy diffusivity",
        }
        /// Where α_t would need more, it is capped at eddy_substeps·h²/(6·dt)
        /// (h the scalar cell).
        eddy_substeps: u32 = 1 => count(1, 8), unit "" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "most explicit substeps of the eddy diffusion per step",
        }
        ideal_gas_buoyancy: bool = true => any, unit "" {
            symbol: "", eq: "", source: "docs/physics.md, \"Sub-grid plume model\"",
            slider: None, meaning: "ideal-gas buoyancy β·ΔT/(1 + ΔT/T_amb) = g·ΔT/T instead of the Boussinesq β·ΔT of [P17 Eq. 3]",
        }
        /// 0 turns them off (docs/physics.md "Active tiles": they change the flow
        /// slightly and did not pay in the measured scenes).
        sparse_velocity: f32 = 0.0 => real(0.0, 1.0), unit "m s^-1" {
            symbol: "", eq: "", source: "measured: docs/physics.md, \"Active tiles\"",
            slider: None, meaning: "quiet threshold of the face speed |u| for velocity tiles (with `sparse`; 0 = off)",
        }
    }
}

declare_params! {
    /// Rod (tree dynamics) parameters, [P17 §4] and \[KS16\], XPBD.
    pub struct RodParams in "rods" {
        young_modulus: f32 = 8e9 => real(1e5, 5e10), unit "Pa" {
            symbol: "E", eq: "", source: "green hardwoods 6–12 GPa [FPL10 Table 5-3a]",
            slider: None, meaning: "Young's modulus of green wood along the grain",
        }
        shear_modulus: f32 = 6e8 => real(1e4, 5e10), unit "Pa" {
            symbol: "G", eq: "", source: "G ≈ E/13 for wood [FPL10]",
            slider: None, meaning: "shear modulus",
        }
        /// The beam tests' frequency is within 2 % at 5; at 4 the 1 m cantilever
        /// no longer oscillates measurably.
        substeps: u32 = 5 => count(1, 200), unit "" {
            symbol: "", eq: "", source: "beam tests (docs/physics.md)",
            slider: None, meaning: "substeps per frame",
        }
        /// Used while the user pulls (a grab is active) or a detached piece moves
        /// (> 1 cm/s) or is within reach of another particle: falling pieces must
        /// not pass through branches, and under a pull the chord steps of a
        /// 5-substep frame diverge.
        interaction_substeps: u32 = 10 => count(1, 200), unit "" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "substeps per frame while a grab, a moving piece or a contact is active",
        }
        air_density: f32 = 1.2 => real(0.0, 10.0), unit "kg m^-3" {
            symbol: "ρ_air", eq: "", source: "air at 20 °C",
            slider: None, meaning: "air density for drag",
        }
        drag_coefficient: f32 = 1.2 => real(0.0, 5.0), unit "" {
            symbol: "C_D", eq: "", source: "cylinder in cross flow",
            slider: None, meaning: "drag coefficient of a branch in cross flow",
        }
        damping: f32 = 0.5 => real(0.0, 100.0), unit "s^-1" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "velocity damping of particles",
        }
        breaking: bool = true => any, unit "" {
            symbol: "", eq: "[P17 Eq. 15]", source: "[P17 §6]",
            slider: None, meaning: "enable breaking",
        }
        /// See `rod::stiffness::element_inertia`.
        inertia_scale: f32 = 1.0 => real(0.1, 100.0), unit "" {
            symbol: "", eq: "", source: "rigid-segment value",
            slider: None, meaning: "multiplier on each element's rotational inertia m(3r² + l²)/12",
        }
        /// [P17 Table 2] gives c_d in [0, 1] m but does not define the scale of ε; with d
        /// in metres, c_d/d is in the tens, so ε is measured in units of 1e-4 (a
        /// 2 cm branch with c_d = 1 m then breaks at 0.5 % surface strain, the
        /// order of green wood's breaking strain).
        strain_unit: f32 = 1e-4 => real(1e-7, 1.0), unit "" {
            symbol: "", eq: "[P17 Eq. 15]", source: "green wood's breaking strain, ~0.5 %",
            slider: None, meaning: "physical surface strain that counts as one unit of the strain ε compared with ε_max = c_d/d",
        }
        /// In between, the factorisation is reused (chord Newton: Jacobians
        /// frozen, constraint values fresh). With 10 substeps, refactorising once
        /// per frame let a pulled twig's whip break the trunk.
        refactor_interval: u32 = 5 => count(1, 200), unit "" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "substeps between refactorisations of the rod solver's direct solve",
        }
    }
}

declare_params! {
    /// Branch surface mesh parameters ([P17 §6.1], §7.0.2).
    pub struct MeshParams in "mesh", then cross_checks {
        /// See `mesh::target_edge_length` and `target_vertices`.
        target_edge_length: f32 = 0.0 => real(0.0, 10.0), unit "m" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "target triangle edge length (0 = derive from the tree)",
        }
        min_ring_vertices: u32 = 6 => count(3, 64), unit "" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "fewest vertices around a ring",
        }
        max_ring_vertices: u32 = 32 => count(3, 256), unit "" {
            symbol: "", eq: "", source: "solver setting",
            slider: None, meaning: "most vertices around a ring (at least min_ring_vertices)",
        }
        /// Used when `target_edge_length` is 0: the edge length is found by
        /// bisection (`mesh::edge_length_for_vertex_count`).
        target_vertices: u32 = 0 => count(0, 50_000_000), unit "" {
            symbol: "", eq: "", source: "[P17 Table 1] (NV/NP ≈ 9)",
            slider: None, meaning: "requested vertex count of the whole mesh (0 = 9 per particle)",
        }
    }
}

impl MeshParams {
    fn cross_checks(&self) -> Result<(), ParamError> {
        check_count("mesh.max_ring_vertices", self.max_ring_vertices as u64, self.min_ring_vertices as u64, 256)
    }
}

declare_params! {
    /// Global simulation settings.
    pub struct SimulationParams in "simulation" {
        dt: f32 = 0.03 => real(1e-4, 0.1), unit "s" {
            symbol: "Δt", eq: "", source: "[P17 §7]",
            slider: None, meaning: "frame time step",
        }
        duration: f32 = 60.0 => real(0.0, 1e6), unit "s" {
            symbol: "", eq: "", source: "scene setting",
            slider: None, meaning: "simulated duration of a run",
        }
        ambient_temperature: f32 = 20.0 => real(-60.0, 60.0), unit "degC" {
            symbol: "T_amb", eq: "", source: "scene setting",
            slider: None, meaning: "ambient air temperature",
        }
        gravity: f32 = 9.81 => real(0.0, 100.0), unit "m s^-2" {
            symbol: "g", eq: "", source: "standard gravity",
            slider: None, meaning: "gravitational acceleration (magnitude, pointing −Y)",
        }
        seed: u64 = 1 => any, unit "" {
            symbol: "", eq: "", source: "scene setting",
            slider: None, meaning: "seed for every random choice",
        }
    }
}

/// Every declared parameter, section by section (simulation, fire,
/// combustion, rods, mesh: the order of `docs/formats.md`).
pub const SECTIONS: [&[ParamDecl]; 5] =
    [SimulationParams::FIELDS, FluidParams::FIELDS, CombustionParams::FIELDS, RodParams::FIELDS, MeshParams::FIELDS];

/// All parameters together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Global settings.
    pub simulation: SimulationParams,
    /// Pyrolysis and heat transfer ([P17 Table 2]).
    pub combustion: CombustionParams,
    /// Fire solver.
    pub fire: FluidParams,
    /// Tree dynamics.
    pub rods: RodParams,
    /// Branch mesh.
    pub mesh: MeshParams,
}

impl Params {
    /// Validates every subsystem.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.simulation.validate()?;
        self.combustion.validate()?;
        self.fire.validate()?;
        self.rods.validate()?;
        self.mesh.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        Params::default().validate().unwrap();
    }

    #[test]
    fn nan_is_rejected_with_field_name() {
        let mut p = Params::default();
        p.combustion.c_min = f32::NAN;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "combustion.c_min");
        assert!(e.to_string().contains("finite"));
    }

    #[test]
    fn infinity_and_out_of_range_are_rejected() {
        let mut p = Params::default();
        p.fire.alpha = f32::INFINITY;
        assert_eq!(p.validate().unwrap_err().field, "fire.alpha");
        let mut p = Params::default();
        p.combustion.kappa = 0.2;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "combustion.kappa");
        assert!(e.reason.contains("[0.5, 1]"), "{e}");
        let mut p = Params::default();
        p.fire.jacobi_iterations = 0;
        assert_eq!(p.validate().unwrap_err().field, "fire.jacobi_iterations");
        let mut p = Params::default();
        p.simulation.dt = 1.0;
        assert_eq!(p.validate().unwrap_err().field, "simulation.dt");
    }

    /// Regression: `dt = 0.1`, the documented maximum, was refused because
    /// 0.1_f32 widened to f64 is 0.10000000149 > 0.1.
    #[test]
    fn f32_range_ends_are_inclusive() {
        let mut p = Params::default();
        p.simulation.dt = 0.1;
        p.combustion.a = 1.0e-7;
        p.combustion.delta_m = 0.01e-3;
        p.validate().unwrap();
        p.simulation.dt = 0.1001;
        let e = p.validate().unwrap_err();
        assert_eq!(e.value, "0.1001", "{e}");
    }

    #[test]
    fn t1_must_exceed_t0() {
        let p = CombustionParams { t1: 100.0, ..Default::default() };
        assert_eq!(p.validate().unwrap_err().field, "combustion.t1");
    }

    #[test]
    fn serde_round_trip_and_unknown_fields() {
        let p = Params::default();
        let s = serde_json::to_string(&p).unwrap();
        let q: Params = serde_json::from_str(&s).unwrap();
        assert_eq!(p, q);
        let bad = r#"{"combustion": {"kapa": 0.7}}"#;
        let e = serde_json::from_str::<Params>(bad).unwrap_err().to_string();
        assert!(e.contains("kapa"), "{e}");
    }

    #[test]
    fn old_names_still_load() {
        let p: Params = serde_json::from_str(r#"{"combustion": {"c_d": 0.5, "w": 1e-3}}"#).unwrap();
        assert_eq!(p.combustion.breaking_coefficient, 0.5);
        assert_eq!(p.combustion.evaporation_rate, 1e-3);
        assert_eq!(CombustionParams::canonical_key("c_d"), "breaking_coefficient");
        assert_eq!(CombustionParams::canonical_key("kappa"), "kappa");
    }

    #[test]
    fn declarations_match_the_fields() {
        for (fields, table) in SECTIONS.iter().zip([
            toml::Table::try_from(SimulationParams::default()).unwrap(),
            toml::Table::try_from(FluidParams::default()).unwrap(),
            toml::Table::try_from(CombustionParams::default()).unwrap(),
            toml::Table::try_from(RodParams::default()).unwrap(),
            toml::Table::try_from(MeshParams::default()).unwrap(),
        ]) {
            let names: Vec<&str> = fields.iter().map(|d| d.name).collect();
            let keys: Vec<&str> = table.keys().map(|k| k.as_str()).collect();
            assert_eq!(names.len(), keys.len());
            for k in keys {
                assert!(names.contains(&k), "{k} has no declaration");
            }
        }
    }

    #[test]
    fn get_and_set_by_name() {
        let mut p = CombustionParams::default();
        assert_eq!(p.get("kappa"), Some(0.6f32 as f64));
        assert!(p.set("kappa", 0.7));
        assert_eq!(p.kappa, 0.7);
        assert!(!p.set("naive", 1.0));
        assert_eq!(p.get("nope"), None);
        // Every declared range end passes validate() and a step beyond fails.
        for d in CombustionParams::FIELDS.iter().filter(|d| d.kind == Kind::Real) {
            let (lo, hi) = d.range.unwrap();
            let mut q = CombustionParams::default();
            for v in [lo, hi] {
                q.set(d.name, v);
                if d.name == "t0" || d.name == "t1" {
                    continue;
                }
                assert!(q.validate().is_ok(), "{} = {v} refused", d.path());
            }
            q.set(d.name, hi * 1.01 + 1e-9);
            assert_eq!(q.validate().unwrap_err().field, d.path());
        }
    }
}
