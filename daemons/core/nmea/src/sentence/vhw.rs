//! VHW — Water speed and heading.
//!
//! `$--VHW,x.x,T,x.x,M,x.x,N,x.x,K*hh`: 1–2 heading true [deg], 3–4 heading
//! magnetic, 5–6 speed through the water [kn], 7–8 [km/h]. 8 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::write::SentenceWriter;

use super::Decimals;

/// A VHW sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vhw {
    /// Heading, true [deg].
    pub heading_true_deg: Option<f64>,
    /// Heading, magnetic [deg].
    pub heading_magnetic_deg: Option<f64>,
    /// Speed through the water [kn].
    pub speed_kn: Option<f64>,
    /// Speed through the water [km/h].
    pub speed_kmh: Option<f64>,
}

impl Vhw {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("VHW", raw, 8, 8, "8")?;
        Ok(Self {
            heading_true_deg: {
                let v = f.bearing(1, "heading, true")?;
                f.unit(2, "heading reference T", b'T')?;
                v
            },
            heading_magnetic_deg: {
                let v = f.bearing(3, "heading, magnetic")?;
                f.unit(4, "heading reference M", b'M')?;
                v
            },
            speed_kn: f.with_unit(5, "speed, knots", b'N')?,
            speed_kmh: f.with_unit(7, "speed, km/h", b'K')?,
        })
    }

    /// Speed through the water [m/s], from knots or else from km/h.
    #[must_use]
    pub fn speed_mps(&self) -> Option<f64> {
        self.speed_kn.map(|k| k * crate::KNOT_MPS).or(self.speed_kmh.map(|k| k / 3.6))
    }

    /// Write it.
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "VHW");
        w.bearing(self.heading_true_deg, d.heading)
            .text(if self.heading_true_deg.is_some_and(f64::is_finite) { "T" } else { "" })
            .bearing(self.heading_magnetic_deg, d.heading)
            .text(if self.heading_magnetic_deg.is_some_and(f64::is_finite) { "M" } else { "" })
            .num_unit(self.speed_kn, d.speed, "N")
            .num_unit(self.speed_kmh, d.speed, "K");
        w.finish()
    }
}
