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

/// Gyro white noise of the paper's IMU class \[deg/h/√Hz\] (method.md "Sensors").
pub const DEFAULT_GYRO_NOISE_DPH_RTHZ: f64 = 0.02;
/// Accelerometer white noise \[m/s²/√Hz\] (method.md "Sensors").
pub const DEFAULT_ACCEL_NOISE_MPS2_RTHZ: f64 = 3e-4;
/// σ of the in-run gyro drift \[deg/h\]: the lower end of the in-run 0.003–0.01 °/h
/// of the paper's navigation-grade FOG class (method.md "Sensors", iXblue IMU-120).
pub const DEFAULT_GYRO_BIAS_INSTABILITY_DPH: f64 = 0.003;
/// σ of the in-run accelerometer bias \[m/s²\]: the lower end of (1–3)e-4 (same source).
pub const DEFAULT_ACCEL_BIAS_INSTABILITY_MPS2: f64 = 1e-4;
/// σ of the Gauss–Markov current \[m/s\] (method.md "Simulation case": σ_T 0.2–0.3).
pub const DEFAULT_CURRENT_SIGMA_MPS: f64 = 0.2;
/// σ of the constant (mean) current of the sea area \[m/s\] (docs/error-model.md §5).
pub const DEFAULT_CURRENT_CONSTANT_SIGMA_MPS: f64 = 0.1;
/// Correlation time of the Gauss–Markov parts \[h\]: the paper's 2 h for the current
/// (method.md); the paper gives none for the sensors, 2 h is assumed for them too.
pub const DEFAULT_TAU_H: f64 = 2.0;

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
    /// Two keys that say the same thing in different forms were both given.
    #[error("config keys `{key}` and `{other}` are two forms of one parameter; give one")]
    Conflict {
        /// The key of the old (or alternative) form.
        key: String,
        /// The key it clashes with.
        other: String,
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

/// Initial 1σ of each state block (SI). For the sensor groups and the current
/// this is the **constant** (run-to-run) part; the Gauss–Markov part starts at its
/// stationary σ ([`GaussMarkov::initial_variance`]), uncorrelated with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialSigma {
    /// Attitude error φ_E, φ_N, φ_U \[rad\].
    pub attitude_rad: Vector3<f64>,
    /// Velocity error E, N, U \[m/s\].
    pub velocity_mps: Vector3<f64>,
    /// Position error E, N, U \[m\].
    pub position_m: Vector3<f64>,
    /// Gyro drift, constant part, IMU axes \[rad/s\].
    pub gyro_drift_radps: Vector3<f64>,
    /// Accelerometer bias, constant part, IMU axes \[m/s²\].
    pub accel_bias_mps2: Vector3<f64>,
    /// Sea current, constant part, each horizontal component \[m/s\] (0: the
    /// current is Gauss–Markov only).
    pub current_mps: f64,
}

/// A first-order Gauss–Markov process `ẋ = −x/τ + w`, `E[w(t)w(s)] = q δ(t−s)`
/// (docs/error-model.md §5). `tau_s = ∞` is the random walk `ẋ = w` (the τ → ∞
/// limit at fixed q; its stationary variance qτ/2 is then infinite and the state
/// starts at 0). Stationary σ² = qτ/2, so `q = 2σ²/τ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussMarkov {
    /// PSD of the driving white noise q \[unit²/s\].
    pub psd: f64,
    /// Correlation time τ \[s\]; `f64::INFINITY` = random walk.
    pub tau_s: f64,
}

impl GaussMarkov {
    /// From the stationary σ and τ \[s\] (a datasheet's bias instability and its
    /// correlation time): `q = 2σ²/τ`.
    #[must_use]
    pub fn from_sigma_tau(sigma: f64, tau_s: f64) -> Self {
        Self { psd: 2.0 * sigma * sigma / tau_s, tau_s }
    }

    /// A random walk of PSD q (τ = ∞).
    #[must_use]
    pub fn random_walk(psd: f64) -> Self {
        Self { psd, tau_s: f64::INFINITY }
    }

    /// Whether this is the random-walk limit.
    #[must_use]
    pub fn is_random_walk(&self) -> bool {
        self.tau_s.is_infinite()
    }

    /// The continuous-time coefficient `−1/τ` (0 for the random walk).
    #[must_use]
    pub fn rate(&self) -> f64 {
        if self.is_random_walk() { 0.0 } else { -1.0 / self.tau_s }
    }

