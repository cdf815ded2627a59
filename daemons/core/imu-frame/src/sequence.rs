//! The sequence counter: lost frames, repeats, restarts (docs/imu-frame.md,
//! "Sequence counter").
//!
//! The counter is a u32 that wraps from 2^32 − 1 to 0. The forward distance
//! `d = seq − last (mod 2^32)` classifies a frame: 1 the next one, 0 a repeat, 2 to
//! 2^31 a gap of `d − 1` lost frames, above 2^31 (a step backwards) a restart of the
//! IMU. At 100 Hz 2^31 frames are 248 days, so no real gap is taken for a restart.

/// What a frame's counter says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeqEvent {
    /// The first frame seen.
    First,
    /// The next frame.
    Next,
    /// Frames were lost before this one.
    Gap {
        /// How many.
        lost: u32,
    },
    /// The same counter as the previous frame (a repeat: drop it).
    Repeat,
    /// The counter went backwards (the IMU restarted).
    Restart {
        /// The previous counter.
        from: u32,
        /// This one.
        to: u32,
    },
}

/// Counts of the tracker.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SequenceCounters {
    /// Gaps (events).
    pub gaps: u64,
    /// Frames lost in the gaps.
    pub lost: u64,
    /// Repeated frames.
    pub repeats: u64,
    /// Restarts.
    pub restarts: u64,
}

/// Follows the counter of one stream.
#[derive(Debug, Default, Clone, Copy)]
pub struct SequenceTracker {
    last: Option<u32>,
    /// What it counted.
    pub counters: SequenceCounters,
}

impl SequenceTracker {
    /// A tracker that has seen nothing.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Classify `seq` (a repeat does not move the tracker).
    pub fn push(&mut self, seq: u32) -> SeqEvent {
        let Some(last) = self.last else {
            self.last = Some(seq);
            return SeqEvent::First;
        };
        let d = seq.wrapping_sub(last);
        let ev = match d {
            0 => {
                self.counters.repeats += 1;
                return SeqEvent::Repeat;
            }
            1 => SeqEvent::Next,
            2..=0x8000_0000 => {
                self.counters.gaps += 1;
                self.counters.lost += u64::from(d - 1);
                SeqEvent::Gap { lost: d - 1 }
            }
            _ => {
                self.counters.restarts += 1;
                SeqEvent::Restart { from: last, to: seq }
            }
        };
        self.last = Some(seq);
        ev
    }
}
