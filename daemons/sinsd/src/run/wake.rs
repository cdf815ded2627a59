//! Who wakes whom, and how often (docs/daemons.md, "Wake-ups"): the rates of the
//! real-time daemons off the 100 Hz path, in one place.
//!
//! A wake-up costs 30–70 µs of CPU on the target VM against ≈ 1 µs of navigation
//! work per sample (docs/benchmarks.md), so only the attitude path (sinsd-imu →
//! sinsd-integrator → consumers) wakes per IMU sample. The turn detector reads
//! the queued `NavState`s in batches: the integrator notifies the batch event
//! service `sinsd/nav_state/v1/event/epoch` at every filter epoch (so the
//! maneuver state of the epoch's own sample reaches the estimator one hop after
//! the epoch, as in `sinsctl run`) and once per [`NAV_BATCH_EVERY`] samples
//! otherwise (the detector's input never waits longer than that, and the
//! 256-sample queue has 4× that slack). The estimator is woken by its filter
//! epochs and by the supervisor's once-per-batch notification; in real time it
//! holds an epoch until the maneuver state of the epoch's sample has come, for at
//! most [`MANEUVER_HOLD`] (a dead or late supervisor does not stop the filter).

use std::time::Duration;

/// Suffix of the `NavState` batch event service the supervisor listens on
/// (`sinsd/nav_state/v1/event/epoch`).
pub const NAV_BATCH_EVENT: &str = "epoch";

/// Real time: `NavState`s per notification of the batch event service between
/// filter epochs (0.5 s at 100 Hz): with the epochs' own notifications the
/// supervisor wakes ≈ 3 times a second at 100 Hz. Its 15 s lags and five-lag
/// cascade (method.md eq. 1, 2) do not notice half a second; a batch of 50 uses a
/// fifth of the real-time queue (256 samples), so even a 30× replay leaves the
/// supervisor 70 ms to wake before a sample could be overwritten.
pub const NAV_BATCH_EVERY: u32 = 50;

/// Real time: longest wall time the estimator holds an epoch for the maneuver
/// state of its own sample (normally it comes one hop, ≈ 0.1 ms, after the epoch;
/// checked at the next wake-up, the 250 ms tick at the latest). Then the epoch
/// runs with the maneuver states that have arrived, as before this rule.
pub const MANEUVER_HOLD: Duration = Duration::from_millis(50);
