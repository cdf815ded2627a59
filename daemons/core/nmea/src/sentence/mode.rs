//! The mode indicator of RMC, VTG, GNS (one per constellation) and THS.

/// Positioning system / heading mode indicator (IEC 61162-1, NMEA 0183 v2.3+).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// `A` autonomous.
    Autonomous,
    /// `D` differential.
    Differential,
    /// `E` estimated (dead reckoning).
    Estimated,
    /// `F` float RTK.
    FloatRtk,
    /// `M` manual input.
    Manual,
    /// `N` no fix / data not valid.
    NotValid,
    /// `P` precise (no degradation, e.g. P-code).
    Precise,
    /// `R` real-time kinematic, fixed integers.
    Rtk,
    /// `S` simulator.
    Simulator,
    /// `V` data not valid (THS).
    Invalid,
}

impl Mode {
    /// Letters accepted.
    pub const LETTERS: &'static [u8] = b"ADEFMNPRSV";

    /// From its letter.
    #[must_use]
    pub const fn from_letter(c: u8) -> Option<Self> {
        Some(match c {
            b'A' => Mode::Autonomous,
            b'D' => Mode::Differential,
            b'E' => Mode::Estimated,
            b'F' => Mode::FloatRtk,
            b'M' => Mode::Manual,
            b'N' => Mode::NotValid,
            b'P' => Mode::Precise,
            b'R' => Mode::Rtk,
            b'S' => Mode::Simulator,
            b'V' => Mode::Invalid,
            _ => return None,
        })
    }

    /// Its letter.
    #[must_use]
    pub const fn letter(self) -> &'static str {
        match self {
            Mode::Autonomous => "A",
            Mode::Differential => "D",
            Mode::Estimated => "E",
            Mode::FloatRtk => "F",
            Mode::Manual => "M",
            Mode::NotValid => "N",
            Mode::Precise => "P",
            Mode::Rtk => "R",
            Mode::Simulator => "S",
            Mode::Invalid => "V",
        }
    }
}
