//! NMEA log files → timed measurements (`sinsctl import-nmea`, file replay).
//!
//! A log file has one sentence per line, optionally prefixed by the time the logger
//! received it: decimal seconds (`1766145600.125 $GPGGA,…`) or an ISO 8601 UTC time
//! (`2026-12-19T12:00:00.125Z $GPGGA,…`), separated from the sentence by blanks, a
//! comma or a semicolon. The time of each measurement is then either
//!
//! * **receipt** (the prefix): `t = receipt of the epoch's first sentence − latency`
//!   — the clock of the logger, which is what an IMU logged by the same machine
//!   shares; or
//! * **UTC** (no prefix): `t` = the fix's UTC time in seconds since 1970 (seconds
//!   of day counted across midnights when no RMC/ZDA gives the date); a log
//!   sentence takes the UTC time of the last GNSS sentence before it (so it is late
//!   by up to one GNSS interval).
//!
//! `TimeBase` auto-detection: receipt if the first sentence line has a prefix.

use crate::decoder::Decoder;
use crate::field::decimal;
use crate::frame::sentence_start;
use crate::gnss::{EpochAssembler, GnssEpoch, NoSpeed, TimeCounters, WaterSpeed, log_speed};
use crate::sentence::Sentence;
use crate::time::UtcDate;
use crate::{Counters, Error};

/// The UTF-8 byte order mark some editors and Windows loggers put at the start of
/// a text file. It is not part of the first line: every reader of the project's
/// NMEA files strips it the same way ([`strip_bom`]), so the first line's time
/// prefix (and with it the time base) is read as if it were not there.
pub const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// `bytes` without a leading UTF-8 byte order mark.
#[must_use]
pub fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(UTF8_BOM).unwrap_or(bytes)
}

/// The lines of a whole file: BOM stripped, split at `<LF>`, a trailing `<CR>`
/// removed (files written on any system).
pub fn lines(data: &[u8]) -> impl Iterator<Item = &[u8]> {
    let data = strip_bom(data);
    let data = data.strip_suffix(b"\n").unwrap_or(data);
    data.split(|&b| b == b'\n').map(|l| l.strip_suffix(b"\r").unwrap_or(l))
}

/// A log-file line as every reader of the project's NMEA files takes it: the BOM
/// stripped from the first line, trailing `<CR>` (a CR CR LF line end) and blanks
/// removed; `None` for a comment line (`#` first, as in gpsd's logs).
#[must_use]
pub fn clean_line(line: &[u8], first: bool) -> Option<&[u8]> {
    let line = if first { strip_bom(line) } else { line };
    let end = line.iter().rposition(|b| !matches!(b, b'\r' | b' ' | b'\t')).map_or(0, |p| p + 1);
    let line = &line[..end];
    (line.first() != Some(&b'#')).then_some(line)
}

/// Which clock measurement times are on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeBase {
    /// The line prefixes (receipt time), minus the configured latency.
    Receipt,
    /// The sentences' UTC.
    Utc,
}

/// Import settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImportOptions {
    /// `None`: receipt if the first sentence line has a prefix, else UTC.
    pub time: Option<TimeBase>,
    /// GNSS latency subtracted from receipt times [s].
    pub gnss_latency_s: f64,
    /// Log latency subtracted from receipt times [s].
    pub log_latency_s: f64,
    /// Stale threshold of the epoch assembler [s].
    pub stale_after_s: f64,
    /// What the reader accepts (sentence length, missing checksums).
    pub read: crate::frame::ReadOptions,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            time: None,
            gnss_latency_s: 0.0,
            log_latency_s: 0.0,
            stale_after_s: 0.5,
            read: crate::frame::ReadOptions::default(),
        }
    }
}

/// One measurement with its time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measurement {
    /// A GNSS epoch (any validity; the caller keeps the references).
    Gnss(f64, GnssEpoch),
    /// A log reading.
    Log(f64, WaterSpeed),
}

/// What the import counted besides the decoder's counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ImportCounters {
    /// Lines with a prefix that is not a time (the line is still decoded: noise).
    pub bad_timestamp: u64,
    /// Sentence lines without a prefix while times come from prefixes: skipped.
    pub missing_timestamp: u64,
    /// Log sentences with status V.
    pub log_invalid: u64,
    /// Log sentences with a null speed or status.
    pub log_missing: u64,
    /// Log sentences that also had valid ground speeds (ignored).
    pub log_ground_speed_ignored: u64,
    /// Log sentences before any UTC time (UTC time base): skipped.
    pub log_without_time: u64,
    /// Measurements dropped because their time did not increase (per stream).
    pub time_not_increasing: u64,
    /// GNSS epochs without UTC timed by their line's receipt prefix.
    pub gnss_no_utc_receipt: u64,
    /// GNSS epochs without UTC and without a receipt time (UTC time base): no
    /// time to give them, dropped.
    pub gnss_no_utc_dropped: u64,
    /// Comment lines (`#` first, as in gpsd's logs): skipped.
    pub comment_lines: u64,
}

