//! The long voyage through the six daemons, to show that it runs through `sinsctl
//! run` and through the daemons at accelerated speed with flat memory and nothing
//! dropped (docs/benchmarks.md, "The 72-hour voyage through the six daemons"): the
//! scenario is simulated once into a binary recording (`.sinsrec`, 56 B per IMU
//! row: 1.45 GB for 72 h at 100 Hz, CSV would be ≈ 3.5 GB and 3× slower to read),
//! then
//!
//! 1. `sinsctl run` in process on it (`nav.csv`, `estimates.csv`, `events.csv`);
//! 2. the six `sinsd-*` binaries in lockstep with the recording replayed as fast
//!    as they take it (`Speed::Max`: back-pressure, no sample can be lost), their
//!    `NavState`/`ManeuverState`/`Estimates` joined into the same files by the
//!    system recorder, scored against the truth as the rows come; every second
//!    of wall time the resident memory of each daemon (`/proc/PID/status`
//!    VmRSS, VmHWM) is sampled with the sensor time reached, and the daemons'
//!    `Health` reports (drops, last error) are read;
//! 3. the two runs compared: `nav.csv` and `estimates.csv` byte for byte, and the
//!    events the daemons log (estimator: mode and integrity events; integrator:
//!    IMU fault events) against `events.csv` (time, kind, detail).
//!
//! This is `sinsd_system::run_system` (which `sinsctl demo` and the lockstep test
//! use) with the memory sampling and the health subscription added: the same
//! launch, replay and recorder pieces, in the same order.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Context;
use pipeline::{EstimatesOutput, Event, NavOutput, NavSink};
use recording::binary::{CreationInfo, GnssBinWriter, ImuBinWriter, LogBinWriter};
use recording::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use runtime::{IpcConfig, PortConfig, create_node, remove_global_segment};
use sim::{RecordSink, Scenario, SinkError};
use sinsd::Timing;
use sinsd::config::Sensors;
use sinsd::system::launch::{DAEMONS, DaemonCommand, System, SystemSpec, has_error, health_subscriber};
use sinsd::system::recorder::{Recorded, Recorder};
use sinsd::system::replay::{Replay, Speed};
use sinsd::system::unique_prefix;

use crate::voyage::{Scorer, VoyageReport};

/// Resident memory of one process at one moment.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Memory {
    /// VmRSS [kB].
    pub rss_kb: u64,
    /// VmHWM (peak resident) [kB].
    pub hwm_kb: u64,
}

/// `/proc/PID/status` VmRSS and VmHWM of `pid` (`None` when it has exited).
#[must_use]
pub fn proc_memory(pid: u32) -> Option<Memory> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| -> Option<u64> {
        s.lines().find(|l| l.starts_with(name))?.split_whitespace().nth(1)?.parse().ok()
    };
    Some(Memory { rss_kb: field("VmRSS:")?, hwm_kb: field("VmHWM:")? })
}

/// The memory of the six daemons (in [`DAEMONS`] order) and of this process (the
/// replay threads and the recorder) when the recorder had reached `t_s`.
#[derive(Debug, Clone, Copy, Default)]
pub struct MemorySample {
    /// Sensor time of the last row written [s].
    pub t_s: f64,
    /// Wall time since the replay started [s].
    pub wall_s: f64,
    /// Each daemon's (zero if it could not be read).
    pub daemons: [Memory; 6],
    /// This process's.
    pub harness: Memory,
}

/// What the daemons reported of themselves (their last `Health` per daemon).
#[derive(Debug, Clone, Default)]
pub struct DaemonHealth {
    /// Largest `drops` reported.
    pub drops: u64,
    /// Last error text, if one was reported.
    pub last_error: Option<String>,
    /// Health reports received.
    pub reports: u64,
}

/// One event as written to `events.csv` or logged by a daemon.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedEvent {
    /// Time [s].
    pub t_s: f64,
    /// Kind.
    pub kind: String,
    /// Detail (commas as `;`, as `events.csv` writes them).
    pub detail: String,
}

