//! `sinsctl demo`: the main job end to end on a built-in default — the paper's
//! case (method.md "Simulation case": 10 m/s, heading 30°, harmonic yaw/pitch/roll,
//! Markov current, the paper's drifts and biases, 0.3 h GNSS then the log, a 90°
//! turn at 1°/s at 2 h) — simulated, navigated in-process and reported.

use anyhow::Context;
use std::path::Path;

/// Simulate `hours` of the paper's case into `out/recording`, run into `out/run`,
/// and write the report into `out/run/report`.
pub fn demo(out: &Path, hours: f64) -> anyhow::Result<()> {
    anyhow::ensure!(hours > 0.0 && hours.is_finite(), "--hours must be positive, got {hours}");
    let mut scenario = sim::Scenario { duration_s: hours * 3600.0, ..Default::default() };
    scenario.turns.retain(|t| t.start_s < scenario.duration_s);
    let rec = out.join("recording");
    let run_dir = out.join("run");
    let s = super::simulate::simulate(&scenario, &rec)?;
    println!("simulated {:.1} h of the paper's case: {} IMU rows -> {}", hours, s.imu_rows, rec.display());
    let start = std::time::Instant::now();
    let summary = super::run::run_with_config_file(&rec, None, &run_dir).context("navigation run")?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "navigated {} IMU samples in {secs:.2} s ({:.0} samples/s), {} turns detected, {} gate rejections -> {}",
        summary.counters.imu_samples,
        summary.counters.imu_samples as f64 / secs,
        summary.counters.turns,
        summary.counters.gate_rejections,
        run_dir.display()
    );
    let summary = super::report::report(&run_dir, &rec)?;
    print_summary(&summary);
    Ok(())
}

/// The numbers a navigator looks at first, per window of the report.
fn print_summary(summary: &report::ReportSummary) {
    let keys = [
        ("heading_error_arcmin", "heading RMS ′"),
        ("pitch_error_arcmin", "pitch RMS ′"),
        ("roll_error_arcmin", "roll RMS ′"),
        ("gyro_drift_x_error_dph", "drift x err °/h (final)"),
        ("gyro_drift_y_error_dph", "drift y err °/h (final)"),
    ];
    println!(
        "\n{:<28} {:>14} {:>12} {:>11} {:>24} {:>24}",
        "window", keys[0].1, keys[1].1, keys[2].1, keys[3].1, keys[4].1
    );
    for w in &summary.windows {
        let cell = |k: &str, final_value: bool| {
            w.get(k).map_or_else(
                || "-".to_owned(),
                |s| format!("{:.4}", if final_value { s.final_value } else { s.rms }),
            )
        };
        println!(
            "{:<28} {:>14} {:>12} {:>11} {:>24} {:>24}",
            w.window.name,
            cell(keys[0].0, false),
            cell(keys[1].0, false),
            cell(keys[2].0, false),
            cell(keys[3].0, true),
            cell(keys[4].0, true)
        );
    }
}
