//! `Estimates`: the 17-state Kalman filter's estimates and their 1σ.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::aiding_mode::AidingMode;
use super::header::Header;
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode};

/// Number of filter states (method.md eq. 5).
pub const N_STATES: usize = 17;

/// The state estimates of the 17-state filter at `header.sensor_time_ns` (after
/// the measurement update of that epoch), for monitoring and recording.
///
/// State order is the paper's eq. 5 (method.md), with the project's sign
/// conventions:
///
/// | index | state | unit |
/// |---|---|---|
/// | 0 | α = φ_U, heading error δK | rad |
/// | 1 | β = φ_E, level error | rad |
/// | 2 | γ = φ_N, level error | rad |
/// | 3, 4, 5 | δV_E, δV_N, δV_U | m/s |
/// | 6, 7, 8 | δφ (lat), δλ (lon), δh | rad, rad, m |
/// | 9, 10, 11 | gyro drift δω_x, δω_y, δω_z (IMU axes) | rad/s |
/// | 12, 13, 14 | accelerometer bias δa_x, δa_y, δa_z (IMU axes) | m/s² |
/// | 15, 16 | sea current V_TE, V_TN | m/s |
///
/// Errors are computed − true. With full feedback the navigation-error states
/// (0..9) are near zero after each update; the sensor-error states are totals.
/// `header.flags` carries the `Estimates::*` bits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.Estimates.v1"))]
#[repr(C)]
pub struct Estimates {
    /// Common header.
    pub header: Header,
    /// State estimates in the order of the table above. `[per state]`
    /// `[@frame per state]` `[@invalid NaN]`
    pub x: [f64; N_STATES],
    /// 1σ of each state (square root of the covariance diagonal), same order.
    /// `[per state]` `[@invalid NaN = unknown]`
    pub sigma: [f64; N_STATES],
    /// Measurement updates accepted since the estimator started (wrapping).
    /// `[count]` `[@invalid none]`
    pub updates_accepted: u32,
    /// GNSS position updates rejected by the innovation gate since start.
    /// `[count]` `[@invalid none]`
    pub gate_rejected_gnss_pos: u32,
    /// GNSS velocity updates rejected by the innovation gate since start.
    /// `[count]` `[@invalid none]`
    pub gate_rejected_gnss_vel: u32,
    /// Log velocity (method.md eq. 3) updates rejected by the gate since start.
    /// `[count]` `[@invalid none]`
    pub gate_rejected_log: u32,
    /// Height (method.md eq. 4) updates rejected by the gate since start.
    /// `[count]` `[@invalid none]`
    pub gate_rejected_height: u32,
    /// Raw [`AidingMode`]; read it with [`Estimates::mode`]. `[enum AidingMode]`
    /// `[@invalid any other value]`
    pub mode: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 3],
}

message_layout!(Estimates, size = 328, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    x: [f64; N_STATES] = "f64[17]" @ 32,
    sigma: [f64; N_STATES] = "f64[17]" @ 168,
    updates_accepted: u32 = "u32" @ 304,
    gate_rejected_gnss_pos: u32 = "u32" @ 308,
    gate_rejected_gnss_vel: u32 = "u32" @ 312,
    gate_rejected_log: u32 = "u32" @ 316,
    gate_rejected_height: u32 = "u32" @ 320,
    mode: u8 = "u8" @ 324,
    _pad: [u8; 3] = "u8[3]" @ 325,
});

impl Estimates {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.Estimates.v1";

    /// Index of α = φ_U (heading error).
    pub const ATT_U: usize = 0;
    /// Index of β = φ_E.
    pub const ATT_E: usize = 1;
    /// Index of γ = φ_N.
    pub const ATT_N: usize = 2;
    /// First of the three velocity errors `[δV_E, δV_N, δV_U]`.
    pub const VEL: usize = 3;
    /// First of the three position errors `[δφ, δλ, δh]`.
    pub const POS: usize = 6;
    /// First of the three gyro drifts (IMU axes).
    pub const GYRO: usize = 9;
    /// First of the three accelerometer biases (IMU axes).
    pub const ACCEL: usize = 12;
    /// First of the two current components `[V_TE, V_TN]`.
    pub const CURRENT: usize = 15;

    /// Short names of the states, in order (for tables and CSV headers).
    pub const STATE_NAMES: [&'static str; N_STATES] = [
        "phi_u",
        "phi_e",
        "phi_n",
        "dv_e",
        "dv_n",
        "dv_u",
        "d_lat",
        "d_lon",
        "d_h",
        "drift_x",
        "drift_y",
        "drift_z",
        "bias_x",
        "bias_y",
        "bias_z",
        "current_e",
        "current_n",
    ];
    /// SI unit of each state, in order.
    pub const STATE_UNITS: [&'static str; N_STATES] = [
        "rad", "rad", "rad", "m/s", "m/s", "m/s", "rad", "rad", "m", "rad/s", "rad/s", "rad/s", "m/s^2",
        "m/s^2", "m/s^2", "m/s", "m/s",
    ];

    /// `header.flags`: sensor-error estimates are frozen (zero gain for states
    /// 9..15, covariance still propagated; method.md "Estimation schedule").
    pub const SENSOR_ERRORS_FROZEN: u32 = 1 << 0;
    /// `header.flags`: log updates are held or de-weighted because the ship is
    /// turning (method.md: the single-component log misses the sway).
    pub const LOG_DEWEIGHTED: u32 = 1 << 1;

    /// The aiding mode, or [`InvalidEnum`] if the raw byte is unknown.
    pub fn mode(&self) -> Result<AidingMode, InvalidEnum> {
        decode(self.mode, "Estimates", "mode")
    }

    /// Store `m` in the raw field.
    pub fn set_mode(&mut self, m: AidingMode) {
        self.mode = m.as_raw();
    }
}

impl Default for Estimates {
    /// Nothing known: NaN estimates and sigmas, zero counters, mode `None`.
    fn default() -> Self {
        Self {
            header: Header::default(),
            x: [f64::NAN; N_STATES],
            sigma: [f64::NAN; N_STATES],
            updates_accepted: 0,
            gate_rejected_gnss_pos: 0,
            gate_rejected_gnss_vel: 0,
            gate_rejected_log: 0,
            gate_rejected_height: 0,
            mode: AidingMode::None.as_raw(),
            _pad: [0; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_blocks_tile_the_state_vector() {
        // Blocks and their sizes from method.md eq. 5: 3 attitude, 3 velocity,
        // 3 position, 3 drift, 3 bias, 2 current = 17.
        let blocks = [
            (Estimates::ATT_U, 1),
            (Estimates::ATT_E, 1),
            (Estimates::ATT_N, 1),
            (Estimates::VEL, 3),
            (Estimates::POS, 3),
            (Estimates::GYRO, 3),
            (Estimates::ACCEL, 3),
            (Estimates::CURRENT, 2),
        ];
        let mut next = 0;
        for (start, len) in blocks {
            assert_eq!(start, next);
            next += len;
        }
        assert_eq!(next, N_STATES);
        assert_eq!(Estimates::STATE_NAMES[Estimates::CURRENT + 1], "current_n");
        assert_eq!(Estimates::STATE_UNITS[Estimates::ACCEL], "m/s^2");
    }
}
