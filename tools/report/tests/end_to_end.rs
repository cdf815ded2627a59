//! End to end: synthetic run and truth directories with errors chosen by hand,
//! `run_report`, then summary.json checked against the numbers those choices
//! imply (computed here, independently of the library's code paths).

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use std::fmt::Write as _;
use std::path::Path;

use report::{ReportError, ReportOptions, ReportSummary, SigmaReference, UserWindow, run_report};
use shared_types::earth::radii;

const SENSORS: [&str; 8] = [
    "gyro_drift_x_dph",
    "gyro_drift_y_dph",
    "gyro_drift_z_dph",
    "accel_bias_x_mps2",
    "accel_bias_y_mps2",
    "accel_bias_z_mps2",
    "current_e_mps",
    "current_n_mps",
];

/// Truth latitude [deg]: linear in time, so linear interpolation is exact.
fn truth_lat(t: f64) -> f64 {
    59.9 + 1e-6 * t
}
/// Truth heading [deg], unwrapped: crosses north at t = 50 s.
fn truth_heading(t: f64) -> f64 {
    350.0 + 0.2 * t
}
/// Heading error put into the run [deg]: +3 arcmin before 100 s, −6 after.
fn heading_err_deg(t: f64) -> f64 {
    if t < 100.0 { 3.0 / 60.0 } else { -6.0 / 60.0 }
}
/// Truth sensor value of state k at time t.
fn truth_sensor(k: usize, t: f64) -> f64 {
    match k {
        0 => 0.02,
        1 => 0.01 + 1e-4 * t,
        3 => -0.001,
        6 => 0.2,
        _ => 0.0,
    }
}
/// Estimation error put into the run for state k.
fn sensor_err(k: usize) -> f64 {
    match k {
        0 => 0.002,
        3 => -5e-4,
        6 => 0.05,
        _ => 0.0,
    }
}
/// The σ of the drift x estimate on estimate row i of 20: 0.004 falling to 0.001.
fn sigma_x(i: usize) -> f64 {
    0.004 / (1.0 + 3.0 * i as f64 / 19.0)
}

const NAV_T: std::ops::RangeInclusive<u32> = 1..=199;

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// truth.csv at 0.5 Hz over 0–200 s, truth_sensors.csv at 1 Hz.
fn write_truth(dir: &Path) {
    let mut s = String::from(
        "# synthetic truth\nt_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps,heading_deg,pitch_deg,roll_deg\n",
    );
    for i in 0..=100 {
        let t = f64::from(i) * 2.0;
        let hdg = truth_heading(t).rem_euclid(360.0);
        writeln!(s, "{t},{},30.3,0,5,0,0,{hdg},1,{}", truth_lat(t), 0.01 * t).unwrap();
    }
    write(dir, "truth.csv", &s);
    let mut s = format!("t_s,{}\n", SENSORS.join(","));
    for i in 0..=200 {
        let t = f64::from(i);
        let row: Vec<String> = (0..8).map(|k| truth_sensor(k, t).to_string()).collect();
        writeln!(s, "{t},{}", row.join(",")).unwrap();
    }
    write(dir, "truth_sensors.csv", &s);
}

/// nav.csv at 1 Hz over 1–199 s with extra columns in a shuffled order,
/// estimates.csv every 10 s, events.csv.
fn write_run(dir: &Path) {
    let mut s = String::from(
        "t_s,mode,heading_deg,lat_deg,lon_deg,h_m,ve_mps,vn_mps,vu_mps,pitch_deg,roll_deg,turn,heading_sigma_deg\n",
    );
    for i in NAV_T {
        let t = f64::from(i);
        let mode = if t < 60.0 { 1 } else { 2 };
        let turn = u8::from((120.0..=150.0).contains(&t));
        let hdg = (truth_heading(t) + heading_err_deg(t)).rem_euclid(360.0);
        let lat = truth_lat(t) + 1e-5;
        writeln!(s, "{t},{mode},{hdg},{lat},30.3,0,5.1,0,0,{},{},{turn},0.1", 1.0 + 0.01, 0.01 * t).unwrap();
    }
    write(dir, "nav.csv", &s);
    let mut s = String::from("t_s");
    for c in SENSORS {
        write!(s, ",{c}").unwrap();
    }
    s.push_str(",gyro_drift_x_dph_sigma,accel_bias_x_mps2_sigma\n");
    for i in 0..20 {
        let t = 5.0 + 10.0 * i as f64;
        write!(s, "{t}").unwrap();
        for k in 0..8 {
            write!(s, ",{}", truth_sensor(k, t) + sensor_err(k)).unwrap();
        }
        writeln!(s, ",{},0.0003", sigma_x(i)).unwrap();
    }
    write(dir, "estimates.csv", &s);
    write(dir, "events.csv", "t_s,kind,detail\n60,mode,1 to 2\n120,turn_start,90 deg\n150,turn_end,\n");
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs expected {b} (tol {tol})");
}

