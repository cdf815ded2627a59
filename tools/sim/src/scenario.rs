//! The scenario: everything the simulator needs, as read from a TOML file.
//!
//! Every key is optional; a missing key takes the value of the paper's simulation
//! case (method.md, "Simulation case"), so `Scenario::default()` and an empty file
//! are the same scenario. Units are in the key names (`_deg`, `_dps` = deg/s,
//! `_dph` = deg/h, `_s`, `_hz`, `_m`, `_mps`, `_mps2`, `_ppm`). Times inside the
//! scenario (turn starts, outages) are seconds **after the start** of the run; the
//! records carry `start_time_s +` that elapsed time.
//!
//! Unknown keys are errors (`deny_unknown_fields`): a misspelt key must not
//! silently fall back to the default.

use serde::Deserialize;
use std::path::Path;

use crate::error::ScenarioError;

/// A complete simulation scenario. See the crate README for every key.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Master seed of all random streams (see [`crate::rng`]). Default 1.
    pub seed: u64,
    /// Time of the first record [s] (the first IMU row carries it). Default 0.
    pub start_time_s: f64,
    /// Length of the run [s]. Default 28 800 (8 h: 2 h straight, the turn, 6 h after).
    pub duration_s: f64,
    /// IMU output rate [Hz]. Default 100 (the paper; its sea trial used 20).
    pub imu_rate_hz: f64,
    /// Truth (`NavRow`) rate [Hz]; `imu_rate_hz / truth_rate_hz` must be an integer. Default 1.
    pub truth_rate_hz: f64,
    /// Sensor-truth (`SensorTruthRow`) rate [Hz]; must divide the IMU rate. Default 1.
    pub sensor_truth_rate_hz: f64,
    /// Start position.
    pub start: Start,
    /// Ship motion: course, speed, sideslip, harmonic yaw/pitch/roll/heave.
    pub motion: Motion,
    /// Heading changes, in time order, not overlapping (TOML: `[[turn]]`).
    /// Default: one 90° starboard turn at 1°/s starting at t = 7200 s.
    #[serde(rename = "turn")]
    pub turns: Vec<Turn>,
    /// Sea current (water over ground).
    pub current: Current,
    /// IMU mounting relative to the ship axes.
    pub mounting: MountingAngles,
    /// IMU error model.
    pub imu: ImuErrors,
    /// GNSS receiver.
    pub gnss: Gnss,
    /// Relative (water-speed) log.
    pub log: Log,
    /// Injected sensor faults (`[faults]`, [`crate::faults`]). Default none.
    pub faults: crate::faults::Faults,
    /// The `[schedule] mode` that `sinsctl simulate` writes into `nav.toml`:
    /// `"trial"` (default: every stored scenario is a trial of the paper's
    /// schedule, GNSS for 0.3 h then the log) or `"automatic"` (observation mode
    /// whenever GNSS is usable, docs/faults.md "Modes").
    pub nav_schedule: NavSchedule,
}

/// See [`Scenario::nav_schedule`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NavSchedule {
    /// The paper's schedule (`[schedule] mode = "trial"`).
    #[default]
    Trial,
    /// `[schedule] mode = "automatic"`.
    Automatic,
}

/// Start position (geodetic WGS-84).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Start {
    /// Latitude [deg], |lat| ≤ 85. Default 59.9 (St Petersburg, the authors' city).
    pub lat_deg: f64,
    /// Longitude [deg]. Default 30.3.
    pub lon_deg: f64,
    /// Mean ellipsoidal height [m] (heave oscillates about it). Default 0.
    pub h_m: f64,
}

/// One harmonic angle oscillation `A sin(2π t / T + φ)`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Amplitude A [deg]; 0 switches the oscillation off.
    pub amplitude_deg: f64,
    /// Period T [s], > 0.
    pub period_s: f64,
    /// Phase φ at t = 0 [deg]. Default 0.
    #[serde(default)]
    pub phase_deg: f64,
}

