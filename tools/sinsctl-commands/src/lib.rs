//! The `sinsctl` subcommands as a library: one module per subcommand, each with a
//! function that the CLI (`tools/sinsctl`, a binary of a few lines), the
//! end-to-end tests and the benchmarks call, so that no crate needs a binary
//! crate as a library.
//!
//! * [`cli`]: the clap definitions and `main`;
//! * the rest: one module per subcommand.

pub mod cli;

pub mod advise;
pub mod demo;
pub mod import_nmea;
pub mod imu_frames;
pub mod monitor;
pub mod record;
pub mod report;
pub mod run;
pub mod same_user;
pub mod simulate;
pub mod status;
pub mod system;
