//! GNS — GNSS fix data (multi-constellation).
//!
//! `$--GNS,hhmmss.ss,llll.ll,a,yyyyy.yy,a,c--c,xx,x.x,x.x,x.x,x.x,x.x,a*hh`
//! 1 UTC time, 2–5 position, 6 mode indicators (one letter per constellation:
//! GPS, GLONASS, Galileo, BeiDou, QZSS, NavIC), 7 satellites, 8 HDOP, 9 altitude
//! above the geoid [m], 10 geoid separation [m], 11 age of differential data [s],
//! 12 reference station, 13 navigational status (v4.1+). 12 or 13 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::time::UtcTime;
use crate::write::SentenceWriter;

use super::{Decimals, Mode};

/// The most constellations in the mode field.
pub const MAX_SYSTEMS: usize = 8;

/// A GNS sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gns {
    /// UTC time of the fix.
    pub time: Option<UtcTime>,
    /// Latitude [deg].
    pub lat_deg: Option<f64>,
    /// Longitude [deg].
    pub lon_deg: Option<f64>,
    /// Mode per constellation, in the order of field 6 (`None` past the end).
    pub modes: [Option<Mode>; MAX_SYSTEMS],
    /// Satellites in use.
    pub satellites: Option<u32>,
    /// HDOP.
    pub hdop: Option<f64>,
    /// Altitude above the geoid [m].
    pub altitude_m: Option<f64>,
    /// Geoid separation [m].
    pub geoid_separation_m: Option<f64>,
    /// Age of differential data [s].
    pub dgps_age_s: Option<f64>,
    /// Reference station id.
    pub dgps_station: Option<u32>,
    /// Navigational status letter (v4.1).
    pub nav_status: Option<u8>,
}

impl Gns {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("GNS", raw, 12, 13, "12 or 13")?;
        let mode_text = f.raw(6);
        if mode_text.len() > MAX_SYSTEMS {
            return Err(f.err(6, "mode indicator", "has more letters than constellations"));
        }
        let mut modes = [None; MAX_SYSTEMS];
        for (slot, c) in modes.iter_mut().zip(mode_text.bytes()) {
            *slot = Some(
                Mode::from_letter(c)
                    .ok_or_else(|| f.err(6, "mode indicator", "has a letter that is not a mode"))?,
            );
        }
        Ok(Self {
            time: f.time(1, "UTC time")?,
            lat_deg: f.latitude(2)?,
            lon_deg: f.longitude(4)?,
            modes,
            satellites: f.uint(7, "satellites in use", 99)?,
            hdop: f.f64_nonneg(8, "HDOP")?,
            altitude_m: f.f64(9, "altitude")?,
            geoid_separation_m: f.f64(10, "geoid separation")?,
            dgps_age_s: f.f64_nonneg(11, "age of differential data")?,
            dgps_station: f.uint(12, "reference station id", 1023)?,
            nav_status: f.char(13, "navigational status", b"SCUV")?,
        })
    }

    /// The modes present.
    pub fn modes(&self) -> impl Iterator<Item = Mode> + '_ {
        self.modes.iter().map_while(|m| *m)
    }

    /// Write it.
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let modes: String = self.modes().map(Mode::letter).collect();
        let mut w = SentenceWriter::new(out, Some(talker), "GNS");
        w.time(self.time, d.time)
            .lat_lon(self.lat_deg, true, d.minutes)
            .lat_lon(self.lon_deg, false, d.minutes)
            .text(&modes)
            .uint(self.satellites, 2)
            .num(self.hdop, 1)
            .num(self.altitude_m, d.height)
            .num(self.geoid_separation_m, d.height)
            .num(self.dgps_age_s, 1)
            .uint(self.dgps_station, 4);
        if let Some(s) = self.nav_status {
            let s = [s];
            w.text(std::str::from_utf8(&s).unwrap_or(""));
        }
        w.finish()
    }
}
