//! Shared bodies of the fuzz targets (see `fuzz/README.md`).

use std::path::Path;

use treefire::model::TreeModel;
use treefire::params::Params;
use treefire::scene::Scene;
use treefire::tree::import::parse_as;
use treefire::tree::TreeFormat;

/// Largest accepted tree that is also meshed (meshing is the slow part).
const MESH_NODE_LIMIT: usize = 2_000;

/// Parses `data` as a tree file of `format`; if it is accepted and small, builds
/// the branch mesh as `treefire tree info` does, then checks the stats are finite.
pub fn check_tree(data: &[u8], format: TreeFormat) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz-input");
    let Ok(loaded) = parse_as(path, text, format) else { return };
    if loaded.graph.len() > MESH_NODE_LIMIT {
        return;
    }
    let params = Params::default();
    if let Ok(model) = TreeModel::build(loaded.graph, &params.mesh, params.combustion.rho) {
        let stats = model.stats(loaded.warnings);
        assert!(stats.wood_mass_kg.is_finite(), "non-finite wood mass {}", stats.wood_mass_kg);
        assert!(stats.surface_area_m2.is_finite(), "non-finite area {}", stats.surface_area_m2);
    }
}

/// Parses and validates `data` as a scene; an accepted scene must survive its
/// own TOML round trip (what `treefire run` writes as scene.toml).
pub fn check_scene(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz.toml");
    let Ok(scene) = Scene::parse(text, path) else { return };
    for i in 0..scene.trees.len() {
        let _ = scene.tree_combustion(i);
    }
    let again = Scene::parse(&scene.to_toml(), path);
    assert!(again.is_ok(), "the resolved scene does not parse again: {:?}", again.err());
}
