//! Filter configuration: the SI struct the filter uses ([`EstimatorConfig`]) and
//! the file form with human units in every key ([`FileConfig`], TOML), converted
//! to SI once, at load (style anchor: KF-GINS config keys state their units).

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use shared_types::conventions::Mounting;
use shared_types::units::{DEG, DEG_PER_HOUR, HOUR};
use std::path::{Path, PathBuf};

/// The 99.9 % point of χ²(1) (Abramowitz & Stegun table 26.8).
pub const CHI2_999_DOF1: f64 = 10.828;
/// The 99.9 % point of χ²(2) (= −2 ln 0.001).
pub const CHI2_999_DOF2: f64 = 13.816;
/// The 99.9 % point of χ²(3).
pub const CHI2_999_DOF3: f64 = 16.266;

/// A configuration error; every variant names the offending key.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// A value that must be > 0 is not (or is not finite).
    #[error("config key `{key}` must be a finite number > 0, got {value}")]
    NotPositive {
        /// The key (file key for [`FileConfig`], field path for [`EstimatorConfig`]).
        key: String,
        /// The offending value.
        value: f64,
    },
    /// A value that must be ≥ 0 is negative (or is not finite).
    #[error("config key `{key}` must be a finite number >= 0, got {value}")]
    Negative {
        /// The key.
        key: String,
        /// The offending value.
        value: f64,
    },
    /// The mounting matrix is not a proper rotation.
    #[error("config key `{key}`: {source}")]
    Mounting {
        /// The key.
        key: String,
        /// Why it is not a rotation.
        source: shared_types::conventions::NotARotation,
    },
    /// The file could not be read.
    #[error("cannot read estimator config {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not valid TOML for [`FileConfig`] (the message carries line/column).
    #[error("estimator config {path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message, with the line and the key.
        message: String,
    },
}

/// Initial 1σ of each state block (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialSigma {
    /// Attitude error φ_E, φ_N, φ_U \[rad\].
    pub attitude_rad: Vector3<f64>,
    /// Velocity error E, N, U \[m/s\].
    pub velocity_mps: Vector3<f64>,
    /// Position error E, N, U \[m\].
    pub position_m: Vector3<f64>,
    /// Gyro drift, IMU axes \[rad/s\].
    pub gyro_drift_radps: Vector3<f64>,
    /// Accelerometer bias, IMU axes \[m/s²\].
    pub accel_bias_mps2: Vector3<f64>,
    /// Sea current, each horizontal component \[m/s\].
    pub current_mps: f64,
}

/// Continuous-time process-noise power spectral densities (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoise {
    /// Gyro angle random walk PSD per IMU axis \[rad²/s\].
    pub gyro_arw_psd: Vector3<f64>,
    /// Accelerometer velocity random walk PSD per IMU axis \[m²/s³\].
    pub accel_vrw_psd: Vector3<f64>,
    /// PSD of the white noise driving the gyro-drift random walk \[rad²/s³\].
    pub gyro_drift_rw_psd: f64,
    /// PSD of the white noise driving the accel-bias random walk \[m²/s⁵\].
    pub accel_bias_rw_psd: f64,
    /// PSD of the white noise driving the current random walk \[m²/s³\].
    pub current_rw_psd: f64,
}

/// Measurement-noise 1σ (SI), used unless a fix carries its own σ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasurementNoise {
    /// GNSS horizontal position, each axis \[m\].
    pub gnss_position_horizontal_m: f64,
    /// GNSS vertical position \[m\].
    pub gnss_position_vertical_m: f64,
    /// GNSS horizontal velocity, each axis \[m/s\].
    pub gnss_velocity_horizontal_mps: f64,
    /// GNSS vertical velocity \[m/s\].
    pub gnss_velocity_vertical_mps: f64,
    /// Log, longitudinal (bow) component \[m/s\].
    pub log_long_mps: f64,
    /// Log, transverse (starboard) component \[m/s\].
    pub log_trans_mps: f64,
    /// Height (method.md eq. 4): heave \[m\].
    pub height_m: f64,
}

