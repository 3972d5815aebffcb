//! The mesh stage keeps work across frames (char-deformed rest positions, burnt
//! sums) and skins vertices and element centres in runs bound alike. Whatever it
//! keeps, the vertices, centres and rod radii/masses after a frame must be bit for
//! bit what the per-item formulas (and a fresh full burnt sum) give from that frame's state: here a burning
//! bush in a wind with some joints broken, so that pieces fall and the broken-joint
//! branch of the skinning runs too.

use std::path::Path;

use treefire::coupling::{skin_point, BurntMechanics};
use treefire::glam::Vec3;
use treefire::mesh::{char_offsets, deform, VertexTriangles};
use treefire::scene::Scene;
use treefire::world::World;

const SCENE: &str = r#"
[simulation]
dt = 0.03
seed = 5

[fire]
velocity_resolution = 16

[domain]
margin = 0.6
headroom = 0.5

[combustion]
moisture = 0.04

[[tree]]
preset = "bush"
particles = 400
seed = 5

[[emitter]]
type = "fire"
position = [0.0, 0.15, 0.0]
radius = 0.2
temperature = 1100.0
speed = 2.0

[[emitter]]
type = "wind"
position = [0.0, 0.8, 0.0]
half_size = [5.0, 5.0, 5.0]
direction = [1.0, 0.0, 0.0]
speed = 8.0
"#;

fn bits(v: &[Vec3]) -> Vec<[u32; 3]> {
    v.iter().map(|p| p.to_array().map(f32::to_bits)).collect()
}

#[test]
fn kept_and_run_skinning_match_the_per_item_formulas() {
    let scene = Scene::parse(SCENE, Path::new("<skin_kept>")).expect("scene");
    let mut world = World::from_scene(&scene).expect("world").world;
    {
        let tree = &mut world.trees[0];
        let s = &mut tree.surface;
        for i in 0..s.t_s.len() {
            if tree.element_centres[i].y < 0.3 {
                s.t_s[i] = 450.0;
                s.w[i] = 0.0;
            }
        }
        let ne = tree.rods.element_count();
        for e in [ne / 3, ne / 2, 2 * ne / 3] {
            tree.rods.break_joint(e);
        }
    }
    let dt = world.sim.dt;
    let mut burnt_frames = 0;
    for frame in 0..40 {
        world.step(dt);
        let t = &world.trees[0];
        let mesh = &t.model.mesh;
        let rods = &t.rods;
        let rot: Vec<_> = (0..rods.element_count()).map(|e| rods.rotation(e)).collect();
        // Vertices: char deformation of this frame's surface, then skin_point.
        let s = &t.surface;
        let mut h_off = vec![0.0; s.h.len()];
        char_offsets(&s.h0, &s.h, &s.h_c, &mut h_off);
        burnt_frames += h_off.iter().any(|&h| h > 0.0) as usize;
        let around = VertexTriangles::new(&mesh.triangles, mesh.vertex_count());
        let mut sunk = vec![Vec3::ZERO; mesh.vertex_count()];
        deform(&mesh.skin, &around, &h_off, &mut sunk);
        let sk = &mesh.skin;
        let want: Vec<Vec3> = (0..sk.len())
            .map(|v| {
                let e = sk.element[v] as usize;
                skin_point(rods, rot[e], e, sk.particle[v], sk.weight[v], sunk[v])
            })
            .collect();
        assert_eq!(bits(&t.vertices), bits(&want), "vertices at frame {frame}");
        // Centres: rigid about their particle (the child one once the joint broke).
        let el = &mesh.elements;
        let want: Vec<Vec3> = (0..el.len())
            .map(|i| {
                let e = el.element[i] as usize;
                let p = if rods.joint_alive[e] { el.particle[i] as usize } else { rods.elem_b[e] as usize };
                rods.x[p] + rot[e] * (el.centre[i] - rods.rest_x[p])
            })
            .collect();
        assert_eq!(bits(&t.element_centres), bits(&want), "centres at frame {frame}");
        // Burnt radii and masses: a fresh BurntMechanics sums everything.
        let mut fresh = rods.clone();
        BurntMechanics::new(el, rods.element_count(), rods.particle_count()).apply(s, el, &mut fresh);
        assert_eq!(fresh.elem_radius, rods.elem_radius, "burnt radii at frame {frame}");
        assert_eq!(fresh.elem_mass, rods.elem_mass, "burnt masses at frame {frame}");
        assert_eq!(fresh.mass, rods.mass, "particle masses at frame {frame}");
    }
    assert!(burnt_frames > 0, "the bark never charred: the kept char positions were not exercised");
    let t = &world.trees[0];
    assert!(t.rods.broken.len() >= 3);
    assert!(
        t.rods.elem_radius.iter().zip(&t.rods.rest_radius).any(|(r, r0)| r < r0),
        "no element burnt thinner: the kept burnt sums were not exercised"
    );
}
