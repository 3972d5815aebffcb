//! Trees on the XPBD rods: shape under gravity, settling, wind, breaking and
//! pulling, and a long run with everything on ([P17 §6.3.2]).

use treefire::coupling::apply_drag;
use treefire::glam::Vec3;
use treefire::params::{CombustionParams, RodParams, SimulationParams};
use treefire::rod::{RodRestState, RodState};
use treefire::tree::generate::{generate, GeneratorSpec, Preset};
use treefire::tree::{RawTree, TreeGraph, TreeNode};

const RHO: f32 = 800.0;

fn dt() -> f32 {
    SimulationParams::default().dt
}

fn g() -> Vec3 {
    Vec3::new(0.0, -SimulationParams::default().gravity, 0.0)
}

/// Builder of polyline trees: `branch(from, dir, len, r, n)` adds `n` elements.
struct Builder {
    nodes: Vec<TreeNode>,
    parents: Vec<Option<usize>>,
}

impl Builder {
    fn new(root: Vec3, r: f32) -> Self {
        Builder { nodes: vec![TreeNode { position: root, radius: r }], parents: vec![None] }
    }

    /// Returns the last node of the new branch.
    fn branch(&mut self, from: usize, dir: Vec3, len: f32, r: f32, n: usize) -> usize {
        let start = self.nodes[from].position;
        let mut prev = from;
        for i in 1..=n {
            self.nodes.push(TreeNode { position: start + dir.normalize() * (len * i as f32 / n as f32), radius: r });
            self.parents.push(Some(prev));
            prev = self.nodes.len() - 1;
        }
        prev
    }

    /// The preloaded rods, and the particle of every builder node (the graph
    /// reorders nodes breadth-first).
    fn rods(self, params: &RodParams) -> (RodState, Vec<usize>) {
        let positions: Vec<Vec3> = self.nodes.iter().map(|n| n.position).collect();
        let graph = TreeGraph::from_parents(RawTree { nodes: self.nodes, parents: self.parents, leaves: vec![] })
            .unwrap()
            .graph;
        let s = rods_of(&graph, params);
        let map = positions
            .iter()
            .map(|&p| {
                (0..s.particle_count())
                    .min_by(|&a, &b| s.rest_x[a].distance(p).total_cmp(&s.rest_x[b].distance(p)))
                    .unwrap()
            })
            .collect();
        (s, map)
    }
}

fn rods_of(graph: &TreeGraph, params: &RodParams) -> RodState {
    let mut s = RodState::new(&RodRestState::from_tree(graph, RHO), params, RHO);
    s.preload(g());
    s
}

fn max_displacement(s: &RodState) -> f32 {
    (0..s.particle_count()).map(|i| s.x[i].distance(s.rest_x[i])).fold(0.0, f32::max)
}

fn max_speed(s: &RodState) -> f32 {
    s.v.iter().map(|v| v.length()).fold(0.0, f32::max)
}

fn breaking_step(s: &mut RodState, p: &RodParams) -> usize {
    s.update_strain(p.strain_unit);
    s.break_overstrained(CombustionParams::default().breaking_coefficient, p.strain_unit, None)
}

/// A Y: 1 m trunk (r 3 cm), two 0.8 m branches at ±45° (r 1 cm).
fn y_tree() -> Builder {
    let mut b = Builder::new(Vec3::ZERO, 0.03);
    let top = b.branch(0, Vec3::Y, 1.0, 0.03, 10);
    b.branch(top, Vec3::new(1.0, 1.0, 0.0), 0.8, 0.01, 10);
    b.branch(top, Vec3::new(-1.0, 1.0, 0.2), 0.8, 0.01, 10);
    b
}

