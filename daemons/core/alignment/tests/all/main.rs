//! The alignment's integration tests, one binary (helpers in `common`, test data in `tests/data/`).

#[path = "../common/mod.rs"]
mod common;

mod coarse;
mod lasergyro;
mod quay;
mod sea;
