//! The ember glow parameter of [P17] §7.0.3: "set to 1 when the surface
//! temperature reaches a threshold; it decays separately from the temperature
//! to retain more control of the visualization". Kept per branch-mesh vertex
//! in the renderer (the simulation does not need it).

/// Glow settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlowParams {
    /// Surface temperature at which the glow is set to 1, °C (wood glows visibly above ~550 °C).
    pub threshold: f32,
    /// Width of the ramp below the threshold where the glow rises smoothly, °C.
    pub ramp: f32,
    /// e-folding time of the decay once the surface is below the threshold, s.
    pub decay_time: f32,
}

impl Default for GlowParams {
    fn default() -> Self {
        // Hand-tuned: a 4 s decay lets embers smoulder visibly after the flames move on,
        // as in [P17] Fig. 1, without a charred branch glowing for the rest of the run.
        GlowParams { threshold: 450.0, ramp: 150.0, decay_time: 4.0 }
    }
}

/// Glow target of a surface at `t_s` °C: 0 below `threshold − ramp`, 1 at and above `threshold`.
pub fn glow_target(t_s: f32, p: &GlowParams) -> f32 {
    let x = ((t_s - (p.threshold - p.ramp)) / p.ramp.max(1e-3)).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// One step of the glow [P17] §7.0.3: rises at once to the target, decays
/// exponentially with `decay_time` when the target is lower.
pub fn step_glow(glow: f32, t_s: f32, dt: f32, p: &GlowParams) -> f32 {
    let target = glow_target(t_s, p);
    let decayed = glow * (-dt.max(0.0) / p.decay_time.max(1e-3)).exp();
    let g = target.max(decayed);
    if g.is_finite() {
        g.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glow_sets_at_threshold_and_outlasts_temperature() {
        let p = GlowParams::default();
        let mut g = step_glow(0.0, p.threshold + 10.0, 0.03, &p);
        assert_eq!(g, 1.0);
        // The wood cools to ambient at once; the glow decays over decay_time instead.
        for _ in 0..(1.0 / 0.03) as usize {
            g = step_glow(g, 20.0, 0.03, &p);
        }
        let expect = (-1.0f32 / p.decay_time).exp();
        assert!((g - expect).abs() < 0.02, "after 1 s glow {g}, expected {expect}");
        assert_eq!(step_glow(0.0, 20.0, 0.03, &p), 0.0);
    }
}
