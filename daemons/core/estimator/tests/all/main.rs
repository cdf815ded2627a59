//! The estimator's integration tests, one binary (shared helpers in `common`).

mod common;
mod config;
mod consider;
mod error_model_fd;
mod exact_product;
mod feedback;
mod gate;
mod gauss_markov;
mod gyrocompass;
mod health;
mod horizontal_position;
mod horizontal_velocity;
mod jacobians;
