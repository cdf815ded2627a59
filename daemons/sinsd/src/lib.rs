//! The six sinsd daemons (binaries in `src/bin/`), each a thin main over one node
//! of the `pipeline` crate or over an ingest source, wired to iceoryx2 by the
//! `runtime` crate. docs/daemons.md describes the processes, the messages between
//! them and the two timing modes.

pub mod config;
pub mod daemon;
pub mod ingest;
pub mod nmea_out;
pub mod persist;
pub mod run;
pub mod system;

pub use config::{DaemonConfig, SourceConfig, Timing};
pub use daemon::{BadConfig, Daemon};
