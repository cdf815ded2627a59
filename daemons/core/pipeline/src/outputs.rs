//! What the navigator produces: the rows of `nav.csv` and `estimates.csv`, the
//! events, the sink they go to, the run counters and the errors that stop a run.

use estimator::measurement::MeasurementKind;
use integrator::StepError;
use recording::NavRow;

/// The navigation mode written in `nav.csv` column `mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavMode {
    /// No reference at all: free inertial (vertical damped to the height reference).
    FreeInertial = 0,
    /// GNSS used (observation mode).
    Observation = 1,
    /// Log used (autonomous mode).
    Autonomous = 2,
    /// Moored after a quay alignment: zero velocity and position hold
    /// (`crate::moored`; `AidingMode::Moored`).
    Moored = 3,
}

/// One row of `nav.csv`: the ten contract columns plus status.
#[derive(Debug, Clone, Copy)]
pub struct NavOutput {
    /// The contract columns.
    pub row: NavRow,
    /// Current mode.
    pub mode: NavMode,
    /// Turn flag of the detector.
    pub turn: bool,
    /// Smoothed heading rate [deg/s].
    pub smoothed_heading_rate_dps: f64,
    /// 1σ of the heading error [deg] (NaN in a free-inertial run).
    pub heading_sigma_deg: f64,
    /// 1σ of the level errors, RMS of east and north tilt [deg] (NaN free inertial).
    pub level_sigma_deg: f64,
    /// 1σ horizontal position, DRMS [m] (NaN free inertial).
    pub position_sigma_m: f64,
    /// Heading, pitch and roll rates of the ship over the last IMU step
    /// [deg/s] (conventions.rs `Attitude::euler_rates`, eq. 1 for the heading).
    pub rates_dps: [f64; 3],
    /// The validity bits of the `NavState` (`NavState::ATTITUDE_VALID` 1,
    /// `HEADING_VALID` 2, `VELOCITY_VALID` 4, `POSITION_VALID` 8): 15 when all
    /// outputs may be used, 0 after an interruption the state cannot be trusted
    /// across (docs/faults-imu.md); plus `DEGRADED` 16 while a solution carried
    /// across an IMU gap is above the valid thresholds (e.g. 28 = degraded,
    /// velocity and position usable, attitude not yet).
    pub valid_flags: u32,
}

/// Extra `nav.csv` column names after the ten contract columns, in order.
pub const NAV_EXTRA_COLUMNS: [&str; 10] = [
    "mode",
    "turn",
    "smoothed_heading_rate_dps",
    "heading_sigma_deg",
    "level_sigma_deg",
    "position_sigma_m",
    "heading_rate_dps",
    "pitch_rate_dps",
    "roll_rate_dps",
    "valid",
];

impl NavOutput {
    /// The extra columns as numbers, in [`NAV_EXTRA_COLUMNS`] order.
    #[must_use]
    pub fn extras(&self) -> [f64; 10] {
        [
            f64::from(self.mode as u8),
            f64::from(u8::from(self.turn)),
            self.smoothed_heading_rate_dps,
            self.heading_sigma_deg,
            self.level_sigma_deg,
            self.position_sigma_m,
            self.rates_dps[0],
            self.rates_dps[1],
            self.rates_dps[2],
            f64::from(self.valid_flags),
        ]
    }
}

/// One row of `estimates.csv` (file units: deg/h, m/s², m/s), estimates then 1σ.
#[derive(Debug, Clone, Copy)]
pub struct EstimatesOutput {
    /// Time [s].
    pub t_s: f64,
    /// The 8 estimates: gyro drift x,y,z [deg/h], accel bias x,y,z [m/s²], current E,N [m/s].
    pub values: [f64; 8],
    /// Their 1σ, same units.
    pub sigmas: [f64; 8],
}

/// Something that happened, for `events.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time [s].
    pub t_s: f64,
    /// Short machine-readable kind (`turn_start`, `mode_changed`, `gate_rejected`, ...).
    pub kind: &'static str,
    /// Human-readable detail (no commas).
    pub detail: String,
}

