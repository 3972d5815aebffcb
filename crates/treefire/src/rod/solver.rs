//! The rod state of one tree and its XPBD substep loop (\[KS16\], [P17 §4], §6.3.2).
//!
//! XPBD with substeps ([MMC16; M19]): every frame is split into
//! `substeps` substeps; the Lagrange multipliers start at zero in every substep,
//! so none are stored. One substep:
//! 1. predict: v += h·(g + f/m), x += h·v; q += ½·h·ω̂·q ([KS16 Eq. 18–20]);
//! 2. solve all stretch–shear and bend–twist constraints at once with the
//!    tree-structured direct solver ([`super::direct`]; the departure from
//!    \[KS16\]'s Gauss–Seidel is explained there; the user's grab is one more
//!    compliant constraint in that solve), then project the contacts (PBD);
//! 3. velocities from the positions: v = (x − x_old)/h, ω = 2·Im(q·q̄_old)/h.
//!
//! Branching: every element has exactly one joint (stretch–shear + bend–twist)
//! to its parent element, so a fork is a body with several child joints; the
//! direct solve couples them exactly (nothing is summed or ordered).
//!
//! Stiffness is physical: E·A, G·A, E·I, G·J of the current radius
//! ([`stiffness`](super::stiffness)), turned into XPBD compliances.

use glam::{Mat3, Quat, Vec3};
use rayon::prelude::*;

use super::collision::{Contacts, Ground};
use super::direct::{darboux_jacobian, DirectSolver, GROUND};
use super::grab::Grab;
use super::stiffness::{bend_twist_compliance, element_inertia, stretch_shear_compliance};
use super::{RodRestState, NO_ELEMENT};
use crate::params::RodParams;

mod measures;
mod substep;

/// Particles or elements per rayon task in the per-substep loops.
const PAR_GRAIN: usize = 4096;

/// Smallest radius a burnt element keeps, as a fraction of its rest radius,
/// so stiffness and inertia stay positive.
pub const MIN_RADIUS_FRACTION: f32 = 0.05;

/// Smallest mass a burnt element keeps, as a fraction of its rest mass.
pub const MIN_MASS_FRACTION: f32 = 0.01;

/// Default [`RodState::refactor_angle`]: while calm, the factorisation of the direct
/// solve is kept across frames until some element has turned more than this (rad)
/// since it was factorised (the Jacobians depend only on the orientations).
pub const REFACTOR_ANGLE: f32 = 2e-3;

/// A burnt element's radius must change by more than this fraction of its value at
/// the last factorisation before [`RodState::set_burnt`] asks for a new one (E·I ∝ r⁴:
/// ≤ 1 % stiffness error).
pub const REFACTOR_RADIUS_FRACTION: f32 = 0.0025;

/// As [`REFACTOR_RADIUS_FRACTION`], for the element's mass.
pub const REFACTOR_MASS_FRACTION: f32 = 0.01;

/// Volume of a truncated cone of length `h` between radii `r1`, `r2`, m³.
fn frustum_volume(h: f32, r1: f32, r2: f32) -> f32 {
    std::f32::consts::PI * h * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0
}

/// Whether a substep rebuilds the factorisation of the direct solve.
#[derive(Debug, Clone, Copy)]
enum Refactor {
    Yes,
    No,
    /// Only if some element turned more than `refactor_angle` since the last one.
    IfTurned,
}

