//! Burnt state → mechanics ([P17 §6.3.2]: "the mass loss caused by the
//! combustion influences the stiffness of a branch").
//!
//! Per rod element, over its lateral surface elements:
//! - radius r = r0 − Σ A0·(H0 − H) / Σ A0: the bark surface recedes by the mean
//!   depth of pyrolysed wood, so the virgin-wood core that is left carries the
//!   load (stiffness E·I ∝ r⁴ falls fast);
//! - mass m = m0 · ΣM / ΣM0: the element weighs what its surface elements still hold.
//!
//! Per particle, ΣM and ΣM0 of the surface elements nearest to it feed [P17 Eq. 15].

use rayon::prelude::*;

use crate::combustion::SurfaceState;
use crate::mesh::char_deformation::set_flags;
use crate::mesh::{ElementKind, SurfaceElements};
use crate::rod::RodState;

/// Rod elements or particles per rayon task.
const GRAIN: usize = 1024;

/// Which surface elements belong to each rod element or particle (CSR, ascending),
/// so that every sum is gathered in the order of a serial loop over the surface.
#[derive(Debug, Clone, Default)]
struct Groups {
    start: Vec<u32>,
    item: Vec<u32>,
}

impl Groups {
    /// Surface element i goes to group `key[i]` when `keep(i)`.
    fn new(key: &[u32], groups: usize, keep: impl Fn(usize) -> bool) -> Self {
        let mut start = vec![0u32; groups + 1];
        for (i, &k) in key.iter().enumerate() {
            if keep(i) && (k as usize) < groups {
                start[k as usize + 1] += 1;
            }
        }
        for g in 0..groups {
            start[g + 1] += start[g];
        }
        let mut fill = start.clone();
        let mut item = vec![0u32; start[groups] as usize];
        for (i, &k) in key.iter().enumerate() {
            if keep(i) && (k as usize) < groups {
                item[fill[k as usize] as usize] = i as u32;
                fill[k as usize] += 1;
            }
        }
        Groups { start, item }
    }

    fn of(&self, g: usize) -> &[u32] {
        &self.item[self.start[g] as usize..self.start[g + 1] as usize]
    }
}

/// Scratch and per-particle sums, allocated once per tree.
///
/// The sums of a rod element or particle depend on M and H of its surface elements
/// only (M0, A0, H0 are fixed), so each frame recomputes just the groups holding a
/// surface element whose M or H changed (bit for bit) since the last frame: the same
/// values as summing everything, at the cost of one streaming comparison.
#[derive(Debug, Clone, Default)]
pub struct BurntMechanics {
    /// Lateral surface elements of each rod element.
    by_element: Groups,
    /// Surface elements of each particle.
    by_particle: Groups,
    radius: Vec<f32>,
    mass: Vec<f32>,
    /// ΣM of each particle's surface elements, kg.
    pub particle_m: Vec<f32>,
    /// ΣM0 of each particle's surface elements, kg.
    pub particle_m0: Vec<f32>,
    /// M and H of every surface element when last summed.
    seen_m: Vec<f32>,
    seen_h: Vec<f32>,
    /// Per surface element: M or H changed in this frame (scratch).
    changed: Vec<bool>,
    /// Rod elements and particles to re-sum (scratch, all false between frames).
    element_dirty: Vec<bool>,
    particle_dirty: Vec<bool>,
    /// Re-sum everything at the next [`BurntMechanics::apply`].
    all: bool,
}

impl BurntMechanics {
    /// Buffers for the surface elements `surface`, `elements` rod elements and `particles` particles.
    pub fn new(surface: &SurfaceElements, elements: usize, particles: usize) -> Self {
        let n = surface.len();
        BurntMechanics {
            by_element: Groups::new(&surface.element, elements, |i| surface.kind[i] == ElementKind::Lateral),
            by_particle: Groups::new(&surface.particle, particles, |_| true),
            radius: vec![0.0; elements],
            mass: vec![0.0; elements],
            particle_m: vec![0.0; particles],
            particle_m0: vec![0.0; particles],
            seen_m: vec![0.0; n],
            seen_h: vec![0.0; n],
            changed: vec![false; n],
            element_dirty: vec![false; elements],
            particle_dirty: vec![false; particles],
            all: true,
        }
    }

