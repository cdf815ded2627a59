//! `nav.csv`'s `valid` column carries the validity bits of the published state
//! (docs/formats.md): 15 while navigating normally, 0 once an IMU gap longer than
//! `[imu] max_bridged_gap_s` has made the state untrustworthy (docs/faults-imu.md:
//! invalid for the rest of the run), and the rows keep coming.

use e2e_tests::Table;
use sim::Scenario;
use sinsctl_commands::{run::run_with_config_file, simulate::simulate};

#[test]
fn nav_csv_valid_column_drops_to_zero_after_an_imu_gap_too_long() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let rec = tmp.path().join("rec");
    simulate(&Scenario { duration_s: 240.0, ..Scenario::default() }, &rec).expect("simulate");
    // Cut 1 s of IMU rows (t in (120, 121]): 4× the default 0.25 s bridging limit.
    let imu = std::fs::read_to_string(rec.join("imu.csv")).expect("imu.csv");
    let kept: Vec<&str> = imu
        .lines()
        .filter(|l| {
            l.split(',').next().and_then(|t| t.parse::<f64>().ok()).is_none_or(|t| !(t > 120.0 && t <= 121.0))
        })
        .collect();
    assert_eq!(imu.lines().count() - kept.len(), 100, "100 rows of 100 Hz removed");
    std::fs::write(rec.join("imu.csv"), kept.join("\n") + "\n").expect("write");
    let out = tmp.path().join("out");
    run_with_config_file(&rec, None, &out).expect("run");
    let nav = Table::read(&out.join("nav.csv")).expect("nav.csv");
    let (t, valid) = (nav.column("t_s").expect("t_s"), nav.column("valid").expect("valid"));
    let before: Vec<f64> = t.iter().zip(&valid).filter(|(t, _)| **t <= 120.0).map(|(_, v)| *v).collect();
    let after: Vec<f64> = t.iter().zip(&valid).filter(|(t, _)| **t > 121.0).map(|(_, v)| *v).collect();
    assert!(before.len() >= 100 && before.iter().all(|v| *v == 15.0), "before the gap: {before:?}");
    assert!(after.len() >= 100 && after.iter().all(|v| *v == 0.0), "after the gap: {after:?}");
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events.csv");
    assert!(events.contains("imu_gap_too_long"), "{events}");
}
