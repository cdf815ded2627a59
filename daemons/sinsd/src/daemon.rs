//! What every sinsd daemon does around its node: arguments, config, logging, the
//! iceoryx2 node (after dead-node cleanup), signals, health reports, readiness and,
//! in lockstep, the start-up handshake.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use iceoryx2::prelude::Node;
use runtime::{CommonArgs, HealthReporter, Input, PortConfig, Publisher, Signals, Svc, Systemd, create_node};
use shared_types::messages::Health;

use crate::config::{DaemonConfig, Timing};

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

/// The common state of a running daemon.
#[derive(Debug)]
pub struct Daemon {
    /// Daemon name (`sinsd-integrator`).
    pub name: &'static str,
    /// The parsed config file.
    pub cfg: DaemonConfig,
    /// The iceoryx2 node.
    pub node: Node<Svc>,
    /// Stop / reload requests.
    pub signals: Signals,
    /// sd_notify.
    pub systemd: Systemd,
    /// Health counters and their periodic report.
    pub reporter: Reporter,
}

/// The health counters and their 1 Hz publisher (a field of its own so that a
/// loop callback can update it while the loop borrows the signals).
#[derive(Debug)]
pub struct Reporter {
    /// The counters.
    pub health: HealthReporter,
    out: Publisher<Health>,
    last: Instant,
}

impl Reporter {
    /// Publish a health report if a second has passed (call on every loop tick).
    pub fn tick(&mut self) {
        if self.last.elapsed() >= Duration::from_secs(1) {
            self.publish();
        }
    }

    /// Publish a health report now.
    pub fn publish(&mut self) {
        self.last = Instant::now();
        if let Err(e) = self.health.publish(&self.out) {
            tracing::warn!("health report: {e}");
        }
    }
}

/// Run `body` as daemon `name`: exit status 0 on a clean stop, 2 on a bad
/// configuration, 1 on any other error (logged).
pub fn main(name: &'static str, body: impl FnOnce(&mut Daemon) -> anyhow::Result<()>) -> ExitCode {
    let args = Args::parse();
    main_with(name, &args.common, body)
}

/// [`main`] with the arguments already parsed (`sinsctl daemon NAME --config F`).
pub fn main_with(
    name: &'static str,
    args: &CommonArgs,
    body: impl FnOnce(&mut Daemon) -> anyhow::Result<()>,
) -> ExitCode {
    let mut d = match Daemon::start(name, args) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{name}: {e:#}");
            return if e.is::<BadConfig>() { ExitCode::from(2) } else { ExitCode::FAILURE };
        }
    };
    let result = body(&mut d);
    d.systemd.stopping();
    d.reporter.health.set_flag(Health::STOPPING, true);
    if let Err(e) = &result {
        d.reporter.health.error(1, &format!("{e:#}"));
    }
    d.reporter.publish();
    match result {
        Ok(()) => {
            tracing::info!("stopped");
            ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!("{e:#}");
            eprintln!("{name}: {e:#}");
            if e.is::<BadConfig>() { ExitCode::from(2) } else { ExitCode::FAILURE }
        }
    }
}

/// The body of daemon `name` (for multi-call use), or `None`.
#[must_use]
pub fn body(name: &str) -> Option<fn(&mut Daemon) -> anyhow::Result<()>> {
    Some(match name {
        "sinsd-imu" => crate::ingest::run::<crate::ingest::Imu>,
        "sinsd-gnss" => crate::ingest::run::<crate::ingest::Gnss>,
        "sinsd-log" => crate::ingest::run::<crate::ingest::Log>,
        "sinsd-integrator" => crate::run::integrator::run,
        "sinsd-estimator" => crate::run::estimator::run,
        "sinsd-supervisor" => crate::run::supervisor::run,
        _ => return None,
    })
}

