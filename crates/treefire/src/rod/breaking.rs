//! Strain and breaking of branches ([P17 §6.3.2], Eq. 15).
//!
//! Strain of a joint (the particle a where element e meets its parent): the
//! larger of
//! - the stretch–shear strain |C_ss − C_in| = |Rᵀ((x_b − x_a)/l − d3) − C_in| (\[KS16\]
//!   Eq. 31), less the strain C_in the element carries under gravity in the input
//!   shape ([`RodState::preload`]), and
//! - the bend–twist surface strain |κ − κ_in|·r = 2|Ω − Ω_in|/l̄ · r (curvature
//!   change times the current radius: the strain of the outermost fibre),
//!   measured from the *input* shape Ω_in, not from the stress-free Ω0 of the
//!   preload. The input shape is the tree as it stood under its own weight (a
//!   scan or a digitising of a standing tree), so it is known to bear that load;
//!   [P17 Eq. 15] judges what fire, wind and pulls add to it. Against Ω0, the
//!   gravity load alone exceeded Eq. 15's ε_max = c_d/d on thick limbs (an 18 m
//!   scan-like tree: 33 joints at up to 2.9 ε_max at rest, a trunk at 4 MPa against
//!   an ε_max of 1.4 MPa for d = 0.57 m) — Eq. 15 makes thick wood weak, by design,
//!   for the overhang of burning branches.
//!
//!
//! in units of `RodParams::strain_unit`. A particle's strain is the largest of the
//! joints at it. A joint breaks when its strain exceeds ε_max of the particle
//! ([P17 Eq. 15]); the element and its subtree then fall free.

use rayon::prelude::*;

use super::RodState;

/// Elements per rayon task in [`RodState::joint_strains`].
const STRAIN_GRAIN: usize = 2048;

/// [P17 Eq. 15]: ε_max = c_d/d · (1 − (ΣM0 − ΣM)/ΣM0) = c_d/d · ΣM/ΣM0.
///
/// - `c_d`: maximum-strain coefficient, m;
/// - `d`: branch thickness (diameter) at the particle, m;
/// - `m`, `m0`: current and initial mass of the surface elements of the particle, kg.
///
/// Unburnt wood (ΣM = ΣM0) gives c_d/d; fully burnt wood gives 0. Returns +∞ for
/// d ≤ 0 or ΣM0 ≤ 0 (nothing to judge).
#[inline]
pub fn max_strain(c_d: f32, d: f32, m: f32, m0: f32) -> f32 {
    if !(d > 0.0 && m0 > 0.0) {
        return f32::INFINITY;
    }
    c_d / d * (1.0 - (m0 - m) / m0).clamp(0.0, 1.0)
}

/// Surface strain of a bend–twist violation `c` (Ω − Ω0) on a joint of mean length
/// `l_mean` (m) and radius `r` (m): 2|c|/l̄ · r, unitless.
#[inline]
pub fn bend_twist_surface_strain(c: glam::Vec3, l_mean: f32, r: f32) -> f32 {
    2.0 * c.length() / l_mean * r
}

impl RodState {
    /// Strain of element `e`'s joint (unitless, not scaled; 0 when broken).
    pub fn joint_strain(&self, e: usize) -> f32 {
        if !self.joint_alive[e] {
            return 0.0;
        }
        let ss = (self.stretch_shear_strain(e) - self.input_stretch[e]).length();
        let bt = bend_twist_surface_strain(self.bend_twist_change(e), self.joint_length[e], self.elem_radius[e]);
        ss.max(bt)
    }

    /// `out[e]` = [`RodState::joint_strain`]`(e) / unit` for every element, in parallel:
    /// computed once per frame and shared by [`RodState::update_strain_from`] and
    /// [`RodState::break_overstrained_from`] (breaking joint e changes only e's own strain).
    pub fn joint_strains(&self, unit: f32, out: &mut [f32]) {
        out.par_iter_mut().enumerate().with_min_len(STRAIN_GRAIN).for_each(|(e, s)| *s = self.joint_strain(e) / unit);
    }

    /// Fills [`RodState::strain`]: per particle, the largest joint strain at it, in units of `unit`.
    pub fn update_strain(&mut self, unit: f32) {
        let mut joint = vec![0.0; self.element_count()];
        self.joint_strains(unit, &mut joint);
        self.update_strain_from(&joint);
    }

    /// [`RodState::update_strain`] from the joint strains of [`RodState::joint_strains`].
    pub fn update_strain_from(&mut self, joint: &[f32]) {
        self.strain.iter_mut().for_each(|s| *s = 0.0);
        for (e, &s) in joint.iter().enumerate().take(self.element_count()) {
            let a = self.elem_a[e] as usize;
            self.strain[a] = self.strain[a].max(s);
        }
    }

    /// Breaks every joint whose strain (in units of `unit`) exceeds ε_max of its
    /// particle ([P17 Eq. 15]). `mass`, `mass0` are ΣM and ΣM0 of each particle's
    /// surface elements (`None`: unburnt). Returns the number of joints broken.
    pub fn break_overstrained(&mut self, c_d: f32, unit: f32, mass: Option<(&[f32], &[f32])>) -> usize {
        let mut joint = vec![0.0; self.element_count()];
        self.joint_strains(unit, &mut joint);
        self.break_overstrained_from(c_d, &joint, mass)
    }

    /// [`RodState::break_overstrained`] from the joint strains of [`RodState::joint_strains`]
    /// (already in units of the strain unit).
    pub fn break_overstrained_from(&mut self, c_d: f32, joint: &[f32], mass: Option<(&[f32], &[f32])>) -> usize {
        let mut count = 0;
        for (e, &s) in joint.iter().enumerate().take(self.element_count()) {
            if !self.joint_alive[e] {
                continue;
            }
            let a = self.elem_a[e] as usize;
            let (m, m0) = mass.map_or((1.0, 1.0), |(m, m0)| (m[a], m0[a]));
            // d: the thickness of the branch this joint belongs to (element e), not the
            // thickest branch at the particle: at a fork a thin twig must not be judged
            // by the trunk's ε_max.
            let eps_max = max_strain(c_d, 2.0 * self.elem_radius[e], m, m0);
            if s > eps_max {
                self.break_joint(e);
                count += 1;
            }
        }
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq15_limits() {
        assert!((max_strain(1.0, 0.02, 5.0, 5.0) - 50.0).abs() < 1e-4);
        assert!((max_strain(1.0, 0.02, 1.0, 5.0) - 10.0).abs() < 1e-4);
        assert_eq!(max_strain(1.0, 0.02, 0.0, 5.0), 0.0);
        assert_eq!(max_strain(1.0, 0.0, 1.0, 5.0), f32::INFINITY);
        assert!(max_strain(1.0, 0.01, 1.0, 1.0) > max_strain(1.0, 0.1, 1.0, 1.0), "thin twigs tolerate more");
    }
}
