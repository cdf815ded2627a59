//! The six daemons in lockstep produce byte-identical `nav.csv` and
//! `estimates.csv` to the in-process `sinsctl run` on the same recording and
//! config (docs/daemons.md, "Two timing modes, one result").
//!
//! Expected value: equality of the files, byte for byte. Why it holds: both paths
//! convert the rows to the same messages (`pipeline::convert`), run the same nodes
//! (`pipeline::{IntegratorNode, SupervisorNode, EstimatorNode}`) in the same order
//! (lockstep watermarks and epoch hand-shakes, docs/daemons.md), pass f64 values
//! through shared memory unchanged, and write with the same writer.
//!
//! Data: the paper's case (sensor errors, Markov current, GNSS for the first
//! 600 s, then the log) for 40 min with a 90° turn at 20 min — the turn detector,
//! the estimation window, the GNSS-to-log switch and the log updates all run.
//! The real `sinsd-*` binaries are spawned (each with its own iceoryx2 prefix).

use std::path::{Path, PathBuf};

use e2e_tests::daemon_binaries;
use sim::{Scenario, Turn};
use sinsctl_commands::simulate::simulate;
use sinsd::Timing;
use sinsd::system::launch::DaemonCommand;
use sinsd::system::replay::Speed;
use sinsd::system::{SystemRun, run_system, unique_prefix};

fn run_daemons(
    rec: &Path,
    nav_toml: &Path,
    out: &Path,
    timing: Timing,
    speed: Speed,
) -> sinsd::system::SystemRunSummary {
    let mut sink = sinsctl_commands::run::FileOutputs::create(out, true).expect("outputs");
    let run = SystemRun {
        recording: rec.to_path_buf(),
        nav_toml: nav_toml.to_path_buf(),
        work: out.join("daemons"),
        timing,
        speed,
        command: DaemonCommand::Binaries(daemon_binaries()),
        prefix: unique_prefix("e2e"),
    };
    let s = run_system(&run, &mut sink, |_| {}).expect("system run");
    sink.flush().expect("flush");
    assert_no_shared_memory_left(&run.prefix);
    s
}

fn assert_no_shared_memory_left(prefix: &str) {
    let left: Vec<String> = std::fs::read_dir("/dev/shm")
        .expect("/dev/shm")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.starts_with(prefix))
        .collect();
    assert!(left.is_empty(), "left in /dev/shm: {left:?}");
}

fn recording(tmp: &Path) -> (PathBuf, PathBuf) {
    let mut s = Scenario {
        duration_s: 2400.0,
        turns: vec![Turn { start_s: 1200.0, ..Turn::default() }],
        ..Scenario::default()
    };
    s.gnss.available_until_s = Some(600.0);
    let rec = tmp.join("rec");
    simulate(&s, &rec).expect("simulate");
    let nav_toml = nav_toml_at_10_hz(&rec, tmp);
    (rec, nav_toml)
}

/// The recording's nav.toml with outputs at 10 Hz (more rows compared than the
/// default), written into `dir`.
fn nav_toml_at_10_hz(rec: &Path, dir: &Path) -> PathBuf {
    let nav_toml = dir.join("nav.toml");
    let text = std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml")
        + "\n[output]\nnav_rate_hz = 10\nestimates_rate_hz = 1\n";
    std::fs::write(&nav_toml, text).expect("write nav.toml");
    nav_toml
}

#[test]
fn lockstep_daemons_write_the_same_bytes_as_sinsctl_run() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let (rec, nav_toml) = recording(tmp.path());
    let batch = tmp.path().join("batch");
    let summary =
        sinsctl_commands::run::run_with_config_file(&rec, Some(&nav_toml), &batch).expect("batch run");
    assert_eq!(summary.counters.turns, 1, "the scenario's turn is detected");
    assert!(summary.counters.gnss_fixes >= 600 && summary.counters.log_samples >= 2400);

    let sys = tmp.path().join("daemons");
    let s = run_daemons(&rec, &nav_toml, &sys, Timing::Lockstep, Speed::Max);
    assert_eq!(s.imu_samples, 240_001, "every IMU row replayed");
    assert_eq!(s.recorded.drops, 0, "lockstep loses nothing");
    assert_eq!(s.recorded.samples, 240_001, "every sample joined");
    assert_same_outputs(&batch, &sys);
}

