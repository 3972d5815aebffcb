//! Prints the constant-exposure checks of `treefire validate` (fast: no fluid): `cargo run --release --example exposure`.
use treefire::params::CombustionParams;
use treefire::validation::{exposure_checks, ExposureSetup};
fn main() {
    let p = CombustionParams { moisture: 0.0, ..Default::default() };
    let (checks, _) = exposure_checks(&p, &ExposureSetup::default());
    for c in checks {
        println!("{:<32} {:>5} {:>10.3}  {}", c.name, c.passed, c.value, c.target);
    }
}