/// The daemons' run.
#[derive(Debug, Clone, Default)]
pub struct DaemonRun {
    /// The recorder's counts (samples joined, estimates, sequence gaps).
    pub recorded: Recorded,
    /// Messages replayed per stream (imu, gnss, log).
    pub replayed: [u64; 3],
    /// Wall time from the first sample sent to the last row written.
    pub wall: Duration,
    /// Memory, about once a second of wall time.
    pub memory: Vec<MemorySample>,
    /// Health by daemon name.
    pub health: BTreeMap<String, DaemonHealth>,
    /// The events the estimator and integrator logged.
    pub events: Vec<LoggedEvent>,
}

/// The whole study.
#[derive(Debug, Clone, Default)]
pub struct DaemonVoyage {
    /// Size of the binary recording [bytes].
    pub recording_bytes: u64,
    /// Wall time of the simulation into the recording [s].
    pub simulate_wall_s: f64,
    /// Wall time of `sinsctl run` in process [s].
    pub inproc_wall_s: f64,
    /// The daemons' run.
    pub run: DaemonRun,
    /// The daemons' rows scored against the truth.
    pub score: VoyageReport,
    /// `nav.csv`, `estimates.csv`: `None` when byte-identical, else the first
    /// difference.
    pub file_differences: Vec<(&'static str, Option<String>)>,
    /// Events of `sinsctl run` (of the kinds the daemons log) not logged by the
    /// daemons, and events the daemons logged that `sinsctl run` did not write.
    pub events_only_in_process: Vec<LoggedEvent>,
    /// See [`DaemonVoyage::events_only_in_process`].
    pub events_only_daemons: Vec<LoggedEvent>,
    /// Events compared (present in both).
    pub events_matched: usize,
}

/// Writes the simulator's rows into a binary recording; keeps the truth rows.
struct RecordingSink {
    imu: Option<ImuBinWriter>,
    gnss: Option<GnssBinWriter>,
    log: Option<LogBinWriter>,
    truth: Vec<NavRow>,
}

fn sink_error(e: recording::binary::BinaryError) -> SinkError {
    SinkError::Other(Box::new(e))
}

impl RecordSink for RecordingSink {
    fn imu(&mut self, r: &ImuRow) -> Result<(), SinkError> {
        self.imu.as_mut().map_or(Ok(()), |w| w.write(r).map_err(sink_error))
    }
    fn gnss(&mut self, r: &GnssRow) -> Result<(), SinkError> {
        self.gnss.as_mut().map_or(Ok(()), |w| w.write(r).map_err(sink_error))
    }
    fn log(&mut self, r: &LogRow) -> Result<(), SinkError> {
        self.log.as_mut().map_or(Ok(()), |w| w.write(r).map_err(sink_error))
    }
    fn truth(&mut self, r: &NavRow) -> Result<(), SinkError> {
        self.truth.push(*r);
        Ok(())
    }
    fn sensor_truth(&mut self, _: &SensorTruthRow) -> Result<(), SinkError> {
        Ok(())
    }
}

/// Simulate `scenario` into the binary recording `dir` (`imu.sinsrec`,
/// `gnss.sinsrec`, `log.sinsrec` and the `nav.toml` of `sinsctl simulate`);
/// returns the truth rows.
///
/// # Errors
/// The simulator's, or writing.
pub fn write_binary_recording(scenario: &Scenario, dir: &Path) -> anyhow::Result<Vec<NavRow>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let info = CreationInfo::now("e2e-tests voyage_daemons");
    let mut sink = RecordingSink {
        imu: Some(ImuBinWriter::create(dir.join("imu.sinsrec"), &info)?),
        gnss: if scenario.gnss.enabled {
            Some(GnssBinWriter::create(dir.join("gnss.sinsrec"), &info)?)
        } else {
            None
        },
        log: if scenario.log.enabled {
            Some(LogBinWriter::create(dir.join("log.sinsrec"), &info)?)
        } else {
            None
        },
        truth: Vec::new(),
    };
    sim::simulate(scenario, &mut sink).context("simulation")?;
    if let Some(w) = sink.imu.take() {
        w.finish()?;
    }
    if let Some(w) = sink.gnss.take() {
        w.finish()?;
    }
    if let Some(w) = sink.log.take() {
        w.finish()?;
    }
    let head = Scenario { duration_s: 1.0, ..scenario.clone() };
    let rec = crate::simulate_in_memory(&head)?;
    let text = crate::nav_toml(&rec, scenario, "")?;
    std::fs::write(dir.join("nav.toml"), text)
        .with_context(|| format!("writing {}/nav.toml", dir.display()))?;
    Ok(sink.truth)
}

