//! `nav.toml`: the configuration of a navigation run (`sinsctl run`).
//!
//! Keys carry their human units in their names (`_deg`, `_dph`, `_s`); they are
//! converted to SI once, here. Every key is documented in `docs/nav-toml.md`.
//! Unknown keys are errors (a misspelt key must not silently fall back to a default).

use serde::Deserialize;
use shared_types::conventions::{Attitude, Mounting};
use shared_types::units::DEG;
use std::path::Path;

/// Errors reading or checking `nav.toml`.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// TOML syntax error, unknown key, missing key or wrong type (the message names the key and line).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// toml's message, which names the key and the line.
        message: String,
    },
    /// A value out of its domain.
    #[error("{path}: [{table}] {key} = {value}: {why}")]
    Invalid {
        /// The file.
        path: String,
        /// The TOML table.
        table: &'static str,
        /// The key.
        key: &'static str,
        /// The offending value, as text.
        value: String,
        /// What is wrong with it.
        why: &'static str,
    },
}

/// The state the navigation starts from: `[initial]` with `align = "given"`, or
/// the aligned state after an alignment (`alignment_phase`). With an alignment,
/// [`RunConfig::initial`] holds only what the file gave (the position, or NaN
/// until the first GNSS fix gives it, [`InitialConfig::position_known`]) and zeros
/// for the attitude and velocity the alignment finds; the navigation never starts
/// from those ([`AlignMode`]).
#[derive(Debug, Clone, Copy)]
pub struct InitialConfig {
    /// Geodetic latitude [deg].
    pub lat_deg: f64,
    /// Longitude [deg].
    pub lon_deg: f64,
    /// Ellipsoidal height [m].
    pub h_m: f64,
    /// Heading, clockwise from true north [deg].
    pub heading_deg: f64,
    /// Pitch, bow up positive [deg].
    pub pitch_deg: f64,
    /// Roll, starboard down positive [deg].
    pub roll_deg: f64,
    /// Velocity east [m/s].
    pub ve_mps: f64,
    /// Velocity north [m/s].
    pub vn_mps: f64,
    /// Velocity up [m/s].
    pub vu_mps: f64,
    /// Where the initial attitude comes from (`align`, default `"given"`: the keys
    /// above). With `"quay"`, `"sea"` or `"auto"` the run first aligns itself
    /// (docs/alignment.md) and the navigation starts when aligned. In the
    /// configuration of an aligned navigation (`NavigationStart::cfg`) it says how
    /// the run was aligned (`Quay` or `Sea`).
    pub align: AlignMode,
}

/// `[initial]` as written in the file: which keys are required depends on `align`
/// (docs/nav-toml.md): with `"given"` all nine; with an alignment only the
/// position (lat, lon, h together, or none: then the first valid GNSS fix gives
/// it), and the attitude and velocity keys, which the alignment finds, are refused
/// as contradictory.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSection {
    lat_deg: Option<f64>,
    lon_deg: Option<f64>,
    h_m: Option<f64>,
    heading_deg: Option<f64>,
    pitch_deg: Option<f64>,
    roll_deg: Option<f64>,
    ve_mps: Option<f64>,
    vn_mps: Option<f64>,
    vu_mps: Option<f64>,
    #[serde(default)]
    align: AlignMode,
}

impl TryFrom<InitialSection> for InitialConfig {
    type Error = String;

