//! Test 6: rejected increments leave the state unchanged.

use crate::common::*;
use integrator::{ImuIncrement, Integrator, IntegratorConfig, StepError};
use nalgebra::Vector3;
use shared_types::conventions::Attitude;

fn setup() -> (Integrator, nalgebra::Matrix3<f64>) {
    let c_b_n = Attitude::from_degrees(45.0, 1.0, 2.0).c_o_n();
    let truth = stationary_truth(&c_b_n, lat(), 0.1, 3.0);
    let mut nav = Integrator::new(IntegratorConfig::default(), truth);
    let z = Vector3::zeros();
    for k in 1..=5 {
        let imu = stationary_increment(&c_b_n, lat(), 3.0, k as f64 * 0.01, 0.01, &z, &z);
        assert!(nav.step(&imu).is_ok());
    }
    (nav, c_b_n)
}

/// Predicate on the expected error variant.
type Check = fn(&StepError) -> bool;

#[test]
fn bad_increments_are_rejected_and_change_nothing() {
    let (nav, c_b_n) = setup();
    let z = Vector3::zeros();
    let good = stationary_increment(&c_b_n, lat(), 3.0, 0.06, 0.01, &z, &z);
    let mut nan_theta = good;
    nan_theta.dtheta_b.y = f64::NAN;
    let mut inf_dv = good;
    inf_dv.dv_b.z = f64::INFINITY;
    let cases: [(ImuIncrement, Check); 6] = [
        (nan_theta, |e| matches!(e, StepError::NonFinite { field: "dtheta_b", .. })),
        (inf_dv, |e| matches!(e, StepError::NonFinite { field: "dv_b", .. })),
        (ImuIncrement { t: f64::NAN, ..good }, |e| matches!(e, StepError::NonFinite { field: "t", .. })),
        (ImuIncrement { t: 0.05, ..good }, |e| matches!(e, StepError::TimeNotIncreasing { .. })),
        (ImuIncrement { t: 0.04, ..good }, |e| matches!(e, StepError::TimeNotIncreasing { .. })),
        (ImuIncrement { t: 5.0, ..good }, |e| matches!(e, StepError::DtTooLarge { .. })),
    ];
    for (imu, is_expected) in cases {
        let mut a = nav.clone();
        let err = a.step(&imu).expect_err("must be rejected");
        assert!(is_expected(&err), "unexpected error {err}");
        assert!(!err.to_string().is_empty());
        assert_eq!(a.solution(), nav.solution());
        // The hidden state (coning history, extrapolation, vertical loop) is
        // unchanged too: the next good step gives bit-identical results.
        let mut b = nav.clone();
        assert!(a.step(&good).is_ok() && b.step(&good).is_ok());
        assert_eq!(a.solution(), b.solution());
        assert_eq!(a.f_n(), b.f_n());
    }
}

#[test]
fn max_dt_is_configurable() {
    let (mut nav, c_b_n) = setup();
    let z = Vector3::zeros();
    nav.set_max_dt(10.0);
    assert_eq!(nav.max_dt(), 10.0);
    assert!(nav.step(&stationary_increment(&c_b_n, lat(), 3.0, 5.05, 5.0, &z, &z)).is_ok());
    nav.set_max_dt(0.5);
    let r = nav.step(&stationary_increment(&c_b_n, lat(), 3.0, 6.05, 1.0, &z, &z));
    assert!(
        matches!(r, Err(StepError::DtTooLarge { dt, max_dt, .. }) if (dt - 1.0).abs() < 1e-9 && max_dt == 0.5)
    );
}
