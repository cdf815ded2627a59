//! The large Monte Carlo of the predictor against the real filter (docs/advisor.md):
//! `cargo bench -p advisor --bench monte_carlo -- [SEEDS] [IMU_HZ] [ANGLE_DEG] [RATE_DPS]`
//! (defaults 16 seeds, 100 Hz, 90°, 1°/s). The paper's case with the turn at
//! t = 2 h, the prediction made 60 s before it, 6 h after. Prints, per quantity,
//! RMS predicted σ / RMS filter σ and / RMS true error over seeds and time, and the
//! worst single sample.

#[path = "../tests/common/mc.rs"]
#[allow(dead_code)]
mod mc;

use advisor::Candidate;

fn arg(i: usize, default: f64) -> f64 {
    std::env::args().filter(|a| !a.starts_with("--")).nth(i).and_then(|a| a.parse().ok()).unwrap_or(default)
}

fn main() -> anyhow::Result<()> {
    let seeds = arg(1, 16.0) as u64;
    let imu = arg(2, 100.0);
    let angle = arg(3, 90.0);
    let rate = arg(4, 1.0);
    let (turn, lead, horizon, every) = (7200.0, 60.0, 6.0 * 3600.0, 60.0);
    let cand = Candidate { angle_deg: angle, rate_dps: rate, delay_s: lead };
    let start = std::time::Instant::now();
    let runs = std::thread::scope(|s| {
        let hs: Vec<_> = (0..2u64)
            .map(|lane| {
                s.spawn(move || {
                    (1..=seeds)
                        .filter(|k| k % 2 == lane)
                        .map(|seed| {
                            let sc = mc::scenario(seed, imu, angle, rate, turn, lead, horizon);
                            mc::run_seed(&sc, turn - lead, cand, horizon, every)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        hs.into_iter().flat_map(|h| h.join().unwrap_or_default()).collect::<anyhow::Result<Vec<_>>>()
    })?;
    println!(
        "{seeds} seeds, IMU {imu} Hz, {angle}° at {rate}°/s at t = {turn} s, decision {lead} s before, horizon {horizon} s, {:.0} s wall",
        start.elapsed().as_secs_f64()
    );
    let t0 = turn - lead;
    for (name, a, b) in [
        ("whole horizon", t0, t0 + horizon),
        ("turn end + 1 h … + 3 h", turn + 100.0 + 3600.0, turn + 100.0 + 3.0 * 3600.0),
    ] {
        let (vf, ve) = mc::ratios(&runs, a, b);
        let w = mc::worst_pointwise(&runs, a, b);
        println!(
            "\n{name}:\n| quantity | RMS pred σ / RMS filter σ | worst sample pred/filter − 1 | RMS pred σ / RMS true error |\n|---|---|---|---|"
        );
        for k in 0..7 {
            println!(
                "| {} | {:.3} | {:+.3} (t = {:.0} s) | {:.3} |",
                mc::NAMES[k],
                vf[k],
                w[k].0,
                w[k].1,
                ve[k]
            );
        }
    }
    Ok(())
}
