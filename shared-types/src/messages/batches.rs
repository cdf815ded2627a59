//! Lockstep batches: up to [`BATCH_CAPACITY`] messages of the 100 Hz streams in
//! one iceoryx2 sample (`ImuBatch`, `NavStateBatch`, `ManeuverStateBatch`).
//!
//! A lockstep replay (docs/daemons.md, "Two timing modes") hands a filter epoch's
//! worth of samples from process to process in one message instead of one
//! message per sample: every per-message cost of the shared-memory path (loan,
//! copy, delivery to each subscriber's queue, the receiver's poll and release,
//! the drop bookkeeping) is paid once per batch. The integrator ends a
//! `NavStateBatch` at each filter epoch, so the supervisor and the estimator see
//! the epoch's own sample at once. Real time keeps one message per sample (each
//! attitude consumer is woken by its own sample).
//!
//! The items keep their own headers (sequence, sensor time, flags) exactly as a
//! per-sample message would carry them; the batch's `header` is stamped by the
//! publisher (its own sequence, so a lost batch counts as drops) and carries
//! `Header::END_OF_STREAM` for the end marker (then `count = 0`). Only the first
//! `count` items are meaningful; the others are the item's default (NaN).

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::header::Header;
use super::imu_sample::ImuSample;
use super::layout::message_layout;
use super::maneuver_state::ManeuverState;
use super::nav_state::NavState;

/// Items per batch: 1.28 s at 100 Hz, more than one filter epoch of the paper
/// case (≈ 0.8 s between epochs with GNSS and log at 1 Hz); a longer interval
/// (no aiding, 200 Hz) is cut into full batches.
pub const BATCH_CAPACITY: usize = 128;

macro_rules! batch {
    ($(#[$doc:meta])* $name:ident, $item:ident, $items:ident, $type_name:literal,
     size = $size:literal, items_code = $code:literal, count_at = $count_at:literal, pad_at = $pad_at:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name($type_name))]
        #[repr(C)]
        pub struct $name {
            /// Common header of the batch (the publisher's sequence; `END_OF_STREAM`
            /// on the end marker).
            pub header: Header,
            /// The items; the first `count` are valid, in order.
            pub $items: [$item; BATCH_CAPACITY],
            /// Valid items (0 ..= `BATCH_CAPACITY`). `[1]`
            pub count: u32,
            /// Always zero.
            pub _pad: [u8; 4],
        }

        message_layout!($name, size = $size, align = 8, chain = [Header, $item], {
            header: Header = "Header" @ 0,
            $items: [$item; BATCH_CAPACITY] = $code @ 32,
            count: u32 = "u32" @ $count_at,
            _pad: [u8; 4] = "u8[4]" @ $pad_at,
        });

        impl $name {
            /// iceoryx2 type name of this payload.
            pub const TYPE_NAME: &'static str = $type_name;

            /// The valid items, in order (at most [`BATCH_CAPACITY`], whatever
            /// `count` says).
            #[must_use]
            pub fn items(&self) -> &[$item] {
                &self.$items[..(self.count as usize).min(BATCH_CAPACITY)]
            }

            /// Append `item`; `false` (and nothing changed) if the batch is full.
            pub fn push(&mut self, item: $item) -> bool {
                let n = self.count as usize;
                if n >= BATCH_CAPACITY {
                    return false;
                }
                self.$items[n] = item;
                self.count += 1;
                true
            }

            /// Valid items.
            #[must_use]
            pub fn len(&self) -> usize {
                self.items().len()
            }

            /// No valid item.
            #[must_use]
            pub fn is_empty(&self) -> bool {
                self.count == 0
            }

            /// Room for no more item.
            #[must_use]
            pub fn is_full(&self) -> bool {
                self.count as usize >= BATCH_CAPACITY
            }
        }

        impl Default for $name {
            /// Empty: no item, default (NaN) items.
            fn default() -> Self {
                Self {
                    header: Header::default(),
                    $items: [$item::default(); BATCH_CAPACITY],
                    count: 0,
                    _pad: [0; 4],
                }
            }
        }

        #[cfg(test)]
        impl super::layout::TypeCode for $item {
            fn type_code() -> String {
                stringify!($item).to_string()
            }
        }
    };
}

batch!(
    /// Up to [`BATCH_CAPACITY`] IMU samples (lockstep: `sinsctl replay` → sinsd-imu
    /// → integrator).
    ImuBatch, ImuSample, samples, "sinsd.ImuBatch.v1",
    size = 11304, items_code = "ImuSample[128]", count_at = 11296, pad_at = 11300
);

batch!(
    /// Up to [`BATCH_CAPACITY`] navigation states, ended at each filter epoch
    /// (lockstep: integrator → supervisor, recorder).
    NavStateBatch, NavState, states, "sinsd.NavStateBatch.v1",
    size = 33832, items_code = "NavState[128]", count_at = 33824, pad_at = 33828
);

batch!(
    /// Up to [`BATCH_CAPACITY`] maneuver states, one batch per `NavStateBatch`
    /// (lockstep: supervisor → estimator, recorder).
    ManeuverStateBatch, ManeuverState, states, "sinsd.ManeuverStateBatch.v1",
    size = 12328, items_code = "ManeuverState[128]", count_at = 12320, pad_at = 12324
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_written_type_codes_match_the_real_types() {
        for (field, written, real) in
            [ImuBatch::type_codes(), NavStateBatch::type_codes(), ManeuverStateBatch::type_codes()].concat()
        {
            assert_eq!(written, real, "{field}");
        }
    }

    #[test]
    fn hashes_are_distinct_and_follow_the_item_layout() {
        let hashes = [ImuBatch::LAYOUT_HASH, NavStateBatch::LAYOUT_HASH, ManeuverStateBatch::LAYOUT_HASH];
        assert_ne!(hashes[0], hashes[1]);
        assert_ne!(hashes[1], hashes[2]);
        assert_ne!(hashes[0], hashes[2]);
        // The item's layout enters the hash (a new NavState layout is a new batch).
        let mut h = super::super::layout::FNV_OFFSET_BASIS;
        for s in [Header::LAYOUT, NavState::LAYOUT, NavStateBatch::LAYOUT] {
            h = super::super::layout::fnv1a_64_continue(h, s.as_bytes());
        }
        assert_eq!(NavStateBatch::LAYOUT_HASH, h);
    }

    #[test]
    fn push_fills_to_capacity_in_order_and_refuses_more() {
        let mut b = ImuBatch::default();
        assert!(b.is_empty() && b.items().is_empty());
        for i in 0..BATCH_CAPACITY {
            let mut s = ImuSample::default();
            s.header.sensor_time_ns = i as i64;
            assert!(b.push(s));
        }
        assert!(b.is_full());
        assert!(!b.push(ImuSample::default()));
        assert_eq!(b.len(), BATCH_CAPACITY);
        let times: Vec<i64> = b.items().iter().map(|s| s.header.sensor_time_ns).collect();
        assert_eq!(times, (0..BATCH_CAPACITY as i64).collect::<Vec<_>>());
        // A corrupt count reads at most the capacity.
        b.count = u32::MAX;
        assert_eq!(b.items().len(), BATCH_CAPACITY);
    }
}
