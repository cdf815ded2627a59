//! VBW — Dual ground/water speed (the Doppler or EM log).
//!
//! `$--VBW,x.x,x.x,A,x.x,x.x,A,x.x,A,x.x,A*hh`: 1 longitudinal water speed [kn]
//! ("−" astern), 2 transverse water speed [kn] ("−" port), 3 status of the water
//! speeds (A valid, V invalid), 4 longitudinal ground speed, 5 transverse ground
//! speed, 6 status of the ground speeds, then (NMEA 3.0+) 7 stern transverse water
//! speed, 8 its status, 9 stern transverse ground speed, 10 its status.
//! 6 or 10 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::write::SentenceWriter;

use super::Decimals;

/// A speed pair with its status. Absent speeds are `None`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpeedPair {
    /// Longitudinal speed [kn], ahead positive.
    pub longitudinal_kn: Option<f64>,
    /// Transverse speed [kn], starboard positive.
    pub transverse_kn: Option<f64>,
    /// Status `Some(true)` A (valid), `Some(false)` V, `None` null.
    pub valid: Option<bool>,
}

/// A VBW sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vbw {
    /// Speeds through the water.
    pub water: SpeedPair,
    /// Speeds over the ground (bottom track).
    pub ground: SpeedPair,
    /// Stern transverse water speed [kn] and its status (NMEA 3.0+).
    pub stern_water: Option<(Option<f64>, Option<bool>)>,
    /// Stern transverse ground speed [kn] and its status (NMEA 3.0+).
    pub stern_ground: Option<(Option<f64>, Option<bool>)>,
}

fn status(f: &Fields<'_, '_>, i: usize, name: &'static str) -> Result<Option<bool>, Error> {
    Ok(f.char(i, name, b"AV")?.map(|c| c == b'A'))
}

impl Vbw {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("VBW", raw, 6, 10, "6 or 10")?;
        if f.len() != 6 && f.len() != 10 {
            return Err(Error::FieldCount { sentence: "VBW", found: f.len(), expected: "6 or 10" });
        }
        let water = SpeedPair {
            longitudinal_kn: f.f64(1, "longitudinal water speed")?,
            transverse_kn: f.f64(2, "transverse water speed")?,
            valid: status(&f, 3, "water speed status")?,
        };
        let ground = SpeedPair {
            longitudinal_kn: f.f64(4, "longitudinal ground speed")?,
            transverse_kn: f.f64(5, "transverse ground speed")?,
            valid: status(&f, 6, "ground speed status")?,
        };
        let (stern_water, stern_ground) = if f.len() == 10 {
            (
                Some((f.f64(7, "stern transverse water speed")?, status(&f, 8, "stern water speed status")?)),
                Some((
                    f.f64(9, "stern transverse ground speed")?,
                    status(&f, 10, "stern ground speed status")?,
                )),
            )
        } else {
            (None, None)
        };
        Ok(Self { water, ground, stern_water, stern_ground })
    }

    /// Write it (6 fields, or 10 if a stern speed is present).
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let st = |v: Option<bool>| v.map_or("", |v| if v { "A" } else { "V" });
        let mut w = SentenceWriter::new(out, Some(talker), "VBW");
        w.num(self.water.longitudinal_kn, d.speed)
            .num(self.water.transverse_kn, d.speed)
            .text(st(self.water.valid))
            .num(self.ground.longitudinal_kn, d.speed)
            .num(self.ground.transverse_kn, d.speed)
            .text(st(self.ground.valid));
        if self.stern_water.is_some() || self.stern_ground.is_some() {
            let (sw, swv) = self.stern_water.unwrap_or_default();
            let (sg, sgv) = self.stern_ground.unwrap_or_default();
            w.num(sw, d.speed).text(st(swv)).num(sg, d.speed).text(st(sgv));
        }
        w.finish()
    }
}
