//! `sinsctl status`: which daemons run and how they are, from their `Health`
//! reports on `sinsd/health/v1` (every daemon publishes one a second).
//!
//! The command listens for a while (at least one report period: a late joiner
//! gets a publisher's last report only on that publisher's next send), keeps the
//! newest report per daemon name, and prints one line per daemon seen plus one
//! "not running" line per expected daemon that was not. Before listening it
//! creates its iceoryx2 node with `runtime::create_node`, which lists the nodes
//! of the prefix (`Node::list`) and removes the stale resources of dead ones
//! (processes killed without cleaning up); their number is reported.
//!
//! Health verdict ([`StatusSummary::healthy`]): all six daemons of
//! [`DAEMONS`] reported and none of them carries `DEGRADED`, `INPUT_STALE` or
//! `STOPPING`. A past error alone (`last_error_*`, kept since the daemon started)
//! is shown with its age but does not fail the verdict: a daemon whose error
//! still matters sets one of the flags or stops. The CLI exits 0 when healthy,
//! 1 otherwise.

use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

use runtime::{EventLoop, Flow, IpcConfig, LoopOptions, PortConfig, Subscriber, Systemd, Wake, create_node};
use shared_types::messages::{Advice, Health, TIME_NONE_NS};
use sinsd::system::launch::DAEMONS;

/// The default listening time: two and a half report periods.
pub const DEFAULT_WAIT: Duration = Duration::from_millis(2500);

/// The flags that make a daemon unhealthy, with their short names.
const BAD_FLAGS: [(u32, &str); 3] =
    [(Health::INPUT_STALE, "stale"), (Health::STOPPING, "stopping"), (Health::DEGRADED, "degraded")];

/// The newest report of one daemon.
#[derive(Debug, Clone)]
pub struct DaemonStatus {
    /// Its name as reported (`<invalid UTF-8>` if it is not text).
    pub name: String,
    /// Its newest report.
    pub health: Health,
    /// Reports received from it while listening.
    pub reports: u32,
    /// Distinct process ids seen under this name (more than one: a restart, or
    /// two instances running).
    pub pids: Vec<u32>,
}

impl DaemonStatus {
    /// The short names of the unhealthy flags it carries (`stale`, `stopping`, `degraded`).
    #[must_use]
    pub fn bad_flags(&self) -> Vec<&'static str> {
        BAD_FLAGS.iter().filter(|(m, _)| self.health.header.has(*m)).map(|(_, n)| *n).collect()
    }

    /// Whether it recorded an error since it started.
    #[must_use]
    pub fn has_error(&self) -> bool {
        self.health.last_error_time_ns != TIME_NONE_NS
    }
}

/// What `sinsctl status` found.
#[derive(Debug, Clone)]
pub struct StatusSummary {
    /// Every daemon that reported: the six expected ones first (in [`DAEMONS`]
    /// order), then any other name, sorted.
    pub daemons: Vec<DaemonStatus>,
    /// Expected daemons that did not report.
    pub missing: Vec<&'static str>,
    /// Dead iceoryx2 nodes found under the prefix (their resources were removed).
    pub dead_nodes: usize,
    /// Dead nodes whose resources could not be removed (e.g. another user's).
    pub dead_nodes_not_removed: usize,
    /// How long it listened.
    pub listened: Duration,
    /// The supervisor's latest maneuver advice (docs/advisor.md), if one was published:
    /// the real-time advisory port keeps the last one for a late joiner. `None`
    /// with the advisor off, before its first advice, or in lockstep (no history).
    pub advice: Option<Advice>,
}

impl StatusSummary {
    /// All six daemons reported, none with `DEGRADED`, `INPUT_STALE` or `STOPPING`.
    #[must_use]
    pub fn healthy(&self) -> bool {
        self.problems().is_empty()
    }

