//! The sinsd command line as a library, so that end-to-end tests and the daemons
//! can run exactly what `sinsctl` runs.
//!
//! * [`config`]: `nav.toml`, the navigation run's configuration;
//! * [`pipeline`]: the in-process navigator (integrator + estimator + supervisor);
//! * [`commands`]: one module per subcommand;
//! * [`cli`]: the clap definitions and `main`.

pub mod cli;
pub mod commands;
pub mod config;
pub mod pipeline;
