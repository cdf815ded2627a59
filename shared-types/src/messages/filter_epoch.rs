//! `FilterEpoch`: the integrator's request for one Kalman filter epoch.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::gnss_fix::GnssFix;
use super::header::Header;
use super::layout::message_layout;
use super::log_speed::LogSpeed;

/// Everything the estimator needs for one filter epoch at the IMU sample
/// `nav_sequence` (method.md, "Kalman filter"): the navigation solution it
/// linearises about, the interval means of the error model's couplings since the
/// previous epoch, the sensor compensation in force, and the measurements of the
/// epoch — at most one GNSS fix and one log sample, each with a time at or before
/// the sample's (a measurement is used at the first IMU sample at or after its time).
///
/// The integrator is the one place where measurements meet the IMU time line: it
/// pairs each GNSS fix and log sample with its IMU sample and sends them here, so
/// the estimator never has to re-derive that pairing from arrival order (which
/// differs between a real-time run and a replay). An epoch with neither
/// measurement is a gap epoch: the covariance propagates and the height reference
/// keeps the vertical channel bounded.
///
/// Matrices are row-major. `header.sequence` numbers the epochs; the estimator's
/// [`super::Correction`] repeats `nav_sequence`. `header.flags`: [`FilterEpoch::HAS_GNSS`],
/// [`FilterEpoch::HAS_LOG`], [`FilterEpoch::GAP_RESET`] (with `gap_sigma` and
/// `header.reset_counter` = the integrator's), and [`Header::END_OF_STREAM`] after the last IMU sample
/// of a replay (no epoch; the estimator flushes and says so downstream).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.FilterEpoch.v2"))]
#[repr(C)]
pub struct FilterEpoch {
    /// Common header; `sensor_time_ns` is the epoch time.
    pub header: Header,
    /// `header.sequence` of the `NavState` of the epoch's IMU sample. `[count]`
    pub nav_sequence: u64,
    /// Corrections the integrator had applied when it took this snapshot (it
    /// counts every `Correction` it received). In real time an epoch can be
    /// requested before the previous epoch's correction arrived: the estimator then
    /// applies its own outstanding corrections to this snapshot first, so that an
    /// error is never removed twice. `[count]`
    pub corrections_applied: u64,
    /// Epoch time, exactly as the integrator holds it (the sample time). `[s]`
    /// `[@clock sensor]`
    pub t_s: f64,
    /// Time since the previous epoch (or since the first IMU sample): the filter's
    /// propagation interval. `[s]`
    pub dt_s: f64,
    /// Latitude at the epoch. `[rad]` `[@frame WGS-84]`
    pub lat: f64,
    /// Longitude at the epoch. `[rad]` `[@frame WGS-84]`
    pub lon: f64,
    /// Height at the epoch. `[m]` `[@frame WGS-84]`
    pub h: f64,
    /// Velocity at the epoch. `[m/s]` `[@frame ENU]`
    pub v_n: [f64; 3],
    /// Time-weighted mean of `C_b^n` since the previous epoch (not orthonormal; the
    /// error model's drift and bias couplings). `[1]` `[@frame IMU b → ENU n]`
    pub c_b_n_mean: [f64; 9],
    /// Mean specific force since the previous epoch. `[m/s²]` `[@frame ENU]`
    pub f_n_mean: [f64; 3],
    /// Mean angular rate since the previous epoch. `[rad/s]` `[@frame IMU b]`
    pub w_ib_b_mean: [f64; 3],
    /// `C_b^n` at the epoch (the measurement models). `[1]` `[@frame IMU b → ENU n]`
    pub c_b_n: [f64; 9],
    /// Specific force at the epoch. `[m/s²]` `[@frame ENU]`
    pub f_n: [f64; 3],
    /// Gyro drift compensation in force (total). `[rad/s]` `[@frame IMU b]`
    pub gyro_drift_b: [f64; 3],
    /// Accelerometer bias compensation in force (total). `[m/s²]` `[@frame IMU b]`
    pub accel_bias_b: [f64; 3],
    /// The epoch's GNSS fix. `[@invalid meaningless unless HAS_GNSS]`
    pub gnss: GnssFix,
    /// The epoch's log sample. `[@invalid meaningless unless HAS_LOG]`
    pub log: LogSpeed,
    /// After an IMU gap the integrator recovered (docs/faults-imu.md, "Gap
    /// recovery"): the 1σ of what the gap changed, in the error state's order
    /// φ_E, φ_N, φ_U, δv_E, δv_N, δv_U, δr_E, δr_N, δr_U. φ_E and φ_N are the
    /// re-level's 1σ and replace the filter's level block (the re-level's error
    /// does not depend on the one before); the other seven are added to the
    /// filter's variances (errors the gap added, independent of the ones before).
    /// `[rad, m/s, m]` `[@frame ENU]` `[@invalid meaningless unless GAP_RESET]`
    pub gap_sigma: [f64; 9],
}

