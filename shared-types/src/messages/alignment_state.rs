//! `AlignmentState`: the initial alignment's progress and, when done, the state
//! the navigation starts from (docs/alignment.md).

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::estimates::N_STATES;
use super::header::Header;
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode, raw_enum};

raw_enum! {
    /// Phase of the initial alignment (`alignment::AlignPhase`).
    pub enum AlignmentPhase {
        /// Coarse alignment (levelling and gyrocompassing over the first
        /// minutes): no attitude yet, σ unknown.
        Coarse = 0,
        /// Fine alignment with the Kalman filter: attitude available, σ above the
        /// criteria (THS mode V).
        Fine = 1,
        /// The σ criteria are met: the navigation starts from the state below.
        Aligned = 2,
    }
}

/// Published by the integrator while it aligns (`[initial] align = "quay" |
/// "sea"`): at each phase change and once a second of sensor time, and once with
/// phase `Aligned` just before the first navigation sample. The estimator starts
/// its filter from the aligned attitude's σ (the in-process `sinsctl run` does the
/// same), so the aligned message precedes the first `FilterEpoch`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.AlignmentState.v1"))]
#[repr(C)]
pub struct AlignmentState {
    /// Common header (`sensor_time_ns`: the IMU sample of this status).
    pub header: Header,
    /// 1σ heading error (φ_U). `[rad]` `[@invalid NaN = unknown (coarse phase)]`
    pub sigma_heading: f64,
    /// 1σ level errors `[σ(φ_E), σ(φ_N)]`. `[rad]` `[@frame ENU]`
    /// `[@invalid NaN = unknown (coarse phase)]`
    pub sigma_level_n: [f64; 2],
    /// Aligned latitude. `[rad]` `[@frame WGS-84]` `[@invalid NaN = not aligned yet]`
    pub lat: f64,
    /// Aligned longitude. `[rad]` `[@frame WGS-84]` `[@invalid NaN = not aligned yet]`
    pub lon: f64,
    /// Aligned ellipsoidal height. `[m]` `[@frame WGS-84]`
    /// `[@invalid NaN = not aligned yet]`
    pub h: f64,
    /// Aligned velocity `[v_E, v_N, v_U]`. `[m/s]` `[@frame ENU]`
    /// `[@invalid NaN = not aligned yet]`
    pub v_n: [f64; 3],
    /// Aligned ship heading, clockwise from true north. `[rad]`
    /// `[@frame ship o vs ENU]` `[@invalid NaN = not aligned yet]`
    pub heading: f64,
    /// Aligned ship pitch, bow up positive. `[rad]` `[@frame ship o vs ENU]`
    /// `[@invalid NaN = not aligned yet]`
    pub pitch: f64,
    /// Aligned ship roll, starboard down positive. `[rad]` `[@frame ship o vs ENU]`
    /// `[@invalid NaN = not aligned yet]`
    pub roll: f64,
    /// The alignment filter's total gyro drift, IMU axes (the navigation filter
    /// starts from it). `[rad/s]` `[@frame IMU axes b]` `[@invalid NaN = not aligned yet]`
    pub gyro_drift_b: [f64; 3],
    /// The alignment filter's total accelerometer bias, IMU axes. `[m/s²]`
    /// `[@frame IMU axes b]` `[@invalid NaN = not aligned yet]`
    pub accel_bias_b: [f64; 3],
    /// The alignment filter's covariance, the navigation filter's start: 17×17,
    /// column-major, in the filter's own state order (`estimator::state`: φ_E,
    /// φ_N, φ_U, δv_ENU, δr_ENU in metres, drift xyz, bias xyz, current E/N — not
    /// the order of [`super::Estimates`]). `[per state]`
    /// `[@invalid NaN = not aligned yet]`
    pub covariance: [f64; N_STATES * N_STATES],
    /// Raw [`AlignmentPhase`]; read it with [`AlignmentState::phase`].
    /// `[enum AlignmentPhase]` `[@invalid any other value]`
    pub phase: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 7],
}

message_layout!(AlignmentState, size = 2496, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    sigma_heading: f64 = "f64" @ 32,
    sigma_level_n: [f64; 2] = "f64[2]" @ 40,
    lat: f64 = "f64" @ 56,
    lon: f64 = "f64" @ 64,
    h: f64 = "f64" @ 72,
    v_n: [f64; 3] = "f64[3]" @ 80,
    heading: f64 = "f64" @ 104,
    pitch: f64 = "f64" @ 112,
    roll: f64 = "f64" @ 120,
    gyro_drift_b: [f64; 3] = "f64[3]" @ 128,
    accel_bias_b: [f64; 3] = "f64[3]" @ 152,
    covariance: [f64; N_STATES * N_STATES] = "f64[289]" @ 176,
    phase: u8 = "u8" @ 2488,
    _pad: [u8; 7] = "u8[7]" @ 2489,
});

impl AlignmentState {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.AlignmentState.v1";

    /// The phase.
    pub fn phase(&self) -> Result<AlignmentPhase, InvalidEnum> {
        decode(self.phase, "AlignmentState", "phase")
    }

    /// Store `p` in the raw field.
    pub fn set_phase(&mut self, p: AlignmentPhase) {
        self.phase = p.as_raw();
    }
}

impl Default for AlignmentState {
    /// Coarse phase, nothing known.
    fn default() -> Self {
        Self {
            header: Header::default(),
            sigma_heading: f64::NAN,
            sigma_level_n: [f64::NAN; 2],
            lat: f64::NAN,
            lon: f64::NAN,
            h: f64::NAN,
            v_n: [f64::NAN; 3],
            heading: f64::NAN,
            pitch: f64::NAN,
            roll: f64::NAN,
            gyro_drift_b: [f64::NAN; 3],
            accel_bias_b: [f64::NAN; 3],
            covariance: [f64::NAN; N_STATES * N_STATES],
            phase: AlignmentPhase::Coarse.as_raw(),
            _pad: [0; 7],
        }
    }
}
