//! `ImuSample`: one IMU output interval as angle and velocity increments.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::header::Header;
use super::layout::message_layout;

/// The integrated gyro and accelerometer outputs over one IMU interval
/// `(t_prev, t]`, with `t = header.sensor_time_ns` and `t − t_prev = dt_ns`.
///
/// Increments, not rates, because the strapdown algorithm (method.md,
/// "Strapdown algorithm"; Savage, Strapdown Analytics, ch. 7) integrates the
/// first integrals of the sensor outputs; a rate is `delta / dt`.
/// `header.flags` carries the `ImuSample::*` status bits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.ImuSample.v1"))]
#[repr(C)]
pub struct ImuSample {
    /// Common header; `sensor_time_ns` is the end `t` of the interval.
    pub header: Header,
    /// Angle increment `∫ω_ib^b dt` over the interval (gyro output, not compensated
    /// for drift). `[rad]` `[@frame IMU axes b]` `[@invalid NaN]`
    pub delta_angle_b: [f64; 3],
    /// Velocity increment `∫f^b dt` over the interval (accelerometer output, not
    /// compensated for bias). `[m/s]` `[@frame IMU axes b]` `[@invalid NaN]`
    pub delta_velocity_b: [f64; 3],
    /// Length of the interval `t − t_prev`. `[ns]` `[@invalid ≤ 0]`
    pub dt_ns: i64,
}

message_layout!(ImuSample, size = 88, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    delta_angle_b: [f64; 3] = "f64[3]" @ 32,
    delta_velocity_b: [f64; 3] = "f64[3]" @ 56,
    dt_ns: i64 = "i64" @ 80,
});

impl ImuSample {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.ImuSample.v1";

    /// `header.flags`: a gyro channel was saturated during the interval.
    pub const GYRO_SATURATED: u32 = 1 << 0;
    /// `header.flags`: an accelerometer channel was saturated during the interval.
    pub const ACCEL_SATURATED: u32 = 1 << 1;
    /// `header.flags`: the interval bridges one or more missing samples
    /// (`dt_ns` is longer than nominal; the increments cover the whole gap).
    pub const GAP_BRIDGED: u32 = 1 << 2;
    /// `header.flags`: the IMU reported a gyro fault; `delta_angle_b` is unusable.
    pub const GYRO_FAULT: u32 = 1 << 3;
    /// `header.flags`: the IMU reported an accelerometer fault; `delta_velocity_b`
    /// is unusable.
    pub const ACCEL_FAULT: u32 = 1 << 4;
    /// `header.flags`: the sample comes from the simulator, not from hardware.
    pub const SIMULATED: u32 = 1 << 5;

    /// A sample from its header and increments.
    #[must_use]
    pub const fn new(
        header: Header,
        delta_angle_b: [f64; 3],
        delta_velocity_b: [f64; 3],
        dt_ns: i64,
    ) -> Self {
        Self { header, delta_angle_b, delta_velocity_b, dt_ns }
    }

    /// `true` if the increments are finite, `dt_ns > 0` and no fault bit is set.
    #[must_use]
    pub fn is_usable(&self) -> bool {
        self.dt_ns > 0
            && !self.header.has(Self::GYRO_FAULT)
            && !self.header.has(Self::ACCEL_FAULT)
            && self.delta_angle_b.iter().chain(&self.delta_velocity_b).all(|x| x.is_finite())
    }
}

impl Default for ImuSample {
    /// No data: NaN increments, `dt_ns = 0`.
    fn default() -> Self {
        Self::new(Header::default(), [f64::NAN; 3], [f64::NAN; 3], 0)
    }
}
