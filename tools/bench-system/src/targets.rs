//! `sinsd-bench targets`: every system requirement of issue 19 in one command
//! (docs/benchmarks.md, "Targets"): rounds of `resources`, `latency` (filter on and
//! off, alternating block by block) and `throughput` (CSV and binary), one after
//! the other in each round so that all see the same drift of the load; then the
//! median of the rounds against each target, with `uptime` before and after (a
//! quiet machine has a load well below 1; the CPU target is < 1.5 % there and
//! < 2 % at load ≈ 2).

use std::path::PathBuf;

use sinsd::system::launch::DaemonCommand;

use crate::common::{self, arr, num, obj, s};
use crate::{latency, resources, throughput};

/// Arguments.
#[derive(Debug, Clone)]
pub struct Args {
    /// Rounds (each: resources, latency, throughput); medians over them.
    pub rounds: u32,
    /// `resources` window [s].
    pub seconds: u64,
    /// `latency` samples per variant and round (one block each).
    pub samples: u64,
    /// `throughput` hours of the paper case (the requirement: 8).
    pub hours: f64,
    /// Also the binary recording.
    pub binary: bool,
    /// Result and work directory.
    pub out: PathBuf,
    /// The daemons.
    pub command: DaemonCommand,
}

/// The load above which the CPU target is the loaded machine's (< 2 %) rather
/// than the quiet machine's (< 1.5 %).
const QUIET_LOAD: f64 = 1.0;

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

fn uptime() -> String {
    std::process::Command::new("uptime")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .filter(|u| !u.is_empty())
        .unwrap_or_else(|| format!("load average {:.2} (/proc/loadavg)", common::loadavg()))
}

fn each(v: &[f64], digits: usize) -> String {
    v.iter().map(|x| format!("{x:.digits$}")).collect::<Vec<_>>().join(", ")
}

fn verdict(ok: bool) -> &'static str {
    if ok { "yes" } else { "**no**" }
}

