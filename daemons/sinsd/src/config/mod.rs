//! The daemon configuration files (`--config FILE.toml`): one struct per daemon,
//! each `#[serde(deny_unknown_fields)]`, so that a key in the wrong daemon's file
//! or a misspelt one is refused, naming the file, the key and the daemons that
//! would accept it ([`DAEMONS`]). Shared parts are shared types: every file has
//! the top-level keys of [`Common`] and the `[ipc]` / `[log]` tables of the
//! runtime; the navigation daemons name their `nav.toml`; the ingest daemons have
//! a `[source]` ([`source`]).
//!
//! | key | imu | gnss, log | integrator | estimator | supervisor | nmea-out |
//! |---|---|---|---|---|---|---|
//! | `timing`, `stall_timeout_s`, `[ipc]`, `[log]` | ✓ | ✓ | ✓ | ✓ | ✓ | ✓ |
//! | `nav` (required) | | | ✓ | ✓ | ✓ | |
//! | `state_file` (real time only) | | | ✓ | ✓ | | |
//! | `[sensors]` | | | ✓ | ✓ | | |
//! | `[source]` (required) | inject, recording, imu-frame | inject, recording, nmea | | | | |
//! | `[advisor]` | | | | | ✓ | |
//! | `[output]` (required) | | | | | | ✓ |
//!
//! ```toml
//! timing = "realtime"            # or "lockstep" (replay and tests, docs/daemons.md)
//! stall_timeout_s = 1.0          # main-input silence after which Health says stale
//! nav = "nav.toml"               # the navigation config of `sinsctl run`
//!                                # (docs/nav-toml.md), relative to this file
//! state_file = "/var/lib/sinsd/estimator.state"  # restart state (real time)
//! [sensors]                      # which references the ship has (default: both)
//! gnss = true
//! log = true
//! [ipc]                          # iceoryx2 config file, prefix, root path
//! [log]                          # level, journald
//! [source]                       # the ingest daemons: see `source`
//! kind = "inject"
//! ```

mod daemons;
pub mod source;

use std::path::{Path, PathBuf};

use pipeline::RunConfig;
use runtime::config::Owner;
use runtime::{ConfigError, IpcConfig, LogConfig};
use serde::Deserialize;
use serde::de::DeserializeOwned;

pub use daemons::{Estimator, Ingest, Integrator, NmeaOut, Supervisor};
pub use runtime::Timing;
pub use source::{
    FrameTransport, ImuFrameSourceConfig, ImuSource, MeasurementSource, NmeaSourceConfig, NmeaTransport,
    RecordingSource,
};

/// Every daemon and a probe of whether its config accepts a piece of TOML: the
/// daemons a misplaced key belongs to are named in its error.
pub const DAEMONS: [Owner; 7] = [
    Owner { daemon: "sinsd-imu", accepts: accepts::<Ingest<crate::ingest::Imu>> },
    Owner { daemon: "sinsd-gnss", accepts: accepts::<Ingest<crate::ingest::Gnss>> },
    Owner { daemon: "sinsd-log", accepts: accepts::<Ingest<crate::ingest::Log>> },
    Owner { daemon: "sinsd-integrator", accepts: accepts::<Integrator> },
    Owner { daemon: "sinsd-estimator", accepts: accepts::<Estimator> },
    Owner { daemon: "sinsd-supervisor", accepts: accepts::<Supervisor> },
    Owner { daemon: "sinsd-nmea-out", accepts: accepts::<NmeaOut> },
];

fn accepts<C: DeserializeOwned>(text: &str) -> Result<(), toml::de::Error> {
    toml::from_str::<C>(text).map(|_| ())
}

/// The top-level keys and tables every daemon config has.
#[derive(Debug, Clone, Copy)]
pub struct Common<'a> {
    /// Pacing.
    pub timing: Timing,
    /// Main-input silence after which the daemon reports its input stale [s].
    pub stall_timeout_s: f64,
    /// iceoryx2.
    pub ipc: &'a IpcConfig,
    /// Logging.
    pub log: &'a LogConfig,
}

/// One daemon's config file.
pub trait DaemonConfig: DeserializeOwned {
    /// The keys every daemon has.
    fn common(&self) -> Common<'_>;
    /// Check the values (after parsing); `file` names the file in errors.
    fn check(&self, _file: &Path) -> Result<(), ConfigError> {
        Ok(())
    }
}

/// Read `file` as the config of `daemon`: unknown keys are refused naming the
/// daemons that would accept them, then the values are checked.
pub fn load<C: DaemonConfig>(daemon: &'static str, file: &Path) -> Result<C, ConfigError> {
    let text = std::fs::read_to_string(file)
        .map_err(|source| ConfigError::Read { file: file.to_path_buf(), source })?;
    let others: Vec<Owner> = DAEMONS.into_iter().filter(|o| o.daemon != daemon).collect();
    let c: C = runtime::config::parse_daemon_toml(&text, file, daemon, &others)?;
    let common = c.common();
    if !(common.stall_timeout_s.is_finite() && common.stall_timeout_s > 0.0) {
        return Err(invalid(
            file,
            "stall_timeout_s",
            format!("{} is not a positive number of seconds", common.stall_timeout_s),
        ));
    }
    c.check(file)?;
    Ok(c)
}

/// A [`ConfigError::Invalid`].
pub(crate) fn invalid(file: &Path, key: &'static str, message: String) -> ConfigError {
    ConfigError::Invalid { file: file.to_path_buf(), key, message }
}

/// A path of the file `file`, relative to its directory.
#[must_use]
pub fn resolve(file: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() { p.to_path_buf() } else { file.parent().unwrap_or(Path::new(".")).join(p) }
}

/// Which external references the ship has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// A GNSS receiver (observation mode possible).
    #[serde(default = "yes")]
    pub gnss: bool,
    /// A water-speed log (autonomous mode possible).
    #[serde(default = "yes")]
    pub log: bool,
}

fn yes() -> bool {
    true
}

impl Default for Sensors {
    fn default() -> Self {
        Self { gnss: true, log: true }
    }
}

impl Sensors {
    /// Does the filter run: the one rule, [`RunConfig::filter_on`], on the
    /// sensors this ship has.
    #[must_use]
    pub fn filter_on(&self, nav: &RunConfig) -> bool {
        nav.filter_on(self.gnss, self.log)
    }
}

/// The navigation config named by `nav` (a path relative to `file`).
pub fn nav_config(file: &Path, nav: &Path) -> anyhow::Result<RunConfig> {
    Ok(RunConfig::from_file(&resolve(file, nav))?)
}

/// `state_file` applies in real time only: a lockstep replay is reproducible from
/// its configuration alone, and a resumed state would make it depend on the last run.
fn check_state_file(file: &Path, timing: Timing, state_file: Option<&PathBuf>) -> Result<(), ConfigError> {
    if timing.lockstep() && state_file.is_some() {
        return Err(invalid(
            file,
            "state_file",
            "applies in real time only (a lockstep replay starts from its configuration): \
             remove it or set timing = \"realtime\""
                .into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
