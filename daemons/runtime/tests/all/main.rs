//! The runtime's integration tests, one binary (shared helpers in `common`).
//!
//! `signals` raises SIGHUP and SIGTERM in this process. Signal handlers are
//! process-wide, so no other test here registers `Signals`: a handler of one test
//! would otherwise see another's signal (nextest runs each test in its own
//! process anyway; `cargo test` runs them as threads of one).

mod common;
mod ipc;
mod process;
mod signals;
