//! Feedback (take_correction) and long-step propagation.

use crate::common::metric;
use estimator::config::GaussMarkov;
use estimator::error_model::system_matrix;
use estimator::state::{ATT, BIAS, CUR, DRIFT, N, POS, StateMatrix, StateVector, VEL};
use estimator::{Estimator, EstimatorConfig, NavSnapshot};
use nalgebra::Vector3;
use shared_types::conventions::Attitude;

fn nav() -> NavSnapshot {
    let c = Attitude { heading: 0.7, pitch: 0.01, roll: -0.03 }.c_o_n();
    NavSnapshot {
        t: 0.0,
        lat: 1.0,
        lon: 0.2,
        h: 12.0,
        v_n: c * Vector3::new(0.0, 10.0, 0.0),
        c_b_n: c,
        f_n: c * Vector3::new(0.1, 0.0, 9.81),
        w_ib_b: Vector3::zeros(),
    }
}

#[test]
fn correction_returns_errors_in_radians_and_keeps_the_current() {
    let mut est = Estimator::new(EstimatorConfig::default()).expect("valid");
    let n = nav();
    est.predict(0.0, &n).expect("valid");
    let mut x = StateVector::zeros();
    for i in 0..N {
        x[i] = (i + 1) as f64 * 1e-3;
    }
    est.set_state(x, *est.covariance()).expect("valid P");
    let c = est.take_correction();
    let (m_lat, m_lon) = metric(n.lat, n.h);
    assert_eq!(c.phi_n, x.fixed_rows::<3>(ATT.idx).into_owned());
    assert_eq!(c.dv_n, x.fixed_rows::<3>(VEL.idx).into_owned());
    assert!((c.d_lat - x[POS.at(1)] / m_lat).abs() < 1e-18);
    assert!((c.d_lon - x[POS.at(0)] / m_lon).abs() < 1e-18);
    assert_eq!(c.d_h, x[POS.at(2)]);
    // The totals were split into constant and Gauss–Markov parts by set_state
    // (weights summing to 1) and are added back: equal to rounding.
    assert!((c.gyro_drift_b - x.fixed_rows::<3>(DRIFT.idx)).amax() < 1e-17, "{}", c.gyro_drift_b);
    assert!((c.accel_bias_b - x.fixed_rows::<3>(BIAS.idx)).amax() < 1e-17, "{}", c.accel_bias_b);
    let after = est.state();
    for i in 0..CUR.idx {
        assert_eq!(after[i], 0.0, "fed-back state {i} must be zeroed");
    }
    assert!((after[CUR.at(0)] - x[CUR.at(0)]).abs() < 1e-17, "the current is not fed back");
}

/// e^{A} by scaling and squaring with a 20-term Taylor series (Moler & Van Loan,
/// "Nineteen dubious ways…", method 3) — an independent reference for Φ.
fn expm(a: &StateMatrix) -> StateMatrix {
    let s = 10;
    let a = a / f64::from(1 << s);
    let mut term = StateMatrix::identity();
    let mut sum = StateMatrix::identity();
    for k in 1..20 {
        term = term * a / f64::from(k);
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

#[test]
fn a_long_predict_is_sub_stepped_and_matches_the_matrix_exponential() {
    let mut cfg = EstimatorConfig::default();
    cfg.process_noise.gyro_arw_psd = Vector3::zeros();
    cfg.process_noise.accel_vrw_psd = Vector3::zeros();
    // No Gauss–Markov noise: the reported P then evolves as the 17-state F alone.
    cfg.process_noise.gyro_drift = GaussMarkov::random_walk(0.0);
    cfg.process_noise.accel_bias = GaussMarkov::random_walk(0.0);
    cfg.process_noise.current = GaussMarkov::random_walk(0.0);
    let mut est = Estimator::new(cfg).expect("valid");
    let n = nav();
    let p0 = *est.covariance();
    let dt = 60.0; // 60 sub-steps of 1 s
    est.predict(dt, &n).expect("valid");
    let phi = expm(&(system_matrix(&n) * dt));
    let want = phi * p0 * phi.transpose();
    for i in 0..N {
        for j in 0..N {
            let scale = (want[(i, i)] * want[(j, j)]).sqrt();
            let d = (est.covariance()[(i, j)] - want[(i, j)]).abs();
            // n steps of I + FΔt + ½(FΔt)² give the F³ terms of e^{FT} with the
            // coefficient (n³ − n)/6 instead of n³/6: a relative error 1/n² of the
            // third-order couplings (e.g. φ_U →ω_N→ φ_E →g→ δv_N → δr_N, whose
            // share of P is ~2 % here): ≈ 5e-6 of the scale; bound 2e-5.
            assert!(d < 2e-5 * scale, "P[{i},{j}] {} vs expm {}", est.covariance()[(i, j)], want[(i, j)]);
        }
    }
}
