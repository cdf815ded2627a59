//! The [`Message`] trait: what a port needs to know about a `shared_types` message.

use core::fmt::Debug;

use iceoryx2::prelude::ZeroCopySend;
use shared_types::messages::{
    Advice, AlignmentState, Correction, Covariance, Estimates, FilterEpoch, GnssFix, Header, Health,
    ImuSample, LogSpeed, ManeuverState, NavState,
};
use shared_types::services::{self, Topic};

/// A fixed-layout message with its services, type name and layout hash.
///
/// Implemented for every message of `shared_types::messages`; the identity comes
/// from the message itself (`TYPE_NAME`, `LAYOUT_HASH`) and from `shared_types::services`,
/// so no service name is typed twice.
pub trait Message: ZeroCopySend + Copy + Debug + 'static {
    /// The topic: publish-subscribe and event service names, type name, size, layout hash.
    const TOPIC: Topic;

    /// Real time: the history a late-joining subscriber receives, at least (the
    /// port's [`crate::PortConfig::history`] otherwise). The IMU stream keeps
    /// [`IMU_HISTORY`] samples so that a restarted integrator catches up from its
    /// saved state without losing a sample (docs/daemons.md, "Restart").
    const REALTIME_HISTORY: usize = 1;

    /// The common header.
    fn header(&self) -> &Header;
    /// The common header, for the publisher to stamp sequence and publish time.
    fn header_mut(&mut self) -> &mut Header;
}

/// Samples of IMU history in real time: 20.48 s at 100 Hz, 10.24 s at 200 Hz —
/// a restart of the integrator after `RestartSec=1` plus its start-up (≈ 0.1 s
/// release, ≈ 1 s debug on a loaded machine) plus up to one save interval (1 s of
/// sensor time) of samples to replay, with a margin of ≈ 5× at 200 Hz. Costs
/// 2048 × 88 B = 180 KB per subscriber of the IMU topic.
pub const IMU_HISTORY: usize = 2048;

macro_rules! message {
    ($t:ident, $service:ident, $event:ident) => {
        message!($t, $service, $event, 1);
    };
    ($t:ident, $service:ident, $event:ident, $history:expr) => {
        impl Message for $t {
            const REALTIME_HISTORY: usize = $history;
            const TOPIC: Topic = Topic {
                service: services::$service,
                event: services::$event,
                type_name: $t::TYPE_NAME,
                size: core::mem::size_of::<$t>(),
                layout_hash: $t::LAYOUT_HASH,
            };
            fn header(&self) -> &Header {
                &self.header
            }
            fn header_mut(&mut self) -> &mut Header {
                &mut self.header
            }
        }
    };
}

message!(ImuSample, IMU, IMU_EVENT, IMU_HISTORY);
message!(GnssFix, GNSS, GNSS_EVENT);
message!(LogSpeed, LOG, LOG_EVENT);
message!(NavState, NAV_STATE, NAV_STATE_EVENT);
message!(FilterEpoch, FILTER_EPOCH, FILTER_EPOCH_EVENT);
message!(Correction, CORRECTION, CORRECTION_EVENT);
message!(Estimates, ESTIMATES, ESTIMATES_EVENT);
message!(ManeuverState, MANEUVER, MANEUVER_EVENT);
message!(Health, HEALTH, HEALTH_EVENT);
message!(AlignmentState, ALIGNMENT, ALIGNMENT_EVENT);
message!(Covariance, COVARIANCE, COVARIANCE_EVENT);
message!(Advice, ADVICE, ADVICE_EVENT);

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `Message` impl agrees with the system's topic table `services::TOPICS`
    /// (the independent listing in shared-types), and every topic has an impl.
    #[test]
    fn impls_match_the_topic_table() {
        let impls = [
            ImuSample::TOPIC,
            GnssFix::TOPIC,
            LogSpeed::TOPIC,
            NavState::TOPIC,
            FilterEpoch::TOPIC,
            Correction::TOPIC,
            Estimates::TOPIC,
            ManeuverState::TOPIC,
            Health::TOPIC,
            AlignmentState::TOPIC,
            Covariance::TOPIC,
            Advice::TOPIC,
        ];
        assert_eq!(impls.len(), services::TOPICS.len());
        for t in impls {
            assert!(services::TOPICS.contains(&t), "{t:?}");
        }
    }
}

/// The lockstep batch messages (issue 19; `crate::batch`).
mod batch_messages {
    use shared_types::messages::{Header, ImuBatch, ManeuverStateBatch, NavStateBatch};
    use shared_types::services::Topic;
    use shared_types::services::batches::BATCH_TOPICS;

    use super::Message;

    macro_rules! batch_message {
        ($t:ident, $i:literal) => {
            impl Message for $t {
                const TOPIC: Topic = BATCH_TOPICS[$i];
                fn header(&self) -> &Header {
                    &self.header
                }
                fn header_mut(&mut self) -> &mut Header {
                    &mut self.header
                }
            }
        };
    }

    batch_message!(ImuBatch, 0);
    batch_message!(NavStateBatch, 1);
    batch_message!(ManeuverStateBatch, 2);

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn batch_topics_describe_their_payloads() {
            for (t, name, size, hash) in [
                (ImuBatch::TOPIC, ImuBatch::TYPE_NAME, size_of::<ImuBatch>(), ImuBatch::LAYOUT_HASH),
                (
                    NavStateBatch::TOPIC,
                    NavStateBatch::TYPE_NAME,
                    size_of::<NavStateBatch>(),
                    NavStateBatch::LAYOUT_HASH,
                ),
                (
                    ManeuverStateBatch::TOPIC,
                    ManeuverStateBatch::TYPE_NAME,
                    size_of::<ManeuverStateBatch>(),
                    ManeuverStateBatch::LAYOUT_HASH,
                ),
            ] {
                assert_eq!((t.type_name, t.size, t.layout_hash), (name, size, hash));
            }
        }
    }
}
