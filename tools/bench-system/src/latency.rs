//! `sinsd-bench latency`: IMU sample published (by sinsd-imu) → attitude received
//! by a consumer (after sinsd-integrator), the six daemons in real time on a
//! recording replayed at 1×, against a bare two-hop iceoryx2 path measured at the
//! same time, in the same shape: a feeder (the replay / a source thread) wakes an
//! ingest-like process whose publish starts the clock, a relay process (the
//! integrator / a process that only republishes) and a probe at the end, with the
//! same ports and wake-up mechanism. A third path, `bare-direct`, starts the clock
//! at a source thread that wakes from its own timer (no feeding hop).
//!
//! Two variants, run in alternating blocks so that both see the same drift of the
//! machine's load: `filter-on` (the recording's nav.toml: GNSS and log, so the
//! estimator computes an epoch every second) and `filter-off` (`[filter] enabled =
//! false`: no filter epochs, the estimator idles).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use runtime::{IpcConfig, PortConfig, create_node};
use sinsd::Timing;
use sinsd::config::Sensors;
use sinsd::system::launch::{DaemonCommand, System, SystemSpec, health_subscriber};
use sinsd::system::replay::{Replay, Speed};
use sinsd::system::unique_prefix;

use crate::common::{self, Machine, Stats, arr, num, obj, s, us};
use crate::probe::{PERIOD_NS, ProbeResult, Stage, spawn_probe, spawn_source};
use shared_types::messages::ImuSample;
use shared_types::services::INJECT_IMU;

/// Samples dropped at the start of each block and path (connections settling,
/// first page faults).
const WARMUP: usize = 100;

/// A measurement variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The estimator runs a filter epoch every second.
    FilterOn,
    /// `[filter] enabled = false`.
    FilterOff,
    /// `FilterOn` with `sinsd-web` beside the six daemons and [`WEB_CLIENTS`]
    /// browsers' worth of SSE streams reading its page (issue 21: the web daemon
    /// must not slow the 100 Hz path).
    Web50,
}

/// SSE clients of the `web50` variant.
pub const WEB_CLIENTS: usize = 50;

impl Variant {
    /// The variant's name in the tables (`filter-on`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::FilterOn => "filter-on",
            Self::FilterOff => "filter-off",
            Self::Web50 => "filter-on-web50",
        }
    }
}

/// Arguments.
#[derive(Debug, Clone)]
pub struct Args {
    /// Samples per variant (over all blocks).
    pub samples: u64,
    /// Blocks per variant (alternating with the other variant).
    pub blocks: u32,
    /// Busy threads during the measurement (0: none).
    pub load_threads: u32,
    /// Variants to run.
    pub variants: Vec<Variant>,
    /// Result and work directory.
    pub out: PathBuf,
    /// The daemons.
    pub command: DaemonCommand,
}

/// The measured paths: the system and the two bare ones.
pub const PATHS: [&str; 3] = ["system", "bare", "bare-direct"];

/// Offsets of the paths' sources from the replay, a third of a period apart, so
/// that the paths interleave instead of waking at the same instant.
const OFFSETS: [Duration; 3] = [Duration::ZERO, Duration::from_micros(3_333), Duration::from_micros(6_667)];

/// One block of one variant.
#[derive(Debug)]
struct Block {
    variant: Variant,
    index: u32,
    /// Per path of [`PATHS`].
    paths: Vec<ProbeResult>,
    load_before: f64,
    load_after: f64,
    wall_s: f64,
    /// IMU samples sent per path (replay, bare sources).
    sent: Vec<u64>,
    leftovers: Vec<String>,
}

/// What `sinsd-bench targets` needs of a latency run: per variant, the system's
/// p50 and p99 over the bare two-hop path's of the same run, and its own p50.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// (variant name, system p50 / bare p50, system p99 / bare p99, system p50 µs).
    pub variants: Vec<(&'static str, f64, f64, f64)>,
}

