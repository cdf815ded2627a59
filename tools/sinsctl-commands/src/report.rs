//! `sinsctl report OUTDIR --truth DIR`: errors of a run against the simulator's
//! truth, as `OUTDIR/report/report.md`, `summary.json` and PNG plots (tools/report).

use std::path::Path;

/// Write the report and print where it is.
pub fn report(out_dir: &Path, truth_dir: &Path) -> anyhow::Result<report::ReportSummary> {
    let summary = report::run_report(out_dir, truth_dir, &report::ReportOptions::default())?;
    println!("report: {}", out_dir.join("report").join("report.md").display());
    Ok(summary)
}
