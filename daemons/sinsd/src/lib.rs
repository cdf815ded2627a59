//! The sinsd daemons (binaries in `src/bin/`): each is a `runtime::Node` over one
//! node of the `pipeline` crate, an ingest source or the NMEA output, served by
//! the runtime's one loop (`runtime::Daemon::serve`), with its own config file
//! ([`config`]). docs/daemons.md describes the processes, the messages between
//! them and the two timing modes.

pub mod config;
pub mod daemon;
pub mod ingest;
pub mod nmea_out;
pub mod persist;
pub mod run;
pub mod system;

pub use config::{DaemonConfig, Timing};
pub use daemon::{BadConfig, Daemon};