#[test]
fn y_tree_holds_its_shape_under_gravity() {
    let p = RodParams::default();
    let (mut s, _) = y_tree().rods(&p);
    let mut unloaded = {
        let b = y_tree();
        let graph =
            TreeGraph::from_parents(RawTree { nodes: b.nodes, parents: b.parents, leaves: vec![] }).unwrap().graph;
        RodState::new(&RodRestState::from_tree(&graph, RHO), &p, RHO)
    };
    for _ in 0..(3.0 / dt()) as usize {
        s.step(dt(), g());
        unloaded.step(dt(), g());
        assert_eq!(breaking_step(&mut s, &p), 0);
    }
    let (d, du) = (max_displacement(&s), max_displacement(&unloaded));
    let worst = (0..s.particle_count())
        .max_by(|&a, &b| s.x[a].distance(s.rest_x[a]).total_cmp(&s.x[b].distance(s.rest_x[b])))
        .unwrap();
    println!("worst particle {worst} at {} moved {}", s.rest_x[worst], s.x[worst] - s.rest_x[worst]);
    println!("max displacement: preloaded {d:.2e} m, without preload {du:.2e} m");
    assert!(d < 1e-3, "{d}");
    assert!(du > 10.0 * d, "the preload is what holds the shape");
}

#[test]
fn generated_fir_settles_without_breaking() {
    let mut spec = GeneratorSpec::new(Preset::Fir, 1);
    spec.particles = Some(9000);
    spec.leaves = Some(0);
    let graph = generate(&spec).unwrap();
    let p = RodParams::default();
    let mut s = rods_of(&graph, &p);
    let mut settled_at = None;
    for f in 0..(5.0 / dt()) as usize {
        s.step(dt(), g());
        assert_eq!(breaking_step(&mut s, &p), 0, "broke at frame {f}");
        if settled_at.is_none() && max_speed(&s) < 1e-3 {
            settled_at = Some(f as f32 * dt());
        }
    }
    println!(
        "{} particles: settled (max speed < 1 mm/s) at {settled_at:?} s; final max speed {:.2e} m/s, max displacement {:.2e} m, max strain {:.2}",
        s.particle_count(),
        max_speed(&s),
        max_displacement(&s),
        s.strain.iter().cloned().fold(0.0, f32::max)
    );
    assert!(max_speed(&s) < 1e-3);
    assert!(s.broken.is_empty());
}

#[test]
fn wind_bends_a_tree_downwind() {
    let p = RodParams::default();
    let mut spec = GeneratorSpec::new(Preset::Deciduous, 3);
    spec.particles = Some(1000);
    spec.leaves = Some(0);
    let graph = generate(&spec).unwrap();
    let mut s = rods_of(&graph, &p);
    for _ in 0..(4.0 / dt()) as usize {
        apply_drag(&mut s, |_| Vec3::new(10.0, 0.0, 0.0), p.air_density, p.drag_coefficient);
        s.step(dt(), g());
    }
    let n = s.particle_count() as f32;
    let mean_dx = (0..s.particle_count()).map(|i| s.x[i].x - s.rest_x[i].x).sum::<f32>() / n;
    let max_dx = (0..s.particle_count()).map(|i| s.x[i].x - s.rest_x[i].x).fold(f32::MIN, f32::max);
    println!("10 m/s wind: mean downwind shift {mean_dx:.4} m, max {max_dx:.4} m");
    assert!(mean_dx > 1e-3, "mean shift {mean_dx}");
    assert!(max_dx > 1e-2);
}

/// Trunk 1 m (r 5 cm) with a 2 m horizontal branch (r 1 cm) at its top.
fn trunk_and_branch() -> (Builder, std::ops::Range<usize>) {
    let mut b = Builder::new(Vec3::ZERO, 0.05);
    let top = b.branch(0, Vec3::Y, 1.0, 0.05, 5);
    let first = b.nodes.len();
    b.branch(top, Vec3::X, 2.0, 0.01, 20);
    let end = b.nodes.len();
    (b, first..end)
}

