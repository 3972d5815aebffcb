//! The drag tool: grabbing a stick near its tip and pulling sideways moves
//! the tip toward the pull; released, it sways back near its rest position.

mod interact_support;

use interact_support::{run, stick_world};
use treefire::glam::Vec3;
use treefire::interact::{pick, Drag, Ray, DRAG_STIFFNESS};

#[test]
fn a_pulled_tip_follows_and_sways_back_after_release() {
    let mut world = stick_world(1.0, 0.01);
    run(&mut world, 0.3);
    // The camera looks along +z at the stick; click near the tip.
    let click = Ray::new(Vec3::new(0.0, 0.95, -2.0), Vec3::Z).unwrap();
    let hit = pick(&world, &click).expect("the click hits the stick");
    let rest = world.trees[0].rods.x[hit.particle];
    let drag = Drag::start(&mut world, &hit, click.dir, DRAG_STIFFNESS).expect("the particle can be grabbed");

    // Move the mouse 0.2 m to the right on the plane facing the camera.
    let mouse = Ray::new(Vec3::new(0.2, 0.95, -2.0), Vec3::Z).unwrap();
    let target = drag.target(&mouse).unwrap();
    assert!((target - (rest + Vec3::new(0.2, 0.0, 0.0))).length() < 1e-3, "{target} vs {rest}");
    assert!(drag.update(&mut world, &mouse));
    run(&mut world, 2.0);
    let pulled = world.trees[0].rods.x[hit.particle];
    assert!(pulled.x - rest.x > 0.05, "the tip followed only {} m toward a 0.2 m pull", pulled.x - rest.x);
    assert!(pulled.distance(target) < rest.distance(target));

    drag.release(&mut world);
    assert!(world.trees[0].rods.grab.is_none());
    run(&mut world, 8.0);
    let back = world.trees[0].rods.x[hit.particle];
    let (out, now) = (pulled.distance(rest), back.distance(rest));
    assert!(now < 0.25 * out, "8 s after release the tip is {now} m from rest (pulled {out} m)");
}

#[test]
fn the_pinned_root_cannot_be_grabbed() {
    let mut world = stick_world(1.0, 0.01);
    let mut hit = pick(&world, &Ray::new(Vec3::new(0.0, 0.05, -2.0), Vec3::Z).unwrap()).unwrap();
    hit.particle = 0;
    assert!(Drag::start(&mut world, &hit, Vec3::Z, DRAG_STIFFNESS).is_none());
    assert!(world.trees[0].rods.grab.is_none());
}