/// Split a timestamp prefix off a line: `(prefix seconds, the rest from the
/// sentence start)`. `Some(Err(()))` if there is text before the sentence that is
/// not a time (noise; the rest is still returned and decoded).
#[must_use]
pub fn split_prefix(line: &[u8]) -> (Option<Result<f64, ()>>, &[u8]) {
    let Some(start) = sentence_start(line) else { return (None, line) };
    // The tag block or `$` nearest the front that `sentence_start` allows: search the
    // first `$`/`\` so that noise inside the prefix cannot shift the sentence start.
    let first = line.iter().position(|&b| matches!(b, b'$' | b'!' | b'\\')).unwrap_or(start).min(start);
    let head = &line[..first];
    let trimmed = trim_separators(head);
    if trimmed.is_empty() {
        return (None, &line[first..]);
    }
    let t = std::str::from_utf8(trimmed).ok().and_then(|s| decimal(s).or_else(|| iso8601_utc(s)));
    (Some(t.ok_or(())), &line[first..])
}

fn trim_separators(b: &[u8]) -> &[u8] {
    let end = b.iter().rposition(|c| !matches!(c, b' ' | b'\t' | b',' | b';')).map_or(0, |p| p + 1);
    let start = b.iter().position(|c| !matches!(c, b' ' | b'\t')).unwrap_or(end);
    &b[start.min(end)..end]
}

/// `YYYY-MM-DDTHH:MM:SS[.f…][Z]` (or a space instead of `T`) → seconds since 1970 UTC.
#[must_use]
pub fn iso8601_utc(s: &str) -> Option<f64> {
    let s = s.strip_suffix('Z').unwrap_or(s);
    let b = s.as_bytes();
    if b.len() < 19
        || b[4] != b'-'
        || b[7] != b'-'
        || !matches!(b[10], b'T' | b' ')
        || b[13] != b':'
        || b[16] != b':'
    {
        return None;
    }
    let num = |r: std::ops::Range<usize>| -> Option<u32> {
        let t = &s[r];
        t.bytes().all(|c| c.is_ascii_digit()).then(|| t.parse().ok()).flatten()
    };
    let date = UtcDate::new(num(0..4)? as u16, num(5..7)? as u8, num(8..10)? as u8)?;
    let (h, m) = (num(11..13)?, num(14..16)?);
    let sec = decimal(&s[17..])?;
    if h > 23 || m > 59 || !(0.0..61.0).contains(&sec) || s[17..].starts_with(['-', '+']) {
        return None;
    }
    Some(date.days_since_unix_epoch() as f64 * 86_400.0 + f64::from(h * 3600 + m * 60) + sec)
}

/// Turns the lines of a log into measurements.
#[derive(Debug)]
pub struct Importer {
    opts: ImportOptions,
    base: Option<TimeBase>,
    decoder: Decoder,
    assembler: EpochAssembler,
    /// Counters of the import.
    pub counters: ImportCounters,
    last_utc_s: Option<f64>,
    date: Option<UtcDate>,
    day_offset_s: f64,
    last_sod: Option<f64>,
    last_t: [Option<f64>; 2],
    lines_seen: u64,
}

impl Importer {
    /// A new importer.
    #[must_use]
    pub fn new(opts: ImportOptions) -> Self {
        Self {
            opts,
            base: opts.time,
            decoder: Decoder::with_options(opts.read),
            assembler: EpochAssembler::new(opts.stale_after_s),
            counters: ImportCounters::default(),
            last_utc_s: None,
            date: None,
            day_offset_s: 0.0,
            last_sod: None,
            last_t: [None; 2],
            lines_seen: 0,
        }
    }

    /// The time base in use (after auto-detection).
    #[must_use]
    pub fn time_base(&self) -> Option<TimeBase> {
        self.base
    }

    /// The decoder's counters (malformed input by kind).
    #[must_use]
    pub fn decoder_counters(&self) -> &Counters {
        self.decoder.counters()
    }

    /// The epoch assembler's UTC checks.
    #[must_use]
    pub fn time_counters(&self) -> &TimeCounters {
        &self.assembler.counters
    }

    /// One line of the file (without line end). Returns the decoding errors (for the
    /// caller to report with the line number) and passes measurements to `on`.
    pub fn line(&mut self, line: &[u8], mut on: impl FnMut(Measurement)) -> Vec<Error> {
        self.lines_seen += 1;
        let Some(line) = clean_line(line, self.lines_seen == 1) else {
            self.counters.comment_lines += 1;
            return Vec::new();
        };
        let (prefix, rest) = split_prefix(line);
        let receipt = match prefix {
            Some(Ok(t)) => Some(t),
            Some(Err(())) => {
                self.counters.bad_timestamp += 1;
                None
            }
            None => None,
        };
        let mut errors = Vec::new();
        let mut sentences = Vec::new();
        self.decoder.line(rest, |r| match r {
            Ok(d) => sentences.push(d.sentence),
            Err(e) => errors.push(e),
        });
        for s in sentences {
            let base =
                *self.base.get_or_insert(if receipt.is_some() { TimeBase::Receipt } else { TimeBase::Utc });
            if base == TimeBase::Receipt && receipt.is_none() {
                self.counters.missing_timestamp += 1;
                continue;
            }
            self.sentence(&s, receipt, base, &mut on);
        }
        errors
    }

