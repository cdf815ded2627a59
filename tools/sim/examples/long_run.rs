//! Simulate a scenario file (default: the paper's case stretched to 72 h at 100 Hz)
//! into a counting sink and print rows/s and the peak resident memory — the
//! streaming check at full rate:
//!
//! ```text
//! cargo run --release -p sim --example long_run [-- scenario.toml [hours]]
//! ```

use std::path::Path;
use std::time::Instant;

use sim::{CountingSink, Scenario, simulate};

fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mut sc = match args.get(1) {
        Some(p) => Scenario::from_file(Path::new(p))?,
        None => Scenario::default(),
    };
    let hours: f64 = args.get(2).map(|h| h.parse()).transpose()?.unwrap_or(72.0);
    sc.duration_s = hours * 3600.0;
    let start = Instant::now();
    let mut sink = CountingSink::default();
    let sum = simulate(&sc, &mut sink)?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{hours} h at {} Hz: {} IMU rows in {secs:.1} s = {:.0} rows/s; peak RSS {} KiB; final {:?}",
        sc.imu_rate_hz,
        sum.imu_rows,
        sum.imu_rows as f64 / secs,
        peak_rss_kib().unwrap_or(0),
        sum.final_truth
    );
    Ok(())
}
