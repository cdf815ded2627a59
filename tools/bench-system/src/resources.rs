//! `sinsd-bench resources`: CPU and memory of the six daemons in real time at
//! 100 Hz (a recording replayed at 1×), from `/proc/PID/stat` (utime + stime over
//! the window, in CLK_TCK) and `/proc/PID/status` (VmRSS, VmHWM).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context;
use runtime::{IpcConfig, PortConfig, create_node};
use sinsd::Timing;
use sinsd::config::Sensors;
use sinsd::system::launch::{DAEMONS, DaemonCommand, System, SystemSpec, health_subscriber};
use sinsd::system::replay::{Replay, Speed};
use sinsd::system::unique_prefix;

use crate::common::{self, Machine, arr, num, obj, s};
use crate::latency::{BarePath, StopOnDrop, join_probe};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Seconds after `go` before the window opens (start-up, first page faults).
const WARMUP_S: f64 = 5.0;

/// Arguments.
#[derive(Debug, Clone)]
pub struct Args {
    /// Window length [s].
    pub seconds: u64,
    /// Result and work directory.
    pub out: PathBuf,
    /// The daemons.
    pub command: DaemonCommand,
}

/// utime + stime of a process [clock ticks].
fn cpu_ticks(pid: &str) -> anyhow::Result<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat"))?;
    // The command name (field 2) may hold spaces and parentheses: the fields
    // after the last ')' start at field 3 (state); utime and stime are 14 and 15.
    let rest = stat.rsplit_once(')').map(|(_, r)| r).context("malformed /proc/PID/stat")?;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let get =
        |i: usize| -> anyhow::Result<u64> { Ok(f.get(i).context("short /proc/PID/stat")?.parse::<u64>()?) };
    Ok(get(11)? + get(12)?)
}

/// Time on CPU of all threads of a process from the scheduler [ns]
/// (`/proc/PID/task/*/schedstat`, first field): a cross-check of the tick-based
/// utime + stime.
fn run_ns(pid: &str) -> anyhow::Result<u64> {
    let mut sum = 0;
    for task in std::fs::read_dir(format!("/proc/{pid}/task"))? {
        let path = task?.path().join("schedstat");
        let text = std::fs::read_to_string(&path)?;
        sum += text.split_whitespace().next().context("empty schedstat")?.parse::<u64>()?;
    }
    Ok(sum)
}

/// VmRSS and VmHWM [kB].
fn memory_kb(pid: &str) -> anyhow::Result<(u64, u64)> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status"))?;
    let field = |key: &str| -> anyhow::Result<u64> {
        let line = status.lines().find(|l| l.starts_with(key)).with_context(|| format!("no {key}"))?;
        Ok(line.split_whitespace().nth(1).with_context(|| format!("malformed {key}"))?.parse::<u64>()?)
    };
    Ok((field("VmRSS:")?, field("VmHWM:")?))
}

struct Row {
    name: String,
    pid: String,
    cpu_pct: f64,
    sched_pct: f64,
    rss_kb: u64,
    hwm_kb: u64,
}

/// What `sinsd-bench targets` needs of a resources run.
#[derive(Debug, Clone, Copy, Default)]
pub struct Summary {
    /// CPU % of one core of the six daemons together (utime + stime).
    pub cpu_percent: f64,
    /// The bare two-process 100 Hz path beside them (forward + relay).
    pub bare_cpu_percent: f64,
    /// Largest VmRSS of a daemon [MiB].
    pub max_rss_mib: f64,
    /// 1-min load average before and after.
    pub load: (f64, f64),
}

