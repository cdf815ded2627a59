//! Frozen (consider) states: the estimate does not move, and P equals an
//! independent consider-covariance computation.

use crate::common::Rng;
use crate::common::north_nav;
use estimator::state::{BIAS, CUR, DRIFT, N, VEL};
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot, UpdateOutcome};
use nalgebra::{DMatrix, Vector3};

const FROZEN_CURRENT: EstimationMask =
    EstimationMask { gyro_drift: [true; 3], accel_bias: [true; 3], current: false };

#[test]
fn frozen_current_two_state_toy_matches_scalar_consider_recursion_and_monte_carlo() {
    let mut cfg = EstimatorConfig::default();
    // Consistency, not gating, is under test: 30 000 draws would see ~30 gate hits.
    cfg.gates.log_one_component = 1e9;
    let nav = north_nav();
    let (vn, cn) = (VEL.at(1), CUR.at(1));
    let r = cfg.measurement_noise.log_long_mps.powi(2);
    let updates = 30;

    // Independent scalar consider recursion for z = v + c + n, c frozen
    // (Schmidt: K_v = (P_vv + P_vc)/S, K_c = 0; the error of v̂ evolves as
    // e_v⁺ = (1−K)e_v − K c − K n, so):
    // The current's prior is its total: constant part plus stationary Gauss–Markov part.
    let pcc = Estimator::new(cfg).expect("valid").covariance()[(cn, cn)];
    let expected_pcc =
        cfg.initial_sigma.current_mps.powi(2) + cfg.process_noise.current.stationary_variance();
    assert!((pcc / expected_pcc - 1.0).abs() < 1e-15, "current prior {pcc} vs {expected_pcc}");
    let (mut pvv, mut pvc) = (cfg.initial_sigma.velocity_mps.y.powi(2), 0.0_f64);
    for _ in 0..updates {
        let s = pvv + 2.0 * pvc + pcc + r;
        let k = (pvv + pvc) / s;
        let new_pvv = (1.0 - k).powi(2) * pvv - 2.0 * k * (1.0 - k) * pvc + k * k * (pcc + r);
        pvc = (1.0 - k) * pvc - k * pcc;
        pvv = new_pvv;
    }

    // Monte Carlo of the filter itself: the sample variance of the actual error.
    let mut rng = Rng::new(11);
    let runs = 1000;
    let mut sum_sq = 0.0;
    let mut p_filter = None;
    for _ in 0..runs {
        let mut est = Estimator::new(cfg).expect("default config is valid");
        let dv_true = rng.gauss() * cfg.initial_sigma.velocity_mps.y;
        let c_true = rng.gauss() * pcc.sqrt();
        for _ in 0..updates {
            // Computed v_N = 10 = true + δv ⇒ the log reads (10 − δv) − c + n.
            let v_long = nav.v_n.y - dv_true - c_true + rng.gauss() * r.sqrt();
            let out = est.update(&Measurement::LogOneComponent { v_long }, &nav, &FROZEN_CURRENT);
            assert!(matches!(out, UpdateOutcome::Accepted { .. }), "{out:?}");
            assert!(est.state()[cn] == 0.0, "a frozen state must not move");
        }
        sum_sq += (est.state()[vn] - dv_true).powi(2);
        p_filter = Some(*est.covariance());
    }
    let p = p_filter.expect("ran");
    assert!((p[(vn, vn)] - pvv).abs() < 1e-12 * pvv, "P_vv {} vs recursion {pvv}", p[(vn, vn)]);
    assert!((p[(vn, cn)] - pvc).abs() < 1e-12 * pcc, "P_vc {} vs recursion {pvc}", p[(vn, cn)]);
    assert!((p[(cn, cn)] - pcc).abs() <= 1e-15 * pcc, "a frozen state keeps its prior σ without dynamics");
    // Sample variance of 1000 runs: relative σ √(2/1000) = 4.5 %, bound at 3σ.
    let var = sum_sq / f64::from(runs);
    assert!((var / pvv - 1.0).abs() < 0.135, "sample variance {var:.4e} vs consider P_vv {pvv:.4e}");
}

/// Partitioned Schmidt–Kalman update (estimated set s, consider set c), written
/// out independently of the Joseph form (Brown & Hwang, "Introduction to Random
/// Signals and Applied Kalman Filtering", 4th ed., §9.2):
/// `K_s = (P_ss H_sᵀ + P_sc H_cᵀ) S⁻¹`, `P_ss⁺ = P_ss − K_s(H_s P_ss + H_c P_cs)`,
/// `P_sc⁺ = P_sc − K_s(H_s P_sc + H_c P_cc)`, `P_cc⁺ = P_cc`.
fn schmidt(p: &DMatrix<f64>, h: &DMatrix<f64>, r: &DMatrix<f64>, est: &[bool]) -> DMatrix<f64> {
    let s_idx: Vec<usize> = (0..N).filter(|&i| est[i]).collect();
    let c_idx: Vec<usize> = (0..N).filter(|&i| !est[i]).collect();
    let sub = |m: &DMatrix<f64>, rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
    };
    let all_rows: Vec<usize> = (0..h.nrows()).collect();
    let (pss, psc, pcs, pcc) =
        (sub(p, &s_idx, &s_idx), sub(p, &s_idx, &c_idx), sub(p, &c_idx, &s_idx), sub(p, &c_idx, &c_idx));
    let (hs, hc) = (sub(h, &all_rows, &s_idx), sub(h, &all_rows, &c_idx));
    let s = h * p * h.transpose() + r;
    let s_inv = s.try_inverse().expect("S invertible");
    let ks = (&pss * hs.transpose() + &psc * hc.transpose()) * s_inv;
    let pss_new = &pss - &ks * (&hs * &pss + &hc * &pcs);
    let psc_new = &psc - &ks * (&hs * &psc + &hc * &pcc);
    let mut out = p.clone();
    for (i, &a) in s_idx.iter().enumerate() {
        for (j, &b) in s_idx.iter().enumerate() {
            out[(a, b)] = pss_new[(i, j)];
        }
        for (j, &b) in c_idx.iter().enumerate() {
            out[(a, b)] = psc_new[(i, j)];
            out[(b, a)] = psc_new[(i, j)];
        }
    }
    out
}

