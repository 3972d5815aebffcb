//! The stick of [P17 Fig. 12]: exact length, radius, tilt and node count.

use treefire::tree::generate::{generate, GeneratorSpec, Preset, StickSpec};

#[test]
fn default_stick_is_the_paper_sample() {
    let g = generate(&GeneratorSpec::new(Preset::Stick, 0)).unwrap();
    assert_eq!(g.len(), 5);
    assert!(g.leaves().is_empty());
    assert!((g.height() - 0.3).abs() < 1e-6);
    assert!(g.nodes().iter().all(|n| n.radius == 0.005));
}

#[test]
fn stick_geometry_is_exact() {
    for (length, radius, tilt_deg) in [(0.3, 0.005, 0.0), (0.5, 0.01, 30.0), (0.3, 0.005, 45.0), (2.0, 0.02, 90.0)] {
        for n in [5, 50, 500] {
            let spec = GeneratorSpec {
                particles: Some(n),
                stick: StickSpec { length, radius, tilt_deg },
                ..GeneratorSpec::new(Preset::Stick, 7)
            };
            let g = generate(&spec).unwrap();
            assert_eq!(g.len(), n);
            let top = g.node(n - 1).position;
            assert!((top.length() - length).abs() < 1e-5 * length.max(1.0), "length {}", top.length());
            let angle = (top.y / top.length()).clamp(-1.0, 1.0).acos();
            assert!((angle - tilt_deg.to_radians()).abs() < 1e-4, "tilt {angle} rad");
            assert!(top.z.abs() < 1e-6);
            for i in 1..n {
                assert_eq!(g.parent(i), Some(i - 1), "a chain");
                let seg = g.node(i).position.distance(g.node(i - 1).position);
                assert!((seg - length / (n - 1) as f32).abs() < 1e-5, "even spacing");
                assert_eq!(g.node(i).radius, radius);
            }
        }
    }
}
