//! One XPBD substep of [`RodState`] (the module doc of `solver`, steps 1–3):
//! predict, the direct solve of all joints, the contact and ground
//! projections, and the velocities from the positions.

use glam::{Quat, Vec3};
use rayon::prelude::*;

use super::super::direct::SolveInput;
use super::{Refactor, RodState, PAR_GRAIN};

impl RodState {
    /// One substep of [`RodState::step`]: predict, the direct solve (refactored
    /// per `refactor`), the contacts and the ground, then the velocities.
    pub(super) fn substep(&mut self, h: f32, gravity: Vec3, refactor: Refactor) {
        let inv_h2 = 1.0 / (h * h);
        self.predict(h, gravity);
        let refactor = match refactor {
            Refactor::Yes => true,
            Refactor::No => false,
            Refactor::IfTurned => self.turned_since_factorisation(),
        };
        if refactor {
            self.factorisations += 1;
            self.fact_q.copy_from_slice(&self.q);
            self.fact_radius.copy_from_slice(&self.elem_radius);
            self.fact_mass.copy_from_slice(&self.elem_mass);
            self.fact_broken = self.broken.len();
            self.fact_inv_h2 = inv_h2;
        }
        // The solve reads the rest of the state while it updates x and q.
        let (mut x, mut q) = (std::mem::take(&mut self.x), std::mem::take(&mut self.q));
        let grab = self.grab.map(|g| (g.particle as usize - 1, g.target, g.compliance));
        self.direct_solve(&mut x, &mut q, grab, inv_h2, refactor);
        (self.x, self.q) = (x, q);
        self.contacts.project(&mut self.x, &self.radius, &self.inv_mass);
        self.ground.project(&mut self.x, &self.x_old, &self.rest_x, &self.radius, &self.inv_mass);
        self.update_velocities(h);
    }

    /// One direct solve of the constraints over positions `x` and orientations
    /// `q` with the rest of this state's arrays; `refactor` rebuilds the factorisation.
    pub(super) fn direct_solve(
        &mut self,
        x: &mut [Vec3],
        q: &mut [Quat],
        grab: Option<(usize, Vec3, f32)>,
        inv_h2: f32,
        refactor: bool,
    ) {
        self.solver.solve(
            SolveInput {
                x,
                q,
                mass: &self.mass,
                inertia: &self.inertia,
                elem_a: &self.elem_a,
                elem_b: &self.elem_b,
                rest_length: &self.rest_length,
                parent: &self.parent,
                ground_q: &self.rest_q,
                alive: &self.joint_alive,
                darboux: &self.joint_darboux,
                ss_alpha: &self.ss_alpha,
                bt_alpha: &self.bt_alpha,
                grab,
            },
            inv_h2,
            refactor,
        );
    }

    fn predict(&mut self, h: f32, gravity: Vec3) {
        let keep = 1.0 / (1.0 + self.damping * h);
        let (x, x_old, v) = (&mut self.x, &mut self.x_old, &mut self.v);
        let (force, inv_mass) = (&self.force, &self.inv_mass);
        x.par_iter_mut().zip(x_old.par_iter_mut()).zip(v.par_iter_mut()).enumerate().with_min_len(PAR_GRAIN).for_each(
            |(i, ((x, x_old), v))| {
                *x_old = *x;
                if inv_mass[i] == 0.0 {
                    *v = Vec3::ZERO;
                    return;
                }
                // Damping acts on the carried velocity only, so it does not change statics.
                let vi = *v * keep + h * (gravity + force[i] * inv_mass[i]);
                *v = vi;
                *x += h * vi;
            },
        );
        let (q, q_old, omega) = (&mut self.q, &mut self.q_old, &mut self.omega);
        q.par_iter_mut().zip(q_old.par_iter_mut()).zip(omega.par_iter_mut()).with_min_len(PAR_GRAIN).for_each(
            |((q, q_old), omega)| {
                let qe = *q;
                *q_old = qe;
                let w = *omega * keep;
                *omega = w;
                let dq = Quat::from_xyzw(w.x, w.y, w.z, 0.0) * qe * (0.5 * h);
                *q = (qe + dq).normalize();
            },
        );
    }

    fn update_velocities(&mut self, h: f32) {
        let inv_h = 1.0 / h;
        let (x, x_old) = (&self.x, &self.x_old);
        self.v.par_iter_mut().enumerate().with_min_len(PAR_GRAIN).for_each(|(i, v)| *v = (x[i] - x_old[i]) * inv_h);
        let (q, q_old) = (&self.q, &self.q_old);
        self.omega.par_iter_mut().enumerate().with_min_len(PAR_GRAIN).for_each(|(e, omega)| {
            let mut d = q[e] * q_old[e].conjugate();
            if d.w < 0.0 {
                d = -d;
            }
            *omega = Vec3::new(d.x, d.y, d.z) * (2.0 * inv_h);
        });
    }
}
