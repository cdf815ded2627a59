//! GNSS velocity without a vertical component (NMEA gives none; docs/nmea.md
//! "Vertical velocity"): a NaN `v_U` makes a 2-row update with its own χ²₂ gate,
//! never a `v_U = 0` measurement.

use estimator::config::{CHI2_999_DOF2, MeasurementNoise};
use estimator::state::VEL;
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot, UpdateOutcome};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use shared_types::earth;

fn snapshot() -> NavSnapshot {
    NavSnapshot {
        t: 0.0,
        lat: 0.9,
        lon: 0.3,
        h: 0.0,
        v_n: Vector3::new(3.0, 4.0, 0.3),
        c_b_n: Matrix3::identity(),
        f_n: Vector3::new(0.0, 0.0, earth::gravity(0.9, 0.0)),
        w_ib_b: Vector3::zeros(),
    }
}

fn predicted() -> Estimator {
    let mut est = Estimator::new(EstimatorConfig::default()).expect("valid");
    // A few minutes of prediction correlate the states (the check below is then
    // not only of a diagonal P).
    for _ in 0..200 {
        est.predict(1.0, &snapshot()).expect("valid");
    }
    est
}

#[test]
fn nan_vertical_velocity_is_a_two_row_update_equal_to_an_independent_computation() {
    let nav = snapshot();
    let mut est = predicted();
    let p = *est.covariance();
    let noise: MeasurementNoise = est.config().measurement_noise;
    let meas = Vector2::new(3.08, 3.95);
    let out = est.update(
        &Measurement::GnssVelocity { v_n: Vector3::new(meas.x, meas.y, f64::NAN), sigma_mps: None },
        &nav,
        &EstimationMask::ALL,
    );
    // Independent: ν = v_EN − y (x̂ = 0), S = P_EN,EN + σ² I, K = P_:,EN S⁻¹.
    let (e, n) = (VEL.at(0), VEL.at(1));
    let nu = Vector2::new(nav.v_n.x - meas.x, nav.v_n.y - meas.y);
    let s2 = noise.gnss_velocity_horizontal_mps.powi(2);
    let s = Matrix2::new(p[(e, e)] + s2, p[(e, n)], p[(n, e)], p[(n, n)] + s2);
    let s_inv = s.try_inverse().expect("S invertible");
    let nis_expected = nu.dot(&(s_inv * nu));
    match out {
        UpdateOutcome::Accepted { nis, dof } => {
            assert_eq!(dof, 2);
            assert!((nis - nis_expected).abs() <= 1e-12 * nis_expected, "{nis} vs {nis_expected}");
        }
        other => panic!("{other:?}"),
    }
    let w = s_inv * nu;
    for i in 0..estimator::state::N {
        let k_nu = p[(i, e)] * w.x + p[(i, n)] * w.y;
        let x = est.state()[i];
        assert!((x - k_nu).abs() <= 1e-12 * (1.0 + k_nu.abs()) + 1e-15, "state {i}: {x} vs {k_nu}");
    }
}

#[test]
fn nan_vertical_velocity_equals_the_limit_of_an_infinitely_uncertain_vertical() {
    // The same fix as a 3-row update with a vertical σ of 1e5 m/s (and the true
    // v_U irrelevant): the vertical row then carries no information, so the
    // result must agree with the 2-row update to ~(σ_h/σ_v)² relative.
    let nav = snapshot();
    let mut two = predicted();
    let mut cfg = EstimatorConfig::default();
    cfg.measurement_noise.gnss_velocity_vertical_mps = 1e5;
    let mut three = Estimator::new(cfg).expect("valid");
    for _ in 0..200 {
        three.predict(1.0, &nav).expect("valid");
    }
    let v = Vector3::new(3.08, 3.95, -0.4);
    two.update(
        &Measurement::GnssVelocity { v_n: Vector3::new(v.x, v.y, f64::NAN), sigma_mps: None },
        &nav,
        &EstimationMask::ALL,
    );
    three.update(&Measurement::GnssVelocity { v_n: v, sigma_mps: None }, &nav, &EstimationMask::ALL);
    let (a, b) = (two.state(), three.state());
    let scale = a.amax();
    assert!(scale > 0.0);
    assert!((a - b).amax() <= 1e-6 * scale, "2-row {a:?}\n3-row {b:?}");
    let (pa, pb) = (two.covariance(), three.covariance());
    assert!((pa - pb).amax() <= 1e-6 * pa.amax());
}

#[test]
fn the_horizontal_update_has_the_two_dof_gate() {
    let nav = snapshot();
    let mut est = predicted();
    // 30 fixes equal to the prediction shrink the velocity σ to ≈ 0.05 m/s.
    let exact = Measurement::GnssVelocity { v_n: Vector3::new(3.0, 4.0, f64::NAN), sigma_mps: None };
    for _ in 0..30 {
        est.predict(1.0, &nav).expect("valid");
        let out = est.update(&exact, &nav, &EstimationMask::ALL);
        assert!(matches!(out, UpdateOutcome::Accepted { dof: 2, .. }), "{out:?}");
        est.take_correction();
    }
    est.predict(1.0, &nav).expect("valid");
    // 1 m/s off: NIS ≈ 1/(2 · 0.05²) = 200 ≫ 13.8.
    let out = est.update(
        &Measurement::GnssVelocity { v_n: Vector3::new(4.0, 4.0, f64::NAN), sigma_mps: None },
        &nav,
        &EstimationMask::ALL,
    );
    match out {
        UpdateOutcome::Rejected { threshold, nis } => {
            assert_eq!(threshold, CHI2_999_DOF2);
            assert!(nis > 50.0, "nis {nis}");
        }
        other => panic!("a 1 m/s velocity jump must be rejected: {other:?}"),
    }
}
