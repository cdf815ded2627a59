//! `sinsd-voyage [SCENARIO] [--hours H] [--out REPORT.md]`: the long-voyage study
//! of issue 8 (e2e_tests::voyage): simulate the scenario (default
//! `deploy/scenarios/voyage-72h.toml`) straight into the in-process navigator,
//! score it against the truth, sample VmRSS at hour 1 and at the end, print the
//! report (and write it to `--out`). Run it in release:
//! `cargo run --release -p e2e-tests --bin sinsd-voyage`.

use std::path::PathBuf;

use anyhow::Context;
use e2e_tests::voyage::{run_voyage, voyage_config};
use sim::Scenario;

fn main() -> anyhow::Result<()> {
    let mut scenario_path =
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../deploy/scenarios/voyage-72h.toml"));
    let mut hours: Option<f64> = None;
    let mut out: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--hours" => {
                let v = args.next().context("--hours needs a value")?;
                hours = Some(v.parse().with_context(|| format!("--hours {v}: not a number"))?);
            }
            "--out" => out = Some(PathBuf::from(args.next().context("--out needs a path")?)),
            "-h" | "--help" => {
                println!("sinsd-voyage [SCENARIO] [--hours H] [--out REPORT.md]");
                return Ok(());
            }
            _ => scenario_path = PathBuf::from(a),
        }
    }
    let mut scenario = Scenario::from_file(&scenario_path)
        .with_context(|| format!("scenario {}", scenario_path.display()))?;
    if let Some(h) = hours {
        anyhow::ensure!(h > 1.0 && h.is_finite(), "--hours {h}: must be more than 1");
        scenario.duration_s = h * 3600.0;
    }
    let cfg = voyage_config(&scenario, "")?;
    let end_h = scenario.duration_s / 3600.0;
    let start = std::time::Instant::now();
    let report = run_voyage(&scenario, cfg, &[1.0, end_h - 1e-6])?;
    let text = format!("{report}wall time: {:.1} s\n", start.elapsed().as_secs_f64());
    print!("{text}");
    if let Some(p) = out {
        std::fs::write(&p, &text).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}
