//! `sinsctl run DIR --config nav.toml --out OUTDIR`: the in-process navigation run.
//!
//! Streams `imu.csv` (or `imu.sinsrec`) and merges `gnss` / `log` by time: a measurement is
//! handed to the navigator at the first IMU sample at or after its time. Writes
//! `nav.csv`, `estimates.csv` (when the filter runs) and `events.csv`. On a bad
//! input row the outputs written so far are flushed (nothing accepted is lost)
//! before the error, which names file, line and column, is returned.

use anyhow::Context;
use recording::estimates_columns;
use recording::{CsvWriter, GnssRow, ImuRow, LogRow, NavRow, RecordingError, RowKind};
use std::io::Write;
use std::iter::Peekable;
use std::path::{Path, PathBuf};

use pipeline::config::RunConfig;
use pipeline::{EstimatesOutput, Event, NAV_EXTRA_COLUMNS, NavOutput, NavSink, Navigator, RunCounters};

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

/// A measurement stream merged by time.
struct Stream<I: Iterator> {
    rows: Option<Peekable<I>>,
}

impl<T: Copy + HasTime, E, I: Iterator<Item = Result<T, E>>> Stream<I> {
    /// The next row due at or before `t`, if any. Errors are returned as they come.
    fn next_due(&mut self, t: f64) -> Option<Result<T, E>> {
        let rows = self.rows.as_mut()?;
        match rows.peek()? {
            Ok(r) if r.time() <= t + 1e-9 => rows.next(),
            Ok(_) => None,
            Err(_) => rows.next(),
        }
    }
}

