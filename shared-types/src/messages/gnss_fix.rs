//! `GnssFix`: one GNSS position and velocity solution.

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

use super::header::Header;
use super::layout::message_layout;
use super::raw_enum::{InvalidEnum, decode, raw_enum};

raw_enum! {
    /// Quality of a GNSS fix (the NMEA GGA quality classes that matter here).
    pub enum FixQuality {
        /// No fix: position and velocity are NaN.
        None = 0,
        /// Dead reckoning by the receiver itself (not a satellite fix).
        DeadReckoning = 1,
        /// Autonomous (stand-alone) satellite fix.
        Autonomous = 2,
        /// Differential (SBAS / DGNSS) fix.
        Differential = 3,
        /// RTK with float ambiguities.
        RtkFloat = 4,
        /// RTK with fixed ambiguities.
        RtkFixed = 5,
    }
}

/// A GNSS solution at `header.sensor_time_ns` (the time of the measurement
/// epoch, on the recording's clock). `header.flags`: [`GnssFix::NO_HEIGHT`]
/// (the receiver gave no height: `h` is NaN, the filter uses its height
/// reference), [`GnssFix::NO_VELOCITY`] (no speed and course: `v_n` is NaN, the
/// update is position only). v2: these flags (docs/nmea.md, issue 16).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "ipc", derive(ZeroCopySend), type_name("sinsd.GnssFix.v2"))]
#[repr(C)]
pub struct GnssFix {
    /// Common header.
    pub header: Header,
    /// Geodetic latitude. `[rad]` `[@frame WGS-84]` `[@invalid NaN]`
    pub lat: f64,
    /// Longitude, in `(-π, π]`. `[rad]` `[@frame WGS-84]` `[@invalid NaN]`
    pub lon: f64,
    /// Ellipsoidal height. `[m]` `[@frame WGS-84]` `[@invalid NaN]`
    pub h: f64,
    /// Velocity over ground `[v_E, v_N, v_U]`. `[m/s]` `[@frame ENU]` `[@invalid NaN]`
    /// A NaN `v_U` alone means "not given" (NMEA has no vertical velocity): the
    /// filter then updates the horizontal velocity only (docs/nmea.md).
    pub v_n: [f64; 3],
    /// 1σ position uncertainty `[σ_E, σ_N, σ_U]`. `[m]` `[@frame ENU]`
    /// `[@invalid NaN = unknown]`
    pub sigma_pos_n: [f64; 3],
    /// 1σ velocity uncertainty `[σ_E, σ_N, σ_U]`. `[m/s]` `[@frame ENU]`
    /// `[@invalid NaN = unknown]`
    pub sigma_vel_n: [f64; 3],
    /// Raw [`FixQuality`]; read it with [`GnssFix::fix_quality`].
    /// `[enum FixQuality]` `[@invalid any other value]`
    pub fix_quality: u8,
    /// Satellites used in the solution. `[count]` `[@invalid SATELLITES_UNKNOWN]`
    pub satellites: u8,
    /// Explicit padding, always zero.
    pub _pad: [u8; 6],
}

message_layout!(GnssFix, size = 136, align = 8, chain = Header, {
    header: Header = "Header" @ 0,
    lat: f64 = "f64" @ 32,
    lon: f64 = "f64" @ 40,
    h: f64 = "f64" @ 48,
    v_n: [f64; 3] = "f64[3]" @ 56,
    sigma_pos_n: [f64; 3] = "f64[3]" @ 80,
    sigma_vel_n: [f64; 3] = "f64[3]" @ 104,
    fix_quality: u8 = "u8" @ 128,
    satellites: u8 = "u8" @ 129,
    _pad: [u8; 6] = "u8[6]" @ 130,
});

impl GnssFix {
    /// iceoryx2 type name of this payload.
    pub const TYPE_NAME: &'static str = "sinsd.GnssFix.v2";
    /// `satellites` value for "not reported".
    pub const SATELLITES_UNKNOWN: u8 = u8::MAX;
    /// `header.flags` bit: no height in this fix (`h` NaN).
    pub const NO_HEIGHT: u32 = 1 << 0;
    /// `header.flags` bit: no horizontal velocity in this fix (`v_n` NaN).
    pub const NO_VELOCITY: u32 = 1 << 1;

    /// `true` when the fix has a height (flag clear and `h` finite).
    #[must_use]
    pub fn has_height(&self) -> bool {
        self.header.flags & Self::NO_HEIGHT == 0 && self.h.is_finite()
    }

    /// `true` when the fix has a horizontal velocity (flag clear, `v_E`, `v_N` finite).
    #[must_use]
    pub fn has_velocity(&self) -> bool {
        self.header.flags & Self::NO_VELOCITY == 0 && self.v_n[0].is_finite() && self.v_n[1].is_finite()
    }

    /// Set the two flags from the values (NaN height / NaN horizontal velocity).
    pub fn mark_missing(&mut self) {
        let set = |f: &mut u32, bit: u32, on: bool| if on { *f |= bit } else { *f &= !bit };
        set(&mut self.header.flags, Self::NO_HEIGHT, !self.h.is_finite());
        set(&mut self.header.flags, Self::NO_VELOCITY, !(self.v_n[0].is_finite() && self.v_n[1].is_finite()));
    }

    /// The fix quality, or [`InvalidEnum`] if the raw byte is unknown.
    pub fn fix_quality(&self) -> Result<FixQuality, InvalidEnum> {
        decode(self.fix_quality, "GnssFix", "fix_quality")
    }

    /// Store `q` in the raw field.
    pub fn set_fix_quality(&mut self, q: FixQuality) {
        self.fix_quality = q.as_raw();
    }

    /// `true` if the quality is a satellite fix (autonomous or better) and the
    /// horizontal position is finite (the height may be absent: [`GnssFix::has_height`]).
    #[must_use]
    pub fn has_position(&self) -> bool {
        matches!(
            self.fix_quality(),
            Ok(FixQuality::Autonomous
                | FixQuality::Differential
                | FixQuality::RtkFloat
                | FixQuality::RtkFixed)
        ) && self.lat.is_finite()
            && self.lon.is_finite()
    }
}

impl Default for GnssFix {
    /// No fix: NaN everywhere, quality `None`, satellites unknown.
    fn default() -> Self {
        Self {
            header: Header::default(),
            lat: f64::NAN,
            lon: f64::NAN,
            h: f64::NAN,
            v_n: [f64::NAN; 3],
            sigma_pos_n: [f64::NAN; 3],
            sigma_vel_n: [f64::NAN; 3],
            fix_quality: FixQuality::None.as_raw(),
            satellites: Self::SATELLITES_UNKNOWN,
            _pad: [0; 6],
        }
    }
}
