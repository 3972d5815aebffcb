//! Tree-structured direct solve of one XPBD substep (\[B96\], "Linear-time
//! dynamics using Lagrange multipliers"; applied to stiff rods by Deul et al.
//! 2018, "Direct position-based solver for stiff rods").
//!
//! Departure from \[KS16\]: \[KS16\] projects the constraints one by one
//! (Gauss–Seidel). For wood (E ≈ 8 GPa) that converges far too slowly: a 1 m,
//! 20-element cantilever sagged 7–190× more than beam theory at 10–40 substeps
//! with one sweep each (measured, docs/physics.md "Rod dynamics"). Instead every
//! substep solves the linearised XPBD system of all constraints at once,
//!
//! ```text
//! [ M   Jᵀ ] [ Δx ]   [  0 ]
//! [ J  −α̃  ] [ −Δλ] = [ −C ],   α̃ = α/Δt²,
//! ```
//!
//! exactly. Each element e owns a 6-DoF "body" (its child particle x_b and the
//! rotation vector of its quaternion q_e) and one 6-row "joint" to its parent
//! element (or to the ground for elements leaving the pinned root): the
//! stretch–shear constraint C = R_eᵀ((x_b − x_a)/l − d3) ([KS16 Eq. 31], material
//! frame) and the bend–twist constraint C = Ω − Ω0 ([KS16 Eq. 29]). Since x_a is
//! the parent element's particle, bodies and joints form a tree, and block
//! elimination from the tips to the root has no fill-in: O(n) per substep.
//!
//! Parallelism: the tree is cut into "tasks" (subtrees of at most ~1/16 of the
//! elements, plus the "top" that holds every larger subtree's root). Tasks are
//! eliminated in parallel (rayon), then the top serially; back substitution runs
//! the other way. The result is the same as the serial elimination (the same
//! operations on each block, in the same order within a subtree).
#![allow(clippy::needless_range_loop)]

use glam::{DMat3, DQuat, DVec3, Mat3, Quat, Vec3};
use rayon::prelude::*;

use super::bend_twist::bend_twist_violation;
use super::block6::{
    block, from_blocks, from_blocks4, mul, mul_sym, mul_vf, pack_sym, spd_inverse, to32, M6f, S6f, V6f, M6, ZERO6,
};
use super::stretch_shear::stretch_shear_violation;

/// Marks "no parent element" (the joint connects to the ground).
pub const GROUND: u32 = u32::MAX;

/// Inputs of one substep solve, borrowed from the rod state.
pub struct SolveInput<'a> {
    /// Particle positions (updated).
    pub x: &'a mut [Vec3],
    /// Element orientations (updated).
    pub q: &'a mut [Quat],
    /// Particle masses, kg.
    pub mass: &'a [f32],
    /// Element rotational inertia, kg m².
    pub inertia: &'a [f32],
    /// First particle of each element.
    pub elem_a: &'a [u32],
    /// Second particle (the one the element's body owns).
    pub elem_b: &'a [u32],
    /// Rest length, m.
    pub rest_length: &'a [f32],
    /// Parent element of each element's joint, or [`GROUND`].
    pub parent: &'a [u32],
    /// Frame of the ground for root joints (the element's rest orientation).
    pub ground_q: &'a [Quat],
    /// Joint alive (false once broken).
    pub alive: &'a [bool],
    /// Stress-free Darboux vector of each joint.
    pub darboux: &'a [Vec3],
    /// Stretch–shear compliance [shear, stretch], (N m)⁻¹.
    pub ss_alpha: &'a [[f32; 2]],
    /// Bend–twist compliance [bend, twist], (N m)⁻¹.
    pub bt_alpha: &'a [[f32; 2]],
    /// The user's grab: (element whose particle is pulled, target, compliance α in m N⁻¹).
    pub grab: Option<(usize, Vec3, f32)>,
}

