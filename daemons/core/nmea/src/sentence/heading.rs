//! Heading sentences written by the INS: HDT, THS, ROT.
//!
//! * `$--HDT,x.x,T*hh` — heading, true [deg]: clockwise from true north, `[0, 360)`,
//!   the project's heading K of the ship axes (conventions.rs) unchanged.
//! * `$--THS,x.x,a*hh` — true heading and mode: A autonomous, E estimated (dead
//!   reckoning), M manual, S simulator, V not valid.
//! * `$--ROT,x.x,A*hh` — rate of turn [deg/min], negative when the bow turns to
//!   port (= the sign of dK/dt), status A valid / V invalid.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::write::SentenceWriter;

use super::{Decimals, Mode};

/// HDT.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Hdt {
    /// Heading, true [deg].
    pub heading_deg: Option<f64>,
}

impl Hdt {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("HDT", raw, 2, 2, "2")?;
        let heading_deg = f.bearing(1, "heading")?;
        f.unit(2, "heading reference T", b'T')?;
        Ok(Self { heading_deg })
    }

    /// Write it.
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "HDT");
        // The `T` stays even when the heading is null: the field says what the
        // heading would be referenced to (as receivers do).
        w.bearing(self.heading_deg, d.heading).text("T");
        w.finish()
    }
}

/// THS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ths {
    /// Heading, true [deg].
    pub heading_deg: Option<f64>,
    /// Mode indicator: `Autonomous`, `Estimated`, `Manual`, `Simulator` or `Invalid`.
    pub mode: Mode,
}

impl Ths {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("THS", raw, 2, 2, "2")?;
        let heading_deg = f.bearing(1, "heading")?;
        // Any mode letter of NMEA 0183 is read (`$HETHS,327,D`: D is not among
        // THS's A E M S V, but it says the heading is valid, not that it is not).
        let mode = match f.char(2, "mode indicator", Mode::LETTERS)? {
            Some(c) => Mode::from_letter(c).unwrap_or(Mode::Invalid),
            None => return Err(f.err(2, "mode indicator", "is null (it is mandatory)")),
        };
        Ok(Self { heading_deg, mode })
    }

    /// Write it.
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "THS");
        w.bearing(self.heading_deg, d.heading).text(self.mode.letter());
        w.finish()
    }
}

/// ROT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rot {
    /// Rate of turn [deg/min], negative = bow to port.
    pub rate_deg_per_min: Option<f64>,
    /// Status A (valid) = `true`.
    pub valid: bool,
}

impl Rot {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("ROT", raw, 2, 2, "2")?;
        let rate_deg_per_min = f.f64(1, "rate of turn")?;
        let valid = match f.char(2, "status", b"AV")? {
            Some(c) => c == b'A',
            None => return Err(f.err(2, "status", "is null (it is mandatory)")),
        };
        Ok(Self { rate_deg_per_min, valid })
    }

    /// Write it.
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "ROT");
        w.num(self.rate_deg_per_min, d.rate).text(if self.valid { "A" } else { "V" });
        w.finish()
    }
}