/// `nav.csv` and `estimates.csv` of the two runs are equal byte for byte (else the
/// first differing line is shown).
fn assert_same_outputs(batch: &Path, sys: &Path) {
    for f in ["nav.csv", "estimates.csv"] {
        let a = std::fs::read(batch.join(f)).expect("batch file");
        let b = std::fs::read(sys.join(f)).expect("daemon file");
        assert!(a.len() > 10_000, "{f} has rows");
        if a != b {
            let la: Vec<&[u8]> = a.split(|c| *c == b'\n').collect();
            let lb: Vec<&[u8]> = b.split(|c| *c == b'\n').collect();
            let i = la.iter().zip(&lb).position(|(x, y)| x != y).unwrap_or(la.len().min(lb.len()));
            panic!(
                "{f} differs first at line {} (batch {} lines, daemons {} lines):\n batch:   {}\n daemons: {}",
                i + 1,
                la.len(),
                lb.len(),
                String::from_utf8_lossy(la.get(i).copied().unwrap_or_default()),
                String::from_utf8_lossy(lb.get(i).copied().unwrap_or_default())
            );
        }
    }
}

/// `[initial] align = "quay"` in the daemons (docs/alignment.md, "In the daemons"):
/// the integrator aligns on the moored ship's samples (nav.toml's heading 90° wrong), publishes them as
/// `Aligning`, and starts the navigation at the aligned sample; the estimator starts
/// its filter from the aligned attitude's σ. Expected: the same bytes as the
/// in-process `sinsctl run`, whose alignment prepass sees the same messages
/// (`pipeline::convert`), and the first row at the aligned time — 420 s after the
/// start (120 s coarse + 300 s minimum fine with the σ criteria met,
/// docs/alignment.md; the in-process test `alignment_run.rs` finds the same).
#[test]
fn lockstep_daemons_align_at_the_quay_like_sinsctl_run() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/moored.toml"))
            .expect("scenarios/moored.toml");
    let mut s = Scenario::from_toml_str(&text).expect("scenario");
    s.duration_s = 600.0;
    let rec = tmp.path().join("rec");
    simulate(&s, &rec).expect("simulate");
    let given = std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml");
    let wrong: Vec<String> = given
        .lines()
        .map(|l| match l.strip_prefix("heading_deg = ").and_then(|v| v.trim().parse::<f64>().ok()) {
            Some(k) => format!("heading_deg = {}", k + 90.0),
            None => l.to_owned(),
        })
        .collect();
    let text = crate::alignment_run::without_attitude_and_velocity(&wrong.join("\n"))
        .replace("[initial]\n", "[initial]\nalign = \"quay\"\n")
        + "\n[output]\nnav_rate_hz = 10\nestimates_rate_hz = 1\n";
    assert!(text.contains("align = \"quay\""), "nav.toml has an [initial] table");
    let nav_toml = tmp.path().join("nav.toml");
    std::fs::write(&nav_toml, text).expect("write nav.toml");
    let batch = tmp.path().join("batch");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&nav_toml), &batch).expect("batch run");
    let sys = tmp.path().join("daemons");
    let summary = run_daemons(&rec, &nav_toml, &sys, Timing::Lockstep, Speed::Max);
    assert_eq!(summary.imu_samples, 60_001, "every IMU row replayed");
    assert_eq!(summary.recorded.drops, 0, "lockstep loses nothing");
    assert_same_outputs(&batch, &sys);
    let nav = e2e_tests::Table::read(&sys.join("nav.csv")).expect("nav.csv");
    let t = nav.column("t_s").expect("t_s");
    let t0 = s.start_time_s;
    assert!((t[0] - t0 - 420.0).abs() < 1.0, "navigation starts {} s after the start", t[0] - t0);
}

