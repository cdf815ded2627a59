//! Proprietary attitude sentences written by the INS: PASHR and PRDID.
//!
//! Angle conventions (checked against conventions.rs, where the ship attitude is
//! `C_o^n = R_z(−K) R_x(ψ) R_y(θ)`: heading, then pitch about starboard, then roll
//! about the bow — the Tait-Bryan heading/pitch/roll sequence both formats use):
//!
//! * heading: degrees true, clockwise from north, `[0, 360)` — the project's K;
//! * pitch: **bow up positive** — the project's ψ, unchanged;
//! * roll: **starboard side down (port up) positive** — the project's θ, unchanged.
//!
//! Both formats are de-facto standards from their vendors (Ashtech/Applanix/Trimble
//! for PASHR, Teledyne RDI for PRDID) whose roll sign has variants (e.g. the TSS
//! convention of some motion sensors); consumers must be set to "roll positive
//! heeling to starboard, pitch positive bow up". See docs/nmea.md.
//!
//! * `$PASHR,hhmmss.sss,HHH.HH,T,RRR.RR,PPP.PP,xxx.xx,a.aaa,b.bbb,c.ccc,d,e*hh`:
//!   1 UTC time, 2 heading true, 3 `T`, 4 roll, 5 pitch, 6 heave [m] (null: not
//!   computed), 7 roll σ, 8 pitch σ, 9 heading σ [deg], 10 GNSS quality (0 no fix,
//!   1 non-RTK fix, 2 RTK), 11 INS status (0 GNSS only, 1 coarse leveling, 2
//!   degraded, 3 aligned, 4 full navigation). 10 or 11 fields read.
//! * `$PRDID,PPP.PP,RRR.RR,xxx.xx*hh`: 1 pitch, 2 roll, 3 heading. 3 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::time::UtcTime;
use crate::write::SentenceWriter;

use super::Decimals;

/// PASHR.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pashr {
    /// UTC time.
    pub time: Option<UtcTime>,
    /// Heading, true [deg].
    pub heading_deg: Option<f64>,
    /// Roll [deg], starboard down positive.
    pub roll_deg: Option<f64>,
    /// Pitch [deg], bow up positive.
    pub pitch_deg: Option<f64>,
    /// Heave [m].
    pub heave_m: Option<f64>,
    /// Roll 1σ [deg].
    pub roll_sigma_deg: Option<f64>,
    /// Pitch 1σ [deg].
    pub pitch_sigma_deg: Option<f64>,
    /// Heading 1σ [deg].
    pub heading_sigma_deg: Option<f64>,
    /// GNSS quality 0..=2.
    pub gnss_quality: Option<u32>,
    /// INS status 0..=4.
    pub ins_status: Option<u32>,
}

impl Pashr {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("PASHR", raw, 10, 11, "10 or 11")?;
        let heading_deg = f.bearing(2, "heading")?;
        f.unit(3, "heading reference T", b'T')?;
        Ok(Self {
            time: f.time(1, "UTC time")?,
            heading_deg,
            roll_deg: f.f64(4, "roll")?,
            pitch_deg: f.f64(5, "pitch")?,
            heave_m: f.f64(6, "heave")?,
            roll_sigma_deg: f.f64_nonneg(7, "roll sigma")?,
            pitch_sigma_deg: f.f64_nonneg(8, "pitch sigma")?,
            heading_sigma_deg: f.f64_nonneg(9, "heading sigma")?,
            gnss_quality: f.uint(10, "GNSS quality", 2)?,
            ins_status: f.uint(11, "INS status", 4)?,
        })
    }

    /// Write it (11 fields).
    pub fn encode(&self, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, None, "PASHR");
        w.time(self.time, 3)
            .bearing(self.heading_deg, d.heading)
            .text("T")
            .signed(self.roll_deg, d.attitude)
            .signed(self.pitch_deg, d.attitude)
            .signed(self.heave_m, 2)
            .num(self.roll_sigma_deg, d.sigma)
            .num(self.pitch_sigma_deg, d.sigma)
            .num(self.heading_sigma_deg, d.sigma)
            .uint(self.gnss_quality, 1)
            .uint(self.ins_status, 1);
        w.finish()
    }
}

/// PRDID.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Prdid {
    /// Pitch [deg], bow up positive.
    pub pitch_deg: Option<f64>,
    /// Roll [deg], starboard down positive.
    pub roll_deg: Option<f64>,
    /// Heading, true [deg].
    pub heading_deg: Option<f64>,
}

impl Prdid {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("PRDID", raw, 3, 3, "3")?;
        Ok(Self {
            pitch_deg: f.f64(1, "pitch")?,
            roll_deg: f.f64(2, "roll")?,
            heading_deg: f.bearing(3, "heading")?,
        })
    }

    /// Write it.
    pub fn encode(&self, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, None, "PRDID");
        w.signed(self.pitch_deg, d.attitude)
            .signed(self.roll_deg, d.attitude)
            .bearing(self.heading_deg, d.heading);
        w.finish()
    }
}
