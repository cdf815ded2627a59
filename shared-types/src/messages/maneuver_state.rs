//! `ManeuverState`: the maneuver detector's turn flag and estimation window.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::aiding_mode::AidingMode;
use super::header::{Header, TIME_NONE_NS};
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode};

/// The supervisor's view of the ship's maneuvering (method.md, "Maneuver flag"
/// and "Estimation schedule"): the smoothed heading rate, the turn flag (bit
/// `TURNING` in `header.flags`) and the window after a turn during which drifts
/// and biases are estimated (bit `WINDOW_OPEN`). All times are on the sensor
/// clock of `header.sensor_time_ns`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.ManeuverState.v1"))]
#[repr(C)]
pub struct ManeuverState {
    /// Common header.
    pub header: Header,
    /// Heading rate K̇ (method.md eq. 1) through the smoothing filter
    /// `W = (1/(Tp+1))^N` (eq. 2), positive clockwise. `[rad/s]`
    /// `[@frame about ENU up, clockwise]` `[@invalid NaN]`
    pub heading_rate_smoothed: f64,
    /// Start of the current turn, or of the last one if none is in progress.
    /// `[ns]` `[@clock sensor]` `[@invalid TIME_NONE_NS = no turn yet]`
    pub turn_start_ns: i64,
    /// End of the last completed turn. `[ns]` `[@clock sensor]`
    /// `[@invalid TIME_NONE_NS = no turn completed yet]`
    pub turn_end_ns: i64,
    /// End of the open estimation window (last turn end + window length), or of
    /// the last window. `[ns]` `[@clock sensor]` `[@invalid TIME_NONE_NS = never opened]`
    pub window_end_ns: i64,
    /// Turns detected since start. `[count]` `[@invalid none]`
    pub turns_detected: u32,
    /// Raw [`AidingMode`] (observation/autonomous) the schedule is in; read it with
    /// [`ManeuverState::mode`]. `[enum AidingMode]` `[@invalid any other value]`
    pub mode: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 3],
}

message_layout!(ManeuverState, size = 72, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    heading_rate_smoothed: f64 = "f64" @ 32,
    turn_start_ns: i64 = "i64" @ 40,
    turn_end_ns: i64 = "i64" @ 48,
    window_end_ns: i64 = "i64" @ 56,
    turns_detected: u32 = "u32" @ 64,
    mode: u8 = "u8" @ 68,
    _pad: [u8; 3] = "u8[3]" @ 69,
});

impl ManeuverState {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.ManeuverState.v1";

    /// `header.flags`: the ship is turning (smoothed |K̇| above the threshold).
    pub const TURNING: u32 = 1 << 0;
    /// `header.flags`: the drift/bias estimation window is open (during a turn
    /// and until `window_end_ns` after it).
    pub const WINDOW_OPEN: u32 = 1 << 1;

    /// `true` while a turn is in progress.
    #[must_use]
    pub const fn in_turn(&self) -> bool {
        self.header.has(Self::TURNING)
    }

    /// `true` while the estimation window is open.
    #[must_use]
    pub const fn window_open(&self) -> bool {
        self.header.has(Self::WINDOW_OPEN)
    }

    /// The schedule's mode, or [`InvalidEnum`] if the raw byte is unknown.
    pub fn mode(&self) -> Result<AidingMode, InvalidEnum> {
        decode(self.mode, "ManeuverState", "mode")
    }

    /// Store `m` in the raw field.
    pub fn set_mode(&mut self, m: AidingMode) {
        self.mode = m.as_raw();
    }
}

impl Default for ManeuverState {
    /// No turn yet, window never opened, heading rate unknown, mode `None`.
    fn default() -> Self {
        Self {
            header: Header::default(),
            heading_rate_smoothed: f64::NAN,
            turn_start_ns: TIME_NONE_NS,
            turn_end_ns: TIME_NONE_NS,
            window_end_ns: TIME_NONE_NS,
            turns_detected: 0,
            mode: AidingMode::None.as_raw(),
            _pad: [0; 3],
        }
    }
}
