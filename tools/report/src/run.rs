//! `run_report`: read, compare, summarise, write.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::ReportError;
use crate::figures::{FigureData, draw_all};
use crate::inputs::{
    SensorComparison, read_events, read_nav_file, read_sensor_comparison, truth_at_nav_times,
    turns_from_events,
};
use crate::nav_error::nav_error;
use crate::plot::Decorations;
use crate::quantity::{Quantity, nav_quantities, sensor_error_key, sensor_rel_sigma_key};
use crate::sensors::{SENSOR_STATES, SIGMA_SUFFIX, SigmaReference, estimation_errors, relative_sigma};
use crate::stats::stats;
use crate::summary::{QuantitySummary, ReportSummary, WindowSummary};
use crate::windows::{Window, WindowKind, flag_intervals, mode_segments};

/// Subdirectory of the run directory the report is written to.
pub const REPORT_DIR: &str = "report";

/// A window the user asks statistics for.
#[derive(Debug, Clone, PartialEq)]
pub struct UserWindow {
    /// Name (shown in report.md and used as the key in summary.json).
    pub name: String,
    /// Start \[s\].
    pub t0_s: f64,
    /// End \[s\].
    pub t1_s: f64,
}

/// How to build the report.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// Extra statistics windows `[t0, t1]`.
    pub windows: Vec<UserWindow>,
    /// σ₀ of the relative σ curves.
    pub sigma_reference: SigmaReference,
    /// Logarithmic y axis for the relative σ plot (linear otherwise).
    pub log_sigma_axis: bool,
    /// Draw the PNG plots (report.md and summary.json are always written).
    pub plots: bool,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            windows: Vec::new(),
            sigma_reference: SigmaReference::Initial,
            log_sigma_axis: true,
            plots: true,
        }
    }
}

/// Compares the run in `out_dir` with the truth in `truth_dir` and writes
/// `out_dir/report/{report.md, summary.json, *.png}`.
///
/// # Errors
/// A required file or column is missing or malformed (the error names file,
/// line and column), a run time is outside the truth span, a user window is
/// invalid, or an output cannot be written.
pub fn run_report(
    out_dir: &Path,
    truth_dir: &Path,
    opts: &ReportOptions,
) -> Result<ReportSummary, ReportError> {
    for w in &opts.windows {
        if !(w.t0_s.is_finite() && w.t1_s.is_finite()) || w.t1_s < w.t0_s {
            return Err(ReportError::BadWindow {
                name: w.name.clone(),
                t0_s: w.t0_s,
                t1_s: w.t1_s,
                reason: "needs finite t0 ≤ t1",
            });
        }
    }
    let nav = read_nav_file(&out_dir.join("nav.csv"))?;
    let truth = read_nav_file(&truth_dir.join("truth.csv"))?;
    let (kept, truth_at_nav) = truth_at_nav_times(&nav, &truth)?;
    let nav_errors: Vec<_> =
        kept.iter().zip(&truth_at_nav).map(|(&i, t)| nav_error(&nav.states[i], t)).collect();
    let mut notes = Vec::new();
    if kept.len() < nav.states.len() {
        let tt = truth.table.time();
        notes.push(format!(
            "the truth ({}) spans [{}, {}] s: {} of {} nav rows lie outside it and have no errors; \
             the error statistics and plots cover the {} rows inside",
            truth.table.file().display(),
            tt[0],
            tt[tt.len() - 1],
            nav.states.len() - kept.len(),
            nav.states.len(),
            kept.len()
        ));
    }
    let nav_q = nav_quantities(&nav_errors);

    let estimates_path = out_dir.join("estimates.csv");
    let truth_sensors_path = truth_dir.join("truth_sensors.csv");
    let sensors = if estimates_path.exists() {
        let c = read_sensor_comparison(&estimates_path, &truth_sensors_path)?;
        let rows = crate::table::Table::read(&estimates_path, &[])?.len();
        if c.t_s.len() < rows {
            notes.push(format!(
                "{} rows of {} lie outside the span of {} and have no estimation errors",
                rows - c.t_s.len(),
                estimates_path.display(),
                truth_sensors_path.display()
            ));
        }
        Some(c)
    } else {
        None
    };
    let (sensor_q, rel_q) = match &sensors {
        Some(s) => sensor_quantities(s, &opts.sigma_reference)?,
        None => (Vec::new(), Vec::new()),
    };

    let times = nav.table.time();
    let (t_start, t_end) = (times[0], times[times.len() - 1]);
    let events_path = out_dir.join("events.csv");
    let events = if events_path.exists() { read_events(&events_path)? } else { Vec::new() };
    let turns = match &nav.turn {
        Some(flag) => flag_intervals(times, flag),
        None => turns_from_events(&events, t_end),
    };

    let mut windows = vec![Window {
        name: "whole".into(),
        description: "Whole run (every nav row)".into(),
        kind: WindowKind::Whole,
        t0_s: t_start,
        t1_s: t_end,
        mode: None,
    }];
    windows.extend(opts.windows.iter().map(|w| Window {
        name: w.name.clone(),
        description: format!("User window {:?}", w.name),
        kind: WindowKind::User,
        t0_s: w.t0_s,
        t1_s: w.t1_s,
        mode: None,
    }));
    let segments = nav.mode.as_ref().map(|m| mode_segments(times, m)).unwrap_or_default();
    let mut markers: Vec<f64> = segments.iter().skip(1).map(|w| w.t0_s).collect();
    windows.extend(segments);
    markers.extend(events.iter().filter(|e| !e.kind.to_ascii_lowercase().contains("turn")).map(|e| e.t_s));

    let all: Vec<&Quantity> = nav_q.iter().chain(&sensor_q).chain(&rel_q).collect();
    let order: Vec<&str> = all.iter().map(|q| q.key.as_str()).collect();
    let window_summaries = windows.into_iter().map(|w| summarise_window(w, &all)).collect();

    let report_dir = out_dir.join(REPORT_DIR);
    std::fs::create_dir_all(&report_dir)
        .map_err(|source| ReportError::Write { file: report_dir.clone(), source })?;
    let plots = if opts.plots {
        let deco = Decorations { t_range_s: (t_start, t_end), shaded_s: turns.clone(), markers_s: markers };
        let data = FigureData {
            nav: &nav_q,
            sensor_errors: &sensor_q,
            rel_sigma: &rel_q,
            log_sigma: opts.log_sigma_axis,
        };
        draw_all(&report_dir, &data, &deco)?
    } else {
        Vec::new()
    };

    let summary = ReportSummary {
        nav_file: nav.table.file().display().to_string(),
        truth_file: truth.table.file().display().to_string(),
        estimates_file: sensors.as_ref().map(|s| s.estimates_file.display().to_string()),
        truth_sensors_file: sensors.as_ref().map(|s| s.truth_file.display().to_string()),
        nav_rows: nav.states.len(),
        estimate_rows: sensors.as_ref().map_or(0, |s| s.t_s.len()),
        t_start_s: t_start,
        t_end_s: t_end,
        sigma_reference: opts.sigma_reference,
        turns_s: turns.iter().map(|&(a, b)| [a, b]).collect(),
        windows: window_summaries,
        plots,
        notes,
    };
    crate::summary::write_report_files(&report_dir, &summary, crate::markdown::render(&summary, &order))?;
    Ok(summary)
}

