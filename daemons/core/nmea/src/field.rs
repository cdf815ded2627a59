//! Typed reading of the data fields of a sentence. A null (empty) field is `None`,
//! never zero; a field with text that is not valid for it is an [`Error::Field`]
//! naming the sentence, the field number and the field.

use crate::error::Error;
use crate::time::{UtcDate, UtcTime};

/// The fields of one sentence, with its formatter for error messages.
#[derive(Debug, Clone, Copy)]
pub struct Fields<'a, 'f> {
    sentence: &'static str,
    f: &'f [&'a str],
}

impl<'a, 'f> Fields<'a, 'f> {
    /// Check the number of fields: `min..=max`; `expected` is the text for the error.
    pub fn new(
        sentence: &'static str,
        f: &'f [&'a str],
        min: usize,
        max: usize,
        expected: &'static str,
    ) -> Result<Self, Error> {
        if f.len() < min || f.len() > max {
            return Err(Error::FieldCount { sentence, found: f.len(), expected });
        }
        Ok(Self { sentence, f })
    }

    /// Field `i` (1-based), `""` if the sentence is shorter (optional trailing fields).
    #[must_use]
    pub fn raw(&self, i: usize) -> &'a str {
        self.f.get(i - 1).copied().unwrap_or("")
    }

    /// Number of fields present.
    #[must_use]
    pub fn len(&self) -> usize {
        self.f.len()
    }

    /// `true` if there are no fields.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.f.is_empty()
    }

    /// An error for field `i`.
    #[must_use]
    pub fn err(&self, i: usize, field: &'static str, why: &'static str) -> Error {
        Error::Field { sentence: self.sentence, index: i, field, text: self.raw(i).to_string(), why }
    }

    /// A decimal number (`-12.5`, `3`, `.5`); no exponent, no `inf`/`nan`.
    pub fn f64(&self, i: usize, field: &'static str) -> Result<Option<f64>, Error> {
        let s = self.raw(i);
        if s.is_empty() {
            return Ok(None);
        }
        decimal(s).map(Some).ok_or_else(|| self.err(i, field, "is not a decimal number"))
    }

    /// A non-negative decimal number.
    pub fn f64_nonneg(&self, i: usize, field: &'static str) -> Result<Option<f64>, Error> {
        match self.f64(i, field)? {
            Some(v) if v < 0.0 => Err(self.err(i, field, "is negative")),
            v => Ok(v),
        }
    }

    /// An angle in `[0, 360]` degrees.
    pub fn bearing(&self, i: usize, field: &'static str) -> Result<Option<f64>, Error> {
        match self.f64(i, field)? {
            Some(v) if !(0.0..=360.0).contains(&v) => Err(self.err(i, field, "is not in [0, 360] degrees")),
            v => Ok(v),
        }
    }

    /// An unsigned integer of at most `max`.
    pub fn uint(&self, i: usize, field: &'static str, max: u32) -> Result<Option<u32>, Error> {
        let s = self.raw(i);
        if s.is_empty() {
            return Ok(None);
        }
        if s.len() > 9 || !s.bytes().all(|b| b.is_ascii_digit()) {
            return Err(self.err(i, field, "is not an unsigned integer"));
        }
        match s.parse::<u32>() {
            Ok(v) if v <= max => Ok(Some(v)),
            _ => Err(self.err(i, field, "is out of range")),
        }
    }

    /// A single character among `allowed`.
    pub fn char(&self, i: usize, field: &'static str, allowed: &[u8]) -> Result<Option<u8>, Error> {
        match self.raw(i).as_bytes() {
            [] => Ok(None),
            [c] if allowed.contains(c) => Ok(Some(*c)),
            _ => Err(self.err(i, field, "is not one of the allowed letters")),
        }
    }

    /// A unit or reference letter that must be `unit` when the value before it is
    /// given (`M` after an altitude); null is accepted.
    pub fn unit(&self, i: usize, field: &'static str, unit: u8) -> Result<(), Error> {
        match self.raw(i).as_bytes() {
            [] => Ok(()),
            [c] if *c == unit => Ok(()),
            _ => Err(self.err(i, field, "is not the expected unit letter")),
        }
    }

    /// A value followed by its unit letter: the value, with the letter checked.
    pub fn with_unit(&self, i: usize, field: &'static str, unit: u8) -> Result<Option<f64>, Error> {
        let v = self.f64(i, field)?;
        self.unit(i + 1, field, unit)?;
        Ok(v)
    }

    /// Latitude `ddmm.mmm` in field `i` and `N`/`S` in `i+1`, as signed degrees.
    pub fn latitude(&self, i: usize) -> Result<Option<f64>, Error> {
        self.angle(i, "latitude", 2, 90.0, b'N', b'S', "latitude hemisphere")
    }

    /// Longitude `dddmm.mmm` in field `i` and `E`/`W` in `i+1`, as signed degrees.
    pub fn longitude(&self, i: usize) -> Result<Option<f64>, Error> {
        self.angle(i, "longitude", 3, 180.0, b'E', b'W', "longitude hemisphere")
    }

    #[allow(clippy::too_many_arguments)]
    fn angle(
        &self,
        i: usize,
        field: &'static str,
        deg_digits: usize,
        max: f64,
        pos: u8,
        neg: u8,
        hemi_field: &'static str,
    ) -> Result<Option<f64>, Error> {
        let (s, h) = (self.raw(i), self.raw(i + 1));
        match (s.is_empty(), h.is_empty()) {
            (true, true) => return Ok(None),
            (true, false) => return Err(self.err(i, field, "is null but its hemisphere is not")),
            (false, true) => return Err(self.err(i + 1, hemi_field, "is null but the value is not")),
            (false, false) => {}
        }
        // Strict layout: exactly `deg_digits` degree digits, two minute digits, then
        // an optional fraction (IEC 61162-1 "llll.ll" / "yyyyy.yy").
        let int_len = s.find('.').unwrap_or(s.len());
        if int_len != deg_digits + 2 || !s.as_bytes()[..int_len].iter().all(u8::is_ascii_digit) {
            return Err(self.err(i, field, "does not have the degrees-and-minutes layout"));
        }
        let frac = &s[int_len..];
        if !(frac.is_empty() || (frac.len() > 1 && frac.as_bytes()[1..].iter().all(u8::is_ascii_digit))) {
            return Err(self.err(i, field, "does not have the degrees-and-minutes layout"));
        }
        let deg: f64 = s[..deg_digits].parse().map_err(|_| self.err(i, field, "is not a number"))?;
        let min = decimal(&s[deg_digits..]).ok_or_else(|| self.err(i, field, "is not a number"))?;
        if min >= 60.0 {
            return Err(self.err(i, field, "has 60 minutes or more"));
        }
        let v = deg + min / 60.0;
        if v > max {
            return Err(self.err(i, field, "is out of range"));
        }
        match h.as_bytes() {
            [c] if *c == pos => Ok(Some(v)),
            [c] if *c == neg => Ok(Some(-v)),
            _ => Err(self.err(i + 1, hemi_field, "is not a hemisphere letter")),
        }
    }

    /// UTC time of day `hhmmss` or `hhmmss.sss`.
    pub fn time(&self, i: usize, field: &'static str) -> Result<Option<UtcTime>, Error> {
        let s = self.raw(i);
        if s.is_empty() {
            return Ok(None);
        }
        UtcTime::parse(s).map(Some).ok_or_else(|| self.err(i, field, "is not a UTC time hhmmss.ss"))
    }

    /// Date `ddmmyy` (RMC).
    pub fn date_ddmmyy(&self, i: usize, field: &'static str) -> Result<Option<UtcDate>, Error> {
        let s = self.raw(i);
        if s.is_empty() {
            return Ok(None);
        }
        UtcDate::parse_ddmmyy(s).map(Some).ok_or_else(|| self.err(i, field, "is not a date ddmmyy"))
    }
}