/// Innovation-gate thresholds on the NIS νᵀS⁻¹ν, per measurement kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GateThresholds {
    /// GNSS position (3 dof).
    pub gnss_position: f64,
    /// GNSS velocity (3 dof).
    pub gnss_velocity: f64,
    /// GNSS velocity, horizontal only (2 dof: the receiver gave no vertical
    /// velocity, e.g. NMEA input; docs/nmea.md "Vertical velocity").
    pub gnss_velocity_horizontal: f64,
    /// GNSS position without height (2 dof: the receiver gave none, e.g. RMC or
    /// GLL only; docs/nmea.md, issue 16).
    pub gnss_position_horizontal: f64,
    /// One-component log (1 dof).
    pub log_one_component: f64,
    /// Two-component log (2 dof).
    pub log_two_component: f64,
    /// Height (1 dof).
    pub height: f64,
}

impl Default for GateThresholds {
    /// The 99.9 % points of χ²(dof).
    fn default() -> Self {
        Self {
            gnss_position: CHI2_999_DOF3,
            gnss_velocity: CHI2_999_DOF3,
            gnss_velocity_horizontal: CHI2_999_DOF2,
            gnss_position_horizontal: CHI2_999_DOF2,
            log_one_component: CHI2_999_DOF1,
            log_two_component: CHI2_999_DOF2,
            height: CHI2_999_DOF1,
        }
    }
}

/// Everything the filter needs, in SI. Build it from a file with
/// [`EstimatorConfig::from_file`] / [`FileConfig::to_config`], or in code.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorConfig {
    /// Initial σ per state block.
    pub initial_sigma: InitialSigma,
    /// Process noise.
    pub process_noise: ProcessNoise,
    /// Measurement noise.
    pub measurement_noise: MeasurementNoise,
    /// χ² gate thresholds.
    pub gates: GateThresholds,
    /// IMU-to-ship mounting `C_b^o` (conventions.rs), for the log's ship axes.
    pub c_b_o: Matrix3<f64>,
    /// Longest internal propagation sub-step \[s\]; a longer `predict` dt is split.
    pub max_substep_s: f64,
}

impl Default for EstimatorConfig {
    /// The paper's IMU class (method.md "Sensors") — see [`FileConfig::default`].
    fn default() -> Self {
        // FileConfig::default() is valid by construction (tested), so the
        // conversion cannot fail; fall back to a literal copy would duplicate it.
        FileConfig::default().convert()
    }
}

fn positive(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::NotPositive { key: key.to_owned(), value: v })
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::Negative { key: key.to_owned(), value: v })
    }
}

fn positive3(key: &str, v: &[f64; 3]) -> Result<(), ConfigError> {
    v.iter().enumerate().try_for_each(|(i, x)| positive(&format!("{key}[{i}]"), *x))
}

fn non_negative3(key: &str, v: &[f64; 3]) -> Result<(), ConfigError> {
    v.iter().enumerate().try_for_each(|(i, x)| non_negative(&format!("{key}[{i}]"), *x))
}

impl EstimatorConfig {
    /// Check every value (field paths as keys): initial σ and measurement σ > 0
    /// (P₀ and R must be positive definite), PSDs ≥ 0, gates > 0, sub-step > 0,
    /// `c_b_o` a rotation.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.initial_sigma;
        positive3("initial_sigma.attitude_rad", &s.attitude_rad.into())?;
        positive3("initial_sigma.velocity_mps", &s.velocity_mps.into())?;
        positive3("initial_sigma.position_m", &s.position_m.into())?;
        positive3("initial_sigma.gyro_drift_radps", &s.gyro_drift_radps.into())?;
        positive3("initial_sigma.accel_bias_mps2", &s.accel_bias_mps2.into())?;
        positive("initial_sigma.current_mps", s.current_mps)?;
        let q = &self.process_noise;
        non_negative3("process_noise.gyro_arw_psd", &q.gyro_arw_psd.into())?;
        non_negative3("process_noise.accel_vrw_psd", &q.accel_vrw_psd.into())?;
        non_negative("process_noise.gyro_drift_rw_psd", q.gyro_drift_rw_psd)?;
        non_negative("process_noise.accel_bias_rw_psd", q.accel_bias_rw_psd)?;
        non_negative("process_noise.current_rw_psd", q.current_rw_psd)?;
        let r = &self.measurement_noise;
        positive("measurement_noise.gnss_position_horizontal_m", r.gnss_position_horizontal_m)?;
        positive("measurement_noise.gnss_position_vertical_m", r.gnss_position_vertical_m)?;
        positive("measurement_noise.gnss_velocity_horizontal_mps", r.gnss_velocity_horizontal_mps)?;
        positive("measurement_noise.gnss_velocity_vertical_mps", r.gnss_velocity_vertical_mps)?;
        positive("measurement_noise.log_long_mps", r.log_long_mps)?;
        positive("measurement_noise.log_trans_mps", r.log_trans_mps)?;
        positive("measurement_noise.height_m", r.height_m)?;
        let g = &self.gates;
        positive("gates.gnss_position", g.gnss_position)?;
        positive("gates.gnss_velocity", g.gnss_velocity)?;
        positive("gates.log_one_component", g.log_one_component)?;
        positive("gates.log_two_component", g.log_two_component)?;
        positive("gates.height", g.height)?;
        positive("max_substep_s", self.max_substep_s)?;
        Mounting::new(self.c_b_o)
            .map_err(|source| ConfigError::Mounting { key: "c_b_o".to_owned(), source })?;
        Ok(())
    }

    /// Read a TOML [`FileConfig`], validate it (file keys in errors) and convert to SI.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ConfigError::Io { path: path.to_owned(), source })?;
        Self::from_toml_str(&text, path)
    }

    /// As [`EstimatorConfig::from_file`], from text; `path` only labels errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ConfigError> {
        let file: FileConfig = toml::from_str(text)
            .map_err(|e| ConfigError::Parse { path: path.to_owned(), message: e.to_string() })?;
        file.to_config()
    }
}

