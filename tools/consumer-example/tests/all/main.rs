//! The consumer examples' end-to-end tests, one binary (helpers in `common`).

#[path = "../common/mod.rs"]
mod common;

mod python_consumer;
mod roundtrip;
