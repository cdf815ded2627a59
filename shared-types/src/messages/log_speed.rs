//! `LogSpeed`: the ship's speed through the water from the log.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::header::Header;
use super::layout::message_layout;

/// Speed from the (relative, water-speed) log in ship axes o at
/// `header.sensor_time_ns`. A single-component log gives `v_trans = NaN`
/// (method.md, "Measurements": it cannot see the sway during a turn).
/// `header.flags` carries the `LogSpeed::*` bits.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.LogSpeed.v1"))]
#[repr(C)]
pub struct LogSpeed {
    /// Common header.
    pub header: Header,
    /// Longitudinal speed through the water, along the bow `y_o`, positive ahead
    /// (the paper's V_L). `[m/s]` `[@frame ship axes o]` `[@invalid NaN]`
    pub v_long: f64,
    /// Transverse speed through the water, along `x_o`, positive to starboard.
    /// `[m/s]` `[@frame ship axes o]` `[@invalid NaN = not measured]`
    pub v_trans: f64,
}

message_layout!(LogSpeed, size = 48, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    v_long: f64 = "f64" @ 32,
    v_trans: f64 = "f64" @ 40,
});

impl LogSpeed {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.LogSpeed.v1";

    /// `header.flags`: the speed is over the ground (Doppler bottom track), not
    /// through the water; the current is then not part of its error.
    pub const GROUND_REFERENCED: u32 = 1 << 0;
    /// `header.flags`: the log reports degraded quality (aeration, low signal).
    pub const DEGRADED: u32 = 1 << 1;
    /// `header.flags`: the sample comes from the simulator, not from hardware.
    pub const SIMULATED: u32 = 1 << 2;

    /// A log sample; pass `f64::NAN` as `v_trans` for a single-component log.
    #[must_use]
    pub const fn new(header: Header, v_long: f64, v_trans: f64) -> Self {
        Self { header, v_long, v_trans }
    }
}

impl Default for LogSpeed {
    /// No data: both components NaN.
    fn default() -> Self {
        Self::new(Header::default(), f64::NAN, f64::NAN)
    }
}