/// Heave (vertical oscillation of the ship) `h = h0 + A sin(2π t / T + φ)`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Heave {
    /// Amplitude A [m]; 0 switches heave off.
    pub amplitude_m: f64,
    /// Period T [s], > 0.
    pub period_s: f64,
    /// Phase φ at t = 0 [deg]. Default 0.
    #[serde(default)]
    pub phase_deg: f64,
}

/// Ship motion apart from the turns.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Motion {
    /// Initial (mean) heading [deg], clockwise from true north. Default 30.
    pub heading_deg: f64,
    /// Speed through the water [m/s] (magnitude of the horizontal velocity through
    /// the water), constant. Default 10.
    pub speed_mps: f64,
    /// Drift (sideslip) angle at the full turn rate [deg], ≥ 0. The velocity through
    /// the water turns away from the bow to the **outside** of the turn by
    /// `drift_angle · rate(t)/rate_max`, so it builds up and decays with the turn
    /// rate. Default 6 (the paper). A turn may override it.
    pub drift_angle_deg: f64,
    /// Hold the position over ground (moored ship, bench test): the ground velocity
    /// is zero apart from heave and the log measures minus the current.
    /// Requires `speed_mps = 0`. Default false.
    pub hold_position: bool,
    /// Harmonic yaw about the mean heading. Default 1° / 15 s (the paper).
    pub yaw: Harmonic,
    /// Harmonic pitch. Default 2° / 12 s (the paper).
    pub pitch: Harmonic,
    /// Harmonic roll. Default 6° / 6 s (the paper).
    pub roll: Harmonic,
    /// Heave. Default 0.5 m / 8 s (not in the paper; its eq. 4 treats heave as the
    /// noise of the height measurement).
    pub heave: Heave,
}

/// One heading change with raised-cosine rate ramps:
/// rate `r(1 − cos(π s/ramp))/2` for `ramp_s`, then `r`, then the mirror ramp down.
/// The heading changes by exactly `angle_deg`; the heading rate is C¹.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Turn {
    /// Start of the rate ramp-up [s after start]. Default 7200.
    pub start_s: f64,
    /// Heading change [deg]; positive = to starboard = clockwise. Default 90.
    pub angle_deg: f64,
    /// Full turn rate [deg/s], > 0 (the sign comes from `angle_deg`). Default 1.
    pub rate_dps: f64,
    /// Duration of each rate ramp [s], > 0 and ≤ |angle|/rate. Default 10.
    pub ramp_s: f64,
    /// Drift angle of this turn [deg]; default: `motion.drift_angle_deg`.
    pub drift_angle_deg: Option<f64>,
}

/// Sea current: a constant mean plus a first-order Gauss–Markov process per axis,
/// sampled every `knot_spacing_s` and joined by a uniform cubic B-spline (C², so the
/// specific force stays smooth).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Current {
    /// Constant part, east and north [m/s]. Default [0, 0].
    pub mean_en_mps: [f64; 2],
    /// Standard deviation of the Markov part per axis [m/s]; 0 = constant current.
    /// Default 0.2 (the paper: 0.2–0.3).
    pub sigma_mps: f64,
    /// Correlation time of the Markov part [s], > 0. Default 7200 (the paper: 2 h).
    pub tau_s: f64,
    /// Spacing of the Markov samples joined by the spline [s], > 0 and ≤ tau_s/10.
    /// Default 60.
    pub knot_spacing_s: f64,
}

/// IMU mounting: the IMU axes are turned from the ship axes by yaw (clockwise, like
/// heading), then pitch, then roll — [`shared_types::conventions::Mounting::from_angles`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MountingAngles {
    /// Yaw of the IMU relative to the ship [deg]. Default 0.
    pub yaw_deg: f64,
    /// Pitch of the IMU relative to the ship [deg]. Default 0.
    pub pitch_deg: f64,
    /// Roll of the IMU relative to the ship [deg]. Default 0.
    pub roll_deg: f64,
}

