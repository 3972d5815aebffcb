//! Measures of a [`RodState`]: the strains of its joints and its kinetic,
//! elastic and potential energies.

use glam::Vec3;

use super::super::bend_twist::bend_twist_violation;
use super::super::stretch_shear::stretch_shear_violation;
use super::RodState;

impl RodState {
    /// Stretch–shear violation of element `e` in its material frame (x, y shear, z stretch), unitless.
    pub fn stretch_shear_strain(&self, e: usize) -> Vec3 {
        let (a, b) = (self.elem_a[e] as usize, self.elem_b[e] as usize);
        self.q[e].conjugate() * stretch_shear_violation(self.x[a], self.x[b], self.q[e], self.rest_length[e])
    }

    /// Bend–twist violation C = Ω − Ω0 of element `e`'s joint (x, y bend, z twist), unitless.
    pub fn bend_twist_strain(&self, e: usize) -> Vec3 {
        bend_twist_violation(self.parent_frame(e), self.q[e], self.joint_darboux[e])
    }

    /// Bend–twist change Ω − Ω_input of element `e`'s joint since the input
    /// (loaded) shape: what fire, wind and the user added (x, y bend, z twist), unitless.
    pub fn bend_twist_change(&self, e: usize) -> Vec3 {
        bend_twist_violation(self.parent_frame(e), self.q[e], self.input_darboux[e])
    }

    /// Kinetic (translational + rotational) energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        let t: f64 = (1..self.x.len()).map(|i| 0.5 * self.mass[i] as f64 * self.v[i].length_squared() as f64).sum();
        let r: f64 =
            (0..self.q.len()).map(|e| 0.5 * self.inertia[e] as f64 * self.omega[e].length_squared() as f64).sum();
        t + r
    }

    /// Elastic energy ½·Σ α⁻¹·C² of all live joints, J.
    pub fn elastic_energy(&self) -> f64 {
        let mut u = 0.0f64;
        for e in (0..self.element_count()).filter(|&e| self.joint_alive[e]) {
            let c = self.stretch_shear_strain(e).as_dvec3();
            let [s, t] = self.ss_alpha[e];
            u += 0.5 * ((c.x * c.x + c.y * c.y) / s as f64 + c.z * c.z / t as f64);
            let c = self.bend_twist_strain(e).as_dvec3();
            let [b, t] = self.bt_alpha[e];
            u += 0.5 * ((c.x * c.x + c.y * c.y) / b as f64 + c.z * c.z / t as f64);
        }
        u
    }

    /// Gravitational potential energy Σ m·(−g·x) relative to the origin, J.
    pub fn potential_energy(&self, gravity: Vec3) -> f64 {
        (1..self.x.len()).map(|i| -(self.mass[i] as f64) * gravity.dot(self.x[i]) as f64).sum()
    }
}