/// Where the navigator's outputs go.
pub trait NavSink {
    /// A decimated navigation row.
    fn nav(&mut self, out: &NavOutput) -> anyhow::Result<()>;
    /// A decimated estimates row.
    fn estimates(&mut self, out: &EstimatesOutput) -> anyhow::Result<()>;
    /// An event.
    fn event(&mut self, ev: &Event) -> anyhow::Result<()>;
}

/// Errors that stop a run.
#[derive(Debug, thiserror::Error)]
pub enum NavError {
    /// A configuration value the libraries rejected.
    #[error("configuration: {0}")]
    Config(String),
    /// The integrator refused an IMU sample.
    #[error("IMU sample at t = {t_s} s: {source}")]
    Imu {
        /// Time of the sample.
        t_s: f64,
        /// Why.
        source: StepError,
    },
    /// A sink failed to write.
    #[error("writing output: {0:#}")]
    Output(anyhow::Error),
}

/// Sum of the normalized innovations squared (NIS, with the prior covariance) of
/// one measurement kind, accepted and rejected updates alike, for consistency
/// checks: over many updates `sum / dof_sum` should be close to 1 (a kind's
/// updates need not all have the same dof: a GNSS velocity without v_U has 2).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NisSum {
    /// Σ NIS.
    pub sum: f64,
    /// Number of updates.
    pub count: u64,
    /// Degrees of freedom, summed over the updates.
    pub dof_sum: u64,
}

impl NisSum {
    /// Mean NIS, NaN without updates.
    #[must_use]
    pub fn mean(&self) -> f64 {
        if self.count == 0 { f64::NAN } else { self.sum / self.count as f64 }
    }

    /// Mean degrees of freedom of one update, NaN without updates (an integer
    /// unless a kind's updates differ, e.g. GNSS velocity with and without v_U).
    #[must_use]
    pub fn mean_dof(&self) -> f64 {
        if self.count == 0 { f64::NAN } else { self.dof_sum as f64 / self.count as f64 }
    }
}

/// Index of a measurement kind in [`RunCounters::nis`].
#[must_use]
pub fn kind_index(k: MeasurementKind) -> usize {
    match k {
        MeasurementKind::GnssPosition => 0,
        MeasurementKind::GnssVelocity => 1,
        MeasurementKind::LogOneComponent => 2,
        MeasurementKind::LogTwoComponent => 3,
        MeasurementKind::Height => 4,
    }
}

/// Counters a run reports at its end.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunCounters {
    /// NIS sums per measurement kind, indexed by [`kind_index`]
    /// (GNSS position, GNSS velocity, log one-component, log two-component, height).
    pub nis: [NisSum; 5],
    /// IMU samples integrated.
    pub imu_samples: u64,
    /// GNSS fixes received.
    pub gnss_fixes: u64,
    /// Log samples received.
    pub log_samples: u64,
    /// Filter epochs (predict + updates + feedback).
    pub filter_epochs: u64,
    /// Measurements rejected by the χ² gate.
    pub gate_rejections: u64,
    /// Turns detected.
    pub turns: u64,
    /// GNSS fixes the integrity monitor kept from the filter (docs/faults.md).
    pub gnss_integrity_rejections: u64,
    /// Times GNSS was declared untrusted.
    pub gnss_untrusted: u64,
    /// Times the log was isolated.
    pub log_isolations: u64,
}

/// Event kinds of a detected fault (docs/faults.md): none of them may appear in a
/// clean run (a log that stops, `log_lost`, is one; GNSS that stops is not: that
/// is the paper's own case at 0.3 h and is reported as a `mode_changed` with
/// reason `GnssLost`). Recoveries (`gnss_trusted`, `log_restored`,
/// `log_regained`) and mode changes (`aiding_changed`, `free_inertial`,
/// `mode_changed`) are not in this list.
pub const INTEGRITY_EVENT_KINDS: [&str; 5] =
    ["gnss_stale", "gnss_jump", "gnss_untrusted", "log_isolated", "log_lost"];

/// Name of a measurement kind in events and reports.
#[must_use]
pub fn kind_name(k: MeasurementKind) -> &'static str {
    match k {
        MeasurementKind::GnssPosition => "gnss_position",
        MeasurementKind::GnssVelocity => "gnss_velocity",
        MeasurementKind::LogOneComponent => "log_one_component",
        MeasurementKind::LogTwoComponent => "log_two_component",
        MeasurementKind::Height => "height",
    }
}
