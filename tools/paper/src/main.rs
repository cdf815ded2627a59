//! `sinsd-paper --out docs`: run the paper-reproduction study and write
//! `docs/paper-reproduction.md` and `docs/figures/paper/*.png`.

use std::path::PathBuf;

use anyhow::Context;
use clap::Parser;
use paper::montecarlo::average_nees;
use paper::study::{Options, run_study};

/// Paper-reproduction and consistency study of sinsd.
#[derive(Debug, Parser)]
#[command(name = "sinsd-paper")]
struct Cli {
    /// Documentation directory: writes OUT/paper-reproduction.md and OUT/figures/paper/.
    #[arg(long)]
    out: PathBuf,
    /// Monte Carlo seeds of the main case.
    #[arg(long, default_value_t = 24)]
    seeds: u64,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Smoke run: 4 seeds, no alternative settings.
    #[arg(long)]
    quick: bool,
    /// Leave out the alternative filter settings.
    #[arg(long)]
    no_alternatives: bool,
    /// Leave out the second Monte Carlo case (port turn, other drifts).
    #[arg(long)]
    no_second_case: bool,
    /// Diagnosis only (issue 17): run `--seeds` seeds of one case with the
    /// variants of `--variants`, print per-phase and per-axis NEES, σ against
    /// RMS and NIS to stdout; `--out` is not written.
    #[arg(long, value_enum)]
    diagnose: Option<paper::diagnose::DiagnoseCase>,
    /// Change of the simulated truth for `--diagnose` (which part of it the model misses).
    #[arg(long, value_enum, default_value = "as-is")]
    truth: paper::diagnose::TruthEdit,
    /// Variants of `--diagnose`, comma-separated names of `paper::cases::by_name`.
    #[arg(long, default_value = "maneuver,matched")]
    variants: String,
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let progress = |s: &str| eprintln!("{s}");
    if let Some(which) = cli.diagnose {
        let variants = cli
            .variants
            .split(',')
            .map(|n| paper::cases::by_name(n.trim()).with_context(|| format!("unknown variant `{n}`")))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let text = paper::diagnose::diagnose(which, cli.truth, cli.seeds, cli.jobs, &variants, &progress)?;
        println!("{text}");
        return Ok(());
    }
    let opts = Options {
        seeds: if cli.quick { 4 } else { cli.seeds },
        jobs: cli.jobs,
        alternatives: !(cli.quick || cli.no_alternatives),
        second_case: !(cli.quick || cli.no_second_case),
        ..Options::default()
    };
    let res = run_study(&opts, &progress)?;
    let nees: Vec<(String, paper::montecarlo::NeesSeries)> =
        res.mc_variants.iter().map(|v| (v.clone(), average_nees(&res.mc_runs(v)))).collect();
    let fig_dir = cli.out.join("figures").join("paper");
    let figs = paper::figures::all_figures(&fig_dir, &res, &nees)?;
    let text = paper::doc::document(&res, &figs, &nees, "figures/paper");
    let path = cli.out.join("paper-reproduction.md");
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    eprintln!("wrote {} and {} figures in {:.0} s", path.display(), figs.len(), res.wall_s);
    Ok(())
}
