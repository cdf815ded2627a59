//! Long runs stream: a 72 h scenario goes through a sink that keeps nothing.
//! (Coarse IMU rate to keep the test short; the full 100 Hz run is
//! `cargo run --release -p sim --example long_run`.)

use sim::{CountingSink, Scenario, Turn, simulate};

#[test]
fn seventy_two_hours_stream_through_a_counting_sink() {
    let mut s = Scenario { duration_s: 72.0 * 3600.0, imu_rate_hz: 2.0, ..Scenario::default() };
    s.turns =
        (0..6).map(|i| Turn { start_s: 3600.0 + 12.0 * 3600.0 * f64::from(i), ..Turn::default() }).collect();
    let mut sink = CountingSink::default();
    let sum = simulate(&s, &mut sink).expect("72 h run");
    let periods = 72 * 3600 * 2;
    // Counts from the scenario: one row per IMU period plus the t0 row; 1 Hz outputs
    // at every second epoch; GNSS only before 1080 s.
    assert_eq!(sink.imu, periods + 1);
    assert_eq!(sink.truth, 72 * 3600 + 1);
    assert_eq!(sink.sensor_truth, 72 * 3600 + 1);
    assert_eq!(sink.log, 72 * 3600 + 1);
    assert_eq!(sink.gnss, 1080);
    assert_eq!(sum.imu_rows, sink.imu);
    assert_eq!(sum.t_end_s, 72.0 * 3600.0);
    assert_eq!(sink.last_truth, Some(sum.final_truth));
    // Six 90° starboard turns: back on the initial heading (30°) up to the yaw
    // oscillation (1°) after 540°.
    let h = sum.final_truth.heading_deg;
    let d = (h - (30.0 + 540.0 - 360.0)).abs();
    assert!(d <= 1.0 + 1e-9, "final heading {h}");
}
