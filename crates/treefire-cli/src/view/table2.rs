//! The nine user parameters of [P17 Table 2] as the viewer's sliders, with
//! the ranges `CombustionParams::validate` accepts, and how a change reaches
//! every tree of the running world.

use treefire::params::{reference::pretty_unit, CombustionParams, ParamDecl, Slider};
use treefire::world::World;

/// One slider: a declared parameter with a slider (`params::ParamDecl::slider`).
pub struct ParamSpec {
    /// The parameter's declaration.
    pub decl: &'static ParamDecl,
    /// Its unit as shown.
    pub unit: String,
    /// Range, as f32.
    pub lo: f32,
    /// Range, as f32.
    pub hi: f32,
    /// Logarithmic slider.
    pub log: bool,
}

impl ParamSpec {
    /// Symbol as in \[P17\].
    pub fn symbol(&self) -> &'static str {
        self.decl.symbol
    }

    /// What it does and where it enters, for the tooltip.
    pub fn meaning(&self) -> String {
        format!("{} {}", self.decl.meaning, self.decl.equation)
    }

    /// The current value.
    pub fn get(&self, p: &CombustionParams) -> f32 {
        p.get(self.decl.name).unwrap_or(0.0) as f32
    }

    /// Sets the value.
    pub fn set(&self, p: &mut CombustionParams, v: f32) {
        p.set(self.decl.name, v as f64);
    }
}

/// κ, c_min, c_r, Δm, W, b_dry, S_M, a, c_d ([P17 Table 2]): the combustion
/// parameters declared with a slider, over their declared ranges.
pub fn table2() -> Vec<ParamSpec> {
    CombustionParams::FIELDS
        .iter()
        .filter(|d| d.slider != Slider::None)
        .map(|d| {
            let (lo, hi) = d.range.unwrap_or((0.0, 1.0));
            ParamSpec { decl: d, unit: pretty_unit(d.unit), lo: lo as f32, hi: hi as f32, log: d.slider == Slider::Log }
        })
        .collect()
}

/// Copies the nine Table 2 values of `p` into every tree of `world`, now.
/// W is a state as well as a parameter: the water each surface element and
/// leaf still holds is scaled by W_new / W_old (set to W_new where W_old was 0).
pub fn apply(world: &mut World, p: &CombustionParams) {
    for tree in &mut world.trees {
        let old_w = tree.params.moisture;
        for spec in &table2() {
            spec.set(&mut tree.params, spec.get(p));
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
        let sliders = table2();
        let symbols: Vec<&str> = sliders.iter().map(|s| s.symbol()).collect();
        assert_eq!(symbols, ["κ", "c_min", "c_r", "Δm", "W", "b_dry", "S_M", "a", "c_d"]);
        for s in &sliders {
            let mut p = CombustionParams::default();
            s.set(&mut p, s.lo);
            assert!(p.validate().is_ok(), "{} = {} refused", s.symbol(), s.lo);
            s.set(&mut p, s.hi);
            assert!(p.validate().is_ok(), "{} = {} refused", s.symbol(), s.hi);
            s.set(&mut p, s.hi * 1.01 + 1e-9);
            assert!(p.validate().is_err(), "{} above its slider range accepted", s.symbol());
            let d = s.get(&CombustionParams::default());
            assert!((s.lo..=s.hi).contains(&d), "{} default {d} outside its slider", s.symbol());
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
