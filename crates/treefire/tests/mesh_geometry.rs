//! Branch mesh geometry ([P17 §6.1], §7.0.2): closed cylinders with outward winding,
//! areas and volumes against analytic shapes, M0 against ρ·volume, skinning data.

mod mesh_support;

use std::collections::HashMap;

use mesh_support::{random_tree, straight, y_tree};
use treefire::mesh::{signed_volume, BranchMesh, ElementKind};
use treefire::params::MeshParams;
use treefire::rod::RodRestState;
use treefire::tree::TreeGraph;

const RHO: f32 = 800.0;

fn mesh(g: &TreeGraph, e: f32) -> BranchMesh {
    let rest = RodRestState::from_tree(g, RHO);
    let params = MeshParams { target_edge_length: e, max_ring_vertices: 64, ..MeshParams::default() };
    BranchMesh::build(g, &rest, &params, RHO).expect("mesh builds")
}

/// Every edge of every cylinder is used by exactly two of that cylinder's triangles,
/// once in each direction (consistent winding).
fn assert_closed(m: &BranchMesh) {
    for (c, cyl) in m.cylinders.iter().enumerate() {
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        let tris = &m.triangles[cyl.first_triangle as usize..(cyl.first_triangle + cyl.triangle_count) as usize];
        for t in tris {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                assert!(
                    a >= cyl.first_vertex && a < cyl.first_vertex + cyl.vertex_count,
                    "cylinder {c} uses a foreign vertex"
                );
                *edges.entry((a, b)).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "cylinder {c}: directed edge {a}->{b} used {n} times");
            assert_eq!(edges.get(&(b, a)), Some(&1), "cylinder {c}: edge {a}-{b} is open or flipped");
        }
        let vol: f64 = tris.iter().map(|t| signed_volume(&m.skin.rest_position, t)).sum();
        assert!(vol > 0.0, "cylinder {c} has inward winding (volume {vol})");
    }
    assert_eq!(m.adjacency.open_edges, 0);
    for (t, a) in m.elements.area.iter().enumerate() {
        assert!(*a > 0.0, "triangle {t} has area {a}");
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn mesh_cylinder_area_volume_and_mass_match_analytic() {
    let (r, l) = (0.05f64, 1.0f64);
    let g = straight(11, l as f32, r as f32, r as f32);
    let m = mesh(&g, (std::f64::consts::TAU * r / 32.0) as f32);
    assert_closed(&m);
    let pi = std::f64::consts::PI;
    let area = 2.0 * pi * r * l + 2.0 * pi * r * r; // lateral + two flat caps
    let vol = pi * r * r * l;
    assert!(rel(m.elements.total_area(), area) < 0.02, "area {} vs {area}", m.elements.total_area());
    assert!(rel(m.enclosed_volume(), vol) < 0.02, "volume {} vs {vol}", m.enclosed_volume());
    let mass = m.elements.total_mass();
    println!(
        "cylinder: area err {:.4}, volume err {:.4}, mass err {:.4}",
        rel(m.elements.total_area(), area),
        rel(m.enclosed_volume(), vol),
        rel(mass, RHO as f64 * vol)
    );
    assert!(rel(mass, RHO as f64 * vol) < 0.02, "Σ M0 {mass} vs ρV {}", RHO as f64 * vol);
    assert!(rel(mass, RHO as f64 * m.enclosed_volume()) < 0.005, "Σ M0 vs ρ·(mesh volume)");
}

#[test]
fn mesh_truncated_cone_area_volume_and_mass_match_analytic() {
    let (r0, r1, l) = (0.08f64, 0.03f64, 1.2f64);
    let g = straight(13, l as f32, r0 as f32, r1 as f32);
    let m = mesh(&g, 0.012);
    assert_closed(&m);
    let pi = std::f64::consts::PI;
    let slant = ((r0 - r1).powi(2) + l * l).sqrt();
    let area = pi * (r0 + r1) * slant + pi * (r0 * r0 + r1 * r1);
    let vol = g.wood_volume();
    println!(
        "cone: area err {:.4}, volume err {:.4}, mass err {:.4}",
        rel(m.elements.total_area(), area),
        rel(m.enclosed_volume(), vol),
        rel(m.elements.total_mass(), RHO as f64 * vol)
    );
    assert!(rel(m.elements.total_area(), area) < 0.02, "area {} vs {area}", m.elements.total_area());
    assert!(rel(m.enclosed_volume(), vol) < 0.02, "volume {} vs {vol}", m.enclosed_volume());
    assert!(rel(m.elements.total_mass(), RHO as f64 * vol) < 0.02, "Σ M0 {} vs ρV", m.elements.total_mass());
    // Depths: lateral H0 is at most the local radius and positive.
    for (k, &h) in m.elements.depth.iter().enumerate() {
        assert!(h > 0.0 && h <= r0 as f32 * 1.0001, "element {k}: H0 = {h}");
    }
}

#[test]
fn mesh_y_and_random_tree_are_closed_and_linked() {
    for g in [y_tree(), random_tree(3_000, 5)] {
        let rest = RodRestState::from_tree(&g, RHO);
        let m = BranchMesh::build(&g, &rest, &MeshParams::default(), RHO).unwrap();
        assert_closed(&m);
        // Σ M0 against ρ × the mesh's own volume (side chains start inside their parent,
        // so the overlap counts twice in both).
        let mass_err = rel(m.elements.total_mass(), RHO as f64 * m.enclosed_volume());
        println!("tree of {} nodes: Σ M0 vs ρ·V_mesh rel err {mass_err:.4}", g.len());
        assert!(mass_err < 0.03);
        // Adjacency symmetric with equal conductances.
        let adj = &m.adjacency;
        for i in 0..m.triangle_count() {
            for (&j, &g_ij) in adj.neighbors(i).iter().zip(adj.conductances(i)) {
                let back = adj.neighbors(j as usize).iter().position(|&k| k as usize == i);
                let back = back.unwrap_or_else(|| panic!("{i}->{j} has no reverse entry"));
                assert_eq!(adj.conductances(j as usize)[back], g_ij);
                assert!(g_ij > 0.0 && g_ij.is_finite());
            }
        }
        // Every side chain is linked to a triangle of its parent chain.
        for c in 1..m.chains.len() {
            let parent = m.chains.parent_chain[c];
            let linked = adj.links.iter().any(|&[child, par]| {
                m.elements.chain[child as usize] == c as u32 && m.elements.chain[par as usize] == parent
            });
            assert!(linked, "chain {c} is not linked to its parent chain {parent}");
        }
        for &[child, par] in &adj.links {
            assert_eq!(m.elements.kind[par as usize], ElementKind::Lateral);
            let d = m.elements.centre[child as usize].distance(m.elements.centre[par as usize]);
            let b = m.chains.chain(m.elements.chain[child as usize] as usize)[0] as usize;
            assert!(d < 4.0 * g.node(b).radius + 2.0 * m.edge_length, "link of length {d} m");
        }
    }
}

#[test]
fn mesh_skinning_weights_and_leaves() {
    let g = random_tree(2_000, 9);
    let rest = RodRestState::from_tree(&g, RHO);
    let m = BranchMesh::build(&g, &rest, &MeshParams::default(), RHO).unwrap();
    let s = &m.skin;
    for v in 0..s.len() {
        let [a, b] = s.particle[v];
        assert_eq!(rest.elem_a[s.element[v] as usize], a);
        assert_eq!(rest.elem_b[s.element[v] as usize], b);
        let w = s.weight[v];
        assert!((w[0] + w[1] - 1.0).abs() < 1e-6 && w[0] >= 0.0 && w[1] >= 0.0);
        // Blending the rest particle positions gives the axis point.
        let blended = g.node(a as usize).position * w[0] + g.node(b as usize).position * w[1];
        assert!(blended.distance(s.axis_point[v]) < 1e-4, "vertex {v}");
        assert!((s.rest_position[v].distance(s.axis_point[v]) - s.rest_depth[v]).abs() < 1e-5);
        assert!((s.rest_normal[v].length() - 1.0).abs() < 1e-4);
        // The normal points away from the axis, so moving inward along it by at most
        // the depth (char deformation, [P17 Eq. 14]) never crosses the axis: the radial
        // component left is d²(1 − cos α) ≥ 0.
        if s.rest_depth[v] > 0.0 {
            let u = (s.rest_position[v] - s.axis_point[v]).normalize();
            assert!(s.rest_normal[v].dot(u) > 0.5, "vertex {v}: normal not outward");
        }
    }
}

#[test]
fn mesh_leaves_attach_to_their_particles() {
    use treefire::glam::Vec3;
    use treefire::tree::{Leaf, RawTree};
    let base = y_tree();
    let mut raw: RawTree = base.clone().into();
    raw.leaves = vec![
        Leaf { node: 8, position: Vec3::new(1.0, 2.0, 0.1), normal: Vec3::Y, area: 0.002 },
        Leaf { node: 0, position: Vec3::new(0.1, 0.0, 0.0), normal: Vec3::X, area: 0.001 },
    ];
    let g = TreeGraph::from_parents(raw).unwrap().graph;
    let rest = RodRestState::from_tree(&g, RHO);
    let m = BranchMesh::build(&g, &rest, &MeshParams::default(), RHO).unwrap();
    assert_eq!(m.leaves.particle.len(), 2);
    for (k, leaf) in g.leaves().iter().enumerate() {
        assert_eq!(m.leaves.particle[k], leaf.node);
        let p = g.node(leaf.node as usize).position + m.leaves.rest_offset[k];
        assert!(p.distance(leaf.position) < 1e-6);
        let e = m.leaves.element[k] as usize;
        assert!(rest.elem_a[e] == leaf.node || rest.elem_b[e] == leaf.node);
    }
}

#[test]
fn mesh_bad_input_is_an_error_not_a_panic() {
    let g = y_tree();
    let other = straight(5, 1.0, 0.05, 0.02);
    let rest = RodRestState::from_tree(&other, RHO);
    assert!(BranchMesh::build(&g, &rest, &MeshParams::default(), RHO).is_err());
    let rest = RodRestState::from_tree(&g, RHO);
    assert!(BranchMesh::build(&g, &rest, &MeshParams::default(), f32::NAN).is_err());
    let bad = MeshParams { min_ring_vertices: 2, ..MeshParams::default() };
    assert!(BranchMesh::build(&g, &rest, &bad, RHO).is_err());
    let tiny = MeshParams { target_edge_length: 1e-7, ..MeshParams::default() };
    let e = BranchMesh::build(&g, &rest, &tiny, RHO).unwrap_err();
    assert!(e.to_string().contains("target_edge_length"), "{e}");
}