/// The configuration as written in a file: every key carries its unit
/// (`_deg`, `_dph` = deg/h, `_rthz` = per √Hz, `_rthr` = per √h, `_mps`, `_mps2`,
/// `_m`, `_s`). Unknown keys are an error; missing keys take the defaults below.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FileConfig {
    /// Initial attitude error σ φ_E, φ_N, φ_U \[deg\].
    pub initial_attitude_sigma_deg: [f64; 3],
    /// Initial velocity error σ E, N, U \[m/s\].
    pub initial_velocity_sigma_mps: [f64; 3],
    /// Initial position error σ E, N, U \[m\].
    pub initial_position_sigma_m: [f64; 3],
    /// Initial gyro drift σ, IMU x, y, z \[deg/h\].
    pub initial_gyro_drift_sigma_dph: [f64; 3],
    /// Initial accelerometer bias σ, IMU x, y, z \[m/s²\].
    pub initial_accel_bias_sigma_mps2: [f64; 3],
    /// Initial current σ per horizontal component \[m/s\].
    pub initial_current_sigma_mps: f64,
    /// Gyro white noise (root PSD) \[deg/h/√Hz\] (method.md: 0.02).
    pub gyro_noise_dph_rthz: f64,
    /// Accelerometer white noise (root PSD) \[m/s²/√Hz\] (method.md: 3e-4).
    pub accel_noise_mps2_rthz: f64,
    /// Gyro drift random walk \[deg/h per √h\].
    pub gyro_drift_rw_dph_rthr: f64,
    /// Accelerometer bias random walk \[m/s² per √h\].
    pub accel_bias_rw_mps2_rthr: f64,
    /// Current random walk \[m/s per √h\]; a Markov current (σ, τ) has the same
    /// short-term growth with `σ·√(2/τ[h])`.
    pub current_rw_mps_rthr: f64,
    /// GNSS horizontal position σ \[m\].
    pub gnss_position_sigma_horizontal_m: f64,
    /// GNSS vertical position σ \[m\].
    pub gnss_position_sigma_vertical_m: f64,
    /// GNSS horizontal velocity σ \[m/s\].
    pub gnss_velocity_sigma_horizontal_mps: f64,
    /// GNSS vertical velocity σ \[m/s\].
    pub gnss_velocity_sigma_vertical_mps: f64,
    /// Log longitudinal σ \[m/s\].
    pub log_long_sigma_mps: f64,
    /// Log transverse σ \[m/s\].
    pub log_trans_sigma_mps: f64,
    /// Height-measurement (heave) σ \[m\].
    pub height_sigma_m: f64,
    /// NIS gate, GNSS position (default 99.9 % of χ²(3)).
    pub gate_gnss_position_nis: f64,
    /// NIS gate, GNSS velocity (default 99.9 % of χ²(3)).
    pub gate_gnss_velocity_nis: f64,
    /// NIS gate, GNSS velocity without a vertical component (default 99.9 % of χ²(2)).
    pub gate_gnss_velocity_horizontal_nis: f64,
    /// NIS gate, GNSS position without height (default 99.9 % of χ²(2)).
    pub gate_gnss_position_horizontal_nis: f64,
    /// NIS gate, one-component log (default 99.9 % of χ²(1)).
    pub gate_log_one_component_nis: f64,
    /// NIS gate, two-component log (default 99.9 % of χ²(2)).
    pub gate_log_two_component_nis: f64,
    /// NIS gate, height (default 99.9 % of χ²(1)).
    pub gate_height_nis: f64,
    /// Mounting `C_b^o`, row by row (dimensionless).
    pub mounting_c_b_o: [[f64; 3]; 3],
    /// Longest internal propagation sub-step \[s\].
    pub max_substep_s: f64,
}

