//! `sinsd-bench throughput`: the paper case navigated in process (`sinsctl run`'s
//! library call) and by the six daemons in lockstep (`run_system`, replay as fast
//! as the consumers take it), the same recording, `runs` times each, CSV and
//! (optionally) the binary `.sinsrec` recording.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use runtime::IpcConfig;
use sinsd::Timing;
use sinsd::system::launch::DaemonCommand;
use sinsd::system::replay::Speed;
use sinsd::system::{SystemRun, run_system, unique_prefix};

use crate::common::{self, Machine, arr, num, obj, s};

/// Arguments.
#[derive(Debug, Clone)]
pub struct Args {
    /// Hours of the paper case.
    pub hours: f64,
    /// Runs per path.
    pub runs: u32,
    /// Also the binary recording.
    pub binary: bool,
    /// Result and work directory.
    pub out: PathBuf,
    /// The daemons.
    pub command: DaemonCommand,
}

/// One timed run.
#[derive(Debug, Clone)]
struct Run {
    samples: u64,
    /// Whole call [s] (the lockstep one includes starting and stopping the daemons).
    total_s: f64,
    /// Lockstep only: first sample sent → last row written [s].
    stream_s: Option<f64>,
    load: f64,
    leftovers: Vec<String>,
}

fn in_process(rec: &Path, out: &Path) -> anyhow::Result<Run> {
    let load = common::loadavg();
    let t = Instant::now();
    let s = sinsctl_commands::run::run_with_config_file(rec, None, out)?;
    Ok(Run {
        samples: s.counters.imu_samples,
        total_s: t.elapsed().as_secs_f64(),
        stream_s: None,
        load,
        leftovers: Vec::new(),
    })
}