/// Per-element blocks of the elimination, f32: what every substep streams.
#[derive(Debug, Clone, Copy)]
struct Slot {
    /// Jacobian blocks: J_self = [[a, s], [0, bj]], J_parent = −[[a, 0], [0, bj]] with
    /// a = R_eᵀ/l and s = [e3]×·R_eᵀ; stored as `rt` = R_eᵀ, `inv_l` = 1/l and `bj`.
    rt: Mat3,
    bj: Mat3,
    inv_l: f32,
    /// D_body⁻¹ and (−D_joint)⁻¹ (computed in f64; symmetric, packed).
    dinv_body: S6f,
    ndinv_joint: S6f,
    /// P = K·L with K = D_body⁻¹·J_selfᵀ and L = ND⁻¹·J_p: back substitution is
    /// x_b = w − P·x_p.
    p_back: M6f,
    y_body: V6f,
    /// w = t + K·u of the elimination (t = D_body⁻¹·y_body, u = ND⁻¹·y_joint).
    w_body: V6f,
    x_body: V6f,
}

impl Default for Slot {
    fn default() -> Self {
        Slot {
            rt: Mat3::ZERO,
            bj: Mat3::ZERO,
            inv_l: 0.0,
            dinv_body: [0.0; 21],
            ndinv_joint: [0.0; 21],
            p_back: [[0.0; 6]; 6],
            y_body: [0.0; 6],
            w_body: [0.0; 6],
            x_body: [0.0; 6],
        }
    }
}

/// A subtree eliminated by one thread: its elements in descending order.
#[derive(Debug, Clone, Default)]
struct Task {
    elems: Vec<u32>,
    /// Index (in `elems`) of each element's parent, or `u32::MAX` when it lies outside.
    local_parent: Vec<u32>,
    slots: Vec<Slot>,
    /// Accumulated Schur complements of the bodies (f64), used by the factorisation only.
    acc: Vec<M6>,
    /// What the task's root pushes to its parent in the top (block only at a factorisation).
    out_acc: M6,
    out_y: V6f,
}

/// Scratch of the direct solve, allocated once per tree.
#[derive(Debug, Clone, Default)]
pub struct DirectSolver {
    tasks: Vec<Task>,
    top: Task,
    /// (task, index in task) of each element; task `usize::MAX` = top.
    where_: Vec<(u32, u32)>,
}

const TOP: u32 = u32::MAX;
const OUTSIDE: u32 = u32::MAX;

fn mat3_of(q: Quat) -> DMat3 {
    DMat3::from_quat(DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64))
}

fn skew(v: DVec3) -> DMat3 {
    DMat3::from_cols(DVec3::new(0.0, v.z, -v.y), DVec3::new(-v.z, 0.0, v.x), DVec3::new(v.y, -v.x, 0.0))
}

#[inline(always)]
fn f3(v: &V6f, k: usize) -> Vec3 {
    Vec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2])
}

#[inline(always)]
fn f6(a: Vec3, b: Vec3) -> V6f {
    [a.x, a.y, a.z, b.x, b.y, b.z]
}

/// ∂Ω/∂θ_c = B·R_pᵀ with B = ½(s·I − \[Ω\]×), w = (Ω, s) = q̄_p·q_c ([KS16 Eq. 29] differentiated
/// for a world-frame rotation δθ of q_c; the parent gets −B·R_pᵀ).
/// When w's scalar part is negative, Ω is taken from −w (see `bend_twist_violation`), and so is B.
pub fn darboux_jacobian(q_p: Quat, q_c: Quat) -> DMat3 {
    let w = q_p.conjugate() * q_c;
    let w = if w.w < 0.0 { -w } else { w };
    let omega = DVec3::new(w.x as f64, w.y as f64, w.z as f64);
    let b = (DMat3::from_diagonal(DVec3::splat(w.w as f64)) - skew(omega)) * 0.5;
    b * mat3_of(q_p).transpose()
}