/// Run the benchmark and write `latency.json` / `latency.md`.
pub fn run(a: &Args) -> anyhow::Result<Summary> {
    anyhow::ensure!(a.blocks >= 1 && a.samples >= u64::from(a.blocks) * 200, "need ≥ 200 samples per block");
    let per_block = a.samples / u64::from(a.blocks);
    let duration_s = per_block as f64 * PERIOD_NS as f64 * 1e-9;
    let work = a.out.join("latency");
    let rec = common::recording(&work.join(format!("recording-{per_block}")), duration_s)?;
    let nav_on = rec.join("nav.toml");
    let nav_off = work.join("nav-filter-off.toml");
    let text = std::fs::read_to_string(&nav_on).with_context(|| format!("reading {}", nav_on.display()))?;
    anyhow::ensure!(!text.contains("[filter]"), "{} already has a [filter] table", nav_on.display());
    std::fs::write(&nav_off, format!("{text}\n[filter]\nenabled = false\n"))?;
    let started = common::utc_now();
    let mut blocks = Vec::new();
    for b in 0..a.blocks {
        for &v in &a.variants {
            let nav = if v == Variant::FilterOff { &nav_off } else { &nav_on };
            eprintln!(
                "block {}/{} {}: {per_block} samples ({duration_s:.0} s real time), load {:.2}",
                b + 1,
                a.blocks,
                v.name(),
                common::loadavg()
            );
            let blk = run_block(v, b, &rec, nav, per_block, a.load_threads, &a.command, &work)?;
            let p99: Vec<String> =
                blk.paths.iter().map(|p| format!("{:.1}", Stats::of(&mut lat(p)).p99)).collect();
            eprintln!(
                "  p99 µs (system, bare, bare-direct) {}, {} epochs, leftovers {}",
                p99.join(", "),
                blk.paths[0].epochs.len(),
                blk.leftovers.len()
            );
            blocks.push(blk);
        }
    }
    report(a, per_block, &started, &blocks)
}

fn lat(p: &ProbeResult) -> Vec<i64> {
    p.samples.iter().skip(WARMUP).map(|&(_, l)| l).collect()
}

/// Sample index within its second (0 = on the whole second).
fn phase(t_ns: i64) -> i64 {
    (t_ns + PERIOD_NS / 2).div_euclid(PERIOD_NS).rem_euclid(100)
}

/// Busy threads until dropped.
struct Load {
    stop: Arc<AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl Load {
    fn start(n: u32) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let threads = (0..n)
            .map(|_| {
                let stop = Arc::clone(&stop);
                std::thread::spawn(move || {
                    let mut x = 1u64;
                    while !stop.load(Ordering::Relaxed) {
                        for _ in 0..10_000 {
                            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                        }
                        std::hint::black_box(x);
                    }
                })
            })
            .collect();
        Self { stop, threads }
    }
}

impl Drop for Load {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// The relay child process (killed if still running when dropped).
pub(crate) struct Relay(std::process::Child);

impl Relay {
    fn spawn(prefix: &str, stage: Stage, wait: usize, work: &Path) -> anyhow::Result<Self> {
        let stage_name = match stage {
            Stage::Forward => "forward",
            Stage::Relay => "relay",
        };
        let log = std::fs::File::create(work.join(format!("{prefix}{stage_name}.log")))?;
        let child = std::process::Command::new(std::env::current_exe()?)
            .arg("relay")
            .arg("--prefix")
            .arg(prefix)
            .arg("--stage")
            .arg(stage_name)
            .arg("--wait-subscribers")
            .arg(wait.to_string())
            .stdin(std::process::Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log)
            .spawn()
            .context("starting the relay")?;
        Ok(Self(child))
    }

    /// Its process id.
    pub(crate) fn pid(&self) -> u32 {
        self.0.id()
    }

