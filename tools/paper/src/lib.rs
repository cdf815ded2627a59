//! Paper-reproduction and consistency study (`sinsd-paper`): runs the paper's
//! cases (method.md "Simulation case", "Results to reproduce") in process —
//! simulator → navigator, no files — and writes `docs/paper-reproduction.md`
//! with its figures.
//!
//! * [`harness`]: one simulation driving several navigators, sampled at 1 Hz;
//! * [`cases`]: the scenarios and navigator variants;
//! * [`metrics`]: values, RMS, σ ratios, transient times of one run;
//! * [`montecarlo`]: NEES/NIS over seeds;
//! * [`study`]: the whole study (threads, jobs);
//! * [`figures`], [`doc`]: the PNG figures and the Markdown document;
//! * [`palette`]: palette re-encoding of the committed PNGs.

pub mod audit;
pub mod cases;
pub mod diagnose;
pub mod discussion;
pub mod doc;
pub mod figures;
pub mod harness;
pub mod metrics;
pub mod montecarlo;
pub mod palette;
pub mod study;
