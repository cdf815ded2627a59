//! The fixed-layout messages the sinsd daemons exchange over iceoryx2 shared
//! memory (service names in [`crate::services`]).
//!
//! | message | size (bytes) | publisher → consumers | rate | content |
//! |---|---|---|---|---|
//! | [`Header`] | 32 | (first field of every message) | | publish time, sensor time, sequence, reset counter, flags |
//! | [`ImuSample`] | 88 | IMU source → integrator | 100 Hz | angle / velocity increments over `(t_prev, t]`, IMU axes |
//! | [`GnssFix`] | 136 | GNSS source → estimator | 1 Hz | lat, lon, h, v ENU, 1σ, fix quality, satellites |
//! | [`LogSpeed`] | 48 | log source → estimator | 1 Hz | speed through water, ship axes (long., trans.) |
//! | [`NavState`] | 264 | integrator → supervisor, consumers, recorder | 100 Hz | position, velocity, `q_b_n`, heading/pitch/roll and their rates, 1σ, mode, aiding |
//! | [`FilterEpoch`] | 632 | integrator → estimator | 1 Hz | nav solution and interval means at a filter epoch, the epoch's GNSS fix and log sample |
//! | [`Correction`] | 216 | estimator → integrator | 1 Hz | φ, δv, δlat, δlon, δh, total drift and bias, 1σ, aiding |
//! | [`Estimates`] | 328 | estimator → monitors, recorder | 1 Hz | 17 states (method.md eq. 5) and 1σ, mode, gate counters |
//! | [`ManeuverState`] | 96 | supervisor → estimator, recorder | 100 Hz | turn flag, smoothed K̇, sideslip rate, turn events and times |
//! | [`AlignmentState`] | 2496 | integrator → estimator, consumers | ≤ 1 Hz while aligning | alignment phase, attitude σ; once aligned the start state, drift/bias and covariance |
//! | [`Advice`] | 184 | supervisor → bridge displays, `sinsctl`, recorder | 1/min | best candidate turn, predicted σ reductions, last turn, window |
//! | [`Covariance`] | 2360 | estimator → supervisor (advisor) | 1 per minute of sensor time | the filter's 17×17 covariance, window, aiding |
//! | [`Health`] | 184 | every daemon → supervisor, `sinsctl status` | 1 Hz | name, rates, drops, gate rejections, last error, uptime |
//!
//! # Rules common to all messages
//!
//! * `#[repr(C)]`, `Copy`, fields sorted by decreasing alignment with explicit
//!   `_pad` bytes (always zero), no pointers; each file checks its size, alignment,
//!   offsets and the absence of implicit padding at compile time
//!   ([`layout`]). With the `ipc` feature each derives iceoryx2's `ZeroCopySend`
//!   with the type name `sinsd.<Name>.v1` (its `TYPE_NAME`).
//! * Units are SI, angles in radians, times in integer nanoseconds; the frames are
//!   those of [`crate::conventions`] (ENU navigation frame n, ship axes o, IMU
//!   axes b). Every field's doc states `[unit] [@frame ..] [@invalid ..]`.
//! * A float with no value is NaN; an integer time with no value is
//!   [`TIME_NONE_NS`]. Bits in `header.flags` state conditions (a set bit means
//!   the named condition holds) and are defined per message as associated
//!   constants; readers ignore unknown bits.
//! * Enumerations are stored as raw `u8` and read through accessors returning
//!   `Result<_, InvalidEnum>`: a `#[repr(u8)]` enum read from shared memory with
//!   an unknown value would be undefined behaviour.
//! * Changing a layout means a new type name (`.v2`) and a new `LAYOUT_HASH`.

mod advice;
mod aiding_mode;
mod alignment_state;
mod correction;
mod covariance;
mod estimates;
mod filter_epoch;
mod gnss_fix;
mod header;
mod health;
mod imu_sample;
pub mod layout;
mod log_speed;
mod maneuver_state;
mod nav_state;
mod raw_enum;
mod text;

pub use advice::Advice;
pub use aiding_mode::AidingMode;
pub use alignment_state::{AlignmentPhase, AlignmentState};
pub use correction::Correction;
pub use covariance::Covariance;
pub use estimates::{Estimates, N_STATES};
pub use filter_epoch::FilterEpoch;
pub use gnss_fix::{FixQuality, GnssFix};
pub use header::{Header, TIME_NONE_NS};
pub use health::{DAEMON_NAME_LEN, ERROR_TEXT_LEN, Health};
pub use imu_sample::ImuSample;
pub use log_speed::LogSpeed;
pub use maneuver_state::{ManeuverState, TurnEventKind, TurnSense};
pub use nav_state::{NavMode, NavState};
pub use raw_enum::InvalidEnum;
pub use text::{TextNotUtf8, TextTooLong};

#[cfg(all(test, feature = "ipc"))]
mod ipc_tests;
#[cfg(test)]
mod tests;

// Lockstep batches of the 100 Hz streams (issue 19).
mod batches;
pub use batches::{BATCH_CAPACITY, ImuBatch, ManeuverStateBatch, NavStateBatch};