    fn try_from(s: InitialSection) -> Result<Self, String> {
        let found = [
            ("heading_deg", s.heading_deg),
            ("pitch_deg", s.pitch_deg),
            ("roll_deg", s.roll_deg),
            ("ve_mps", s.ve_mps),
            ("vn_mps", s.vn_mps),
            ("vu_mps", s.vu_mps),
        ];
        let position = [("lat_deg", s.lat_deg), ("lon_deg", s.lon_deg), ("h_m", s.h_m)];
        if let Some((key, Some(v))) =
            position.iter().chain(&found).find(|(_, v)| v.is_some_and(|v| !v.is_finite()))
        {
            return Err(format!("[initial] {key} = {v}: must be a finite number"));
        }
        if s.align == AlignMode::Given {
            if let Some((key, _)) = position.iter().chain(&found).find(|(_, v)| v.is_none()) {
                return Err(format!(
                    "[initial] missing field `{key}`: with align = \"given\" (the default) the whole \
                     initial state is required (lat_deg, lon_deg, h_m, heading_deg, pitch_deg, roll_deg, \
                     ve_mps, vn_mps, vu_mps); to let the system find the attitude set align = \"auto\", \
                     \"quay\" or \"sea\" and give only the position (docs/nav-toml.md)"
                ));
            }
        } else {
            if let Some((key, _)) = found.iter().find(|(_, v)| v.is_some()) {
                return Err(format!(
                    "[initial] {key} contradicts align = \"{}\": the alignment finds the attitude and \
                     the velocity; remove the key, or set align = \"given\" to start from it (docs/nav-toml.md)",
                    s.align.name()
                ));
            }
            let given = position.iter().filter(|(_, v)| v.is_some()).count();
            if given != 0 && given != 3 {
                let (key, _) = position.iter().find(|(_, v)| v.is_none()).expect("one is missing");
                return Err(format!(
                    "[initial] missing field `{key}`: the position is lat_deg, lon_deg and h_m together, \
                     or none of them (then the first valid GNSS fix gives it)"
                ));
            }
        }
        let nan = f64::NAN;
        Ok(Self {
            lat_deg: s.lat_deg.unwrap_or(nan),
            lon_deg: s.lon_deg.unwrap_or(nan),
            h_m: s.h_m.unwrap_or(nan),
            heading_deg: s.heading_deg.unwrap_or(0.0),
            pitch_deg: s.pitch_deg.unwrap_or(0.0),
            roll_deg: s.roll_deg.unwrap_or(0.0),
            ve_mps: s.ve_mps.unwrap_or(0.0),
            vn_mps: s.vn_mps.unwrap_or(0.0),
            vu_mps: s.vu_mps.unwrap_or(0.0),
            align: s.align,
        })
    }
}

impl<'de> Deserialize<'de> for InitialConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        InitialSection::deserialize(d)?.try_into().map_err(serde::de::Error::custom)
    }
}

/// `[initial] align`: the source of the initial attitude.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum AlignMode {
    /// The attitude, position and velocity of `[initial]` (no alignment).
    #[default]
    Given,
    /// Gyrocompassing at the quay: at rest at the `[initial]` position, or at the
    /// first GNSS fix's; the navigation then starts moored (docs/alignment.md).
    Quay,
    /// At sea with GNSS (position and velocity from the fixes).
    Sea,
    /// A real installation's choice (docs/alignment.md, "align = auto"): at rest →
    /// quay, moving with GNSS → sea, decided at the first GNSS fix (its speed over
    /// ground) or, without GNSS, at rest.
    Auto,
}

impl AlignMode {
    /// The value as written in `nav.toml`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Given => "given",
            Self::Quay => "quay",
            Self::Sea => "sea",
            Self::Auto => "auto",
        }
    }
}

impl InitialConfig {
    /// Whether the position is known (given, or aligned); with an alignment and no
    /// position in the file it comes from the first valid GNSS fix.
    #[must_use]
    pub fn position_known(&self) -> bool {
        self.lat_deg.is_finite() && self.lon_deg.is_finite() && self.h_m.is_finite()
    }

    /// The ship attitude in radians.
    #[must_use]
    pub fn attitude(&self) -> Attitude {
        Attitude::from_degrees(self.heading_deg, self.pitch_deg, self.roll_deg)
    }
}

/// IMU mounting (`[imu]`, optional): the IMU axes turned from the ship axes by a
/// yaw (clockwise), pitch and roll sequence, the same convention as the ship's
/// attitude (`C_b^o = R_z(−yaw) R_x(pitch) R_y(roll)`).
#[derive(Debug, Clone, Copy, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ImuConfig {
    /// Mounting yaw [deg].
    pub mounting_yaw_deg: f64,
    /// Mounting pitch [deg].
    pub mounting_pitch_deg: f64,
    /// Mounting roll [deg].
    pub mounting_roll_deg: f64,
    /// Longest integrator step [s] (default 1.0): a gap is integrated in sub-steps of
    /// at most half of it, and a longer gap is dead-reckoned; never an error, so a
    /// gap cannot stop the navigation (docs/faults-imu.md).
    pub max_dt_s: Option<f64>,
    /// Longest gap in the IMU stream bridged with the outputs kept valid [s]
    /// (default 0.25; docs/faults-imu.md "Gaps").
    pub max_bridged_gap_s: Option<f64>,
    /// Gyro measuring range [deg/s]: a rate at or beyond it is a saturated sample
    /// (default: none, only the sample's saturation flags count).
    pub gyro_range_dps: Option<f64>,
    /// Accelerometer measuring range [m/s²] (as `gyro_range_dps`).
    pub accel_range_mps2: Option<f64>,
}