#[test]
fn burnt_branch_breaks_under_its_own_weight_and_rests_on_the_ground() {
    let p = RodParams::default();
    let (b, branch) = trunk_and_branch();
    let (mut s, map) = b.rods(&p);
    let branch: Vec<usize> = branch.map(|i| map[i]).collect();
    let trunk: Vec<usize> = (1..6).map(|i| map[i]).collect();
    for _ in 0..30 {
        s.step(dt(), g());
        assert_eq!(breaking_step(&mut s, &p), 0, "unburnt branch must hold");
    }
    // The branch's surface elements lost 95 % of their mass: H/H0 = √0.05.
    let left = 0.05f32;
    let mut radius = s.elem_radius.clone();
    let mut mass = s.elem_mass.clone();
    for &i in &branch {
        radius[i - 1] = s.rest_radius[i - 1] * left.sqrt();
        mass[i - 1] = s.rest_elem_mass[i - 1] * left;
    }
    s.set_burnt(&radius, &mass);
    let mut pm = vec![1.0f32; s.particle_count()];
    for &i in &branch {
        pm[i] = left;
    }
    let pm0 = vec![1.0f32; s.particle_count()];
    let cd = CombustionParams::default().breaking_coefficient;
    for _ in 0..(6.0 / dt()) as usize {
        s.step(dt(), g());
        s.update_strain(p.strain_unit);
        s.break_overstrained(cd, p.strain_unit, Some((&pm, &pm0)));
    }
    println!("broken joints {:?}", s.broken);
    assert!(!s.broken.is_empty(), "the burnt branch must break");
    let fell: Vec<usize> = branch.iter().cloned().filter(|&i| s.x[i].y < 0.2).collect();
    assert!(fell.len() > branch.len() / 2, "the broken part falls to the ground");
    for &i in &fell {
        assert!(s.x[i].y > -1e-3, "rests on, not in, the ground: {}", s.x[i].y);
        assert!(s.v[i].length() < 0.02, "at rest: {}", s.v[i].length());
    }
    assert!(trunk.iter().all(|&i| s.x[i].distance(s.rest_x[i]) < 0.01), "the trunk stands");
}

/// Trunk 2 m (r 10 cm) with a 0.3 m twig (r 3 mm) at 1.5 m.
fn trunk_and_twig() -> (Builder, usize, usize) {
    let mut b = Builder::new(Vec3::ZERO, 0.1);
    let mid = b.branch(0, Vec3::Y, 1.5, 0.1, 6);
    let top = b.branch(mid, Vec3::Y, 0.5, 0.1, 2);
    let tip = b.branch(mid, Vec3::new(0.0, 0.3, 1.0), 0.3, 0.003, 10);
    (b, tip, top)
}

#[test]
fn pulling_hard_breaks_a_twig_but_not_the_trunk() {
    let p = RodParams::default();
    let pull = |grab_top: bool| {
        let (b, tip, top) = trunk_and_twig();
        let (mut s, map) = b.rods(&p);
        let i = map[if grab_top { top } else { tip }];
        let target = s.x[i] + Vec3::new(0.5, -0.3, 0.0);
        assert!(s.grab(i, target, 400.0));
        for _ in 0..(2.0 / dt()) as usize {
            s.step(dt(), g());
            breaking_step(&mut s, &p);
        }
        let reached = s.x[i].distance(target);
        s.release();
        (s.broken.clone(), reached, s.strain.iter().cloned().fold(0.0, f32::max))
    };
    let (twig, d_twig, e_twig) = pull(false);
    let (trunk, d_trunk, e_trunk) = pull(true);
    println!("twig: broken {twig:?}, {d_twig:.3} m from target; trunk: broken {trunk:?}, {d_trunk:.3} m from target, max strain {e_trunk:.2} ({e_twig:.2})");
    assert!(!twig.is_empty(), "twig breaks");
    assert!(trunk.is_empty(), "trunk holds");
}