    /// Exact one-step transition `φ = e^{−Δt/τ}` (1 for the random walk).
    #[must_use]
    pub fn transition(&self, dt: f64) -> f64 {
        if self.is_random_walk() { 1.0 } else { (-dt / self.tau_s).exp() }
    }

    /// Exact one-step noise variance `∫₀^Δt e^{−2s/τ} q ds = (qτ/2)(1 − e^{−2Δt/τ})`
    /// (`q Δt` for the random walk); `expm1` keeps it accurate for Δt ≪ τ.
    #[must_use]
    pub fn discrete_variance(&self, dt: f64) -> f64 {
        if self.is_random_walk() {
            self.psd * dt
        } else {
            -0.5 * self.psd * self.tau_s * (-2.0 * dt / self.tau_s).exp_m1()
        }
    }

    /// Stationary variance qτ/2 (∞ for the random walk).
    #[must_use]
    pub fn stationary_variance(&self) -> f64 {
        if self.is_random_walk() { f64::INFINITY } else { 0.5 * self.psd * self.tau_s }
    }

    /// Variance of the part when the filter starts: the stationary variance (the
    /// in-run part of an IMU that has been on for longer than τ), 0 for the random
    /// walk (whose initial uncertainty is all in the constant part: the old model).
    #[must_use]
    pub fn initial_variance(&self) -> f64 {
        if self.is_random_walk() { 0.0 } else { self.stationary_variance() }
    }
}

/// Continuous-time process noise (SI): white sensor noise and the Gauss–Markov
/// parts of the sensor groups and the current.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoise {
    /// Gyro angle random walk PSD per IMU axis \[rad²/s\].
    pub gyro_arw_psd: Vector3<f64>,
    /// Accelerometer velocity random walk PSD per IMU axis \[m²/s³\].
    pub accel_vrw_psd: Vector3<f64>,
    /// Gauss–Markov part of the gyro drift, per IMU axis (q in rad²/s³).
    pub gyro_drift: GaussMarkov,
    /// Gauss–Markov part of the accelerometer bias, per IMU axis (q in m²/s⁵).
    pub accel_bias: GaussMarkov,
    /// Gauss–Markov part of the current, per horizontal axis (q in m²/s³).
    pub current: GaussMarkov,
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

