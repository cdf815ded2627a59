//! `sinsctl report OUTDIR --truth DIR`: errors of a run against the simulator's
//! truth, as `OUTDIR/report/report.md`, `summary.json` and PNG plots (tools/report);
//! `sinsctl report OUTDIR [--recording DIR]`: the report of a run without truth.

use std::path::Path;

/// Write the report and print where it is.
pub fn report(out_dir: &Path, truth_dir: &Path) -> anyhow::Result<report::ReportSummary> {
    let summary = report::run_report(out_dir, truth_dir, &report::ReportOptions::default())?;
    println!("report: {}", out_dir.join("report").join("report.md").display());
    Ok(summary)
}

/// The report of a run without truth (`recording`: its gnss.csv is compared).
pub fn report_without_truth(
    out_dir: &Path,
    recording: Option<&Path>,
) -> anyhow::Result<report::RunReportSummary> {
    let summary = report::run_report_without_truth(out_dir, recording, true)?;
    println!("report: {}", out_dir.join("report").join("report.md").display());
    for n in &summary.notes {
        println!("note: {n}");
    }
    Ok(summary)
}
