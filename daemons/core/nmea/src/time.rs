//! UTC time of day and date as sentences carry them.

use shared_types::civil;

/// Nanoseconds in a day.
pub const NS_PER_DAY: u64 = 86_400 * 1_000_000_000;

/// A UTC time of day, nanosecond resolution (`hhmmss.sss…`, up to 9 decimals).
/// A leap second (`ss` = 60) is accepted and counted as second 60 of the minute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct UtcTime {
    ns_of_day: u64,
}

impl UtcTime {
    /// From nanoseconds since midnight (`< NS_PER_DAY + 1 s` for a leap second).
    #[must_use]
    pub const fn from_ns_of_day(ns: u64) -> Self {
        Self { ns_of_day: ns }
    }

    /// From hours, minutes, seconds (may have a fraction).
    #[must_use]
    pub fn from_hms(h: u32, m: u32, s: f64) -> Self {
        let ns = (f64::from(h * 3600 + m * 60) * 1e9 + (s * 1e9).round()) as u64;
        Self { ns_of_day: ns }
    }

    /// Nanoseconds since midnight.
    #[must_use]
    pub const fn ns_of_day(&self) -> u64 {
        self.ns_of_day
    }

    /// Seconds since midnight.
    #[must_use]
    pub fn seconds_of_day(&self) -> f64 {
        self.ns_of_day as f64 * 1e-9
    }

    /// Parse `hhmmss` or `hhmmss.f…` (1 to 9 decimals).
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        let b = s.as_bytes();
        if b.len() < 6 || !b[..6].iter().all(u8::is_ascii_digit) {
            return None;
        }
        let two = |i: usize| u64::from(b[i] - b'0') * 10 + u64::from(b[i + 1] - b'0');
        let (h, m, sec) = (two(0), two(2), two(4));
        if h > 23 || m > 59 || sec > 60 {
            return None;
        }
        let mut frac_ns = 0_u64;
        match &b[6..] {
            [] => {}
            [b'.', digits @ ..] if !digits.is_empty() && digits.len() <= 9 => {
                let mut scale = 100_000_000;
                for &d in digits {
                    if !d.is_ascii_digit() {
                        return None;
                    }
                    frac_ns += u64::from(d - b'0') * scale;
                    scale /= 10;
                }
            }
            _ => return None,
        }
        Some(Self { ns_of_day: ((h * 60 + m) * 60 + sec) * 1_000_000_000 + frac_ns })
    }

    /// Write `hhmmss.f…` with `decimals` (0..=9) fraction digits, rounded; a time
    /// that rounds up to 24:00:00 wraps to 00:00:00.
    pub fn write(&self, decimals: u8, out: &mut String) {
        let d = u32::from(decimals.min(9));
        let unit = 10_u64.pow(9 - d);
        let mut units = (self.ns_of_day + unit / 2) / unit;
        let per_day = NS_PER_DAY / unit;
        if units >= per_day && self.ns_of_day < NS_PER_DAY {
            units -= per_day;
        }
        let per_s = 10_u64.pow(d);
        let (secs, frac) = (units / per_s, units % per_s);
        let (h, m, s) = (secs / 3600, secs / 60 % 60, secs % 60);
        out.push_str(&format!("{h:02}{m:02}{s:02}"));
        if d > 0 {
            out.push_str(&format!(".{frac:0width$}", width = d as usize));
        }
    }
}

/// A calendar date (UTC).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct UtcDate {
    /// Year, e.g. 2026.
    pub year: u16,
    /// Month 1..=12.
    pub month: u8,
    /// Day 1..=31 (checked against the month).
    pub day: u8,
}

impl UtcDate {
    /// A date if it exists in the proleptic Gregorian calendar.
    #[must_use]
    pub fn new(year: u16, month: u8, day: u8) -> Option<Self> {
        let days = civil::days_in_month(i64::from(year), u32::from(month))?;
        (day >= 1 && u32::from(day) <= days).then_some(Self { year, month, day })
    }

    /// RMC's `ddmmyy`. Two-digit years: 80..=99 → 1980–1999, 00..=79 → 2000–2079
    /// (GPS started in 1980; decided here, see docs/nmea.md).
    #[must_use]
    pub fn parse_ddmmyy(s: &str) -> Option<Self> {
        let b = s.as_bytes();
        if b.len() != 6 || !b.iter().all(u8::is_ascii_digit) {
            return None;
        }
        let two = |i: usize| (b[i] - b'0') * 10 + (b[i + 1] - b'0');
        let yy = u16::from(two(4));
        Self::new(if yy >= 80 { 1900 + yy } else { 2000 + yy }, two(2), two(0))
    }

    /// Days since 1970-01-01.
    #[must_use]
    pub fn days_since_unix_epoch(&self) -> i64 {
        civil::days_from_civil(i64::from(self.year), u32::from(self.month), u32::from(self.day))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_parse_and_write() {
        let t = UtcTime::parse("123519.25").expect("time");
        assert_eq!(t.ns_of_day(), (12 * 3600 + 35 * 60 + 19) * 1_000_000_000 + 250_000_000);
        let mut s = String::new();
        t.write(2, &mut s);
        assert_eq!(s, "123519.25");
        s.clear();
        UtcTime::parse("235959.996").expect("t").write(2, &mut s);
        assert_eq!(s, "000000.00", "rounds up past midnight and wraps");
        for bad in ["12351", "243519", "126019", "123561", "123519.", "123519.1234567890", "12a519"] {
            assert_eq!(UtcTime::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn dates() {
        // 2000-03-01 is day 11 017 after 1970-01-01 (date(1) arithmetic: 30 years with
        // 7 leap days = 10 957, plus 31 + 29 days of 2000).
        assert_eq!(UtcDate::new(2000, 3, 1).expect("d").days_since_unix_epoch(), 11_017);
        assert_eq!(UtcDate::new(1970, 1, 1).expect("d").days_since_unix_epoch(), 0);
        assert_eq!(UtcDate::parse_ddmmyy("230394"), UtcDate::new(1994, 3, 23));
        assert_eq!(UtcDate::parse_ddmmyy("290224"), UtcDate::new(2024, 2, 29));
        assert_eq!(UtcDate::parse_ddmmyy("290223"), None);
        assert_eq!(UtcDate::parse_ddmmyy("011326"), None);
    }
}