    /// One text per problem (missing daemon, flag), empty if healthy.
    #[must_use]
    pub fn problems(&self) -> Vec<String> {
        let mut p: Vec<String> = self.missing.iter().map(|d| format!("{d} not running")).collect();
        for d in &self.daemons {
            let flags = d.bad_flags();
            if !flags.is_empty() {
                p.push(format!("{} {}", d.name, flags.join(", ")));
            }
        }
        p
    }

    /// The status of daemon `name`, if it reported.
    #[must_use]
    pub fn daemon(&self, name: &str) -> Option<&DaemonStatus> {
        self.daemons.iter().find(|d| d.name == name)
    }
}

/// `sinsctl status`: listen to the health reports for `wait`, print a table into
/// `out` and return what was found. `config_file` names the configuration in
/// errors (`--iceoryx2-config` on the command line).
pub fn status(
    ipc: &IpcConfig,
    config_file: &Path,
    wait: Duration,
    out: &mut impl Write,
) -> anyhow::Result<StatusSummary> {
    let iox = ipc.iceoryx2(config_file)?;
    // Listing happens inside create_node, before our own node exists.
    crate::same_user::check_live_system(&iox.global.prefix.to_string(), "status")?;
    let (node, cleanup) = create_node("sinsctl-status", &iox)?;
    let health: Subscriber<Health> = Subscriber::create(&node, &PortConfig::realtime())?;
    // Optional: a lockstep system's advisory port has no history and cannot be
    // opened with the real-time settings; the status is still complete without it.
    let advice_in: Option<Subscriber<Advice>> = Subscriber::create(&node, &PortConfig::realtime()).ok();
    let mut advice: Option<Advice> = None;
    let mut seen: Vec<DaemonStatus> = Vec::new();
    let mut error: Option<anyhow::Error> = None;
    let start = Instant::now();
    // A tick short enough to end close to `wait`; the loop sleeps in between.
    let tick = (wait / 4).clamp(Duration::from_millis(10), Duration::from_millis(100));
    let ev = EventLoop::new(LoopOptions { tick: Some(tick), ..LoopOptions::default() })?;
    ev.run(&[&health], None, &Systemd::without_watchdog(), |wake| {
        if let Wake::Input(_) | Wake::Tick = wake {
            let r = health.drain(|h| {
                let name = h.daemon_name().map_or_else(|_| "<invalid UTF-8>".to_string(), str::to_string);
                match seen.iter_mut().find(|d| d.name == name) {
                    Some(d) => {
                        d.reports += 1;
                        d.health = h;
                        if !d.pids.contains(&h.pid) {
                            d.pids.push(h.pid);
                        }
                    }
                    None => seen.push(DaemonStatus { name, health: h, reports: 1, pids: vec![h.pid] }),
                }
            });
            if let Err(e) = r {
                error = Some(e.into());
                return Flow::Stop;
            }
            if let Some(a) = &advice_in {
                // A receive error on the optional topic is not the status's failure.
                let _ = a.drain(|m| advice = Some(m));
            }
        }
        if start.elapsed() >= wait { Flow::Stop } else { Flow::Continue }
    })?;
    if let Some(e) = error {
        return Err(e);
    }
    let listened = start.elapsed();
    drop(health);
    drop(advice_in);
    drop(node);
    let rank = |name: &str| DAEMONS.iter().position(|d| *d == name).unwrap_or(DAEMONS.len());
    seen.sort_by(|a, b| rank(&a.name).cmp(&rank(&b.name)).then_with(|| a.name.cmp(&b.name)));
    let missing = DAEMONS.iter().copied().filter(|d| !seen.iter().any(|s| s.name == *d)).collect();
    let summary = StatusSummary {
        daemons: seen,
        missing,
        dead_nodes: cleanup.removed + cleanup.failed,
        dead_nodes_not_removed: cleanup.failed,
        listened,
        advice: advice.filter(|a| a.candidates > 0),
    };
    print_summary(&summary, ipc, out)?;
    Ok(summary)
}

