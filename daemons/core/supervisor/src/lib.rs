//! sinsd maneuver supervisor — a pure library (no IPC) with two parts:
//!
//! 1. the **turn detector** ([`TurnDetector`]): the heading rate K̇ of method.md eq. 1
//!    ([`heading_rate()`]) smoothed by the N-lag cascade of eq. 2 ([`LagCascade`],
//!    discretized exactly for any step), thresholded with hysteresis; it reports the
//!    turn flag, its direction, and the detection and estimated true start/end times;
//! 2. the **estimation schedule** ([`Schedule`]): from time, GNSS availability and the
//!    turn events, the mode (GNSS observation or log) and the [`Mask`] of sensor-error
//!    states the Kalman filter may correct ("freezing", method.md "Estimation schedule").
//!
//! Configuration: [`SupervisorConfig`] (TOML sections `[maneuver]`, `[schedule]`,
//! `[estimation]`). SI units inside (rad, rad/s, s); °/s only in config keys.

pub mod config;
pub mod detector;
pub mod detector_config;
pub mod erlang;
pub mod error;
pub mod heading_rate;
pub mod lag_cascade;
pub mod schedule;
pub mod schedule_config;
pub mod supervisor;

pub use config::SupervisorConfig;
pub use detector::{TurnDetector, TurnDirection, TurnEvent};
pub use detector_config::DetectorConfig;
pub use error::{ConfigError, InputError};
pub use heading_rate::heading_rate;
pub use lag_cascade::{LagCascade, gain_at};
pub use schedule::{GnssStatus, Mask, Mode, ModeChangeReason, Plan, Schedule, ScheduleEvent};
pub use schedule_config::{EstimationConfig, Policy, ScheduleConfig};
pub use supervisor::Supervisor;