#[test]
fn no_nan_in_ten_thousand_frames_with_burning_wind_and_pulling() {
    let p = RodParams::default();
    let mut spec = GeneratorSpec::new(Preset::Deciduous, 5);
    spec.particles = Some(300);
    spec.leaves = Some(0);
    let graph = generate(&spec).unwrap();
    let mut s = rods_of(&graph, &p);
    let ne = s.element_count();
    let cd = CombustionParams::default().breaking_coefficient;
    let mut pm = vec![1.0f32; s.particle_count()];
    let pm0 = vec![1.0f32; s.particle_count()];
    for f in 0..10_000usize {
        let t = f as f32 * dt();
        // Burning: every element loses mass and radius over 200 s, at its own pace.
        let left = |e: usize| (1.0 - t / 200.0 * (0.5 + 0.5 * ((e * 7919) % 100) as f32 / 100.0)).max(0.02);
        let radius: Vec<f32> = (0..ne).map(|e| s.rest_radius[e] * left(e).sqrt()).collect();
        let mass: Vec<f32> = (0..ne).map(|e| s.rest_elem_mass[e] * left(e)).collect();
        s.set_burnt(&radius, &mass);
        for (i, m) in pm.iter_mut().enumerate() {
            *m = left(i.saturating_sub(1).min(ne - 1));
        }
        // Gusty wind and a fire updraft.
        let gust = 10.0 * (1.0 + 0.5 * (0.7 * t).sin());
        apply_drag(&mut s, |x| Vec3::new(gust, 3.0 * (-x.y).exp() + 1.0, 0.0), p.air_density, p.drag_coefficient);
        // Pull a twig around for 3 s of every 10.
        if f % 333 == 0 {
            let i = s.particle_count() - 1 - (f / 333) % 50;
            s.grab(i, s.x[i] + Vec3::new(0.3, 0.3, -0.2), 200.0);
        } else if f % 333 == 100 {
            s.release();
        }
        s.step(dt(), g());
        s.update_strain(p.strain_unit);
        s.break_overstrained(cd, p.strain_unit, Some((&pm, &pm0)));
        assert!(s.x.iter().all(|x| x.is_finite()) && s.q.iter().all(|q| q.is_finite()), "non-finite at frame {f}");
    }
    println!(
        "{} joints broke; lowest particle at {:.3} m",
        s.broken.len(),
        s.x.iter().map(|x| x.y).fold(f32::MAX, f32::min)
    );
    assert!(s.x.iter().all(|x| x.y > -0.05), "nothing falls through the ground");
}

#[test]
fn a_falling_branch_lands_on_a_branch_below_instead_of_passing_through() {
    let p = RodParams::default();
    let mut b = Builder::new(Vec3::ZERO, 0.05);
    let low = b.branch(0, Vec3::Y, 1.0, 0.05, 5);
    let high = b.branch(low, Vec3::Y, 0.5, 0.05, 3);
    b.branch(low, Vec3::X, 1.0, 0.02, 20);
    let upper_first = b.nodes.len();
    b.branch(high, Vec3::X, 1.0, 0.01, 20);
    let (mut s, map) = b.rods(&p);
    let upper: Vec<usize> = (upper_first..upper_first + 20).map(|i| map[i]).collect();
    // Cut the upper branch off where it leaves the trunk.
    let first = *upper.iter().min_by(|&&a, &&b| s.rest_x[a].x.total_cmp(&s.rest_x[b].x)).unwrap();
    s.break_joint(first - 1);
    // While the falling piece is still over the lower branch (same z), none of its
    // particles may be below the lower branch's top; it must rest there a while
    // (round on round without contact friction, it then rolls off).
    let (mut closest, mut resting) = (f32::MAX, 0);
    for _ in 0..(1.5 / dt()) as usize {
        s.step(dt(), g());
        let over: Vec<usize> =
            upper.iter().cloned().filter(|&i| s.x[i].z.abs() < 0.005 && (0.05..0.95).contains(&s.x[i].x)).collect();
        for &i in &over {
            closest = closest.min(s.x[i].y - 1.0);
        }
        let mid = upper[10];
        if (1.0..1.1).contains(&s.x[mid].y) && s.x[mid].z.abs() < 0.005 && s.v[mid].y.abs() < 0.3 {
            resting += 1;
        }
    }
    println!("closest gap over the lower branch {closest:.4} m (radii sum 0.03), {resting} frames resting on it, {} contact pairs", s.contacts.pairs.len());
    // Contacts are spheres at the particles (5 cm apart), so a particle can nest
    // between two below it: the gap can shrink to √(0.03² − 0.025²) ≈ 1.7 cm.
    assert!(closest > 0.01, "passed through: gap {closest}");
    assert!(resting >= 5, "it landed on the lower branch");
}
