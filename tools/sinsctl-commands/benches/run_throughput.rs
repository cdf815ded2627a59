//! IMU samples per second of `sinsctl run` on a 1 h recording of the paper's case
//! (method.md "Simulation case": 100 Hz IMU, GNSS and log for the first 0.3 h,
//! then the one-component log alone; here a 90° turn at 1°/s starts at t = 0.5 h so that the
//! detector, the schedule and the estimation phase are all exercised within 1 h).
//!
//! The project brief's target is 500 000 IMU samples/s for the in-process run on
//! CSV input, ten times KF-GINS (47 600 epochs/s on this machine). Variants:
//!
//! * `csv_filter`: [`run`] end to end: CSV parsing, integrator, turn detector,
//!   17-state filter, CSV writing of nav/estimates/events;
//! * `csv_free_inertial`: the same with `[filter] enabled = false`;
//! * `memory_filter` / `memory_free_inertial`: `Navigator::run` over rows already
//!   in memory into a sink that drops them, i.e. computation only (no parsing, no
//!   formatting), to separate I/O from arithmetic.
//!
//! The recording is generated once, outside the timed loop, into a temporary
//! directory that is removed at the end. Each variant is run once before timing
//! and its counters checked, so a failing run cannot be timed as a fast one (a CSV
//! variant whose run returns an error is printed as `SKIPPED` and not timed).
//!
//! `cargo bench -p sinsctl-commands --bench run_throughput` (about 1–2 min on 2 cores).

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use pipeline::config::RunConfig;
use pipeline::merge_rows;
use pipeline::{EstimatesOutput, Event, NavOutput, NavSink, Navigator, RunCounters};
use recording::{GnssRow, ImuRow, LogRow};
use sim::{Scenario, VecSink};
use sinsctl_commands::run::run;
use sinsctl_commands::simulate::{nav_toml_text, simulate};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

/// The benchmark scenario: the paper's defaults cut to 1 h, turn moved to 0.5 h.
fn scenario() -> Scenario {
    let mut sc = Scenario { duration_s: 3600.0, ..Scenario::default() };
    sc.turns[0].start_s = 1800.0;
    sc
}

/// Drops every output but keeps `black_box` on it so the work is not optimised away.
#[derive(Debug, Default)]
struct NullSink {
    rows: u64,
}

impl NavSink for NullSink {
    fn nav(&mut self, out: &NavOutput) -> anyhow::Result<()> {
        black_box(out);
        self.rows += 1;
        Ok(())
    }
    fn estimates(&mut self, out: &EstimatesOutput) -> anyhow::Result<()> {
        black_box(out);
        self.rows += 1;
        Ok(())
    }
    fn event(&mut self, ev: &Event) -> anyhow::Result<()> {
        black_box(ev);
        self.rows += 1;
        Ok(())
    }
}

/// Rows of the recording in memory.
struct Rows {
    imu: Vec<ImuRow>,
    gnss: Vec<GnssRow>,
    log: Vec<LogRow>,
}

fn run_memory(cfg: &RunConfig, rows: &Rows) -> anyhow::Result<RunCounters> {
    let mut nav = Navigator::new(cfg.clone(), !rows.gnss.is_empty(), !rows.log.is_empty())?;
    let mut sink = NullSink::default();
    nav.run(&mut merge_rows(&rows.imu, Some(&rows.gnss), Some(&rows.log)), &mut sink)?;
    black_box(sink.rows);
    Ok(nav.counters())
}

/// Checks, before timing, that a variant integrates every sample (`n_imu` = rows) and runs the
/// filter exactly when it should; panics (ends the bench) otherwise.
fn check(name: &str, counters: &RunCounters, n_imu: u64, with_filter: bool) {
    // The first row starts the integrator (its t0); every later row is one step.
    assert_eq!(counters.imu_samples + 1, n_imu, "{name}: IMU samples integrated");
    assert_eq!(counters.filter_epochs > 0, with_filter, "{name}: filter epochs {}", counters.filter_epochs);
}

fn with_filter(cfg: &RunConfig, enabled: bool) -> RunConfig {
    let mut c = cfg.clone();
    c.filter.enabled = enabled;
    c
}

#[allow(clippy::expect_used)] // bench set-up: a failure here must end the bench loudly
fn bench(c: &mut Criterion) {
    let sc = scenario();
    let tmp = tempfile::tempdir().expect("temporary directory");
    let rec = tmp.path().join("rec");
    let out = tmp.path().join("out");
    let summary = simulate(&sc, &rec).expect("simulating the 1 h paper case");
    let n_imu = summary.imu_rows;
    let cfg = RunConfig::from_file(&rec.join("nav.toml")).expect("nav.toml written by simulate");

    // The same recording in memory (same seed, so the same rows).
    let mut vec = VecSink::default();
    sim::simulate(&sc, &mut vec).expect("simulating into memory");
    assert_eq!(vec.imu.len() as u64, n_imu, "in-memory and CSV recordings differ in length");
    let first = vec.truth.first().copied().expect("a truth row");
    let mem_cfg =
        RunConfig::from_toml_str(&nav_toml_text(&first, &sc), "in-memory nav.toml").expect("nav.toml text");
    let rows = Rows { imu: vec.imu, gnss: vec.gnss, log: vec.log };

    let mut g = c.benchmark_group("sinsctl_run_1h_100hz");
    // One iteration takes about a second: flat sampling, 10 samples.
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(8));
    g.throughput(Throughput::Elements(n_imu));

    for (name, enabled) in [("csv_filter", true), ("csv_free_inertial", false)] {
        let cfg = with_filter(&cfg, enabled);
        // A variant whose untimed run fails is reported and skipped, not timed.
        let s = match run(&rec, cfg.clone(), &out) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("SKIPPED {name}: sinsctl run failed: {e:#}");
                continue;
            }
        };
        check(name, &s.counters, n_imu, enabled);
        g.bench_function(name, |b| b.iter(|| black_box(run(black_box(&rec), cfg.clone(), &out).is_ok())));
    }
    for (name, enabled) in [("memory_filter", true), ("memory_free_inertial", false)] {
        let cfg = with_filter(&mem_cfg, enabled);
        let counters = run_memory(&cfg, &rows).expect("in-memory run");
        check(name, &counters, n_imu, enabled);
        g.bench_function(name, |b| b.iter(|| black_box(run_memory(&cfg, black_box(&rows)).is_ok())));
    }
    g.finish();
    drop_dir(tmp, &rec);
}

/// Removes the recording (tens of MB) explicitly so an error is reported.
fn drop_dir(tmp: tempfile::TempDir, rec: &Path) {
    if let Err(e) = tmp.close() {
        eprintln!("could not remove {}: {e}", rec.display());
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
