//! The `sinsctl` subcommands as the library functions the CLI calls
//! (`sinsctl_commands::{simulate, run, report}`): the happy path writes the
//! files of the public contract (docs/formats.md), and every bad input stops
//! the run with an error that names the file, line, column or key — keeping
//! what was computed before it (tools/sinsctl-commands/src/run.rs: "nothing
//! accepted is lost").
//!
//! Recording: the paper's case (sim `Scenario::default()`) shortened to 20 min,
//! with its 90° turn at 10 min; GNSS until 18 min (the default 0.3 h), log throughout.

use e2e_tests::{
    Streams, Table, edit_line, nav_output_values, replace_field, run_in_memory, simulate_in_memory,
};
use pipeline::NAV_EXTRA_COLUMNS;
use pipeline::config::RunConfig;
use sim::{Scenario, Turn};
use sinsctl_commands::run::{RunSummary, run_with_config_file};
use sinsctl_commands::{report::report, simulate::simulate};
use std::path::{Path, PathBuf};

/// The ten contract columns of `nav.csv`, copied from docs/formats.md
/// ("`truth.csv` and `nav.csv` — navigation state").
const NAV_CONTRACT: [&str; 10] = [
    "t_s",
    "lat_deg",
    "lon_deg",
    "h_m",
    "ve_mps",
    "vn_mps",
    "vu_mps",
    "heading_deg",
    "pitch_deg",
    "roll_deg",
];

/// The eight estimate columns of `estimates.csv` (docs/formats.md: the columns of
/// `truth_sensors.csv` after `t_s`, then the same names + `_sigma`).
const ESTIMATES: [&str; 8] = [
    "gyro_drift_x_dph",
    "gyro_drift_y_dph",
    "gyro_drift_z_dph",
    "accel_bias_x_mps2",
    "accel_bias_y_mps2",
    "accel_bias_z_mps2",
    "current_e_mps",
    "current_n_mps",
];

fn scenario() -> Scenario {
    Scenario {
        duration_s: 1200.0,
        turns: vec![Turn { start_s: 600.0, ..Turn::default() }],
        ..Scenario::default()
    }
}

/// A simulated recording in a fresh temporary directory: (guard, recording dir, output dir).
fn recording() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let rec = tmp.path().join("rec");
    simulate(&scenario(), &rec).expect("simulate");
    let out = tmp.path().join("out");
    (tmp, rec, out)
}

fn header(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("read");
    text.lines().next().expect("header line").split(',').map(str::to_owned).collect()
}

fn default_run(rec: &Path, out: &Path) -> anyhow::Result<RunSummary> {
    run_with_config_file(rec, None, out)
}

#[test]
fn simulate_run_report_writes_the_documented_files() {
    let (_tmp, rec, out) = recording();
    for f in ["imu.csv", "gnss.csv", "log.csv", "truth.csv", "truth_sensors.csv", "nav.toml"] {
        assert!(rec.join(f).is_file(), "simulate must write {f}");
    }
    let summary = default_run(&rec, &out).expect("run");

    // nav.csv: the ten contract columns first, in the documented order, then the extras.
    let nav_header = header(&out.join("nav.csv"));
    assert_eq!(nav_header[..10], NAV_CONTRACT.map(String::from), "nav.csv header");
    assert_eq!(nav_header[10..], NAV_EXTRA_COLUMNS.map(String::from), "nav.csv extra columns");
    // estimates.csv: t_s, the eight names, the eight σ names.
    let mut want: Vec<String> = vec!["t_s".into()];
    want.extend(ESTIMATES.iter().map(|s| (*s).to_owned()));
    want.extend(ESTIMATES.iter().map(|s| format!("{s}_sigma")));
    assert_eq!(header(&out.join("estimates.csv")), want, "estimates.csv header");
    // events.csv: the columns tools/report reads (t_s, kind, detail).
    assert_eq!(header(&out.join("events.csv")), ["t_s", "kind", "detail"]);

    // Every row handed over exactly once: the counters equal the rows in the files.
    let gnss_rows = Table::read(&rec.join("gnss.csv")).expect("gnss.csv").rows.len() as u64;
    let log_rows = Table::read(&rec.join("log.csv")).expect("log.csv").rows.len() as u64;
    let imu_rows = Table::read(&rec.join("imu.csv")).expect("imu.csv").rows.len() as u64;
    let c = summary.counters;
    assert_eq!((c.gnss_fixes, c.log_samples), (gnss_rows, log_rows));
    // The first IMU row only sets the start time (docs/formats.md, first-row rule).
    assert_eq!(c.imu_samples, imu_rows - 1);
    assert_eq!(imu_rows, 120_001, "20 min at 100 Hz plus the t0 row");

    // nav.csv at the default 1 Hz: 1201 rows from 0 to 1200 s.
    let nav = Table::read(&out.join("nav.csv")).expect("nav.csv");
    assert_eq!(nav.rows.len(), 1201);
}