/// Both sinks get every row.
struct Tee<'a, A, B>(&'a mut A, &'a mut B);

impl<A: NavSink, B: NavSink> NavSink for Tee<'_, A, B> {
    fn nav(&mut self, out: &NavOutput) -> anyhow::Result<()> {
        self.0.nav(out)?;
        self.1.nav(out)
    }
    fn estimates(&mut self, out: &EstimatesOutput) -> anyhow::Result<()> {
        self.0.estimates(out)?;
        self.1.estimates(out)
    }
    fn event(&mut self, ev: &Event) -> anyhow::Result<()> {
        self.0.event(ev)?;
        self.1.event(ev)
    }
}

/// Run the six daemons (`binaries`) in lockstep on recording `rec`, writing
/// `nav.csv`/`estimates.csv` into `out` and every row into `scorer`.
///
/// # Errors
/// A daemon failed, or the system could not be started.
pub(crate) fn run_daemons(
    rec: &Path,
    out: &Path,
    binaries: &Path,
    scorer: &mut Scorer<'_>,
    mut progress: impl FnMut(f64),
) -> anyhow::Result<DaemonRun> {
    let nav_toml = rec.join("nav.toml");
    let cfg = pipeline::config::RunConfig::from_file(&nav_toml)?;
    let streams = recording::binary::open_sensor_streams(rec, None)?;
    let sensors = Sensors { gnss: streams.gnss.is_some(), log: streams.log.is_some() };
    drop(streams);
    let prefix = unique_prefix("voyage");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(&nav_toml)?;
    let work = out.join("daemons");
    let result = (|| -> anyhow::Result<DaemonRun> {
        let ports = PortConfig::lockstep();
        let (node, _) = create_node("voyage-recorder", &iox)?;
        let mut replay = Replay::prepare(rec, &iox, ports, Speed::Max)?;
        let recorder = Recorder::new(&node, &ports)?;
        let health = health_subscriber(&node)?;
        let spec = SystemSpec {
            work: work.clone(),
            nav_toml: std::path::absolute(&nav_toml)?,
            timing: Timing::Lockstep,
            sensors,
            prefix: prefix.clone(),
            command: DaemonCommand::Binaries(binaries.to_path_buf()),
        };
        let mut system = System::start(&spec)?;
        system.wait_ready(&health, Duration::from_secs(60))?;
        for i in recorder.inputs() {
            i.connect()?;
        }
        let pids: Vec<Option<u32>> = DAEMONS.iter().map(|d| system.pid(d)).collect();
        let join = pipeline::output_join(&cfg, sensors.gnss, sensors.log)?;
        let mut files = sinsctl_commands::run::FileOutputs::create(out, true)?;
        let mut run = DaemonRun::default();
        let start = Instant::now();
        replay.go();
        let sample = |t_s: f64, run: &mut DaemonRun| {
            let mut m =
                MemorySample { t_s, wall_s: start.elapsed().as_secs_f64(), ..MemorySample::default() };
            for (slot, pid) in m.daemons.iter_mut().zip(&pids) {
                *slot = pid.and_then(proc_memory).unwrap_or_default();
            }
            m.harness = proc_memory(std::process::id()).unwrap_or_default();
            run.memory.push(m);
        };
        let drain_health = |run: &mut DaemonRun| {
            let drained = health.drain(|h| {
                let name = h.daemon_name().unwrap_or("?").to_string();
                let e = run.health.entry(name).or_default();
                e.reports += 1;
                e.drops = e.drops.max(h.drops);
                if has_error(&h) {
                    e.last_error = Some(h.last_error_text().unwrap_or("?").to_string());
                }
            });
            if let Err(e) = drained {
                eprintln!("health: {e}");
            }
        };
        let recorded = {
            let mut tee = Tee(&mut files, scorer);
            recorder.run(join, &mut tee, None, |t| {
                sample(t, &mut run);
                drain_health(&mut run);
                progress(t);
                system.check_alive()
            })
        };
        let recorded = match recorded {
            Ok(r) => r,
            Err(e) => {
                system.check_alive()?;
                return Err(e);
            }
        };
        run.wall = start.elapsed();
        // The end: every daemon still runs (lockstep daemons exit after the end
        // of the stream, so this may find some gone).
        sample(recorded.last_t_s, &mut run);
        files.flush()?;
        let sent = replay.join()?;
        system.wait_exit(Duration::from_secs(60))?;
        drain_health(&mut run);
        run.recorded = recorded;
        run.replayed = [sent[0].1.messages, sent[1].1.messages, sent[2].1.messages];
        for d in ["sinsd-estimator", "sinsd-integrator"] {
            run.events.extend(logged_events(&work.join(format!("{d}.log")))?);
        }
        run.events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        Ok(run)
    })();
    if let Err(e) = remove_global_segment(&iox) {
        eprintln!("removing the run's iceoryx2 segment: {e}");
    }
    result
}

