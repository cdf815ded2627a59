//! `ManeuverState`: the maneuver detector's output for one navigation sample.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::header::{Header, TIME_NONE_NS};
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode, raw_enum};

raw_enum! {
    /// A turn event that happened at the sample of this message.
    pub enum TurnEventKind {
        /// Nothing happened at this sample.
        None = 0,
        /// The turn flag rose (method.md, "Maneuver flag").
        Started = 1,
        /// The turn flag fell.
        Ended = 2,
    }
}

raw_enum! {
    /// Sense of the current or last turn.
    pub enum TurnSense {
        /// No turn yet.
        Unknown = 0,
        /// Clockwise: heading increasing, K̇ > 0.
        Starboard = 1,
        /// Counter-clockwise: heading decreasing, K̇ < 0.
        Port = 2,
    }
}

/// The supervisor's view of the ship's maneuvering after the [`super::NavState`]
/// named by `nav_sequence` (method.md, "Maneuver flag"): the smoothed heading rate,
/// the turn flag (bit `TURNING` in `header.flags`) and, when the flag changed at
/// this sample, the turn event with the detector's time estimates.
///
/// The supervisor publishes one per navigation sample (100 Hz), so the estimator
/// sees every event and the turn flag at the exact sample of each filter epoch
/// (lockstep replay is bit-identical to the in-process run, which passes the same
/// message between the same libraries). `turns_detected` counts Started events:
/// a reader that finds it advanced by more than the events it saw has lost some.
/// All times are on the sensor clock of `header.sensor_time_ns`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.ManeuverState.v2"))]
#[repr(C)]
pub struct ManeuverState {
    /// Common header; `sensor_time_ns` is the time of the navigation sample.
    pub header: Header,
    /// `header.sequence` of the `NavState` this state follows. `[count]` `[@invalid none]`
    pub nav_sequence: u64,
    /// Heading rate K̇ (method.md eq. 1) through the smoothing filter
    /// `W = (1/(Tp+1))^N` (eq. 2), positive clockwise. `[rad/s]`
    /// `[@frame about ENU up, clockwise]` `[@invalid NaN]`
    pub heading_rate_smoothed: f64,
    /// K̇ through a short two-stage lag (the "sideslip rate", `[filter]
    /// sideslip_lag_time_constant_s`): it rises within seconds of the rudder, long
    /// before the turn flag, and de-weights the log while the ship slips sideways.
    /// `[rad/s]` `[@invalid NaN]`
    pub sideslip_rate: f64,
    /// Largest |smoothed K̇| of the turn that ended at this sample (event `Ended`).
    /// `[rad/s]` `[@invalid NaN = no Ended event at this sample]`
    pub event_peak_rate: f64,
    /// Estimated start of the current turn, or of the last one. `[ns]`
    /// `[@clock sensor]` `[@invalid TIME_NONE_NS = no turn yet]`
    pub turn_start_ns: i64,
    /// Estimated end of the last completed turn. `[ns]` `[@clock sensor]`
    /// `[@invalid TIME_NONE_NS = no turn completed yet]`
    pub turn_end_ns: i64,
    /// When |smoothed K̇| crossed the threshold that raised (event `Started`) or
    /// lowered (event `Ended`) the flag. `[ns]` `[@clock sensor]`
    /// `[@invalid TIME_NONE_NS = no event at this sample]`
    pub event_crossing_ns: i64,
    /// Turns detected since start. `[count]` `[@invalid none]`
    pub turns_detected: u32,
    /// Raw [`TurnEventKind`] of this sample; read it with [`ManeuverState::event`].
    /// `[enum TurnEventKind]` `[@invalid any other value]`
    pub event: u8,
    /// Raw [`TurnSense`] of the current or last turn; read it with
    /// [`ManeuverState::sense`]. `[enum TurnSense]` `[@invalid any other value]`
    pub sense: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 2],
}

message_layout!(ManeuverState, size = 96, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    nav_sequence: u64 = "u64" @ 32,
    heading_rate_smoothed: f64 = "f64" @ 40,
    sideslip_rate: f64 = "f64" @ 48,
    event_peak_rate: f64 = "f64" @ 56,
    turn_start_ns: i64 = "i64" @ 64,
    turn_end_ns: i64 = "i64" @ 72,
    event_crossing_ns: i64 = "i64" @ 80,
    turns_detected: u32 = "u32" @ 88,
    event: u8 = "u8" @ 92,
    sense: u8 = "u8" @ 93,
    _pad: [u8; 2] = "u8[2]" @ 94,
});

impl ManeuverState {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.ManeuverState.v2";

    /// `header.flags`: a turn is in progress (the detector's flag).
    pub const TURNING: u32 = 1 << 0;

    /// `true` while a turn is in progress.
    #[must_use]
    pub const fn in_turn(&self) -> bool {
        self.header.has(Self::TURNING)
    }

    /// The event of this sample, or [`InvalidEnum`] if the raw byte is unknown.
    pub fn event(&self) -> Result<TurnEventKind, InvalidEnum> {
        decode(self.event, "ManeuverState", "event")
    }

    /// Store `e` in the raw field.
    pub fn set_event(&mut self, e: TurnEventKind) {
        self.event = e.as_raw();
    }

    /// The sense of the current or last turn, or [`InvalidEnum`].
    pub fn sense(&self) -> Result<TurnSense, InvalidEnum> {
        decode(self.sense, "ManeuverState", "sense")
    }

    /// Store `s` in the raw field.
    pub fn set_sense(&mut self, s: TurnSense) {
        self.sense = s.as_raw();
    }
}

impl Default for ManeuverState {
    /// No turn yet, no event, heading rate unknown.
    fn default() -> Self {
        Self {
            header: Header::default(),
            nav_sequence: 0,
            heading_rate_smoothed: f64::NAN,
            sideslip_rate: f64::NAN,
            event_peak_rate: f64::NAN,
            turn_start_ns: TIME_NONE_NS,
            turn_end_ns: TIME_NONE_NS,
            event_crossing_ns: TIME_NONE_NS,
            turns_detected: 0,
            event: TurnEventKind::None.as_raw(),
            sense: TurnSense::Unknown.as_raw(),
            _pad: [0; 2],
        }
    }
}
