//! Runs of consecutive skinned items bound alike (same rod element, particles and
//! weights: the vertices of one ring, the surface elements of one half element), so
//! that the skinning loops ([`super::skin`]) fetch an element's rotation, particles and
//! weights once per run instead of once per item and stream only the rest positions.
//! The per-item arithmetic is unchanged, so the results are bit for bit those of
//! skinning every item on its own.

use glam::Vec3;
use rayon::prelude::*;

/// Runs of a list of skinned items (built once per mesh).
#[derive(Debug, Clone, Default)]
pub struct SkinRuns {
    /// First item of each run, then the item count.
    start: Vec<u32>,
    /// Rod element of each run.
    element: Vec<u32>,
    /// Particles [a, b] of each run.
    particle: Vec<[u32; 2]>,
    /// Weights [w_a, w_b] of each run.
    weight: Vec<[f32; 2]>,
}

/// One run as the skinning loops see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// Rod element.
    pub element: usize,
    /// Particles [a, b].
    pub particle: [usize; 2],
    /// Weights [w_a, w_b].
    pub weight: [f32; 2],
}

impl SkinRuns {
    /// Runs of the `n` items whose element, particles and weights are `element(i)`,
    /// `particle(i)`, `weight(i)` (weights compared bit for bit).
    pub fn new(
        n: usize,
        element: impl Fn(usize) -> u32,
        particle: impl Fn(usize) -> [u32; 2],
        weight: impl Fn(usize) -> [f32; 2],
    ) -> Self {
        let mut runs = SkinRuns::default();
        let bits = |w: [f32; 2]| w.map(f32::to_bits);
        for i in 0..n {
            let (e, p, w) = (element(i), particle(i), weight(i));
            let same = runs.element.last() == Some(&e)
                && runs.particle.last() == Some(&p)
                && runs.weight.last().map(|&l| bits(l)) == Some(bits(w));
            if !same {
                runs.start.push(i as u32);
                runs.element.push(e);
                runs.particle.push(p);
                runs.weight.push(w);
            }
        }
        runs.start.push(n as u32);
        runs
    }

    /// Number of items covered.
    pub fn item_count(&self) -> usize {
        self.start.last().map_or(0, |&n| n as usize)
    }

    fn run(&self, r: usize) -> Run {
        let [a, b] = self.particle[r];
        Run { element: self.element[r] as usize, particle: [a as usize, b as usize], weight: self.weight[r] }
    }

    /// Calls `f(run, first, out_part)` in parallel, in tasks of about `grain` items, for
    /// every run piece: `out_part` = `out[first..first + out_part.len()]`, all items of
    /// `run`. `out` holds one entry per item.
    pub fn for_each_piece(&self, out: &mut [Vec3], grain: usize, f: impl Fn(Run, usize, &mut [Vec3]) + Sync) {
        debug_assert_eq!(out.len(), self.item_count());
        let grain = grain.max(1);
        out.par_chunks_mut(grain).enumerate().for_each(|(c, chunk)| {
            let lo = c * grain;
            let hi = lo + chunk.len();
            let mut r = self.start.partition_point(|&s| s as usize <= lo) - 1;
            let mut i = lo;
            while i < hi {
                let end = (self.start[r + 1] as usize).min(hi);
                f(self.run(r), i, &mut chunk[i - lo..end - lo]);
                i = end;
                r += 1;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_cover_every_item_once_with_its_own_binding() {
        let element = [0u32, 0, 0, 1, 1, 2, 2, 2, 2, 0];
        let weight = |i: usize| [if i == 2 { 0.5 } else { 1.0 }, 0.0];
        let runs = SkinRuns::new(element.len(), |i| element[i], |i| [element[i], element[i] + 1], weight);
        assert_eq!(runs.element.len(), 5); // [0, 1], [2] (other weight), [3, 4], [5..=8], [9]
        for grain in [1, 2, 3, 4, 100] {
            let mut out = vec![Vec3::splat(-1.0); element.len()];
            runs.for_each_piece(&mut out, grain, |run, first, part| {
                for (k, o) in part.iter_mut().enumerate() {
                    let i = first + k;
                    assert_eq!(run.element, element[i] as usize);
                    assert_eq!(run.particle, [element[i] as usize, element[i] as usize + 1]);
                    assert_eq!(run.weight, weight(i));
                    assert_eq!(o.x, -1.0, "item {i} visited twice");
                    *o = Vec3::splat(i as f32);
                }
            });
            assert!(out.iter().enumerate().all(|(i, o)| o.x == i as f32), "grain {grain}");
        }
    }
}