#[test]
fn report_numbers_match_the_errors_put_in() {
    let run = tempfile::tempdir().unwrap();
    let truth = tempfile::tempdir().unwrap();
    write_truth(truth.path());
    write_run(run.path());
    let opts = ReportOptions {
        windows: vec![UserWindow { name: "late".into(), t0_s: 150.0, t1_s: 199.0 }],
        ..ReportOptions::default()
    };
    let s = run_report(run.path(), truth.path(), &opts).unwrap();

    // summary.json on disk is the returned summary.
    let json = std::fs::read_to_string(run.path().join("report/summary.json")).unwrap();
    let back: ReportSummary = serde_json::from_str(&json).unwrap();
    assert_eq!(back, s);
    assert_eq!((s.nav_rows, s.estimate_rows), (199, 20));
    assert_eq!(s.turns_s, vec![[120.0, 150.0]]);

    // Heading: 99 rows at +3', 100 rows at −6' (rows 1–99 s and 100–199 s).
    let whole = s.window("whole").unwrap();
    let h = whole.get("heading_error_arcmin").unwrap();
    let n = 199.0_f64;
    close(h.rms, ((99.0 * 9.0 + 100.0 * 36.0) / n).sqrt(), 1e-6, "heading RMS");
    close(h.mean, (99.0 * 3.0 - 100.0 * 6.0) / n, 1e-6, "heading mean");
    close(h.max_abs, 6.0, 1e-6, "heading max");
    close(h.final_value, -6.0, 1e-6, "heading final");
    // φ_U is the heading error for small errors (to 1e-4 arcmin at 6').
    close(whole.get("phi_u_arcmin").unwrap().rms, h.rms, 1e-3, "φ_U RMS");
    // Pitch +0.01° = 0.6', roll 0.
    close(whole.get("pitch_error_arcmin").unwrap().mean, 0.6, 1e-6, "pitch");
    close(whole.get("roll_error_arcmin").unwrap().max_abs, 0.0, 1e-6, "roll");
    // North error: 1e-5° of latitude times R_M at each true latitude (earth::radii).
    let north: Vec<f64> =
        NAV_T.map(|i| 1e-5f64.to_radians() * radii(truth_lat(f64::from(i)).to_radians()).meridian).collect();
    let mean_north = north.iter().sum::<f64>() / n;
    let q = whole.get("north_error_m").unwrap();
    close(q.mean, mean_north, 1e-6, "north mean");
    // Independent check of the radius: the textbook series for the length of one
    // degree of latitude, 111132.954 − 559.822 cos2φ + 1.175 cos4φ m (WGS-84).
    let phi = 59.9f64.to_radians();
    let deg_len = 111_132.954 - 559.822 * (2.0 * phi).cos() + 1.175 * (4.0 * phi).cos();
    close(mean_north, 1e-5 * deg_len, 2e-5, "1e-5 deg of latitude at 59.9 deg");
    close(whole.get("east_error_m").unwrap().max_abs, 0.0, 1e-9, "east");
    close(whole.get("ve_error_mps").unwrap().mean, 0.1, 1e-9, "v_E");

    // User window 150–199 s: heading error −6' throughout.
    let late = s.window("late").unwrap();
    let h = late.get("heading_error_arcmin").unwrap();
    assert_eq!(h.n, 50);
    close(h.rms, 6.0, 1e-6, "late RMS");
    close(h.mean, -6.0, 1e-6, "late mean");

    // Mode segments: mode 1 on 1–59 s (+3'), mode 2 on 60–199 s.
    let modes: Vec<_> = s.windows.iter().filter(|w| w.window.mode.is_some()).collect();
    assert_eq!(modes.len(), 2);
    assert_eq!((modes[0].window.t0_s, modes[0].window.t1_s, modes[0].window.mode), (1.0, 59.0, Some(1)));
    assert_eq!((modes[1].window.t0_s, modes[1].window.t1_s, modes[1].window.mode), (60.0, 199.0, Some(2)));
    close(modes[0].get("heading_error_arcmin").unwrap().rms, 3.0, 1e-6, "mode 1 RMS");
    let m2 = modes[1].get("heading_error_arcmin").unwrap();
    close(m2.mean, (40.0 * 3.0 - 100.0 * 6.0) / 140.0, 1e-6, "mode 2 mean");

    // Sensor errors, estimate − truth.
    close(whole.get("gyro_drift_x_error_dph").unwrap().mean, 0.002, 1e-12, "drift x");
    close(whole.get("gyro_drift_y_error_dph").unwrap().max_abs, 0.0, 1e-12, "drift y");
    close(whole.get("accel_bias_x_error_mps2").unwrap().rms, 5e-4, 1e-12, "bias x");
    close(whole.get("current_e_error_mps").unwrap().final_value, 0.05, 1e-12, "current E");
    // Relative σ against σ(t₀): 0.004 → 0.001 is 0.25; constant bias σ stays 1.
    close(whole.get("gyro_drift_x_rel_sigma").unwrap().final_value, 0.25, 1e-12, "rel σ x");
    close(whole.get("accel_bias_x_rel_sigma").unwrap().max_abs, 1.0, 1e-12, "rel σ bias x");
    assert!(whole.get("gyro_drift_y_rel_sigma").is_none(), "no σ column, no curve");

    // The report and the plots exist; PNGs have the magic bytes and real content.
    let md = std::fs::read_to_string(run.path().join("report/report.md")).unwrap();
    assert!(md.contains("heading_error_arcmin") && md.contains("## Window `late`"));
    assert!(s.plots.len() >= 5, "{:?}", s.plots);
    for name in [
        "attitude_errors.png",
        "drift_errors.png",
        "accel_bias_errors.png",
        "relative_sigma.png",
        "position_errors.png",
    ] {
        assert!(s.plots.iter().any(|p| p == name), "{name} missing from {:?}", s.plots);
        let bytes = std::fs::read(run.path().join("report").join(name)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        assert!(bytes.len() > 10_000, "{name}: only {} bytes", bytes.len());
    }
    if let Ok(keep) = std::env::var("REPORT_KEEP_PNG") {
        // For looking at the plots by eye: REPORT_KEEP_PNG=/some/dir cargo test -p report.
        for p in s.plots.iter().chain([&"report.md".to_owned(), &"summary.json".to_owned()]) {
            std::fs::copy(run.path().join("report").join(p), Path::new(&keep).join(p)).unwrap();
        }
    }
}

#[test]
fn a_fixed_sigma_reference_divides_by_the_paper_p0() {
    let run = tempfile::tempdir().unwrap();
    let truth = tempfile::tempdir().unwrap();
    write_truth(truth.path());
    write_run(run.path());
    let opts =
        ReportOptions { sigma_reference: SigmaReference::PAPER, plots: false, ..ReportOptions::default() };
    let s = run_report(run.path(), truth.path(), &opts).unwrap();
    let whole = s.window("whole").unwrap();
    // σ 0.004 → 0.001 deg/h against P₀ σ 0.003 deg/h; bias σ 0.0003 against 0.0003.
    close(whole.get("gyro_drift_x_rel_sigma").unwrap().max_abs, 0.004 / 0.003, 1e-12, "first");
    close(whole.get("gyro_drift_x_rel_sigma").unwrap().final_value, 0.001 / 0.003, 1e-12, "final");
    close(whole.get("accel_bias_x_rel_sigma").unwrap().mean, 1.0, 1e-12, "bias");
    assert!(s.plots.is_empty());
}

#[test]
fn a_free_inertial_run_without_estimates_still_reports() {
    let run = tempfile::tempdir().unwrap();
    let truth = tempfile::tempdir().unwrap();
    write_truth(truth.path());
    write_run(run.path());
    std::fs::remove_file(run.path().join("estimates.csv")).unwrap();
    std::fs::remove_file(run.path().join("events.csv")).unwrap();
    let s = run_report(run.path(), truth.path(), &ReportOptions { plots: false, ..ReportOptions::default() })
        .unwrap();
    assert_eq!(s.estimate_rows, 0);
    assert!(s.estimates_file.is_none());
    assert!(s.window("whole").unwrap().get("gyro_drift_x_error_dph").is_none());
    assert!(s.window("whole").unwrap().get("heading_error_arcmin").is_some());
}

fn report_error(edit: impl FnOnce(&Path, &Path)) -> ReportError {
    let run = tempfile::tempdir().unwrap();
    let truth = tempfile::tempdir().unwrap();
    write_truth(truth.path());
    write_run(run.path());
    edit(run.path(), truth.path());
    run_report(run.path(), truth.path(), &ReportOptions { plots: false, ..ReportOptions::default() })
        .unwrap_err()
}

#[test]
fn a_missing_column_names_file_and_column() {
    let e = report_error(|run, _| {
        let text = std::fs::read_to_string(run.join("nav.csv")).unwrap().replace("pitch_deg", "pitch");
        write(run, "nav.csv", &text);
    });
    let msg = e.to_string();
    assert!(matches!(e, ReportError::Recording(ref r) if r.column() == Some("pitch_deg")), "{msg}");
    assert!(msg.contains("nav.csv:1") && msg.contains("column pitch_deg"), "{msg}");
}

fn report_ok(edit: impl FnOnce(&Path, &Path)) -> ReportSummary {
    let run = tempfile::tempdir().unwrap();
    let truth = tempfile::tempdir().unwrap();
    write_truth(truth.path());
    write_run(run.path());
    edit(run.path(), truth.path());
    run_report(run.path(), truth.path(), &ReportOptions { plots: false, ..ReportOptions::default() }).unwrap()
}

#[test]
fn a_nav_time_outside_the_truth_span_is_a_note_and_left_out() {
    // A truth that starts late (issue 18: truth_sensors.csv from 1 s): the nav rows
    // before it have no error. Expected: the 199 rows of 1–199 s plus one at
    // 200.5 s, outside [0, 200]: 199 errors, one note naming the count.
    let s = report_ok(|run, _| {
        let mut text = std::fs::read_to_string(run.join("nav.csv")).unwrap();
        text.push_str("200.5,2,10,59.9,30.3,0,5.1,0,0,1.01,2,0,0.1\n");
        write(run, "nav.csv", &text);
    });
    assert_eq!(s.nav_rows, 200);
    assert_eq!(s.window("whole").unwrap().get("heading_error_arcmin").unwrap().n, 199);
    assert!(s.notes.iter().any(|n| n.contains("1 of 200 nav rows lie outside")), "{:?}", s.notes);
}

#[test]
fn an_estimate_outside_the_sensor_truth_is_a_note_and_no_overlap_an_error() {
    let s = report_ok(|_, truth| {
        let text = std::fs::read_to_string(truth.join("truth_sensors.csv")).unwrap();
        // Keep rows up to 100 s only: the estimates at 105..195 s (10 of 20) are outside.
        let kept: Vec<&str> = text.lines().take(102).collect();
        write(truth, "truth_sensors.csv", &(kept.join("\n") + "\n"));
    });
    assert_eq!(s.window("whole").unwrap().get("gyro_drift_x_error_dph").unwrap().n, 10);
    assert!(s.notes.iter().any(|n| n.contains("10 rows of") && n.contains("estimates.csv")), "{:?}", s.notes);
    // No nav row inside the truth at all: an error naming nav.csv's first row.
    let e = report_error(|_, truth| {
        let text = std::fs::read_to_string(truth.join("truth.csv")).unwrap();
        let shifted: String = text
            .lines()
            .map(|l| match l.split_once(',') {
                Some((t, rest)) if t.parse::<f64>().is_ok() => {
                    format!("{},{rest}\n", t.parse::<f64>().unwrap() + 1000.0)
                }
                _ => format!("{l}\n"),
            })
            .collect();
        write(truth, "truth.csv", &shifted);
    });
    assert!(matches!(e, ReportError::OutsideTruthSpan { line: 2, .. }), "{e}");
}

#[test]
fn without_truth_the_report_shows_the_solution_modes_gnss_differences_and_rejections() {
    // Expected values from the synthetic run: final heading (350 + 0.2·199 − 0.1)
    // mod 360 = 29.7°; modes 1 then 2 from 60 s; a GNSS file 10 m north of the
    // nav latitude (1e-5° = 1.11 m in nav.csv, so the fixes are put at nav + 10 m)
    // gives GNSS − INS north 10 m (± the latitude's metres per degree).
    let run = tempfile::tempdir().unwrap();
    let rec = tempfile::tempdir().unwrap();
    write_run(run.path());
    let mut ev = std::fs::read_to_string(run.path().join("events.csv")).unwrap();
    ev.push_str("170,gate_rejected,gnss_position nis=40.2 threshold=16.3\n");
    write(run.path(), "events.csv", &ev);
    let m_per_deg = radii(59.9_f64.to_radians()).meridian * std::f64::consts::PI / 180.0;
    let mut g = String::from("t_s,lat_deg,lon_deg,h_m,ve_mps,vn_mps,sigma_pos_m\n");
    for i in 1..=50 {
        let t = f64::from(i);
        writeln!(g, "{t},{},30.3,0,5.1,0,2", truth_lat(t) + 1e-5 + 10.0 / m_per_deg).unwrap();
    }
    write(rec.path(), "gnss.csv", &g);
    let s = report::run_report_without_truth(run.path(), Some(rec.path()), true).unwrap();
    close(s.final_attitude_deg[0], (350.0 + 0.2 * 199.0 - 0.1_f64) % 360.0, 1e-9, "final heading");
    assert_eq!(s.modes.len(), 2, "{:?}", s.modes);
    assert!(s.modes[0].0.contains("GNSS") && s.modes[1].0.contains("log"), "{:?}", s.modes);
    let north = &s.quantities["gnss_minus_ins_north_m"];
    assert_eq!(north.n, 50);
    close(north.mean, 10.0, 1e-3, "GNSS − INS north");
    // NIS of a 10 m horizontal offset with σ 2 m: 100/4 = 25.
    close(s.quantities["gnss_position_nis_2dof"].mean, 25.0, 0.01, "NIS");
    assert_eq!(s.event_counts["gate_rejected"], 1);
    assert!(
        s.plots.contains(&"attitude.png".to_owned()) && s.plots.contains(&"gnss_minus_ins.png".to_owned())
    );
    let md = std::fs::read_to_string(run.path().join("report/report.md")).unwrap();
    assert!(md.contains("gnss_position nis=40.2"), "the rejection is listed");
    // Without a recording: a note, no failure.
    let s = report::run_report_without_truth(run.path(), None, false).unwrap();
    assert!(s.notes.iter().any(|n| n.contains("no GNSS − INS comparison")), "{:?}", s.notes);
}

#[test]
fn a_bad_number_names_file_line_and_column() {
    let e = report_error(|_, truth| {
        let text = std::fs::read_to_string(truth.join("truth.csv")).unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        lines[4] = lines[4].replacen(",5,", ",five,", 1);
        write(truth, "truth.csv", &(lines.join("\n") + "\n"));
    });
    let msg = e.to_string();
    assert!(msg.contains("truth.csv:5: column ve_mps") && msg.contains("five"), "{msg}");
}

#[test]
fn missing_truth_sensors_and_bad_windows_are_errors() {
    let e = report_error(|_, truth| std::fs::remove_file(truth.join("truth_sensors.csv")).unwrap());
    assert!(e.to_string().contains("truth_sensors.csv"), "{e}");
    let run = tempfile::tempdir().unwrap();
    let opts = ReportOptions {
        windows: vec![UserWindow { name: "w".into(), t0_s: 5.0, t1_s: 1.0 }],
        ..ReportOptions::default()
    };
    let e = run_report(run.path(), run.path(), &opts).unwrap_err();
    assert!(matches!(e, ReportError::BadWindow { .. }), "{e}");
}

#[test]
fn without_a_turn_column_turns_come_from_events() {
    let run = tempfile::tempdir().unwrap();
    let truth = tempfile::tempdir().unwrap();
    write_truth(truth.path());
    write_run(run.path());
    // Rename the turn column: it becomes an unknown extra column, which is tolerated.
    let text =
        std::fs::read_to_string(run.path().join("nav.csv")).unwrap().replacen(",turn,", ",turn_flag,", 1);
    write(run.path(), "nav.csv", &text);
    let s = run_report(run.path(), truth.path(), &ReportOptions { plots: false, ..ReportOptions::default() })
        .unwrap();
    // events.csv: turn_start at 120 s, turn_end at 150 s.
    assert_eq!(s.turns_s, vec![[120.0, 150.0]]);
}