impl Default for FileConfig {
    /// The paper's IMU class (method.md "Sensors": drift run-to-run 0.01–0.02 deg/h
    /// 3σ, in-run 0.003–0.01 deg/h; bias (1–3)e-3 m/s² 3σ; noise 0.02 deg/h/√Hz and
    /// 3e-4 m/s²/√Hz) and its current (σ 0.2 m/s, τ 2 h → 0.2 m/s/√h).
    fn default() -> Self {
        let g = GateThresholds::default();
        Self {
            initial_attitude_sigma_deg: [0.05, 0.05, 1.0],
            initial_velocity_sigma_mps: [0.1, 0.1, 0.1],
            initial_position_sigma_m: [10.0, 10.0, 10.0],
            // The paper's simulation and bench cases inject errors beyond the IMU
            // spec (dw_zb = −0.03 °/h, da_yb = ±0.01 m/s²): the initial σ covers them,
            // or the filter would start inconsistent (NEES ≫ dof).
            initial_gyro_drift_sigma_dph: [0.02, 0.02, 0.02],
            initial_accel_bias_sigma_mps2: [0.01, 0.01, 0.01],
            initial_current_sigma_mps: 0.3,
            gyro_noise_dph_rthz: 0.02,
            accel_noise_mps2_rthz: 3e-4,
            // In-run variability (method.md: 0.003–0.01 °/h, (1–3)e-4 m/s²) as a
            // random walk that reaches its lower end in 1 h; 3× smaller walks left
            // the drift NEES at 3.8 for 2 dof after a turn (docs/paper-reproduction.md).
            gyro_drift_rw_dph_rthr: 3e-3,
            accel_bias_rw_mps2_rthr: 1e-4,
            current_rw_mps_rthr: 0.2,
            gnss_position_sigma_horizontal_m: 3.0,
            gnss_position_sigma_vertical_m: 5.0,
            gnss_velocity_sigma_horizontal_mps: 0.05,
            gnss_velocity_sigma_vertical_mps: 0.1,
            log_long_sigma_mps: 0.1,
            log_trans_sigma_mps: 0.1,
            height_sigma_m: 1.0,
            gate_gnss_position_nis: g.gnss_position,
            gate_gnss_velocity_nis: g.gnss_velocity,
            gate_gnss_velocity_horizontal_nis: g.gnss_velocity_horizontal,
            gate_gnss_position_horizontal_nis: g.gnss_position_horizontal,
            gate_log_one_component_nis: g.log_one_component,
            gate_log_two_component_nis: g.log_two_component,
            gate_height_nis: g.height,
            mounting_c_b_o: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            max_substep_s: 1.0,
        }
    }
}

