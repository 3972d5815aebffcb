//! Vertex-count targeting ([P17 Table 1]: 0.9k particles → 9k vertices, 8.7k → 78k,
//! 22.8k → 191k) and build time on a Table-1-sized tree.

mod mesh_support;

use mesh_support::random_tree;
use treefire::mesh::{edge_length_for_vertex_count, BranchMesh};
use treefire::params::MeshParams;
use treefire::rod::RodRestState;

#[test]
fn mesh_vertex_count_hits_table_1_targets_within_10_percent() {
    for (np, nv) in [(900usize, 9_000u64), (8_700, 78_000), (22_800, 191_000)] {
        let g = random_tree(np, 21 + np as u64);
        let params = MeshParams::default();
        let e = edge_length_for_vertex_count(&g, &params, nv);
        let rest = RodRestState::from_tree(&g, 800.0);
        let p = MeshParams { target_edge_length: e, ..params.clone() };
        let m = BranchMesh::build(&g, &rest, &p, 800.0).unwrap();
        let got = m.vertex_count() as f64;
        let err = (got - nv as f64).abs() / nv as f64;
        println!("NP {np}: e = {e:.4} m, NV {got} (target {nv}, {:.1} %), NT {}", 100.0 * err, m.triangle_count());
        assert!(err < 0.10, "NP {np}: {got} vertices for a target of {nv}");
        // Same through MeshParams::target_vertices.
        let p = MeshParams { target_vertices: nv as u32, ..params };
        let m2 = BranchMesh::build(&g, &rest, &p, 800.0).unwrap();
        assert_eq!(m2.vertex_count(), m.vertex_count());
    }
}

#[test]
fn mesh_auto_edge_length_gives_about_nine_vertices_per_particle() {
    let g = random_tree(4_000, 2);
    let rest = RodRestState::from_tree(&g, 800.0);
    let m = BranchMesh::build(&g, &rest, &MeshParams::default(), 800.0).unwrap();
    let ratio = m.vertex_count() as f64 / g.len() as f64;
    assert!((ratio - 9.0).abs() < 0.9, "{ratio} vertices per particle");
}

#[test]
fn mesh_build_time_for_25k_nodes() {
    let g = random_tree(25_000, 99);
    let rest = RodRestState::from_tree(&g, 800.0);
    let t0 = std::time::Instant::now();
    let e = edge_length_for_vertex_count(&g, &MeshParams::default(), 200_000);
    let t_search = t0.elapsed();
    let params = MeshParams { target_edge_length: e, ..MeshParams::default() };
    let t1 = std::time::Instant::now();
    let m = BranchMesh::build(&g, &rest, &params, 800.0).unwrap();
    let t_build = t1.elapsed();
    println!(
        "25k nodes: {} vertices, {} triangles, {} chains; edge-length search {:.1} ms, build {:.1} ms",
        m.vertex_count(),
        m.triangle_count(),
        m.chains.len(),
        t_search.as_secs_f64() * 1e3,
        t_build.as_secs_f64() * 1e3
    );
    // Generous bound for a loaded 2-core CI box; measured numbers are in docs/physics.md.
    assert!((t_search + t_build).as_secs_f64() < 5.0, "search {t_search:?} + build {t_build:?}");
}