impl Task {
    fn new(elems: Vec<u32>, index: &[(u32, u32)], me: u32, parent: &[u32]) -> Self {
        let local_parent = elems
            .iter()
            .map(|&e| match parent[e as usize] {
                GROUND => OUTSIDE,
                p if index[p as usize].0 == me => index[p as usize].1,
                _ => OUTSIDE,
            })
            .collect();
        let slots = vec![Slot::default(); elems.len()];
        let acc = vec![ZERO6; elems.len()];
        Task { elems, local_parent, slots, acc, out_acc: ZERO6, out_y: [0.0; 6] }
    }

    /// Clears what the children push up (the blocks only at a factorisation).
    fn clear(&mut self, refactor: bool) {
        if refactor {
            self.acc.iter_mut().for_each(|a| *a = ZERO6);
        }
        self.slots.iter_mut().for_each(|sl| sl.y_body = [0.0; 6]);
    }

    /// Factor and forward substitution over this task's elements (tips first); what
    /// leaves the task (its root's push to a parent outside) goes to `out_acc`, `out_y`.
    fn eliminate(&mut self, s: &SolveInput<'_>, inv_h2: f64, refactor: bool) {
        self.out_acc = ZERO6;
        self.out_y = [0.0; 6];
        let mut push = ZERO6;
        for k in 0..self.elems.len() {
            let e = self.elems[k] as usize;
            let lp = self.local_parent[k];
            let blocks = refactor.then_some((&self.acc[k], &mut push));
            let (pushed, push_y) = eliminate_one(&mut self.slots[k], blocks, e, s, inv_h2);
            if lp != OUTSIDE {
                let p = lp as usize;
                if pushed {
                    add6(&mut self.acc[p], &push);
                }
                add6f(&mut self.slots[p].y_body, &push_y);
            } else if s.parent[e] != GROUND && s.alive[e] {
                if pushed {
                    self.out_acc = push;
                }
                self.out_y = push_y;
            }
        }
    }

    /// Back substitution (root of the task first); `outside` gives x_body of parents in other tasks.
    fn back(&mut self, s: &SolveInput<'_>, outside: impl Fn(usize) -> V6f) {
        for k in (0..self.elems.len()).rev() {
            let e = self.elems[k] as usize;
            let sl = &self.slots[k];
            let xb = if !s.alive[e] || s.parent[e] == GROUND {
                sl.w_body
            } else {
                let xp = match self.local_parent[k] {
                    OUTSIDE => outside(s.parent[e] as usize),
                    lp => self.slots[lp as usize].x_body,
                };
                let px = mul_vf(&sl.p_back, &xp);
                std::array::from_fn(|i| sl.w_body[i] - px[i])
            };
            self.slots[k].x_body = xb;
        }
    }
}

#[inline(always)]
fn add6(a: &mut M6, b: &M6) {
    for i in 0..6 {
        for j in 0..6 {
            a[i][j] += b[i][j];
        }
    }
}

#[inline(always)]
fn add6f(a: &mut V6f, b: &V6f) {
    for i in 0..6 {
        a[i] += b[i];
    }
}

/// Eliminates body and joint of element `e`. With `refactor` = (the Schur
/// complements its children pushed, `push`) it factorises and returns whether a
/// block for the parent body was written to `push`; it always returns the
/// right-hand side for the parent. Without `refactor` the blocks of the last factorisation are reused
/// and only the right-hand side (the constraint values at the current positions)
/// is eliminated: a chord-Newton step.
fn eliminate_one(
    sl: &mut Slot,
    refactor: Option<(&M6, &mut M6)>,
    e: usize,
    s: &SolveInput<'_>,
    inv_h2: f64,
) -> (bool, V6f) {
    let (b, mut k_grab) = (s.elem_b[e] as usize, 0.0);
    // The grab C = x_b − target is a leaf joint on this body: eliminating it adds
    // I/α̃ to the position block and −C/α̃ to the right-hand side.
    if let Some((ge, target, alpha)) = s.grab {
        if ge == e {
            k_grab = 1.0 / (alpha as f64 * inv_h2).max(1e-12);
            let c = (s.x[b] - target).as_dvec3();
            for k in 0..3 {
                sl.y_body[k] -= (c[k] * k_grab) as f32;
            }
        }
    }
    let pushed = match refactor {
        Some((acc, push)) => factor(sl, acc, push, e, s, inv_h2, k_grab),
        None => false,
    };
    (pushed, eliminate_rhs(sl, e, s))
}