impl FileConfig {
    /// Check every value, naming the file key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive3("initial_attitude_sigma_deg", &self.initial_attitude_sigma_deg)?;
        positive3("initial_velocity_sigma_mps", &self.initial_velocity_sigma_mps)?;
        positive3("initial_position_sigma_m", &self.initial_position_sigma_m)?;
        positive3("initial_gyro_drift_sigma_dph", &self.initial_gyro_drift_sigma_dph)?;
        positive3("initial_accel_bias_sigma_mps2", &self.initial_accel_bias_sigma_mps2)?;
        positive("initial_current_sigma_mps", self.initial_current_sigma_mps)?;
        non_negative("gyro_noise_dph_rthz", self.gyro_noise_dph_rthz)?;
        non_negative("accel_noise_mps2_rthz", self.accel_noise_mps2_rthz)?;
        non_negative("gyro_drift_rw_dph_rthr", self.gyro_drift_rw_dph_rthr)?;
        non_negative("accel_bias_rw_mps2_rthr", self.accel_bias_rw_mps2_rthr)?;
        non_negative("current_rw_mps_rthr", self.current_rw_mps_rthr)?;
        positive("gnss_position_sigma_horizontal_m", self.gnss_position_sigma_horizontal_m)?;
        positive("gnss_position_sigma_vertical_m", self.gnss_position_sigma_vertical_m)?;
        positive("gnss_velocity_sigma_horizontal_mps", self.gnss_velocity_sigma_horizontal_mps)?;
        positive("gnss_velocity_sigma_vertical_mps", self.gnss_velocity_sigma_vertical_mps)?;
        positive("log_long_sigma_mps", self.log_long_sigma_mps)?;
        positive("log_trans_sigma_mps", self.log_trans_sigma_mps)?;
        positive("height_sigma_m", self.height_sigma_m)?;
        positive("gate_gnss_position_nis", self.gate_gnss_position_nis)?;
        positive("gate_gnss_velocity_nis", self.gate_gnss_velocity_nis)?;
        positive("gate_gnss_velocity_horizontal_nis", self.gate_gnss_velocity_horizontal_nis)?;
        positive("gate_gnss_position_horizontal_nis", self.gate_gnss_position_horizontal_nis)?;
        positive("gate_log_one_component_nis", self.gate_log_one_component_nis)?;
        positive("gate_log_two_component_nis", self.gate_log_two_component_nis)?;
        positive("gate_height_nis", self.gate_height_nis)?;
        positive("max_substep_s", self.max_substep_s)?;
        Mounting::new(Matrix3::from(self.mounting_c_b_o).transpose())
            .map_err(|source| ConfigError::Mounting { key: "mounting_c_b_o".to_owned(), source })?;
        Ok(())
    }

    /// Validate, then convert to SI (the only place units are converted).
    pub fn to_config(&self) -> Result<EstimatorConfig, ConfigError> {
        self.validate()?;
        Ok(self.convert())
    }

    /// Unit conversion without validation.
    fn convert(&self) -> EstimatorConfig {
        let v3 = |a: [f64; 3], k: f64| Vector3::from(a) * k;
        // Root PSD [unit/√Hz] squared is a PSD [unit²/Hz] = [unit²·s].
        let gyro_psd = (self.gyro_noise_dph_rthz * DEG_PER_HOUR).powi(2);
        let accel_psd = self.accel_noise_mps2_rthz.powi(2);
        // A random walk of x per √h grows as σ(t) = x √(t/3600): PSD = x²/3600.
        let rw = |x: f64| x * x / HOUR;
        EstimatorConfig {
            initial_sigma: InitialSigma {
                attitude_rad: v3(self.initial_attitude_sigma_deg, DEG),
                velocity_mps: v3(self.initial_velocity_sigma_mps, 1.0),
                position_m: v3(self.initial_position_sigma_m, 1.0),
                gyro_drift_radps: v3(self.initial_gyro_drift_sigma_dph, DEG_PER_HOUR),
                accel_bias_mps2: v3(self.initial_accel_bias_sigma_mps2, 1.0),
                current_mps: self.initial_current_sigma_mps,
            },
            process_noise: ProcessNoise {
                gyro_arw_psd: Vector3::repeat(gyro_psd),
                accel_vrw_psd: Vector3::repeat(accel_psd),
                gyro_drift_rw_psd: rw(self.gyro_drift_rw_dph_rthr * DEG_PER_HOUR),
                accel_bias_rw_psd: rw(self.accel_bias_rw_mps2_rthr),
                current_rw_psd: rw(self.current_rw_mps_rthr),
            },
            measurement_noise: MeasurementNoise {
                gnss_position_horizontal_m: self.gnss_position_sigma_horizontal_m,
                gnss_position_vertical_m: self.gnss_position_sigma_vertical_m,
                gnss_velocity_horizontal_mps: self.gnss_velocity_sigma_horizontal_mps,
                gnss_velocity_vertical_mps: self.gnss_velocity_sigma_vertical_mps,
                log_long_mps: self.log_long_sigma_mps,
                log_trans_mps: self.log_trans_sigma_mps,
                height_m: self.height_sigma_m,
            },
            gates: GateThresholds {
                gnss_position: self.gate_gnss_position_nis,
                gnss_velocity: self.gate_gnss_velocity_nis,
                gnss_velocity_horizontal: self.gate_gnss_velocity_horizontal_nis,
                gnss_position_horizontal: self.gate_gnss_position_horizontal_nis,
                log_one_component: self.gate_log_one_component_nis,
                log_two_component: self.gate_log_two_component_nis,
                height: self.gate_height_nis,
            },
            // Matrix3::from([[..];3]) is column-major: the file is row by row.
            c_b_o: Matrix3::from(self.mounting_c_b_o).transpose(),
            max_substep_s: self.max_substep_s,
        }
    }
}
