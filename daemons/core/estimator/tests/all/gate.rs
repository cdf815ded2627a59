//! The χ² innovation gate: a 100 m GNSS position jump is rejected (x, P
//! untouched), normal 3 m fixes are accepted; counters per kind.

use crate::common::Rng;
use estimator::config::CHI2_999_DOF3;
use estimator::{
    EstimationMask, Estimator, EstimatorConfig, Measurement, MeasurementKind, NavSnapshot, UpdateOutcome,
};
use nalgebra::{Matrix3, Vector3};
use shared_types::earth;

#[test]
fn gate_rejects_a_100_m_jump_and_accepts_normal_fixes() {
    let nav = NavSnapshot {
        t: 0.0,
        lat: 0.9,
        lon: 0.3,
        h: 0.0,
        v_n: Vector3::zeros(),
        c_b_n: Matrix3::identity(),
        f_n: Vector3::new(0.0, 0.0, earth::gravity(0.9, 0.0)),
        w_ib_b: Vector3::zeros(),
    };
    let (m_lat, m_lon) = crate::common::metric(nav.lat, nav.h);
    let mut est = Estimator::new(EstimatorConfig::default()).expect("valid");
    let mut rng = Rng::new(3);
    let sigma = 3.0;
    let fix = |rng: &mut Rng, north_offset: f64| Measurement::GnssPosition {
        lat: nav.lat + (rng.gauss() * sigma + north_offset) / m_lat,
        lon: nav.lon + rng.gauss() * sigma / m_lon,
        h: rng.gauss() * sigma * 5.0 / 3.0,
        sigma_m: Some(sigma),
    };
    // 60 fixes drawn with the σ the filter is told: each passes the 99.9 % gate
    // with probability 0.999 (seeded, so the draw is fixed).
    for _ in 0..60 {
        est.predict(1.0, &nav).expect("valid");
        let out = est.update(&fix(&mut rng, 0.0), &nav, &EstimationMask::ALL);
        assert!(matches!(out, UpdateOutcome::Accepted { dof: 3, .. }), "{out:?}");
        est.take_correction();
    }
    est.predict(1.0, &nav).expect("valid");
    let (x, p) = (*est.state(), *est.covariance());
    let out = est.update(&fix(&mut rng, 100.0), &nav, &EstimationMask::ALL);
    match out {
        UpdateOutcome::Rejected { nis, threshold } => {
            assert_eq!(threshold, CHI2_999_DOF3);
            // σ_pos ≈ 1–3 m after 60 fixes: NIS ≈ 100²/(σ² + 3²) ≥ 500.
            assert!(nis > 500.0, "nis {nis}");
        }
        other => panic!("jump not rejected: {other:?}"),
    }
    assert!(*est.state() == x && *est.covariance() == p, "a rejection must leave x and P untouched");
    let out = est.update(&fix(&mut rng, 0.0), &nav, &EstimationMask::ALL);
    assert!(matches!(out, UpdateOutcome::Accepted { .. }), "{out:?}");
    let c = est.gate_counters().of(MeasurementKind::GnssPosition);
    assert_eq!((c.accepted, c.rejected, c.skipped, c.failed), (61, 1, 0, 0));
    assert_eq!(est.gate_counters().of(MeasurementKind::GnssVelocity).accepted, 0);
}

#[test]
fn invalid_inputs_are_skipped_not_applied() {
    let nav = NavSnapshot {
        t: 0.0,
        lat: 0.9,
        lon: 0.3,
        h: 0.0,
        v_n: Vector3::zeros(),
        c_b_n: Matrix3::identity(),
        f_n: Vector3::new(0.0, 0.0, 9.8),
        w_ib_b: Vector3::zeros(),
    };
    let mut est = Estimator::new(EstimatorConfig::default()).expect("valid");
    let p = *est.covariance();
    let bad = [
        Measurement::GnssPosition { lat: f64::NAN, lon: 0.3, h: 0.0, sigma_m: None },
        Measurement::GnssVelocity { v_n: Vector3::zeros(), sigma_mps: Some(-1.0) },
        Measurement::LogOneComponent { v_long: f64::INFINITY },
    ];
    for m in bad {
        assert!(matches!(est.update(&m, &nav, &EstimationMask::ALL), UpdateOutcome::Skipped(_)));
    }
    let out = est.update_scaled(&Measurement::Height { h_ref: 0.0 }, &nav, &EstimationMask::ALL, 0.0);
    assert!(matches!(out, UpdateOutcome::Skipped(_)));
    assert!(*est.covariance() == p);
    assert!(est.predict(-1.0, &nav).is_err());
    assert!(est.predict(f64::NAN, &nav).is_err());
}

#[test]
fn noise_scale_enters_s_as_expected() {
    // Fresh filter, height update: S = σ_U0² + r_scale·σ_heave² (H picks δr_U
    // alone), ν = h' − h_ref; the NIS must be ν²/S by hand.
    let cfg = EstimatorConfig::default();
    let nav = NavSnapshot {
        t: 0.0,
        lat: 0.9,
        lon: 0.3,
        h: 2.0,
        v_n: Vector3::zeros(),
        c_b_n: Matrix3::identity(),
        f_n: Vector3::new(0.0, 0.0, 9.8),
        w_ib_b: Vector3::zeros(),
    };
    for scale in [1.0, 4.0, 25.0] {
        let mut est = Estimator::new(cfg).expect("valid");
        let out = est.update_scaled(&Measurement::Height { h_ref: 0.0 }, &nav, &EstimationMask::ALL, scale);
        let s = cfg.initial_sigma.position_m.z.powi(2) + scale * cfg.measurement_noise.height_m.powi(2);
        match out {
            UpdateOutcome::Accepted { nis, dof: 1 } => {
                assert!((nis - 4.0 / s).abs() < 1e-12, "{nis} vs {}", 4.0 / s)
            }
            other => panic!("{other:?}"),
        }
    }
}