#[test]
fn frozen_sensor_states_follow_partitioned_schmidt_kalman_through_a_turn() {
    // Log updates during a 90° turn at 1°/s with drifts and biases frozen (the
    // paper's straight-leg mode) and the azimuth drift frozen.
    let cfg = EstimatorConfig::default();
    let mut est = Estimator::new(cfg).expect("valid");
    let mask = EstimationMask::FROZEN;
    let mut rng = Rng::new(5);
    let x0 = *est.state();
    for k in 0..120 {
        let heading = (30.0 + f64::from(k.min(90))).to_radians();
        let att =
            shared_types::conventions::Attitude { heading, pitch: 0.0, roll: 0.1 * (f64::from(k)).sin() };
        let c = att.c_o_n();
        let nav = NavSnapshot {
            t: f64::from(k),
            lat: 1.0,
            lon: 0.0,
            h: 0.0,
            v_n: c * Vector3::new(0.0, 10.0, 0.0),
            c_b_n: c,
            f_n: Vector3::new(0.0, 0.0, 9.8),
            w_ib_b: Vector3::zeros(),
        };
        est.predict(1.0, &nav).expect("valid predict");
        let v_long = 10.0 + rng.gauss() * 0.1;
        let out = est.update(&Measurement::LogOneComponent { v_long }, &nav, &mask);
        assert!(matches!(out, UpdateOutcome::Accepted { .. }), "{out:?}");
        for i in (DRIFT.idx..DRIFT.end()).chain(BIAS.idx..BIAS.end()) {
            assert!(est.state()[i] == x0[i], "frozen state {i} moved");
        }
    }
    // The frozen σ must equal the propagated prior (a zero gain row leaves the
    // parts' block untouched by Joseph): the constant part keeps σ₀² (Φ = 1, no
    // noise: it does not decay), the Gauss–Markov part started at its stationary
    // variance and stays there (e^{−2h/τ}σ² + σ²(1 − e^{−2h/τ}) = σ²), and the
    // two are uncorrelated: σ² = σ₀² + qτ/2.
    let s = est.sigma();
    let gm = cfg.process_noise.gyro_drift;
    let expected = (cfg.initial_sigma.gyro_drift_radps.x.powi(2) + gm.stationary_variance()).sqrt();
    assert!(
        (s[DRIFT.at(0)] / expected - 1.0).abs() < 1e-9,
        "frozen drift σ {} vs constant + stationary Gauss–Markov {expected}",
        s[DRIFT.at(0)]
    );
}

#[test]
fn joseph_with_zeroed_gain_rows_equals_partitioned_schmidt_per_update() {
    let cfg = EstimatorConfig::default();
    let mut est = Estimator::new(cfg).expect("valid");
    let mask =
        EstimationMask { gyro_drift: [true, false, false], accel_bias: [false, true, false], current: true };
    let est_flags: Vec<bool> = (0..N).map(|i| mask.estimates(i)).collect();
    let mut rng = Rng::new(9);
    for k in 0..200 {
        let heading = (30.0 + 0.9 * f64::from(k)).to_radians();
        let att =
            shared_types::conventions::Attitude { heading, pitch: 0.02, roll: 0.1 * f64::from(k).sin() };
        let c = att.c_o_n();
        let nav = NavSnapshot {
            t: f64::from(k),
            lat: 1.0,
            lon: 0.0,
            h: 0.0,
            v_n: c * Vector3::new(0.0, 10.0, 0.0),
            c_b_n: c,
            f_n: c * Vector3::new(0.1, 0.2, 9.8),
            w_ib_b: Vector3::zeros(),
        };
        est.predict(1.0, &nav).expect("valid predict");
        let prior = DMatrix::from_column_slice(N, N, est.covariance().as_slice());
        let x_prior = *est.state();
        let v_long = 10.0 + rng.gauss() * 0.1;
        let lin =
            estimator::measurement::log_one_component(&nav, &x_prior, v_long, &cfg, 1.0).expect("valid");
        let out = est.update(&Measurement::LogOneComponent { v_long }, &nav, &mask);
        assert!(matches!(out, UpdateOutcome::Accepted { .. }), "{out:?}");
        let h = DMatrix::from_column_slice(1, N, lin.H.as_slice());
        let r = DMatrix::from_column_slice(1, 1, lin.R.as_slice());
        let reference = schmidt(&prior, &h, &r, &est_flags);
        for i in 0..N {
            for j in 0..N {
                let scale = (prior[(i, i)] * prior[(j, j)]).sqrt();
                let d = (est.covariance()[(i, j)] - reference[(i, j)]).abs();
                assert!(
                    d <= 1e-9 * scale,
                    "step {k}: P[{i},{j}] {} vs Schmidt {}",
                    est.covariance()[(i, j)],
                    reference[(i, j)]
                );
            }
        }
        for i in 0..N {
            if !est_flags[i] {
                assert!(est.state()[i] == x_prior[i], "frozen state {i} moved");
            }
        }
    }
}
