//! The ember glow of [P17 §7.0.3]: a value "set … when the surface temperature
//! reaches a threshold; it decays separately from the temperature to retain
//! more control of the visualization". Kept per branch-mesh vertex in the
//! renderer (the simulation does not need it).
//!
//! Departure from \[P17\] (a 0…1 glow set to 1 at a threshold): the glow here is
//! an *ember temperature*, °C: it follows the surface temperature up at once
//! and, when the surface cools, decays exponentially towards ambient with its
//! own time. The mesh shader radiates the hotter of the two through the
//! blackbody LUT, so an ember's brightness and colour follow Planck's law
//! instead of a painted ramp, and a surface that never got hot never glows.

/// Glow settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlowParams {
    /// e-folding time of the ember temperature's excess over ambient once the surface is cooler, s.
    pub decay_time: f32,
}

impl Default for GlowParams {
    fn default() -> Self {
        // Hand-tuned stand-in for char oxidation, which the combustion model does not
        // simulate and which keeps real embers at 600–900 °C for minutes: with 30 s an
        // ember that burnt at 850 °C stays visibly red (> ~750 °C) for ~4 s after its
        // flame moves on and fades out within ~10 s, as in [P17 Fig. 1].
        GlowParams { decay_time: 30.0 }
    }
}

/// One step of the ember temperature: `max(t_s, ambient + (ember − ambient)·e^(−dt/decay_time))`.
/// Non-finite input gives `ambient`.
pub fn step_glow(ember: f32, t_s: f32, ambient: f32, dt: f32, p: &GlowParams) -> f32 {
    let decayed = ambient + (ember - ambient) * (-dt.max(0.0) / p.decay_time.max(1e-3)).exp();
    let e = decayed.max(t_s);
    if e.is_finite() {
        e
    } else {
        ambient
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glow_follows_heat_up_and_outlasts_cooling() {
        let p = GlowParams::default();
        let mut e = step_glow(20.0, 850.0, 20.0, 0.03, &p);
        assert_eq!(e, 850.0);
        // The wood cools to ambient at once; the ember decays over decay_time instead.
        for _ in 0..(1.0 / 0.03) as usize {
            e = step_glow(e, 20.0, 20.0, 0.03, &p);
        }
        let expect = 20.0 + 830.0 * (-1.0f32 / p.decay_time).exp();
        assert!((e - expect).abs() < 1.0, "after 1 s ember {e} °C, expected {expect}");
        assert_eq!(step_glow(20.0, 20.0, 20.0, 0.03, &p), 20.0);
        assert_eq!(step_glow(f32::NAN, f32::NAN, 20.0, 0.03, &p), 20.0);
    }
}