/// The table, the missing daemons and the verdict line.
fn print_summary(s: &StatusSummary, ipc: &IpcConfig, out: &mut impl Write) -> std::io::Result<()> {
    let now = runtime::clock::monotonic_ns();
    writeln!(
        out,
        "{:<18} {:>8} {:>10} {:>8} {:>8} {:>7} {:>7}  {:<23} LAST ERROR",
        "DAEMON", "PID", "UPTIME", "IN [Hz]", "OUT [Hz]", "DROPS", "GATED", "FLAGS"
    )?;
    for d in &s.daemons {
        let h = &d.health;
        let flags = d.bad_flags();
        let mut pid = h.pid.to_string();
        if d.pids.len() > 1 {
            pid = format!("{pid}+{}", d.pids.len() - 1);
        }
        writeln!(
            out,
            "{:<18} {:>8} {:>10} {:>8} {:>8} {:>7} {:>7}  {:<23} {}",
            d.name,
            pid,
            uptime(h.uptime_ns),
            rate(h.input_rate_hz),
            rate(h.output_rate_hz),
            h.drops,
            h.gate_rejections,
            if flags.is_empty() { "ok".to_string() } else { flags.join(",") },
            last_error(h, now)
        )?;
    }
    for m in &s.missing {
        writeln!(
            out,
            "{m:<18} {:>8} not running (no health report in {:.1} s)",
            "-",
            s.listened.as_secs_f64()
        )?;
    }
    let running = DAEMONS.len() - s.missing.len();
    let dead = match (s.dead_nodes, s.dead_nodes_not_removed) {
        (0, _) => "no dead iceoryx2 nodes".to_string(),
        (n, 0) => format!("{n} dead iceoryx2 node(s) found, their stale resources removed"),
        (n, f) => format!("{n} dead iceoryx2 node(s) found, {f} of them could not be cleaned up"),
    };
    let prefix = ipc.prefix.as_deref().unwrap_or("(default)");
    writeln!(out, "{running} of {} daemons reporting (prefix {prefix}); {dead}", DAEMONS.len())?;
    if let Some(a) = &s.advice {
        writeln!(out, "{}", advice_line(a))?;
    }
    let problems = s.problems();
    if problems.is_empty() {
        writeln!(out, "healthy")?;
    } else {
        writeln!(out, "NOT healthy: {}", problems.join("; "))?;
    }
    Ok(())
}

/// The advice in one line for the navigator: the turn (or "keep the course"), when,
/// and what it buys in heading σ RMS over the horizon against the straight course.
#[must_use]
pub fn advice_line(a: &Advice) -> String {
    let arcmin = |rad: f64| rad.to_degrees() * 60.0;
    let horizon_h = a.horizon_ns as f64 / 3.6e12;
    let at = a.header.sensor_time_ns as f64 * 1e-9;
    let what = if a.best_angle == 0.0 || !a.best_angle.is_finite() {
        "keep the course".to_string()
    } else {
        let delay_min = if a.best_delay_ns == TIME_NONE_NS { 0.0 } else { a.best_delay_ns as f64 / 6e10 };
        format!(
            "turn {:.0}° to {} at {:.2}°/s {}",
            a.best_angle.to_degrees().abs(),
            if a.best_angle > 0.0 { "starboard" } else { "port" },
            a.best_rate.to_degrees().abs(),
            if delay_min < 0.5 { "now".to_string() } else { format!("in {delay_min:.0} min") }
        )
    };
    format!(
        "advice (t = {at:.0} s): {what}: heading σ RMS over {horizon_h:.1} h {:.2}′ against {:.2}′ straight \
         (now {:.2}′)",
        arcmin(a.heading_sigma_rms_best),
        arcmin(a.heading_sigma_rms_straight),
        arcmin(a.heading_sigma_now)
    )
}

