//! Blackbody transfer function of the fire ([NFJ02 §5]):
//! Planck's law → CIE XYZ (integrated over the visible spectrum) → von Kries
//! chromatic adaptation to the white of the hottest flame → linear sRGB.
//! Precomputed once into a 1D lookup table indexed by temperature in °C.

use glam::{Mat3, Vec3};

/// Planck constant h, J s.
const PLANCK_H: f64 = 6.626_070_15e-34;
/// Speed of light c, m s⁻¹.
const LIGHT_C: f64 = 2.997_924_58e8;
/// Boltzmann constant k, J K⁻¹.
const BOLTZMANN_K: f64 = 1.380_649e-23;
/// 0 °C in kelvin.
const KELVIN: f64 = 273.15;

/// Entries of the lookup table.
pub const LUT_SIZE: usize = 256;
/// Temperature of the last entry, °C (the first is 0 °C).
pub const LUT_MAX_C: f32 = 2000.0;
/// Temperature whose colour maps to display white (the von Kries adaptation), °C.
// Departure from [NFJ02] (who adapt to the hottest visible fire,
// here ~1200 °C): adapting to 2200 °C keeps 900–1200 °C flames orange to yellow
// on an sRGB display instead of pale tan; the hottest cores still reach
// yellow-white through the tonemap's saturation.
pub const WHITE_C: f32 = 2200.0;
/// Reference flame temperature, °C: a blackbody at it has [`REFERENCE_RADIANCE`].
/// Wood-fire soot radiates at roughly 1000–1200 °C.
pub const REFERENCE_C: f32 = 1150.0;
/// Luminance of a blackbody at [`REFERENCE_C`] in the renderer's linear scene
/// units (the sunlit bark is ~0.3). The luminance at any other temperature
/// follows Planck's law exactly ([NFJ02 §5]): relative to 1150 °C it
/// is 0.54 at 1100 °C, 0.027 at 900 °C, 4e-4 at 700 °C and 1e-6 at 500 °C, so
/// hot gas below ~650 °C is invisible beside the flame, as in a photograph.
// Exposure choice (not physics): the camera is exposed for the flame, as a
// photograph of a fire at dusk would be, for the flame's orange tongues rather
// than its core: a thick 1150 °C flame is 16× display white before the
// tonemap, so its core saturates to yellow-white, 950–1050 °C stays orange
// (0.8–2.2), 850–900 °C a dim red-orange (0.15–0.4) and char at 800 °C a dull
// red glow (0.07); below ~700 °C nothing shows (< 0.007).
pub const REFERENCE_RADIANCE: f32 = 16.0;

/// Spectral radiance of a blackbody [Planck's law], W sr⁻¹ m⁻³:
/// B(λ, T) = 2hc² / λ⁵ / (exp(hc / (λ k T)) − 1), λ in m, T in K.
pub fn planck(lambda_m: f64, t_kelvin: f64) -> f64 {
    let x = PLANCK_H * LIGHT_C / (lambda_m * BOLTZMANN_K * t_kelvin.max(1.0));
    if x > 700.0 {
        return 0.0;
    }
    2.0 * PLANCK_H * LIGHT_C * LIGHT_C / lambda_m.powi(5) / x.exp_m1()
}

/// Piecewise Gaussian lobe of the CIE fit: mean `mu`, widths `s1` left and `s2` right, nm.
fn lobe(lambda_nm: f64, mu: f64, s1: f64, s2: f64) -> f64 {
    let s = if lambda_nm < mu { s1 } else { s2 };
    (-0.5 * ((lambda_nm - mu) / s).powi(2)).exp()
}

/// CIE 1931 2° colour-matching functions (x̄, ȳ, z̄) at `lambda_nm`.
// Departure from [NFJ02] (tabulated CIE data): the multi-lobe
// analytic fit of Wyman, Sloan & Shirley 2013 (JCGT 2(2)), within ~1 % of the
// table, because it keeps the crate free of a data file.
pub fn cie_xyz(lambda_nm: f64) -> [f64; 3] {
    let l = lambda_nm;
    let x =
        1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) - 0.065 * lobe(l, 501.1, 20.4, 26.2);
    let y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
    let z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
    [x, y, z]
}

/// CIE XYZ of a blackbody at `t_celsius`, integrated over 380–780 nm (arbitrary common scale).
pub fn blackbody_xyz(t_celsius: f32) -> Vec3 {
    let t = t_celsius as f64 + KELVIN;
    let mut acc = [0.0f64; 3];
    let step = 5.0;
    let mut l = 380.0;
    while l <= 780.0 {
        let b = planck(l * 1e-9, t);
        let c = cie_xyz(l);
        for i in 0..3 {
            acc[i] += b * c[i] * step;
        }
        l += step;
    }
    Vec3::new(acc[0] as f32, acc[1] as f32, acc[2] as f32) * 1e-12
}