impl Daemon {
    fn start(name: &'static str, args: &CommonArgs) -> anyhow::Result<Self> {
        let cfg = DaemonConfig::load(&args.config).map_err(|e| BadConfig(e.into()))?;
        runtime::logging::init(&cfg.log, name).map_err(|e| BadConfig(e.into()))?;
        let iox = cfg.ipc.iceoryx2(&args.config).map_err(|e| BadConfig(e.into()))?;
        tracing::info!(
            config = %args.config.display(),
            root = %iox.global.root_path(),
            prefix = %iox.global.prefix,
            timing = ?cfg.timing,
            "starting"
        );
        let (node, cleanup) = create_node(name, &iox)?;
        if cleanup.removed > 0 || cleanup.failed > 0 {
            tracing::warn!(removed = cleanup.removed, failed = cleanup.failed, "dead nodes cleaned up");
        }
        let signals = Signals::register()?;
        let health_out = Publisher::<Health>::create(&node, &PortConfig::realtime())?;
        Ok(Self {
            name,
            reporter: Reporter { health: HealthReporter::new(name)?, out: health_out, last: Instant::now() },
            cfg,
            node,
            signals,
            systemd: Systemd::from_env(),
        })
    }

    /// Lockstep?
    #[must_use]
    pub fn lockstep(&self) -> bool {
        self.cfg.timing == Timing::Lockstep
    }

    /// The loop tick: health reports and the safety net for samples that arrived
    /// without a wake-up (runtime `EventLoop`). Every lockstep publisher notifies
    /// before its daemon waits, so the net is for a lost wake-up only, and 10 ms
    /// bounds what one costs a replay that runs flat out. A 1 ms tick woke each of
    /// the six lockstep daemons 1000 times a second, ≈ 50 µs of CPU each time
    /// (docs/benchmarks.md), about a third of one of the two cores.
    #[must_use]
    pub fn tick_period(&self) -> Duration {
        match self.cfg.timing {
            // Health goes out once a second (every 1.0–1.25 s); each tick is a
            // wake-up, 30–65 µs of CPU on the target VM (docs/benchmarks.md).
            Timing::Realtime => Duration::from_millis(250),
            Timing::Lockstep => Duration::from_millis(10),
        }
    }

    /// The state file, in real time only (a lockstep replay is reproducible from
    /// its configuration alone).
    #[must_use]
    pub fn state_file(&self) -> Option<std::path::PathBuf> {
        match self.cfg.timing {
            Timing::Realtime => self.cfg.state_file.as_ref().map(|p| self.cfg.resolve(p)),
            Timing::Lockstep => None,
        }
    }

    /// How long the loop polls before it blocks (runtime `LoopOptions::spin`):
    /// lockstep only, where every filter epoch is a round trip through three
    /// processes; real time blocks at once (the CPU budget is 2 % of a core).
    #[must_use]
    pub fn spin(&self) -> Option<Duration> {
        match self.cfg.timing {
            Timing::Realtime => None,
            Timing::Lockstep => Some(Duration::from_micros(300)),
        }
    }

    /// The port settings of the data topics for this timing mode.
    #[must_use]
    pub fn ports(&self) -> PortConfig {
        match self.cfg.timing {
            Timing::Realtime => PortConfig::realtime(),
            Timing::Lockstep => PortConfig::lockstep(),
        }
    }

    /// In lockstep, wait until every input has a publisher and connect to it, so
    /// that back-pressure holds from the first message (runtime `Subscriber::connect`).
    /// Returns `false` if a stop signal came first. In real time, connect to what
    /// exists and return at once (late publishers are picked up on receive).
    pub fn handshake(&self, inputs: &[&dyn Input]) -> anyhow::Result<bool> {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let mut missing = Vec::new();
            for i in inputs {
                if i.publishers() > 0 {
                    i.connect()?;
                } else {
                    missing.push(i.service());
                }
            }
            if missing.is_empty() || !self.lockstep() {
                return Ok(true);
            }
            if self.signals.take().stop {
                return Ok(false);
            }
            if Instant::now() > deadline {
                anyhow::bail!("lockstep: no publisher on {} after 60 s", missing.join(", "));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Report readiness: sd_notify READY and a first health message.
    pub fn ready(&mut self, status: &str) {
        self.systemd.ready(status);
        tracing::info!("{status}");
        self.reporter.publish();
    }
}
