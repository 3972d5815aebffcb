//! The benchmark scenes of [P17 Table 1] (rows of Figs. 10, 1, 9 and 14) at their
//! sizes: generated trees 3 m apart, each with its share of the particles,
//! vertices and leaves, and a ground fire at each trunk for the whole run.
//! `treefire bench` times them; the `combustion_profile` and `tt_profile`
//! examples step the same scenes for instruction counts.

use crate::world::World;

/// The tree scene of `treefire bench fire --scene tree` (and the active-tile
/// threshold study): the Fig. 1 row of [P17 Table 1] as one tree, 8.7k
/// particles, 11k leaves, 64³ velocity, a ground fire at its base for 20 s.
pub const FIRE_TREE_SCENE: &str = r#"
[simulation]
dt = 0.03
seed = 1

[fire]
velocity_resolution = 64

[domain]
margin = 0.6
headroom = 0.5

[combustion]
moisture = 0.04

[[tree]]
preset = "deciduous"
particles = 8700
leaves = 11000
seed = 1

[[emitter]]
type = "fire"
position = [0.0, 0.3, 0.0]
radius = 0.35
temperature = 1100.0
speed = 2.0
start = 0.0
end = 20.0
"#;

/// One row of [P17 Table 1]: sizes (all trees together) and the paper's timings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table1Row {
    /// Figure number of \[P17\], e.g. `"14"`.
    pub figure: &'static str,
    /// Generator preset of the trees.
    pub preset: &'static str,
    /// Trees in the scene.
    pub trees: usize,
    /// Particles NP (all trees).
    pub np: usize,
    /// Mesh vertices NV (all trees).
    pub nv: usize,
    /// Leaves NL (all trees).
    pub nl: usize,
    /// TF, TT, TC of [P17 Table 1] on a Titan X, ms.
    pub paper: [f64; 3],
}

/// The rows of [P17 Table 1] that treefire reproduces.
pub const TABLE1_ROWS: [Table1Row; 4] = [
    Table1Row { figure: "10", preset: "fir", trees: 1, np: 900, nv: 9_000, nl: 4_000, paper: [14.0, 27.0, 6.0] },
    Table1Row {
        figure: "1",
        preset: "deciduous",
        trees: 1,
        np: 8_700,
        nv: 78_000,
        nl: 11_000,
        paper: [14.0, 36.0, 14.0],
    },
    Table1Row {
        figure: "9",
        preset: "deciduous",
        trees: 1,
        np: 9_800,
        nv: 117_000,
        nl: 13_000,
        paper: [12.0, 32.0, 17.0],
    },
    Table1Row {
        figure: "14",
        preset: "deciduous",
        trees: 5,
        np: 22_800,
        nv: 191_000,
        nl: 43_000,
        paper: [14.0, 50.0, 43.0],
    },
];

/// The row of Fig. `figure` (surrounding spaces ignored), if Table 1 has one.
pub fn table1_row(figure: &str) -> Option<&'static Table1Row> {
    TABLE1_ROWS.iter().find(|r| r.figure == figure.trim())
}

/// The TOML scene of a row at `scale` (0, 1] of its sizes (the velocity grid by
/// the cube root of it: 64³ at 1).
pub fn table1_scene(row: &Table1Row, scale: f64) -> String {
    let share = |n: usize| ((n as f64 * scale / row.trees as f64).round() as usize).max(1);
    let res = ((64.0 * scale.cbrt() / 4.0).round() as u32 * 4).clamp(8, 64);
    let mut s = format!(
        "[simulation]\ndt = 0.03\nseed = 11\n[fire]\nvelocity_resolution = {res}\n\
         [domain]\nmargin = 0.6\nheadroom = 0.5\n[combustion]\nmoisture = 0.04\n\
         [mesh]\ntarget_vertices = {}\n",
        share(row.nv)
    );
    for t in 0..row.trees {
        let x = 3.0 * (t as f64 - (row.trees as f64 - 1.0) / 2.0);
        s += &format!(
            "[[tree]]\npreset = \"{}\"\nparticles = {}\nleaves = {}\nseed = {}\nposition = [{x}, 0.0, 0.0]\n",
            row.preset,
            share(row.np),
            share(row.nl),
            11 + t
        );
        s += &format!(
            "[[emitter]]\ntype = \"fire\"\nposition = [{x}, 0.3, 0.0]\nradius = 0.35\ntemperature = 1100.0\n\
             speed = 2.0\nstart = 0.0\nend = 1000.0\n"
        );
    }
    s
}

/// Lights the lower fifth of every tree: that bark dry and at ≥ 400 °C, so the
/// fire is burning from the first timed frame on.
pub fn light_lower_fifth(world: &mut World) {
    for tree in &mut world.trees {
        let (lo, hi) = tree.model.graph.bounds_with_radius();
        let top = lo.y + 0.2 * (hi.y - lo.y);
        let s = &mut tree.surface;
        for (i, c) in tree.element_centres.iter().enumerate() {
            if c.y < top {
                s.t_s[i] = s.t_s[i].max(400.0);
                s.w[i] = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn fire_tree_scene_parses_as_one_lit_tree() {
        let scene = Scene::parse(FIRE_TREE_SCENE, std::path::Path::new("t")).unwrap();
        assert_eq!(scene.trees.len(), 1);
        assert_eq!(scene.emitters.len(), 1);
    }

    #[test]
    fn every_row_scene_parses_and_splits_sizes_over_its_trees() {
        for row in &TABLE1_ROWS {
            let scene = Scene::parse(&table1_scene(row, 1.0), std::path::Path::new("t")).unwrap();
            assert_eq!(scene.trees.len(), row.trees);
            let np: usize = scene.trees.iter().map(|t| t.particles.unwrap()).sum();
            assert!((np as f64 / row.np as f64 - 1.0).abs() < 0.01, "Fig. {}: {np}", row.figure);
            assert!(scene.fire.velocity_resolution == 64, "Fig. {}: full size is 64³", row.figure);
        }
        assert_eq!(table1_row(" 14 ").map(|r| r.trees), Some(5));
        assert!(table1_row("12").is_none());
    }
}
