//! `Advice`: the maneuver advisor's recommendation (docs/advisor.md).

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::header::{Header, TIME_NONE_NS};
use super::layout::message_layout;

/// Which turn, when, buys how much accuracy: the best of the advisor's candidate
/// maneuvers (no turn, ±30/60/90/135/180° at the configured rate, now or after a
/// delay), predicted from the filter's covariance by the covariance-only predictor
/// (`daemons/core/advisor`), with the straight course as the baseline.
///
/// Published by the supervisor daemon at a low rate (default once a minute of
/// sensor time). `header.sensor_time_ns` is the decision time: the filter
/// covariance the prediction started from. The σ are predicted 1σ; "at the horizon"
/// means `horizon_ns` after the decision.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.Advice.v1"))]
#[repr(C)]
pub struct Advice {
    /// Common header; `sensor_time_ns` is the decision time.
    pub header: Header,
    /// Heading change of the best candidate, positive to starboard (clockwise);
    /// 0 = keep the course. `[rad]` `[@invalid NaN = no advice]`
    pub best_angle: f64,
    /// Full turn rate of the best candidate. `[rad/s]` `[@invalid NaN]`
    pub best_rate: f64,
    /// RMS over the horizon of the predicted heading σ after the best candidate.
    /// `[rad]` `[@invalid NaN]`
    pub heading_sigma_rms_best: f64,
    /// The same on the straight course (the baseline). `[rad]` `[@invalid NaN]`
    pub heading_sigma_rms_straight: f64,
    /// Predicted heading σ at the decision time (the filter's). `[rad]` `[@invalid NaN]`
    pub heading_sigma_now: f64,
    /// Predicted σ of the gyro drifts x, y at the horizon after the best candidate.
    /// `[rad/s]` `[@frame IMU x, y]` `[@invalid NaN]`
    pub drift_sigma_best: [f64; 2],
    /// The same on the straight course. `[rad/s]` `[@frame IMU x, y]` `[@invalid NaN]`
    pub drift_sigma_straight: [f64; 2],
    /// Predicted σ of the accelerometer biases x, y at the horizon after the best
    /// candidate. `[m/s²]` `[@frame IMU x, y]` `[@invalid NaN]`
    pub bias_sigma_best: [f64; 2],
    /// The same on the straight course. `[m/s²]` `[@frame IMU x, y]` `[@invalid NaN]`
    pub bias_sigma_straight: [f64; 2],
    /// Delay from the decision to the start of the best turn. `[ns]` `[@invalid TIME_NONE_NS]`
    pub best_delay_ns: i64,
    /// Prediction and scoring horizon. `[ns]` `[@invalid TIME_NONE_NS]`
    pub horizon_ns: i64,
    /// Estimated end of the last completed turn (the last useful turn). `[ns]`
    /// `[@clock sensor]` `[@invalid TIME_NONE_NS = no turn yet]`
    pub last_turn_end_ns: i64,
    /// End of the open estimation window. `[ns]` `[@clock sensor]`
    /// `[@invalid TIME_NONE_NS = window closed, or open with the turn still going on]`
    pub window_end_ns: i64,
    /// Wall-clock time the prediction of all candidates took. `[ns]` `[@invalid 0]`
    pub compute_ns: u64,
    /// Number of candidates predicted. `[count]` `[@invalid 0 = no advice]`
    pub candidates: u32,
    /// Explicit padding, always zero.
    pub _pad: [u8; 4],
}

message_layout!(Advice, size = 184, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    best_angle: f64 = "f64" @ 32,
    best_rate: f64 = "f64" @ 40,
    heading_sigma_rms_best: f64 = "f64" @ 48,
    heading_sigma_rms_straight: f64 = "f64" @ 56,
    heading_sigma_now: f64 = "f64" @ 64,
    drift_sigma_best: [f64; 2] = "f64[2]" @ 72,
    drift_sigma_straight: [f64; 2] = "f64[2]" @ 88,
    bias_sigma_best: [f64; 2] = "f64[2]" @ 104,
    bias_sigma_straight: [f64; 2] = "f64[2]" @ 120,
    best_delay_ns: i64 = "i64" @ 136,
    horizon_ns: i64 = "i64" @ 144,
    last_turn_end_ns: i64 = "i64" @ 152,
    window_end_ns: i64 = "i64" @ 160,
    compute_ns: u64 = "u64" @ 168,
    candidates: u32 = "u32" @ 176,
    _pad: [u8; 4] = "u8[4]" @ 180,
});

impl Advice {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.Advice.v1";

    /// `header.flags`: the maneuver estimation window is open (drifts and biases
    /// are being estimated now).
    pub const WINDOW_OPEN: u32 = 1 << 0;
    /// `header.flags`: the prediction assumed GNSS over the horizon (observation
    /// mode); clear: the log.
    pub const GNSS_MODE: u32 = 1 << 1;
    /// `header.flags`: a turn is in progress; no candidate was predicted.
    pub const TURNING: u32 = 1 << 2;

    /// Whether the window is open.
    #[must_use]
    pub const fn window_open(&self) -> bool {
        self.header.has(Self::WINDOW_OPEN)
    }
}

impl Default for Advice {
    /// No advice.
    fn default() -> Self {
        Self {
            header: Header::default(),
            best_angle: f64::NAN,
            best_rate: f64::NAN,
            heading_sigma_rms_best: f64::NAN,
            heading_sigma_rms_straight: f64::NAN,
            heading_sigma_now: f64::NAN,
            drift_sigma_best: [f64::NAN; 2],
            drift_sigma_straight: [f64::NAN; 2],
            bias_sigma_best: [f64::NAN; 2],
            bias_sigma_straight: [f64::NAN; 2],
            best_delay_ns: TIME_NONE_NS,
            horizon_ns: TIME_NONE_NS,
            last_turn_end_ns: TIME_NONE_NS,
            window_end_ns: TIME_NONE_NS,
            compute_ns: 0,
            candidates: 0,
            _pad: [0; 4],
        }
    }
}