impl ImuConfig {
    /// The mounting matrix.
    #[must_use]
    pub fn mounting(&self) -> Mounting {
        Mounting::from_angles(
            self.mounting_yaw_deg * DEG,
            self.mounting_pitch_deg * DEG,
            self.mounting_roll_deg * DEG,
        )
    }
}

/// How the vertical channel is kept bounded in a free-inertial run (`[vertical]`).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum VerticalMode {
    /// Damped toward the height reference (method.md eq. 4, `h_et = 0` at sea).
    #[default]
    Damped,
    /// Undamped (unstable, for tests).
    Free,
}

/// `[vertical]` table.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VerticalConfig {
    /// `"damped"` (default) or `"free"`.
    pub mode: VerticalMode,
    /// Height reference [m] (0 for a surface ship).
    pub h_ref_m: f64,
    /// Time constant of the damping loop [s].
    pub time_constant_s: f64,
}

impl Default for VerticalConfig {
    fn default() -> Self {
        Self { mode: VerticalMode::Damped, h_ref_m: 0.0, time_constant_s: 100.0 }
    }
}

/// `[output]` table.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Rate of `nav.csv` rows [Hz]; 0 means every IMU sample.
    pub nav_rate_hz: f64,
    /// Rate of `estimates.csv` rows [Hz].
    pub estimates_rate_hz: f64,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self { nav_rate_hz: 1.0, estimates_rate_hz: 1.0 }
    }
}

/// `[filter]` table: how the navigator feeds the Kalman filter.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterConfig {
    /// Run the filter when GNSS or log data are present (false: free inertial).
    pub enabled: bool,
    /// Longest interval without a filter epoch [s]; in a measurement gap the
    /// covariance is propagated (and the height measurement applied) this often.
    pub max_predict_interval_s: f64,
    /// GNSS counts as available for this long after the last fix [s].
    pub gnss_timeout_s: f64,
    /// R multiplier of a `zero_transverse` log update while turning: that model
    /// ignores the sideslip of a turn (method.md, up to 6°: 1 m/s at 10 m/s), so
    /// its noise is raised rather than feeding the error into the very estimates
    /// the turn should give. 100 = σ × 10.
    pub log_turn_noise_scale: f64,
    /// Use the transverse speed of a two-component log when `log.csv` has it.
    pub use_log_transverse: bool,
    /// How a one-component log (no `v_trans_mps`) is used: `"longitudinal_only"`
    /// (default: the bow component of the water velocity, which is what the log
    /// measures whatever the drift angle) or `"zero_transverse"` (method.md eq. 3:
    /// the water velocity lies along the heading, so the transverse speed through
    /// the water is measured as 0 with the transverse σ — wrong by V·sin(drift
    /// angle) in turns, yaw oscillation and leeway; docs/paper-reproduction.md shows
    /// the attitude NEES it costs).
    pub one_component_log: OneComponentLog,
    /// The log is also de-weighted while the heading rate smoothed by two lags of
    /// this time constant exceeds `sideslip_rate_threshold_dps` [s] (a turn is
    /// flagged ~35 s after it starts; the sideslip starts with it).
    pub sideslip_lag_time_constant_s: f64,
    /// Threshold of that fast heading rate [°/s]. Default 0.25: the paper's yaw
    /// oscillation (1°/15 s, rate amplitude 0.42°/s) passes two 3 s lags with gain
    /// 1/(1 + (0.42·3)²) = 0.39, i.e. 0.16°/s, below it; a 1°/s turn crosses it
    /// within ~6 s.
    pub sideslip_rate_threshold_dps: f64,
    /// Use the log together with GNSS in observation mode (the current is then
    /// known when GNSS is lost).
    pub log_in_observation: bool,
}

/// Measurement model of a one-component log, see [`FilterConfig::one_component_log`].
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum OneComponentLog {
    /// Longitudinal speed only (exact for a one-component log).
    #[default]
    LongitudinalOnly,
    /// Longitudinal speed plus a zero transverse speed (method.md eq. 3).
    ZeroTransverse,
}