message_layout!(FilterEpoch, size = 632, align = 8, chain = [Header, GnssFix, LogSpeed], {
    header: Header = "Header" @ 0,
    nav_sequence: u64 = "u64" @ 32,
    corrections_applied: u64 = "u64" @ 40,
    t_s: f64 = "f64" @ 48,
    dt_s: f64 = "f64" @ 56,
    lat: f64 = "f64" @ 64,
    lon: f64 = "f64" @ 72,
    h: f64 = "f64" @ 80,
    v_n: [f64; 3] = "f64[3]" @ 88,
    c_b_n_mean: [f64; 9] = "f64[9]" @ 112,
    f_n_mean: [f64; 3] = "f64[3]" @ 184,
    w_ib_b_mean: [f64; 3] = "f64[3]" @ 208,
    c_b_n: [f64; 9] = "f64[9]" @ 232,
    f_n: [f64; 3] = "f64[3]" @ 304,
    gyro_drift_b: [f64; 3] = "f64[3]" @ 328,
    accel_bias_b: [f64; 3] = "f64[3]" @ 352,
    gnss: GnssFix = "GnssFix" @ 376,
    log: LogSpeed = "LogSpeed" @ 512,
    gap_sigma: [f64; 9] = "f64[9]" @ 560,
});

#[cfg(test)]
impl super::layout::TypeCode for GnssFix {
    fn type_code() -> String {
        "GnssFix".to_string()
    }
}

#[cfg(test)]
impl super::layout::TypeCode for LogSpeed {
    fn type_code() -> String {
        "LogSpeed".to_string()
    }
}

impl FilterEpoch {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.FilterEpoch.v2";

    /// `header.flags`: `gnss` holds the epoch's GNSS fix.
    pub const HAS_GNSS: u32 = 1 << 0;
    /// `header.flags`: `log` holds the epoch's log sample.
    pub const HAS_LOG: u32 = 1 << 1;
    /// `header.flags`: the integrator carried its solution across an IMU gap
    /// (re-levelled, heading extrapolated): reset the filter by `gap_sigma`.
    pub const GAP_RESET: u32 = 1 << 2;

    /// The gap reset of the epoch, if any (`gap_sigma`).
    #[must_use]
    pub fn gap_reset(&self) -> Option<&[f64; 9]> {
        self.header.has(Self::GAP_RESET).then_some(&self.gap_sigma)
    }

    /// The GNSS fix of the epoch, if any.
    #[must_use]
    pub fn gnss(&self) -> Option<&GnssFix> {
        self.header.has(Self::HAS_GNSS).then_some(&self.gnss)
    }

    /// The log sample of the epoch, if any.
    #[must_use]
    pub fn log(&self) -> Option<&LogSpeed> {
        self.header.has(Self::HAS_LOG).then_some(&self.log)
    }
}

impl Default for FilterEpoch {
    /// No measurements, every number NaN.
    fn default() -> Self {
        Self {
            header: Header::default(),
            nav_sequence: 0,
            corrections_applied: 0,
            t_s: f64::NAN,
            dt_s: f64::NAN,
            lat: f64::NAN,
            lon: f64::NAN,
            h: f64::NAN,
            v_n: [f64::NAN; 3],
            c_b_n_mean: [f64::NAN; 9],
            f_n_mean: [f64::NAN; 3],
            w_ib_b_mean: [f64::NAN; 3],
            c_b_n: [f64::NAN; 9],
            f_n: [f64::NAN; 3],
            gyro_drift_b: [f64::NAN; 3],
            accel_bias_b: [f64::NAN; 3],
            gnss: GnssFix::default(),
            log: LogSpeed::default(),
            gap_sigma: [f64::NAN; 9],
        }
    }
}