/// Real time (safe overflow, the integrator never waits, corrections applied
/// when they arrive, measurements paired by arrival), the recording replayed at
/// 30×: the solution agrees with the batch run within the error that a few
/// milliseconds of correction delay and of measurement pairing can make.
///
/// Expected: the two runs are two realisations of the same filter whose
/// measurements are paired with IMU samples a few samples apart (by arrival, not
/// by time) and whose corrections land a few samples late; their difference must
/// be small against the filter's own 1σ. Tolerances: heading within 0.3 σ of the
/// heading (σ from 1° at start to 0.16°), pitch and roll within 0.5 σ of the level
/// (σ ≈ 0.035°), position within 2 m, velocity within 0.02 m/s.
#[test]
fn realtime_daemons_at_30x_match_the_batch_run_within_tolerance() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let mut s = Scenario {
        duration_s: 900.0,
        turns: vec![Turn { start_s: 300.0, ..Turn::default() }],
        ..Scenario::default()
    };
    s.gnss.available_until_s = Some(450.0);
    let rec = tmp.path().join("rec");
    simulate(&s, &rec).expect("simulate");
    let nav_toml = rec.join("nav.toml");
    let batch = tmp.path().join("batch");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&nav_toml), &batch).expect("batch run");
    let sys = tmp.path().join("rt");
    let summary = run_daemons(&rec, &nav_toml, &sys, Timing::Realtime, Speed::Times(30.0));
    assert!(summary.recorded.samples > 80_000, "{} samples joined", summary.recorded.samples);
    let a = e2e_tests::Table::read(&batch.join("nav.csv")).expect("batch nav");
    let b = e2e_tests::Table::read(&sys.join("nav.csv")).expect("daemon nav");
    let col = |t: &e2e_tests::Table, n: &str| t.columns.iter().position(|c| c == n).expect("column");
    let times: std::collections::HashMap<u64, usize> =
        a.rows.iter().enumerate().map(|(i, r)| ((r[0] * 1000.0).round() as u64, i)).collect();
    let mut compared = 0;
    let (mut dh, mut dl, mut dp, mut dv) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for r in &b.rows {
        let Some(&i) = times.get(&((r[0] * 1000.0).round() as u64)) else { continue };
        let q = &a.rows[i];
        compared += 1;
        let angle = |c: &str| ((r[col(&b, c)] - q[col(&a, c)] + 540.0).rem_euclid(360.0) - 180.0).abs();
        dh = dh.max(angle("heading_deg") / q[col(&a, "heading_sigma_deg")]);
        for c in ["pitch_deg", "roll_deg"] {
            dl = dl.max(angle(c) / q[col(&a, "level_sigma_deg")]);
        }
        let dlat = (r[col(&b, "lat_deg")] - q[col(&a, "lat_deg")]).to_radians() * 6.37e6;
        let dlon = (r[col(&b, "lon_deg")] - q[col(&a, "lon_deg")]).to_radians() * 6.37e6 * 0.5;
        dp = dp.max(dlat.hypot(dlon));
        for c in ["ve_mps", "vn_mps"] {
            dv = dv.max((r[col(&b, c)] - q[col(&a, c)]).abs());
        }
    }
    assert!(compared > 800, "{compared} rows at common times");
    assert!(dh < 0.3, "heading differs by up to {dh} σ");
    assert!(dl < 0.5, "pitch/roll differ by up to {dl} σ");
    assert!(dp < 2.0, "position differs by up to {dp} m");
    assert!(dv < 0.02, "velocity differs by up to {dv} m/s");
    eprintln!(
        "real time 30x vs batch over {compared} rows: heading {dh:.3} σ, level {dl:.3} σ, position {dp:.2e} m, velocity {dv:.2e} m/s"
    );
}

/// 10 min of the simulator's default scenario recorded in `dir/rec`, with the
/// text of its imu.csv (for the tests that edit rows).
fn ten_minutes_of_the_default_scenario(dir: &Path) -> (PathBuf, String) {
    let rec = dir.join("rec");
    simulate(&Scenario { duration_s: 600.0, ..Scenario::default() }, &rec).expect("simulate");
    let imu = std::fs::read_to_string(rec.join("imu.csv")).expect("imu.csv");
    (rec, imu)
}

/// The time column of a CSV row (`None` for the header).
fn row_time(line: &str) -> Option<f64> {
    line.split(',').next().and_then(|t| t.parse::<f64>().ok())
}

