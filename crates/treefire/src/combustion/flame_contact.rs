//! Flame contact along the bark: the sub-grid part of flame spread.
//!
//! A flame sheet clings to the wood above a burning spot and heats it; that
//! is why "flames follow the inverse gravity direction and cover the stick"
//! ([P17 §8.1.1]) and a vertical stick burns faster than a skewed one. A
//! 5–10 cm fire grid cannot resolve a millimetre flame sheet, so we carry the
//! flame along the surface graph instead: each element's *flame exposure* is
//! its own flaming fraction or the exposure of a neighbour below it, decayed
//! over the distance between them as exp(−d / (L_f·cos θ)), θ the angle of
//! the step from straight up. Up a vertical branch the exposure reaches one
//! flame length L_f; up a branch tilted 60° from vertical half as far;
//! sideways and downward not at all. One relaxation sweep per frame moves the
//! front one element per frame, far faster than the wood heats, and the decay
//! depends on distance only, so the result does not depend on the mesh.
// Departure from [P17]: the paper spreads fire along the surface only by
// heat diffusion (a∇²T_s, a ≈ 1e-8 m² s⁻¹, millimetres per minute) and
// through the coarse fluid; neither carries a flame up a thin stick.

use glam::Vec3;
use rayon::prelude::*;

/// Elements per rayon task of the sweep.
const GRAIN: usize = 4096;

/// Decay factor of flame exposure from an element at `from` to one at `to`:
/// exp(−d / (L_f·cos θ)) for an upward step, 0 for sideways or downward.
#[inline]
pub fn contact_factor(from: Vec3, to: Vec3, flame_length: f32) -> f32 {
    let d = to - from;
    let len = d.length();
    if len <= 0.0 {
        return 1.0;
    }
    let cos_up = d.y / len;
    if cos_up <= 1e-3 || flame_length <= 0.0 {
        return 0.0;
    }
    (-len / (flame_length * cos_up)).exp()
}

/// One sweep: `out[i] = max(flame[i], max_j prev[j]·contact_factor(x_j, x_i))`
/// over the surface neighbours j of i (CSR `start`, `neighbor`).
/// (Never inlined, so that profilers see it as a kernel of its own.)
#[inline(never)]
pub fn spread_exposure(
    start: &[u32],
    neighbor: &[u32],
    centres: &[Vec3],
    flame: &[f32],
    prev: &[f32],
    flame_length: f32,
    out: &mut [f32],
) {
    let n = out.len();
    assert!(start.len() == n + 1 && centres.len() == n && flame.len() == n && prev.len() == n);
    out.par_chunks_mut(GRAIN).enumerate().for_each(|(c, out)| {
        let lo = c * GRAIN;
        for (i, o) in (lo..).zip(out.iter_mut()) {
            let mut e = flame[i];
            let xi = centres[i];
            for &j in &neighbor[start[i] as usize..start[i + 1] as usize] {
                let j = j as usize;
                if prev[j] > e {
                    e = e.max(prev[j] * contact_factor(centres[j], xi, flame_length));
                }
            }
            *o = e.min(1.0);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flames_climb_but_do_not_spread_down_or_sideways() {
        let l = 0.1;
        let up = contact_factor(Vec3::ZERO, Vec3::new(0.0, 0.01, 0.0), l);
        assert!((up - (-0.1f32).exp()).abs() < 1e-6);
        let tilted = contact_factor(Vec3::ZERO, Vec3::new(0.01 * 0.866, 0.005, 0.0), l);
        assert!(tilted < up && tilted > 0.0);
        assert_eq!(contact_factor(Vec3::ZERO, Vec3::new(0.01, 0.0, 0.0), l), 0.0);
        assert_eq!(contact_factor(Vec3::ZERO, Vec3::new(0.0, -0.01, 0.0), l), 0.0);
    }

    #[test]
    fn exposure_along_a_chain_is_mesh_independent() {
        // A vertical chain of n elements over 0.1 m, flame at the bottom.
        let reach = |n: usize| {
            let centres: Vec<Vec3> = (0..n).map(|i| Vec3::new(0.0, 0.1 * i as f32 / (n - 1) as f32, 0.0)).collect();
            let mut start = vec![0u32];
            let mut neighbor = Vec::new();
            for i in 0..n {
                if i > 0 {
                    neighbor.push(i as u32 - 1);
                }
                if i + 1 < n {
                    neighbor.push(i as u32 + 1);
                }
                start.push(neighbor.len() as u32);
            }
            let mut flame = vec![0.0; n];
            flame[0] = 1.0;
            let mut e = flame.clone();
            let mut next = vec![0.0; n];
            for _ in 0..n {
                spread_exposure(&start, &neighbor, &centres, &flame, &e, 0.1, &mut next);
                std::mem::swap(&mut e, &mut next);
            }
            e[n - 1]
        };
        let (a, b) = (reach(11), reach(101));
        assert!((a - (-1.0f32).exp()).abs() < 1e-4, "{a}");
        assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    }
}
