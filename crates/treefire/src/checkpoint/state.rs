//! The state walks of the parts whose fields are public: surface elements,
//! leaves, their sources, and the rods. [`crate::world::World::visit_state`]
//! strings them together with the fire's walk.

use super::visit::{visit_bools, visit_f32, visit_f32_pairs, visit_quats, visit_vec3s, StateVisitor};
use crate::combustion::{LeafState, SurfaceSources, SurfaceState};
use crate::rod::grab::Grab;
use crate::rod::RodState;

/// Every per-element array of the bark ([P17 §6]: M, T_s, W, H, H_c, A, k, …).
pub fn visit_surface(v: &mut dyn StateVisitor, p: &str, s: &mut SurfaceState) {
    // `radiant` is not state: the world recomputes it every frame from the
    // last frame's sources (walked by `visit_sources`) before it is used.
    let SurfaceState { a0, h0, m0, m, t_s, w, h, h_c, area, k, flame, exposure, radiant: _ } = s;
    for (name, a) in [
        ("a0", a0),
        ("h0", h0),
        ("m0", m0),
        ("m", m),
        ("t_s", t_s),
        ("w", w),
        ("h", h),
        ("h_c", h_c),
        ("area", area),
        ("k", k),
        ("flame", flame),
        ("exposure", exposure),
    ] {
        v.f32s(&format!("{p}.{name}"), a);
    }
}

/// Every per-leaf array.
pub fn visit_leaves(v: &mut dyn StateVisitor, p: &str, l: &mut LeafState) {
    let LeafState { a0, m0, m, area, t_s, w, k, flame, radiant: _ } = l;
    for (name, a) in
        [("a0", a0), ("m0", m0), ("m", m), ("area", area), ("t_s", t_s), ("w", w), ("k", k), ("flame", flame)]
    {
        v.f32s(&format!("{p}.{name}"), a);
    }
}

/// The last frame's sources (they feed the metrics and the next splat).
pub fn visit_sources(v: &mut dyn StateVisitor, p: &str, s: &mut SurfaceSources) {
    let SurfaceSources { dm_dt, heat_w, smoke } = s;
    for (name, a) in [("dm_dt", dm_dt), ("heat_w", heat_w), ("smoke", smoke)] {
        v.f32s(&format!("{p}.{name}"), a);
    }
}

/// The rods: positions, velocities, orientations, burnt masses and radii,
/// compliances, joints (alive, broken list) and the user's grab.
///
/// Not walked: `x_old`/`q_old` (set from `x`/`q` at the start of every
/// substep), the direct solver's factorisation itself (rebuilt from the walked
/// `fact_*` inputs before the next frame) and the contact pairs (found again
/// every frame).
pub fn visit_rods(v: &mut dyn StateVisitor, p: &str, r: &mut RodState) {
    let n = |s: &str| format!("{p}.{s}");
    visit_vec3s(v, &n("x"), &mut r.x);
    visit_vec3s(v, &n("v"), &mut r.v);
    v.f32s(&n("mass"), &mut r.mass);
    v.f32s(&n("inv_mass"), &mut r.inv_mass);
    v.f32s(&n("radius"), &mut r.radius);
    visit_vec3s(v, &n("force"), &mut r.force);
    visit_vec3s(v, &n("rest_x"), &mut r.rest_x);
    v.f32s(&n("strain"), &mut r.strain);
    visit_quats(v, &n("q"), &mut r.q);
    visit_vec3s(v, &n("omega"), &mut r.omega);
    visit_quats(v, &n("rest_q"), &mut r.rest_q);
    v.f32s(&n("inertia"), &mut r.inertia);
    v.u32s(&n("elem_a"), &mut r.elem_a);
    v.u32s(&n("elem_b"), &mut r.elem_b);
    v.u32s(&n("parent"), &mut r.parent);
    v.f32s(&n("rest_length"), &mut r.rest_length);
    v.f32s(&n("rest_radius"), &mut r.rest_radius);
    v.f32s(&n("elem_radius"), &mut r.elem_radius);
    v.f32s(&n("rest_elem_mass"), &mut r.rest_elem_mass);
    v.f32s(&n("elem_mass"), &mut r.elem_mass);
    visit_f32_pairs(v, &n("ss_alpha"), &mut r.ss_alpha);
    visit_bools(v, &n("joint_alive"), &mut r.joint_alive);
    visit_vec3s(v, &n("joint_darboux"), &mut r.joint_darboux);
    v.f32s(&n("joint_length"), &mut r.joint_length);
    visit_f32_pairs(v, &n("bt_alpha"), &mut r.bt_alpha);
    v.vec_u32(&n("broken"), &mut r.broken);
    visit_grab(v, &n("grab"), &mut r.grab);
    // What the direct solve's factorisation was built from (it is kept across calm
    // frames): a restored world rebuilds the same one.
    visit_quats(v, &n("fact_q"), &mut r.fact_q);
    v.f32s(&n("fact_radius"), &mut r.fact_radius);
    v.f32s(&n("fact_mass"), &mut r.fact_mass);
    let mut meta = r.factorisation_meta();
    v.u32s(&n("fact_meta"), &mut meta);
    r.set_factorisation_meta(meta);
}

/// The grab as `[present, particle]` plus `[target xyz, compliance]`.
fn visit_grab(v: &mut dyn StateVisitor, p: &str, g: &mut Option<Grab>) {
    let mut head = [g.is_some() as u32, g.map(|g| g.particle).unwrap_or(0)];
    let (t, mut c) = g.map(|g| (g.target, g.compliance)).unwrap_or_default();
    let mut target = [t];
    v.u32s(&format!("{p}.present_particle"), &mut head);
    visit_vec3s(v, &format!("{p}.target"), &mut target);
    visit_f32(v, &format!("{p}.compliance"), &mut c);
    *g = (head[0] != 0).then_some(Grab { particle: head[1], target: target[0], compliance: c });
}