/// A `NaN` increment in `imu.csv` is an unusable sample (docs/formats.md,
/// docs/faults-imu.md): both paths hold the state over it, publish it invalid and
/// bridge the hole at the next sample, so the daemons still write the same bytes
/// as `sinsctl run` (sinsd-imu passes the sample on instead of dropping it, which
/// would make it a gap). The recording: 10 min of the paper's case with NaN rows
/// at 100.00 s (on the 10 Hz output grid) and 200.03 s.
#[test]
fn lockstep_daemons_handle_nan_imu_samples_like_sinsctl_run() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let (rec, imu) = ten_minutes_of_the_default_scenario(tmp.path());
    let mut replaced = 0;
    let lines: Vec<String> = imu
        .lines()
        .map(|l| {
            let t = row_time(l);
            match t {
                Some(t) if (t - 100.0).abs() < 1e-6 || (t - 200.03).abs() < 1e-6 => {
                    replaced += 1;
                    format!("{},NaN,NaN,NaN,NaN,NaN,NaN", l.split(',').next().unwrap_or_default())
                }
                _ => l.to_owned(),
            }
        })
        .collect();
    assert_eq!(replaced, 2);
    std::fs::write(rec.join("imu.csv"), lines.join("\n") + "\n").expect("write");
    let nav_toml = nav_toml_at_10_hz(&rec, tmp.path());
    let batch = tmp.path().join("batch");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&nav_toml), &batch).expect("batch run");
    let events = std::fs::read_to_string(batch.join("events.csv")).expect("events.csv");
    assert_eq!(events.matches(",imu_sample_unusable,").count(), 2, "{events}");
    let sys = tmp.path().join("daemons");
    let s = run_daemons(&rec, &nav_toml, &sys, Timing::Lockstep, Speed::Max);
    assert_eq!(s.imu_samples, 60_001, "every IMU row replayed, the NaN ones too");
    assert_same_outputs(&batch, &sys);
    // The NaN sample on the output grid is a row marked invalid (valid = 0).
    let nav = std::fs::read_to_string(batch.join("nav.csv")).expect("nav.csv");
    let row = nav.lines().find(|l| l.starts_with("100.0,")).expect("row at 100 s");
    assert!(row.ends_with(",0.0"), "{row}");
}

/// IMU gaps through the lockstep batches (issue 19: a gap may fall inside a
/// batch or across two) give the bytes of `sinsctl run`: a short gap bridged
/// (5 samples missing after 150.00 s) and a 3 s gap carried across (rows after
/// 300.00 s up to 303.00 s removed; docs/faults-imu.md, "Gap recovery"). The
/// expected values: equality with the in-process run, whose events.csv shows
/// both gaps handled (one `imu_gap_bridged`, one gap beyond the bridge).
#[test]
fn lockstep_daemons_handle_imu_gaps_like_sinsctl_run() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let (rec, imu) = ten_minutes_of_the_default_scenario(tmp.path());
    let mut removed = 0;
    let lines: Vec<&str> = imu
        .lines()
        .filter(|l| {
            let t = row_time(l);
            let cut = t.is_some_and(|t| {
                (t > 150.0 + 1e-6 && t < 150.05 + 1e-6) || (t > 300.0 + 1e-6 && t < 303.0 + 1e-6)
            });
            removed += usize::from(cut);
            !cut
        })
        .collect();
    assert_eq!(removed, 5 + 300, "5 samples and 3 s at 100 Hz");
    std::fs::write(rec.join("imu.csv"), lines.join("\n") + "\n").expect("write");
    let nav_toml = nav_toml_at_10_hz(&rec, tmp.path());
    let batch = tmp.path().join("batch");
    sinsctl_commands::run::run_with_config_file(&rec, Some(&nav_toml), &batch).expect("batch run");
    let events = std::fs::read_to_string(batch.join("events.csv")).expect("events.csv");
    assert_eq!(events.matches(",imu_gap_bridged,").count(), 1, "{events}");
    assert!(events.contains(",imu_gap_too_long,") || events.contains(",imu_gap_recovered,"), "{events}");
    let sys = tmp.path().join("daemons");
    let s = run_daemons(&rec, &nav_toml, &sys, Timing::Lockstep, Speed::Max);
    assert_eq!(s.imu_samples, 60_001 - 305, "every IMU row replayed");
    assert_same_outputs(&batch, &sys);
}