/// Dynamic state of the Cosserat rods of one tree, structure of arrays.
///
/// Particle i > 0 belongs to element i − 1 (its child particle); particle 0 is
/// the pinned root. Element e has one joint to its parent element (or to the
/// ground for elements leaving the root): the stretch–shear constraint of e and
/// the bend–twist constraint between the parent's frame and e's. Breaking
/// removes a joint; the element and everything beyond it fall free.
#[derive(Debug, Clone)]
pub struct RodState {
    /// Particle positions, m.
    pub x: Vec<Vec3>,
    /// Particle velocities, m s⁻¹.
    pub v: Vec<Vec3>,
    x_old: Vec<Vec3>,
    /// Particle masses, kg (half of every adjacent element's current mass).
    pub mass: Vec<f32>,
    /// 1/mass; 0 for the pinned root.
    pub inv_mass: Vec<f32>,
    /// Branch radius at each particle (current; the largest adjacent element), m.
    pub radius: Vec<f32>,
    /// External force on each particle for the next frame (drag), N. Not cleared by `step`.
    pub force: Vec<Vec3>,
    /// Rest position of each particle, m.
    pub rest_x: Vec<Vec3>,
    /// Strain per particle from the last [`RodState::update_strain`] (`super::breaking`).
    pub strain: Vec<f32>,

    /// Element orientations.
    pub q: Vec<Quat>,
    q_old: Vec<Quat>,
    /// Element angular velocities (world frame), rad s⁻¹.
    pub omega: Vec<Vec3>,
    /// Rest orientations.
    pub rest_q: Vec<Quat>,
    /// Rotational inertia of each element (scalar), kg m².
    pub inertia: Vec<f32>,
    /// First (parent-side) particle of each element.
    pub elem_a: Vec<u32>,
    /// Second (child-side) particle, always `e + 1`.
    pub elem_b: Vec<u32>,
    /// Parent element of each element's joint, or `GROUND` at the root.
    pub parent: Vec<u32>,
    /// Rest length, m.
    pub rest_length: Vec<f32>,
    /// Rest radius (mean of the two end radii), m.
    pub rest_radius: Vec<f32>,
    /// Current radius (burnt), m.
    pub elem_radius: Vec<f32>,
    /// Rest mass (frustum volume · ρ), kg.
    pub rest_elem_mass: Vec<f32>,
    /// Current mass, kg.
    pub elem_mass: Vec<f32>,
    /// Stretch–shear compliance [shear, stretch], (N m)⁻¹.
    pub ss_alpha: Vec<[f32; 2]>,
    /// False once the element's joint has broken.
    pub joint_alive: Vec<bool>,
    /// Stress-free Darboux vector of each joint ([KS16 Eq. 29] without 2/l̄; preloaded by [`RodState::preload`]).
    pub joint_darboux: Vec<Vec3>,
    /// Darboux vector of each joint in the input shape (before [`RodState::preload`]):
    /// the loaded shape the tree is known to bear; breaking measures strain from it.
    pub input_darboux: Vec<Vec3>,
    /// Stretch–shear strain of each element in the input shape under gravity (set by
    /// [`RodState::preload`]; zero before): the load the tree is known to bear.
    pub input_stretch: Vec<Vec3>,
    /// Mean rest length of the joint's two elements (half the element's length at the ground), m.
    pub joint_length: Vec<f32>,
    /// Bend–twist compliance [bend, twist] of each joint, (N m)⁻¹.
    pub bt_alpha: Vec<[f32; 2]>,