impl Default for FilterConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            max_predict_interval_s: 1.0,
            gnss_timeout_s: 2.5,
            log_turn_noise_scale: 100.0,
            use_log_transverse: true,
            one_component_log: OneComponentLog::LongitudinalOnly,
            log_in_observation: true,
            sideslip_lag_time_constant_s: 3.0,
            sideslip_rate_threshold_dps: 0.25,
        }
    }
}

/// `[schedule] mode`: what decides between observation and autonomous mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ScheduleMode {
    /// Observation mode whenever GNSS is usable (present and trusted by the
    /// integrity monitor), autonomous (log) or free inertial otherwise, for the
    /// whole run: the default, because a ship uses GNSS whenever it can trust it
    /// (docs/faults.md, "Modes"). `observation_until_s` is not used.
    #[default]
    Automatic,
    /// The paper's trial: observation mode while GNSS is usable and
    /// `t < observation_until_s`, autonomous after it even with GNSS present
    /// (method.md "Estimation schedule"). The paper reproduction says this explicitly.
    Trial,
}

/// `[schedule]` table.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScheduleSection {
    /// `"automatic"` (default) or `"trial"`.
    pub mode: ScheduleMode,
    /// Trial mode only: end of the observation phase [s] (default 1080 = 0.3 h).
    /// Setting it in automatic mode is an error: a key that would be silently
    /// ignored is a misconfiguration (the navigator expects the GNSS phase to end).
    pub observation_until_s: Option<f64>,
}

impl Default for ScheduleSection {
    fn default() -> Self {
        Self { mode: ScheduleMode::Automatic, observation_until_s: None }
    }
}

impl ScheduleSection {
    /// The supervisor's schedule: automatic mode is a trial without end.
    #[must_use]
    pub fn supervisor(&self) -> supervisor::ScheduleConfig {
        match self.mode {
            ScheduleMode::Automatic => supervisor::ScheduleConfig { observation_until_s: f64::INFINITY },
            ScheduleMode::Trial => supervisor::ScheduleConfig {
                observation_until_s: self
                    .observation_until_s
                    .unwrap_or(supervisor::ScheduleConfig::default().observation_until_s),
            },
        }
    }
}

/// `[integrity]` table: the GNSS and log integrity monitors (docs/faults.md).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct IntegrityConfig {
    /// Run the monitors (false: every measurement goes to the filter's χ² gate
    /// only, and autonomous mode is always log mode: without the log monitor
    /// nothing declares the log unusable).
    pub enabled: bool,
    /// A fix whose position or velocity NIS against the prediction exceeds this is
    /// rejected at once (default 50: P(χ²₃ > 50) = 8e-11 for a consistent fix; a
    /// 100 m jump with S ≈ (3 m)² gives NIS ≈ 1100).
    pub gnss_jump_nis: f64,
    /// This many consecutive jump (or stale) rejections make GNSS untrusted.
    pub gnss_jump_count: u32,
    /// Fixes in the windowed NIS test (6 dof each: position and velocity).
    pub gnss_window_fixes: usize,
    /// False-alarm probability of one windowed test (it runs at every fix; 1e-8 at
    /// 1 Hz is at most one false alarm in 3 years).
    pub gnss_window_alpha: f64,
    /// Untrusted GNSS is trusted again after fixes passed every test for this long [s].
    pub gnss_recover_s: f64,
    /// A fix older than this at its epoch is stale [s].
    pub gnss_max_age_s: f64,
    /// This many identical log readings in a row are a frozen log (0: off).
    pub log_stuck_samples: u32,
    /// Samples in the log's windowed NIS test.
    pub log_window_samples: usize,
    /// False-alarm probability of one windowed log test.
    pub log_window_alpha: f64,
    /// CUSUM allowance κ on the normalized log innovation (half the smallest step
    /// to detect, in units of √S).
    pub log_cusum_k: f64,
    /// CUSUM alarm threshold h (0: no CUSUM).
    pub log_cusum_h: f64,
    /// An isolated log is used again after its samples passed every test for this long [s].
    pub log_recover_s: f64,
    /// The log counts as lost after this long without a sample [s].
    pub log_timeout_s: f64,
}

impl Default for IntegrityConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            gnss_jump_nis: 50.0,
            gnss_jump_count: 3,
            gnss_window_fixes: 30,
            gnss_window_alpha: 1e-8,
            gnss_recover_s: 120.0,
            gnss_max_age_s: 2.0,
            log_stuck_samples: 30,
            log_window_samples: 60,
            log_window_alpha: 1e-8,
            log_cusum_k: 1.0,
            log_cusum_h: 20.0,
            log_recover_s: 120.0,
            log_timeout_s: 5.0,
        }
    }
}