#[test]
fn report_reads_the_outputs_of_a_run() {
    // `sinsctl report` on a run's own outputs: summary.json written and consistent
    // with nav.csv. events.csv legitimately holds several events at one instant
    // (at the start: `start` and `schedule_start` at t0), so the report must accept
    // equal times there.
    let (_tmp, rec, out) = recording();
    default_run(&rec, &out).expect("run");
    let rs = report(&out, &rec).expect("report");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("report/summary.json")).expect("summary.json"),
    )
    .expect("summary.json is JSON");
    assert_eq!(json["nav_rows"].as_u64(), Some(1201), "{json}");
    assert_eq!(rs.nav_rows, 1201);
    assert!(out.join("report/report.md").is_file());
}

#[test]
fn malformed_imu_row_names_file_line_column_and_keeps_the_rows_before_it() {
    let (_tmp, rec, out) = recording();
    // Line 5001 is IMU row 4999 (header on line 1, row 0 on line 2), t = 49.99 s;
    // column 5 is dv_y_mps (docs/formats.md column order, as the writer writes it).
    assert_eq!(header(&rec.join("imu.csv"))[5], "dv_y_mps");
    edit_line(&rec.join("imu.csv"), 5001, |l| Some(replace_field(l, 5, "1.2.3"))).expect("edit");
    let err = default_run(&rec, &out).expect_err("a bad number must stop the run");
    let msg = format!("{err:#}");
    assert!(msg.contains("imu.csv:5001") && msg.contains("dv_y_mps") && msg.contains("1.2.3"), "{msg}");

    // Nothing accepted is lost: nav.csv holds exactly what an in-memory run over the
    // 4999 good rows emits, bit for bit (the writer is round-trip exact).
    let s = scenario();
    let mut mem = simulate_in_memory(&s).expect("sim");
    mem.imu.truncate(4999);
    let cfg = RunConfig::from_file(&rec.join("nav.toml")).expect("nav.toml");
    let (_, expected) = run_in_memory(cfg, &mem, Streams::ALL).expect("run");
    let nav = Table::read(&out.join("nav.csv")).expect("nav.csv");
    assert_eq!(nav.rows.len(), expected.nav.len(), "rows before the bad line");
    assert_eq!(nav.rows.len(), 50, "1 Hz rows at 0..=49 s, before t = 49.99 s");
    for (got, want) in nav.rows.iter().zip(&expected.nav) {
        let want = nav_output_values(want);
        assert!(got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "{got:?} vs {want:?}");
    }
    let est = Table::read(&out.join("estimates.csv")).expect("estimates.csv");
    assert_eq!(est.rows.len(), expected.estimates.len());
}

#[test]
fn gnss_time_going_backwards_names_file_and_line() {
    let (_tmp, rec, out) = recording();
    // Line 101 is the fix at t = 99 s (1 Hz from 0); set it before its predecessor.
    let gnss = rec.join("gnss.csv");
    edit_line(&gnss, 101, |l| {
        assert!(l.starts_with("99"), "{l}");
        Some(replace_field(l, 0, "50.5"))
    })
    .expect("edit");
    let err = default_run(&rec, &out).expect_err("time going backwards must stop the run");
    let msg = format!("{err:#}");
    assert!(msg.contains("gnss.csv:101"), "{msg}");
    // And the navigation up to there is kept (98 s at 1 Hz: rows 0..=98).
    let nav = Table::read(&out.join("nav.csv")).expect("nav.csv");
    assert!(nav.rows.len() >= 98, "{} nav rows kept", nav.rows.len());
}

