//! `sinsctl import-nmea FILE --out DIR`: an NMEA 0183 log (GNSS and/or log
//! sentences, one per line, optionally prefixed by a receipt time) → `gnss.csv` and
//! `log.csv` of docs/formats.md, so recorded voyages run through `sinsctl run`.
//! docs/nmea.md describes the mapping and the times.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use anyhow::Context;
use nmea0183::gnss::{GnssEpoch, WaterSpeed, is_reference};
use nmea0183::import::{ImportOptions, Importer, Measurement, TimeBase};
use recording::{GnssRow, GnssWriter, LogRow, LogWriter};

/// How many malformed lines are logged individually (the rest are counted).
const LOGGED_ERRORS: usize = 20;

/// What an import did.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportSummary {
    /// Rows written to gnss.csv (`None`: file not written, no GNSS fix).
    pub gnss_rows: Option<u64>,
    /// Rows written to log.csv (`None`: no log reading).
    pub log_rows: Option<u64>,
    /// GNSS epochs that were not a reference (no fix, dead reckoning) or lacked
    /// position, height or velocity: not written.
    pub gnss_skipped: u64,
    /// Lines read.
    pub lines: u64,
    /// Malformed lines (every decoder error kind but "unsupported").
    pub malformed: u64,
    /// Well-formed sentences this codec does not read (GSV, GSA, ...).
    pub unsupported: u64,
    /// The time base used.
    pub time_base: Option<TimeBase>,
    /// Human-readable counters, one `name=value` per entry.
    pub details: Vec<(String, u64)>,
    /// Rows written without height (`h_m` blank).
    pub gnss_no_height: u64,
    /// Rows written without velocity (`ve_mps`, `vn_mps` blank).
    pub gnss_no_velocity: u64,
    /// Rows whose velocity is the zero of a null course at low speed (σ = speed).
    pub gnss_rest_velocity: u64,
    /// Unsupported sentences by formatter (`GSV`, `!AIVDM`, …).
    pub unsupported_by_type: Vec<(String, u64)>,
    /// Malformed input by reason: (reason, count, first line number).
    pub malformed_by_reason: Vec<(String, u64, u64)>,
}

impl ImportSummary {
    /// The table printed at the end of every import (and in the error of a refused
    /// file): fixes used, fixes without height/velocity, unsupported sentences by
    /// type, malformed input by reason with the first line of each.
    #[must_use]
    pub fn table(&self) -> String {
        let mut t = String::new();
        let rows = self.gnss_rows.unwrap_or(0);
        let _ = writeln!(t, "  | what | count | first line |");
        let _ = writeln!(t, "  |---|---|---|");
        let _ = writeln!(t, "  | GNSS fixes used (gnss.csv rows) | {rows} | |");
        let _ = writeln!(t, "  | … of which without height (h_m blank) | {} | |", self.gnss_no_height);
        let _ = writeln!(t, "  | … of which without velocity (ve/vn blank) | {} | |", self.gnss_no_velocity);
        let _ = writeln!(
            t,
            "  | … of which at rest (null course at low speed: v = 0, σ = speed) | {} | |",
            self.gnss_rest_velocity
        );
        let _ = writeln!(
            t,
            "  | GNSS epochs not used (no fix, dead reckoning, no position) | {} | |",
            self.gnss_skipped
        );
        let _ = writeln!(t, "  | log readings used (log.csv rows) | {} | |", self.log_rows.unwrap_or(0));
        for (k, v) in &self.unsupported_by_type {
            let _ = writeln!(t, "  | unsupported {k} | {v} | |");
        }
        for (k, v, line) in &self.malformed_by_reason {
            let _ = writeln!(t, "  | malformed: {k} | {v} | {line} |");
        }
        for (k, v) in &self.details {
            if !k.starts_with("decode.") {
                let _ = writeln!(t, "  | {k} | {v} | |");
            }
        }
        t
    }
}

/// The gnss.csv row of a reference epoch at `t_s`: GST's σ_E, σ_N → the per-axis
/// horizontal σ as their RMS (gnss.csv has one horizontal σ, applied to E and N).
#[must_use]
pub fn gnss_row(t_s: f64, e: &GnssEpoch) -> Option<GnssRow> {
    if !is_reference(e.fix_quality()) {
        return None;
    }
    let sigma = e.sigma_pos_enu_m.and_then(|[se, sn, _]| {
        let s = ((se * se + sn * sn) / 2.0).sqrt();
        s.is_finite().then_some(s)
    });
    // Height and velocity blank (NaN) when the receiver gave none (issue 16).
    let v = e.velocity();
    Some(GnssRow {
        t_s,
        lat_deg: e.lat_deg?,
        lon_deg: e.lon_deg?,
        h_m: e.height_m().unwrap_or(f64::NAN),
        v_enu_mps: v.map_or([f64::NAN; 3], |v| v.v_enu_mps),
        sigma_pos_m: sigma,
        sigma_vel_mps: v.and_then(|v| v.sigma_mps),
    })
}