/// Remove ANSI escape sequences (`ESC [ ... letter`) from a log line.
fn strip_ansi(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The events a daemon logged: its lines `... INFO target: DETAIL t_s=T kind="K"`
/// (`tracing::info!(t_s, kind, "{detail}")`, as sinsd-estimator and
/// sinsd-integrator log their nodes' events).
///
/// # Errors
/// The log cannot be read, or a `t_s` is not a number.
pub fn logged_events(path: &Path) -> anyhow::Result<Vec<LoggedEvent>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut events = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = strip_ansi(raw);
        let (Some(t_at), Some(k_at)) = (line.rfind(" t_s="), line.rfind(" kind=")) else { continue };
        if k_at < t_at || !line.contains(" INFO ") {
            continue;
        }
        let t_text = &line[t_at + 5..k_at];
        let t_s: f64 = t_text
            .trim()
            .parse()
            .with_context(|| format!("{}:{}: t_s {t_text:?} is not a number", path.display(), i + 1))?;
        let kind = line[k_at + 6..].trim().trim_matches('"').to_string();
        // The message: after the target's ": " that follows the level.
        let after_level = line.find(" INFO ").map_or(0, |p| p + 6);
        let detail = line[after_level..t_at].split_once(": ").map_or("", |(_, m)| m).replace(',', ";");
        events.push(LoggedEvent { t_s, kind, detail });
    }
    Ok(events)
}

/// The events of an `events.csv` (`t_s,kind,detail`).
///
/// # Errors
/// The file cannot be read, or a line is malformed (named by line).
pub fn csv_events(path: &Path) -> anyhow::Result<Vec<LoggedEvent>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    text.lines()
        .enumerate()
        .skip(1)
        .map(|(i, l)| {
            let mut f = l.splitn(3, ',');
            let (Some(t), Some(k)) = (f.next(), f.next()) else {
                anyhow::bail!("{}:{}: not t_s,kind,detail", path.display(), i + 1)
            };
            let t_s = t.parse().with_context(|| format!("{}:{}: t_s {t:?}", path.display(), i + 1))?;
            Ok(LoggedEvent { t_s, kind: k.to_string(), detail: f.next().unwrap_or("").to_string() })
        })
        .collect()
}

/// Events the in-process navigator writes itself (the start, and the turn events
/// that sinsd-supervisor logs in another form): not compared.
pub const NAVIGATOR_ONLY_EVENTS: [&str; 3] = ["start", "turn_start", "turn_end"];