/// Run with `nav.toml` edited by `edit`; the error text.
fn config_error(edit: impl FnOnce(String) -> String) -> String {
    let (tmp, rec, out) = recording();
    let text = std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml");
    let path = tmp.path().join("bad-nav.toml");
    std::fs::write(&path, edit(text)).expect("write");
    let err = run_with_config_file(&rec, Some(&path), &out).expect_err("bad nav.toml");
    let msg = format!("{err:#}");
    assert!(msg.contains("bad-nav.toml"), "the error names the file: {msg}");
    msg
}

#[test]
fn nav_toml_unknown_key_is_named() {
    let msg = config_error(|t| format!("{t}\n[filter]\nmax_predict_interval = 1.0\n"));
    assert!(msg.contains("max_predict_interval"), "{msg}");
}

#[test]
fn nav_toml_missing_initial_key_is_named() {
    let msg =
        config_error(|t| t.lines().filter(|l| !l.starts_with("heading_deg")).collect::<Vec<_>>().join("\n"));
    assert!(msg.contains("heading_deg"), "{msg}");
}

#[test]
fn nav_toml_negative_estimator_sigma_is_named() {
    let msg = config_error(|t| format!("{t}\n[estimator]\ngnss_position_sigma_horizontal_m = -2.0\n"));
    assert!(msg.contains("gnss_position_sigma_horizontal_m") && msg.contains("-2"), "{msg}");
}

#[test]
fn free_inertial_csv_run_leaves_the_filter_sigmas_empty_and_reports() {
    // `[filter] enabled = false`: no filter, so no σ exists. The writer refuses NaN
    // (docs/formats.md), so those fields must be empty — and the report must still
    // read the run. Mode column: 0 = free inertial (docs/formats.md).
    let (_tmp, rec, out) = recording();
    let text =
        std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml") + "\n[filter]\nenabled = false\n";
    let cfg = RunConfig::from_toml_str(&text, "nav.toml").expect("config");
    let summary = sinsctl_commands::run::run(&rec, cfg, &out).expect("free-inertial run");
    assert_eq!(summary.counters.filter_epochs, 0);
    assert!(!out.join("estimates.csv").exists(), "no filter, no estimates.csv");
    let body = std::fs::read_to_string(out.join("nav.csv")).expect("nav.csv");
    let second = body.lines().nth(1).expect("first data row");
    let fields: Vec<&str> = second.split(',').collect();
    assert_eq!(fields.len(), 10 + NAV_EXTRA_COLUMNS.len());
    assert_eq!(fields[10], "0.0", "mode column of a free-inertial run");
    assert!(fields[13..16].iter().all(|f| f.is_empty()), "σ fields must be empty: {second}");
    assert!(fields[16..].iter().all(|f| f.parse::<f64>().is_ok()), "attitude rates are numbers: {second}");
    let rs = report(&out, &rec).expect("report of a free-inertial run");
    assert_eq!(rs.nav_rows, 1201);
}

#[test]
fn binary_recording_gives_the_same_run_as_csv() {
    // `sinsctl convert --to binary` then `sinsctl run` on the `.sinsrec` streams:
    // the rows are bit-exact (docs/formats.md), so nav.csv must be byte-identical.
    let (tmp, rec, out) = recording();
    let bin = tmp.path().join("bin");
    let info = recording::binary::CreationInfo::now("e2e test");
    recording::binary::csv_to_binary(&rec, &bin, &info).expect("convert");
    std::fs::copy(rec.join("nav.toml"), bin.join("nav.toml")).expect("nav.toml");
    assert!(bin.join("imu.sinsrec").is_file() && !bin.join("imu.csv").exists());
    let out_bin = tmp.path().join("out-bin");
    let a = default_run(&rec, &out).expect("csv run");
    let b = default_run(&bin, &out_bin).expect("binary run");
    assert_eq!(a.counters.imu_samples, b.counters.imu_samples);
    for f in ["nav.csv", "estimates.csv", "events.csv"] {
        let x = std::fs::read(out.join(f)).expect("csv output");
        let y = std::fs::read(out_bin.join(f)).expect("binary output");
        assert!(x == y, "{f} differs between the CSV and the binary run");
    }
}
