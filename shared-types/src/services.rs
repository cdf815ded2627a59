//! The iceoryx2 service names, in one place.
//!
//! Each message type travels on one publish-subscribe service; each has a
//! companion event service on which the publisher notifies after sending, because
//! iceoryx2 publish-subscribe has no wake-up of its own (`docs/iceoryx2-notes.md`:
//! create the listener before the subscriber). The names carry the message
//! version, as do the payload type names (`sinsd.<Name>.v1`).

use crate::messages::{
    Advice, AlignmentState, Correction, Covariance, Estimates, FilterEpoch, GnssFix, Health, ImuSample,
    LogSpeed, ManeuverState, NavState,
};

/// [`ImuSample`] publish-subscribe service.
pub const IMU: &str = "sinsd/imu/v1";
/// [`GnssFix`] publish-subscribe service.
pub const GNSS: &str = "sinsd/gnss/v1";
/// [`LogSpeed`] publish-subscribe service.
pub const LOG: &str = "sinsd/log/v1";
/// [`NavState`] publish-subscribe service.
pub const NAV_STATE: &str = "sinsd/nav_state/v1";
/// [`FilterEpoch`] publish-subscribe service (integrator → estimator).
pub const FILTER_EPOCH: &str = "sinsd/filter_epoch/v1";
/// [`Correction`] publish-subscribe service.
pub const CORRECTION: &str = "sinsd/correction/v1";
/// [`Estimates`] publish-subscribe service.
pub const ESTIMATES: &str = "sinsd/estimates/v1";
/// [`ManeuverState`] publish-subscribe service.
pub const MANEUVER: &str = "sinsd/maneuver/v1";
/// [`Health`] publish-subscribe service (all daemons publish on it).
pub const HEALTH: &str = "sinsd/health/v1";
/// [`Covariance`] publish-subscribe service (estimator → supervisor's advisor).
pub const COVARIANCE: &str = "sinsd/covariance/v1";
/// Event service notified after each [`COVARIANCE`].
pub const COVARIANCE_EVENT: &str = "sinsd/covariance/v1/event";
/// [`AlignmentState`] publish-subscribe service (integrator → estimator, consumers).
pub const ALIGNMENT: &str = "sinsd/alignment/v1";
/// [`Advice`] publish-subscribe service (supervisor → displays, recorder).
pub const ADVICE: &str = "sinsd/advice/v1";

/// Event service notified after each [`IMU`] sample.
pub const IMU_EVENT: &str = "sinsd/imu/v1/event";
/// Event service notified after each [`GNSS`] fix.
pub const GNSS_EVENT: &str = "sinsd/gnss/v1/event";
/// Event service notified after each [`LOG`] sample.
pub const LOG_EVENT: &str = "sinsd/log/v1/event";
/// Event service notified after each [`NAV_STATE`].
pub const NAV_STATE_EVENT: &str = "sinsd/nav_state/v1/event";
/// Event service notified after each [`FILTER_EPOCH`].
pub const FILTER_EPOCH_EVENT: &str = "sinsd/filter_epoch/v1/event";
/// Event service notified after each [`CORRECTION`].
pub const CORRECTION_EVENT: &str = "sinsd/correction/v1/event";
/// Event service notified after each [`ESTIMATES`].
pub const ESTIMATES_EVENT: &str = "sinsd/estimates/v1/event";
/// Event service notified after each [`MANEUVER`] state.
pub const MANEUVER_EVENT: &str = "sinsd/maneuver/v1/event";
/// Event service notified after each [`HEALTH`] report.
pub const HEALTH_EVENT: &str = "sinsd/health/v1/event";
/// Event service notified after each [`ALIGNMENT`] state.
pub const ALIGNMENT_EVENT: &str = "sinsd/alignment/v1/event";
/// Event service notified after each [`ADVICE`].
pub const ADVICE_EVENT: &str = "sinsd/advice/v1/event";

/// One topic: its services and its payload's identity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topic {
    /// Publish-subscribe service name.
    pub service: &'static str,
    /// Companion event service name.
    pub event: &'static str,
    /// iceoryx2 payload type name (`sinsd.<Name>.v1`).
    pub type_name: &'static str,
    /// Payload size in bytes.
    pub size: usize,
    /// Payload `LAYOUT_HASH` (see [`crate::messages::layout`]); publishers can set
    /// it as a service attribute and subscribers compare it when opening.
    pub layout_hash: u64,
}

macro_rules! topic {
    ($service:ident, $event:ident, $t:ident) => {
        Topic {
            service: $service,
            event: $event,
            type_name: $t::TYPE_NAME,
            size: core::mem::size_of::<$t>(),
            layout_hash: $t::LAYOUT_HASH,
        }
    };
}

/// Every topic of the system (for `sinsctl status` and for tests).
pub const TOPICS: [Topic; 12] = [
    topic!(IMU, IMU_EVENT, ImuSample),
    topic!(GNSS, GNSS_EVENT, GnssFix),
    topic!(LOG, LOG_EVENT, LogSpeed),
    topic!(NAV_STATE, NAV_STATE_EVENT, NavState),
    topic!(FILTER_EPOCH, FILTER_EPOCH_EVENT, FilterEpoch),
    topic!(CORRECTION, CORRECTION_EVENT, Correction),
    topic!(ESTIMATES, ESTIMATES_EVENT, Estimates),
    topic!(MANEUVER, MANEUVER_EVENT, ManeuverState),
    topic!(HEALTH, HEALTH_EVENT, Health),
    topic!(ALIGNMENT, ALIGNMENT_EVENT, AlignmentState),
    topic!(COVARIANCE, COVARIANCE_EVENT, Covariance),
    topic!(ADVICE, ADVICE_EVENT, Advice),
];

