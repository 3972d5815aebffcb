//! The pyrolysing front and char layer of [P17 §6.1], Eq. 4–8.
//!
//! Each surface element carries a slab of virgin wood of area A0 and depth H0
//! (to the branch axis). Pyrolysis eats it from the bark inward; what is left
//! is a triangle-shaped wedge of height H, covered by a char layer of
//! thickness H_c that insulates it.

/// Pyrolysing-front height [P17 Eq. 4]: H = √(2·M·H0 / (ρ·A0)).
///
/// - `m`: remaining virgin wood mass M, kg
/// - `h0`: initial depth H0 to the branch axis, m
/// - `rho`: wood density ρ, kg m⁻³
/// - `a0`: initial element area A0, m²
///
/// Returns H in m, written as H = H0·√(M/M0) with M0 = A0·H0·ρ/2 (the same
/// expression) so that unburnt wood (M = M0) gives exactly H = H0: no rounding
/// noise reaches the char layer (Eq. 5) or the pyrolysis-depth metrics.
#[inline]
pub fn front_height(m: f32, h0: f32, rho: f32, a0: f32) -> f32 {
    let m0 = a0 * h0 * rho * 0.5;
    if m0.is_nan() || m0 <= 0.0 {
        return 0.0;
    }
    h0 * (m.max(0.0) / m0).min(1.0).sqrt()
}

/// Char-layer thickness [P17 Eq. 5]: H_c = κ·(H0 − H).
///
/// - `kappa`: char contraction factor κ (the char layer is thinner than the wood it replaced)
/// - `h0`, `h`: initial and current front height, m
#[inline]
pub fn char_thickness(kappa: f32, h0: f32, h: f32) -> f32 {
    kappa * (h0 - h).max(0.0)
}

/// Insulation factor of the char layer [P17 Eq. 6]: c = c_min + (1 − c_min)·e^(−c_r·H_c).
///
/// - `c_min`: the limit under a thick char layer (unitless)
/// - `c_r`: insulation rate, m⁻¹
/// - `h_c`: char thickness, m
#[inline]
pub fn insulation(c_min: f32, c_r: f32, h_c: f32) -> f32 {
    c_min + (1.0 - c_min) * (-c_r * h_c).exp()
}

/// Smoothstep S(x) = 3x² − 2x³ on [0, 1], used by [P17 Eq. 8].
#[inline]
pub fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Reaction rate k(T) [P17 Eq. 8]: 0 below T0, Δm above T1, smoothstep between.
///
/// - `t`: surface temperature, °C
/// - `t0`, `t1`: onset and full-rate temperatures, °C
/// - `delta_m`: Δm, kg m⁻² s⁻¹
///
/// Returns k in kg m⁻² s⁻¹.
#[inline]
pub fn reaction_rate(t: f32, t0: f32, t1: f32, delta_m: f32) -> f32 {
    if t < t0 {
        0.0
    } else if t > t1 {
        delta_m
    } else {
        delta_m * smoothstep((t - t0) / (t1 - t0))
    }
}

/// Mass-loss rate [P17 Eq. 7]: dM/dt = −k·c·A.
///
/// - `k`: reaction rate, kg m⁻² s⁻¹
/// - `c`: insulation factor (1 for leaves and the naive model)
/// - `area`: current burning area A = A0·H/H0, m²
///
/// Returns dM/dt in kg s⁻¹ (≤ 0).
#[inline]
pub fn mass_loss_rate(k: f32, c: f32, area: f32) -> f32 {
    -k * c * area
}

/// Current burning area A = A0·H/H0 ([P17 §6.1.2]: the surface of the front
/// shrinks with its height), m².
#[inline]
pub fn front_area(a0: f32, h: f32, h0: f32) -> f32 {
    if h0.is_nan() || h0 <= 0.0 {
        // No wood behind the element (a lateral triangle whose depth to the axis
        // is ≤ 0 at a sharp fork): nothing recedes.
        return a0;
    }
    a0 * (h / h0).clamp(0.0, 1.0)
}

