//! GLL — Geographic position, latitude/longitude.
//!
//! `$--GLL,llll.ll,a,yyyyy.yy,a,hhmmss.ss,A,a*hh`: 1–2 latitude, 3–4 longitude,
//! 5 UTC time (NMEA 2.0+), 6 status (A valid, V not valid, 2.0+), 7 mode
//! indicator (2.3+). 4 to 7 fields: NMEA 1.5 units send position only. The only
//! position sentence of many instrument buses (Signal K's plaka.log: GLL + VTG).

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::time::UtcTime;
use crate::write::SentenceWriter;

use super::{Decimals, Mode};

/// A GLL sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gll {
    /// Latitude [deg].
    pub lat_deg: Option<f64>,
    /// Longitude [deg].
    pub lon_deg: Option<f64>,
    /// UTC time of the position.
    pub time: Option<UtcTime>,
    /// Status: `Some(true)` A (valid), `Some(false)` V.
    pub valid: Option<bool>,
    /// Mode indicator (2.3+; N = not valid).
    pub mode: Option<Mode>,
}

impl Gll {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("GLL", raw, 4, 7, "4 to 7")?;
        Ok(Self {
            lat_deg: f.latitude(1)?,
            lon_deg: f.longitude(3)?,
            time: f.time(5, "UTC time")?,
            valid: f.char(6, "status", b"AVN")?.map(|c| c == b'A'), // N: eXplorist, "no fix"
            mode: f.char(7, "mode indicator", Mode::LETTERS)?.and_then(Mode::from_letter),
        })
    }

    /// Write it (with status and mode).
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "GLL");
        w.lat_lon(self.lat_deg, true, d.minutes)
            .lat_lon(self.lon_deg, false, d.minutes)
            .time(self.time, d.time)
            .text(self.valid.map_or("", |v| if v { "A" } else { "V" }))
            .text(self.mode.map_or("", Mode::letter));
        w.finish()
    }
}
