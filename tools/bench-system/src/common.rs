//! What the three benchmarks share: recordings, the daemon command, statistics,
//! machine facts, leftover checks and the hand-written JSON of the result files
//! (no serde in this crate's dependency set, and the results are flat).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use sinsd::system::launch::{DAEMONS, DaemonCommand};

/// Simulate the paper case (`sim::Scenario::default()`) for `duration_s` into `dir`,
/// unless `dir` already holds a recording of that length (a marker file says so).
pub fn recording(dir: &Path, duration_s: f64) -> anyhow::Result<PathBuf> {
    let marker = dir.join("bench-duration_s.txt");
    let want = format!("{duration_s}\n");
    if std::fs::read_to_string(&marker).is_ok_and(|m| m == want) && dir.join("imu.csv").is_file() {
        return Ok(dir.to_path_buf());
    }
    let mut scenario = sim::Scenario { duration_s, ..Default::default() };
    // The default turn starts at 2 h; a shorter run has none (the simulator
    // refuses a turn that starts after the end).
    scenario.turns.retain(|t| t.start_s < scenario.duration_s);
    let t = std::time::Instant::now();
    let s = sinsctl_commands::simulate::simulate(&scenario, dir)
        .with_context(|| format!("simulating {duration_s} s into {}", dir.display()))?;
    eprintln!(
        "simulated {:.0} s ({} IMU rows) into {} in {:.1} s",
        duration_s,
        s.imu_rows,
        dir.display(),
        t.elapsed().as_secs_f64()
    );
    std::fs::write(&marker, want)?;
    Ok(dir.to_path_buf())
}

/// The six daemon binaries in `bin_dir`, or beside this executable.
pub fn daemon_command(bin_dir: Option<&Path>) -> anyhow::Result<DaemonCommand> {
    let dir = match bin_dir {
        Some(d) => d.to_path_buf(),
        None => std::env::current_exe()?
            .parent()
            .map(Path::to_path_buf)
            .context("this executable has no directory")?,
    };
    let missing: Vec<&str> = DAEMONS.iter().copied().filter(|d| !dir.join(d).is_file()).collect();
    anyhow::ensure!(
        missing.is_empty(),
        "{} not in {} (build them: cargo build --release -p sinsd -p sinsctl, or pass --bin-dir)",
        missing.join(", "),
        dir.display()
    );
    Ok(DaemonCommand::Binaries(dir))
}

/// Latency statistics in microseconds.
#[derive(Debug, Clone, Copy, Default)]
pub struct Stats {
    /// Samples.
    pub n: usize,
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// 99.9th percentile.
    pub p999: f64,
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl Stats {
    /// Nearest-rank percentiles of `ns` (nanoseconds; sorted in place).
    pub fn of(ns: &mut [i64]) -> Self {
        if ns.is_empty() {
            return Self::default();
        }
        ns.sort_unstable();
        let n = ns.len();
        let q = |p: f64| {
            let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
            ns[rank - 1] as f64 * 1e-3
        };
        let sum: f64 = ns.iter().map(|&v| v as f64).sum();
        Self { n, p50: q(0.50), p99: q(0.99), p999: q(0.999), max: q(1.0), mean: sum / n as f64 * 1e-3 }
    }

    /// As a JSON object.
    pub fn json(&self) -> String {
        obj(&[
            ("n", self.n.to_string()),
            ("p50_us", num(self.p50)),
            ("p99_us", num(self.p99)),
            ("p999_us", num(self.p999)),
            ("max_us", num(self.max)),
            ("mean_us", num(self.mean)),
        ])
    }
}

/// The machine, as far as a process can see it.
#[derive(Debug, Clone)]
pub struct Machine {
    /// Online CPUs.
    pub cpus: usize,
    /// `/proc/cpuinfo` model name.
    pub model: String,
    /// Kernel release.
    pub kernel: String,
}

impl Machine {
    /// Read it.
    pub fn read() -> Self {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let model = cpuinfo
            .lines()
            .find_map(|l| l.strip_prefix("model name").and_then(|r| r.split(':').nth(1)))
            .map_or_else(|| "?".to_owned(), |s| s.trim().to_owned());
        Self {
            cpus: std::thread::available_parallelism().map_or(0, std::num::NonZero::get),
            model,
            kernel: std::fs::read_to_string("/proc/sys/kernel/osrelease")
                .map_or_else(|_| "?".to_owned(), |s| s.trim().to_owned()),
        }
    }

