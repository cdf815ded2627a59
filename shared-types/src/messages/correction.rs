//! `Correction`: the estimator's feedback to the integrator.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::aiding_mode::AidingMode;
use super::header::Header;
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode};

/// The estimated navigation errors at one measurement epoch, fed back to the
/// integrator (method.md, "Kalman filter": feedback of the whole state at every
/// measurement step).
///
/// * `header.sensor_time_ns` is the epoch the errors refer to (the time of the
///   measurement that produced them); `nav_sequence` names the [`super::NavState`]
///   the filter linearised about.
/// * Navigation errors are **computed minus true**, in the conventions of
///   `crate::conventions`: the integrator removes them once, e.g.
///   `C_b^n = (I − [φ×])⁻¹ C_b^{n'} ≈ (I + [φ×]) C_b^{n'}`, `v_n −= δv_n`,
///   `lat −= δlat`. They are increments: after applying them, the estimator's
///   navigation-error estimate is zero.
/// * Sensor errors are **totals** (the whole estimate so far, not an increment):
///   the integrator replaces its compensation, `ω = ω_meas − drift`,
///   `f = f_meas − bias`.
///
/// Every field must be finite: a correction with a NaN is rejected whole
/// ([`Correction::is_finite`]); "nothing to correct" is zero.
/// `header.reset_counter` increments when the estimator restarts (its totals start
/// again); `header.flags` carries the `Correction::*` bits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.Correction.v2"))]
#[repr(C)]
pub struct Correction {
    /// Common header; `sensor_time_ns` is the epoch of the correction.
    pub header: Header,
    /// Attitude error `φ = [φ_E, φ_N, φ_U]` with `C_b^{n'} = (I − [φ×]) C_b^n`;
    /// `φ_U` is the heading error δK (the paper's α). `[rad]` `[@frame ENU]`
    /// `[@invalid NaN: reject the message]`
    pub phi_n: [f64; 3],
    /// Velocity error `[δv_E, δv_N, δv_U]`, computed − true. `[m/s]` `[@frame ENU]`
    /// `[@invalid NaN: reject the message]`
    pub dv_n: [f64; 3],
    /// Latitude error, computed − true. `[rad]` `[@invalid NaN: reject the message]`
    pub d_lat: f64,
    /// Longitude error, computed − true. `[rad]` `[@invalid NaN: reject the message]`
    pub d_lon: f64,
    /// Height error, computed − true. `[m]` `[@invalid NaN: reject the message]`
    pub d_h: f64,
    /// Total estimated gyro drift (subtract from the gyro rate). `[rad/s]`
    /// `[@frame IMU axes b]` `[@invalid NaN: reject the message]`
    pub gyro_drift_b: [f64; 3],
    /// Total estimated accelerometer bias (subtract from the specific force).
    /// `[m/s²]` `[@frame IMU axes b]` `[@invalid NaN: reject the message]`
    pub accel_bias_b: [f64; 3],
    /// `header.sequence` of the `NavState` the correction was computed from.
    /// `[count]` `[@invalid none]`
    pub nav_sequence: u64,
    /// 1σ heading error after this epoch's updates. `[rad]` `[@invalid NaN = unknown]`
    pub sigma_heading: f64,
    /// 1σ level errors `[σ(φ_E), σ(φ_N)]` after this epoch. `[rad]` `[@frame ENU]`
    /// `[@invalid NaN = unknown]`
    pub sigma_level_n: [f64; 2],
    /// 1σ position errors `[σ_E, σ_N, σ_U]` after this epoch. `[m]` `[@frame ENU]`
    /// `[@invalid NaN = unknown]`
    pub sigma_pos_n: [f64; 3],
    /// Raw [`AidingMode`] of the epoch; read it with [`Correction::aiding`].
    /// `[enum AidingMode]` `[@invalid any other value]`
    pub aiding: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 7],
}

message_layout!(Correction, size = 216, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    phi_n: [f64; 3] = "f64[3]" @ 32,
    dv_n: [f64; 3] = "f64[3]" @ 56,
    d_lat: f64 = "f64" @ 80,
    d_lon: f64 = "f64" @ 88,
    d_h: f64 = "f64" @ 96,
    gyro_drift_b: [f64; 3] = "f64[3]" @ 104,
    accel_bias_b: [f64; 3] = "f64[3]" @ 128,
    nav_sequence: u64 = "u64" @ 152,
    sigma_heading: f64 = "f64" @ 160,
    sigma_level_n: [f64; 2] = "f64[2]" @ 168,
    sigma_pos_n: [f64; 3] = "f64[3]" @ 184,
    aiding: u8 = "u8" @ 208,
    _pad: [u8; 7] = "u8[7]" @ 209,
});

impl Correction {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.Correction.v2";

    /// `header.flags`: the sensor-error estimates are frozen (method.md,
    /// "Estimation schedule"): `gyro_drift_b`/`accel_bias_b` repeat the frozen values.
    pub const SENSOR_ERRORS_FROZEN: u32 = 1 << 0;

    /// The aiding mode of the epoch, or [`InvalidEnum`] if the raw byte is unknown.
    pub fn aiding(&self) -> Result<AidingMode, InvalidEnum> {
        decode(self.aiding, "Correction", "aiding")
    }

    /// Store `m` in the raw field.
    pub fn set_aiding(&mut self, m: AidingMode) {
        self.aiding = m.as_raw();
    }

    /// A correction that changes nothing: zero errors, zero sensor errors.
    #[must_use]
    pub const fn zero(header: Header, nav_sequence: u64) -> Self {
        Self {
            header,
            phi_n: [0.0; 3],
            dv_n: [0.0; 3],
            d_lat: 0.0,
            d_lon: 0.0,
            d_h: 0.0,
            gyro_drift_b: [0.0; 3],
            accel_bias_b: [0.0; 3],
            nav_sequence,
            sigma_heading: f64::NAN,
            sigma_level_n: [f64::NAN; 2],
            sigma_pos_n: [f64::NAN; 3],
            aiding: AidingMode::None.as_raw(),
            _pad: [0; 7],
        }
    }

    /// `true` if every error and sensor-error field is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.phi_n
            .iter()
            .chain(&self.dv_n)
            .chain(&[self.d_lat, self.d_lon, self.d_h])
            .chain(&self.gyro_drift_b)
            .chain(&self.accel_bias_b)
            .all(|x| x.is_finite())
    }
}

impl Default for Correction {
    /// [`Correction::zero`] with a default header.
    fn default() -> Self {
        Self::zero(Header::default(), 0)
    }
}
