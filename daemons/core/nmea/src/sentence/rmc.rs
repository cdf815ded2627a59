//! RMC — Recommended minimum specific GNSS data.
//!
//! `$--RMC,hhmmss.ss,A,llll.ll,a,yyyyy.yy,a,x.x,x.x,xxxxxx,x.x,a,a,a*hh`
//! 1 UTC time, 2 status (A valid, V warning), 3–4 latitude, 5–6 longitude,
//! 7 speed over ground [kn], 8 course over ground [deg true], 9 date ddmmyy,
//! 10–11 magnetic variation [deg] E/W, 12 mode indicator (v2.3+), 13 navigational
//! status (v4.1+). 11 to 13 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::time::{UtcDate, UtcTime};
use crate::write::SentenceWriter;

use super::{Decimals, Mode};

/// An RMC sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rmc {
    /// UTC time of the fix.
    pub time: Option<UtcTime>,
    /// Status: `Some(true)` A (valid), `Some(false)` V (navigation receiver warning).
    pub valid: Option<bool>,
    /// Latitude [deg].
    pub lat_deg: Option<f64>,
    /// Longitude [deg].
    pub lon_deg: Option<f64>,
    /// Speed over ground [kn].
    pub sog_kn: Option<f64>,
    /// Course over ground, true [deg].
    pub cog_deg: Option<f64>,
    /// Date.
    pub date: Option<UtcDate>,
    /// Magnetic variation [deg], east positive.
    pub magnetic_variation_deg: Option<f64>,
    /// Mode indicator (absent before NMEA 2.3).
    pub mode: Option<Mode>,
    /// Navigational status letter (v4.1: S safe, C caution, U unsafe, V not valid).
    pub nav_status: Option<u8>,
}

impl Rmc {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        // 12 fields since NMEA 2.3 (13 in 4.1); 11 before. Motorola and Saab R4
        // write 11 with the mode letter in field 11 (no variation direction):
        // a field 11 that is a mode letter other than E/W, with no field 12, is
        // the mode. 10 fields (variation direction cut) are read as null.
        let f = Fields::new("RMC", raw, 9, 13, "9 to 13")?;
        let mode_in_11 = f.len() == 11
            && matches!(f.raw(11).as_bytes(), [c] if *c != b'E' && *c != b'W' && Mode::LETTERS.contains(c));
        let var = f.f64_nonneg(10, "magnetic variation")?;
        let dir = if mode_in_11 { None } else { f.char(11, "magnetic variation direction", b"EW")? };
        let var = match (var, dir) {
            // A direction without a value (Myguide) says nothing: null.
            (None, _) => None,
            (Some(v), Some(b'E')) => Some(v),
            (Some(v), Some(_)) => Some(-v),
            (Some(_), None) if mode_in_11 => None,
            (Some(_), None) => {
                return Err(f.err(11, "magnetic variation direction", "is null but the variation is not"));
            }
        };
        let mode_field = if mode_in_11 { 11 } else { 12 };
        Ok(Self {
            time: f.time(1, "UTC time")?,
            valid: f.char(2, "status", b"AV")?.map(|c| c == b'A'),
            lat_deg: f.latitude(3)?,
            lon_deg: f.longitude(5)?,
            sog_kn: f.f64_nonneg(7, "speed over ground")?,
            cog_deg: f.bearing(8, "course over ground")?,
            date: f.date_ddmmyy(9, "date")?,
            magnetic_variation_deg: var,
            mode: f.char(mode_field, "mode indicator", Mode::LETTERS)?.and_then(Mode::from_letter),
            nav_status: f.char(13, "navigational status", b"SCUV")?,
        })
    }

    /// Write it (always with the mode field; the navigational status only if set).
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "RMC");
        let date = self.date.map(|d| format!("{:02}{:02}{:02}", d.day, d.month, d.year % 100));
        w.time(self.time, d.time)
            .text(self.valid.map_or("", |v| if v { "A" } else { "V" }))
            .lat_lon(self.lat_deg, true, d.minutes)
            .lat_lon(self.lon_deg, false, d.minutes)
            .num(self.sog_kn, d.speed)
            .bearing(self.cog_deg, d.heading)
            .text(date.as_deref().unwrap_or(""))
            .num_unit(
                self.magnetic_variation_deg.map(f64::abs),
                1,
                match self.magnetic_variation_deg {
                    Some(v) if v < 0.0 => "W",
                    _ => "E",
                },
            )
            .text(self.mode.map_or("", Mode::letter));
        if let Some(s) = self.nav_status {
            let s = [s];
            w.text(std::str::from_utf8(&s).unwrap_or(""));
        }
        w.finish()
    }
}
