//! [P17 Table 1] sizes: a generated tree of each preset, meshed with the
//! vertex target of its row, has NP, NV and NL within 10 % of the row.

use treefire::model::TreeModel;
use treefire::params::MeshParams;
use treefire::tree::generate::{generate, GeneratorSpec, Preset};

fn check(preset: Preset, np: usize, nv: usize, nl: usize) {
    let mut spec = GeneratorSpec::new(preset, 11);
    spec.particles = Some(np);
    spec.leaves = Some(nl);
    let graph = generate(&spec).unwrap();
    let mesh = MeshParams { target_vertices: nv as u32, ..Default::default() };
    let model = TreeModel::build(graph, &mesh, 800.0).unwrap();
    let s = model.stats(vec![]);
    let within = |got: usize, want: usize| (got as f64 / want as f64 - 1.0).abs() <= 0.10;
    assert!(within(s.particles, np), "{preset:?}: NP {} vs {np}", s.particles);
    assert!(within(s.vertices, nv), "{preset:?}: NV {} vs {nv}", s.vertices);
    assert!(nl == 0 || within(s.leaves, nl), "{preset:?}: NL {} vs {nl}", s.leaves);
}

#[test]
fn fir_fig10() {
    check(Preset::Fir, 900, 9_000, 4_000);
}

#[test]
fn bush_fig11() {
    check(Preset::Bush, 1_300, 16_000, 2_000);
    check(Preset::Bush, 2_200, 27_000, 6_000);
}

#[test]
fn deciduous_figs_1_5_8_9() {
    check(Preset::Deciduous, 8_700, 78_000, 11_000);
    check(Preset::Deciduous, 8_800, 58_000, 31_000);
    check(Preset::Deciduous, 5_300, 48_000, 22_000);
    check(Preset::Deciduous, 9_800, 117_000, 13_000);
}

#[test]
fn large_tree_fig14_scale() {
    // Fig. 14 has five trees, 22.8k particles and 191k vertices in all.
    check(Preset::Deciduous, 22_800, 191_000, 43_000);
}

#[test]
fn stick_fig12() {
    check(Preset::Stick, 5, 145, 0);
}
