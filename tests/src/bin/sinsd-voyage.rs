//! `sinsd-voyage [SCENARIO] [--hours H] [--out REPORT.md] [--daemons [--work DIR]
//! [--bin-dir DIR] [--keep]]`: the long-voyage study (docs/benchmarks.md,
//! "The 72-hour voyage").
//!
//! Default (e2e_tests::voyage): simulate the scenario (default
//! `deploy/scenarios/voyage-72h.toml`) straight into the in-process navigator,
//! score it against the truth, sample VmRSS at hour 1 and at the end.
//!
//! `--daemons` (e2e_tests::voyage_daemons): simulate into a binary recording in
//! `--work` (default a temporary directory; 1.45 GB for 72 h), run `sinsctl run`
//! on it, then the six `sinsd-*` daemons in lockstep at full speed (binaries from
//! `--bin-dir`, default the directory of this executable), sample each daemon's
//! VmRSS/VmHWM about once a second, compare their outputs and events with the
//! in-process run and score them. The recording is deleted unless `--keep`.
//!
//! Print the report (and write it to `--out`). Build and run it optimised:
//! `cargo build --profile test -p sinsd --bins && cargo build --profile test -p
//! e2e-tests --bin sinsd-voyage`, then `target/debug/sinsd-voyage --daemons`.

use std::path::PathBuf;

use anyhow::Context;
use e2e_tests::voyage::{run_voyage, voyage_config};
use e2e_tests::voyage_daemons::run_daemon_voyage;
use sim::Scenario;

const USAGE: &str =
    "sinsd-voyage [SCENARIO] [--hours H] [--out REPORT.md] [--daemons [--work DIR] [--bin-dir DIR] [--keep]]";

fn main() -> anyhow::Result<()> {
    let mut scenario_path =
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../deploy/scenarios/voyage-72h.toml"));
    let mut hours: Option<f64> = None;
    let mut out: Option<PathBuf> = None;
    let mut daemons = false;
    let mut work: Option<PathBuf> = None;
    let mut bin_dir: Option<PathBuf> = None;
    let mut keep = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--hours" => {
                let v = args.next().context("--hours needs a value")?;
                hours = Some(v.parse().with_context(|| format!("--hours {v}: not a number"))?);
            }
            "--out" => out = Some(PathBuf::from(args.next().context("--out needs a path")?)),
            "--daemons" => daemons = true,
            "--work" => work = Some(PathBuf::from(args.next().context("--work needs a directory")?)),
            "--bin-dir" => bin_dir = Some(PathBuf::from(args.next().context("--bin-dir needs a directory")?)),
            "--keep" => keep = true,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            s if s.starts_with("--") => anyhow::bail!("unknown option {s}\nusage: {USAGE}"),
            _ => scenario_path = PathBuf::from(a),
        }
    }
    let mut scenario = Scenario::from_file(&scenario_path)
        .with_context(|| format!("scenario {}", scenario_path.display()))?;
    if let Some(h) = hours {
        anyhow::ensure!(h > 1.0 && h.is_finite(), "--hours {h}: must be more than 1");
        scenario.duration_s = h * 3600.0;
    }
    let start = std::time::Instant::now();
    let text = if daemons {
        let bins = match bin_dir {
            Some(d) => d,
            None => std::env::current_exe()?.parent().context("executable directory")?.to_path_buf(),
        };
        let tmp;
        let work = match work {
            Some(w) => w,
            None => {
                tmp = tempfile::tempdir()?;
                tmp.path().to_path_buf()
            }
        };
        let end_h = scenario.duration_s / 3600.0;
        let mut last_h = 0.0;
        let study = run_daemon_voyage(&scenario, &work, &bins, keep, |t| {
            let h = t / 3600.0;
            if h - last_h >= 6.0 {
                last_h = h;
                eprintln!("daemons at {h:.1} h of {end_h:.0} h");
            }
        })?;
        format!("{study}wall time (all steps): {:.1} s\n", start.elapsed().as_secs_f64())
    } else {
        let cfg = voyage_config(&scenario, "")?;
        let end_h = scenario.duration_s / 3600.0;
        let report = run_voyage(&scenario, cfg, &[1.0, end_h - 1e-6])?;
        format!("{report}wall time: {:.1} s\n", start.elapsed().as_secs_f64())
    };
    print!("{text}");
    if let Some(p) = out {
        std::fs::write(&p, &text).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}