/// IMU error model, all in IMU axes x, y, z:
/// `dθ = (1 + k_g) ∫ω dt + (d + m_g) dt + n_g`, `dv = (1 + k_a) ∫f dt + (b + m_a) dt + n_a`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuErrors {
    /// Error-free IMU: every error below is ignored. Default false.
    pub ideal: bool,
    /// Constant gyro drift d [deg/h]. Default [0.02, 0.01, −0.03] (the paper).
    pub gyro_drift_dph: [f64; 3],
    /// Constant accelerometer bias b [m/s²]. Default [−0.001, 0.01, 0.001] (the paper).
    pub accel_bias_mps2: [f64; 3],
    /// σ of the first-order Markov gyro drift m_g per axis [deg/h]. Default 0.003
    /// (the lower end of the paper's in-run 0.003–0.01 deg/h).
    pub gyro_markov_sigma_dph: [f64; 3],
    /// Correlation time of the gyro Markov drift [s], > 0. Default 7200 (assumed).
    pub gyro_markov_tau_s: f64,
    /// σ of the first-order Markov accelerometer bias m_a per axis [m/s²]. Default
    /// 1e-4 (the lower end of the paper's in-run (1–3)e-4).
    pub accel_markov_sigma_mps2: [f64; 3],
    /// Correlation time of the accelerometer Markov bias [s], > 0. Default 7200 (assumed).
    pub accel_markov_tau_s: f64,
    /// Gyro white rate noise density N_g [deg/h/√Hz]: the angle increment noise is
    /// `N_g √dt` (angle random walk N_g/60 deg/√h). Default 0.02 (the paper).
    pub gyro_noise_dph_per_sqrt_hz: f64,
    /// Accelerometer white noise density N_a [m/s²/√Hz]: the velocity increment noise
    /// is `N_a √dt`. Default 3e-4 (the paper).
    pub accel_noise_mps2_per_sqrt_hz: f64,
    /// Gyro scale-factor errors k_g [ppm]. Default 0 (the paper's model has none).
    pub gyro_scale_factor_ppm: [f64; 3],
    /// Accelerometer scale-factor errors k_a [ppm]. Default 0.
    pub accel_scale_factor_ppm: [f64; 3],
}

/// GNSS receiver: truth position and velocity plus white noise.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gnss {
    /// Produce GNSS rows at all. Default true.
    pub enabled: bool,
    /// Output rate [Hz]; must divide the IMU rate. Default 1.
    pub rate_hz: f64,
    /// σ of the horizontal position noise per axis [m] (also written in the rows
    /// when > 0). Default 2.
    pub sigma_pos_m: f64,
    /// σ of the height noise [m]. Default 3.
    pub sigma_h_m: f64,
    /// σ of the velocity noise per axis [m/s]. Default 0.05.
    pub sigma_vel_mps: f64,
    /// GNSS is available only before this time [s after start]; absent = always.
    /// Default 1080 (0.3 h: the paper's observation mode, then autonomous).
    pub available_until_s: Option<f64>,
    /// Outages `[start_s, end_s]` [s after start]: no rows with start ≤ t < end.
    /// Default none.
    pub outages: Vec<[f64; 2]>,
}

/// Relative log: the velocity through the water in ship axes plus white noise.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Log {
    /// Produce log rows at all. Default true.
    pub enabled: bool,
    /// Output rate [Hz]; must divide the IMU rate. Default 1.
    pub rate_hz: f64,
    /// σ of the noise per component [m/s]. Default 0.05 (assumed).
    pub sigma_mps: f64,
    /// Also output the transverse (to starboard) component. Default false (the paper).
    pub two_component: bool,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            seed: 1,
            start_time_s: 0.0,
            duration_s: 8.0 * 3600.0,
            imu_rate_hz: 100.0,
            truth_rate_hz: 1.0,
            sensor_truth_rate_hz: 1.0,
            start: Start::default(),
            motion: Motion::default(),
            turns: vec![Turn::default()],
            current: Current::default(),
            mounting: MountingAngles::default(),
            imu: ImuErrors::default(),
            gnss: Gnss::default(),
            log: Log::default(),
            faults: crate::faults::Faults::default(),
            nav_schedule: NavSchedule::Trial,
        }
    }
}

