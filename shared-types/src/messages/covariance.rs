//! `Covariance`: the filter's covariance at a low rate, for the maneuver advisor.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::aiding_mode::AidingMode;
use super::estimates::N_STATES;
use super::header::{Header, TIME_NONE_NS};
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode};

/// The 17-state filter's covariance after the epoch at `header.sensor_time_ns`,
/// published by the estimator once per `advice_period_s` of sensor time (default
/// 60 s) so that the supervisor's maneuver advisor (docs/advisor.md) can predict
/// what a turn would buy without touching the estimator's 1 Hz path.
/// `header.flags` carries `Covariance::WINDOW_OPEN`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.Covariance.v1"))]
#[repr(C)]
pub struct Covariance {
    /// Common header.
    pub header: Header,
    /// The covariance, 17×17 column-major, in the filter's own state order
    /// (`estimator::state`: φ_E, φ_N, φ_U, δv_ENU, δr_ENU in metres, drift xyz,
    /// bias xyz, current E/N — not the order of [`super::Estimates`]).
    /// `[per state]` `[@invalid NaN]`
    pub p: [f64; N_STATES * N_STATES],
    /// When the open estimation window closes (the schedule's estimate). `[ns]`
    /// `[@clock sensor]` `[@invalid TIME_NONE_NS = closed, or open while the turn goes on]`
    pub window_end_ns: i64,
    /// Raw [`AidingMode`] of the epoch; read it with [`Covariance::aiding`].
    /// `[enum AidingMode]` `[@invalid any other value]`
    pub aiding: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 7],
}

message_layout!(Covariance, size = 2360, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    p: [f64; N_STATES * N_STATES] = "f64[289]" @ 32,
    window_end_ns: i64 = "i64" @ 2344,
    aiding: u8 = "u8" @ 2352,
    _pad: [u8; 7] = "u8[7]" @ 2353,
});

impl Covariance {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.Covariance.v1";

    /// `header.flags`: an estimation window is open (drifts and biases estimated).
    pub const WINDOW_OPEN: u32 = 1 << 0;

    /// The aiding mode.
    pub fn aiding(&self) -> Result<AidingMode, InvalidEnum> {
        decode(self.aiding, "Covariance", "aiding")
    }

    /// Store `m` in the raw field.
    pub fn set_aiding(&mut self, m: AidingMode) {
        self.aiding = m.as_raw();
    }
}

impl Default for Covariance {
    /// Nothing known.
    fn default() -> Self {
        Self {
            header: Header::default(),
            p: [f64::NAN; N_STATES * N_STATES],
            window_end_ns: TIME_NONE_NS,
            aiding: AidingMode::None.as_raw(),
            _pad: [0; 7],
        }
    }
}
