//! Moisture: its effect on heat transfer and its evaporation, [P17 §6.1.4], Eq. 9–10.

/// Heat-transfer coefficient of moist wood [P17 Eq. 9]: b = (1 − W)·b_dry + W·b_wet.
///
/// - `w`: moisture W as a fraction in [0, 1]
/// - `b_dry`, `b_wet`: coefficients of dry and wet wood, s⁻¹
#[inline]
pub fn heat_transfer_coefficient(w: f32, b_dry: f32, b_wet: f32) -> f32 {
    (1.0 - w) * b_dry + w * b_wet
}

/// Evaporation rate [P17 Eq. 10]: dW/dt = −w_e·(T_s − T_amb)⁺.
///
/// - `w_e`: evaporation rate w, s⁻¹ °C⁻¹
/// - `t_s`: surface temperature, °C
/// - `t_amb`: ambient temperature, °C
///
/// Returns dW/dt in s⁻¹ (≤ 0).
// Departure from [P17]: Eq. 10 reads dW/dt = −w·T_s with T_s in °C, which would
// dry a branch at room temperature within seconds; we drive evaporation by the
// excess over ambient, so wood at ambient keeps its moisture.
#[inline]
pub fn evaporation_rate(w_e: f32, t_s: f32, t_amb: f32) -> f32 {
    -w_e * (t_s - t_amb).max(0.0)
}

/// Boiling point of the water in the wood, °C.
pub const BOILING_POINT: f32 = 100.0;

/// Surface temperature with the evaporative plateau: while moisture is left
/// (W > 0) the heat goes into boiling it off and the bark stays at 100 °C.
// Departure from [P17]: Eq. 9–10 let a soaked branch heat past its ignition
// temperature while still wet, drying at a rate that does not depend on how
// much water is left, so W = 0.8 wood lit for a few seconds burns like dry
// wood. Holding T_s at the boiling point until W = 0 makes drying take time
// in proportion to the water, as it does in real wood.
#[inline]
pub fn evaporative_plateau(t_s: f32, w: f32) -> f32 {
    if w > 0.0 {
        t_s.min(BOILING_POINT)
    } else {
        t_s
    }
}

/// One forward-Euler step of W, clamped so W never goes negative.
#[inline]
pub fn step_moisture(w: f32, dw_dt: f32, dt: f32) -> f32 {
    (w + dw_dt * dt).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn b_interpolates_between_dry_and_wet() {
        assert_eq!(heat_transfer_coefficient(0.0, 0.1, 0.01), 0.1);
        assert_eq!(heat_transfer_coefficient(1.0, 0.1, 0.01), 0.01);
        assert!((heat_transfer_coefficient(0.5, 0.1, 0.01) - 0.055).abs() < 1e-7);
    }

    #[test]
    fn wet_wood_stays_at_boiling_point() {
        assert_eq!(evaporative_plateau(400.0, 0.3), 100.0);
        assert_eq!(evaporative_plateau(60.0, 0.3), 60.0);
        assert_eq!(evaporative_plateau(400.0, 0.0), 400.0);
    }

    #[test]
    fn moisture_never_negative_and_stays_at_ambient() {
        assert_eq!(evaporation_rate(0.3e-3, 20.0, 20.0), 0.0);
        assert!(evaporation_rate(0.3e-3, 500.0, 20.0) < 0.0);
        let mut w = 0.1;
        for _ in 0..10_000 {
            w = step_moisture(w, evaporation_rate(0.3e-3, 800.0, 20.0), 0.03);
            assert!(w >= 0.0);
        }
        assert_eq!(w, 0.0);
    }
}
