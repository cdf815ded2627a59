//! Test 1: a stationary IMU with exact increments stays at rest for 24 h.
use crate::common;

use crate::common::*;
use integrator::{Integrator, IntegratorConfig};
use nalgebra::Vector3;
use shared_types::conventions::Attitude;

#[test]
fn stationary_24h_stays_at_rest() {
    // Expected: exactly zero error. The increments are the exact integrals for an
    // IMU at rest, and rest is an equilibrium of the continuous mechanisation; what
    // remains is rounding and the algorithm's truncation, which must stay below
    // 1 cm in position (brief; well below any sensor effect).
    let c_b_n = Attitude::from_degrees(30.0, 2.0, -3.0).c_o_n();
    let truth = common::stationary_truth(&c_b_n, lat(), 0.5, 0.0);
    let mut nav = Integrator::new(IntegratorConfig::default(), truth);
    let (mut max_pos, mut max_v, mut max_phi) = (0.0_f64, 0.0_f64, 0.0_f64);
    let z = Vector3::zeros();
    run_stationary(&mut nav, &truth, 0.05, 24.0 * 3600.0, &z, &z, |_, phi, dv, dp| {
        max_pos = max_pos.max(dp.norm());
        max_v = max_v.max(dv.norm());
        max_phi = max_phi.max(phi.norm());
    });
    assert!(max_pos < 0.01, "position error {max_pos} m");
    assert!(max_v < 1e-5, "velocity error {max_v} m/s");
    assert!(max_phi < 1e-9, "attitude error {max_phi} rad");
}

#[test]
fn sensor_compensation_removes_known_errors() {
    // With the true drift and bias in the increments and the same values set as
    // compensation, the IMU is exact again: same bound as above over 2 h.
    let c_b_n = Attitude::from_degrees(200.0, -1.0, 4.0).c_o_n();
    let truth = common::stationary_truth(&c_b_n, lat(), -2.0, 0.0);
    let mut nav = Integrator::new(IntegratorConfig::default(), truth);
    let drift = Vector3::new(0.02, -0.01, 0.03) * shared_types::units::DEG_PER_HOUR;
    let bias = Vector3::new(1e-3, -2e-3, 3e-3);
    nav.set_sensor_compensation(drift, bias);
    assert_eq!(nav.sensor_compensation(), (drift, bias));
    let mut max_pos = 0.0_f64;
    run_stationary(&mut nav, &truth, 0.01, 7200.0, &drift, &bias, |_, _, _, dp| {
        max_pos = max_pos.max(dp.norm())
    });
    assert!(max_pos < 0.01, "position error {max_pos} m");
    // Mean rates over the last step are the compensated (true) ones, to the
    // relative rounding of dt = t_k − t_(k−1) at t = 7200 s (≈ 1e-10).
    let c_n_b = c_b_n.transpose();
    let w_true = c_n_b * shared_types::earth::earth_rate_n(lat());
    assert!((nav.w_ib_b() - w_true).norm() < 1e-9 * w_true.norm());
    let f_true = c_n_b * Vector3::new(0.0, 0.0, shared_types::earth::gravity(lat(), 0.0));
    assert!((nav.f_b() - f_true).norm() < 1e-9 * f_true.norm());
    assert!((nav.f_n() - Vector3::new(0.0, 0.0, shared_types::earth::gravity(lat(), 0.0))).norm() < 1e-6);
}