fn gauss_markov(key: &str, g: &GaussMarkov) -> Result<(), ConfigError> {
    non_negative(&format!("{key}.psd"), g.psd)?;
    // τ = ∞ is the random walk; any finite τ must be > 0.
    if g.tau_s.is_infinite() && g.tau_s > 0.0 { Ok(()) } else { positive(&format!("{key}.tau_s"), g.tau_s) }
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
        non_negative("initial_sigma.current_mps", s.current_mps)?;
        let q = &self.process_noise;
        non_negative3("process_noise.gyro_arw_psd", &q.gyro_arw_psd.into())?;
        non_negative3("process_noise.accel_vrw_psd", &q.accel_vrw_psd.into())?;
        gauss_markov("process_noise.gyro_drift", &q.gyro_drift)?;
        gauss_markov("process_noise.accel_bias", &q.accel_bias)?;
        gauss_markov("process_noise.current", &q.current)?;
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
    /// Initial σ of the constant part of the current per horizontal component
    /// \[m/s\] (the mean current of the sea area; 0 = Gauss–Markov only).
    pub initial_current_sigma_mps: f64,
    /// Gyro white noise (root PSD) \[deg/h/√Hz\] (method.md: 0.02); or give
    /// `gyro_arw_deg_rthr`, not both. Default 0.02.
    pub gyro_noise_dph_rthz: Option<f64>,
    /// Gyro angle random walk as datasheets give it \[deg/√h\] (= `gyro_noise_dph_rthz` / 60).
    pub gyro_arw_deg_rthr: Option<f64>,
    /// Accelerometer white noise (root PSD) \[m/s²/√Hz\] (method.md: 3e-4); or
    /// give `accel_vrw_mps_rthr`, not both. Default 3e-4.
    pub accel_noise_mps2_rthz: Option<f64>,
    /// Accelerometer velocity random walk \[m/s/√h\] (= `accel_noise_mps2_rthz` × 60).
    pub accel_vrw_mps_rthr: Option<f64>,
    /// Gyro bias instability: σ of the in-run (first-order Gauss–Markov) drift
    /// \[deg/h\]. Default [`DEFAULT_GYRO_BIAS_INSTABILITY_DPH`].
    pub gyro_bias_instability_dph: Option<f64>,
    /// Correlation time of the in-run gyro drift \[h\]. Default [`DEFAULT_TAU_H`].
    pub gyro_bias_tau_h: Option<f64>,
    /// Accelerometer bias instability: σ of the in-run bias \[m/s²\]. Default
    /// [`DEFAULT_ACCEL_BIAS_INSTABILITY_MPS2`].
    pub accel_bias_instability_mps2: Option<f64>,
    /// Correlation time of the in-run accelerometer bias \[h\]. Default [`DEFAULT_TAU_H`].
    pub accel_bias_tau_h: Option<f64>,
    /// σ of the Gauss–Markov sea current per axis \[m/s\]. Default [`DEFAULT_CURRENT_SIGMA_MPS`].
    pub current_sigma_mps: Option<f64>,
    /// Correlation time of the current \[h\]. Default [`DEFAULT_TAU_H`].
    pub current_tau_h: Option<f64>,
    /// Old form: the in-run drift as a random walk \[deg/h per √h\] — the τ → ∞
    /// limit of the Gauss–Markov part at fixed q (docs/error-model.md §5). Refused
    /// together with `gyro_bias_instability_dph` / `gyro_bias_tau_h`.
    pub gyro_drift_rw_dph_rthr: Option<f64>,
    /// Old form: accelerometer bias random walk \[m/s² per √h\] (as above).
    pub accel_bias_rw_mps2_rthr: Option<f64>,
    /// Old form: current random walk \[m/s per √h\]; a Markov current (σ, τ) has the
    /// same short-term growth with `σ·√(2/τ[h])`.
    pub current_rw_mps_rthr: Option<f64>,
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
    /// 3e-4 m/s²/√Hz) and its current (Gauss–Markov σ 0.2 m/s, τ 2 h). The in-run
    /// parts are Gauss–Markov (the `DEFAULT_*` constants above); the old
    /// random-walk keys select the τ → ∞ limit instead.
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
            initial_current_sigma_mps: DEFAULT_CURRENT_CONSTANT_SIGMA_MPS,
            // The noise and Gauss–Markov keys are resolved in `convert` (so that an
            // old random-walk key in a file does not clash with a filled default).
            gyro_noise_dph_rthz: None,
            gyro_arw_deg_rthr: None,
            accel_noise_mps2_rthz: None,
            accel_vrw_mps_rthr: None,
            gyro_bias_instability_dph: None,
            gyro_bias_tau_h: None,
            accel_bias_instability_mps2: None,
            accel_bias_tau_h: None,
            current_sigma_mps: None,
            current_tau_h: None,
            gyro_drift_rw_dph_rthr: None,
            accel_bias_rw_mps2_rthr: None,
            current_rw_mps_rthr: None,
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
        non_negative("initial_current_sigma_mps", self.initial_current_sigma_mps)?;
        let opt = |key: &str, v: Option<f64>, check: fn(&str, f64) -> Result<(), ConfigError>| match v {
            Some(x) => check(key, x),
            None => Ok(()),
        };
        opt("gyro_noise_dph_rthz", self.gyro_noise_dph_rthz, non_negative)?;
        opt("gyro_arw_deg_rthr", self.gyro_arw_deg_rthr, non_negative)?;
        opt("accel_noise_mps2_rthz", self.accel_noise_mps2_rthz, non_negative)?;
        opt("accel_vrw_mps_rthr", self.accel_vrw_mps_rthr, non_negative)?;
        opt("gyro_bias_instability_dph", self.gyro_bias_instability_dph, non_negative)?;
        opt("gyro_bias_tau_h", self.gyro_bias_tau_h, positive)?;
        opt("accel_bias_instability_mps2", self.accel_bias_instability_mps2, non_negative)?;
        opt("accel_bias_tau_h", self.accel_bias_tau_h, positive)?;
        opt("current_sigma_mps", self.current_sigma_mps, non_negative)?;
        opt("current_tau_h", self.current_tau_h, positive)?;
        opt("gyro_drift_rw_dph_rthr", self.gyro_drift_rw_dph_rthr, non_negative)?;
        opt("accel_bias_rw_mps2_rthr", self.accel_bias_rw_mps2_rthr, non_negative)?;
        opt("current_rw_mps_rthr", self.current_rw_mps_rthr, non_negative)?;
        let one_of = |a: (&str, Option<f64>), b: &[(&str, Option<f64>)]| match (
            a.1,
            b.iter().find(|(_, v)| v.is_some()),
        ) {
            (Some(_), Some((other, _))) => {
                Err(ConfigError::Conflict { key: a.0.to_owned(), other: (*other).to_owned() })
            }
            _ => Ok(()),
        };
        one_of(
            ("gyro_noise_dph_rthz", self.gyro_noise_dph_rthz),
            &[("gyro_arw_deg_rthr", self.gyro_arw_deg_rthr)],
        )?;
        one_of(
            ("accel_noise_mps2_rthz", self.accel_noise_mps2_rthz),
            &[("accel_vrw_mps_rthr", self.accel_vrw_mps_rthr)],
        )?;
        one_of(
            ("gyro_drift_rw_dph_rthr", self.gyro_drift_rw_dph_rthr),
            &[
                ("gyro_bias_instability_dph", self.gyro_bias_instability_dph),
                ("gyro_bias_tau_h", self.gyro_bias_tau_h),
            ],
        )?;
        one_of(
            ("accel_bias_rw_mps2_rthr", self.accel_bias_rw_mps2_rthr),
            &[
                ("accel_bias_instability_mps2", self.accel_bias_instability_mps2),
                ("accel_bias_tau_h", self.accel_bias_tau_h),
            ],
        )?;
        one_of(
            ("current_rw_mps_rthr", self.current_rw_mps_rthr),
            &[("current_sigma_mps", self.current_sigma_mps), ("current_tau_h", self.current_tau_h)],
        )?;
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
        // Root PSD [unit/√Hz] squared is a PSD [unit²/Hz] = [unit²·s]. An ARW of
        // N deg/√h is a root PSD of 60·N deg/h/√Hz (σ_θ(t) = N √(t/1 h)); a VRW of
        // V m/s/√h is V/60 m/s²/√Hz.
        let gyro_rthz = match (self.gyro_noise_dph_rthz, self.gyro_arw_deg_rthr) {
            (Some(n), _) => n,
            (None, Some(arw)) => 60.0 * arw,
            (None, None) => DEFAULT_GYRO_NOISE_DPH_RTHZ,
        };
        let accel_rthz = match (self.accel_noise_mps2_rthz, self.accel_vrw_mps_rthr) {
            (Some(n), _) => n,
            (None, Some(vrw)) => vrw / 60.0,
            (None, None) => DEFAULT_ACCEL_NOISE_MPS2_RTHZ,
        };
        let gyro_psd = (gyro_rthz * DEG_PER_HOUR).powi(2);
        let accel_psd = accel_rthz.powi(2);
        // A random walk of x per √h grows as σ(t) = x √(t/3600): PSD = x²/3600.
        let rw = |x: f64| x * x / HOUR;
        let part = |rw_key: Option<f64>, unit: f64, sigma: Option<f64>, tau_h: Option<f64>, d_sigma: f64| {
            match rw_key {
                Some(x) => GaussMarkov::random_walk(rw(x * unit)),
                None => GaussMarkov::from_sigma_tau(
                    sigma.unwrap_or(d_sigma) * unit,
                    tau_h.unwrap_or(DEFAULT_TAU_H) * HOUR,
                ),
            }
        };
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
                gyro_drift: part(
                    self.gyro_drift_rw_dph_rthr,
                    DEG_PER_HOUR,
                    self.gyro_bias_instability_dph,
                    self.gyro_bias_tau_h,
                    DEFAULT_GYRO_BIAS_INSTABILITY_DPH,
                ),
                accel_bias: part(
                    self.accel_bias_rw_mps2_rthr,
                    1.0,
                    self.accel_bias_instability_mps2,
                    self.accel_bias_tau_h,
                    DEFAULT_ACCEL_BIAS_INSTABILITY_MPS2,
                ),
                current: part(
                    self.current_rw_mps_rthr,
                    1.0,
                    self.current_sigma_mps,
                    self.current_tau_h,
                    DEFAULT_CURRENT_SIGMA_MPS,
                ),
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
