//! The config struct of each daemon. serde's `flatten` does not work together
//! with `deny_unknown_fields`, so each struct lists the common keys itself and
//! returns them as [`Common`].

use std::path::{Path, PathBuf};

use runtime::{ConfigError, IpcConfig, LogConfig};
use serde::Deserialize;

use super::{Common, DaemonConfig, Sensors, Timing, check_state_file, invalid};
use crate::ingest::Stream;
use crate::nmea_out::OutputConfig;
use crate::run::advisor::AdvisorConfig;

fn default_stall() -> f64 {
    1.0
}

/// `sinsd-imu`, `sinsd-gnss`, `sinsd-log`: where stream `S` comes from.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, bound = "")]
pub struct Ingest<S: Stream> {
    /// Pacing.
    #[serde(default)]
    pub timing: Timing,
    /// Source silence after which the daemon reports its input stale [s].
    #[serde(default = "default_stall")]
    pub stall_timeout_s: f64,
    /// iceoryx2.
    #[serde(default)]
    pub ipc: IpcConfig,
    /// Logging.
    #[serde(default)]
    pub log: LogConfig,
    /// The source (required).
    pub source: S::Source,
}

impl<S: Stream> DaemonConfig for Ingest<S> {
    fn common(&self) -> Common<'_> {
        Common { timing: self.timing, stall_timeout_s: self.stall_timeout_s, ipc: &self.ipc, log: &self.log }
    }
    fn check(&self, file: &Path) -> Result<(), ConfigError> {
        S::check_source(&self.source, self.timing, file)
    }
}

/// `sinsd-integrator`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Integrator {
    /// Pacing.
    #[serde(default)]
    pub timing: Timing,
    /// IMU silence after which the daemon reports its input stale [s].
    #[serde(default = "default_stall")]
    pub stall_timeout_s: f64,
    /// iceoryx2.
    #[serde(default)]
    pub ipc: IpcConfig,
    /// Logging.
    #[serde(default)]
    pub log: LogConfig,
    /// The navigation config (relative to this file).
    pub nav: PathBuf,
    /// The solution and sensor compensation a restart resumes from (real time).
    #[serde(default)]
    pub state_file: Option<PathBuf>,
    /// References present.
    #[serde(default)]
    pub sensors: Sensors,
}

impl DaemonConfig for Integrator {
    fn common(&self) -> Common<'_> {
        Common { timing: self.timing, stall_timeout_s: self.stall_timeout_s, ipc: &self.ipc, log: &self.log }
    }
    fn check(&self, file: &Path) -> Result<(), ConfigError> {
        check_state_file(file, self.timing, self.state_file.as_ref())
    }
}

/// `sinsd-estimator`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Estimator {
    /// Pacing.
    #[serde(default)]
    pub timing: Timing,
    /// Filter-epoch silence after which the daemon reports its input stale [s].
    #[serde(default = "default_stall")]
    pub stall_timeout_s: f64,
    /// iceoryx2.
    #[serde(default)]
    pub ipc: IpcConfig,
    /// Logging.
    #[serde(default)]
    pub log: LogConfig,
    /// The navigation config (relative to this file).
    pub nav: PathBuf,
    /// The estimate and covariance a restart resumes from (real time).
    #[serde(default)]
    pub state_file: Option<PathBuf>,
    /// References present.
    #[serde(default)]
    pub sensors: Sensors,
}

impl DaemonConfig for Estimator {
    fn common(&self) -> Common<'_> {
        Common { timing: self.timing, stall_timeout_s: self.stall_timeout_s, ipc: &self.ipc, log: &self.log }
    }
    fn check(&self, file: &Path) -> Result<(), ConfigError> {
        check_state_file(file, self.timing, self.state_file.as_ref())
    }
}

/// `sinsd-supervisor`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Supervisor {
    /// Pacing.
    #[serde(default)]
    pub timing: Timing,
    /// NavState silence after which the daemon reports its input stale [s].
    #[serde(default = "default_stall")]
    pub stall_timeout_s: f64,
    /// iceoryx2.
    #[serde(default)]
    pub ipc: IpcConfig,
    /// Logging.
    #[serde(default)]
    pub log: LogConfig,
    /// The navigation config (relative to this file).
    pub nav: PathBuf,
    /// The maneuver advisor (docs/advisor.md).
    #[serde(default)]
    pub advisor: AdvisorConfig,
}

impl DaemonConfig for Supervisor {
    fn common(&self) -> Common<'_> {
        Common { timing: self.timing, stall_timeout_s: self.stall_timeout_s, ipc: &self.ipc, log: &self.log }
    }
    fn check(&self, file: &Path) -> Result<(), ConfigError> {
        self.advisor.validate().map_err(|(key, message)| invalid(file, key, message))
    }
}

/// `sinsd-nmea-out`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NmeaOut {
    /// Pacing.
    #[serde(default)]
    pub timing: Timing,
    /// NavState silence after which the daemon reports its input stale [s].
    #[serde(default = "default_stall")]
    pub stall_timeout_s: f64,
    /// iceoryx2.
    #[serde(default)]
    pub ipc: IpcConfig,
    /// Logging.
    #[serde(default)]
    pub log: LogConfig,
    /// The sentences, rates and outputs (required).
    pub output: OutputConfig,
}

impl DaemonConfig for NmeaOut {
    fn common(&self) -> Common<'_> {
        Common { timing: self.timing, stall_timeout_s: self.stall_timeout_s, ipc: &self.ipc, log: &self.log }
    }
    fn check(&self, file: &Path) -> Result<(), ConfigError> {
        self.output.check().map_err(|(key, message)| invalid(file, key, message))
    }
}
