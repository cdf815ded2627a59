//! `sinsctl record`: the sensor streams the ingest daemons publish
//! (`sinsd/imu/v1`, `sinsd/gnss/v1`, `sinsd/log/v1`) captured into a binary
//! recording directory (`imu.sinsrec`, `gnss.sinsrec`, `log.sinsrec`,
//! docs/formats.md) that `sinsctl run DIR` reads like any other recording.
//!
//! * Each stream has its own real-time subscriber and its own file: a silent
//!   stream never stalls the others. `imu.sinsrec` is created at once (it makes
//!   the directory a recording); the GNSS and log files only when their first
//!   message arrives, so a system without them gives a recording without them.
//! * Messages become rows with `pipeline::convert::{imu_row, gnss_row, log_row}`.
//!   A row the format refuses (a non-finite required value, a time not after the
//!   previous row's, e.g. a restarted source) is skipped and counted, never fatal.
//! * Every second the files' open blocks are closed (`BinaryWriter::flush`), so
//!   a crash loses at most the last second; on any stop (SIGINT/SIGTERM,
//!   `--seconds`, END_OF_STREAM on the IMU stream, an error) what was accepted
//!   is drained, written and the files finished with their end markers.
//! * After END_OF_STREAM on the IMU stream the recorder keeps reading GNSS and
//!   log for up to [`END_GRACE`] (until their own END_OF_STREAM), because the
//!   three streams of a replay are sent by independent threads.
//! * Drops (sequence gaps: the real-time queue of 256 overflowed) are reported
//!   per stream; a real-time recorder cannot slow the system down.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use recording::binary::{BinaryError, BinaryKind, BinaryWriter, ConvertSummary, CreationInfo, StreamKind};
use recording::{GnssRow, ImuRow, LogRow};
use runtime::{
    EventLoop, Exit, Flow, IpcConfig, LoopOptions, Message, PortConfig, Signals, Subscriber, Systemd,
    create_node,
};
use shared_types::messages::{GnssFix, Header, ImuSample, LogSpeed};

use super::monitor::realtime_hint;

/// How long GNSS and log are still read after the IMU stream ended.
pub const END_GRACE: Duration = Duration::from_millis(500);
/// How often the open blocks are closed (what a crash can lose at most).
const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// What to record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Output directory (created; it must not hold a recording already).
    pub out: PathBuf,
    /// Also export `imu.csv`, `gnss.csv`, `log.csv` at the end.
    pub csv: bool,
    /// Stop after this long (`None`: at END_OF_STREAM or a stop signal).
    pub duration: Option<Duration>,
}

/// Why the recording stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// END_OF_STREAM on the IMU stream (a replay into the system finished).
    EndOfStream,
    /// The `--seconds` limit.
    Duration,
    /// SIGINT or SIGTERM.
    Signal,
}

/// Counts of one stream.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StreamCounts {
    /// Messages received (without END_OF_STREAM markers).
    pub received: u64,
    /// Rows written.
    pub written: u64,
    /// Rows the format refused (skipped).
    pub refused: u64,
    /// The first refusal's reason.
    pub first_refusal: Option<String>,
    /// Messages lost before they were read (sequence gaps).
    pub drops: u64,
    /// END_OF_STREAM seen.
    pub ended: bool,
    /// The file was created.
    pub file: Option<PathBuf>,
}

/// What a recording run did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordSummary {
    /// IMU stream.
    pub imu: StreamCounts,
    /// GNSS stream.
    pub gnss: StreamCounts,
    /// Log stream.
    pub log: StreamCounts,
    /// Why it stopped.
    pub stopped: StopReason,
    /// The CSV export, if asked for.
    pub csv: Option<ConvertSummary>,
}

impl RecordSummary {
    /// Drops of all three streams.
    #[must_use]
    pub fn drops(&self) -> u64 {
        self.imu.drops + self.gnss.drops + self.log.drops
    }
}

/// One stream: its subscriber (shared with the event loop, which waits on it)
/// and its file, created on first use.
struct Stream<'a, M: Message, K: BinaryKind> {
    kind: StreamKind,
    sub: &'a Subscriber<M>,
    to_row: fn(&M) -> K,
    writer: Option<BinaryWriter<K>>,
    counts: StreamCounts,
}