    /// The user's grab, if any.
    pub grab: Option<Grab>,
    /// The ground plane.
    pub ground: Ground,
    /// Contacts of detached pieces with the tree and each other.
    pub contacts: Contacts,
    /// Young's modulus E, Pa.
    pub young_modulus: f32,
    /// Shear modulus G, Pa.
    pub shear_modulus: f32,
    /// Substeps per frame.
    pub substeps: u32,
    /// Substeps per frame while grabbed, or while a detached piece moves (> 1 cm/s) or
    /// has contact candidates (`RodParams::interaction_substeps`).
    pub interaction_substeps: u32,
    /// Velocity damping, s⁻¹.
    pub damping: f32,
    /// Multiplier on the elements' rotational inertia (`RodParams::inertia_scale`).
    pub inertia_scale: f32,
    /// Elements whose joint broke, in order.
    pub broken: Vec<u32>,
    /// Substeps between refactorisations of the direct solve (`RodParams::refactor_interval`).
    pub refactor_interval: u32,
    /// While calm (no grab, no contacts, nothing falling), a frame reuses the last
    /// factorisation unless an element turned more than this (rad) since then, the
    /// burnt radii or masses changed by more than `REFACTOR_RADIUS_FRACTION` /
    /// `REFACTOR_MASS_FRACTION`, or a joint broke. 0 (or less, or NaN) refactorises every frame.
    pub refactor_angle: f32,
    /// Factorisations of the direct solve so far (for benchmarks).
    pub factorisations: u64,
    /// Orientations, radii and masses the current factorisation was built from
    /// (checkpointed, so a restored world rebuilds the same factorisation).
    pub(crate) fact_q: Vec<Quat>,
    pub(crate) fact_radius: Vec<f32>,
    pub(crate) fact_mass: Vec<f32>,
    /// Broken joints when factorised.
    fact_broken: usize,
    /// The factorisation must be rebuilt at the next frame.
    fact_stale: bool,
    /// 1/h² of the factorisation's substep.
    fact_inv_h2: f32,
    /// Rebuild the factorisation from `fact_*` before the next frame (after a checkpoint restore).
    fact_rebuild: bool,
    solver: DirectSolver,
}

impl RodState {
    /// The rods at rest, with material from `params` and wood density `rho` (kg m⁻³).
    pub fn new(rest: &RodRestState, params: &RodParams, rho: f32) -> Self {
        let n = rest.particle_count();
        let ne = rest.element_count();
        let mut rest_elem_mass = Vec::with_capacity(ne);
        let mut rest_radius = Vec::with_capacity(ne);
        for e in 0..ne {
            let (a, b) = (rest.elem_a[e] as usize, rest.elem_b[e] as usize);
            let ra = rest.elem_start_radius.get(e).copied().unwrap_or(rest.radius[a]);
            let m = rest
                .elem_mass
                .get(e)
                .copied()
                .unwrap_or_else(|| rho * frustum_volume(rest.rest_length[e], ra, rest.radius[b]));
            rest_elem_mass.push(m);
            rest_radius.push(0.5 * (ra + rest.radius[b]));
        }
        let parent: Vec<u32> = rest.parent_element.iter().map(|&p| if p == NO_ELEMENT { GROUND } else { p }).collect();
        let parent_for_solver = parent.clone();
        let mut joint_darboux = vec![Vec3::ZERO; ne];
        // A root joint spans half of its element: the other half is the clamped ground.
        let mut joint_length: Vec<f32> = rest.rest_length.iter().map(|&l| 0.5 * l).collect();
        for (k, p) in rest.pair.iter().enumerate() {
            joint_darboux[p[1] as usize] = rest.rest_darboux[k];
            joint_length[p[1] as usize] = rest.pair_mean_length[k];
        }
        let mut s = RodState {
            x: rest.position.clone(),
            v: vec![Vec3::ZERO; n],
            x_old: rest.position.clone(),
            mass: vec![0.0; n],
            inv_mass: vec![0.0; n],
            radius: rest.radius.clone(),
            force: vec![Vec3::ZERO; n],
            rest_x: rest.position.clone(),
            strain: vec![0.0; n],
            q: rest.rest_q.clone(),
            q_old: rest.rest_q.clone(),
            omega: vec![Vec3::ZERO; ne],
            rest_q: rest.rest_q.clone(),
            inertia: vec![0.0; ne],
            elem_a: rest.elem_a.clone(),
            elem_b: rest.elem_b.clone(),
            parent,
            rest_length: rest.rest_length.clone(),
            elem_radius: rest_radius.clone(),
            rest_radius,
            elem_mass: rest_elem_mass.clone(),
            rest_elem_mass,
            ss_alpha: vec![[0.0; 2]; ne],
            joint_alive: vec![true; ne],
            input_darboux: joint_darboux.clone(),
            input_stretch: vec![Vec3::ZERO; ne],
            joint_darboux,
            joint_length,
            bt_alpha: vec![[0.0; 2]; ne],
            grab: None,
            ground: Ground::default(),
            contacts: Contacts::default(),
            young_modulus: params.young_modulus,
            shear_modulus: params.shear_modulus,
            substeps: params.substeps.max(1),
            interaction_substeps: params.interaction_substeps.max(1),
            damping: params.damping,
            inertia_scale: params.inertia_scale,
            broken: Vec::new(),
            refactor_interval: params.refactor_interval,
            refactor_angle: REFACTOR_ANGLE,
            factorisations: 0,
            fact_q: rest.rest_q.clone(),
            fact_radius: vec![0.0; ne],
            fact_mass: vec![0.0; ne],
            fact_broken: 0,
            fact_stale: true,
            fact_inv_h2: 0.0,
            fact_rebuild: false,
            solver: DirectSolver::new(&parent_for_solver),
        };
        s.update_mechanics();
        s
    }