/// Constraint values of element e's joint: stretch–shear in the material frame,
/// bend–twist in the parent's; and the parent's frame.
#[inline(always)]
fn joint_values(e: usize, s: &SolveInput<'_>) -> (Vec3, Vec3, Quat) {
    let (a, b) = (s.elem_a[e] as usize, s.elem_b[e] as usize);
    let pe = s.parent[e];
    let q_e = s.q[e];
    let q_p = if pe == GROUND { s.ground_q[e] } else { s.q[pe as usize] };
    let css = q_e.conjugate() * stretch_shear_violation(s.x[a], s.x[b], q_e, s.rest_length[e]);
    let cbt = bend_twist_violation(q_p, q_e, s.darboux[e]);
    (css, cbt, q_p)
}

/// Forward substitution of one element with the stored blocks and the current
/// constraint values: t = D⁻¹·y_b, y_j = −C − J_self·t, u = ND⁻¹·y_j,
/// w = t + D⁻¹·J_selfᵀ·u; returns J_pᵀ·u for the parent body.
#[inline(never)]
fn eliminate_rhs(sl: &mut Slot, e: usize, s: &SolveInput<'_>) -> V6f {
    let t = mul_sym(&sl.dinv_body, &sl.y_body);
    if !s.alive[e] {
        sl.w_body = t;
        return [0.0; 6];
    }
    let (css, cbt, _) = joint_values(e, s);
    let (rt, bj, inv_l) = (sl.rt, sl.bj, sl.inv_l);
    let (t1, t2) = (f3(&t, 0), f3(&t, 1));
    // J_self·t = [a·t1 + s·t2, bj·t2], s·v = e3 × (R_eᵀ·v).
    let j1 = rt * t1 * inv_l + Vec3::Z.cross(rt * t2);
    let yj = f6(-css - j1, -cbt - bj * t2);
    let u = mul_sym(&sl.ndinv_joint, &yj);
    let (u1, u2) = (f3(&u, 0), f3(&u, 1));
    // J_selfᵀ·u = [aᵀ·u1, sᵀ·u1 + bjᵀ·u2], sᵀ·v = R_e·(v × e3).
    let at_u1 = rt.transpose() * u1 * inv_l;
    let bt_u2 = bj.transpose() * u2;
    let jtu = f6(at_u1, rt.transpose() * u1.cross(Vec3::Z) + bt_u2);
    let ku = mul_sym(&sl.dinv_body, &jtu);
    sl.w_body = std::array::from_fn(|i| t[i] + ku[i]);
    if s.parent[e] == GROUND {
        return [0.0; 6];
    }
    // J_pᵀ·u with J_p = −diag(a, bj).
    f6(-at_u1, -bt_u2)
}

