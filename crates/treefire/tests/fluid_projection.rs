//! Pressure projection ([P17 §5]): divergence falls monotonically with the
//! Jacobi iteration count, and by at least 100× with multigrid and MG-PCG.

use treefire::fluid::{FluidDomain, FluidSolver};
use treefire::glam::Vec3;
use treefire::params::{FluidParams, ProjectionSolver, SimulationParams};

fn solver(p: &FluidParams) -> FluidSolver {
    let d = FluidDomain::explicit(Vec3::ZERO, Vec3::new(1.6, 1.6, 1.2), p).unwrap();
    let mut s = FluidSolver::new(d, p, &SimulationParams::default(), vec![]).unwrap();
    // A deterministic, rough velocity field.
    let v = s.velocity_mut();
    for (c, comp) in [&mut v.u, &mut v.v, &mut v.w].into_iter().enumerate() {
        for (n, x) in comp.iter_mut().enumerate() {
            let h = (n as u64 * 2654435761 + c as u64 * 97) % 1000;
            *x = h as f32 / 500.0 - 1.0 + (n as f32 * 0.001).sin();
        }
    }
    s
}

fn params(solver: ProjectionSolver, jacobi: u32, cycles: u32) -> FluidParams {
    FluidParams {
        velocity_resolution: 32,
        solver,
        jacobi_iterations: jacobi,
        multigrid_cycles: cycles,
        ..Default::default()
    }
}

#[test]
fn jacobi_divergence_falls_monotonically_with_iterations() {
    let mut last = f32::INFINITY;
    let d0 = solver(&params(ProjectionSolver::Jacobi, 1, 1)).divergence_rms();
    for it in [1, 5, 10, 20, 40, 80, 160] {
        let mut s = solver(&params(ProjectionSolver::Jacobi, it, 1));
        s.project_now();
        let d = s.divergence_rms();
        println!("jacobi {it:4}: rms div {d:.4e} (initial {d0:.4e})");
        assert!(d < last, "{it} iterations: {d} !< {last}");
        assert!(d < d0);
        last = d;
    }
}

#[test]
fn multigrid_and_mgpcg_reduce_divergence_by_100x() {
    for (kind, cycles) in [(ProjectionSolver::Multigrid, 4), (ProjectionSolver::MgPcg, 4)] {
        let mut s = solver(&params(kind, 1, cycles));
        let d0 = s.divergence_rms();
        s.project_now();
        let d1 = s.divergence_rms();
        println!("{kind:?} x{cycles}: {d0:.4e} -> {d1:.4e} ({:.0}x)", d0 / d1);
        assert!(d0 / d1 >= 100.0, "{kind:?}: only {}x", d0 / d1);
    }
    // Jacobi at 40 iterations for comparison: far less.
    let mut s = solver(&params(ProjectionSolver::Jacobi, 40, 1));
    let d0 = s.divergence_rms();
    s.project_now();
    println!("Jacobi x40: {:.1}x", d0 / s.divergence_rms());
}
