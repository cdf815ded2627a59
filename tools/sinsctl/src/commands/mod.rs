//! One module per `sinsctl` subcommand; each exposes a function the CLI and the
//! tests call.

pub mod demo;
pub mod report;
pub mod run;
pub mod simulate;
pub mod system;
