//! GGA — Global positioning system fix data.
//!
//! `$--GGA,hhmmss.ss,llll.ll,a,yyyyy.yy,a,x,xx,x.x,x.x,M,x.x,M,x.x,xxxx*hh`
//! 1 UTC time, 2–3 latitude, 4–5 longitude, 6 quality, 7 satellites used,
//! 8 HDOP, 9–10 altitude above mean sea level (geoid) [m], 11–12 geoid separation
//! (ellipsoid − geoid) [m], 13 age of differential data [s], 14 reference station.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::time::UtcTime;
use crate::write::SentenceWriter;

use super::Decimals;

/// GGA quality indicator (field 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GgaQuality {
    /// 0 fix not available or invalid.
    Invalid,
    /// 1 GPS (autonomous) fix.
    Autonomous,
    /// 2 differential GPS fix (SBAS, DGPS).
    Differential,
    /// 3 PPS fix.
    Pps,
    /// 4 RTK, fixed integers.
    RtkFixed,
    /// 5 RTK, float.
    RtkFloat,
    /// 6 estimated (dead reckoning).
    Estimated,
    /// 7 manual input.
    Manual,
    /// 8 simulator.
    Simulator,
}

impl GgaQuality {
    /// From the digit.
    #[must_use]
    pub const fn from_digit(d: u32) -> Option<Self> {
        Some(match d {
            0 => GgaQuality::Invalid,
            1 => GgaQuality::Autonomous,
            2 => GgaQuality::Differential,
            3 => GgaQuality::Pps,
            4 => GgaQuality::RtkFixed,
            5 => GgaQuality::RtkFloat,
            6 => GgaQuality::Estimated,
            7 => GgaQuality::Manual,
            8 => GgaQuality::Simulator,
            _ => return None,
        })
    }

    /// The digit.
    #[must_use]
    pub const fn digit(self) -> u32 {
        self as u32
    }
}

/// A GGA sentence. Every field is optional (null = not available).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gga {
    /// UTC time of the fix.
    pub time: Option<UtcTime>,
    /// Latitude [deg], north positive.
    pub lat_deg: Option<f64>,
    /// Longitude [deg], east positive.
    pub lon_deg: Option<f64>,
    /// Quality indicator.
    pub quality: Option<GgaQuality>,
    /// Satellites in use.
    pub satellites: Option<u32>,
    /// Horizontal dilution of precision.
    pub hdop: Option<f64>,
    /// Antenna altitude above mean sea level (the geoid) [m].
    pub altitude_m: Option<f64>,
    /// Geoid separation N = ellipsoid height − geoid height [m].
    pub geoid_separation_m: Option<f64>,
    /// Age of the differential corrections [s].
    pub dgps_age_s: Option<f64>,
    /// Differential reference station id (0..=1023).
    pub dgps_station: Option<u32>,
}

impl Gga {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        // 14 fields in every NMEA version; real receivers send fewer (Saab R4: 13,
        // trailing nulls cut) or one more (SiRF, BeiDou units: a trailing comma).
        // Missing fields are null.
        let f = Fields::new("GGA", raw, 6, 15, "6 to 15")?;
        let quality = match f.uint(6, "quality", 9)? {
            None => None,
            Some(d) => {
                Some(GgaQuality::from_digit(d).ok_or_else(|| f.err(6, "quality", "is not a quality 0..=8"))?)
            }
        };
        Ok(Self {
            time: f.time(1, "UTC time")?,
            lat_deg: f.latitude(2)?,
            lon_deg: f.longitude(4)?,
            quality,
            satellites: f.uint(7, "satellites in use", 99)?,
            hdop: f.f64_nonneg(8, "HDOP")?,
            altitude_m: f.with_unit(9, "altitude", b'M')?,
            geoid_separation_m: f.with_unit(11, "geoid separation", b'M')?,
            dgps_age_s: f.f64_nonneg(13, "age of differential data")?,
            dgps_station: f.uint(14, "reference station id", 1023)?,
        })
    }

    /// Ellipsoidal height h = altitude above the geoid + geoid separation, when both are given.
    #[must_use]
    pub fn ellipsoidal_height_m(&self) -> Option<f64> {
        Some(self.altitude_m? + self.geoid_separation_m?)
    }

    /// Write it.
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "GGA");
        w.time(self.time, d.time)
            .lat_lon(self.lat_deg, true, d.minutes)
            .lat_lon(self.lon_deg, false, d.minutes)
            .uint(self.quality.map(GgaQuality::digit), 1)
            .uint(self.satellites, 2)
            .num(self.hdop, 1)
            .num_unit(self.altitude_m, d.height, "M")
            .num_unit(self.geoid_separation_m, d.height, "M")
            .num(self.dgps_age_s, 1)
            .uint(self.dgps_station, 4);
        w.finish()
    }
}