/// CIE XYZ → linear sRGB (D65), column-major.
fn xyz_to_srgb() -> Mat3 {
    Mat3::from_cols_array(&[3.2406, -0.9689, 0.0557, -1.5372, 1.8758, -0.2040, -0.4986, 0.0415, 1.0570])
}

/// CIE XYZ → LMS cone responses (Hunt–Pointer–Estévez), column-major.
fn xyz_to_lms() -> Mat3 {
    Mat3::from_cols_array(&[0.38971, -0.22981, 0.0, 0.68898, 1.18340, 0.0, -0.07868, 0.04641, 1.0])
}

/// The von Kries adaptation that maps the colour `white_xyz` to display white (D65), as a matrix on XYZ.
pub fn von_kries(white_xyz: Vec3) -> Mat3 {
    let m = xyz_to_lms();
    let d65 = m * Vec3::new(0.950_47, 1.0, 1.088_83);
    let w = m * white_xyz;
    m.inverse() * Mat3::from_diagonal(d65 / w) * m
}

/// Linear sRGB radiance of a blackbody at `t_celsius`: chromaticity adapted to
/// [`WHITE_C`], luminance Y(T)/`y_ref` (Planck's law, no compression).
pub fn blackbody_rgb(t_celsius: f32, adapt: &Mat3, y_ref: f32) -> Vec3 {
    let xyz = blackbody_xyz(t_celsius);
    if xyz.y <= 0.0 || y_ref <= 0.0 {
        return Vec3::ZERO;
    }
    let rgb = (xyz_to_srgb() * (*adapt * xyz)).max(Vec3::ZERO);
    let lum = rgb.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    if lum <= 0.0 {
        return Vec3::ZERO;
    }
    rgb * ((xyz.y / y_ref) / lum)
}

/// The lookup table: [`LUT_SIZE`] linear-sRGB radiances in scene units
/// ([`REFERENCE_RADIANCE`] at [`REFERENCE_C`]) from 0 °C to [`LUT_MAX_C`].
pub fn lut() -> Vec<Vec3> {
    let adapt = von_kries(blackbody_xyz(WHITE_C));
    let y_ref = blackbody_xyz(REFERENCE_C).y / REFERENCE_RADIANCE;
    (0..LUT_SIZE)
        .map(|i| {
            let t = LUT_MAX_C * i as f32 / (LUT_SIZE - 1) as f32;
            let c = blackbody_rgb(t, &adapt, y_ref);
            if c.is_finite() {
                c
            } else {
                Vec3::ZERO
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planck_peak_follows_wien() {
        let t = 1500.0;
        let peak = (200..6000).map(|nm| nm as f64).max_by(|a, b| planck(a * 1e-9, t).total_cmp(&planck(b * 1e-9, t)));
        let wien = 2.897_771_955e-3 / t * 1e9;
        assert!((peak.unwrap() - wien).abs() < 5.0, "peak {peak:?} nm vs Wien {wien} nm");
    }

    #[test]
    fn luminance_rises_with_temperature_and_white_is_white() {
        let l = lut();
        let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
        for w in l.windows(2).skip(40) {
            assert!(lum(w[1]) >= lum(w[0]), "luminance not monotone: {:?}", w);
        }
        let white = blackbody_xyz(WHITE_C);
        let c = blackbody_rgb(WHITE_C, &von_kries(white), white.y);
        assert!((c.x - c.z).abs() < 0.1 * c.x && (c.x - c.y).abs() < 0.1 * c.x, "white point colour {c}");
    }

    #[test]
    fn cooler_flame_is_redder() {
        let l = lut();
        let at = |t: f32| l[(t / LUT_MAX_C * (LUT_SIZE - 1) as f32).round() as usize];
        let (c7, c10) = (at(700.0), at(1000.0));
        assert!(c7.x > 3.0 * c7.z && c7.x > c7.y, "700 °C is red-orange: {c7}");
        assert!(c10.y / c10.x > c7.y / c7.x, "hotter is yellower");
        assert!(at(100.0).length() < 1e-6, "100 °C does not glow: {}", at(100.0));
    }

    #[test]
    fn luminance_follows_planck_not_a_compressed_curve() {
        let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
        let adapt = von_kries(blackbody_xyz(WHITE_C));
        let y_ref = blackbody_xyz(REFERENCE_C).y / REFERENCE_RADIANCE;
        let at = |t: f32| lum(blackbody_rgb(t, &adapt, y_ref));
        assert!((at(REFERENCE_C) - REFERENCE_RADIANCE).abs() < 1e-3 * REFERENCE_RADIANCE);
        // Planck + CIE ȳ: 900 °C is ~2.7 % and 600 °C ~3e-5 of 1150 °C.
        let r9 = at(900.0) / at(REFERENCE_C);
        let r6 = at(600.0) / at(REFERENCE_C);
        assert!((0.02..0.035).contains(&r9), "900 °C / 1150 °C = {r9}");
        assert!((1e-5..1e-4).contains(&r6), "600 °C / 1150 °C = {r6}");
    }
}
