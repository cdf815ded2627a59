//! Configuration: file keys with units, conversion to SI once, validation errors
//! that name the key, unknown keys rejected.

use estimator::{ConfigError, Estimator, EstimatorConfig, FileConfig};
use shared_types::units::{DEG, DEG_PER_HOUR};
use std::path::Path;

const FILE: &str = "test.toml";

#[test]
fn defaults_are_valid() {
    FileConfig::default().validate().expect("default file config");
    EstimatorConfig::default().validate().expect("default SI config");
    let empty = EstimatorConfig::from_toml_str("", Path::new(FILE)).expect("empty file = defaults");
    assert_eq!(empty, EstimatorConfig::default());
}

#[test]
fn units_are_converted_once_at_load() {
    let text = r#"
        initial_attitude_sigma_deg = [0.1, 0.2, 3.0]
        initial_gyro_drift_sigma_dph = [0.01, 0.02, 0.03]
        gyro_noise_dph_rthz = 0.02
        gyro_drift_rw_dph_rthr = 0.006
        current_rw_mps_rthr = 0.6
        gnss_position_sigma_horizontal_m = 2.5
        mounting_c_b_o = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    "#;
    let c = EstimatorConfig::from_toml_str(text, Path::new(FILE)).expect("valid");
    // Expected values by hand: deg → rad, deg/h → rad/s, root PSDs squared,
    // x per √h → PSD x²/3600.
    assert!((c.initial_sigma.attitude_rad.z - 3.0 * DEG).abs() < 1e-15);
    assert!((c.initial_sigma.gyro_drift_radps.y - 0.02 * DEG_PER_HOUR).abs() < 1e-20);
    assert!((c.process_noise.gyro_arw_psd.x - (0.02 * DEG_PER_HOUR).powi(2)).abs() < 1e-25);
    // The old random-walk keys select the τ → ∞ limit with q = x²/3600.
    assert!(c.process_noise.gyro_drift.is_random_walk());
    assert!((c.process_noise.gyro_drift.psd - (0.006 * DEG_PER_HOUR).powi(2) / 3600.0).abs() < 1e-30);
    assert!(c.process_noise.current.is_random_walk());
    assert!((c.process_noise.current.psd - 0.36 / 3600.0).abs() < 1e-15);
    // Not given: the accelerometer bias keeps the Gauss–Markov default.
    assert!(!c.process_noise.accel_bias.is_random_walk());
    assert_eq!(c.measurement_noise.gnss_position_horizontal_m, 2.5);
    // Rows as written: row 0 = [0, −1, 0] ⇒ c_b_o[(0, 1)] = −1.
    assert_eq!(c.c_b_o[(0, 1)], -1.0);
    assert_eq!(c.c_b_o[(1, 0)], 1.0);
}

#[test]
fn a_negative_sigma_names_its_key() {
    let err =
        EstimatorConfig::from_toml_str("initial_gyro_drift_sigma_dph = [0.01, -0.01, 0.01]", Path::new(FILE))
            .expect_err("negative σ");
    match &err {
        ConfigError::NotPositive { key, value } => {
            assert_eq!(key, "initial_gyro_drift_sigma_dph[1]");
            assert_eq!(*value, -0.01);
        }
        other => panic!("wrong error {other:?}"),
    }
    assert!(err.to_string().contains("initial_gyro_drift_sigma_dph[1]"));

    let err = EstimatorConfig::from_toml_str("gyro_noise_dph_rthz = -1.0", Path::new(FILE))
        .expect_err("negative PSD");
    assert!(matches!(err, ConfigError::Negative { ref key, .. } if key == "gyro_noise_dph_rthz"), "{err}");

    // The SI struct names its own field paths.
    let mut c = EstimatorConfig::default();
    c.measurement_noise.log_long_mps = -0.1;
    let err = c.validate().expect_err("negative log σ");
    assert!(err.to_string().contains("measurement_noise.log_long_mps"), "{err}");
    assert!(Estimator::new(c).is_err(), "the filter refuses an invalid config");
}

#[test]
fn unknown_keys_and_bad_mountings_are_rejected() {
    let err =
        EstimatorConfig::from_toml_str("gyro_drift_sigma = 0.01", Path::new(FILE)).expect_err("unknown key");
    let msg = err.to_string();
    assert!(
        matches!(err, ConfigError::Parse { .. }) && msg.contains("gyro_drift_sigma") && msg.contains(FILE),
        "{msg}"
    );
    let err = EstimatorConfig::from_toml_str(
        "mounting_c_b_o = [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]",
        Path::new(FILE),
    )
    .expect_err("not a rotation");
    assert!(matches!(err, ConfigError::Mounting { ref key, .. } if key == "mounting_c_b_o"), "{err}");
    let err = EstimatorConfig::from_file(Path::new("/nonexistent/estimator.toml")).expect_err("missing file");
    assert!(err.to_string().contains("/nonexistent/estimator.toml"));
}
