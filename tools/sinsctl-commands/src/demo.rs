//! `sinsctl demo`: the main job end to end on a built-in default — the paper's
//! case (method.md "Simulation case": 10 m/s, heading 30°, harmonic yaw/pitch/roll,
//! Markov current, the paper's drifts and biases, 0.3 h GNSS then the log, a 90°
//! turn at 1°/s at 2 h) — simulated, navigated by the six daemons over iceoryx2
//! (lockstep replay, as fast as possible) and reported.

use anyhow::Context;
use std::path::PathBuf;
use std::time::Instant;

use pipeline::config::RunConfig;
use sinsd::Timing;
use sinsd::system::replay::Speed;

/// How `sinsctl demo` runs the navigation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DemoMode {
    /// The six daemons in lockstep, as fast as possible (bit-identical to `sinsctl run`).
    Lockstep,
    /// The six daemons in real time, the recording replayed at N× speed.
    Speed(f64),
    /// No daemons: the in-process `sinsctl run`.
    InProcess,
}

/// What `sinsctl demo` runs on.
#[derive(Debug, Clone)]
pub struct DemoArgs {
    /// Working directory.
    pub out: PathBuf,
    /// Hours of the built-in scenario (ignored with `scenario` or `recording`).
    pub hours: f64,
    /// A scenario file to simulate instead of the paper's case.
    pub scenario: Option<PathBuf>,
    /// A recording to run instead of simulating.
    pub recording: Option<PathBuf>,
    /// nav.toml (default: the recording's).
    pub config: Option<PathBuf>,
    /// How to run.
    pub mode: DemoMode,
    /// Serve the status page (`sinsd-web`) at this address while the daemons run
    /// (real time only).
    pub web: Option<String>,
}

/// Simulate (or take) a recording, navigate it with the six daemons (or in
/// process), write `nav.csv`/`estimates.csv` into `out/run`, and — when truth is
/// known — report, with a second in-process run without maneuver estimation for
/// comparison.
pub fn demo(a: &DemoArgs) -> anyhow::Result<()> {
    let out = &a.out;
    if let Some(addr) = &a.web {
        anyhow::ensure!(
            matches!(a.mode, DemoMode::Speed(_)),
            "--web needs --speed N: the page shows a system running in real time \
             (lockstep runs as fast as it can, --in-process has no daemons)"
        );
        addr.parse::<std::net::SocketAddr>()
            .with_context(|| format!("--web {addr:?}: not an IP address and port (e.g. 127.0.0.1:8080)"))?;
    }
    let (rec, duration_s) = match &a.recording {
        Some(r) => (r.clone(), None),
        None => {
            let mut scenario = match &a.scenario {
                Some(p) => sim::Scenario::from_file(p)?,
                None => {
                    anyhow::ensure!(
                        a.hours > 0.0 && a.hours.is_finite(),
                        "--hours must be positive, got {}",
                        a.hours
                    );
                    sim::Scenario { duration_s: a.hours * 3600.0, ..Default::default() }
                }
            };
            scenario.turns.retain(|t| t.start_s < scenario.duration_s);
            let rec = out.join("recording");
            let s = super::simulate::simulate(&scenario, &rec)?;
            println!(
                "simulated {:.1} h: {} IMU rows -> {}",
                scenario.duration_s / 3600.0,
                s.imu_rows,
                rec.display()
            );
            (rec, Some(scenario.duration_s))
        }
    };
    let nav_toml = a.config.clone().unwrap_or_else(|| rec.join("nav.toml"));
    let run_dir = out.join("run");
    let start = Instant::now();
    let (samples, how) = match a.mode {
        DemoMode::InProcess => {
            let s = super::run::run_with_config_file(&rec, Some(&nav_toml), &run_dir)
                .context("navigation run")?;
            (s.counters.imu_samples, "in process".to_owned())
        }
        DemoMode::Lockstep | DemoMode::Speed(_) => {
            let (timing, speed, how) = match a.mode {
                DemoMode::Speed(k) => {
                    (Timing::Realtime, Speed::Times(k), format!("six daemons, real time at {k}x"))
                }
                _ => (Timing::Lockstep, Speed::Max, "six daemons in lockstep".to_owned()),
            };
            let s = super::system::run_daemons(
                &rec,
                &nav_toml,
                &run_dir,
                timing,
                speed,
                duration_s,
                a.web.as_deref(),
            )?;
            (s.imu_samples, how)
        }
    };
    let secs = start.elapsed().as_secs_f64();
    println!(
        "navigated {samples} IMU samples ({how}) in {secs:.2} s ({:.0} samples/s) -> {}",
        samples as f64 / secs,
        run_dir.display()
    );
    if !rec.join("truth.csv").exists() {
        println!("no truth.csv in {}: the report without truth", rec.display());
        super::report::report_without_truth(&run_dir, Some(&rec))?;
        return Ok(());
    }
    let with = super::report::report(&run_dir, &rec)?;
    // The same recording without maneuver estimation (drifts and biases frozen at
    // their GNSS-phase values): what the turn buys.
    let mut frozen_cfg = RunConfig::from_file(&nav_toml)?;
    frozen_cfg.estimation.maneuver_estimation = false;
    let frozen_dir = out.join("run-without-maneuver-estimation");
    super::run::run(&rec, frozen_cfg, &frozen_dir).context("comparison run without maneuver estimation")?;
    let without = super::report::report(&frozen_dir, &rec)?;
    println!("\nwith maneuver estimation ({}):", run_dir.display());
    print_summary(&with);
    println!("\nwithout maneuver estimation ({}):", frozen_dir.display());
    print_summary(&without);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn args(mode: DemoMode, web: &str) -> DemoArgs {
        DemoArgs {
            out: std::env::temp_dir().join("sinsctl-demo-web-args-never-written"),
            hours: 0.01,
            scenario: None,
            recording: None,
            config: None,
            mode,
            web: Some(web.to_string()),
        }
    }

    #[test]
    fn web_needs_real_time_and_an_address() {
        // Both are refused before anything is simulated or started.
        for mode in [DemoMode::Lockstep, DemoMode::InProcess] {
            let e = demo(&args(mode, "127.0.0.1:8080")).expect_err("not real time");
            assert!(format!("{e:#}").contains("--web needs --speed N"), "{e:#}");
        }
        let e = demo(&args(DemoMode::Speed(10.0), "localhost")).expect_err("no port");
        assert!(format!("{e:#}").contains("--web \"localhost\": not an IP address and port"), "{e:#}");
        assert!(!args(DemoMode::Lockstep, "x").out.exists());
    }
}
