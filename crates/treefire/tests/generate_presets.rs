//! The branching presets: exact node and leaf counts at the sizes of \[P17\]
//! Table 1, pipe-model radii falling toward the tips, the documented height,
//! finite values, leaves near twig tips, and the habit of each kind of plant.

use treefire::tree::generate::{generate, GeneratorSpec, Preset};
use treefire::tree::TreeGraph;

/// [P17 Table 1] particle counts (22.8k is the five-tree scene; we ask it of one tree).
const TABLE1: [usize; 9] = [900, 1300, 2200, 5300, 6800, 8700, 8800, 9800, 22_800];
const TREES: [Preset; 3] = [Preset::Fir, Preset::Deciduous, Preset::Bush];

fn tree(preset: Preset, seed: u64, particles: usize) -> TreeGraph {
    let spec = GeneratorSpec { particles: Some(particles), ..GeneratorSpec::new(preset, seed) };
    generate(&spec).unwrap_or_else(|e| panic!("{preset} {particles}: {e}"))
}

#[test]
fn node_count_is_the_requested_one_at_every_size() {
    let mut sizes = TABLE1.to_vec();
    sizes.extend([5, 40, 5000, 9000, 23_000, 25_000]);
    for preset in TREES {
        for &n in &sizes {
            let g = tree(preset, 3, n);
            // Exact by construction; the brief allows 10 %.
            assert_eq!(g.len(), n, "{preset} asked {n}");
        }
    }
}

#[test]
fn leaf_count_is_exact_default_and_requested() {
    for preset in TREES {
        let spec = GeneratorSpec::new(preset, 5);
        let g = generate(&spec).unwrap();
        assert_eq!(g.leaves().len(), spec.leaf_count(), "{preset}");
        for want in [0, 1, 777, 40_000] {
            let s = GeneratorSpec { leaves: Some(want), particles: Some(5000), ..spec.clone() };
            assert_eq!(generate(&s).unwrap().leaves().len(), want, "{preset} {want}");
        }
    }
    // [P17 Table 1] ratios at the presets' default sizes.
    let count = |p: Preset| generate(&GeneratorSpec::new(p, 0)).unwrap().leaves().len();
    assert_eq!(count(Preset::Fir), 4000);
    assert_eq!(count(Preset::Deciduous), 11_000);
    assert_eq!(count(Preset::Bush), 2000);
}

#[test]
fn radii_positive_and_non_increasing_toward_the_tips() {
    for preset in TREES {
        for n in [900, 9000, 23_000] {
            let g = tree(preset, 11, n);
            for i in 1..g.len() {
                let p = g.parent(i).unwrap();
                let (r, rp) = (g.node(i).radius, g.node(p).radius);
                assert!(r > 0.0 && r.is_finite(), "{preset} {n}: node {i} radius {r}");
                assert!(r <= rp, "{preset} {n}: node {i} radius {r} > parent {p} radius {rp}");
            }
            // Trunk base: H/60 (fir), H/50 (deciduous), H/45 (bush clump), i.e. 3–10 cm here.
            let r0 = g.node(0).radius;
            assert!((0.03..0.1).contains(&r0), "{preset}: base radius {r0}");
            // Twig tips a few millimetres.
            let tip = (0..g.len()).filter(|&i| g.children(i).is_empty()).map(|i| g.node(i).radius).fold(0.0, f32::max);
            assert!(tip < 0.01, "{preset}: thickest tip {tip}");
        }
    }
}

