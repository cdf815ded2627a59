//! The integrator's integration tests, one binary (helpers in `common`).

#[path = "../common/mod.rs"]
mod common;

mod coning;
mod correction;
mod earth_terms;
mod error_responses;
mod moving;
mod schuler;
mod sculling;
mod stationary;
mod step_errors;
mod turns;
mod vertical;
