//! Who wakes whom, and how often (docs/daemons.md, "Two timing modes"): the rates
//! of the real-time daemons off the 100 Hz path, in one place.
//!
//! A wake-up costs 30–70 µs of CPU on the target VM against ≈ 1 µs of navigation
//! work per sample (docs/benchmarks.md), so only the attitude path (sinsd-imu →
//! sinsd-integrator → consumers) wakes per IMU sample. The turn detector reads
//! the queued `NavState`s in batches: the integrator notifies the batch event
//! service `sinsd/nav_state/v1/event/detector` once per [`NAV_BATCH_EVERY`]
//! samples. The estimator is woken by its filter epochs only: it reads the
//! `ManeuverState`s that have arrived at each epoch and at each tick, through a
//! subscriber whose listener is on an event service nobody notifies
//! ([`READ_AT_EPOCH`]), so the supervisor's notifications reach the consumers that
//! want them (sinsd-web) and not the estimator.

/// Suffix of the `NavState` batch event service the supervisor listens on
/// (`sinsd/nav_state/v1/event/detector`).
pub const NAV_BATCH_EVENT: &str = "detector";

/// Real time: `NavState`s per notification of the batch event service (0.2 s at
/// 100 Hz: the supervisor wakes 5 times a second). Its 15 s lags and five-lag
/// cascade (method.md eq. 1, 2) do not notice 0.2 s, and the maneuver states the
/// estimator uses at an epoch are at most that old (they were 0.1 s with batches
/// of 10, docs/decisions.md "Wake-up rates"). A batch of 20 is a thirteenth of the
/// real-time queue (256 samples), so even a 30× replay leaves the supervisor
/// 78 ms to wake before a sample could be overwritten.
pub const NAV_BATCH_EVERY: u32 = 20;

/// Suffix of the `ManeuverState` event service the real-time estimator's
/// subscriber listens on: none of its publishers notifies it, so the estimator
/// is never woken by maneuver states (it reads them at each epoch and tick).
pub const READ_AT_EPOCH: &str = "read-at-epoch";