fn lockstep(rec: &Path, out: &Path, command: &DaemonCommand) -> anyhow::Result<Run> {
    let nav_toml = rec.join("nav.toml");
    let cfg = pipeline::RunConfig::from_file(&nav_toml)?;
    let streams = recording::binary::open_sensor_streams(rec, None)?;
    let with_filter = cfg.filter_on(streams.gnss.is_some(), streams.log.is_some());
    drop(streams);
    let load = common::loadavg();
    let t = Instant::now();
    // The same outputs as the in-process run (nav.csv, estimates.csv), so that both
    // pay for formatting and writing.
    let mut sink = sinsctl_commands::run::FileOutputs::create(out, with_filter)?;
    let prefix = unique_prefix("bthr");
    let run = SystemRun {
        recording: rec.to_path_buf(),
        nav_toml: nav_toml.clone(),
        work: out.join("daemons"),
        timing: Timing::Lockstep,
        speed: Speed::Max,
        command: command.clone(),
        prefix: prefix.clone(),
    };
    let result = run_system(&run, &mut sink, |_| {});
    let flushed = sink.flush();
    drop(sink);
    let total_s = t.elapsed().as_secs_f64();
    // run_system removed the prefix's segment; check that nothing else is left.
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(&nav_toml)?;
    let leftovers = common::clean_prefix(&iox, &prefix);
    let summary = result?;
    flushed?;
    anyhow::ensure!(summary.recorded.drops == 0, "lockstep run lost {} messages", summary.recorded.drops);
    Ok(Run {
        samples: summary.imu_samples,
        total_s,
        stream_s: Some(summary.wall.as_secs_f64()),
        load,
        leftovers,
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// Median samples/s of the whole call and (lockstep) of the stream.
fn rates(runs: &[Run]) -> (f64, Option<f64>) {
    let total = median(runs.iter().map(|r| r.samples as f64 / r.total_s).collect());
    let stream: Vec<f64> = runs.iter().filter_map(|r| r.stream_s.map(|w| r.samples as f64 / w)).collect();
    (total, (!stream.is_empty()).then(|| median(stream)))
}

/// Run the benchmark and write `throughput.json` / `throughput.md`; returns the
/// lockstep / in-process ratio of the medians per recording format (`csv`, `binary`).
pub fn run(a: &Args) -> anyhow::Result<Vec<(&'static str, f64)>> {
    anyhow::ensure!(a.hours > 0.0 && a.hours.is_finite(), "--hours must be positive");
    anyhow::ensure!(a.runs >= 1, "--runs must be ≥ 1");
    let work = a.out.join("throughput");
    let rec_csv = common::recording(&work.join(format!("recording-{}h", a.hours)), a.hours * 3600.0)?;
    let mut recordings = vec![("csv", rec_csv.clone())];
    if a.binary {
        let rec_bin = work.join(format!("recording-{}h-binary", a.hours));
        if !rec_bin.join("imu.sinsrec").is_file() {
            let t = Instant::now();
            recording::binary::csv_to_binary(
                &rec_csv,
                &rec_bin,
                &recording::binary::CreationInfo::now("sinsd-bench throughput"),
            )
            .context("converting the recording to binary")?;
            eprintln!("converted to {} in {:.1} s", rec_bin.display(), t.elapsed().as_secs_f64());
        }
        std::fs::copy(rec_csv.join("nav.toml"), rec_bin.join("nav.toml"))?;
        recordings.push(("binary", rec_bin));
    }
    let started = common::utc_now();
    let mut results: Vec<(&str, &str, Vec<Run>)> = Vec::new();
    for (format, rec) in &recordings {
        let mut inproc = Vec::new();
        let mut lock = Vec::new();
        // Alternate the two paths, so that both see the same drift of the load.
        for i in 0..a.runs {
            let r = in_process(rec, &work.join(format!("out-inprocess-{format}")))?;
            eprintln!(
                "{format} in-process run {}: {} samples in {:.2} s ({:.0}/s), load {:.2}",
                i + 1,
                r.samples,
                r.total_s,
                r.samples as f64 / r.total_s,
                r.load
            );
            inproc.push(r);
            let r = lockstep(rec, &work.join(format!("out-lockstep-{format}")), &a.command)?;
            eprintln!(
                "{format} lockstep run {}: {} samples in {:.2} s ({:.0}/s; stream {:.2} s), load {:.2}, leftovers {}",
                i + 1,
                r.samples,
                r.total_s,
                r.samples as f64 / r.total_s,
                r.stream_s.unwrap_or(f64::NAN),
                r.load,
                r.leftovers.len()
            );
            lock.push(r);
        }
        results.push((format, "in-process", inproc));
        results.push((format, "lockstep", lock));
    }
    let machine = Machine::read();
    let mut md = format!(
        "### Throughput: {} h paper case, in process vs six daemons in lockstep\n\n\
         {} runs per path, alternating, started {started}; {} CPUs ({}). Samples/s = IMU samples / wall time \
         of the whole call (lockstep: including starting and stopping the daemons; in brackets first sample sent → \
         last row written).\n\n\
         | recording | path | runs (samples/s) | median samples/s | load at start |\n|---|---|---|---|---|\n",
        a.hours, a.runs, machine.cpus, machine.model
    );
    let mut json_paths = Vec::new();
    let mut medians = std::collections::HashMap::new();
    for (format, path, runs) in &results {
        let (total, stream) = rates(runs);
        medians.insert((*format, *path), total);
        let each: Vec<String> = runs
            .iter()
            .map(|r| {
                let base = format!("{:.0}", r.samples as f64 / r.total_s);
                match r.stream_s {
                    Some(w) => format!("{base} ({:.0})", r.samples as f64 / w),
                    None => base,
                }
            })
            .collect();
        let loads: Vec<String> = runs.iter().map(|r| format!("{:.2}", r.load)).collect();
        md += &format!(
            "| {format} | {path} | {} | **{:.0}**{} | {} |\n",
            each.join(", "),
            total,
            stream.map_or_else(String::new, |w| format!(" ({w:.0})")),
            loads.join(", ")
        );
        let runs_json: Vec<String> = runs
            .iter()
            .map(|r| {
                obj(&[
                    ("samples", r.samples.to_string()),
                    ("total_s", num(r.total_s)),
                    ("stream_s", r.stream_s.map_or_else(|| "null".to_owned(), num)),
                    ("load_at_start", num(r.load)),
                    ("leftovers", arr(&r.leftovers.iter().map(|l| s(l)).collect::<Vec<_>>())),
                ])
            })
            .collect();
        json_paths.push(obj(&[
            ("recording", s(format)),
            ("path", s(path)),
            ("median_samples_per_s", num(total)),
            ("median_stream_samples_per_s", stream.map_or_else(|| "null".to_owned(), num)),
            ("runs", arr(&runs_json)),
        ]));
    }
    md += "\n| recording | lockstep / in-process (target ≥ 0.5) |\n|---|---|\n";
    let mut ratios = Vec::new();
    let mut summary = Vec::new();
    for (format, _) in &recordings {
        if let (Some(l), Some(i)) =
            (medians.get(&(*format, "lockstep")), medians.get(&(*format, "in-process")))
        {
            md += &format!("| {format} | {:.2} |\n", l / i);
            ratios.push(obj(&[("recording", s(format)), ("lockstep_over_in_process", num(l / i))]));
            summary.push((*format, l / i));
        }
    }
    let left: usize = results.iter().flat_map(|(_, _, r)| r.iter()).map(|r| r.leftovers.len()).sum();
    md += &format!("\nleftovers in /dev/shm and /tmp/iceoryx2 after the lockstep runs: {left}\n");
    let json = obj(&[
        ("benchmark", s("throughput")),
        ("command", s(&common::command_line())),
        ("started", s(&started)),
        ("finished", s(&common::utc_now())),
        ("machine", machine.json()),
        ("hours", num(a.hours)),
        ("runs", a.runs.to_string()),
        ("paths", arr(&json_paths)),
        ("ratios", arr(&ratios)),
    ]);
    common::write_results(&a.out, "throughput", &json, &md)?;
    Ok(summary)
}
