//! The recording formats' integration tests, one binary (helpers in `common`).

#[path = "../common/mod.rs"]
mod common;

mod binary_fuzz;
mod binary_malformed;
mod binary_roundtrip;
mod fuzz;
mod imu_input;
mod malformed;
mod recording_dir;
mod roundtrip;
mod shortest;
