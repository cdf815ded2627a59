//! The filter's cadence (`pipeline::IntegratorNode::next_epoch`,
//! `pipeline::EstimatorNode::on_epoch`): every IMU sample at which
//! measurements are due gives exactly ONE filter epoch (one predict, the updates
//! of the mode, one feedback); the height reference (method.md eq. 4) is applied
//! once per autonomous epoch, never in observation mode next to the GNSS height;
//! and a gap in the measurements still propagates the covariance every
//! `[filter] max_predict_interval_s`. Expected counts follow from the scenario's
//! 1 Hz GNSS (until 0.3 h) and log rows — counted here from the records.

use e2e_tests::{Streams, run_config, run_in_memory, simulate_in_memory};
use pipeline::kind_index;
use sim::Scenario;

fn scenario() -> Scenario {
    Scenario { duration_s: 1800.0, turns: vec![], ..Scenario::default() }
}

#[test]
fn one_epoch_per_measurement_instant_and_one_height_update_per_autonomous_epoch() {
    let s = scenario();
    let rec = simulate_in_memory(&s).expect("simulate");
    let cfg = run_config(&rec, &s, "").expect("config");
    let (nav, _out) = run_in_memory(cfg, &rec, Streams::ALL).expect("run");
    let c = nav.counters();
    // GNSS and log share the 1 Hz grid: the instants are the union of their times.
    let mut instants: Vec<i64> = rec.gnss.iter().map(|g| (g.t_s * 1e3).round() as i64).collect();
    instants.extend(rec.log.iter().map(|l| (l.t_s * 1e3).round() as i64));
    instants.sort_unstable();
    instants.dedup();
    assert_eq!(c.filter_epochs, instants.len() as u64, "one epoch per measurement instant");
    // Observation mode until 1080 s (GNSS rows 0..=1079 s), autonomous after: the
    // height update runs at the log epochs of the autonomous phase only.
    let autonomous_logs = rec.log.iter().filter(|l| l.t_s >= 1080.0).count() as u64;
    let height = c.nis[kind_index(estimator::MeasurementKind::Height)].count;
    assert_eq!(height, autonomous_logs, "one height update per autonomous log epoch");
}

#[test]
fn a_measurement_gap_still_propagates_the_filter_once_per_interval() {
    // Log only from 600 s on: 0–600 s has no measurement at all (GNSS off).
    let mut s = scenario();
    s.gnss.enabled = false;
    let mut rec = simulate_in_memory(&s).expect("simulate");
    rec.log.retain(|l| l.t_s >= 600.0);
    let cfg = run_config(&rec, &s, "").expect("config");
    let (nav, _out) = run_in_memory(cfg, &rec, Streams::ALL).expect("run");
    let c = nav.counters();
    // 0 < t < 600: an epoch each time more than 1 s (+ half a step) has passed,
    // i.e. every 1.01 s at 100 Hz: floor(599.99 / 1.01) = 594 gap epochs; then one
    // per log row.
    let gap_epochs = (599.99_f64 / 1.01).floor() as u64;
    assert_eq!(c.filter_epochs, gap_epochs + rec.log.len() as u64);
}
