//! Surface Laplacian on the per-triangle field ([P17 Eq. 12], §6.2.1): zero on
//! constants, conservative, and heat diffusing along a long thin cylinder follows
//! the 1D analytic solution, more closely on a finer mesh.

mod mesh_support;

use mesh_support::{random_tree, straight};
use treefire::mesh::{BranchMesh, ElementKind};
use treefire::params::MeshParams;
use treefire::rod::RodRestState;

fn build(g: &treefire::tree::TreeGraph, params: &MeshParams) -> BranchMesh {
    let rest = RodRestState::from_tree(g, 800.0);
    BranchMesh::build(g, &rest, params, 800.0).unwrap()
}

#[test]
fn mesh_laplacian_of_a_constant_is_zero_and_heat_is_conserved() {
    let g = random_tree(3_000, 4);
    let m = build(&g, &MeshParams::default());
    let n = m.triangle_count();
    let mut out = vec![1.0f32; n];
    m.apply_laplacian(&vec![37.5; n], &mut out);
    assert!(out.iter().all(|&x| x == 0.0), "Laplacian of a constant is not zero");
    // Σ A_i (∇²f)_i = 0 for any f (symmetric conductances).
    let f: Vec<f32> = m.elements.centre.iter().map(|c| (3.0 * c.x).sin() + c.y * c.y).collect();
    m.apply_laplacian(&f, &mut out);
    let total: f64 = out.iter().zip(&m.elements.area).map(|(&l, &a)| l as f64 * a as f64).sum();
    let scale: f64 = out.iter().zip(&m.elements.area).map(|(&l, &a)| (l as f64 * a as f64).abs()).sum();
    assert!(total.abs() < 1e-4 * scale, "Σ A ∇²f = {total} (scale {scale})");
}

/// Max error of explicit diffusion of a Gaussian along a cylinder against the 1D solution
/// T = σ0/σ(t) · exp(−(y − y0)²/(2σ(t)²)), σ² = σ0² + 2at, on the lateral triangles.
fn gaussian_diffusion_error(e: f32) -> (f64, usize) {
    let (len, r) = (2.0f32, 0.05f32);
    let g = straight(21, len, r, r);
    let m = build(&g, &MeshParams { target_edge_length: e, max_ring_vertices: 128, ..MeshParams::default() });
    let (a, s0, y0) = (1.0f64, 0.1f64, 1.0f64);
    let t_end = (0.15f64 * 0.15 - s0 * s0) / (2.0 * a);
    let exact = |y: f64, t: f64| {
        let s2 = s0 * s0 + 2.0 * a * t;
        (s0 * s0 / s2).sqrt() * (-(y - y0).powi(2) / (2.0 * s2)).exp()
    };
    let n = m.triangle_count();
    let mut f: Vec<f32> = m.elements.centre.iter().map(|c| exact(c.y as f64, 0.0) as f32).collect();
    let mut lap = vec![0f32; n];
    let dt_max = 1.0 / (a as f32 * m.laplacian.max_row_sum());
    let steps = (t_end / (0.5 * dt_max as f64)).ceil() as usize;
    let dt = (t_end / steps as f64) as f32;
    for _ in 0..steps {
        m.apply_laplacian(&f, &mut lap);
        for (fi, li) in f.iter_mut().zip(&lap) {
            *fi += dt * a as f32 * li;
        }
    }
    let mut err = 0f64;
    for ((fi, kind), c) in f.iter().zip(&m.elements.kind).zip(&m.elements.centre) {
        if *kind == ElementKind::Lateral {
            err = err.max((*fi as f64 - exact(c.y as f64, t_end)).abs());
        }
    }
    (err, n)
}

#[test]
fn mesh_diffusion_along_a_cylinder_matches_1d_solution_and_converges() {
    let e0 = std::f32::consts::TAU * 0.05 / 12.0;
    let (err_coarse, n_coarse) = gaussian_diffusion_error(e0);
    let (err_fine, n_fine) = gaussian_diffusion_error(0.5 * e0);
    println!(
        "diffusion max error: {err_coarse:.5} ({n_coarse} tris), {err_fine:.5} ({n_fine} tris), ratio {:.2}",
        err_coarse / err_fine
    );
    assert!(err_coarse < 0.03, "coarse error {err_coarse}");
    assert!(err_fine < 0.6 * err_coarse, "no convergence: {err_coarse} -> {err_fine}");
}
