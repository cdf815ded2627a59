//! `sinsctl import-nmea FILE --out DIR`: an NMEA 0183 log (GNSS and/or log
//! sentences, one per line, optionally prefixed by a receipt time) → `gnss.csv` and
//! `log.csv` of docs/formats.md, so recorded voyages run through `sinsctl run`.
//! docs/nmea.md describes the mapping and the times.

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
    Some(GnssRow {
        t_s,
        lat_deg: e.lat_deg?,
        lon_deg: e.lon_deg?,
        h_m: e.height_m()?,
        v_enu_mps: e.velocity_enu_mps()?,
        sigma_pos_m: sigma,
        sigma_vel_mps: None,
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
        error: None,
    };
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
            if e.kind() != nmea0183::ErrorKind::Unsupported && logged < LOGGED_ERRORS {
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
    };
    anyhow::ensure!(
        summary.gnss_rows.is_some() || summary.log_rows.is_some(),
        "{}: no GNSS fix and no log reading in {} lines ({} malformed)",
        file.display(),
        summary.lines,
        summary.malformed
    );
    Ok(summary)
}