/// `[moored]` table: the moored mode after a quay alignment (docs/alignment.md,
/// "Moored"; the σ's reasoning in `estimator::moored`).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MooredConfig {
    /// Start moored after a quay alignment (false: the navigation runs on its
    /// other aiding, or free inertial, from the aligned state).
    pub enabled: bool,
    /// Zero-velocity σ, horizontal: sway and surge at the berth [m/s].
    pub velocity_sigma_horizontal_mps: f64,
    /// Zero-velocity σ, vertical: heave [m/s].
    pub velocity_sigma_vertical_mps: f64,
    /// Position-hold σ, horizontal: excursion at the lines and fenders [m].
    pub position_sigma_horizontal_m: f64,
    /// Position-hold σ, vertical: tide range and heave [m].
    pub position_sigma_vertical_m: f64,
    /// The ship is under way when GNSS speed over ground, the log's speed, or the
    /// velocity change the specific force gives over `departure_window_s`,
    /// exceeds this [m/s].
    pub departure_speed_mps: f64,
    /// Window of the specific-force test [s].
    pub departure_window_s: f64,
    /// This many GNSS fixes or log samples in a row above `departure_speed_mps`,
    /// or zero-velocity updates the χ² gate rejects in a row, end the moored mode.
    pub departure_count: u32,
}

impl Default for MooredConfig {
    fn default() -> Self {
        let n = estimator::moored::MooredNoise::default();
        Self {
            enabled: true,
            velocity_sigma_horizontal_mps: n.velocity_horizontal_mps,
            velocity_sigma_vertical_mps: n.velocity_vertical_mps,
            position_sigma_horizontal_m: n.position_horizontal_m,
            position_sigma_vertical_m: n.position_vertical_m,
            departure_speed_mps: 0.5,
            departure_window_s: 60.0,
            departure_count: 3,
        }
    }
}

impl MooredConfig {
    /// The measurement σ.
    #[must_use]
    pub fn noise(&self) -> estimator::moored::MooredNoise {
        estimator::moored::MooredNoise {
            velocity_horizontal_mps: self.velocity_sigma_horizontal_mps,
            velocity_vertical_mps: self.velocity_sigma_vertical_mps,
            position_horizontal_m: self.position_sigma_horizontal_m,
            position_vertical_m: self.position_sigma_vertical_m,
        }
    }
}

/// The whole `nav.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// `[initial]`: the state at the first IMU row.
    pub initial: InitialConfig,
    /// `[imu]`: mounting and gap limit.
    #[serde(default)]
    pub imu: ImuConfig,
    /// `[vertical]`: vertical channel of the free-inertial solution.
    #[serde(default)]
    pub vertical: VerticalConfig,
    /// `[output]`: output rates.
    #[serde(default)]
    pub output: OutputConfig,
    /// `[filter]`: use of the measurements.
    #[serde(default)]
    pub filter: FilterConfig,
    /// `[estimator]`: the 17-state filter's noises, initial σ and gates
    /// (`daemons/core/estimator`, keys in docs/nav-toml.md). Its mounting comes from `[imu]`.
    #[serde(default)]
    pub estimator: estimator::FileConfig,
    /// `[maneuver]`: the turn detector (`daemons/core/supervisor`).
    #[serde(default)]
    pub maneuver: supervisor::DetectorConfig,
    /// `[schedule]`: automatic modes or the paper's trial schedule.
    #[serde(default)]
    pub schedule: ScheduleSection,
    /// `[estimation]`: freezing policy.
    #[serde(default)]
    pub estimation: supervisor::EstimationConfig,
    /// `[integrity]`: GNSS and log integrity monitors (docs/faults.md).
    #[serde(default)]
    pub integrity: IntegrityConfig,
    /// `[moored]`: the moored mode after a quay alignment.
    #[serde(default)]
    pub moored: MooredConfig,
}

impl RunConfig {
    /// Whether the Kalman filter runs: `[filter] enabled` and at least one aiding
    /// sensor (GNSS or log). Otherwise the run is free inertial (the vertical
    /// channel then uses `[vertical]`, and no epoch is requested). The one rule
    /// that the navigator, the integrator and estimator daemons and the output
    /// files follow.
    #[must_use]
    pub fn filter_on(&self, have_gnss: bool, have_log: bool) -> bool {
        self.filter.enabled && (have_gnss || have_log || self.may_moor())
    }

