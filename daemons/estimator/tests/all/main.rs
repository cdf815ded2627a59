//! The estimator's integration tests, one binary (shared helpers in `common`).

mod common;
mod error_model_fd;
mod jacobians;
mod consider;
mod gate;
mod health;
mod gyrocompass;
