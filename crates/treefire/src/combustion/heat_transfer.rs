//! Heat transfer between bark and air [P17 §6.2.1], Eq. 12.

/// Surface-temperature rate [P17 Eq. 12]: ∂T_s/∂t = a·∇²T_s + b·(T_a − T_s).
///
/// - `a`: tangential diffusion coefficient of wood, m² s⁻¹
/// - `laplacian`: ∇²T_s from the branch mesh's graph Laplacian, °C m⁻²
/// - `b`: heat-transfer coefficient (Eq. 9), s⁻¹
/// - `t_air`: air temperature sampled at the element, °C
/// - `t_s`: surface temperature, °C
///
/// Returns ∂T_s/∂t in °C s⁻¹.
#[inline]
pub fn surface_temperature_rate(a: f32, laplacian: f32, b: f32, t_air: f32, t_s: f32) -> f32 {
    a * laplacian + b * (t_air - t_s)
}

/// The air temperature a surface element feels: the grid's T_a, raised
/// toward the temperature of its own flame by its flaming fraction
/// (sub-grid flame feedback, see `CombustionParams::flame_temperature`).
#[inline]
pub fn felt_air_temperature(t_grid: f32, flaming: f32, t_flame: f32) -> f32 {
    t_grid + flaming * (t_flame - t_grid).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilibrium_has_zero_rate_and_newton_cooling_relaxes() {
        assert_eq!(surface_temperature_rate(1e-8, 0.0, 0.1, 300.0, 300.0), 0.0);
        assert!(surface_temperature_rate(1e-8, 0.0, 0.1, 800.0, 20.0) > 0.0);
        assert!(surface_temperature_rate(1e-8, 0.0, 0.1, 20.0, 800.0) < 0.0);
        // Diffusion alone moves heat toward a colder neighbourhood (negative Laplacian).
        assert!(surface_temperature_rate(1e-8, -1e6, 0.1, 20.0, 20.0) < 0.0);
    }

    #[test]
    fn own_flame_only_heats() {
        assert_eq!(felt_air_temperature(300.0, 0.0, 800.0), 300.0);
        assert_eq!(felt_air_temperature(300.0, 1.0, 800.0), 800.0);
        assert_eq!(felt_air_temperature(1000.0, 1.0, 800.0), 1000.0);
    }
}
