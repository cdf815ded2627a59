//! Issue requirement: on ideal simulated data the free-inertial solution
//! (integrator alone, no GNSS or log given to the navigator) follows the truth.
//!
//! Data: `scenarios/ideal-2h-90deg.toml` — ideal IMU (every error off), no
//! current, the paper's motion (10 m/s, heading 30°, yaw 1°/15 s, pitch
//! 2°/12 s, roll 6°/6 s) for 2 h with a 90° starboard turn at 1°/s at 1 h.
//! The IMU increments are the exact integrals of the motion (sim README), so
//! any error is the strapdown algorithm's own (coning/sculling truncation,
//! rounding).
//!
//! Vertical channel: a free-inertial run damps the height toward `h_ref = 0`
//! (method.md eq. 4, the sea surface). The scenario's heave (0.5 m, 8 s) makes
//! the true height differ from that reference, and the damping would then feed
//! the heave into the vertical velocity and, through the Coriolis and the
//! transport terms, into the horizontal channels — an error of the *reference*,
//! not of the algorithm. So the test sets the heave amplitude to 0: the true
//! height is then exactly 0 and the reference is true.
//!
//! Requirement (issue): max horizontal position error < 0.5 m, max horizontal
//! velocity error < 1e-3 m/s, max |φ| < 1 arcsec, compared with the truth at
//! every navigation output (10 Hz here, truth at 10 Hz at the same times).
//!
//! Measured (this commit, printed by the tests with `--nocapture`):
//! * 100 Hz: position 2.2e-3 m, velocity 2.9e-6 m/s, |φ| 1.3e-4 arcsec,
//!   |height error| 2.7e-3 m;
//! * 20 Hz: position 6.0e-2 m, velocity 7.1e-5 m/s, |φ| 4.2e-3 arcsec,
//!   |height error| 6.8e-2 m (third-order coning/sculling residuals grow as dt²).
//!
//! The margins to the requirement are large; the assertions are the requirement's.

use e2e_tests::{ErrorMaxima, Streams, nav_errors, run_config, run_in_memory, simulate_in_memory};
use sim::Scenario;

fn ideal_scenario(imu_rate_hz: f64) -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/ideal-2h-90deg.toml");
    let mut s = Scenario::from_file(std::path::Path::new(path)).expect("scenarios/ideal-2h-90deg.toml");
    // The premise of the requirement: ideal sensors, no current, 2 h, one 90° turn at 1°/s.
    assert!(s.imu.ideal && s.current.sigma_mps == 0.0 && s.duration_s == 7200.0);
    assert_eq!(s.turns.len(), 1);
    assert_eq!((s.turns[0].angle_deg, s.turns[0].rate_dps), (90.0, 1.0));
    // Height reference true (see the module doc).
    s.motion.heave.amplitude_m = 0.0;
    s.imu_rate_hz = imu_rate_hz;
    // Truth at the navigation output times only (10 Hz), to keep the memory small.
    s.truth_rate_hz = 10.0;
    s
}

fn maxima(imu_rate_hz: f64) -> ErrorMaxima {
    let scenario = ideal_scenario(imu_rate_hz);
    let rec = simulate_in_memory(&scenario).expect("simulate");
    // No GNSS or log handed over: free inertial, vertical damped to h_ref = 0.
    let cfg = run_config(
        &rec,
        &scenario,
        "[output]\nnav_rate_hz = 10\n[vertical]\nmode = \"damped\"\nh_ref_m = 0\n",
    )
    .expect("nav.toml");
    assert_eq!(rec.imu.len() as u64, scenario.imu_periods() + 1);
    let (nav, out) = run_in_memory(cfg, &rec, Streams::NONE).expect("run");
    assert!(nav.estimator().is_none(), "a run without measurements must be free inertial");
    // Every output compared: 2 h at 10 Hz plus the start row.
    assert_eq!(out.nav.len(), 72_001);
    let errors = nav_errors(&out.nav, &rec.truth).expect("errors");
    ErrorMaxima::of(&errors)
}

fn check(m: &ErrorMaxima, rate: f64) {
    println!("{rate} Hz: {m}");
    assert!(m.horizontal_position_m < 0.5, "{rate} Hz IMU: {m}");
    assert!(m.horizontal_velocity_mps < 1e-3, "{rate} Hz IMU: {m}");
    assert!(m.attitude_arcsec() < 1.0, "{rate} Hz IMU: {m}");
}

#[test]
fn ideal_data_100_hz_free_inertial_meets_the_requirement() {
    check(&maxima(100.0), 100.0);
}

#[test]
fn ideal_data_20_hz_free_inertial_meets_the_requirement() {
    // The sea trial's IMU rate (method.md): coning and sculling over 50 ms of 6 s roll.
    check(&maxima(20.0), 20.0);
}