    /// Whether the navigation may start moored: a quay alignment (or `auto`,
    /// which aligns at the quay when at rest) with `[moored] enabled`. The moored
    /// updates are then an aiding of their own, so the filter runs without GNSS
    /// and log.
    #[must_use]
    pub fn may_moor(&self) -> bool {
        self.moored.enabled && matches!(self.initial.align, AlignMode::Quay | AlignMode::Auto)
    }

    /// Parse and check a `nav.toml` text; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: &str) -> Result<Self, ConfigError> {
        // One IMU mounting per run, `[imu]`'s: the filter library's own
        // `mounting_c_b_o` would be overridden by it, so it is refused, not ignored.
        let table = text.parse::<toml::Table>().ok();
        if table.is_some_and(|t| t.get("estimator").and_then(|e| e.get("mounting_c_b_o")).is_some()) {
            let message = "[estimator] mounting_c_b_o is not a key of nav.toml: the IMU mounting is \
                           [imu] mounting_yaw_deg, mounting_pitch_deg, mounting_roll_deg (docs/nav-toml.md)";
            return Err(ConfigError::Parse { path: path.into(), message: message.into() });
        }
        let cfg: Self = toml::from_str(text)
            .map_err(|e| ConfigError::Parse { path: path.into(), message: e.to_string() })?;
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// Read, parse and check a `nav.toml` file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let p = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|source| ConfigError::Io { path: p.clone(), source })?;
        Self::from_toml_str(&text, &p)
    }

    fn validate(&self, path: &str) -> Result<(), ConfigError> {
        let bad = |table, key, value: f64, why| ConfigError::Invalid {
            path: path.into(),
            table,
            key,
            value: value.to_string(),
            why,
        };
        // Finiteness and which keys are present: `InitialConfig`'s deserializer
        // (a position left out with an alignment is NaN until a GNSS fix gives it).
        let i = &self.initial;
        if i.lat_deg.abs() > 89.0 {
            return Err(bad(
                "initial",
                "lat_deg",
                i.lat_deg,
                "must be within ±89° (the ENU mechanization is singular at the poles)",
            ));
        }
        if i.pitch_deg.abs() >= 89.0 {
            return Err(bad("initial", "pitch_deg", i.pitch_deg, "must be within ±89°"));
        }
        if let Some(m) = self.imu.max_dt_s
            && !(m > 0.0 && m.is_finite())
        {
            return Err(bad("imu", "max_dt_s", m, "must be a positive number of seconds"));
        }
        for (key, v) in [
            ("max_bridged_gap_s", self.imu.max_bridged_gap_s),
            ("gyro_range_dps", self.imu.gyro_range_dps),
            ("accel_range_mps2", self.imu.accel_range_mps2),
        ] {
            if let Some(m) = v
                && !(m > 0.0 && m.is_finite())
            {
                return Err(bad("imu", key, m, "must be a positive number"));
            }
        }
        if !(self.vertical.time_constant_s > 0.0 && self.vertical.time_constant_s.is_finite()) {
            return Err(bad(
                "vertical",
                "time_constant_s",
                self.vertical.time_constant_s,
                "must be positive",
            ));
        }
        if !(self.output.nav_rate_hz >= 0.0 && self.output.nav_rate_hz.is_finite()) {
            return Err(bad(
                "output",
                "nav_rate_hz",
                self.output.nav_rate_hz,
                "must be ≥ 0 (0 = every IMU sample)",
            ));
        }
        if !(self.output.estimates_rate_hz > 0.0 && self.output.estimates_rate_hz.is_finite()) {
            return Err(bad(
                "output",
                "estimates_rate_hz",
                self.output.estimates_rate_hz,
                "must be positive",
            ));
        }
        let f = &self.filter;
        for (key, v) in [
            ("max_predict_interval_s", f.max_predict_interval_s),
            ("gnss_timeout_s", f.gnss_timeout_s),
            ("log_turn_noise_scale", f.log_turn_noise_scale),
            ("sideslip_lag_time_constant_s", f.sideslip_lag_time_constant_s),
            ("sideslip_rate_threshold_dps", f.sideslip_rate_threshold_dps),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(bad("filter", key, v, "must be a positive number"));
            }
        }
        let g = &self.integrity;
        for (key, v) in [
            ("gnss_jump_nis", g.gnss_jump_nis),
            ("gnss_recover_s", g.gnss_recover_s),
            ("gnss_max_age_s", g.gnss_max_age_s),
            ("log_recover_s", g.log_recover_s),
            ("log_timeout_s", g.log_timeout_s),
            ("log_cusum_k", g.log_cusum_k),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(bad("integrity", key, v, "must be a positive number"));
            }
        }
        if !(g.log_cusum_h >= 0.0 && g.log_cusum_h.is_finite()) {
            return Err(bad("integrity", "log_cusum_h", g.log_cusum_h, "must be ≥ 0 (0 = no CUSUM)"));
        }
        for (key, v) in [("gnss_window_alpha", g.gnss_window_alpha), ("log_window_alpha", g.log_window_alpha)]
        {
            if !(v > 0.0 && v < 0.5) {
                return Err(bad("integrity", key, v, "must be a probability in (0, 0.5)"));
            }
        }
        for (key, v) in
            [("gnss_window_fixes", g.gnss_window_fixes), ("log_window_samples", g.log_window_samples)]
        {
            if !(10..=100_000).contains(&v) {
                return Err(bad(
                    "integrity",
                    key,
                    v as f64,
                    "must be 10 to 100000 (the χ² quantile needs ≥ 10)",
                ));
            }
        }
        let m = &self.moored;
        for (key, v) in [
            ("velocity_sigma_horizontal_mps", m.velocity_sigma_horizontal_mps),
            ("velocity_sigma_vertical_mps", m.velocity_sigma_vertical_mps),
            ("position_sigma_horizontal_m", m.position_sigma_horizontal_m),
            ("position_sigma_vertical_m", m.position_sigma_vertical_m),
            ("departure_speed_mps", m.departure_speed_mps),
            ("departure_window_s", m.departure_window_s),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(bad("moored", key, v, "must be a positive number"));
            }
        }
        if m.departure_count == 0 {
            return Err(bad("moored", "departure_count", 0.0, "must be ≥ 1"));
        }
        if g.gnss_jump_count == 0 {
            return Err(bad("integrity", "gnss_jump_count", 0.0, "must be ≥ 1"));
        }
        if let Some(until) = self.schedule.observation_until_s {
            if !(until >= 0.0) {
                return Err(bad("schedule", "observation_until_s", until, "must be ≥ 0 (or inf)"));
            }
            if self.schedule.mode == ScheduleMode::Automatic {
                return Err(bad(
                    "schedule",
                    "observation_until_s",
                    until,
                    "applies to mode = \"trial\" only; in the default automatic mode GNSS is used \
                     whenever it is usable (remove the key, or set mode = \"trial\")",
                ));
            }
        }
        let supervisor = supervisor::SupervisorConfig {
            maneuver: self.maneuver,
            schedule: self.schedule.supervisor(),
            estimation: self.estimation,
        };
        supervisor
            .validate()
            .map_err(|e| ConfigError::Parse { path: path.into(), message: e.to_string() })?;
        self.estimator_config()
            .map_err(|e| ConfigError::Parse { path: path.into(), message: format!("[estimator] {e}") })?;
        Ok(())
    }

    /// The estimator's configuration in SI, with the mounting of `[imu]` (one
    /// mounting for the whole run: `[estimator] mounting_c_b_o` is refused in the file).
    pub fn estimator_config(&self) -> Result<estimator::EstimatorConfig, estimator::ConfigError> {
        let mut c = self.estimator.to_config()?;
        c.c_b_o = self.imu.mounting().c_b_o;
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "[initial]\nlat_deg = 59.9\nlon_deg = 30.3\nh_m = 0\nheading_deg = 30\n\
        pitch_deg = 0\nroll_deg = 0\nve_mps = 5\nvn_mps = 8.66\nvu_mps = 0\n";

    #[test]
    fn minimal_file_takes_documented_defaults() {
        let c = RunConfig::from_toml_str(MINIMAL, "nav.toml").expect("valid");
        assert_eq!(c.vertical.mode, VerticalMode::Damped);
        assert_eq!(c.output.nav_rate_hz, 1.0);
        assert!((c.initial.attitude().heading - 30f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn unknown_key_is_an_error_naming_it() {
        let e = RunConfig::from_toml_str(&format!("{MINIMAL}[output]\nnav_rate = 2\n"), "nav.toml")
            .expect_err("unknown key");
        assert!(e.to_string().contains("nav_rate"), "{e}");
    }

    #[test]
    fn missing_key_is_an_error_naming_it() {
        let text = MINIMAL.replace("roll_deg = 0\n", "");
        let e = RunConfig::from_toml_str(&text, "nav.toml").expect_err("missing key");
        assert!(e.to_string().contains("roll_deg"), "{e}");
    }

    #[test]
    fn schedule_defaults_to_automatic_and_trial_is_explicit() {
        let c = RunConfig::from_toml_str(MINIMAL, "nav.toml").expect("valid");
        assert_eq!(c.schedule.mode, ScheduleMode::Automatic);
        assert_eq!(c.schedule.supervisor().observation_until_s, f64::INFINITY);
        assert_eq!(c.integrity, IntegrityConfig::default());
        let c = RunConfig::from_toml_str(&format!("{MINIMAL}[schedule]\nmode = \"trial\"\n"), "nav.toml")
            .expect("valid");
        assert_eq!(c.schedule.mode, ScheduleMode::Trial);
        assert_eq!(c.schedule.supervisor().observation_until_s, 1080.0);
        // A trial end in automatic mode would be silently ignored: an error naming the key.
        let e = RunConfig::from_toml_str(
            &format!("{MINIMAL}[schedule]\nobservation_until_s = 600\n"),
            "nav.toml",
        )
        .expect_err("observation_until_s without trial");
        assert!(e.to_string().contains("observation_until_s") && e.to_string().contains("trial"), "{e}");
        let c = RunConfig::from_toml_str(
            &format!("{MINIMAL}[schedule]\nmode = \"trial\"\nobservation_until_s = 600\n"),
            "nav.toml",
        )
        .expect("valid");
        assert_eq!(c.schedule.supervisor().observation_until_s, 600.0);
        let e =
            RunConfig::from_toml_str(&format!("{MINIMAL}[integrity]\ngnss_window_fixes = 3\n"), "nav.toml")
                .expect_err("too short");
        assert!(e.to_string().contains("[integrity] gnss_window_fixes"), "{e}");
    }

    #[test]
    fn an_alignment_needs_only_the_position_or_nothing() {
        // align = "quay" with only the position: valid, the attitude not asked for.
        let c = RunConfig::from_toml_str(
            "[initial]\nalign = \"quay\"\nlat_deg = 34.246\nlon_deg = 108.91\nh_m = 380\n",
            "nav.toml",
        )
        .expect("position only");
        assert!(c.initial.position_known() && c.may_moor() && c.filter_on(false, false));
        // auto with nothing: the position comes from GNSS later.
        let c = RunConfig::from_toml_str("[initial]\nalign = \"auto\"\n", "nav.toml").expect("nothing");
        assert!(!c.initial.position_known());
        // A partial position and an attitude key are errors naming the key.
        let e = RunConfig::from_toml_str(
            "[initial]\nalign = \"quay\"\nlat_deg = 34\nlon_deg = 108\n",
            "nav.toml",
        )
        .expect_err("no h_m");
        assert!(e.to_string().contains("h_m"), "{e}");
        let e = RunConfig::from_toml_str("[initial]\nalign = \"sea\"\nheading_deg = 30\n", "nav.toml")
            .expect_err("heading with an alignment");
        assert!(e.to_string().contains("heading_deg contradicts align = \"sea\""), "{e}");
        // given still needs everything, and says how to avoid it.
        let e = RunConfig::from_toml_str("[initial]\nlat_deg = 1\nlon_deg = 2\nh_m = 3\n", "nav.toml")
            .expect_err("given without attitude");
        assert!(e.to_string().contains("heading_deg") && e.to_string().contains("align = \"auto\""), "{e}");
        // A sea run without GNSS and log has no filter (nothing moors it).
        let c = RunConfig::from_toml_str("[initial]\nalign = \"sea\"\n", "nav.toml").expect("sea");
        assert!(!c.filter_on(false, false) && c.filter_on(true, false));
    }

    #[test]
    fn out_of_domain_values_name_table_and_key() {
        let text = format!("{MINIMAL}[vertical]\ntime_constant_s = -1\n");
        let e = RunConfig::from_toml_str(&text, "nav.toml").expect_err("negative");
        assert!(e.to_string().contains("[vertical] time_constant_s"), "{e}");
        let text = MINIMAL.replace("lat_deg = 59.9", "lat_deg = nan");
        let e = RunConfig::from_toml_str(&text, "nav.toml").expect_err("nan");
        assert!(e.to_string().contains("lat_deg"), "{e}");
    }
}