/// Mass-loss rate of the naive model of [P17 §8.1.2]: no char insulation and
/// mass loss proportional to the element's total mass, dM/dt = −k·M·2/(ρ·H_ref).
///
/// The paper gives no formula; we make the rate constant λ = 2k/(ρ·H_ref)
/// independent of the element's geometry, so thick and thin branches lose
/// mass at the same relative rate, which is the property §8.1.2 describes.
/// `h_ref` = [`NAIVE_REFERENCE_DEPTH`] makes a 1 cm deep element start at the
/// same rate as in the full model.
#[inline]
pub fn naive_mass_loss_rate(k: f32, m: f32, rho: f32, h_ref: f32) -> f32 {
    -k * m.max(0.0) * 2.0 / (rho * h_ref)
}

/// Reference depth of the naive model, m (see [`naive_mass_loss_rate`]).
pub const NAIVE_REFERENCE_DEPTH: f32 = 0.01;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_height_is_h0_at_initial_mass() {
        let (a0, h0, rho) = (1e-4f32, 0.02f32, 800.0f32);
        let m0 = a0 * h0 * rho / 2.0;
        assert!((front_height(m0, h0, rho, a0) - h0).abs() < 1e-7);
        // Exactly H0 on unburnt wood, whatever the element (no rounding noise).
        for (a0, h0) in [(1e-4f32, 0.01f32), (3.7e-5, 2.9e-3), (2.2e-3, 0.046), (7.1e-6, 1.3e-4)] {
            for rho in [450.0f32, 600.0, 800.0] {
                let m0 = a0 * h0 * rho / 2.0;
                assert_eq!(front_height(m0, h0, rho, a0), h0, "a0 {a0} h0 {h0} rho {rho}");
            }
        }
        assert_eq!(front_height(0.0, h0, rho, a0), 0.0);
        assert!(front_height(m0 / 4.0, h0, rho, a0) < h0);
        assert!((front_height(m0 / 4.0, h0, rho, a0) - h0 / 2.0).abs() < 1e-7);
    }

    #[test]
    fn area_shrinks_with_front() {
        assert_eq!(front_area(2.0, 1.0, 1.0), 2.0);
        assert_eq!(front_area(2.0, 0.5, 1.0), 1.0);
        assert_eq!(front_area(2.0, 0.0, 1.0), 0.0);
    }

    #[test]
    fn char_grows_as_front_recedes() {
        assert_eq!(char_thickness(0.6, 0.02, 0.02), 0.0);
        assert!((char_thickness(0.6, 0.02, 0.01) - 0.006).abs() < 1e-9);
    }

    #[test]
    fn insulation_falls_from_one_toward_c_min() {
        assert_eq!(insulation(0.25, 50.0, 0.0), 1.0);
        let mut prev = 1.0;
        for i in 1..100 {
            let c = insulation(0.25, 50.0, i as f32 * 0.002);
            assert!(c < prev && c > 0.25);
            prev = c;
        }
        assert!((insulation(0.25, 50.0, 10.0) - 0.25).abs() < 1e-6);
    }

    #[test]
    fn reaction_rate_is_zero_below_t0_and_delta_m_above_t1() {
        let dm = 0.25e-3;
        assert_eq!(reaction_rate(20.0, 150.0, 450.0, dm), 0.0);
        assert_eq!(reaction_rate(149.9, 150.0, 450.0, dm), 0.0);
        assert_eq!(reaction_rate(451.0, 150.0, 450.0, dm), dm);
        assert!((reaction_rate(300.0, 150.0, 450.0, dm) - dm / 2.0).abs() < 1e-9);
        let mut prev = 0.0;
        for t in 150..=450 {
            let k = reaction_rate(t as f32, 150.0, 450.0, dm);
            assert!(k >= prev);
            prev = k;
        }
    }

    #[test]
    fn mass_loss_is_negative_and_proportional() {
        assert_eq!(mass_loss_rate(0.0, 1.0, 1.0), 0.0);
        assert!((mass_loss_rate(1e-3, 0.5, 2.0) + 1e-3).abs() < 1e-9);
    }

    #[test]
    fn naive_relative_rate_is_independent_of_size() {
        let rate = |m: f32| naive_mass_loss_rate(1e-3, m, 800.0, NAIVE_REFERENCE_DEPTH) / m;
        assert!((rate(1.0) - rate(1e-3)).abs() < 1e-6 * rate(1.0).abs());
    }
}
