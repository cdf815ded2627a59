//! `sinsctl run DIR --config nav.toml --out OUTDIR`: the in-process navigation run.
//!
//! Streams `imu.csv` (or `imu.sinsrec`), `gnss` and `log` into the navigator
//! (`pipeline::Navigator`, merged by `pipeline::TimeMerge`). Writes
//! `nav.csv`, `estimates.csv` (when the filter runs) and `events.csv`. On a bad
//! input row the outputs written so far are flushed (nothing accepted is lost)
//! before the error, which names file, line and column, is returned.

use anyhow::Context;
use recording::estimates_columns;
use recording::{CsvWriter, NavRow, RowKind};
use std::io::Write;
use std::path::{Path, PathBuf};

use pipeline::config::RunConfig;
use pipeline::{
    EstimatesOutput, Event, NAV_EXTRA_COLUMNS, NavOutput, NavSink, Navigator, RunCounters, TimeMerge,
};

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// The navigator's counters.
    pub counters: RunCounters,
    /// Rows of `gnss.csv` / `log.csv` before the first IMU row (not usable).
    pub skipped_before_start: u64,
    /// Output directory.
    pub out_dir: PathBuf,
    /// Input columns that were not recognised (file: column).
    pub ignored_columns: Vec<String>,
}

/// CSV outputs of a run.
pub struct FileOutputs {
    /// `nav.csv`: the ten contract columns, then the status columns; a σ that
    /// does not exist (free inertial) is written as an empty field, never NaN.
    nav: CsvWriter,
    nav_row: Vec<Option<f64>>,
    estimates: Option<CsvWriter>,
    events: std::io::BufWriter<std::fs::File>,
    row: Vec<f64>,
}

impl std::fmt::Debug for FileOutputs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FileOutputs").field("estimates", &self.estimates.is_some()).finish_non_exhaustive()
    }
}

impl NavSink for FileOutputs {
    fn nav(&mut self, out: &NavOutput) -> anyhow::Result<()> {
        let mut slots = [0.0; 10];
        out.row.to_slots(&mut slots);
        self.nav_row.clear();
        self.nav_row.extend(slots.iter().chain(out.extras().iter()).map(|&v| v.is_finite().then_some(v)));
        Ok(self.nav.write_row_opt(&self.nav_row)?)
    }
    fn estimates(&mut self, out: &EstimatesOutput) -> anyhow::Result<()> {
        if let Some(w) = self.estimates.as_mut() {
            self.row.clear();
            self.row.push(out.t_s);
            self.row.extend_from_slice(&out.values);
            self.row.extend_from_slice(&out.sigmas);
            w.write_row(&self.row)?;
        }
        Ok(())
    }
    fn event(&mut self, ev: &Event) -> anyhow::Result<()> {
        let detail = ev.detail.replace(',', ";");
        writeln!(self.events, "{},{},{}", ev.t_s, ev.kind, detail).context("writing events.csv")?;
        tracing::info!(t_s = ev.t_s, kind = ev.kind, "{detail}");
        Ok(())
    }
}

impl FileOutputs {
    /// Create `nav.csv`, `events.csv` and (with the filter) `estimates.csv` in `out`.
    pub fn create(out: &Path, with_filter: bool) -> anyhow::Result<Self> {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        let columns: Vec<&str> =
            NavRow::COLUMNS.iter().map(|c| c.name).chain(NAV_EXTRA_COLUMNS.iter().copied()).collect();
        let nav = CsvWriter::create(out.join("nav.csv"), &columns)?;
        let estimates = if with_filter {
            Some(CsvWriter::create(out.join("estimates.csv"), &estimates_columns())?)
        } else {
            None
        };
        let path = out.join("events.csv");
        let file = std::fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        let mut events = std::io::BufWriter::new(file);
        writeln!(events, "t_s,kind,detail")?;
        Ok(Self {
            nav,
            nav_row: Vec::with_capacity(columns.len()),
            estimates,
            events,
            row: Vec::with_capacity(17),
        })
    }

    /// Flush every file.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        self.nav.flush()?;
        if let Some(w) = self.estimates.as_mut() {
            w.flush()?;
        }
        self.events.flush().context("writing events.csv")
    }
}

/// Run the navigation on recording `dir` with configuration `cfg`, writing into `out`.
pub fn run(dir: &Path, cfg: RunConfig, out: &Path) -> anyhow::Result<RunSummary> {
    // CSV or the binary `.sinsrec` streams (chosen by what the directory holds:
    // binary when `imu.sinsrec` exists); both yield the same rows.
    let streams = recording::binary::open_sensor_streams(dir, None)?;
    let (imu, gnss, log) = (streams.imu, streams.gnss, streams.log);
    let mut ignored: Vec<String> = Vec::new();
    for (name, cols) in [
        ("imu", imu.ignored_columns().to_vec()),
        ("gnss", gnss.as_ref().map(|r| r.ignored_columns().to_vec()).unwrap_or_default()),
        ("log", log.as_ref().map(|r| r.ignored_columns().to_vec()).unwrap_or_default()),
    ] {
        for c in cols {
            tracing::warn!(file = name, column = %c, "column not recognised, ignored");
            ignored.push(format!("{name}: {c}"));
        }
    }
    let mut source = TimeMerge::new(imu, gnss, log);
    let mut nav = Navigator::for_source(cfg, &source)?;
    let mut outputs = FileOutputs::create(out, nav.has_filter())?;
    let result = nav.run(&mut source, &mut outputs);
    // Whatever happened, keep what was computed.
    let flushed = outputs.flush();
    result?;
    flushed?;
    Ok(RunSummary {
        counters: nav.counters(),
        skipped_before_start: nav.skipped_before_start(),
        out_dir: out.to_path_buf(),
        ignored_columns: ignored,
    })
}

/// Load `nav.toml` (or `DIR/nav.toml` when no path is given) and run.
pub fn run_with_config_file(dir: &Path, config: Option<&Path>, out: &Path) -> anyhow::Result<RunSummary> {
    // Missing files said once, each as what it is (issue 20, item 5): the config
    // error's own text would repeat the OS error, and a missing recording
    // directory would be reported as its missing `nav.toml`.
    anyhow::ensure!(dir.is_dir(), "{}: no such recording directory", dir.display());
    let cfg_path = config.map_or_else(|| dir.join("nav.toml"), Path::to_path_buf);
    anyhow::ensure!(
        cfg_path.is_file(),
        "{}: no such navigation config{}",
        cfg_path.display(),
        if config.is_none() { " (the recording's own; give another with --config)" } else { "" }
    );
    let cfg = RunConfig::from_file(&cfg_path)?;
    run(dir, cfg, out)
}