    /// (elements in the serial top, in the largest parallel task, number of tasks) of the direct solver.
    pub fn solver_partition(&self) -> (usize, usize, usize) {
        self.solver.partition_sizes()
    }

    /// Bytes the direct solves of one undisturbed frame touch (compulsory-traffic model,
    /// `DirectSolver::bytes_per_solve` times the substeps).
    pub fn solve_bytes_per_frame(&self) -> usize {
        self.solver.bytes_per_solve() * self.substeps as usize
    }

    /// Number of particles.
    pub fn particle_count(&self) -> usize {
        self.x.len()
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.elem_a.len()
    }

    /// Sets the current radius (m) and mass (kg) of every element from the burnt
    /// state, clamped to `MIN_RADIUS_FRACTION` / `MIN_MASS_FRACTION` of rest, then
    /// recomputes masses, inertias and compliances. The direct solve is refactorised
    /// at the next frame only if a radius or mass moved by more than
    /// `REFACTOR_RADIUS_FRACTION` / `REFACTOR_MASS_FRACTION` since the last
    /// factorisation (burning changes them slowly).
    pub fn set_burnt(&mut self, radius: &[f32], mass: &[f32]) {
        let mut changed = false;
        for e in 0..self.element_count() {
            let r = radius[e].clamp(MIN_RADIUS_FRACTION * self.rest_radius[e], self.rest_radius[e]);
            let m = mass[e].clamp(MIN_MASS_FRACTION * self.rest_elem_mass[e], self.rest_elem_mass[e]);
            self.elem_radius[e] = r;
            self.elem_mass[e] = m;
            changed |= (r - self.fact_radius[e]).abs() > REFACTOR_RADIUS_FRACTION * self.fact_radius[e]
                || (m - self.fact_mass[e]).abs() > REFACTOR_MASS_FRACTION * self.fact_mass[e];
        }
        self.fact_stale |= changed;
        self.recompute_mechanics();
    }

    /// Particle masses, inertias and compliances from the current element radii and
    /// masses; the direct solve is refactorised at the next frame.
    pub fn update_mechanics(&mut self) {
        self.fact_stale = true;
        self.recompute_mechanics();
    }

    fn recompute_mechanics(&mut self) {
        let (e_mod, g_mod) = (self.young_modulus, self.shear_modulus);
        self.mass.iter_mut().for_each(|m| *m = 0.0);
        self.radius.iter_mut().for_each(|r| *r = 0.0);
        for e in 0..self.element_count() {
            let (a, b) = (self.elem_a[e] as usize, self.elem_b[e] as usize);
            let (m, r, l) = (self.elem_mass[e], self.elem_radius[e], self.rest_length[e]);
            self.mass[a] += 0.5 * m;
            self.mass[b] += 0.5 * m;
            self.radius[a] = self.radius[a].max(r);
            self.radius[b] = self.radius[b].max(r);
            self.inertia[e] = self.inertia_scale * element_inertia(m, r, l);
            self.ss_alpha[e] = stretch_shear_compliance(e_mod, g_mod, r, l);
            self.bt_alpha[e] = bend_twist_compliance(e_mod, g_mod, r, self.joint_length[e]);
        }
        for i in 0..self.particle_count() {
            self.inv_mass[i] = if i == 0 || self.mass[i] <= 0.0 { 0.0 } else { 1.0 / self.mass[i] };
        }
    }

