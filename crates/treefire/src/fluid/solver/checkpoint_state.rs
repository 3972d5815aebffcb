//! The state walk of [`FluidSolver`] for checkpoints ([`crate::checkpoint`]).
//! A child module of `solver` so it reaches the private grids.

use super::FluidSolver;
use crate::checkpoint::visit::{visit_f32, visit_vec3as, StateVisitor};

impl FluidSolver {
    /// Walks the fire's state: time, MAC velocity, T and S with their pending
    /// splatted sources, and the buffers a step may read before writing (the
    /// centred velocity, the ping-pong halves of the advection).
    /// Pressure and multigrid levels start from zero every projection and are
    /// not walked.
    pub(crate) fn visit_state(&mut self, v: &mut dyn StateVisitor, p: &str) {
        let n = |s: &str| format!("{p}.{s}");
        // A restore may write the velocity: the next step traces afresh.
        self.vel_scratch.drop_traces();
        visit_f32(v, &n("time"), &mut self.time);
        for (name, vel) in [("vel", &mut self.vel), ("vel_out", &mut self.vel_out)] {
            v.f32s(&n(&format!("{name}.u")), &mut vel.u);
            v.f32s(&n(&format!("{name}.v")), &mut vel.v);
            v.f32s(&n(&format!("{name}.w")), &mut vel.w);
        }
        visit_vec3as(v, &n("centred"), &mut self.centred);
        v.f32s(&n("temp"), &mut self.temp);
        v.f32s(&n("temp_tmp"), &mut self.temp_tmp);
        v.f32s(&n("smoke"), &mut self.smoke);
        v.f32s(&n("smoke_tmp"), &mut self.smoke_tmp);
        v.f32s(&n("heat_src"), &mut self.heat_src);
        v.f32s(&n("smoke_src"), &mut self.smoke_src);
    }
}
