//! P stays symmetric and positive definite over 10⁴ random predict/update cycles
//! (random attitude, latitude, speed, dt incl. sub-stepped ones, measurement kind,
//! mask, feedback).

use crate::common::Rng;
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot, UpdateOutcome};
use nalgebra::Vector3;
use shared_types::conventions::Attitude;

#[test]
fn covariance_stays_symmetric_and_positive_definite() {
    let mut rng = Rng::new(2024);
    let mut est = Estimator::new(EstimatorConfig::default()).expect("valid");
    let mut accepted = 0;
    for k in 0..10_000 {
        let att = Attitude {
            heading: rng.range(0.0, std::f64::consts::TAU),
            pitch: rng.range(-0.05, 0.05),
            roll: rng.range(-0.15, 0.15),
        };
        let c = att.c_o_n();
        let speed = rng.range(0.0, 15.0);
        let nav = NavSnapshot {
            t: f64::from(k),
            lat: rng.range(-1.4, 1.4),
            lon: rng.range(-3.0, 3.0),
            h: rng.range(-5.0, 5.0),
            v_n: c * Vector3::new(rng.gauss() * 0.5, speed, rng.gauss() * 0.1),
            c_b_n: c,
            f_n: Vector3::new(rng.gauss() * 0.3, rng.gauss() * 0.3, 9.8 + rng.gauss() * 0.3),
            w_ib_b: rng.gauss3(0.01),
        };
        let dt = if k % 97 == 0 { rng.range(2.0, 30.0) } else { rng.range(0.1, 1.0) };
        est.predict(dt, &nav).expect("valid predict");
        let mask = EstimationMask {
            gyro_drift: [rng.uniform() < 0.5, rng.uniform() < 0.5, rng.uniform() < 0.2],
            accel_bias: [rng.uniform() < 0.5, rng.uniform() < 0.5, rng.uniform() < 0.5],
            current: rng.uniform() < 0.9,
        };
        let bow = c.column(1).into_owned();
        let m = match k % 5 {
            0 => Measurement::GnssPosition {
                lat: nav.lat + rng.gauss() * 5e-7,
                lon: nav.lon,
                h: rng.gauss() * 3.0,
                sigma_m: Some(rng.range(1.0, 10.0)),
            },
            1 => Measurement::GnssVelocity { v_n: nav.v_n + rng.gauss3(0.05), sigma_mps: None },
            2 => Measurement::LogOneComponent { v_long: bow.dot(&nav.v_n) + rng.gauss() * 0.2 },
            3 => Measurement::LogTwoComponent {
                v_long: bow.dot(&nav.v_n) + rng.gauss() * 0.2,
                v_trans: rng.gauss() * 0.3,
            },
            _ => Measurement::Height { h_ref: 0.0 },
        };
        let out = est.update(&m, &nav, &mask);
        assert!(!matches!(out, UpdateOutcome::Failed(_)), "cycle {k}: {out:?}");
        if matches!(out, UpdateOutcome::Accepted { .. }) {
            accepted += 1;
        }
        if rng.uniform() < 0.7 {
            est.take_correction();
        }
        let p = est.covariance();
        assert!(*p == p.transpose(), "cycle {k}: P not symmetric");
        assert!(p.cholesky().is_some(), "cycle {k}: P not positive definite");
    }
    assert!(est.health().is_none());
    // The random measurements are only loosely consistent with P (the transverse
    // log reads noise around 0): most, not all, pass the gate; enough to exercise
    // the update.
    assert!(accepted > 5_000, "accepted {accepted}");
}
