//! The NMEA codec's integration tests, one binary (helpers in `common`).

#[path = "../common/mod.rs"]
mod common;

mod errors;
mod mapping;
mod real_logs;
mod roundtrip;
mod sentences;
mod stream;
