//! Runs one Bunsen-burner stick of `treefire validate`: `stick TILT_DEG [RADIUS_M]`.
use treefire::params::CombustionParams;
use treefire::validation::{stick_burn, StickSetup};
fn main() {
    let a: Vec<f32> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mut p = CombustionParams { moisture: 0.0, ..Default::default() };
    if let Some(&l) = a.get(2) {
        p.flame_length = l;
    }
    let mut s = StickSetup::default();
    if let Some(&r) = a.get(1) {
        s.radius = r;
    }
    let r = stick_burn(&p, &s, a[0]).unwrap();
    let peak = r.heat_w.iter().cloned().fold(0.0, f64::max);
    println!(
        "tilt {}: ignition {:?} flame-out {:?} burn {:?} peak {:.0} W final mass {:.3}",
        a[0],
        r.ignition_s,
        r.flame_out_s,
        r.burn_time_s,
        peak,
        r.curve.mass_fraction.last().unwrap()
    );
}
