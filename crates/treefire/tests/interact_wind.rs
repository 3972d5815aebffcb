//! The wind tool: a drag from left to right sets a wind that pushes a thin
//! stick to the right (downwind); without wind it stays put; turned off, the
//! emitter stops blowing.

mod interact_support;

use interact_support::{run, stick_world};
use treefire::fluid::Emitter;
use treefire::glam::Vec3;
use treefire::interact::drag_on_ground;
use treefire::interact::{Ray, UserWind, WIND_GAIN};

/// Tip displacement from its position after settling, m.
fn tip_shift(wind: Option<(Vec3, Vec3)>) -> Vec3 {
    let mut world = stick_world(1.0, 0.004);
    run(&mut world, 0.3);
    let tip = world.trees[0].rods.x.len() - 1;
    let before = world.trees[0].rods.x[tip];
    let mut user = UserWind::default();
    if let Some((from, to)) = wind {
        user.from_drag(&mut world, from, to).unwrap();
    }
    run(&mut world, 3.0);
    world.trees[0].rods.x[tip] - before
}

#[test]
fn a_drag_to_the_right_pushes_the_stick_downwind() {
    // The user drags 2 m from left to right on the ground plane, seen from above and in front.
    let eye = Vec3::new(0.0, 3.0, -3.0);
    let from = Ray::new(eye, Vec3::new(-1.0, 0.0, 0.0) - eye).unwrap();
    let to = Ray::new(eye, Vec3::new(1.0, 0.0, 0.0) - eye).unwrap();
    let (a, b) = drag_on_ground(&from, &to, 0.0).unwrap();
    assert!((b - a - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-4, "{a} → {b}");

    let pushed = tip_shift(Some((a, b)));
    let still = tip_shift(None);
    assert!(pushed.x > 0.01, "tip moved {pushed} in a {} m/s wind", 2.0 * WIND_GAIN);
    assert!(pushed.x > 5.0 * pushed.z.abs(), "pushed along the wind: {pushed}");
    assert!(still.length() < 1e-3, "no wind, yet the tip moved {still}");
}

#[test]
fn one_user_wind_emitter_is_updated_and_stopped() {
    let mut world = stick_world(1.0, 0.004);
    let mut user = UserWind::default();
    user.from_drag(&mut world, Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap();
    user.from_drag(&mut world, Vec3::ZERO, Vec3::new(-0.5, 0.0, 0.0)).unwrap();
    assert_eq!(world.fluid.emitters().len(), 1, "the same emitter is reused");
    let Emitter::Wind(w) = &world.fluid.emitters()[0] else { panic!("not a wind emitter") };
    assert!((w.direction - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-6);
    assert!((w.speed - 0.5 * WIND_GAIN).abs() < 1e-5);
    run(&mut world, 0.1);
    user.stop(&mut world);
    assert!(!world.fluid.emitters()[0].active(world.fluid.time()));
    assert_eq!(user.speed, 0.0);
}
