//! The supervisor's integration tests, one binary (helpers in `common`).

#[path = "../common/mod.rs"]
mod common;

mod detector_paper_case;
mod schedule_paper_case;
