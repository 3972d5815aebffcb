//! The `fir` preset ([P17 Fig. 10]): a conifer with a straight monopodial
//! trunk and whorls of near-horizontal, slightly drooping branches that get
//! shorter toward the top (a cone-shaped crown), each carrying branchlets in
//! its own, roughly horizontal plane (the flat sprays of *Abies*), and those
//! carrying a third order where the particle budget allows.

use std::f32::consts::TAU;

use glam::Vec3;

use super::growth::{TooMany, GOLDEN_ANGLE};
use super::rng::{child_key, Rng};
use super::skeleton::{cone_direction, grow_shoot, Bending, Branch, Skeleton, MIN_BRANCH_LENGTH};

/// Height of the lowest whorl as a fraction of the tree height (the clear bole).
const CROWN_BASE: f32 = 0.12;
/// Whorls per tree height (one whorl per year of height growth, ~0.3 m here).
const WHORLS: f32 = 15.0;
/// Length of the lowest primary branches as a fraction of the height
/// (crown radius ≈ 0.3 H, a slender fir crown).
const PRIMARY_LENGTH: f32 = 0.33;
/// Angle of branchlets from their mother axis, radians (≈ 55°).
const BRANCHLET_ANGLE: f32 = 0.96;

/// Grows a fir of height `height` with branchlets every `spacing` metres; fails
/// once more than `cap` branches are made.
pub fn fir(key: u64, height: f32, spacing: f32, cap: usize) -> Result<Skeleton, TooMany> {
    let mut sk = Skeleton::default();
    let mut rng = Rng::derive(key, 0);
    let trunk = grow_shoot(Vec3::ZERO, Vec3::Y, height, 12, Bending { tropism: Vec3::ZERO, wobble: 0.008 }, &mut rng);
    sk.push(Branch::new(None, 0.0, trunk, 0));
    let min_len = (0.5 * spacing).max(MIN_BRANCH_LENGTH);
    let base = CROWN_BASE * height;
    let w = height / WHORLS;
    let whorls = ((0.95 * height - base) / w).ceil().max(1.0) as u64;
    for wi in 0..whorls {
        let mut wr = Rng::derive(key, wi + 1);
        let y = base + (wi as f32 + wr.range(-0.15, 0.15)) * w;
        let t = ((y - base) / (height - base)).clamp(0.0, 1.0);
        let k = wr.int(4, 6);
        let az0 = wi as f32 * GOLDEN_ANGLE;
        for j in 0..k {
            let bkey = child_key(key, (wi + 1) * 64 + u64::from(j));
            let mut br = Rng::derive(bkey, 0);
            let phi = az0 + j as f32 * TAU / k as f32 + br.range(-0.25, 0.25);
            // Elevation above the horizontal: lower branches droop, upper ones rise a little.
            let elev = (-0.12 + 0.40 * t) * br.range(0.8, 1.2);
            let dir = Vec3::new(phi.cos() * elev.cos(), elev.sin(), phi.sin() * elev.cos());
            let len = (PRIMARY_LENGTH * height * (1.0 - t).powf(0.95) * br.range(0.85, 1.15)).max(0.04 * height);
            let bend = Bending { tropism: Vec3::Y * -(0.2 + 0.2 * (1.0 - t)), wobble: 0.02 };
            let trunk = &sk.branches[0];
            let start = trunk.point_at(y);
            let pts = grow_shoot(start, dir, len, 6, bend, &mut br);
            let id = sk.push(Branch::new(Some(0), y, pts, 1));
            branchlets(&mut sk, id, bkey, spacing, min_len, cap)?;
        }
    }
    if sk.branches.len() > cap {
        return Err(TooMany);
    }
    Ok(sk)
}

/// Flat sprays: branchlets alternating left and right of branch `id` in its
/// horizontal plane, shortening toward the tip; one more order on them.
fn branchlets(sk: &mut Skeleton, id: usize, key: u64, spacing: f32, min_len: f32, cap: usize) -> Result<(), TooMany> {
    let mut stack = vec![(id, key)];
    while let Some((id, key)) = stack.pop() {
        if sk.branches.len() > cap {
            return Err(TooMany);
        }
        let order = sk.branches[id].order;
        if order >= 3 {
            continue;
        }
        let mut rng = Rng::derive(key, 1);
        let len = sk.branches[id].length();
        let (ratio, cap_frac) = if order == 1 { (0.55, 0.38) } else { (0.6, 0.45) };
        let mut s = 0.12 * len + spacing * rng.range(0.3, 1.0);
        let mut m = 0u64;
        while s < 0.92 * len {
            let l = (ratio * (len - s)).min(cap_frac * len) * rng.range(0.85, 1.15);
            if l >= min_len {
                let b = &sk.branches[id];
                let side = if m.is_multiple_of(2) { 0.0 } else { std::f32::consts::PI };
                // A little below the branch plane: sprays hang slightly.
                let tilt = -0.08 * if side == 0.0 { 1.0 } else { -1.0 };
                let dir = cone_direction(b.direction_at(s), BRANCHLET_ANGLE * rng.range(0.85, 1.15), side + tilt);
                let start = b.point_at(s);
                let ckey = child_key(key, m + 1);
                let mut cr = Rng::derive(ckey, 0);
                let bend = Bending { tropism: Vec3::Y * -0.3, wobble: 0.03 };
                let pts = grow_shoot(start, dir, l, 3, bend, &mut cr);
                let c = sk.push(Branch::new(Some(id), s, pts, order + 1));
                stack.push((c, ckey));
            }
            s += spacing * rng.range(0.75, 1.25);
            m += 1;
        }
    }
    Ok(())
}
