//! The simulator's integration tests, one binary (helpers in `common`).

#[path = "../common/mod.rs"]
mod common;

mod accuracy;
mod faults;
mod reproducibility;
mod scenarios;
mod signs;
mod statistics;
mod streaming;
