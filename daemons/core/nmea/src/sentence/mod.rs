//! The sentences this codec reads and writes, one file per family.
//!
//! In (sensors): GGA, GLL, RMC, VTG, GNS, GST, ZDA (GNSS), VBW, VHW (log). Out (the INS
//! solution): HDT, THS, ROT, PASHR, PRDID, VTG, GGA — every sentence written is also
//! decoded, so that round trips and consumers' views are tested.

mod attitude;
mod gga;
mod gll;
mod gns;
mod gst;
mod heading;
mod mode;
mod rmc;
mod vbw;
mod vhw;
mod vtg;
mod zda;

pub use attitude::{Pashr, Prdid};
pub use gga::{Gga, GgaQuality};
pub use gll::Gll;
pub use gns::Gns;
pub use gst::Gst;
pub use heading::{Hdt, Rot, Ths};
pub use mode::Mode;
pub use rmc::Rmc;
pub use vbw::{SpeedPair, Vbw};
pub use vhw::Vhw;
pub use vtg::Vtg;
pub use zda::Zda;

use crate::error::Error;
use crate::frame::{Frame, Talker};
use crate::tag_block::TagBlock;

/// One decoded sentence.
#[derive(Debug, Clone, PartialEq)]
pub enum Sentence {
    /// GNSS fix data.
    Gga(Gga),
    /// Recommended minimum GNSS data.
    Rmc(Rmc),
    /// Course and speed over ground.
    Vtg(Vtg),
    /// GNSS fix data, multi-constellation.
    Gns(Gns),
    /// Geographic position (latitude/longitude, time, status).
    Gll(Gll),
    /// GNSS pseudorange error statistics (σ).
    Gst(Gst),
    /// Time and date.
    Zda(Zda),
    /// Dual ground/water speed.
    Vbw(Vbw),
    /// Water speed and heading.
    Vhw(Vhw),
    /// Heading, true.
    Hdt(Hdt),
    /// True heading and status.
    Ths(Ths),
    /// Rate of turn.
    Rot(Rot),
    /// Proprietary attitude (Ashtech/Applanix/Trimble).
    Pashr(Pashr),
    /// Proprietary attitude (Teledyne RDI).
    Prdid(Prdid),
}

/// A sentence with its framing: talker and tag block.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    /// `None` for proprietary sentences.
    pub talker: Option<Talker>,
    /// The IEC 61162-450 tag block, if any.
    pub tags: Option<TagBlock>,
    /// The sentence.
    pub sentence: Sentence,
}

/// Decimals used when writing (fixed per quantity so output is deterministic and
/// column-aligned for consumers that parse by position).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimals {
    /// Heading and course [deg] (default 2: 0.01°, finer than any FOG heading σ).
    pub heading: u8,
    /// Roll and pitch [deg] (default 2).
    pub attitude: u8,
    /// Angle σ in PASHR [deg] (default 3, the PASHR layout `a.aaa`).
    pub sigma: u8,
    /// Rate of turn [deg/min] (default 1, IEC 61162-1 ROT `x.x`).
    pub rate: u8,
    /// Minutes of latitude/longitude (default 5: 1e-5' ≈ 1.9 cm).
    pub minutes: u8,
    /// Speed [kn, km/h] (default 2).
    pub speed: u8,
    /// Height and geoid separation [m] (default 2).
    pub height: u8,
    /// Fraction of the UTC second (default 2).
    pub time: u8,
}

impl Default for Decimals {
    fn default() -> Self {
        Self { heading: 2, attitude: 2, sigma: 3, rate: 1, minutes: 5, speed: 2, height: 2, time: 2 }
    }
}

impl Sentence {
    /// The formatter (`GGA`, ..., `PASHR`).
    #[must_use]
    pub const fn formatter(&self) -> &'static str {
        match self {
            Sentence::Gga(_) => "GGA",
            Sentence::Rmc(_) => "RMC",
            Sentence::Vtg(_) => "VTG",
            Sentence::Gns(_) => "GNS",
            Sentence::Gll(_) => "GLL",
            Sentence::Gst(_) => "GST",
            Sentence::Zda(_) => "ZDA",
            Sentence::Vbw(_) => "VBW",
            Sentence::Vhw(_) => "VHW",
            Sentence::Hdt(_) => "HDT",
            Sentence::Ths(_) => "THS",
            Sentence::Rot(_) => "ROT",
            Sentence::Pashr(_) => "PASHR",
            Sentence::Prdid(_) => "PRDID",
        }
    }

    /// Decode the fields of a framed sentence.
    pub fn from_frame(frame: &Frame<'_>) -> Result<Self, Error> {
        let f = frame.fields();
        Ok(match (frame.address.talker.is_some(), frame.address.formatter) {
            (true, "GGA") => Sentence::Gga(Gga::decode(f)?),
            (true, "RMC") => Sentence::Rmc(Rmc::decode(f)?),
            (true, "VTG") => Sentence::Vtg(Vtg::decode(f)?),
            (true, "GNS") => Sentence::Gns(Gns::decode(f)?),
            (true, "GLL") => Sentence::Gll(Gll::decode(f)?),
            (true, "GST") => Sentence::Gst(Gst::decode(f)?),
            (true, "ZDA") => Sentence::Zda(Zda::decode(f)?),
            (true, "VBW") => Sentence::Vbw(Vbw::decode(f)?),
            (true, "VHW") => Sentence::Vhw(Vhw::decode(f)?),
            (true, "HDT") => Sentence::Hdt(Hdt::decode(f)?),
            (true, "THS") => Sentence::Ths(Ths::decode(f)?),
            (true, "ROT") => Sentence::Rot(Rot::decode(f)?),
            (false, "PASHR") => Sentence::Pashr(Pashr::decode(f)?),
            (false, "PRDID") => Sentence::Prdid(Prdid::decode(f)?),
            (_, other) => return Err(Error::Unsupported(other.to_string())),
        })
    }

    /// Write this sentence (`talker` is ignored for proprietary sentences).
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        match self {
            Sentence::Gga(s) => s.encode(talker, d, out),
            Sentence::Rmc(s) => s.encode(talker, d, out),
            Sentence::Vtg(s) => s.encode(talker, d, out),
            Sentence::Gns(s) => s.encode(talker, d, out),
            Sentence::Gll(s) => s.encode(talker, d, out),
            Sentence::Gst(s) => s.encode(talker, d, out),
            Sentence::Zda(s) => s.encode(talker, d, out),
            Sentence::Vbw(s) => s.encode(talker, d, out),
            Sentence::Vhw(s) => s.encode(talker, d, out),
            Sentence::Hdt(s) => s.encode(talker, d, out),
            Sentence::Ths(s) => s.encode(talker, d, out),
            Sentence::Rot(s) => s.encode(talker, d, out),
            Sentence::Pashr(s) => s.encode(d, out),
            Sentence::Prdid(s) => s.encode(d, out),
        }
    }
}