trait HasTime {
    fn time(&self) -> f64;
}
impl HasTime for recording::GnssRow {
    fn time(&self) -> f64 {
        self.t_s
    }
}
impl HasTime for recording::LogRow {
    fn time(&self) -> f64 {
        self.t_s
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
    // `[initial] align = "quay" | "sea"`: align on the leading rows first; the
    // navigation starts at the row where the alignment finished (docs/alignment.md).
    // With "given" (the default) this consumes nothing and the run is unchanged.
    let mut imu = imu.into_iter();
    let mut gnss = gnss.map(Iterator::peekable);
    let mut cfg = cfg;
    let mut first_row = None;
    let mut aligned = None;
    if let Some(mut phase) = ::pipeline::alignment_phase::AlignmentPhase::new(&cfg)? {
        let mode = phase.mode();
        let start = align_prepass(&mut phase, &mut imu, &mut gnss)?;
        let (start, row) = start.ok_or_else(|| phase.not_finished())?;
        cfg.initial = start.initial;
        // The navigation filter starts from the aligned attitude's σ (not its
        // `[estimator]` prior: with a 1° heading prior it re-learns the heading from
        // GNSS and wanders by up to 1.6° for minutes — measured, moored case).
        cfg.estimator.initial_attitude_sigma_deg = start.attitude_sigma_deg();
        first_row = Some(Ok(row));
        aligned = Some((start.event(mode), start.handover));
    }
    let mut nav = Navigator::new(cfg, gnss.is_some(), log.is_some())?;
    if let Some((_, h)) = &aligned {
        // The alignment filter's sensor errors and covariance (docs/alignment.md).
        nav.take_over(h.gyro_drift_b.into(), h.accel_bias_b.into(), h.covariance.as_slice())?;
    }
    let with_filter = nav_has_filter(&nav, gnss.is_some() || log.is_some());
    let mut outputs = FileOutputs::create(out, with_filter)?;
    if let Some((ev, _)) = &aligned {
        outputs.event(ev)?;
    }
    let result = navigate(&mut nav, first_row.into_iter().chain(imu), gnss, log, &mut outputs);
    // Whatever happened, keep what was computed.
    let flushed = outputs.flush();
    let result = result.and_then(|n| flushed.map(|()| n));
    let skipped_before_start = result?;
    Ok(RunSummary {
        counters: nav.counters(),
        skipped_before_start,
        out_dir: out.to_path_buf(),
        ignored_columns: ignored,
    })
}

/// Feed the alignment phase until it is aligned: `Some((start, row))` with the IMU
/// row the navigation starts at, `None` if the data ended first. GNSS rows are
/// handed over as to the navigator (at the first IMU row at or after their time).
fn align_prepass<E, I, G>(
    phase: &mut ::pipeline::alignment_phase::AlignmentPhase,
    imu: &mut I,
    gnss: &mut Option<Peekable<G>>,
) -> anyhow::Result<Option<(::pipeline::alignment_phase::AlignedStart, ImuRow)>>
where
    E: std::error::Error + Send + Sync + 'static,
    I: Iterator<Item = Result<ImuRow, E>>,
    G: Iterator<Item = Result<GnssRow, E>>,
{
    // Rows go in as the messages an ingest daemon would publish
    // (`pipeline::convert`), so the daemons' alignment sees the same bits.
    let mut previous_t = None;
    for row in imu.by_ref() {
        let row = row?;
        if let Some(g) = gnss.as_mut() {
            while let Some(r) = g.next_if(|r| r.as_ref().map_or(true, |r| r.t_s <= row.t_s + 1e-9)) {
                phase.push_gnss_fix(&::pipeline::convert::gnss_fix(&r?));
            }
        }
        let sample = ::pipeline::convert::imu_sample(&row, previous_t);
        previous_t = Some(row.t_s);
        if let Some(start) = phase.on_imu_sample(&sample)? {
            return Ok(Some((start, row)));
        }
    }
    Ok(None)
}

/// Feed a navigator from three time-ordered streams: every measurement is handed
/// over at the first IMU sample at or after its time. Returns the number of
/// measurement rows older than the first IMU row (unusable, skipped). This is the
/// one merge loop of `sinsctl run`, the tests and the replay tools.
pub fn navigate<S, E, I, G, L>(
    nav: &mut Navigator,
    imu: I,
    gnss: Option<G>,
    log: Option<L>,
    sink: &mut S,
) -> anyhow::Result<u64>
where
    S: NavSink,
    E: std::error::Error + Send + Sync + 'static,
    I: IntoIterator<Item = Result<ImuRow, E>>,
    G: Iterator<Item = Result<GnssRow, E>>,
    L: Iterator<Item = Result<LogRow, E>>,
{
    let mut gnss = Stream { rows: gnss.map(Iterator::peekable) };
    let mut log = Stream { rows: log.map(Iterator::peekable) };
    for row in imu {
        let row = row?;
        // Every measurement due at this sample is queued before it is integrated;
        // the navigator pairs them into epochs (one GNSS fix and one log sample each).
        while let Some(g) = gnss.next_due(row.t_s).transpose()? {
            nav.push_gnss(&g);
        }
        while let Some(l) = log.next_due(row.t_s).transpose()? {
            nav.push_log(&l);
        }
        nav.on_imu(&row, sink)?;
    }
    let skipped_before_start = nav.skipped_before_start();
    Ok(skipped_before_start)
}

/// [`navigate`] over rows already in memory (a simulation kept in a `VecSink`,
/// tests, studies). `None` for a stream the recording does not have.
pub fn navigate_rows<S: NavSink>(
    nav: &mut Navigator,
    imu: &[ImuRow],
    gnss: Option<&[GnssRow]>,
    log: Option<&[LogRow]>,
    sink: &mut S,
) -> anyhow::Result<u64> {
    navigate(
        nav,
        imu.iter().copied().map(Ok::<_, RecordingError>),
        gnss.map(|g| g.iter().copied().map(Ok)),
        log.map(|l| l.iter().copied().map(Ok)),
        sink,
    )
}

fn nav_has_filter(nav: &Navigator, have_measurements: bool) -> bool {
    have_measurements && nav.estimator().is_some()
}

/// Load `nav.toml` (or `DIR/nav.toml` when no path is given) and run.
pub fn run_with_config_file(dir: &Path, config: Option<&Path>, out: &Path) -> anyhow::Result<RunSummary> {
    let cfg_path = config.map_or_else(|| dir.join("nav.toml"), Path::to_path_buf);
    let cfg = RunConfig::from_file(&cfg_path)?;
    run(dir, cfg, out)
}