/// Run the benchmark and write `resources.json` / `resources.md`.
pub fn run(a: &Args) -> anyhow::Result<Summary> {
    anyhow::ensure!(a.seconds >= 1, "--seconds must be ≥ 1");
    let work = a.out.join("resources");
    let duration_s = a.seconds as f64 + WARMUP_S + 3.0;
    let rec = common::recording(&work.join(format!("recording-{}", a.seconds)), duration_s)?;
    let nav_toml = rec.join("nav.toml");
    let prefix = unique_prefix("bres");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(&nav_toml)?;
    let prefix_bare = unique_prefix("bresbare");
    let iox_bare = IpcConfig::with_prefix(&prefix_bare).iceoryx2(&nav_toml)?;
    let tck = rustix::param::clock_ticks_per_second() as f64;
    let started = common::utc_now();
    let load_before = common::loadavg();
    let result = (|| -> anyhow::Result<(Vec<Row>, f64)> {
        let streams = recording::binary::open_sensor_streams(&rec, None)?;
        let sensors = Sensors { gnss: streams.gnss.is_some(), log: streams.log.is_some() };
        drop(streams);
        let (node, _) = create_node("bench-main", &iox)?;
        let health = health_subscriber(&node)?;
        let mut replay = Replay::prepare(&rec, &iox, PortConfig::realtime(), Speed::Times(1.0))?;
        let spec = SystemSpec {
            work: work.join("daemons"),
            nav_toml: std::path::absolute(&nav_toml)?,
            timing: Timing::Realtime,
            sensors,
            prefix: prefix.clone(),
            command: a.command.clone(),
        };
        let mut system = System::start(&spec)?;
        system.wait_ready(&health, Duration::from_secs(60))?;
        // The bare path of the latency benchmark beside it (source thread →
        // forward process → relay process → probe thread, 100 Hz): what two
        // processes that do nothing but wake up and republish cost.
        let stop = Arc::new(AtomicBool::new(false));
        let _stop_guard = StopOnDrop(Arc::clone(&stop));
        let n = (duration_s * 100.0) as u64;
        let deadline = Instant::now() + Duration::from_secs_f64(duration_s + 60.0);
        let bare = BarePath::start(
            true,
            &iox_bare,
            &prefix_bare,
            n,
            Duration::from_micros(3_333),
            deadline,
            &stop,
            &work,
        )?;
        std::thread::sleep(Duration::from_millis(500));
        let t_go = Instant::now();
        replay.go();
        bare.go.send(t_go).map_err(|_| anyhow::anyhow!("bare source gone"))?;
        std::thread::sleep(Duration::from_secs_f64(WARMUP_S));
        let mut pids: Vec<(String, String)> = Vec::new();
        for d in DAEMONS {
            let pid = system.pid(d).with_context(|| format!("no pid for {d}"))?;
            pids.push((d.to_owned(), pid.to_string()));
        }
        // The bench itself: the replay's three threads (the stand-in for the
        // sensors) and this thread, for comparison.
        pids.push(("sinsd-bench (replay, bare source and probe)".to_owned(), std::process::id().to_string()));
        pids.push(("bare: bench-forward".to_owned(), bare.processes[1].pid().to_string()));
        pids.push(("bare: bench-relay".to_owned(), bare.processes[0].pid().to_string()));
        let before: Vec<u64> = pids.iter().map(|(_, p)| cpu_ticks(p)).collect::<anyhow::Result<_>>()?;
        let before_ns: Vec<u64> = pids.iter().map(|(_, p)| run_ns(p)).collect::<anyhow::Result<_>>()?;
        let t0 = Instant::now();
        std::thread::sleep(Duration::from_secs(a.seconds));
        let after: Vec<u64> = pids.iter().map(|(_, p)| cpu_ticks(p)).collect::<anyhow::Result<_>>()?;
        let after_ns: Vec<u64> = pids.iter().map(|(_, p)| run_ns(p)).collect::<anyhow::Result<_>>()?;
        let window = t0.elapsed().as_secs_f64();
        let mut rows = Vec::new();
        for (i, (name, pid)) in pids.iter().enumerate() {
            let (rss_kb, hwm_kb) = memory_kb(pid)?;
            rows.push(Row {
                name: name.clone(),
                pid: pid.clone(),
                cpu_pct: (after[i] - before[i]) as f64 / tck / window * 100.0,
                sched_pct: (after_ns[i] - before_ns[i]) as f64 * 1e-9 / window * 100.0,
                rss_kb,
                hwm_kb,
            });
        }
        system.check_alive()?;
        replay.join()?;
        join_probe(bare.probe, "bare")?;
        bare.source.join().map_err(|_| anyhow::anyhow!("bare source panicked"))??;
        for mut p in bare.processes {
            p.finish(Duration::from_secs(10))?;
        }
        system.stop();
        drop(health);
        drop(node);
        Ok((rows, window))
    })();
    let mut left = common::clean_prefix(&iox, &prefix);
    left.extend(common::clean_prefix(&iox_bare, &prefix_bare));
    for l in &left {
        eprintln!("LEFTOVER: {l}");
    }
    let (rows, window) = result?;
    let load_after = common::loadavg();
    let machine = Machine::read();
    let daemons: Vec<&Row> =
        rows.iter().filter(|r| r.name.starts_with("sinsd-") && !r.name.contains("bench")).collect();
    let total: f64 = daemons.iter().map(|r| r.cpu_pct).sum();
    let total_sched: f64 = daemons.iter().map(|r| r.sched_pct).sum();
    let max_rss = daemons.iter().map(|r| r.rss_kb).max().unwrap_or(0);
    let max_hwm = daemons.iter().map(|r| r.hwm_kb).max().unwrap_or(0);
    let mb = |kb: u64| kb as f64 / 1024.0;
    let mut md = format!(
        "### Resources: six daemons in real time at 100 Hz\n\n\
         Window {window:.1} s (after {WARMUP_S} s warm-up), started {started}, load {load_before:.2} → {load_after:.2}, \
         CLK_TCK {tck}; {} CPUs ({}).\n\n\
         | process | CPU % of one core (utime+stime) | (schedstat) | VmRSS MiB | VmHWM MiB |\n|---|---|---|---|---|\n",
        machine.cpus, machine.model
    );
    for r in &rows {
        md += &format!(
            "| {} | {:.2} | {:.2} | {:.1} | {:.1} |\n",
            r.name,
            r.cpu_pct,
            r.sched_pct,
            mb(r.rss_kb),
            mb(r.hwm_kb)
        );
    }
    md += &format!(
        "| **six daemons** | **{total:.2}** (target < 2) | {total_sched:.2} | max {:.1} (target < 30 MB each) | max {:.1} |\n\nleftovers in /dev/shm and /tmp/iceoryx2: {}\n",
        mb(max_rss),
        mb(max_hwm),
        left.len()
    );
    let rows_json: Vec<String> = rows
        .iter()
        .map(|r| {
            obj(&[
                ("process", s(&r.name)),
                ("pid", r.pid.clone()),
                ("cpu_percent_of_one_core", num(r.cpu_pct)),
                ("cpu_percent_of_one_core_schedstat", num(r.sched_pct)),
                ("vm_rss_kb", r.rss_kb.to_string()),
                ("vm_hwm_kb", r.hwm_kb.to_string()),
            ])
        })
        .collect();
    let json = obj(&[
        ("benchmark", s("resources")),
        ("command", s(&common::command_line())),
        ("started", s(&started)),
        ("machine", machine.json()),
        ("window_s", num(window)),
        ("clk_tck", num(tck)),
        ("load_before", num(load_before)),
        ("load_after", num(load_after)),
        ("processes", arr(&rows_json)),
        ("daemons_cpu_percent_total", num(total)),
        ("daemons_cpu_percent_total_schedstat", num(total_sched)),
        ("daemons_max_vm_rss_kb", max_rss.to_string()),
        ("daemons_max_vm_hwm_kb", max_hwm.to_string()),
        ("leftovers", arr(&left.iter().map(|l| s(l)).collect::<Vec<_>>())),
    ]);
    common::write_results(&a.out, "resources", &json, &md)?;
    let bare_cpu_percent = rows.iter().filter(|r| r.name.starts_with("bare:")).map(|r| r.cpu_pct).sum();
    Ok(Summary {
        cpu_percent: total,
        bare_cpu_percent,
        max_rss_mib: mb(max_rss),
        load: (load_before, load_after),
    })
}