/// Compare `a` (in process, without [`NAVIGATOR_ONLY_EVENTS`]) with `b` (the
/// daemons): equal time (exactly), kind and detail. Returns (matched, only in a,
/// only in b).
#[must_use]
pub fn compare_events(a: &[LoggedEvent], b: &[LoggedEvent]) -> (usize, Vec<LoggedEvent>, Vec<LoggedEvent>) {
    let a: Vec<&LoggedEvent> =
        a.iter().filter(|e| !NAVIGATOR_ONLY_EVENTS.contains(&e.kind.as_str())).collect();
    let mut used = vec![false; b.len()];
    let mut only_a = Vec::new();
    let mut matched = 0;
    for e in a {
        match b.iter().enumerate().position(|(j, x)| !used[j] && x == e) {
            Some(j) => {
                used[j] = true;
                matched += 1;
            }
            None => only_a.push(e.clone()),
        }
    }
    let only_b = b.iter().zip(&used).filter(|(_, u)| !**u).map(|(e, _)| e.clone()).collect();
    (matched, only_a, only_b)
}

/// `None` if the files are equal byte for byte, else where they first differ.
///
/// # Errors
/// A file cannot be read.
pub fn first_difference(a: &Path, b: &Path) -> anyhow::Result<Option<String>> {
    use std::io::BufRead;
    let open = |p: &Path| -> anyhow::Result<std::io::BufReader<std::fs::File>> {
        Ok(std::io::BufReader::new(
            std::fs::File::open(p).with_context(|| format!("opening {}", p.display()))?,
        ))
    };
    let (mut ra, mut rb) = (open(a)?, open(b)?);
    let (mut la, mut lb) = (String::new(), String::new());
    for line in 1_u64.. {
        la.clear();
        lb.clear();
        let na = ra.read_line(&mut la)?;
        let nb = rb.read_line(&mut lb)?;
        if la != lb {
            return Ok(Some(format!(
                "line {line}:\n  in process: {}\n  daemons:    {}",
                la.trim_end(),
                lb.trim_end()
            )));
        }
        if na == 0 && nb == 0 {
            break;
        }
    }
    Ok(None)
}

/// The study: simulate into `work/rec`, `sinsctl run` into `work/inproc`, the
/// daemons into `work/daemons`, compare, score. `progress(t_s)` about once a
/// second of the daemons' run. The recording is deleted at the end unless `keep`.
///
/// # Errors
/// Any step's.
pub fn run_daemon_voyage(
    scenario: &Scenario,
    work: &Path,
    binaries: &Path,
    keep: bool,
    progress: impl FnMut(f64),
) -> anyhow::Result<DaemonVoyage> {
    anyhow::ensure!(scenario.truth_rate_hz > 0.0, "the voyage needs truth rows to score against");
    let rec: PathBuf = work.join("rec");
    let mut study = DaemonVoyage::default();
    let t = Instant::now();
    let truth = write_binary_recording(scenario, &rec)?;
    study.simulate_wall_s = t.elapsed().as_secs_f64();
    study.recording_bytes = ["imu.sinsrec", "gnss.sinsrec", "log.sinsrec"]
        .iter()
        .filter_map(|f| std::fs::metadata(rec.join(f)).ok())
        .map(|m| m.len())
        .sum();
    eprintln!("recording written: {} bytes in {:.1} s", study.recording_bytes, study.simulate_wall_s);

    let inproc = work.join("inproc");
    let t = Instant::now();
    let summary = sinsctl_commands::run::run_with_config_file(&rec, None, &inproc)?;
    study.inproc_wall_s = t.elapsed().as_secs_f64();
    eprintln!("sinsctl run in process: {:.1} s", study.inproc_wall_s);

    let mut scorer = Scorer::new(scenario);
    for r in truth {
        scorer.push_truth(r);
    }
    let sys = work.join("daemons");
    let run = run_daemons(&rec, &sys, binaries, &mut scorer, progress);
    if !keep {
        let _ = std::fs::remove_dir_all(&rec);
    }
    let run = run?;
    let (matched, only_a, only_b) = compare_events(&csv_events(&inproc.join("events.csv"))?, &run.events);
    study.events_matched = matched;
    study.events_only_in_process = only_a;
    study.events_only_daemons = only_b;
    for e in &run.events {
        // The scorer keeps detections by their static kind names.
        if let Some(kind) = crate::voyage::GNSS_DETECTIONS
            .iter()
            .chain(&crate::voyage::LOG_DETECTIONS)
            .chain(&NAVIGATOR_ONLY_EVENTS)
            .find(|k| **k == e.kind)
            .copied()
        {
            scorer.event(&Event { t_s: e.t_s, kind, detail: e.detail.clone() })?;
        } else {
            scorer.event(&Event { t_s: e.t_s, kind: "other", detail: e.kind.clone() })?;
        }
    }
    let mut score = scorer.into_report();
    score.imu_rows = summary.counters.imu_samples + 1;
    score.gnss_rows = summary.counters.gnss_fixes;
    score.log_rows = summary.counters.log_samples;
    score.counters.imu_samples = run.recorded.samples.saturating_sub(1);
    score.counters.gnss_fixes = run.replayed[1];
    score.counters.log_samples = run.replayed[2];
    study.score = score;
    for f in ["nav.csv", "estimates.csv"] {
        study.file_differences.push((f, first_difference(&inproc.join(f), &sys.join(f))?));
    }
    study.run = run;
    Ok(study)
}

