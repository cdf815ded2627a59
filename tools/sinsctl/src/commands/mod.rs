//! One module per `sinsctl` subcommand; each exposes a function the CLI and the
//! tests call.

pub mod advise;
pub mod demo;
pub mod import_nmea;
pub mod imu_frames;
pub mod monitor;
pub mod record;
pub mod report;
pub mod run;
pub mod simulate;
pub mod status;
pub mod system;
