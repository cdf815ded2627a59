//! Accuracy report of a sinsd navigation run against the simulator's truth
//! (`sinsctl report OUTDIR --truth DIR`).
//!
//! Reads `OUTDIR/nav.csv` (and, if present, `estimates.csv` and `events.csv`)
//! and `DIR/truth.csv` (+ `truth_sensors.csv`), interpolates the truth to the
//! run's times, forms the errors computed − true, takes statistics over
//! windows (whole run, user windows, mode segments) and writes
//! `OUTDIR/report/{report.md, summary.json, *.png}`.
//!
//! The pure parts are public for reuse and testing: [`interp`],
//! [`nav_error`], [`sensors`], [`stats`], [`windows`], [`quantity`],
//! [`plot`].

mod error;
mod figures;
pub mod inputs;
pub mod interp;
pub mod markdown;
pub mod nav_error;
pub mod plot;
pub mod quantity;
pub mod sensors;
pub mod stats;
pub mod summary;
mod table;
mod text_table;
pub mod windows;

mod run;

pub use error::ReportError;
pub use run::{REPORT_DIR, ReportOptions, UserWindow, run_report};
pub use sensors::SigmaReference;
pub use summary::{QuantitySummary, ReportSummary, WindowSummary};
