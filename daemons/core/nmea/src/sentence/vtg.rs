//! VTG — Course over ground and ground speed.
//!
//! `$--VTG,x.x,T,x.x,M,x.x,N,x.x,K,a*hh`: 1–2 course true, 3–4 course magnetic,
//! 5–6 speed [kn], 7–8 speed [km/h], 9 mode indicator (v2.3+). 8 or 9 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::write::SentenceWriter;

use super::{Decimals, Mode};

/// A VTG sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vtg {
    /// Course over ground, true [deg].
    pub cog_true_deg: Option<f64>,
    /// Course over ground, magnetic [deg].
    pub cog_magnetic_deg: Option<f64>,
    /// Speed over ground [kn].
    pub sog_kn: Option<f64>,
    /// Speed over ground [km/h].
    pub sog_kmh: Option<f64>,
    /// Mode indicator.
    pub mode: Option<Mode>,
}

impl Vtg {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("VTG", raw, 8, 9, "8 or 9")?;
        let cog_true_deg = f.bearing(1, "course over ground, true")?;
        f.unit(2, "course reference T", b'T')?;
        let cog_magnetic_deg = f.bearing(3, "course over ground, magnetic")?;
        f.unit(4, "course reference M", b'M')?;
        let sog_kn = f.f64_nonneg(5, "speed over ground, knots")?;
        f.unit(6, "speed unit N", b'N')?;
        let sog_kmh = f.f64_nonneg(7, "speed over ground, km/h")?;
        f.unit(8, "speed unit K", b'K')?;
        let mode = f.char(9, "mode indicator", Mode::LETTERS)?.and_then(Mode::from_letter);
        Ok(Self { cog_true_deg, cog_magnetic_deg, sog_kn, sog_kmh, mode })
    }

    /// Speed over ground [m/s], from knots or else from km/h.
    #[must_use]
    pub fn sog_mps(&self) -> Option<f64> {
        self.sog_kn.map(|k| k * crate::KNOT_MPS).or(self.sog_kmh.map(|k| k / 3.6))
    }

    /// Write it (with the mode field).
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "VTG");
        w.bearing(self.cog_true_deg, d.heading)
            .text(if self.cog_true_deg.is_some_and(f64::is_finite) { "T" } else { "" })
            .bearing(self.cog_magnetic_deg, d.heading)
            .text(if self.cog_magnetic_deg.is_some_and(f64::is_finite) { "M" } else { "" })
            .num_unit(self.sog_kn, d.speed, "N")
            .num_unit(self.sog_kmh, d.speed, "K")
            .text(self.mode.map_or("", Mode::letter));
        w.finish()
    }
}
