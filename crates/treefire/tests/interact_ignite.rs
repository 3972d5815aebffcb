//! The ignite tool: clicking a branch of a dry bush puts a torch there for a
//! few seconds and the bush starts burning (its own flames release > 5 W);
//! the same bush left alone never does.

mod interact_support;

use interact_support::{bush_world, ray_at, run};
use treefire::fluid::Emitter;
use treefire::interact::{ignite, pick, IGNITE_SECONDS};

/// Peak heat release of the wood's own flames over `seconds`, W.
fn peak_heat(world: &mut treefire::world::World, seconds: f32) -> f64 {
    let dt = world.sim.dt;
    let mut peak = 0.0f64;
    for _ in 0..(seconds / dt).round() as usize {
        world.step(dt);
        peak = peak.max(world.metrics().heat_release_rate_w);
    }
    peak
}

#[test]
fn a_clicked_branch_catches_fire_and_a_control_does_not() {
    let mut world = bush_world();
    run(&mut world, 0.3);
    // Aim at the middle of a low branch: the element whose midpoint is nearest 1/4 of the bush height.
    let rods = &world.trees[0].rods;
    let top = rods.x.iter().map(|x| x.y).fold(0.0, f32::max);
    let mid = |e: usize| 0.5 * (rods.x[rods.elem_a[e] as usize] + rods.x[rods.elem_b[e] as usize]);
    let e = (0..rods.element_count())
        .filter(|&e| rods.elem_a[e] != 0)
        .min_by(|&a, &b| (mid(a).y - 0.25 * top).abs().total_cmp(&(mid(b).y - 0.25 * top).abs()))
        .unwrap();
    let hit = pick(&world, &ray_at(mid(e))).expect("a ray at a branch midpoint hits the bush");
    let mut control = bush_world();
    run(&mut control, 0.3);

    let n = ignite(&mut world, &hit, IGNITE_SECONDS).unwrap();
    match &world.fluid.emitters()[n] {
        Emitter::Fire(f) => {
            assert!((f.position - hit.point).length() < 1e-6);
            assert!((f.end - f.start - IGNITE_SECONDS).abs() < 1e-4 && f.start > 0.2);
        }
        other => panic!("ignite added {other:?}"),
    }
    let lit = peak_heat(&mut world, 6.0);
    let left_alone = peak_heat(&mut control, 6.0);
    assert!(lit > 5.0, "ignited bush released at most {lit} W");
    assert!(left_alone < 5.0, "control released {left_alone} W");
}

#[test]
fn a_zero_duration_is_refused_with_the_field_named() {
    let mut world = bush_world();
    let rods = &world.trees[0].rods;
    let p = 0.5 * (rods.x[0] + rods.x[1]);
    let hit = pick(&world, &ray_at(p)).unwrap();
    let e = ignite(&mut world, &hit, 0.0).unwrap_err();
    assert!(e.field.ends_with(".end"), "{e:?}");
    assert!(world.fluid.emitters().is_empty());
}