    /// The next [`BurntMechanics::apply`] re-sums every group (after the surface state
    /// was replaced wholesale, e.g. by a checkpoint restore).
    pub fn invalidate(&mut self) {
        self.all = true;
    }

    /// Updates the rods' element radii and masses from the surface state
    /// (`elements` must be the surface elements given to [`BurntMechanics::new`]).
    pub fn apply(&mut self, surface: &SurfaceState, elements: &SurfaceElements, rods: &mut RodState) {
        self.mark_changed(surface, elements);
        let all = self.all;
        let by_particle = &self.by_particle;
        (&mut self.particle_m[..], &mut self.particle_m0[..], &mut self.particle_dirty[..])
            .into_par_iter()
            .enumerate()
            .with_min_len(GRAIN)
            .for_each(|(p, (pm, pm0, dirty))| {
                if !(all || *dirty) {
                    return;
                }
                *dirty = false;
                let (mut m, mut m0) = (0.0f32, 0.0f32);
                for &i in by_particle.of(p) {
                    m += surface.m[i as usize];
                    m0 += surface.m0[i as usize];
                }
                (*pm, *pm0) = (m, m0);
            });
        let (by_element, r): (&Groups, &RodState) = (&self.by_element, rods);
        (&mut self.radius[..], &mut self.mass[..], &mut self.element_dirty[..])
            .into_par_iter()
            .enumerate()
            .with_min_len(GRAIN)
            .for_each(|(e, (radius, mass, dirty))| {
                if !(all || *dirty) {
                    return;
                }
                *dirty = false;
                let (mut sm, mut sm0, mut loss, mut sa0) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
                for &i in by_element.of(e) {
                    let i = i as usize;
                    sm += surface.m[i] as f64;
                    sm0 += surface.m0[i] as f64;
                    let a0 = surface.a0[i] as f64;
                    loss += a0 * (surface.h0[i] - surface.h[i]).max(0.0) as f64;
                    sa0 += a0;
                }
                let (r0, m0) = (r.rest_radius[e], r.rest_elem_mass[e]);
                let loss = if sa0 > 0.0 { (loss / sa0) as f32 } else { 0.0 };
                let frac = if sm0 > 0.0 { (sm / sm0) as f32 } else { 1.0 };
                *radius = remaining_radius(r0, loss);
                *mass = m0 * frac;
            });
        self.all = false;
        rods.set_burnt(&self.radius, &self.mass);
    }

    /// Compares M and H with the last frame's and marks the rod elements and
    /// particles of every surface element that changed.
    fn mark_changed(&mut self, surface: &SurfaceState, elements: &SurfaceElements) {
        (&mut self.seen_m[..], &mut self.seen_h[..], &mut self.changed[..], &surface.m[..], &surface.h[..])
            .into_par_iter()
            .with_min_len(8 * GRAIN)
            .for_each(|(sm, sh, c, &m, &h)| {
                *c = m.to_bits() != sm.to_bits() || h.to_bits() != sh.to_bits();
                (*sm, *sh) = (m, h);
            });
        if self.all {
            return;
        }
        let (ne, np) = (self.element_dirty.len(), self.particle_dirty.len());
        for i in set_flags(&self.changed) {
            let (e, p) = (elements.element[i] as usize, elements.particle[i] as usize);
            if e < ne {
                self.element_dirty[e] = true;
            }
            if p < np {
                self.particle_dirty[p] = true;
            }
        }
    }
}

/// Radius of the virgin-wood core after the surface receded by `loss` (m) from `r0` (m).
#[inline]
pub fn remaining_radius(r0: f32, loss: f32) -> f32 {
    (r0 - loss).max(0.0)
}