impl std::fmt::Display for DaemonVoyage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.run;
        writeln!(
            f,
            "recording: {:.2} GB binary, simulated in {:.1} s; sinsctl run in process: {:.1} s",
            self.recording_bytes as f64 / 1e9,
            self.simulate_wall_s,
            self.inproc_wall_s
        )?;
        writeln!(
            f,
            "daemons (lockstep, Speed::Max): {:.1} s wall, {:.0} IMU samples/s; replayed IMU {} GNSS {} log {}; \
             recorder: {} samples joined, {} estimates, {} sequence gaps",
            r.wall.as_secs_f64(),
            r.replayed[0] as f64 / r.wall.as_secs_f64().max(1e-9),
            r.replayed[0],
            r.replayed[1],
            r.replayed[2],
            r.recorded.samples,
            r.recorded.estimates,
            r.recorded.drops
        )?;
        for (name, h) in &r.health {
            writeln!(
                f,
                "health {name}: {} reports, drops {}, last error {}",
                h.reports,
                h.drops,
                h.last_error.as_deref().unwrap_or("none")
            )?;
        }
        for (file, d) in &self.file_differences {
            match d {
                None => writeln!(f, "{file}: daemons = in process, byte for byte")?,
                Some(d) => writeln!(f, "{file}: differs, first at {d}")?,
            }
        }
        writeln!(
            f,
            "events (estimator + integrator kinds): {} equal in both, {} only in process, {} only in the daemons",
            self.events_matched,
            self.events_only_in_process.len(),
            self.events_only_daemons.len()
        )?;
        for e in self.events_only_in_process.iter().take(10) {
            writeln!(f, "  only in process: {} {} {}", e.t_s, e.kind, e.detail)?;
        }
        for e in self.events_only_daemons.iter().take(10) {
            writeln!(f, "  only daemons: {} {} {}", e.t_s, e.kind, e.detail)?;
        }
        write!(f, "| sensor h | wall s |")?;
        for d in DAEMONS {
            write!(f, " {d} RSS/HWM kB |")?;
        }
        writeln!(f, " harness RSS kB |")?;
        writeln!(f, "|---|---|{}---|", "---|".repeat(DAEMONS.len()))?;
        for m in &r.memory {
            write!(f, "| {:.2} | {:.1} |", m.t_s / 3600.0, m.wall_s)?;
            for d in &m.daemons {
                write!(f, " {} / {} |", d.rss_kb, d.hwm_kb)?;
            }
            writeln!(f, " {} |", m.harness.rss_kb)?;
        }
        writeln!(f, "daemons' rows scored against the truth (rows line: IMU joined / GNSS, log replayed):")?;
        write!(f, "{}", self.score)
    }
}
