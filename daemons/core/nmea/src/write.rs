//! Writing sentences: fixed decimals, null fields for absent values, the checksum
//! and `<CR><LF>`, the 82-character limit enforced.

use crate::error::Error;
use crate::frame::{MAX_SENTENCE_LEN, Talker, checksum};
use crate::time::UtcTime;

/// Builds one sentence. Values are written with the decimals given; `None` and
/// non-finite values are written as null fields (IEC 61162-1 §7.2.3.4: a null
/// field means "not available", never zero).
#[derive(Debug)]
pub struct SentenceWriter<'o> {
    out: &'o mut String,
    start: usize,
}

impl<'o> SentenceWriter<'o> {
    /// Start `$` + talker + formatter (talker `None` for a proprietary address,
    /// which is then the whole `formatter`).
    pub fn new(out: &'o mut String, talker: Option<Talker>, formatter: &str) -> Self {
        let start = out.len();
        out.push('$');
        if let Some(t) = talker {
            out.push_str(t.as_str());
        }
        out.push_str(formatter);
        Self { out, start }
    }

    /// A fixed-point number; null if absent or not finite.
    pub fn num(&mut self, v: Option<f64>, decimals: u8) -> &mut Self {
        self.out.push(',');
        if let Some(v) = v.filter(|v| v.is_finite()) {
            push_fixed(self.out, v, decimals);
        }
        self
    }

    /// A number and its unit letter (both null if the number is absent).
    pub fn num_unit(&mut self, v: Option<f64>, decimals: u8, unit: &str) -> &mut Self {
        let v = v.filter(|v| v.is_finite());
        self.num(v, decimals).text(if v.is_some() { unit } else { "" })
    }

    /// A number with an explicit sign (`+1.5`, `-0.3`), as PASHR writes roll and pitch.
    pub fn signed(&mut self, v: Option<f64>, decimals: u8) -> &mut Self {
        self.out.push(',');
        if let Some(v) = v.filter(|v| v.is_finite()) {
            let start = self.out.len();
            push_fixed(self.out, v, decimals);
            if !self.out[start..].starts_with('-') {
                self.out.insert(start, '+');
            }
        }
        self
    }

    /// A bearing in `[0, 360)`: a value that rounds to 360 is written as 0.
    pub fn bearing(&mut self, v: Option<f64>, decimals: u8) -> &mut Self {
        let v = v.filter(|v| v.is_finite()).map(|v| {
            let scale = 10_f64.powi(i32::from(decimals));
            let r = (v.rem_euclid(360.0) * scale).round() / scale;
            if r >= 360.0 { 0.0 } else { r }
        });
        self.num(v, decimals)
    }

    /// An unsigned integer, zero-padded to `width` digits.
    pub fn uint(&mut self, v: Option<u32>, width: usize) -> &mut Self {
        self.out.push(',');
        if let Some(v) = v {
            self.out.push_str(&format!("{v:0width$}"));
        }
        self
    }

    /// Literal text (a letter, a unit); null if empty.
    pub fn text(&mut self, s: &str) -> &mut Self {
        self.out.push(',');
        self.out.push_str(s);
        self
    }

    /// A UTC time `hhmmss.ss…`.
    pub fn time(&mut self, t: Option<UtcTime>, decimals: u8) -> &mut Self {
        self.out.push(',');
        if let Some(t) = t {
            t.write(decimals, self.out);
        }
        self
    }

    /// Latitude (`ddmm.mm…,N`) or longitude (`dddmm.mm…,E`) with `decimals` minute
    /// decimals; two null fields if absent.
    pub fn lat_lon(&mut self, deg: Option<f64>, is_lat: bool, decimals: u8) -> &mut Self {
        self.out.push(',');
        let Some(deg) = deg.filter(|d| d.is_finite()) else {
            self.out.push(',');
            return self;
        };
        let scale = 10_u64.pow(u32::from(decimals));
        // Round once in integer minute units so that 59.999995' carries into the degrees.
        let units = (deg.abs() * 60.0 * scale as f64).round() as u64;
        let (d, m_units) = (units / (60 * scale), units % (60 * scale));
        let (m_int, m_frac) = (m_units / scale, m_units % scale);
        let width = if is_lat { 2 } else { 3 };
        self.out.push_str(&format!("{d:0width$}{m_int:02}"));
        if decimals > 0 {
            self.out.push_str(&format!(".{m_frac:0w$}", w = decimals as usize));
        }
        let hemi = match (is_lat, deg < 0.0 && units > 0) {
            (true, false) => ",N",
            (true, true) => ",S",
            (false, false) => ",E",
            (false, true) => ",W",
        };
        self.out.push_str(hemi);
        self
    }

    /// Close with `*hh<CR><LF>`; refuses (and removes) a sentence over 82 characters.
    pub fn finish(self) -> Result<(), Error> {
        let body = &self.out[self.start + 1..];
        let len = body.len() + 4;
        if len > MAX_SENTENCE_LEN {
            self.out.truncate(self.start);
            return Err(Error::TooLong { len, max: MAX_SENTENCE_LEN });
        }
        let c = checksum(body.as_bytes());
        self.out.push_str(&format!("*{c:02X}\r\n"));
        Ok(())
    }
}

/// `v` with exactly `decimals` decimals, correctly rounded from its binary value by
/// std's formatter; never `-0.00` (a value that rounds to zero is written unsigned).
pub fn push_fixed(out: &mut String, v: f64, decimals: u8) {
    let s = format!("{v:.prec$}", prec = decimals as usize);
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => out.push_str(rest),
        _ => out.push_str(&s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_numbers() {
        let f = |v, d| {
            let mut s = String::new();
            push_fixed(&mut s, v, d);
            s
        };
        assert_eq!(f(1.0, 2), "1.00");
        assert_eq!(f(-0.001, 2), "0.00");
        assert_eq!(f(-0.5, 1), "-0.5");
        assert_eq!(f(12.345, 0), "12");
    }

    #[test]
    fn positions_carry_rounded_minutes() -> Result<(), Error> {
        let mut s = String::new();
        let mut w = SentenceWriter::new(&mut s, None, "PTEST");
        // 48.1173° = 48° 7.038'; -11.999999999° = 11° 59.99999994' → rounds to 12° 00.00000'.
        w.lat_lon(Some(48.1173), true, 3).lat_lon(Some(-11.999_999_999), false, 5).lat_lon(None, true, 3);
        w.finish()?;
        assert!(s.starts_with("$PTEST,4807.038,N,01200.00000,W,,*"), "{s}");
        Ok(())
    }

    #[test]
    fn too_long_is_refused_and_removed() {
        let mut s = String::from("keep");
        let mut w = SentenceWriter::new(&mut s, None, "PTEST");
        for _ in 0..20 {
            w.num(Some(1.0), 2);
        }
        assert!(matches!(w.finish(), Err(Error::TooLong { .. })));
        assert_eq!(s, "keep");
    }
}