/// Estimation errors and relative σ curves of every sensor state.
fn sensor_quantities(
    s: &SensorComparison,
    reference: &SigmaReference,
) -> Result<(Vec<Quantity>, Vec<Quantity>), ReportError> {
    let mut errors = Vec::new();
    let mut rel = Vec::new();
    for (k, st) in SENSOR_STATES.iter().enumerate() {
        errors.push(Quantity {
            key: sensor_error_key(st.column),
            label: format!("{} estimation error", st.label),
            unit: st.unit,
            t_s: s.t_s.clone(),
            values: estimation_errors(&s.estimate[k], &s.truth[k]),
        });
        if let Some(sigma) = &s.sigma[k] {
            let sigma0 = reference.sigma0(st, sigma[0]);
            let values = relative_sigma(sigma, sigma0).ok_or_else(|| ReportError::BadReferenceSigma {
                file: s.estimates_file.clone(),
                column: format!("{}{SIGMA_SUFFIX}", st.column),
                value: sigma0,
            })?;
            rel.push(Quantity {
                key: sensor_rel_sigma_key(st.column),
                label: format!("{} √(P/P₀)", st.label),
                unit: "1",
                t_s: s.t_s.clone(),
                values,
            });
        }
    }
    Ok((errors, rel))
}

/// Statistics of every quantity with samples in `window`.
fn summarise_window(window: Window, quantities: &[&Quantity]) -> WindowSummary {
    let mut out = BTreeMap::new();
    for q in quantities {
        if let Some(st) = stats(q.samples().filter(|(t, _)| window.contains(*t))) {
            out.insert(
                q.key.clone(),
                QuantitySummary { label: q.label.clone(), unit: q.unit.to_owned(), stats: st },
            );
        }
    }
    WindowSummary { window, quantities: out }
}
