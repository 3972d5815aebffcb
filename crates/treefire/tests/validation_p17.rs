//! The evaluation of [P17 §8] (what `treefire validate` prints), as tests.
//! One parameter set: the defaults with dry wood.
//!
//! - Fig. 13 left: a tipping point with char insulation, none without;
//! - Fig. 13 right: lower c_min → lower mass-loss rate after the tipping point;
//! - §8.1.2 / Fig. 6: 4 cm vs 1 cm dowel, time to 50 % mass ≥ 3× ours, ≤ 1.5× naive;
//! - Fig. 12: Bunsen-burner sticks, vertical 87 ± 6 s, skewed 165 ± 70 s, and
//!   skewed/vertical closer to the real ratio than the paper's.

use treefire::params::CombustionParams;
use treefire::validation::{exposure_checks, stick_burn, stick_checks, Check, ExposureSetup, StickSetup};

fn params() -> CombustionParams {
    CombustionParams { moisture: 0.0, ..Default::default() }
}

fn assert_all(checks: &[Check]) {
    for c in checks {
        assert!(c.passed, "{}: {} (target {})", c.name, c.value, c.target);
    }
}

#[test]
fn constant_exposure_checks_pass() {
    let (checks, _) = exposure_checks(&params(), &ExposureSetup::default());
    let names: Vec<&str> = checks.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "tipping_point_with_char",
            "no_tipping_point_without_char",
            "c_min_ordering",
            "thick_thin_ratio_ours",
            "thick_thin_ratio_naive"
        ]
    );
    assert_all(&checks);
}

#[test]
fn bunsen_burner_sticks_burn_like_the_real_ones() {
    let p = params();
    let s = StickSetup::default();
    let vertical = stick_burn(&p, &s, 0.0).unwrap();
    let skewed = stick_burn(&p, &s, s.skew_deg).unwrap();
    let checks = stick_checks(&vertical, &skewed);
    assert_all(&checks);
}