/// The log.csv row of a reading.
#[must_use]
pub fn log_row(t_s: f64, w: &WaterSpeed) -> LogRow {
    LogRow { t_s, v_long_mps: w.v_long_mps, v_trans_mps: w.v_trans_mps }
}

struct Writers {
    out: PathBuf,
    gnss: Option<GnssWriter>,
    log: Option<LogWriter>,
    counts: (u64, u64),
    skipped: u64,
    geoidal: u64,
    no_height: u64,
    no_velocity: u64,
    rest: u64,
    error: Option<anyhow::Error>,
}

impl Writers {
    fn take(&mut self, m: Measurement) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.write(m) {
            self.error = Some(e);
        }
    }

    fn write(&mut self, m: Measurement) -> anyhow::Result<()> {
        match m {
            Measurement::Gnss(t, e) => {
                let Some(row) = gnss_row(t, &e) else {
                    self.skipped += 1;
                    return Ok(());
                };
                self.geoidal += u64::from(e.height_is_geoidal());
                self.no_height += u64::from(row.h_m.is_nan());
                self.no_velocity += u64::from(row.v_enu_mps[0].is_nan());
                self.rest += u64::from(row.sigma_vel_mps.is_some());
                if self.gnss.is_none() {
                    self.gnss = Some(GnssWriter::create(self.out.join("gnss.csv"), &[] as &[&str])?);
                }
                if let Some(w) = self.gnss.as_mut() {
                    w.write(&row)?;
                    self.counts.0 += 1;
                }
            }
            Measurement::Log(t, w) => {
                if self.log.is_none() {
                    self.log = Some(LogWriter::create(self.out.join("log.csv"), &[] as &[&str])?);
                }
                if let Some(lw) = self.log.as_mut() {
                    lw.write(&log_row(t, &w))?;
                    self.counts.1 += 1;
                }
            }
        }
        Ok(())
    }
}