/// Raw sensor data injected by `sinsctl replay` (a recording played into the
/// running system): the ingest daemons with `[source] kind = "inject"` read these
/// and publish, after their checks, on [`IMU`], [`GNSS`] and [`LOG`].
pub const INJECT_IMU: Topic =
    Topic { service: "sinsd/inject/imu/v1", event: "sinsd/inject/imu/v1/event", ..TOPICS[0] };
/// See [`INJECT_IMU`].
pub const INJECT_GNSS: Topic =
    Topic { service: "sinsd/inject/gnss/v1", event: "sinsd/inject/gnss/v1/event", ..TOPICS[1] };
/// See [`INJECT_IMU`].
pub const INJECT_LOG: Topic =
    Topic { service: "sinsd/inject/log/v1", event: "sinsd/inject/log/v1/event", ..TOPICS[2] };

/// Name of the service attribute that carries the payload's layout hash (as
/// 16 lower-case hex digits).
pub const LAYOUT_HASH_ATTRIBUTE: &str = "sinsd.layout_hash";

/// The value of the [`LAYOUT_HASH_ATTRIBUTE`] attribute for a layout hash: 16
/// lower-case hex digits, so that publisher and subscriber spell it alike.
#[must_use]
pub fn layout_hash_text(hash: u64) -> String {
    format!("{hash:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_versioned_and_paired() {
        let mut all: Vec<&str> = TOPICS.iter().flat_map(|t| [t.service, t.event]).collect();
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n, "duplicate service name");
        for t in TOPICS {
            assert!(t.service.starts_with("sinsd/") && t.service.ends_with("/v1"), "{}", t.service);
            assert_eq!(t.event, format!("{}/event", t.service));
            assert!(t.type_name.starts_with("sinsd.") && t.type_name.contains(".v"));
        }
        assert_eq!((INJECT_IMU.type_name, INJECT_GNSS.type_name), (ImuSample::TYPE_NAME, GnssFix::TYPE_NAME));
        assert_eq!(INJECT_LOG.layout_hash, LogSpeed::LAYOUT_HASH);
    }

    #[test]
    fn layout_hash_text_is_fixed_width_hex() {
        assert_eq!(layout_hash_text(0xab), "00000000000000ab");
        assert_eq!(layout_hash_text(u64::MAX), "ffffffffffffffff");
    }
}

/// Lockstep batch services (issue 19: a filter epoch's worth of samples per
/// message; `crate::messages::ImuBatch` and the others). Real time keeps the
/// per-sample services above.
pub mod batches {
    use super::Topic;
    use crate::messages::{ImuBatch, ManeuverStateBatch, NavStateBatch};

    /// [`ImuBatch`] publish-subscribe service (sinsd-imu → integrator).
    pub const IMU_BATCH: &str = "sinsd/imu_batch/v1";
    /// [`NavStateBatch`] publish-subscribe service (integrator → supervisor, recorder).
    pub const NAV_STATE_BATCH: &str = "sinsd/nav_state_batch/v1";
    /// [`ManeuverStateBatch`] publish-subscribe service (supervisor → estimator, recorder).
    pub const MANEUVER_BATCH: &str = "sinsd/maneuver_batch/v1";

    /// The lockstep batch topics.
    pub const BATCH_TOPICS: [Topic; 3] = [
        topic!(IMU_BATCH, IMU_BATCH_EVENT, ImuBatch),
        topic!(NAV_STATE_BATCH, NAV_STATE_BATCH_EVENT, NavStateBatch),
        topic!(MANEUVER_BATCH, MANEUVER_BATCH_EVENT, ManeuverStateBatch),
    ];
    /// Event service notified after each [`IMU_BATCH`].
    pub const IMU_BATCH_EVENT: &str = "sinsd/imu_batch/v1/event";
    /// Event service notified after each [`NAV_STATE_BATCH`].
    pub const NAV_STATE_BATCH_EVENT: &str = "sinsd/nav_state_batch/v1/event";
    /// Event service notified after each [`MANEUVER_BATCH`].
    pub const MANEUVER_BATCH_EVENT: &str = "sinsd/maneuver_batch/v1/event";

    /// IMU batches injected by a lockstep `sinsctl replay` (sinsd-imu reads them).
    pub const INJECT_IMU_BATCH: Topic = Topic {
        service: "sinsd/inject/imu_batch/v1",
        event: "sinsd/inject/imu_batch/v1/event",
        ..BATCH_TOPICS[0]
    };

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn batch_names_are_versioned_paired_and_new() {
            for t in BATCH_TOPICS.iter().chain([&INJECT_IMU_BATCH]) {
                assert!(t.service.starts_with("sinsd/") && t.service.ends_with("/v1"), "{}", t.service);
                assert_eq!(t.event, format!("{}/event", t.service));
                assert!(t.type_name.ends_with(".v1"));
                assert!(!super::super::TOPICS.iter().any(|o| o.service == t.service || o.event == t.event));
            }
        }
    }
}