    /// Wait for it to exit by itself (it stops after the end-of-stream marker).
    pub(crate) fn finish(&mut self, timeout: Duration) -> anyhow::Result<()> {
        let until = Instant::now() + timeout;
        loop {
            if let Some(status) = self.0.try_wait()? {
                anyhow::ensure!(status.success(), "relay exited with {status}");
                return Ok(());
            }
            if Instant::now() > until {
                sinsd::system::launch::signal(self.0.id(), rustix::process::Signal::TERM);
                std::thread::sleep(Duration::from_millis(500));
                let _ = self.0.kill();
                let _ = self.0.wait();
                anyhow::bail!("relay still running {timeout:?} after the end of the stream; stopped");
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Drop for Relay {
    fn drop(&mut self) {
        if self.0.try_wait().ok().flatten().is_none() {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

/// Sets the probes' stop flag when dropped (an error path must not leave them
/// waiting for their deadline).
pub(crate) struct StopOnDrop(pub(crate) Arc<AtomicBool>);

impl Drop for StopOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// A bare path being set up: its probe, processes and source.
pub(crate) struct BarePath {
    pub(crate) probe: std::thread::JoinHandle<anyhow::Result<ProbeResult>>,
    /// The relay, then (fed) the forwarder.
    pub(crate) processes: Vec<Relay>,
    pub(crate) go: std::sync::mpsc::Sender<Instant>,
    pub(crate) source: std::thread::JoinHandle<anyhow::Result<u64>>,
}

impl BarePath {
    /// `fed`: source thread → forward process → relay process → probe (the
    /// system's shape); otherwise source thread → relay process → probe.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn start(
        fed: bool,
        iox: &iceoryx2::config::Config,
        prefix: &str,
        n: u64,
        offset: Duration,
        deadline: Instant,
        stop: &Arc<AtomicBool>,
        work: &Path,
    ) -> anyhow::Result<Self> {
        let name = if fed { "bench-probe-bare" } else { "bench-probe-bare-direct" };
        let probe = spawn_probe(iox.clone(), name, false, deadline, Arc::clone(stop))?;
        let mut processes = vec![Relay::spawn(prefix, Stage::Relay, 0, work)?];
        let (go, source) = if fed {
            // The forwarder subscribes to the injection service only once the probe
            // and the relay are on its output: then the source's one subscriber
            // means the whole path is up.
            processes.push(Relay::spawn(prefix, Stage::Forward, 2, work)?);
            spawn_source(iox.clone(), INJECT_IMU, n, offset, 1)?
        } else {
            spawn_source(iox.clone(), <ImuSample as runtime::Message>::TOPIC, n, offset, 2)?
        };
        Ok(Self { probe, processes, go, source })
    }
}

pub(crate) fn join_probe(
    h: std::thread::JoinHandle<anyhow::Result<ProbeResult>>,
    what: &str,
) -> anyhow::Result<ProbeResult> {
    h.join().map_err(|_| anyhow::anyhow!("{what} probe panicked"))?
}

#[allow(clippy::too_many_arguments)]
fn run_block(
    variant: Variant,
    index: u32,
    rec: &Path,
    nav_toml: &Path,
    per_block: u64,
    load_threads: u32,
    command: &DaemonCommand,
    work: &Path,
) -> anyhow::Result<Block> {
    let prefixes = [unique_prefix("blat"), unique_prefix("bbare"), unique_prefix("bdirect")];
    let ioxs = prefixes
        .iter()
        .map(|p| IpcConfig::with_prefix(p).iceoryx2(nav_toml))
        .collect::<Result<Vec<_>, _>>()?;
    let block_work = work.join(format!("{}-{index}", variant.name()));
    std::fs::create_dir_all(&block_work)?;
    let result = (|| -> anyhow::Result<Block> {
        let streams = recording::binary::open_sensor_streams(rec, None)?;
        let sensors = Sensors { gnss: streams.gnss.is_some(), log: streams.log.is_some() };
        drop(streams);
        let duration = Duration::from_nanos(per_block * PERIOD_NS as u64);
        let stop = Arc::new(AtomicBool::new(false));
        let _stop_guard = StopOnDrop(Arc::clone(&stop));
        let deadline = Instant::now() + duration + Duration::from_secs(120);
        let (node, _) = create_node("bench-main", &ioxs[0])?;
        let health = health_subscriber(&node)?;
        let sys_probe =
            spawn_probe(ioxs[0].clone(), "bench-probe-system", true, deadline, Arc::clone(&stop))?;
        let mut replay = Replay::prepare(rec, &ioxs[0], PortConfig::realtime(), Speed::Times(1.0))?;
        let spec = SystemSpec {
            work: block_work.join("daemons"),
            nav_toml: std::path::absolute(nav_toml)?,
            timing: Timing::Realtime,
            sensors,
            prefix: prefixes[0].clone(),
            command: command.clone(),
        };
        let mut system = System::start(&spec)?;
        system.wait_ready(&health, Duration::from_secs(60))?;
        let web = if variant == Variant::Web50 {
            Some(crate::web::WebLoad::start(
                &mut system,
                command,
                &prefixes[0],
                WEB_CLIENTS,
                Arc::clone(&stop),
            )?)
        } else {
            None
        };
        // As many samples as the recording has rows (the t0 row included).
        let n = per_block + 1;
        let bare =
            BarePath::start(true, &ioxs[1], &prefixes[1], n, OFFSETS[1], deadline, &stop, &block_work)?;
        let direct =
            BarePath::start(false, &ioxs[2], &prefixes[2], n, OFFSETS[2], deadline, &stop, &block_work)?;
        // The ingest daemons connect to the replay's publishers on their 100 ms tick
        // (as `sinsctl replay` does, give them that moment).
        std::thread::sleep(Duration::from_millis(500));
        let load = Load::start(load_threads);
        let load_before = common::loadavg();
        let t0 = Instant::now();
        replay.go();
        for b in [&bare, &direct] {
            b.go.send(t0).map_err(|_| anyhow::anyhow!("bare source gone"))?;
        }
        let results = [
            join_probe(sys_probe, "system"),
            join_probe(bare.probe, "bare"),
            join_probe(direct.probe, "bare-direct"),
        ];
        let wall_s = t0.elapsed().as_secs_f64();
        let load_after = common::loadavg();
        drop(load);
        system.check_alive()?;
        if let Some(w) = web {
            let r = w.finish(&system);
            eprintln!(
                "  sinsd-web: {} clients, {} SSE events/client (median), {:.1} kB/s/client, RSS {} kB (peak {} kB), CPU {:.1} % of a core",
                r.clients,
                r.events_median,
                r.bytes_per_s_per_client / 1e3,
                r.rss_kb,
                r.rss_peak_kb,
                r.cpu_percent
            );
        }
        let mut paths = Vec::new();
        for r in results {
            paths.push(r?);
        }
        let mut sent = vec![replay.join()?[0].1.messages];
        for (source, mut processes) in [(bare.source, bare.processes), (direct.source, direct.processes)] {
            sent.push(source.join().map_err(|_| anyhow::anyhow!("bare source panicked"))??);
            for p in &mut processes {
                p.finish(Duration::from_secs(10))?;
            }
        }
        system.stop();
        drop(health);
        drop(node);
        Ok(Block { variant, index, paths, load_before, load_after, wall_s, sent, leftovers: Vec::new() })
    })();
    if result.is_err() {
        // The probe threads were detached with their nodes: they stop at their
        // next 100 ms tick (the stop flag is set), then their nodes are gone.
        std::thread::sleep(Duration::from_millis(500));
    }
    let mut left = Vec::new();
    for (iox, p) in ioxs.iter().zip(&prefixes) {
        left.extend(common::clean_prefix(iox, p));
    }
    for l in &left {
        eprintln!("  LEFTOVER: {l}");
    }
    let mut blk = result?;
    blk.leftovers = left;
    Ok(blk)
}

/// Statistics of one path of one variant over its blocks.
struct PathSummary {
    all: Stats,
    second: Stats,
    after: Stats,
    others: Stats,
    at_epoch: Stats,
    /// IMU published → `NavState` published (wake-up of the integrator / relay and its work).
    hop1: Stats,
    /// `NavState` published → received (wake-up of the consumer).
    hop2: Stats,
    received: u64,
    unmatched: u64,
    drops: u64,
    epochs: usize,
    estimates: u64,
    ended: usize,
}

fn summarize(blocks: &[&Block], path: usize) -> PathSummary {
    let mut all = Vec::new();
    let (mut second, mut after, mut others, mut at_epoch) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut hop1, mut hop2) = (Vec::new(), Vec::new());
    let (mut received, mut unmatched, mut drops, mut epochs, mut estimates, mut ended) = (0, 0, 0, 0, 0, 0);
    for b in blocks {
        let p = &b.paths[path];
        let epoch_set: std::collections::HashSet<i64> = p.epochs.iter().copied().collect();
        for (&(t, l), &h2) in p.samples.iter().zip(&p.second_hop).skip(WARMUP) {
            hop1.push(l - h2);
            hop2.push(h2);
            all.push(l);
            match phase(t) {
                0 => second.push(l),
                1 => after.push(l),
                _ => others.push(l),
            }
            if epoch_set.contains(&t) {
                at_epoch.push(l);
            }
        }
        received += p.nav_received;
        unmatched += p.unmatched;
        drops += p.drops;
        epochs += p.epochs.len();
        estimates += p.estimates;
        ended += usize::from(p.ended);
    }
    PathSummary {
        all: Stats::of(&mut all),
        second: Stats::of(&mut second),
        after: Stats::of(&mut after),
        others: Stats::of(&mut others),
        at_epoch: Stats::of(&mut at_epoch),
        hop1: Stats::of(&mut hop1),
        hop2: Stats::of(&mut hop2),
        received,
        unmatched,
        drops,
        epochs,
        estimates,
        ended,
    }
}

fn report(a: &Args, per_block: u64, started: &str, blocks: &[Block]) -> anyhow::Result<Summary> {
    let machine = Machine::read();
    let mut md = String::new();
    let mut variants_json = Vec::new();
    md += &format!(
        "### Latency: IMU sample published → NavState received (two hops)\n\n\
         {} samples per variant in {} blocks of {per_block} (first {WARMUP} of each block and path dropped), \
         started {started}, load threads {}; {} CPUs ({}).\n\n\
         | variant | path | n | p50 µs | p99 µs | p99.9 µs | max µs | mean µs | drops | unmatched |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        a.samples, a.blocks, a.load_threads, machine.cpus, machine.model
    );
    // p99 (and p50) per (variant, path).
    let mut p99 = std::collections::HashMap::new();
    let mut p50 = std::collections::HashMap::new();
    let mut groups_md = String::new();
    for &v in &a.variants {
        let bs: Vec<&Block> = blocks.iter().filter(|b| b.variant == v).collect();
        let mut paths_json = Vec::new();
        for (i, name) in PATHS.iter().enumerate() {
            let p = summarize(&bs, i);
            md += &format!(
                "| {} | {name} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                v.name(),
                p.all.n,
                us(p.all.p50),
                us(p.all.p99),
                us(p.all.p999),
                us(p.all.max),
                us(p.all.mean),
                p.drops,
                p.unmatched
            );
            for (g, st) in [
                ("hop 1: IMU published → NavState published", &p.hop1),
                ("hop 2: NavState published → received", &p.hop2),
                ("sample on a whole second", &p.second),
                ("the sample after it", &p.after),
                ("other samples", &p.others),
                ("sample of a filter epoch (FilterEpoch seen)", &p.at_epoch),
            ] {
                if st.n > 0 {
                    groups_md += &format!(
                        "| {} | {name} | {g} | {} | {} | {} | {} | {} |\n",
                        v.name(),
                        st.n,
                        us(st.p50),
                        us(st.p99),
                        us(st.p999),
                        us(st.max)
                    );
                }
            }
            p99.insert((v, i), p.all.p99);
            p50.insert((v, i), p.all.p50);
            paths_json.push(obj(&[
                ("path", s(name)),
                ("all", p.all.json()),
                ("whole_second", p.second.json()),
                ("after_whole_second", p.after.json()),
                ("others", p.others.json()),
                ("at_filter_epoch", p.at_epoch.json()),
                ("hop1_imu_to_nav_published", p.hop1.json()),
                ("hop2_nav_published_to_received", p.hop2.json()),
                ("nav_received", p.received.to_string()),
                ("unmatched", p.unmatched.to_string()),
                ("drops", p.drops.to_string()),
                ("filter_epochs_seen", p.epochs.to_string()),
                ("estimates_seen", p.estimates.to_string()),
                ("blocks_ended_by_end_of_stream", p.ended.to_string()),
            ]));
        }
        let ratio = |j: usize| num(p99[&(v, 0)] / p99[&(v, j)]);
        variants_json.push(obj(&[
            ("variant", s(v.name())),
            ("paths", arr(&paths_json)),
            ("ratio_p99_system_over_bare", ratio(1)),
            ("ratio_p99_system_over_bare_direct", ratio(2)),
        ]));
    }
    md += "\n| variant | system p99 / bare p99 (target ≤ 1.5) | system p99 / bare-direct p99 |\n|---|---|---|\n";
    for &v in &a.variants {
        md += &format!(
            "| {} | **{:.2}** | {:.2} |\n",
            v.name(),
            p99[&(v, 0)] / p99[&(v, 1)],
            p99[&(v, 0)] / p99[&(v, 2)]
        );
    }
    let mut busy_json = "null".to_owned();
    let (on, off) = (Variant::FilterOn, Variant::FilterOff);
    if a.variants.contains(&on) && a.variants.contains(&off) {
        let raw = p99[&(on, 0)] / p99[&(off, 0)] - 1.0;
        let norm = (p99[&(on, 0)] / p99[&(on, 1)]) / (p99[&(off, 0)] / p99[&(off, 1)]) - 1.0;
        md += &format!(
            "\nEstimator busy vs idle (target ±10 %): system p99 filter-on / filter-off − 1 = **{:+.1} %**; \
             normalised by each variant's bare p99 (same-run load): {:+.1} %.\n",
            raw * 100.0,
            norm * 100.0
        );
        busy_json = obj(&[("p99_change", num(raw)), ("p99_change_normalised_by_bare", num(norm))]);
    }
    md += "\n| variant | path | group | n | p50 µs | p99 µs | p99.9 µs | max µs |\n|---|---|---|---|---|---|---|---|\n";
    md += &groups_md;
    md += "\n| block | variant | load before/after | wall s | sent (system, bare, direct) | p99 µs (system, bare, direct) | \
           filter epochs | estimates | leftovers |\n|---|---|---|---|---|---|---|---|---|\n";
    let mut blocks_json = Vec::new();
    for b in blocks {
        let p99s: Vec<f64> = b.paths.iter().map(|p| Stats::of(&mut lat(p)).p99).collect();
        let fmt = |v: &[String]| v.join(", ");
        md += &format!(
            "| {} | {} | {:.2}/{:.2} | {:.1} | {} | {} | {} | {} | {} |\n",
            b.index,
            b.variant.name(),
            b.load_before,
            b.load_after,
            b.wall_s,
            fmt(&b.sent.iter().map(ToString::to_string).collect::<Vec<_>>()),
            fmt(&p99s.iter().map(|&v| us(v)).collect::<Vec<_>>()),
            b.paths[0].epochs.len(),
            b.paths[0].estimates,
            b.leftovers.len()
        );
        blocks_json.push(obj(&[
            ("index", b.index.to_string()),
            ("variant", s(b.variant.name())),
            ("load_before", num(b.load_before)),
            ("load_after", num(b.load_after)),
            ("wall_s", num(b.wall_s)),
            ("sent", arr(&b.sent.iter().map(ToString::to_string).collect::<Vec<_>>())),
            ("p99_us", arr(&p99s.iter().map(|&v| num(v)).collect::<Vec<_>>())),
            ("filter_epochs_seen", b.paths[0].epochs.len().to_string()),
            ("estimates_seen", b.paths[0].estimates.to_string()),
            ("leftovers", arr(&b.leftovers.iter().map(|l| s(l)).collect::<Vec<_>>())),
        ]));
    }
    let json = obj(&[
        ("benchmark", s("latency")),
        ("command", s(&common::command_line())),
        ("started", s(started)),
        ("finished", s(&common::utc_now())),
        ("machine", machine.json()),
        ("paths", arr(&PATHS.iter().map(|p| s(p)).collect::<Vec<_>>())),
        ("samples_per_variant", a.samples.to_string()),
        ("blocks", a.blocks.to_string()),
        ("warmup_dropped_per_block", WARMUP.to_string()),
        ("load_threads", a.load_threads.to_string()),
        ("variants", arr(&variants_json)),
        ("estimator_busy", busy_json),
        ("blocks_detail", arr(&blocks_json)),
    ]);
    common::write_results(&a.out, "latency", &json, &md)?;
    let variants = a
        .variants
        .iter()
        .map(|&v| (v.name(), p50[&(v, 0)] / p50[&(v, 1)], p99[&(v, 0)] / p99[&(v, 1)], p50[&(v, 0)] / 1e3))
        .collect();
    Ok(Summary { variants })
}