impl Default for Start {
    fn default() -> Self {
        Self { lat_deg: 59.9, lon_deg: 30.3, h_m: 0.0 }
    }
}

impl Default for Motion {
    fn default() -> Self {
        Self {
            heading_deg: 30.0,
            speed_mps: 10.0,
            drift_angle_deg: 6.0,
            hold_position: false,
            yaw: Harmonic { amplitude_deg: 1.0, period_s: 15.0, phase_deg: 0.0 },
            pitch: Harmonic { amplitude_deg: 2.0, period_s: 12.0, phase_deg: 0.0 },
            roll: Harmonic { amplitude_deg: 6.0, period_s: 6.0, phase_deg: 0.0 },
            heave: Heave { amplitude_m: 0.5, period_s: 8.0, phase_deg: 0.0 },
        }
    }
}

impl Default for Turn {
    fn default() -> Self {
        Self { start_s: 7200.0, angle_deg: 90.0, rate_dps: 1.0, ramp_s: 10.0, drift_angle_deg: None }
    }
}

impl Default for Current {
    fn default() -> Self {
        Self { mean_en_mps: [0.0, 0.0], sigma_mps: 0.2, tau_s: 7200.0, knot_spacing_s: 60.0 }
    }
}

impl Default for ImuErrors {
    fn default() -> Self {
        Self {
            ideal: false,
            gyro_drift_dph: [0.02, 0.01, -0.03],
            accel_bias_mps2: [-0.001, 0.01, 0.001],
            gyro_markov_sigma_dph: [0.003; 3],
            gyro_markov_tau_s: 7200.0,
            accel_markov_sigma_mps2: [1e-4; 3],
            accel_markov_tau_s: 7200.0,
            gyro_noise_dph_per_sqrt_hz: 0.02,
            accel_noise_mps2_per_sqrt_hz: 3e-4,
            gyro_scale_factor_ppm: [0.0; 3],
            accel_scale_factor_ppm: [0.0; 3],
        }
    }
}

impl Default for Gnss {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: 1.0,
            sigma_pos_m: 2.0,
            sigma_h_m: 3.0,
            sigma_vel_mps: 0.05,
            available_until_s: Some(1080.0),
            outages: Vec::new(),
        }
    }
}

impl Default for Log {
    fn default() -> Self {
        Self { enabled: true, rate_hz: 1.0, sigma_mps: 0.05, two_component: false }
    }
}

impl Scenario {
    /// Parse a scenario from TOML text and validate it. Parse errors carry the line
    /// and the key (toml's message); validation errors name the key.
    pub fn from_toml_str(s: &str) -> Result<Self, ScenarioError> {
        let sc: Scenario = toml::from_str(s).map_err(|e| ScenarioError::Parse { file: None, source: e })?;
        sc.validate()?;
        Ok(sc)
    }

    /// Read, parse and validate a scenario file; errors name the file.
    pub fn from_file(p: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(p)
            .map_err(|e| ScenarioError::Io { file: p.display().to_string(), source: e })?;
        let sc: Scenario = toml::from_str(&text)
            .map_err(|e| ScenarioError::Parse { file: Some(p.display().to_string()), source: e })?;
        sc.validate().map_err(|e| e.in_file(p))?;
        Ok(sc)
    }

    /// Check every value for range and consistency; the error names the key,
    /// e.g. `turn[1].ramp_s`.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        crate::validate::validate(self)
    }

    /// Number of IMU periods in the run (the run has this many rows plus the t0 row).
    #[must_use]
    pub fn imu_periods(&self) -> u64 {
        (self.duration_s * self.imu_rate_hz).round() as u64
    }
}
