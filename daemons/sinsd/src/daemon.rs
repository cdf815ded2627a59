//! What every sinsd daemon does around its node: arguments, its own config file,
//! logging, then the runtime's [`runtime::Daemon`] (iceoryx2 node, signals,
//! health) and its loop; exit status 0 on a clean stop, 2 on a bad
//! configuration (the systemd units' `RestartPreventExitStatus=2`), 1 otherwise.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use iceoryx2::prelude::Node as IoxNode;
use runtime::{CommonArgs, Exit, Node, PortConfig, Schedule, Svc, Timing};

use crate::config::{self, DaemonConfig};

#[derive(Debug, Parser)]
#[command(version, about = "a sinsd daemon (see docs/daemons.md)")]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// A configuration error: exit status 2, which the systemd units list in
/// `RestartPreventExitStatus=` (restarting cannot fix a bad file).
#[derive(Debug, thiserror::Error)]
#[error("{0:#}")]
pub struct BadConfig(pub anyhow::Error);

/// A daemon's entry point: run daemon `name` with these arguments to its exit status.
pub type Body = fn(&'static str, &CommonArgs) -> ExitCode;

/// A running daemon: its config and the runtime's process parts.
#[derive(Debug)]
pub struct Daemon<C> {
    /// Daemon name (`sinsd-integrator`).
    pub name: &'static str,
    /// The parsed and checked config file.
    pub cfg: C,
    /// Where it was read from (paths in it are relative to its directory).
    pub file: PathBuf,
    /// iceoryx2 node, signals, systemd, health.
    pub rt: runtime::Daemon,
}

/// The `main` of a daemon binary: parse `--config`, run `body`.
pub fn main(name: &'static str, body: Body) -> ExitCode {
    let args = Args::parse();
    body(name, &args.common)
}

/// [`main`] with the arguments already parsed (`sinsctl daemon NAME --config F`).
pub fn main_with(name: &'static str, args: &CommonArgs, body: Body) -> ExitCode {
    body(name, args)
}

/// The body of daemon `name` (for multi-call use), or `None`.
#[must_use]
pub fn body(name: &str) -> Option<Body> {
    Some(match name {
        "sinsd-imu" => crate::ingest::body::<crate::ingest::Imu>,
        "sinsd-gnss" => crate::ingest::body::<crate::ingest::Gnss>,
        "sinsd-log" => crate::ingest::body::<crate::ingest::Log>,
        "sinsd-integrator" => crate::run::integrator::body,
        "sinsd-estimator" => crate::run::estimator::body,
        "sinsd-supervisor" => crate::run::supervisor::body,
        "sinsd-nmea-out" => crate::nmea_out::body,
        _ => return None,
    })
}

/// Run daemon `name` with config type `C`: load and check the file, start, then
/// `start` builds the node and serves it; stop with a last health report.
pub fn launch<C: DaemonConfig>(
    name: &'static str,
    args: &CommonArgs,
    start: fn(&mut Daemon<C>) -> anyhow::Result<()>,
) -> ExitCode {
    if let Err(e) = crate::system::launch::die_with_launcher() {
        eprintln!("{name}: {e:#}");
        return ExitCode::FAILURE;
    }
    let mut d = match Daemon::<C>::open(name, &args.config) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{name}: {e:#}");
            return status(&e);
        }
    };
    let result = start(&mut d);
    d.rt.stop(result.as_ref().err().map(|e| format!("{e:#}")).as_deref());
    match result {
        Ok(()) => {
            tracing::info!("stopped");
            ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!("{e:#}");
            eprintln!("{name}: {e:#}");
            status(&e)
        }
    }
}

fn status(e: &anyhow::Error) -> ExitCode {
    if e.is::<BadConfig>() { ExitCode::from(2) } else { ExitCode::FAILURE }
}

impl<C: DaemonConfig> Daemon<C> {
    fn open(name: &'static str, file: &Path) -> anyhow::Result<Self> {
        let cfg: C = config::load(name, file).map_err(|e| BadConfig(e.into()))?;
        let common = cfg.common();
        runtime::logging::init(common.log, name).map_err(|e| BadConfig(e.into()))?;
        let iox = common.ipc.iceoryx2(file).map_err(|e| BadConfig(e.into()))?;
        tracing::info!(
            config = %file.display(),
            root = %iox.global.root_path(),
            prefix = %iox.global.prefix,
            timing = ?common.timing,
            "starting"
        );
        let rt = runtime::Daemon::start(name, &iox)?;
        Ok(Self { name, cfg, file: file.to_path_buf(), rt })
    }

    /// The iceoryx2 node, to create ports on.
    #[must_use]
    pub fn node(&self) -> &IoxNode<Svc> {
        self.rt.node()
    }

    /// Pacing.
    #[must_use]
    pub fn timing(&self) -> Timing {
        self.cfg.common().timing
    }

    /// Lockstep?
    #[must_use]
    pub fn lockstep(&self) -> bool {
        self.timing().lockstep()
    }

    /// The port settings of the data topics for this timing mode.
    #[must_use]
    pub fn ports(&self) -> PortConfig {
        self.timing().ports()
    }

    /// A path of the config file, relative to the file's directory.
    #[must_use]
    pub fn resolve(&self, p: &Path) -> PathBuf {
        config::resolve(&self.file, p)
    }

    /// Serve `node` in the runtime's loop until it stops or a stop signal arrives.
    pub fn serve<'p, N: Node<'p, Error = anyhow::Error>>(&mut self, node: &mut N) -> anyhow::Result<Exit> {
        let common = self.cfg.common();
        let schedule = Schedule {
            timing: common.timing,
            stall_timeout: Duration::from_secs_f64(common.stall_timeout_s),
        };
        self.rt.serve(node, schedule)
    }
}