    /// End of file: the last GNSS epoch.
    pub fn finish(&mut self, mut on: impl FnMut(Measurement)) {
        if let Some(e) = self.assembler.finish() {
            self.emit_gnss(e, &mut on);
        }
    }

    fn sentence(
        &mut self,
        s: &Sentence,
        receipt: Option<f64>,
        base: TimeBase,
        on: &mut impl FnMut(Measurement),
    ) {
        self.track_utc(s);
        if let Some(r) = log_speed(s) {
            let w = match r {
                Ok(w) => w,
                Err(NoSpeed::Invalid) => return self.counters.log_invalid += 1,
                Err(NoSpeed::Missing) => return self.counters.log_missing += 1,
            };
            if w.ground_speed_ignored {
                self.counters.log_ground_speed_ignored += 1;
            }
            let t = match (base, receipt, self.last_utc_s) {
                (TimeBase::Receipt, Some(r), _) => r - self.opts.log_latency_s,
                (TimeBase::Utc, _, Some(u)) => u,
                _ => return self.counters.log_without_time += 1,
            };
            if self.increasing(1, t) {
                on(Measurement::Log(t, w));
            }
            return;
        }
        for e in self.assembler.push(s, receipt) {
            self.emit_gnss(e, on);
        }
    }

    fn emit_gnss(&mut self, e: GnssEpoch, on: &mut impl FnMut(Measurement)) {
        let t = match self.base {
            Some(TimeBase::Receipt) => e.receipt_s.map(|r| r - self.opts.gnss_latency_s),
            _ => self.utc_of(&e),
        };
        match (e.time, t) {
            (None, Some(_)) => self.counters.gnss_no_utc_receipt += 1,
            (None, None) => self.counters.gnss_no_utc_dropped += 1,
            _ => {}
        }
        if let Some(t) = t
            && self.increasing(0, t)
        {
            on(Measurement::Gnss(t, e));
        }
    }

    /// UTC seconds since 1970 with the date, else seconds of day + whole days counted.
    fn utc_of(&self, e: &GnssEpoch) -> Option<f64> {
        match e.date {
            Some(_) => e.utc_s(),
            None => e.time.map(|t| t.seconds_of_day() + self.day_offset_s),
        }
    }

    fn track_utc(&mut self, s: &Sentence) {
        let (time, date) = match s {
            Sentence::Gga(g) => (g.time, None),
            Sentence::Gns(g) => (g.time, None),
            Sentence::Rmc(r) => (r.time, r.date),
            Sentence::Gst(g) => (g.time, None),
            Sentence::Zda(z) => (z.time, z.date),
            _ => return,
        };
        if date.is_some() {
            self.date = date;
        }
        let Some(t) = time else { return };
        let sod = t.seconds_of_day();
        if self.last_sod.is_some_and(|p| p - sod > 43_200.0) {
            self.day_offset_s += 86_400.0;
        }
        self.last_sod = Some(sod);
        self.last_utc_s = Some(match self.date {
            Some(d) => d.days_since_unix_epoch() as f64 * 86_400.0 + sod,
            None => sod + self.day_offset_s,
        });
    }

    fn increasing(&mut self, stream: usize, t: f64) -> bool {
        if self.last_t[stream].is_some_and(|p| t <= p) {
            self.counters.time_not_increasing += 1;
            return false;
        }
        self.last_t[stream] = Some(t);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes() {
        let (p, rest) = split_prefix(b"1766145600.125 $GPHDT,1,T*00");
        assert_eq!((p, rest), (Some(Ok(1_766_145_600.125)), &b"$GPHDT,1,T*00"[..]));
        let (p, _) = split_prefix(b"2026-12-19T12:00:00.5Z,$GPHDT");
        // 2026-12-19 is day 20 806 (Python datetime), + 12 h + 0.5 s.
        assert_eq!(p, Some(Ok(20_806.0 * 86_400.0 + 43_200.5)));
        assert_eq!(split_prefix(b"$GPHDT").0, None);
        assert_eq!(split_prefix(b"junk $GPHDT").0, Some(Err(())));
        assert_eq!(split_prefix(b"\t12.5;\\s:A*00\\$GPHDT").1, b"\\s:A*00\\$GPHDT");
        assert_eq!(iso8601_utc("2026-02-30T00:00:00"), None);
    }
}
