//! The machine-readable result of a report (`summary.json`), read by tests and
//! by the paper-reproduction tool. Every number carries its unit next to it.

use std::collections::BTreeMap;

use crate::error::ReportError;
use crate::sensors::SigmaReference;
use crate::stats::Stats;
use crate::windows::Window;

/// Statistics of one quantity over one window, with its unit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuantitySummary {
    /// Human label (e.g. `heading error δK`).
    pub label: String,
    /// Display unit of every number here (e.g. `arcmin`, `m`, `deg/h`, `1`).
    pub unit: String,
    /// RMS, max |·|, mean, final value.
    #[serde(flatten)]
    pub stats: Stats,
}

/// One window and the statistics of every quantity that has samples in it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WindowSummary {
    /// The window.
    #[serde(flatten)]
    pub window: Window,
    /// Quantity key (e.g. `heading_error_arcmin`) → statistics.
    pub quantities: BTreeMap<String, QuantitySummary>,
}

/// Everything a report computed, in `OUTDIR/report/summary.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReportSummary {
    /// The run's nav file.
    pub nav_file: String,
    /// The truth file.
    pub truth_file: String,
    /// The run's estimates file, if there was one.
    pub estimates_file: Option<String>,
    /// The truth sensor file, if estimates were compared with it.
    pub truth_sensors_file: Option<String>,
    /// Number of nav rows compared.
    pub nav_rows: usize,
    /// Number of estimate rows compared (0 without estimates).
    pub estimate_rows: usize,
    /// First nav time \[s\].
    pub t_start_s: f64,
    /// Last nav time \[s\].
    pub t_end_s: f64,
    /// Reference σ₀ of the relative σ curves.
    pub sigma_reference: SigmaReference,
    /// Turn intervals `[start, end]` \[s\] (from nav.csv `turn`, else events.csv).
    pub turns_s: Vec<[f64; 2]>,
    /// Whole run first, then user windows, then mode segments.
    pub windows: Vec<WindowSummary>,
    /// PNG plot files written, relative to the report directory.
    pub plots: Vec<String>,
    /// Notes on the comparison (e.g. a truth file that starts after the run).
    #[serde(default)]
    pub notes: Vec<String>,
}

impl ReportSummary {
    /// The window called `name`.
    #[must_use]
    pub fn window(&self, name: &str) -> Option<&WindowSummary> {
        self.windows.iter().find(|w| w.window.name == name)
    }
}

impl WindowSummary {
    /// Statistics of quantity `key` in this window.
    #[must_use]
    pub fn get(&self, key: &str) -> Option<&Stats> {
        self.quantities.get(key).map(|q| &q.stats)
    }
}

/// Write a report's two files into `report_dir`: `summary.json` (the
/// machine-readable `summary`) and `report.md` (`markdown`), for the reports
/// with truth (`run.rs`) and without (`real.rs`) alike.
///
/// # Errors
/// The summary cannot be serialised, or a file cannot be written.
pub fn write_report_files(
    report_dir: &std::path::Path,
    summary: &impl serde::Serialize,
    markdown: String,
) -> Result<(), ReportError> {
    let json_path = report_dir.join("summary.json");
    let json = serde_json::to_string_pretty(summary)
        .map_err(|source| ReportError::Json { file: json_path.clone(), source })?;
    std::fs::write(&json_path, json).map_err(|source| ReportError::Write { file: json_path, source })?;
    let md_path = report_dir.join("report.md");
    std::fs::write(&md_path, markdown).map_err(|source| ReportError::Write { file: md_path, source })
}
