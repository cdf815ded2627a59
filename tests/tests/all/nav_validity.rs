//! `nav.csv`'s `valid` column carries the validity bits of the published state
//! (docs/formats.md): 15 while navigating normally; after an IMU gap longer than
//! `[imu] max_bridged_gap_s` the state is carried across it and published
//! degraded (bit 16, velocity and position bits set, the attitude bits cleared
//! until their σ is under the valid thresholds; docs/faults-imu.md, "Gap
//! recovery"), and the rows keep coming.

use e2e_tests::Table;
use sim::Scenario;
use sinsctl_commands::{run::run_with_config_file, simulate::simulate};

#[test]
fn nav_csv_valid_column_shows_degraded_after_an_imu_gap_too_long() {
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
    // Degraded (16) with velocity and position (4 + 8): 28 while neither
    // attitude σ is under its threshold, 29/30 with one of them.
    assert!(
        after.len() >= 100 && after.iter().all(|v| (*v as u32) & 16 != 0 && (*v as u32) & 12 == 12),
        "after the gap: {after:?}"
    );
    let events = std::fs::read_to_string(out.join("events.csv")).expect("events.csv");
    assert!(events.contains("imu_gap_too_long"), "{events}");
}