/// `h:mm:ss` (days as `Nd h:mm:ss`); `-` if unknown.
fn uptime(ns: i64) -> String {
    if ns < 0 {
        return "-".to_string();
    }
    let s = ns / 1_000_000_000;
    let (d, h, m, s) = (s / 86_400, s / 3600 % 24, s / 60 % 60, s % 60);
    if d > 0 { format!("{d}d {h}:{m:02}:{s:02}") } else { format!("{h}:{m:02}:{s:02}") }
}

/// A rate with one decimal; `-` for NaN (unknown / no such port).
fn rate(hz: f64) -> String {
    if hz.is_finite() { format!("{hz:.1}") } else { "-".to_string() }
}

/// `-`, or `code N, 12 s ago: text` (the error time is CLOCK_MONOTONIC of this
/// host, the same clock as `now`).
fn last_error(h: &Health, now: i64) -> String {
    if h.last_error_time_ns == TIME_NONE_NS {
        return "-".to_string();
    }
    let age_s = (now.saturating_sub(h.last_error_time_ns)).max(0) as f64 * 1e-9;
    let age = if age_s < 120.0 {
        format!("{age_s:.0} s")
    } else if age_s < 7200.0 {
        format!("{:.0} min", age_s / 60.0)
    } else {
        format!("{:.1} h", age_s / 3600.0)
    };
    let text = h.last_error_text().unwrap_or("<invalid UTF-8>");
    format!("code {}, {age} ago: {text}", h.last_error_code)
}

/// clap value parser of `--wait-s`: seconds, at least one report period (1 s).
pub fn parse_wait_s(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && (1.0..=3600.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be between 1 (one health report period) and 3600 s, got {v}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advice_line_says_the_turn_and_what_it_buys() {
        // The paper case of docs/advisor.md: 90° at 1°/s, 4.44′ against 10.48′.
        let a = Advice {
            header: shared_types::messages::Header {
                sensor_time_ns: 7_200_000_000_000,
                ..Default::default()
            },
            best_angle: 90f64.to_radians(),
            best_rate: 1f64.to_radians(),
            heading_sigma_rms_best: (4.44 / 60.0f64).to_radians(),
            heading_sigma_rms_straight: (10.48 / 60.0f64).to_radians(),
            heading_sigma_now: (12.0 / 60.0f64).to_radians(),
            best_delay_ns: 0,
            horizon_ns: 6 * 3_600_000_000_000,
            candidates: 11,
            ..Advice::default()
        };
        assert_eq!(
            advice_line(&a),
            "advice (t = 7200 s): turn 90° to starboard at 1.00°/s now: heading σ RMS over 6.0 h 4.44′ \
             against 10.48′ straight (now 12.00′)"
        );
        let keep = Advice { best_angle: 0.0, best_delay_ns: 600_000_000_000, ..a };
        assert!(advice_line(&keep).contains("keep the course: heading"), "{}", advice_line(&keep));
        let port = Advice { best_angle: -(30f64.to_radians()), best_delay_ns: 600_000_000_000, ..a };
        assert!(
            advice_line(&port).contains("turn 30° to port at 1.00°/s in 10 min"),
            "{}",
            advice_line(&port)
        );
    }

    #[test]
    fn formats() {
        assert_eq!(uptime(3_723_000_000_000), "1:02:03");
        assert_eq!(uptime(90_000_000_000_000), "1d 1:00:00");
        assert_eq!(uptime(-1), "-");
        assert_eq!(rate(f64::NAN), "-");
        assert_eq!(rate(99.96), "100.0");
        let mut h = Health::default();
        assert_eq!(last_error(&h, 0), "-");
        h.set_last_error(2, 1_000_000_000, "gate");
        assert_eq!(last_error(&h, 13_000_000_000), "code 2, 12 s ago: gate");
        assert!(parse_wait_s("0.5").is_err() && parse_wait_s("x").is_err());
        assert_eq!(parse_wait_s("2.5"), Ok(2.5));
    }
}
