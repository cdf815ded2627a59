//! GST — GNSS pseudorange error statistics.
//!
//! `$--GST,hhmmss.ss,x.x,x.x,x.x,x.x,x.x,x.x,x.x*hh`: 1 UTC time, 2 RMS of the
//! range residuals, 3 σ of the error ellipse semi-major axis [m], 4 semi-minor [m],
//! 5 orientation of the semi-major axis [deg true], 6 σ latitude [m], 7 σ
//! longitude [m], 8 σ altitude [m]. 8 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::time::UtcTime;
use crate::write::SentenceWriter;

use super::Decimals;

/// A GST sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Gst {
    /// UTC time of the associated fix.
    pub time: Option<UtcTime>,
    /// RMS of the pseudorange residuals [m].
    pub rms_m: Option<f64>,
    /// 1σ of the semi-major axis of the error ellipse [m].
    pub semi_major_m: Option<f64>,
    /// 1σ of the semi-minor axis [m].
    pub semi_minor_m: Option<f64>,
    /// Orientation of the semi-major axis [deg from true north].
    pub orientation_deg: Option<f64>,
    /// 1σ latitude (north) error [m].
    pub sigma_lat_m: Option<f64>,
    /// 1σ longitude (east) error [m].
    pub sigma_lon_m: Option<f64>,
    /// 1σ altitude error [m].
    pub sigma_alt_m: Option<f64>,
}

impl Gst {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("GST", raw, 8, 8, "8")?;
        Ok(Self {
            time: f.time(1, "UTC time")?,
            rms_m: f.f64_nonneg(2, "RMS of range residuals")?,
            semi_major_m: f.f64_nonneg(3, "semi-major axis sigma")?,
            semi_minor_m: f.f64_nonneg(4, "semi-minor axis sigma")?,
            // SkyTraq writes the orientation in (−180, 180]: read modulo 360.
            orientation_deg: f
                .f64(5, "semi-major axis orientation")?
                .map(|o| if o.abs() <= 360.0 { Ok(o.rem_euclid(360.0)) } else { Err(()) })
                .transpose()
                .map_err(|()| f.err(5, "semi-major axis orientation", "is not in [-360, 360] degrees"))?,
            sigma_lat_m: f.f64_nonneg(6, "latitude sigma")?,
            sigma_lon_m: f.f64_nonneg(7, "longitude sigma")?,
            sigma_alt_m: f.f64_nonneg(8, "altitude sigma")?,
        })
    }

    /// Write it (σ with 3 decimals: millimetres, the resolution RTK receivers print).
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "GST");
        w.time(self.time, d.time)
            .num(self.rms_m, 3)
            .num(self.semi_major_m, 3)
            .num(self.semi_minor_m, 3)
            .num(self.orientation_deg, 1)
            .num(self.sigma_lat_m, 3)
            .num(self.sigma_lon_m, 3)
            .num(self.sigma_alt_m, 3);
        w.finish()
    }
}