/// A decimal number without exponent: `[+-]digits[.digits]`, at least one digit.
#[must_use]
pub fn decimal(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let start = usize::from(matches!(b.first(), Some(b'-' | b'+')));
    let mut digits = 0;
    let mut dots = 0;
    for &c in &b[start..] {
        match c {
            b'0'..=b'9' => digits += 1,
            b'.' => dots += 1,
            _ => return None,
        }
    }
    if digits == 0 || dots > 1 {
        return None;
    }
    s.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals() {
        assert_eq!(decimal("12.5"), Some(12.5));
        assert_eq!(decimal("-0.5"), Some(-0.5));
        assert_eq!(decimal(".5"), Some(0.5));
        assert_eq!(decimal("5."), Some(5.0));
        for bad in ["", "-", ".", "1e3", "inf", "NaN", "1.2.3", "1,2", " 1"] {
            assert_eq!(decimal(bad), None, "{bad}");
        }
    }

    #[test]
    fn latitude_and_longitude() -> Result<(), Error> {
        let f = ["4807.038", "N", "01131.000", "W", "", ""];
        let f = Fields::new("T", &f, 6, 6, "6")?;
        // 48° + 7.038'/60 = 48.1173°, 11° 31' = 11.516666...°, west negative.
        assert!((f.latitude(1)?.expect("lat") - 48.1173).abs() < 1e-12);
        assert!((f.longitude(3)?.expect("lon") + (11.0 + 31.0 / 60.0)).abs() < 1e-12);
        assert_eq!(f.latitude(5)?, None);
        for (vals, needle) in [
            (["807.038", "N"], "layout"),
            (["4860.000", "N"], "60 minutes"),
            (["9100.000", "N"], "range"),
            (["4807.038", "X"], "hemisphere"),
            (["4807.038", ""], "null"),
            (["", "N"], "null"),
            (["4807.", "N"], "layout"),
        ] {
            let f = Fields::new("T", &vals, 2, 2, "2")?;
            let e = f.latitude(1).expect_err(vals[0]);
            assert!(e.to_string().contains(needle), "{vals:?}: {e}");
        }
        Ok(())
    }
}
