//! The navigators start from the true state plus `Case::start_error_deg`
//! (the second Monte Carlo case draws it from the filter's prior).

use paper::cases::{main_case, maneuver_on};
use paper::harness::run_case;

#[test]
fn the_start_error_is_the_initial_attitude_error() {
    // 20 s of the main case: the first sample (t = 10 s) carries the start error
    // less what 10 GNSS fixes and the level's Schuler dynamics removed in 10 s —
    // nothing visible at 0.05° (the level is observed through the velocity, whose
    // error after 10 s is g·φ·t = 0.09 m/s, two σ of one fix: the filter moves φ by
    // a small fraction of P0). Tolerance 0.01°.
    let mut c = main_case(1).expect("embedded scenario parses");
    c.scenario.duration_s = 20.0;
    c.scenario.turns.clear();
    c.start_error_deg = [0.0, 0.05, -0.04];
    let r = run_case(&c.name, &c.scenario, &[maneuver_on()], 10.0, c.start_error_deg).expect("runs");
    let s = r[0].samples.first().expect("a sample");
    assert!(s.hpr_err_deg[0].abs() < 0.01, "heading error {}", s.hpr_err_deg[0]);
    assert!((s.hpr_err_deg[1] - 0.05).abs() < 0.01, "pitch error {}", s.hpr_err_deg[1]);
    assert!((s.hpr_err_deg[2] + 0.04).abs() < 0.01, "roll error {}", s.hpr_err_deg[2]);
}
