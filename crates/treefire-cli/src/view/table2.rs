//! The nine user parameters of [P17] Table 2 as the viewer's sliders, with
//! the ranges `CombustionParams::validate` accepts, and how a change reaches
//! every tree of the running world.

use treefire::params::CombustionParams;
use treefire::world::World;

/// One slider.
pub struct ParamSpec {
    /// Symbol as in [P17].
    pub symbol: &'static str,
    /// What it does, for the tooltip.
    pub meaning: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Range.
    pub lo: f32,
    /// Range.
    pub hi: f32,
    /// Logarithmic slider.
    pub log: bool,
    /// Read.
    pub get: fn(&CombustionParams) -> f32,
    /// Write.
    pub set: fn(&mut CombustionParams, f32),
}

/// κ, c_min, c_r, Δm, W, b_dry, S_M, a, c_d ([P17] Table 2; ranges of `params.rs`).
pub const TABLE2: [ParamSpec; 9] = [
    ParamSpec {
        symbol: "κ",
        meaning: "char contraction (Eq. 5)",
        unit: "",
        lo: 0.5,
        hi: 1.0,
        log: false,
        get: |p| p.kappa,
        set: |p, v| p.kappa = v,
    },
    ParamSpec {
        symbol: "c_min",
        meaning: "minimum insulation under thick char (Eq. 6)",
        unit: "",
        lo: 0.0,
        hi: 1.0,
        log: false,
        get: |p| p.c_min,
        set: |p, v| p.c_min = v,
    },
    ParamSpec {
        symbol: "c_r",
        meaning: "char insulation rate (Eq. 6)",
        unit: "1/m",
        lo: 50.0,
        hi: 250.0,
        log: false,
        get: |p| p.c_r,
        set: |p, v| p.c_r = v,
    },
    ParamSpec {
        symbol: "Δm",
        meaning: "mass-loss rate of a pyrolysing surface (Eq. 8)",
        unit: "kg/m²s",
        // The f32 nearest 0.01e-3 lies below validate()'s f64 bound; start just above it.
        lo: 0.0101e-3,
        hi: 10e-3,
        log: true,
        get: |p| p.delta_m,
        set: |p, v| p.delta_m = v,
    },
    ParamSpec {
        symbol: "W",
        meaning: "moisture (Eq. 9–10); live: scales the water left in every element",
        unit: "",
        lo: 0.0,
        hi: 1.0,
        log: false,
        get: |p| p.moisture,
        set: |p, v| p.moisture = v,
    },
    ParamSpec {
        symbol: "b_dry",
        meaning: "heat transfer of dry wood (Eq. 9, 12)",
        unit: "1/s",
        lo: 0.0301, // f32 0.03 lies below validate()'s f64 bound
        hi: 1.0,
        log: true,
        get: |p| p.b_dry,
        set: |p, v| p.b_dry = v,
    },
    ParamSpec {
        symbol: "S_M",
        meaning: "smoke per kg of pyrolysed wood (Eq. 11)",
        unit: "1/kg",
        lo: 0.0,
        hi: 400.0,
        log: false,
        get: |p| p.s_m,
        set: |p, v| p.s_m = v,
    },
    ParamSpec {
        symbol: "a",
        meaning: "heat diffusion along the bark (Eq. 12)",
        unit: "m²/s",
        lo: 0.101e-7, // f32 0.1e-7 lies below validate()'s f64 bound
        hi: 0.999e-7, // f32 1e-7 lies above the bound
        log: true,
        get: |p| p.a,
        set: |p, v| p.a = v,
    },
    ParamSpec {
        symbol: "c_d",
        meaning: "breaking strain coefficient (Eq. 15)",
        unit: "m",
        lo: 0.0,
        hi: 1.0,
        log: false,
        get: |p| p.c_d,
        set: |p, v| p.c_d = v,
    },
];

/// Copies the nine Table 2 values of `p` into every tree of `world`, now.
/// W is a state as well as a parameter: the water each surface element and
/// leaf still holds is scaled by W_new / W_old (set to W_new where W_old was 0).
pub fn apply(world: &mut World, p: &CombustionParams) {
    for tree in &mut world.trees {
        let old_w = tree.params.moisture;
        for spec in &TABLE2 {
            (spec.set)(&mut tree.params, (spec.get)(p));
        }
        if old_w != p.moisture {
            rescale(&mut tree.surface.w, old_w, p.moisture);
            rescale(&mut tree.leaves.w, old_w, p.moisture);
        }
    }
}

fn rescale(w: &mut [f32], old: f32, new: f32) {
    for x in w {
        *x = if old > 0.0 { (*x * new / old).clamp(0.0, 1.0) } else { new };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slider_ranges_are_the_validated_ranges() {
        for s in &TABLE2 {
            let mut p = CombustionParams::default();
            (s.set)(&mut p, s.lo);
            assert!(p.validate().is_ok(), "{} = {} refused", s.symbol, s.lo);
            (s.set)(&mut p, s.hi);
            assert!(p.validate().is_ok(), "{} = {} refused", s.symbol, s.hi);
            (s.set)(&mut p, s.hi * 1.01 + 1e-9);
            assert!(p.validate().is_err(), "{} above its slider range accepted", s.symbol);
            let d = (s.get)(&CombustionParams::default());
            assert!((s.lo..=s.hi).contains(&d), "{} default {d} outside its slider", s.symbol);
        }
    }

    #[test]
    fn moisture_rescales_what_is_left() {
        let mut w = vec![0.1, 0.0, 0.05];
        rescale(&mut w, 0.1, 0.2);
        for (a, b) in w.iter().zip([0.2, 0.0, 0.1]) {
            assert!((a - b).abs() < 1e-6, "{w:?}");
        }
    }
}
