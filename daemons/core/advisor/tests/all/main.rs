//! The advisor's integration tests, one binary (helpers in `common`; `validation` includes the Monte Carlo of `common/mc.rs`, which the monte_carlo bench shares).

#[path = "../common/mod.rs"]
mod common;

mod cadence;
mod ranking;
mod validation;
