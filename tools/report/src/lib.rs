//! Accuracy report of a sinsd navigation run against the simulator's truth
//! (`sinsctl report OUTDIR --truth DIR`).
//!
//! Reads `OUTDIR/nav.csv` (and, if present, `estimates.csv` and `events.csv`)
//! and `DIR/truth.csv` (+ `truth_sensors.csv`), interpolates the truth to the
//! run's times, forms the errors computed − true, takes statistics over
//! windows (whole run, user windows, mode segments) and writes
//! `OUTDIR/report/{report.md, summary.json, *.png}`.
//!
//! # summary.json
//!
//! [`ReportSummary`]: file names, row counts, run span, σ₀ choice, turn
//! intervals, plot names, and `windows`: first `whole`, then the user windows
//! (by their names), then one `mode<k>#<i>` window per segment of constant nav
//! `mode`. Each window has `quantities`: key → `{label, unit, n, rms, max_abs,
//! mean, final_value, t_max_abs_s}`. The keys carry their unit last:
//!
//! * `heading_error_arcmin`, `pitch_error_arcmin`, `roll_error_arcmin`,
//!   `phi_e_arcmin`, `phi_n_arcmin`, `phi_u_arcmin` (φ = [φ_E, φ_N, φ_U], the
//!   paper's [β, γ, α]);
//! * `east_error_m`, `north_error_m`, `horizontal_error_m`, `height_error_m`,
//!   `ve_error_mps`, `vn_error_mps`, `vu_error_mps`;
//! * with estimates: `gyro_drift_{x,y,z}_error_dph`,
//!   `accel_bias_{x,y,z}_error_mps2`, `current_{e,n}_error_mps`, and for each
//!   state with a σ column `…_rel_sigma` (√(P/P₀), unit `1`), e.g.
//!   `gyro_drift_x_rel_sigma`.
//!
//! All errors are computed − true (estimate − truth).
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

pub mod real;
mod run;

pub use error::ReportError;
pub use real::{RunReportSummary, run_report_without_truth};
pub use run::{REPORT_DIR, ReportOptions, UserWindow, run_report};
pub use sensors::SigmaReference;
pub use summary::{QuantitySummary, ReportSummary, WindowSummary};