impl<'a, M: Message, K: BinaryKind> Stream<'a, M, K> {
    fn new(kind: StreamKind, sub: &'a Subscriber<M>, to_row: fn(&M) -> K) -> Self {
        Self { kind, sub, to_row, writer: None, counts: StreamCounts::default() }
    }

    fn open(&mut self, dir: &Path, info: &CreationInfo) -> Result<&mut BinaryWriter<K>, BinaryError> {
        let w = match self.writer.take() {
            Some(w) => w,
            None => {
                let path = dir.join(self.kind.file_name());
                let w = BinaryWriter::create(&path, info)?;
                self.counts.file = Some(path);
                w
            }
        };
        Ok(self.writer.insert(w))
    }

    /// Receive and write everything queued.
    fn drain(&mut self, dir: &Path, info: &CreationInfo) -> anyhow::Result<()> {
        while let Some(m) = self.sub.receive()? {
            if m.header().has(Header::END_OF_STREAM) {
                self.counts.ended = true;
                continue;
            }
            self.counts.received += 1;
            let row = (self.to_row)(&m);
            match self.open(dir, info)?.write(&row) {
                Ok(()) => self.counts.written += 1,
                Err(e @ BinaryError::BadValue { .. }) => {
                    self.counts.refused += 1;
                    if self.counts.first_refusal.is_none() {
                        self.counts.first_refusal = Some(e.to_string());
                    }
                }
                Err(e) => return Err(e.into()),
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), BinaryError> {
        self.writer.as_mut().map_or(Ok(()), BinaryWriter::flush)
    }

    /// Finish the file (end marker) and take the counts.
    fn finish(&mut self) -> Result<StreamCounts, BinaryError> {
        if let Some(w) = self.writer.take() {
            w.finish()?;
        }
        let mut c = std::mem::take(&mut self.counts);
        c.drops = self.sub.drops();
        Ok(c)
    }

    /// Ended, or nobody publishes it and nothing came (nothing more to wait for).
    fn done(&self) -> bool {
        self.counts.ended || (self.sub.publishers() == 0 && self.counts.received == 0)
    }
}

/// `sinsctl record`: capture the three sensor streams into `opts.out` until
/// END_OF_STREAM on the IMU stream, `opts.duration` or a stop signal; a summary
/// goes to `out`. `config_file` names the configuration in errors.
pub fn record(
    ipc: &IpcConfig,
    config_file: &Path,
    opts: &RecordOptions,
    signals: Option<&Signals>,
    out: &mut impl Write,
) -> anyhow::Result<RecordSummary> {
    let dir = &opts.out;
    // Never mix with an earlier recording (a stale gnss.sinsrec beside a new
    // imu.sinsrec would be read as part of it).
    for name in ["imu.sinsrec", "gnss.sinsrec", "log.sinsrec", "imu.csv", "gnss.csv", "log.csv"] {
        let p = dir.join(name);
        anyhow::ensure!(!p.exists(), "{} already exists: record into a new or empty directory", p.display());
    }
    std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    let iox = ipc.iceoryx2(config_file)?;
    let prefix = iox.global.prefix.to_string();
    let (node, _) = create_node("sinsctl-record", &iox)?;
    let ports = PortConfig::realtime();
    let imu_sub = realtime_hint(Subscriber::<ImuSample>::create(&node, &ports))?;
    let gnss_sub = realtime_hint(Subscriber::<GnssFix>::create(&node, &ports))?;
    let log_sub = realtime_hint(Subscriber::<LogSpeed>::create(&node, &ports))?;
    let mut imu =
        Stream::new(StreamKind::Imu, &imu_sub, pipeline::convert::imu_row as fn(&ImuSample) -> ImuRow);
    let mut gnss =
        Stream::new(StreamKind::Gnss, &gnss_sub, pipeline::convert::gnss_row as fn(&GnssFix) -> GnssRow);
    let mut log =
        Stream::new(StreamKind::Log, &log_sub, pipeline::convert::log_row as fn(&LogSpeed) -> LogRow);
    let mut info = CreationInfo::now(format!("sinsctl record, iceoryx2 prefix `{prefix}`"));
    info.tool = Some(format!("sinsctl {}", env!("CARGO_PKG_VERSION")));
    imu.open(dir, &info)?;
    writeln!(
        out,
        "recording {}, {}, {} (prefix {prefix}) into {}; Ctrl-C stops",
        ImuSample::TOPIC.service,
        GnssFix::TOPIC.service,
        LogSpeed::TOPIC.service,
        dir.display()
    )?;

    let start = Instant::now();
    let mut last_flush = start;
    let mut imu_end: Option<Instant> = None;
    let mut stopped = StopReason::Signal;
    let mut error: Option<anyhow::Error> = None;
    let ev = EventLoop::new(LoopOptions { tick: Some(Duration::from_millis(50)), ..LoopOptions::default() })?;
    let run = ev.run(&[&imu_sub, &gnss_sub, &log_sub], signals, &Systemd::without_watchdog(), |_| {
        let r = (|| -> anyhow::Result<Flow> {
            // Every wake drains all three: cheap, and no stream waits for its own wake-up.
            imu.drain(dir, &info)?;
            gnss.drain(dir, &info)?;
            log.drain(dir, &info)?;
            let now = Instant::now();
            if now.duration_since(last_flush) >= FLUSH_EVERY {
                last_flush = now;
                imu.flush()?;
                gnss.flush()?;
                log.flush()?;
            }
            if imu.counts.ended {
                let t = *imu_end.get_or_insert(now);
                if (gnss.done() && log.done()) || now.duration_since(t) >= END_GRACE {
                    stopped = StopReason::EndOfStream;
                    return Ok(Flow::Stop);
                }
            }
            if opts.duration.is_some_and(|d| now.duration_since(start) >= d) {
                stopped = StopReason::Duration;
                return Ok(Flow::Stop);
            }
            Ok(Flow::Continue)
        })();
        r.unwrap_or_else(|e| {
            error = Some(e);
            Flow::Stop
        })
    });
    // Whatever stopped the loop: write what was accepted and close the files.
    let drained = if error.is_none() {
        imu.drain(dir, &info).and_then(|()| gnss.drain(dir, &info)).and_then(|()| log.drain(dir, &info))
    } else {
        Ok(())
    };
    let finished = (imu.finish(), gnss.finish(), log.finish());
    let exit = run?;
    if let Some(e) = error {
        return Err(e.context(format!("recording into {} (the files hold what came before)", dir.display())));
    }
    drained?;
    let (imu_c, gnss_c, log_c) = (finished.0?, finished.1?, finished.2?);
    if exit == Exit::Signal {
        stopped = StopReason::Signal;
    }
    drop((imu, gnss, log));
    drop((imu_sub, gnss_sub, log_sub));
    drop(node);
    let csv = if opts.csv { Some(recording::binary::binary_to_csv(dir, dir)?) } else { None };
    let summary = RecordSummary { imu: imu_c, gnss: gnss_c, log: log_c, stopped, csv };
    print_summary(&summary, start.elapsed(), dir, out)?;
    Ok(summary)
}

fn print_summary(s: &RecordSummary, took: Duration, dir: &Path, out: &mut impl Write) -> std::io::Result<()> {
    let why = match s.stopped {
        StopReason::EndOfStream => "end of the IMU stream",
        StopReason::Duration => "time limit",
        StopReason::Signal => "stop signal",
    };
    writeln!(out, "stopped after {:.1} s ({why})", took.as_secs_f64())?;
    for (name, c) in [("imu", &s.imu), ("gnss", &s.gnss), ("log", &s.log)] {
        let file = c.file.as_ref().map_or_else(|| "no file".to_string(), |f| f.display().to_string());
        write!(
            out,
            "{name:>4}: {} rows written, {} dropped, {} refused -> {file}",
            c.written, c.drops, c.refused
        )?;
        match &c.first_refusal {
            Some(why) => writeln!(out, " (first: {why})")?,
            None => writeln!(out)?,
        }
    }
    if s.imu.written == 0 {
        writeln!(out, "warning: no IMU sample arrived: is sinsd-imu running with this prefix?")?;
    }
    if s.drops() > 0 {
        writeln!(out, "warning: {} messages were lost before the recorder read them", s.drops())?;
    }
    if let Some(c) = &s.csv {
        let n = |x: Option<u64>| x.map_or_else(|| "no".to_string(), |n| n.to_string());
        writeln!(out, "csv: {} imu, {} gnss, {} log rows exported", c.imu, n(c.gnss), n(c.log))?;
    }
    writeln!(out, "navigate it with: sinsctl run {} --config NAV.toml --out OUT", dir.display())
}

/// clap value parser of `--seconds`: a positive duration.
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(format!("must be positive, got {v}")) }
}
