//! Fault injection for the blow-up tests: `TREEFIRE_FAULT=FRAME:TREE:PARTICLE[:nan|far|fast]`
//! corrupts one rod particle of one tree right after frame FRAME is stepped
//! (NaN position, a position 3·10³² m away, or a speed of 10⁵ m/s), so that the
//! run's blow-up check (`treefire::health`) can be tested end to end on a real
//! run. Unset (always, outside tests) it does nothing; a malformed value is
//! ignored with one warning.

use std::sync::OnceLock;

use treefire::glam::Vec3;
use treefire::world::World;

#[derive(Clone, Copy)]
struct Fault {
    frame: u64,
    tree: usize,
    particle: usize,
    kind: u8,
}

fn parse(v: &str) -> Option<Fault> {
    let p: Vec<&str> = v.split(':').collect();
    if !(3..=4).contains(&p.len()) {
        return None;
    }
    let kind = match p.get(3).copied().unwrap_or("nan") {
        "nan" => 0,
        "far" => 1,
        "fast" => 2,
        _ => return None,
    };
    Some(Fault { frame: p[0].parse().ok()?, tree: p[1].parse().ok()?, particle: p[2].parse().ok()?, kind })
}

fn fault() -> Option<Fault> {
    static FAULT: OnceLock<Option<Fault>> = OnceLock::new();
    *FAULT.get_or_init(|| {
        let v = std::env::var("TREEFIRE_FAULT").ok()?;
        let f = parse(&v);
        if f.is_none() {
            eprintln!("warning: TREEFIRE_FAULT=`{v}` ignored: expected FRAME:TREE:PARTICLE[:nan|far|fast]");
        }
        f
    })
}

/// Applies the configured fault if `world` has just stepped its frame.
pub fn inject(world: &mut World) {
    let Some(f) = fault() else { return };
    if world.frame != f.frame {
        return;
    }
    if let Some(r) = world.trees.get_mut(f.tree).map(|t| &mut t.rods) {
        if f.particle < r.x.len() {
            match f.kind {
                0 => r.x[f.particle] = Vec3::new(f32::NAN, r.x[f.particle].y, r.x[f.particle].z),
                1 => r.x[f.particle] = Vec3::new(3e32, 0.0, 0.0),
                _ => r.v[f.particle] = Vec3::new(1e5, 0.0, 0.0),
            }
        }
    }
}