    /// Frame of the joint's parent: the parent element's q, or the rest q at the ground.
    #[inline]
    pub fn parent_frame(&self, e: usize) -> Quat {
        match self.parent[e] {
            GROUND => self.rest_q[e],
            p => self.q[p as usize],
        }
    }

    /// Rest state under gravity: shifts every joint's stress-free Darboux vector so
    /// that the input shape is the static equilibrium under `gravity` (m s⁻²).
    ///
    /// The weight of the subtree beyond joint e exerts the torque
    /// G = Σ_k (x_k − x_a) × m_k·g about the joint particle a; the joint's elastic
    /// torque is −R_p·Bᵀ·α⁻¹·C (B = ∂Ω/∂θ, see `darboux_jacobian`) and the internal
    /// stretch–shear constraints exert no net torque, so equilibrium in the input
    /// shape needs C = α·(B·R_pᵀ)⁻ᵀ·G, i.e. a stress-free value Ω0' = Ω0 − C.
    /// Exact for the discrete rods. Call once, before anything breaks.
    ///
    /// It also records the stretch–shear strain each element carries in that
    /// equilibrium ([`RodState::input_stretch`]): the weight F of the subtree from
    /// b on balances the constraint force (∂C/∂x_b)ᵀλ = R·λ/l, so C = α ⊙ (l·Rᵀ·F)
    /// (shear compliance for x and y, stretch for z).
    pub fn preload(&mut self, gravity: Vec3) {
        let n = self.particle_count();
        let mut sub_m = self.mass.clone();
        let mut sub_mx: Vec<Vec3> = (0..n).map(|i| self.x[i] * self.mass[i]).collect();
        for e in (0..self.element_count()).rev() {
            let (a, b) = (self.elem_a[e] as usize, self.elem_b[e] as usize);
            sub_m[a] += sub_m[b];
            let t = sub_mx[b];
            sub_mx[a] += t;
        }
        for e in 0..self.element_count() {
            let (a, b) = (self.elem_a[e] as usize, self.elem_b[e] as usize);
            let torque = (sub_mx[b] - self.x[a] * sub_m[b]).cross(gravity);
            let jac = darboux_jacobian(self.parent_frame(e), self.q[e]).as_mat3();
            let [ab, at] = self.bt_alpha[e];
            let c = Vec3::new(ab, ab, at) * (jac.transpose().inverse() * torque);
            if c.is_finite() {
                self.joint_darboux[e] -= c;
            }
            let [a_shear, a_stretch] = self.ss_alpha[e];
            let f = self.q[e].conjugate() * (gravity * sub_m[b]) * self.rest_length[e];
            let stretch = Vec3::new(a_shear * f.x, a_shear * f.y, a_stretch * f.z);
            if stretch.is_finite() {
                self.input_stretch[e] = stretch;
            }
        }
    }

