//! The viewer's picking: a ray at a branch hits it, at its surface; a ray
//! passing just beside it misses; the nearest of two trees wins.

mod interact_support;

use interact_support::{ray_at, stick_world};
use treefire::glam::Vec3;
use treefire::interact::pick;

#[test]
fn a_ray_at_the_stick_hits_its_surface_and_one_beside_it_misses() {
    let r = 0.01;
    let world = stick_world(1.0, r);
    let hit = pick(&world, &ray_at(Vec3::new(0.0, 0.5, 0.0))).expect("a ray at the stick hits it");
    assert_eq!(hit.tree, 0);
    assert!((hit.point.x + r).abs() < 2e-3, "hit at the bark, x ≈ −r: {:?}", hit.point);
    assert!((hit.distance - (2.0 - r)).abs() < 2e-3, "{}", hit.distance);
    let rods = &world.trees[0].rods;
    let (a, b) = (rods.x[rods.elem_a[hit.element] as usize], rods.x[rods.elem_b[hit.element] as usize]);
    assert!(a.y.min(b.y) <= 0.5 + r && a.y.max(b.y) >= 0.5 - r, "element spans the hit height: {a} {b}");
    assert!(rods.inv_mass[hit.particle] > 0.0, "the grabbable particle is not the pinned root");

    assert!(pick(&world, &ray_at(Vec3::new(0.0, 0.5, 3.0 * r))).is_none(), "3 radii beside the stick");
    assert!(pick(&world, &ray_at(Vec3::new(0.0, 1.2, 0.0))).is_none(), "above its tip");
}

#[test]
fn the_nearest_tree_is_picked() {
    let mut world = stick_world(1.0, 0.01);
    let mut second = world.trees[0].clone();
    for x in &mut second.rods.x {
        x.x += 0.3;
    }
    world.trees.push(second);
    let from_left = pick(&world, &ray_at(Vec3::new(0.0, 0.5, 0.0))).unwrap();
    assert_eq!(from_left.tree, 0);
    let from_right = treefire::interact::Ray::new(Vec3::new(2.0, 0.5, 0.0), -Vec3::X).unwrap();
    assert_eq!(pick(&world, &from_right).unwrap().tree, 1);
}
