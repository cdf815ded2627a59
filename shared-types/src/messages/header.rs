//! The header that starts every message.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::layout::{TypeCode, message_layout};

/// Sentinel for "no such time" in an `i64` nanosecond timestamp field.
pub const TIME_NONE_NS: i64 = i64::MIN;

/// The first 32 bytes of every message (PX4 uORB style: the publication time
/// first, the data's own time second).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.Header.v1"))]
#[repr(C)]
pub struct Header {
    /// Time of publication. `[ns]` `[@clock CLOCK_MONOTONIC of the publishing host]`
    /// `[@invalid TIME_NONE_NS]`. Only for latency and staleness checks: never
    /// mixed with `sensor_time_ns`.
    pub publish_time_ns: i64,
    /// Time of validity of the data. `[ns]` `[@clock the recording's/sensor clock,
    /// common to all sensors of a run]` `[@invalid TIME_NONE_NS]`. For increments
    /// (IMU) the end of the interval.
    pub sensor_time_ns: i64,
    /// Per-publisher message counter, incremented by exactly 1 per message (wrapping);
    /// a jump means lost messages (see [`Header::lost_since`]). `[count]` `[@invalid none]`
    pub sequence: u64,
    /// Incremented when the publisher's state is re-initialised or jumps (alignment,
    /// a correction applied, an estimator restart), so that consumers can tell a
    /// discontinuity from a dynamic. `[count]` `[@invalid none]`
    pub reset_counter: u32,
    /// Message-specific status and validity bits, defined as associated constants
    /// of each message (`ImuSample::GYRO_SATURATED`, ...). A set bit states the
    /// named condition; readers ignore bits they do not know. `[bits]` `[@invalid none]`
    pub flags: u32,
}

message_layout!(Header, size = 32, align = 8, chain = none, {
    publish_time_ns: i64 = "i64" @ 0,
    sensor_time_ns: i64 = "i64" @ 8,
    sequence: u64 = "u64" @ 16,
    reset_counter: u32 = "u32" @ 24,
    flags: u32 = "u32" @ 28,
});

impl TypeCode for Header {
    fn type_code() -> String {
        "Header".to_string()
    }
}

impl Header {
    /// `flags` bit common to every message: the stream ended (the last sample of a
    /// replayed recording has been sent; a lockstep consumer stops waiting for it).
    /// Message-specific bits count up from bit 0; this one is bit 31.
    pub const END_OF_STREAM: u32 = 1 << 31;

    /// A header with all five fields given.
    #[must_use]
    pub const fn new(
        publish_time_ns: i64,
        sensor_time_ns: i64,
        sequence: u64,
        reset_counter: u32,
        flags: u32,
    ) -> Self {
        Self { publish_time_ns, sensor_time_ns, sequence, reset_counter, flags }
    }

    /// Number of messages lost between `previous` and `self` from the same
    /// publisher: 0 for consecutive sequences. Wrapping arithmetic, so a counter
    /// that wrapped at `u64::MAX` is still consecutive. A repeated or older
    /// sequence (publisher restarted) gives a huge number; check
    /// [`Header::is_after`] first.
    #[must_use]
    pub const fn lost_since(&self, previous: &Header) -> u64 {
        self.sequence.wrapping_sub(previous.sequence).wrapping_sub(1)
    }

    /// `true` if `self.sequence` follows `previous.sequence` (by less than 2^63,
    /// the usual serial-number comparison of RFC 1982).
    #[must_use]
    pub const fn is_after(&self, previous: &Header) -> bool {
        let d = self.sequence.wrapping_sub(previous.sequence);
        d != 0 && d < (1 << 63)
    }

    /// `true` if every bit of `mask` is set in `flags`.
    #[must_use]
    pub const fn has(&self, mask: u32) -> bool {
        self.flags & mask == mask
    }

    /// Set or clear the bits of `mask` in `flags`.
    pub fn set(&mut self, mask: u32, on: bool) {
        if on {
            self.flags |= mask;
        } else {
            self.flags &= !mask;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_string_is_the_repr_c_layout() {
        // Expected string written from the repr(C) rules by hand: three 8-byte
        // fields at 0, 8, 16, two 4-byte fields at 24, 28, 32 bytes in total.
        assert_eq!(
            Header::LAYOUT,
            "Header{publish_time_ns:i64@0;sensor_time_ns:i64@8;sequence:u64@16;\
             reset_counter:u32@24;flags:u32@28;}32"
        );
    }

    #[test]
    fn lost_messages_from_sequence_gaps() {
        let h = |s| Header { sequence: s, ..Header::default() };
        assert_eq!(h(8).lost_since(&h(7)), 0);
        assert_eq!(h(10).lost_since(&h(7)), 2);
        assert_eq!(h(0).lost_since(&h(u64::MAX)), 0, "wrap is consecutive");
        assert!(h(0).is_after(&h(u64::MAX)));
        assert!(!h(7).is_after(&h(7)));
        assert!(!h(6).is_after(&h(7)));
    }

    #[test]
    fn flag_bits() {
        let mut h = Header::default();
        h.set(0b101, true);
        assert!(h.has(0b100) && h.has(0b001) && !h.has(0b010));
        h.set(0b001, false);
        assert_eq!(h.flags, 0b100);
    }
}
