//! Flame blow-off: a fast air stream strips the flame off the wood.
//!
//! A diffusion flame anchored on a burning surface survives only while the
//! gas-phase reaction keeps up with the flow that carries heat and fuel
//! away: its Damköhler number (flow time / chemical time) falls as the air
//! speed rises, and below a critical value the flame detaches and goes out
//! (Fernandez-Pello & Hirano, "Controlling mechanisms of flame spread",
//! *Combust. Sci. Technol.* 32, 1983; Quintiere, *Fundamentals of Fire
//! Phenomena*, 2006, ch. 8–9, opposed/forward-flow extinction). Small flames
//! on thin fuels (a candle, a match, a twig) blow off at air speeds of a few
//! to about 10–15 m/s; a 1–3 m/s fire plume does not blow them off.
//!
//! We model this as a factor on the sub-grid flame of each element: 1 up to
//! half the blow-off speed, falling linearly to 0 at the blow-off speed. The
//! factor scales both the flame the element feels (its sub-grid flame
//! feedback, `heat_transfer::felt_air_temperature`) and the fraction of its
//! volatiles that burn in the gas phase (its heat to the air); the wood keeps
//! pyrolysing and cools toward the grid air by [P17 Eq. 12].
// Departure from [P17]: the paper has no blow-off; its gust (Fig. 11 right)
// cools the flames through the grid alone. Our sub-grid flame feedback
// (`CombustionParams::flame_temperature`) keeps a flaming element at flame
// temperature whatever the grid air does, so without this factor a gust
// only fans the fire.

#[cfg(test)]
/// Fraction of an element's flame that survives a local air speed `speed`
/// (m/s) for the blow-off speed `u_blow_off` (m/s): 1 at or below
/// `u_blow_off / 2`, linear to 0 at `u_blow_off`, 0 above. A non-positive
/// or non-finite `u_blow_off` disables blow-off (always 1); a non-finite
/// speed counts as still air.
#[inline]
pub fn blow_off_factor(speed: f32, u_blow_off: f32) -> f32 {
    BlowOff::new(u_blow_off).factor(speed)
}

/// [`blow_off_factor`] with the blow-off speed checked once, for a loop
/// over many elements (same results bit for bit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlowOff {
    /// The blow-off speed, m/s; None when blow-off is disabled.
    u: Option<f32>,
}

impl BlowOff {
    /// Blow-off at `u_blow_off` m/s (disabled when non-positive or non-finite).
    #[inline]
    pub fn new(u_blow_off: f32) -> Self {
        let off = u_blow_off.is_nan() || u_blow_off <= 0.0 || u_blow_off.is_infinite();
        BlowOff { u: (!off).then_some(u_blow_off) }
    }

    /// Surviving fraction of the flame at air speed `speed`, m/s.
    #[inline]
    pub fn factor(self, speed: f32) -> f32 {
        match self.u {
            Some(u) if speed.is_finite() => {
                let onset = 0.5 * u;
                ((u - speed) / (u - onset)).clamp(0.0, 1.0)
            }
            _ => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plume_speeds_keep_the_flame_and_a_gust_blows_it_off() {
        let u = 10.0;
        for s in [0.0, 1.0, 3.0, 5.0] {
            assert_eq!(blow_off_factor(s, u), 1.0, "{s} m/s");
        }
        assert!((blow_off_factor(7.5, u) - 0.5).abs() < 1e-6);
        assert_eq!(blow_off_factor(10.0, u), 0.0);
        assert_eq!(blow_off_factor(30.0, u), 0.0);
        // Monotone in speed.
        let f: Vec<f32> = (0..200).map(|i| blow_off_factor(i as f32 * 0.1, u)).collect();
        assert!(f.windows(2).all(|w| w[1] <= w[0]));
    }

    #[test]
    fn disabled_or_bad_input_keeps_the_flame() {
        assert_eq!(blow_off_factor(50.0, 0.0), 1.0);
        assert_eq!(blow_off_factor(50.0, f32::INFINITY), 1.0);
        assert_eq!(blow_off_factor(f32::NAN, 10.0), 1.0);
        assert_eq!(blow_off_factor(50.0, f32::NAN), 1.0);
    }
}