/// Factorisation of one element: new Jacobians, D⁻¹, ND⁻¹, P and the Schur
/// complement J_pᵀ·ND⁻¹·J_p for the parent, written to `push` (false when there is
/// none: broken joint or ground). Computed in f64, stored in f32.
#[inline(never)]
fn factor(sl: &mut Slot, acc: &M6, push: &mut M6, e: usize, s: &SolveInput<'_>, inv_h2: f64, k_grab: f64) -> bool {
    let b = s.elem_b[e] as usize;
    let mut d = *acc;
    let (m, inertia) = (s.mass[b] as f64, s.inertia[e] as f64);
    for k in 0..3 {
        d[k][k] += m + k_grab;
        d[k + 3][k + 3] += inertia;
    }
    let dinv = spd_inverse(&d).unwrap_or(ZERO6);
    sl.dinv_body = pack_sym(&dinv);
    if !s.alive[e] {
        sl.p_back = [[0.0; 6]; 6];
        return false;
    }
    let pe = s.parent[e];
    let q_e = s.q[e];
    let q_p = if pe == GROUND { s.ground_q[e] } else { s.q[pe as usize] };
    let rt = mat3_of(q_e).transpose();
    let l = s.rest_length[e] as f64;
    let ja = rt * (1.0 / l);
    let js = skew(DVec3::Z) * rt;
    let jb = darboux_jacobian(q_p, q_e);
    sl.rt = rt.as_mat3();
    sl.bj = jb.as_mat3();
    sl.inv_l = (1.0 / l) as f32;
    // ND = α̃ + J_self·D⁻¹·J_selfᵀ by blocks, D⁻¹ = [[p, q], [qᵀ, r]].
    let (p, q, r) = (block(&dinv, 0, 0), block(&dinv, 0, 1), block(&dinv, 1, 1));
    let u = ja * p + js * q.transpose();
    let v = ja * q + js * r;
    let x = jb * r;
    // K = D⁻¹·J_selfᵀ = [[uᵀ, (bj·qᵀ)ᵀ], [vᵀ, xᵀ]].
    let k_back = from_blocks4(u.transpose(), (jb * q.transpose()).transpose(), v.transpose(), x.transpose());
    let n11 = u * ja.transpose() + v * js.transpose();
    let n12 = v * jb.transpose();
    let n22 = x * jb.transpose();
    let mut nd = from_blocks(n11, n12, n22);
    let [sh, st] = s.ss_alpha[e];
    let [bd, tw] = s.bt_alpha[e];
    let alpha = [sh, sh, st, bd, bd, tw];
    for k in 0..6 {
        nd[k][k] += alpha[k] as f64 * inv_h2;
    }
    let ndinv = spd_inverse(&nd).unwrap_or(ZERO6);
    sl.ndinv_joint = pack_sym(&ndinv);
    if pe == GROUND {
        sl.p_back = [[0.0; 6]; 6];
        return false;
    }
    // L = ND⁻¹·J_p = −[[m11·a, m12·bj], [m12ᵀ·a, m22·bj]]; J_pᵀ·ND⁻¹·J_p = J_pᵀ·L (symmetric).
    let (m11, m12, m22) = (block(&ndinv, 0, 0), block(&ndinv, 0, 1), block(&ndinv, 1, 1));
    let (l11, l12, l22) = (-(m11 * ja), -(m12 * jb), -(m22 * jb));
    let l21 = -(m12.transpose() * ja);
    sl.p_back = to32(&mul(&k_back, &from_blocks4(l11, l12, l21, l22)));
    let at = ja.transpose();
    let bt = jb.transpose();
    let off = -(at * l12);
    *push = from_blocks(-(at * l11), off, -(bt * l22));
    true
}

