//! Faulty inputs through `sinsctl run` (CSV path): a gap in the IMU data, a NaN,
//! a GNSS outlier. Recording: the paper's case (sim `Scenario::default()`)
//! shortened to 15 min, no turn, GNSS (σ 2 m, 1 Hz) throughout (the default
//! GNSS stops at 18 min).

use e2e_tests::{ErrorMaxima, Table, delete_lines, edit_line, nav_errors, replace_field};
use pipeline::config::RunConfig;
use pipeline::merge_rows;
use pipeline::{MemorySink, NavMode, NavOutput, Navigator};
use recording::{ImuRow, Recording};
use shared_types::earth::radii;
use sim::Scenario;
use sinsctl_commands::run::run;
use sinsctl_commands::simulate::simulate;
use std::path::{Path, PathBuf};

fn recording() -> (tempfile::TempDir, PathBuf) {
    let s = Scenario { duration_s: 900.0, turns: Vec::new(), ..Scenario::default() };
    let tmp = tempfile::tempdir().expect("tempdir");
    let rec = tmp.path().join("rec");
    simulate(&s, &rec).expect("simulate");
    (tmp, rec)
}

fn config(rec: &Path) -> RunConfig {
    RunConfig::from_file(&rec.join("nav.toml")).expect("nav.toml")
}

/// IMU row index → physical line of imu.csv (header on line 1).
fn imu_line(row: usize) -> usize {
    row + 2
}

