//! ZDA — Time and date.
//!
//! `$--ZDA,hhmmss.ss,xx,xx,xxxx,xx,xx*hh`: 1 UTC time, 2 day, 3 month, 4 year,
//! 5 local zone hours (−13..=13), 6 local zone minutes. 6 fields.

use crate::error::Error;
use crate::field::Fields;
use crate::frame::Talker;
use crate::time::{UtcDate, UtcTime};
use crate::write::SentenceWriter;

use super::Decimals;

/// A ZDA sentence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Zda {
    /// UTC time.
    pub time: Option<UtcTime>,
    /// UTC date (`None` if any of day, month, year is null).
    pub date: Option<UtcDate>,
    /// Local zone hours.
    pub zone_hours: Option<i32>,
    /// Local zone minutes as written (unsigned; the offset's sign is the hours').
    pub zone_minutes: Option<u32>,
}

impl Zda {
    pub(crate) fn decode(raw: &[&str]) -> Result<Self, Error> {
        let f = Fields::new("ZDA", raw, 6, 6, "6")?;
        let day = f.uint(2, "day", 31)?;
        let month = f.uint(3, "month", 12)?;
        let year = f.uint(4, "year", 9999)?;
        let date = match (day, month, year) {
            (Some(d), Some(m), Some(y)) => {
                // Two-digit years (B&G GoFree): 80–99 → 19xx, 00–79 → 20xx, as RMC.
                let y = match f.raw(4).len() {
                    4 => y,
                    2 if y >= 80 => 1900 + y,
                    2 => 2000 + y,
                    _ => return Err(f.err(4, "year", "is not four (or two) digits")),
                };
                Some(
                    UtcDate::new(y as u16, m as u8, d as u8)
                        .ok_or_else(|| f.err(2, "day", "is not a day of that month"))?,
                )
            }
            (None, None, None) => None,
            _ => return Err(f.err(2, "day", "day, month and year are not all given or all null")),
        };
        let zone_hours = match f.f64(5, "local zone hours")? {
            None => None,
            Some(h) if h.fract() == 0.0 && (-13.0..=13.0).contains(&h) => Some(h as i32),
            Some(_) => return Err(f.err(5, "local zone hours", "is not an integer in -13..=13")),
        };
        Ok(Self {
            time: f.time(1, "UTC time")?,
            date,
            zone_hours,
            zone_minutes: f.uint(6, "local zone minutes", 59)?,
        })
    }

    /// Write it.
    pub fn encode(&self, talker: Talker, d: &Decimals, out: &mut String) -> Result<(), Error> {
        let mut w = SentenceWriter::new(out, Some(talker), "ZDA");
        w.time(self.time, d.time)
            .uint(self.date.map(|d| u32::from(d.day)), 2)
            .uint(self.date.map(|d| u32::from(d.month)), 2)
            .uint(self.date.map(|d| u32::from(d.year)), 4)
            .text(
                &self
                    .zone_hours
                    .map_or(String::new(), |h| if h < 0 { format!("-{:02}", -h) } else { format!("{h:02}") }),
            )
            .uint(self.zone_minutes, 2);
        w.finish()
    }
}