    /// As a JSON object.
    pub fn json(&self) -> String {
        obj(&[("cpus", self.cpus.to_string()), ("model", s(&self.model)), ("kernel", s(&self.kernel))])
    }
}

/// The 1-minute load average.
pub fn loadavg() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

/// Seconds since the Unix epoch, as UTC `YYYY-MM-DD HH:MM`.
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let days = (secs / 86_400) as i64;
    let (h, m) = ((secs % 86_400) / 3600, (secs % 3600) / 60);
    let (y, mo, d) = shared_types::civil::civil_from_days(days);
    format!("{y:04}-{mo:02}-{d:02} {h:02}:{m:02} UTC")
}

/// Files and directories that carry one of `prefixes` in `/dev/shm` and under
/// iceoryx2's default root `/tmp/iceoryx2` (what a run must not leave behind).
pub fn leftovers(prefixes: &[String]) -> Vec<String> {
    let mut found = Vec::new();
    let mut stack = vec![PathBuf::from("/dev/shm"), PathBuf::from("/tmp/iceoryx2")];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if prefixes.iter().any(|p| name.starts_with(p.as_str())) {
                found.push(e.path().display().to_string());
            }
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(e.path());
            }
        }
    }
    found.sort();
    found
}

/// Remove the per-prefix segment iceoryx2 keeps after the last node, then list
/// what is still there.
pub fn clean_prefix(iox: &iceoryx2::config::Config, prefix: &str) -> Vec<String> {
    if let Err(e) = runtime::remove_global_segment(iox) {
        eprintln!("warning: removing the global segment of {prefix}: {e}");
    }
    leftovers(&[prefix.to_owned()])
}

/// A JSON number (`null` if not finite).
pub fn num(v: f64) -> String {
    if v.is_finite() { format!("{v}") } else { "null".to_owned() }
}

/// A JSON string.
pub fn s(v: &str) -> String {
    let mut out = String::with_capacity(v.len() + 2);
    out.push('"');
    for c in v.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A JSON object from already-encoded values.
pub fn obj(fields: &[(&str, String)]) -> String {
    let body: Vec<String> = fields.iter().map(|(k, v)| format!("{}: {v}", s(k))).collect();
    format!("{{{}}}", body.join(", "))
}

/// A JSON array from already-encoded values.
pub fn arr(items: &[String]) -> String {
    format!("[{}]", items.join(", "))
}

/// Write `name.json` and `name.md` into `out`, and print the markdown.
pub fn write_results(out: &Path, name: &str, json: &str, md: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join(format!("{name}.json")), format!("{json}\n"))?;
    std::fs::write(out.join(format!("{name}.md")), md)?;
    println!("{md}");
    println!("(written: {}/{name}.json, {name}.md)", out.display());
    Ok(())
}

/// The command line this process was started with (for the result files).
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// Microseconds with one decimal.
pub fn us(v: f64) -> String {
    format!("{v:.1}")
}

/// `sinsd-bench cleanup PREFIX...`: after a run that died, a node of each prefix
/// (created with dead-node cleanup) removes the dead nodes' resources; then the
/// global segment goes. Fails if anything is left.
pub fn cleanup(prefixes: &[String]) -> anyhow::Result<()> {
    let mut left = Vec::new();
    for p in prefixes {
        anyhow::ensure!(
            p.starts_with("sinsd_b"),
            "refusing prefix `{p}`: not one of this bench's (sinsd_b...)"
        );
        let iox = runtime::IpcConfig::with_prefix(p).iceoryx2(Path::new("sinsd-bench cleanup"))?;
        let (node, c) = runtime::create_node("bench-cleanup", &iox)?;
        drop(node);
        println!("{p}: {} dead nodes cleaned, {} failed", c.removed, c.failed);
        left.extend(clean_prefix(&iox, p));
    }
    for l in &left {
        println!("LEFTOVER: {l}");
    }
    anyhow::ensure!(left.is_empty(), "{} leftovers", left.len());
    Ok(())
}
