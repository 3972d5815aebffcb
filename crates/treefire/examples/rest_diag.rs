//! Diagnostic: a tree file's rods at rest under gravity, no fire.
use treefire::glam::Vec3;
use treefire::params::{Params, RodParams};
use treefire::rod::{RodRestState, RodState};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let units = argv.get(2).map(|u| treefire::tree::Units::parse(u).unwrap()).unwrap_or_default();
    let loaded = treefire::tree::load_with(argv[0].as_ref(), &treefire::tree::LoadOptions { format: None, units })?;
    for w in &loaded.warnings { println!("warn: {w}"); }
    let frames: usize = argv.get(1).map(|a| a.parse().unwrap()).unwrap_or(100);
    let graph = loaded.graph.transformed(Vec3::ZERO, treefire::glam::Quat::IDENTITY, 1.0);
    let p = Params::default();
    let rho = p.combustion.rho;
    let rest = RodRestState::from_tree(&graph, rho);
    println!("skeleton cones {:.3} L, side-corrected rods {:.3} L", graph.wood_volume() * 1e3, rest.total_mass() / rho as f64 * 1e3);
    let model = treefire::model::TreeModel::build(graph.clone(), &p.mesh, rho)?;
    println!("mesh {:.3} L", model.wood_mass() / rho as f64 * 1e3);
    let rp = RodParams::default();
    let mut s = RodState::new(&rest, &rp, rho);
    let g = Vec3::new(0.0, -9.81, 0.0);
    s.preload(g);
    let ne = s.element_count();
    let lens: Vec<f32> = s.rest_length.clone();
    let mut sorted = lens.clone(); sorted.sort_by(f32::total_cmp);
    println!("elements {ne}, length min {:.2e} p10 {:.2e} median {:.2e}", sorted[0], sorted[ne/10], sorted[ne/2]);
    let mut j = vec![0.0; ne];
    for f in 0..frames {
        s.step(p.simulation.dt, g);
        s.joint_strains(rp.strain_unit, &mut j);
        let mut nb = 0;
        let mut worst = (0.0f32, 0usize, 0.0f32);
        for e in 0..ne {
            if !s.joint_alive[e] { continue; }
            let emax = treefire::rod::breaking::max_strain(p.combustion.c_d, 2.0 * s.elem_radius[e], 1.0, 1.0);
            let ratio = j[e] / emax;
            if ratio > worst.0 { worst = (ratio, e, j[e]); }
            if j[e] > emax { nb += 1; }
        }
        let maxd = (0..s.particle_count()).map(|i| (s.x[i] - s.rest_x[i]).length()).fold(0.0f32, f32::max);
        if f < 5 || f % 20 == 0 {
            let e = worst.1;
            let ss = s.stretch_shear_strain(e).length() / rp.strain_unit;
            let bt = treefire::rod::breaking::bend_twist_surface_strain(s.bend_twist_strain(e), s.joint_length[e], s.elem_radius[e]) / rp.strain_unit;
            println!("frame {f}: over {nb}, maxdisp {maxd:.3e} m, worst e{e} ratio {:.2} strain {:.1} (ss {ss:.1} bt {bt:.1}) len {:.3e} r {:.3e} lbar {:.3e}", worst.0, worst.2, s.rest_length[e], s.elem_radius[e], s.joint_length[e]);
        }
    }
    Ok(())
}