impl DirectSolver {
    /// Scratch for the elements whose joint parents are `parent` ([`GROUND`] at the root).
    pub fn new(parent: &[u32]) -> Self {
        let ne = parent.len();
        let mut size = vec![1usize; ne];
        for e in (0..ne).rev() {
            if parent[e] != GROUND {
                size[parent[e] as usize] += size[e];
            }
        }
        let limit = (ne / 16).max(64);
        // Task roots: small subtrees whose parent is large (or the ground).
        let mut task_of = vec![TOP; ne];
        let mut roots = Vec::new();
        for e in 0..ne {
            let p = parent[e];
            let parent_task = if p == GROUND { TOP } else { task_of[p as usize] };
            if parent_task != TOP {
                task_of[e] = parent_task;
            } else if size[e] <= limit {
                task_of[e] = roots.len() as u32;
                roots.push(e);
            }
        }
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); roots.len()];
        let mut top = Vec::new();
        for e in (0..ne).rev() {
            match task_of[e] {
                TOP => top.push(e as u32),
                t => lists[t as usize].push(e as u32),
            }
        }
        let mut where_ = vec![(TOP, 0u32); ne];
        for (t, l) in lists.iter().enumerate() {
            for (k, &e) in l.iter().enumerate() {
                where_[e as usize] = (t as u32, k as u32);
            }
        }
        for (k, &e) in top.iter().enumerate() {
            where_[e as usize] = (TOP, k as u32);
        }
        let tasks = lists.into_iter().enumerate().map(|(t, l)| Task::new(l, &where_, t as u32, parent)).collect();
        let top = Task::new(top, &where_, TOP, parent);
        DirectSolver { tasks, top, where_ }
    }

    /// Bytes one solve reads and writes (compulsory-traffic model): every slot twice
    /// (elimination, back substitution) plus the inputs per element (x, q, masses,
    /// topology, compliances, Darboux vector) and the x, q written.
    pub fn bytes_per_solve(&self) -> usize {
        let ne = self.where_.len();
        let per_input = 2 * 12 + 16 + 4 * 4 + 4 * 3 + 12 + 16 + 1 + 12 + 16;
        ne * (2 * std::mem::size_of::<Slot>() + per_input)
    }

    /// Elements in the serial top and in the largest task, and the number of tasks.
    pub fn partition_sizes(&self) -> (usize, usize, usize) {
        let largest = self.tasks.iter().map(|t| t.elems.len()).max().unwrap_or(0);
        (self.top.elems.len(), largest, self.tasks.len())
    }

    fn slot(&self, e: usize) -> &Slot {
        let (t, k) = self.where_[e];
        if t == TOP {
            &self.top.slots[k as usize]
        } else {
            &self.tasks[t as usize].slots[k as usize]
        }
    }

    /// One exact solve of the linearised XPBD system; applies Δx and Δθ.
    /// `inv_h2` is 1/Δt² of the substep.
    ///
    /// With `refactor` false, the factorisation of the last call is reused (its
    /// Jacobians, masses and compliances) and only the constraint values are new.
    pub fn solve(&mut self, s: SolveInput<'_>, inv_h2: f32, refactor: bool) {
        let inv_h2 = inv_h2 as f64;
        self.tasks.par_iter_mut().with_min_len(4).for_each(|t| {
            t.clear(refactor);
            t.eliminate(&s, inv_h2, refactor);
        });
        // The top: its bodies first receive what the task roots push up.
        self.top.clear(refactor);
        for t in &self.tasks {
            // The task's root is its last element.
            let Some(&root) = t.elems.last() else { continue };
            let root = root as usize;
            if s.parent[root] == GROUND || !s.alive[root] {
                continue;
            }
            let k = self.where_[s.parent[root] as usize].1 as usize;
            if refactor {
                add6(&mut self.top.acc[k], &t.out_acc);
            }
            add6f(&mut self.top.slots[k].y_body, &t.out_y);
        }
        self.top.eliminate(&s, inv_h2, refactor);
        self.top.back(&s, |_| [0.0; 6]);
        let top = &self.top;
        let where_ = &self.where_;
        self.tasks.par_iter_mut().with_min_len(4).for_each(|t| {
            t.back(&s, |p| top.slots[where_[p].1 as usize].x_body);
        });
        // Apply: element e moves its particle e + 1 and its quaternion.
        let SolveInput { x, q, .. } = s;
        let this = &*self;
        x[1..].par_iter_mut().zip(q.par_iter_mut()).enumerate().with_min_len(1024).for_each(|(e, (xb, qe))| {
            let d = this.slot(e).x_body;
            *xb += Vec3::new(d[0], d[1], d[2]);
            let w = Quat::from_xyzw(d[3], d[4], d[5], 0.0);
            *qe = (*qe + w * *qe * 0.5).normalize();
        });
    }
}