/// Convert `file` into `out/gnss.csv` and `out/log.csv`. Refuses to overwrite them.
pub fn import_nmea(file: &Path, out: &Path, opts: &ImportOptions) -> anyhow::Result<ImportSummary> {
    let input = std::fs::File::open(file).with_context(|| format!("cannot open {}", file.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    for name in ["gnss.csv", "log.csv"] {
        let p = out.join(name);
        anyhow::ensure!(!p.exists(), "{} exists: import-nmea does not overwrite it", p.display());
    }
    let mut w = Writers {
        out: out.to_path_buf(),
        gnss: None,
        log: None,
        counts: (0, 0),
        skipped: 0,
        geoidal: 0,
        no_height: 0,
        no_velocity: 0,
        rest: 0,
        error: None,
    };
    let mut unsupported: BTreeMap<String, u64> = BTreeMap::new();
    let mut first_line: BTreeMap<&'static str, u64> = BTreeMap::new();
    let mut imp = Importer::new(*opts);
    let mut reader = BufReader::new(input);
    let mut buf = Vec::new();
    let (mut lineno, mut logged) = (0_u64, 0_usize);
    loop {
        buf.clear();
        let n = reader.read_until(b'\n', &mut buf).with_context(|| format!("reading {}", file.display()))?;
        if n == 0 {
            break;
        }
        lineno += 1;
        while matches!(buf.last(), Some(b'\n' | b'\r')) {
            buf.pop();
        }
        for e in imp.line(&buf, |m| w.take(m)) {
            if let nmea0183::Error::Unsupported(name) = &e {
                *unsupported.entry(name.clone()).or_default() += 1;
                continue;
            }
            first_line.entry(e.kind().name()).or_insert(lineno);
            if logged < LOGGED_ERRORS {
                logged += 1;
                tracing::warn!("{}:{lineno}: {e}", file.display());
            }
        }
        if let Some(e) = w.error.take() {
            return Err(e.context(format!("{}:{lineno}", file.display())));
        }
    }
    imp.finish(|m| w.take(m));
    if let Some(e) = w.error.take() {
        return Err(e);
    }
    if let Some(g) = w.gnss.as_mut() {
        g.flush()?;
    }
    if let Some(l) = w.log.as_mut() {
        l.flush()?;
    }
    let dc = *imp.decoder_counters();
    let (ic, tc) = (imp.counters, *imp.time_counters());
    let mut details: Vec<(String, u64)> = nmea0183::ErrorKind::ALL
        .iter()
        .filter(|k| dc.of(**k) > 0)
        .map(|k| (format!("decode.{}", k.name()), dc.of(*k)))
        .collect();
    for (name, v) in [
        ("sentences", dc.sentences),
        ("gnss.repeated_utc", tc.repeated),
        ("gnss.backwards_utc", tc.backwards),
        ("gnss.stale", tc.stale),
        ("gnss.incomplete", tc.incomplete),
        ("gnss.no_utc_timed_by_receipt", ic.gnss_no_utc_receipt),
        ("gnss.no_utc_no_receipt_dropped", ic.gnss_no_utc_dropped),
        ("decode.long_sentence_accepted", dc.long_sentences),
        ("decode.missing_checksum_accepted", dc.missing_checksum),
        ("comment_lines", ic.comment_lines),
        ("gnss.height_without_geoid_separation", w.geoidal),
        ("log.status_invalid", ic.log_invalid),
        ("log.null_speed", ic.log_missing),
        ("log.ground_speed_ignored", ic.log_ground_speed_ignored),
        ("log.without_time", ic.log_without_time),
        ("time.bad_prefix", ic.bad_timestamp),
        ("time.missing_prefix", ic.missing_timestamp),
        ("time.not_increasing", ic.time_not_increasing),
    ] {
        if v > 0 {
            details.push((name.to_string(), v));
        }
    }
    let summary = ImportSummary {
        gnss_rows: w.gnss.is_some().then_some(w.counts.0),
        log_rows: w.log.is_some().then_some(w.counts.1),
        gnss_skipped: w.skipped,
        lines: lineno,
        malformed: dc.malformed(),
        unsupported: dc.of(nmea0183::ErrorKind::Unsupported),
        time_base: imp.time_base(),
        details,
        gnss_no_height: w.no_height,
        gnss_no_velocity: w.no_velocity,
        gnss_rest_velocity: w.rest,
        unsupported_by_type: unsupported.into_iter().collect(),
        malformed_by_reason: nmea0183::ErrorKind::ALL
            .iter()
            .filter(|k| **k != nmea0183::ErrorKind::Unsupported && dc.of(**k) > 0)
            .map(|k| (k.name().to_string(), dc.of(*k), first_line.get(k.name()).copied().unwrap_or(0)))
            .collect(),
    };
    anyhow::ensure!(
        summary.gnss_rows.is_some() || summary.log_rows.is_some(),
        "{}: no GNSS fix and no log reading in {} lines ({} malformed, {} unsupported)\n{}",
        file.display(),
        summary.lines,
        summary.malformed,
        summary.unsupported,
        summary.table()
    );
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(body: &str) -> String {
        format!("${body}*{:02X}\n", nmea0183::frame::checksum(body.as_bytes()))
    }

    #[test]
    fn fixes_without_height_or_course_become_rows_with_blanks() {
        let dir = tempfile::tempdir().expect("tmp");
        let file = dir.path().join("in.nmea");
        // RMC only (no height), course blank at 0.117 kn (u-blox, neo-m8n.log),
        // then an RMC with course blank at 5 kn (no velocity).
        let text = [
            line("GNRMC,171926.00,A,4404.14063,N,12118.85478,W,0.117,,180315,,,A"),
            line("GNRMC,171927.00,A,4404.14058,N,12118.85475,W,5.0,,180315,,,A"),
        ]
        .concat();
        std::fs::write(&file, text).expect("write");
        let s = import_nmea(&file, &dir.path().join("out"), &ImportOptions::default()).expect("import");
        assert_eq!(
            (s.gnss_rows, s.gnss_no_height, s.gnss_no_velocity, s.gnss_rest_velocity),
            (Some(2), 2, 1, 1)
        );
        let csv = std::fs::read_to_string(dir.path().join("out/gnss.csv")).expect("gnss.csv");
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        // σ_v of the rest row = the reported speed 0.117 kn = 0.0602 m/s (> the 0.05 floor).
        let f: Vec<&str> = rows[0].split(',').collect();
        assert_eq!((f[3], f[4], f[5]), ("", "0.0", "0.0"), "{}", rows[0]);
        let sv: f64 = f[8].parse().expect("sigma_vel");
        assert!((sv - 0.117 * 1852.0 / 3600.0).abs() < 1e-12, "{sv}");
        let f: Vec<&str> = rows[1].split(',').collect();
        assert_eq!((f[3], f[4], f[5]), ("", "", ""), "{}", rows[1]);
        assert!(s.table().contains("without velocity (ve/vn blank) | 1 |"), "{}", s.table());
    }

    #[test]
    fn a_refused_file_prints_the_table() {
        let dir = tempfile::tempdir().expect("tmp");
        let file = dir.path().join("in.nmea");
        let bad = line("GPGGA,120000,5955.0,N,01030.0,E,1,8,0.9,10.0,M,20.0,M,,").replace('*', "*0");
        std::fs::write(&file, format!("{}{bad}", line("GPGSV,1,1,00"))).expect("write");
        let e = import_nmea(&file, &dir.path().join("out"), &ImportOptions::default()).expect_err("nothing");
        let msg = format!("{e:#}");
        assert!(msg.contains("unsupported GSV | 1"), "{msg}");
        assert!(msg.contains("malformed: bad_checksum_digits | 1 | 2 |"), "{msg}");
    }
}