#[test]
fn height_is_the_requested_one_and_values_are_finite() {
    for preset in TREES {
        for (height, n) in [(None, 900), (Some(3.0), 5000), (Some(12.0), 9000), (Some(0.5), 2200)] {
            let spec = GeneratorSpec { particles: Some(n), height, ..GeneratorSpec::new(preset, 2) };
            let g = generate(&spec).unwrap();
            let want = spec.tree_height();
            let h = g.height();
            // Documented: the requested height, at most 3 % lower (the top is a sampled node).
            assert!(h <= want * 1.0001 && h >= 0.97 * want, "{preset}: height {h} for {want}");
            let (lo, hi) = g.bounds_with_radius();
            assert!(lo.is_finite() && hi.is_finite());
            assert!(g.node(0).position == glam::Vec3::ZERO);
            // Nothing below the ground but a drooping branch tip or a leaf, a little.
            assert!(lo.y > -0.05 * want, "{preset}: lowest point {}", lo.y);
            for l in g.leaves() {
                assert!(l.position.is_finite() && l.normal.is_finite() && l.area > 0.0);
                assert!((l.normal.length() - 1.0).abs() < 1e-4);
            }
        }
    }
    assert_eq!(GeneratorSpec::new(Preset::Fir, 0).tree_height(), 4.5);
    assert_eq!(GeneratorSpec::new(Preset::Deciduous, 0).tree_height(), 4.5);
    assert_eq!(GeneratorSpec::new(Preset::Bush, 0).tree_height(), 1.5);
}

#[test]
fn no_short_edges_and_leaves_sit_near_twig_tips() {
    for preset in TREES {
        let g = tree(preset, 9, 23_000);
        let min_edge = (1..g.len())
            .map(|i| g.node(i).position.distance(g.node(g.parent(i).unwrap()).position))
            .fold(f32::INFINITY, f32::min);
        assert!(min_edge > 1e-3, "{preset}: shortest edge {min_edge} m");
        for l in g.leaves() {
            let node = l.node as usize;
            assert!(l.position.distance(g.node(node).position) < 0.1, "{preset}: leaf far from its node");
            // Its node is on a terminal twig: within a few nodes of a tip.
            let mut i = node;
            for _ in 0..40 {
                if g.children(i).is_empty() {
                    break;
                }
                i = g.children(i)[0] as usize;
            }
            assert!(g.children(i).is_empty(), "{preset}: leaf node {node} is far from any tip");
            // Realistic areas: fir needle clusters 6–10 cm², broadleaves 11–38 cm².
            assert!((5e-4..4e-3).contains(&l.area), "{preset}: leaf area {}", l.area);
        }
    }
}

#[test]
fn each_preset_has_its_habit() {
    // Fir: a straight monopodial trunk to the top, near-horizontal whorled branches
    // shortening upward (crown wider low than high).
    let g = tree(Preset::Fir, 4, 9000);
    let top = (0..g.len()).max_by(|&a, &b| g.node(a).position.y.total_cmp(&g.node(b).position.y)).unwrap();
    let p = g.node(top).position;
    assert!(p.x.hypot(p.z) < 0.05 * g.height(), "fir top is off the axis: {p}");
    let width_at = |g: &TreeGraph, y0: f32, y1: f32| {
        g.nodes()
            .iter()
            .filter(|n| (y0..y1).contains(&n.position.y))
            .map(|n| n.position.x.hypot(n.position.z))
            .fold(0.0, f32::max)
    };
    let h = g.height();
    assert!(width_at(&g, 0.15 * h, 0.4 * h) > 1.8 * width_at(&g, 0.7 * h, 0.9 * h), "fir crown is not a cone");
    assert!(width_at(&g, 0.15 * h, 0.4 * h) < 0.5 * h, "fir crown too wide");
    assert_eq!(g.children(0).len(), 1, "fir has one trunk");

    // Deciduous: one trunk, a crown wider than a third of the height, clear bole.
    let g = tree(Preset::Deciduous, 4, 9000);
    let h = g.height();
    assert_eq!(g.children(0).len(), 1);
    let (lo, hi) = g.bounds();
    assert!(hi.x - lo.x > 0.35 * h && hi.x - lo.x < 1.5 * h, "deciduous crown width {}", hi.x - lo.x);
    assert!(width_at(&g, 0.0, 0.15 * h) < 0.05 * h, "deciduous bole has branches");

    // Bush: many stems from the base, low and about as wide as tall.
    let g = tree(Preset::Bush, 4, 1300);
    assert!(g.children(0).len() >= 9, "bush has {} stems", g.children(0).len());
    let (lo, hi) = g.bounds();
    let w = (hi.x - lo.x).max(hi.z - lo.z);
    assert!((0.6 * g.height()..2.5 * g.height()).contains(&w), "bush width {w}");
}
