//! GNSS position without height (issue 16: RMC/GLL-only receivers, GGA with a
//! null altitude): a NaN `h` makes a 2-row update (E, N) with its own χ²₂ gate;
//! the vertical is left to the height reference.

use estimator::config::CHI2_999_DOF2;
use estimator::nav::metres_per_radian;
use estimator::state::POS;
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot, UpdateOutcome};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use shared_types::earth;

fn snapshot() -> NavSnapshot {
    NavSnapshot {
        t: 0.0,
        lat: 0.9,
        lon: 0.3,
        h: 12.0,
        v_n: Vector3::new(3.0, 4.0, 0.0),
        c_b_n: Matrix3::identity(),
        f_n: Vector3::new(0.0, 0.0, earth::gravity(0.9, 0.0)),
        w_ib_b: Vector3::zeros(),
    }
}

fn predicted() -> Estimator {
    let mut est = Estimator::new(EstimatorConfig::default()).expect("valid");
    for _ in 0..200 {
        est.predict(1.0, &snapshot()).expect("valid");
    }
    est
}

#[test]
fn nan_height_is_a_two_row_position_update_equal_to_an_independent_computation() {
    let nav = snapshot();
    let mut est = predicted();
    let p = *est.covariance();
    let sigma = est.config().measurement_noise.gnss_position_horizontal_m;
    let (m_lat, m_lon) = metres_per_radian(nav.lat, nav.h);
    // A fix 2 m east and 3 m south of the computed position.
    let (lat, lon) = (nav.lat - 3.0 / m_lat, nav.lon + 2.0 / m_lon);
    let out = est.update(
        &Measurement::GnssPosition { lat, lon, h: f64::NAN, sigma_m: None },
        &nav,
        &EstimationMask::ALL,
    );
    // Independent: ν = computed − measured in local metres = (−2, 3) (x̂ = 0),
    // S = P_EN,EN + σ² I, K = P_:,EN S⁻¹.
    let (e, n) = (POS.at(0), POS.at(1));
    let nu = Vector2::new(-2.0, 3.0);
    let s2 = sigma * sigma;
    let s = Matrix2::new(p[(e, e)] + s2, p[(e, n)], p[(n, e)], p[(n, n)] + s2);
    let s_inv = s.try_inverse().expect("S invertible");
    let nis_expected = nu.dot(&(s_inv * nu));
    match out {
        UpdateOutcome::Accepted { nis, dof } => {
            assert_eq!(dof, 2);
            // Tolerance: the metric conversion round trip (1e-9 m on 3 m).
            assert!((nis - nis_expected).abs() <= 1e-8 * nis_expected, "{nis} vs {nis_expected}");
        }
        other => panic!("{other:?}"),
    }
    let w = s_inv * nu;
    for i in 0..estimator::state::N {
        let k_nu = p[(i, e)] * w.x + p[(i, n)] * w.y;
        let x = est.state()[i];
        assert!((x - k_nu).abs() <= 1e-8 * (1.0 + k_nu.abs()), "state {i}: {x} vs {k_nu}");
    }
}

#[test]
fn nan_height_uses_the_two_dof_gate() {
    assert_eq!(EstimatorConfig::default().gates.gnss_position_horizontal, CHI2_999_DOF2);
    let m = Measurement::GnssPosition { lat: 0.9, lon: 0.3, h: f64::NAN, sigma_m: None };
    assert_eq!(m.dof(), 2);
    let m = Measurement::GnssPosition { lat: 0.9, lon: 0.3, h: 1.0, sigma_m: None };
    assert_eq!(m.dof(), 3);
}