    /// Advances the rods by one frame of `dt` seconds under `gravity` plus
    /// [`RodState::force`], in `substeps` substeps.
    pub fn step(&mut self, dt: f32, gravity: Vec3) {
        if dt.is_nan() || dt <= 0.0 || self.element_count() == 0 {
            return;
        }
        if self.fact_rebuild {
            self.rebuild_factorisation();
        }
        if !self.broken.is_empty() {
            // Anything within one frame's fall of touching (at ≤ 10 m/s, plus a radius).
            let margin = 10.0 * dt;
            self.contacts.find(&self.x, &self.rest_x, &self.radius, &self.parent, &self.joint_alive, margin);
        }
        // Contacts are projected once per substep: a falling piece needs the finer
        // substeps not to pass through the branch it lands on; a pull needs them for
        // the chord steps to converge.
        let falling = self.contacts.detached_particles().iter().any(|&i| self.v[i as usize].length_squared() > 1e-4);
        let calm = self.grab.is_none() && self.contacts.pairs.is_empty() && !falling;
        let substeps = if calm { self.substeps } else { self.interaction_substeps };
        let h = dt / substeps as f32;
        let every = self.refactor_interval.max(1);
        // A factorisation built while interacting (it holds the grab) is not reused once calm.
        let every_frame = self.refactor_angle.is_nan() || self.refactor_angle <= 0.0;
        // A factorisation is made for one substep length: a frame of another
        // dt (shortened to land on an output time) refactors.
        let other_h = self.fact_inv_h2 != 1.0 / (h * h);
        let must = !calm || self.fact_stale || self.broken.len() != self.fact_broken || every_frame || other_h;
        for k in 0..substeps {
            let refactor = match k {
                0 if !must => Refactor::IfTurned,
                _ if k % every == 0 => Refactor::Yes,
                _ => Refactor::No,
            };
            self.substep(h, gravity, refactor);
        }
        self.fact_stale = !calm;
    }

    /// [broken joints, stale, 1/h² bits] of the factorisation, for checkpoints.
    pub(crate) fn factorisation_meta(&self) -> [u32; 3] {
        [self.fact_broken as u32, self.fact_stale as u32, self.fact_inv_h2.to_bits()]
    }

    /// Sets what [`RodState::factorisation_meta`] returned (with `fact_q`, `fact_radius`,
    /// `fact_mass` already restored); the factorisation is rebuilt before the next frame.
    pub(crate) fn set_factorisation_meta(&mut self, meta: [u32; 3]) {
        self.fact_broken = meta[0] as usize;
        self.fact_stale = meta[1] != 0;
        self.fact_inv_h2 = f32::from_bits(meta[2]);
        self.fact_rebuild = !self.fact_stale;
    }

    /// Rebuilds the factorisation of the direct solve exactly as it was made: from the
    /// orientations, radii and masses of `fact_*` (the state itself is not changed).
    fn rebuild_factorisation(&mut self) {
        self.fact_rebuild = false;
        if self.fact_stale || self.fact_broken != self.broken.len() || self.fact_q.len() != self.q.len() {
            self.fact_stale = true;
            return;
        }
        let (radius, mass) = (self.elem_radius.clone(), self.elem_mass.clone());
        self.elem_radius.copy_from_slice(&self.fact_radius);
        self.elem_mass.copy_from_slice(&self.fact_mass);
        self.recompute_mechanics();
        let (mut x, mut q) = (self.x.clone(), self.fact_q.clone());
        let inv_h2 = self.fact_inv_h2;
        self.direct_solve(&mut x, &mut q, None, inv_h2, true);
        self.elem_radius = radius;
        self.elem_mass = mass;
        self.recompute_mechanics();
    }

    /// True when some element turned more than `refactor_angle` since the last factorisation.
    fn turned_since_factorisation(&self) -> bool {
        let cos_half = (0.5 * self.refactor_angle).cos();
        self.q.par_iter().zip(self.fact_q.par_iter()).with_min_len(PAR_GRAIN).any(|(q, f)| q.dot(*f).abs() < cos_half)
    }

    /// Removes element `e`'s joint: it and its subtree fall free.
    pub fn break_joint(&mut self, e: usize) {
        if self.joint_alive[e] {
            self.joint_alive[e] = false;
            self.broken.push(e as u32);
        }
    }

    /// Root-to-tip rotation of element `e` since rest, R_e = q_e·q̄0_e.
    #[inline]
    pub fn rotation(&self, e: usize) -> Quat {
        self.q[e] * self.rest_q[e].conjugate()
    }

    /// The [`Mat3`] of [`RodState::rotation`].
    pub fn rotation_matrix(&self, e: usize) -> Mat3 {
        Mat3::from_quat(self.rotation(e))
    }
}