/// Run the rounds, print and write `targets.md` / `targets.json`.
pub fn run(a: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(a.rounds >= 1, "--rounds must be ≥ 1");
    let up_before = uptime();
    let started = common::utc_now();
    eprintln!("targets: {up_before}");
    let mut res = Vec::new();
    let mut lat = Vec::new();
    let mut thr = Vec::new();
    for r in 0..a.rounds {
        let out = a.out.join(format!("round-{}", r + 1));
        eprintln!("round {}/{}: resources ({} s)", r + 1, a.rounds, a.seconds);
        res.push(resources::run(&resources::Args {
            seconds: a.seconds,
            out: out.clone(),
            command: a.command.clone(),
        })?);
        eprintln!("round {}/{}: latency ({} samples per variant)", r + 1, a.rounds, a.samples);
        lat.push(latency::run(&latency::Args {
            samples: a.samples,
            blocks: 1,
            load_threads: 0,
            variants: vec![latency::Variant::FilterOn, latency::Variant::FilterOff],
            out: out.clone(),
            command: a.command.clone(),
        })?);
        eprintln!("round {}/{}: throughput ({} h)", r + 1, a.rounds, a.hours);
        thr.push(throughput::run(&throughput::Args {
            hours: a.hours,
            runs: 1,
            binary: a.binary,
            out,
            command: a.command.clone(),
        })?);
    }
    let up_after = uptime();
    let loads: Vec<f64> = res.iter().flat_map(|r| [r.load.0, r.load.1]).collect();
    let load = median(loads.clone());
    let cpu: Vec<f64> = res.iter().map(|r| r.cpu_percent).collect();
    let bare: Vec<f64> = res.iter().map(|r| r.bare_cpu_percent).collect();
    let rss: Vec<f64> = res.iter().map(|r| r.max_rss_mib).collect();
    let cpu_target = if load < QUIET_LOAD { 1.5 } else { 2.0 };
    let machine_kind = if load < QUIET_LOAD { "quiet" } else { "loaded" };
    let pick = |variant: &str, k: usize| -> Vec<f64> {
        lat.iter()
            .filter_map(|l| l.variants.iter().find(|v| v.0 == variant))
            .map(|v| match k {
                0 => v.1,
                1 => v.2,
                _ => v.3,
            })
            .collect()
    };
    let (p50_on, p99_on, abs_on) = (pick("filter-on", 0), pick("filter-on", 1), pick("filter-on", 2));
    let abs_off = pick("filter-off", 2);
    let busy: Vec<f64> = abs_on.iter().zip(&abs_off).map(|(on, off)| on / off - 1.0).collect();
    let ratio = |format: &str| -> Vec<f64> {
        thr.iter().filter_map(|t| t.iter().find(|x| x.0 == format)).map(|x| x.1).collect()
    };
    let (csv, bin) = (ratio("csv"), ratio("binary"));

    let mut md = format!(
        "### Targets (issue 19), {} round(s), started {started}\n\n\
         before: `{up_before}`  \nafter: `{up_after}`  \nmedian load during the resources windows {load:.2}: \
         a **{machine_kind}** machine (CPU target {cpu_target} %).\n\n\
         | requirement | target | rounds | median | met? |\n|---|---|---|---|---|\n",
        a.rounds
    );
    let mut rows = Vec::new();
    let mut row = |what: &str, target: &str, v: &[f64], digits: usize, ok: fn(f64) -> bool| {
        let m = median(v.to_vec());
        md += &format!(
            "| {what} | {target} | {} | **{m:.digits$}** | {} |\n",
            each(v, digits),
            if m.is_nan() {
                "not measured"
            } else if target == "—" {
                "—"
            } else {
                verdict(ok(m))
            }
        );
        rows.push(obj(&[("requirement", s(what)), ("target", s(target)), ("median", num(m))]));
    };
    if cpu_target < 2.0 {
        row("six daemons, CPU % of one core at 100 Hz (quiet)", "< 1.5", &cpu, 2, |m| m < 1.5);
    } else {
        row("six daemons, CPU % of one core at 100 Hz (loaded)", "< 2", &cpu, 2, |m| m < 2.0);
    }
    row("  (bare two-process 100 Hz path beside them, for scale)", "—", &bare, 2, |_| true);
    row("largest daemon VmRSS, MiB", "< 28.6 (30 MB)", &rss, 1, |m| m < 30e6 / 1048576.0);
    row("lockstep / in process, CSV", "≥ 0.5", &csv, 2, |m| m >= 0.5);
    if a.binary {
        row("lockstep / in process, binary", "≥ 0.5", &bin, 2, |m| m >= 0.5);
    }
    row("latency p50, system / bare two-hop (filter on)", "≤ 1.2", &p50_on, 2, |m| m <= 1.2);
    row("latency p99, system / bare two-hop (filter on)", "≤ 1.5", &p99_on, 2, |m| m <= 1.5);
    row(
        "latency p50 estimator busy / idle − 1",
        "±10 %",
        &busy.iter().map(|b| b * 100.0).collect::<Vec<_>>(),
        1,
        |m| m.abs() <= 10.0,
    );
    md += &format!(
        "\nThroughput on the {} h paper case (the requirement: 8 h); latency {} samples per variant per round. \
         Per-round tables: `{}/round-N/`.\n",
        a.hours,
        a.samples,
        a.out.display()
    );
    let json = obj(&[
        ("benchmark", s("targets")),
        ("command", s(&common::command_line())),
        ("started", s(&started)),
        ("finished", s(&common::utc_now())),
        ("uptime_before", s(&up_before)),
        ("uptime_after", s(&up_after)),
        ("median_load", num(load)),
        ("loads", arr(&loads.iter().map(|&l| num(l)).collect::<Vec<_>>())),
        ("rows", arr(&rows)),
    ]);
    common::write_results(&a.out, "targets", &json, &md)
}