#[test]
fn imu_gap_longer_than_the_bridge_limit_is_an_event_and_the_run_completes() {
    // An IMU fault is an event, never the end of a run (docs/faults-imu.md).
    let (tmp, rec) = recording();
    // Remove rows 10001..=10050 (t = 100.01 … 100.50 s): the next row, t = 100.51 s,
    // then closes an interval of 0.51 s, over the bridged limit of 0.25 s.
    delete_lines(&rec.join("imu.csv"), imu_line(10_001), 50).expect("delete");
    let out = tmp.path().join("out");
    let summary = run(&rec, config(&rec), &out).expect("a gap must not stop the run");
    assert_eq!(summary.counters.imu_samples, 90_000 - 50);
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events.csv");
    let gaps: Vec<&str> = events.lines().filter(|l| l.contains("imu_gap_too_long")).collect();
    assert_eq!(gaps.len(), 1, "{events}");
    assert!(gaps[0].starts_with("100.51") && gaps[0].contains("0.510 s"), "{}", gaps[0]);
    // Every row written (1 Hz, 0..=900 s) and finite.
    let nav = Table::read(&out.join("nav.csv")).expect("nav.csv");
    assert_eq!(nav.rows.len(), 901, "rows");
    assert!(nav.rows.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn nan_in_imu_csv_is_an_unusable_sample_that_never_reaches_the_state() {
    // docs/formats.md: a literal NaN increment marks a sample the IMU flagged bad;
    // it is not a format error, so the run goes on through it.
    let (tmp, rec) = recording();
    // Row 20000 (t = 200 s), column 2 = dtheta_y_rad.
    edit_line(&rec.join("imu.csv"), imu_line(20_000), |l| Some(replace_field(l, 2, "NaN"))).expect("edit");
    let out = tmp.path().join("out");
    run(&rec, config(&rec), &out).expect("a NaN sample must not stop the run");
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events.csv");
    let unusable: Vec<&str> = events.lines().filter(|l| l.contains(",imu_sample_unusable,")).collect();
    assert!(unusable.len() == 1 && unusable[0].starts_with("200,"), "{events}");
    let nav = Table::read(&out.join("nav.csv")).expect("nav.csv");
    assert_eq!(nav.rows.len(), 901, "every 1 Hz row written (0..=900 s)");
    let (t, valid) = (nav.column("t_s").expect("t_s"), nav.column("valid").expect("valid"));
    for (t, v) in t.iter().zip(&valid) {
        // The held state at the NaN sample is published invalid; the next sample
        // bridges the one-sample hole and the outputs are valid again.
        assert_eq!(*v, if *t == 200.0 { 0.0 } else { 15.0 }, "valid at {t} s");
    }
    for f in ["nav.csv", "estimates.csv"] {
        let t = Table::read(&out.join(f)).expect("output");
        // The status columns are NaN only in a free-inertial run; this one has a filter.
        assert!(t.rows.iter().flatten().all(|v| v.is_finite()), "{f} holds a non-finite value");
    }
}

#[test]
fn nan_handed_to_the_navigator_directly_is_a_fault_event_and_never_reaches_the_state() {
    // For callers that bypass the reader (daemons, replay tools): the integrator
    // node holds its state over a non-finite increment, reports it and goes on.
    let (_tmp, rec) = recording();
    let r = Recording::open(&rec).expect("recording");
    let mut imu: Vec<ImuRow> = r.imu().expect("imu").take(1001).collect::<Result<_, _>>().expect("rows");
    imu[1000].dv_mps[0] = f64::NAN;
    let mut nav = Navigator::new(config(&rec), false, false).expect("navigator");
    let mut sink = MemorySink::default();
    nav.run(&mut merge_rows(&imu, None, None), &mut sink).expect("a NaN must not stop the run");
    assert!(sink.events.iter().any(|e| e.kind == "imu_sample_unusable" && e.detail.contains("NonFinite")));
    let s = nav.integrator().expect("started").solution();
    assert!(s.lat.is_finite() && s.lon.is_finite() && s.h.is_finite() && s.v_n.iter().all(|v| v.is_finite()));
    assert!((s.t - 9.99).abs() < 1e-9, "the state stays at the last good sample");
    assert!(
        sink.nav.iter().all(|o: &NavOutput| o.row.lat_deg.is_finite())
            && sink.nav[0].mode == NavMode::FreeInertial
    );
}

#[test]
fn gnss_jump_of_100_m_is_gated_and_the_position_stays_good() {
    let (tmp, rec) = recording();
    // Line 602 is the fix at t = 600 s (1 Hz from 0). Move it 100 m north:
    // Δφ = 100 m / (R_M + h) (WGS-84 meridian radius, shared_types::earth::radii).
    let gnss = rec.join("gnss.csv");
    edit_line(&gnss, 602, |l| {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f[0], "600.0", "{l}");
        let lat: f64 = f[1].parse().expect("lat");
        let h: f64 = f[3].parse().expect("h");
        let dlat = (100.0 / (radii(lat.to_radians()).meridian + h)).to_degrees();
        Some(replace_field(l, 1, &(lat + dlat).to_string()))
    })
    .expect("edit");
    let out = tmp.path().join("out");
    let summary = run(&rec, config(&rec), &out).expect("the run completes despite the outlier");
    assert_eq!(summary.counters.imu_samples, 90_000);

    // The χ² gate (99.9 % of χ²(3), estimator defaults) rejects it: with σ 2 m the
    // NIS of a 100 m innovation is ~ (100/2)² = 2500 ≫ 16.3.
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events.csv");
    let rejected: Vec<&str> = events
        .lines()
        // The integrity monitor (docs/faults.md) rejects the jump before the filter's
        // gate sees it: either event is the rejection.
        .filter(|l| (l.contains("gate_rejected") && l.contains("gnss_position")) || l.contains(",gnss_jump,"))
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .is_some_and(|t| (600.0..600.011).contains(&t))
        })
        .collect();
    assert_eq!(rejected.len(), 1, "gate_rejected gnss_position at 600 s expected; events:\n{events}");

    // After the outlier the position error stays at the GNSS level (σ 2 m): < 10 m.
    let r = Recording::open(&rec).expect("recording");
    let truth: Vec<_> =
        r.truth().expect("truth").expect("truth.csv").collect::<Result<_, _>>().expect("rows");
    let nav: Vec<NavOutput> = recording::NavReader::open(out.join("nav.csv"))
        .expect("nav.csv")
        .map(|row| {
            let row = row.expect("nav row");
            NavOutput {
                row,
                mode: NavMode::Observation,
                turn: false,
                smoothed_heading_rate_dps: 0.0,
                heading_sigma_deg: 0.0,
                level_sigma_deg: 0.0,
                position_sigma_m: 0.0,
                rates_dps: [0.0; 3],
                valid_flags: 0,
            }
        })
        .filter(|o| o.row.t_s >= 600.0)
        .collect();
    let m = ErrorMaxima::of(&nav_errors(&nav, &truth).expect("errors"));
    println!("after the GNSS jump: {m}");
    assert!(m.horizontal_position_m < 10.0, "after the outlier: {m}");
}
