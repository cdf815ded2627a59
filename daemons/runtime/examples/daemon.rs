//! What a sinsd daemon looks like with the runtime: a [`Node`] (here: count the
//! IMU samples and report the latest one's time) served by [`Daemon::serve`],
//! which owns the rest: health at 1 Hz, the stale flag, SIGHUP, SIGTERM, the
//! systemd watchdog and the last report when it stops.
//! Run: `cargo run -p runtime --example daemon -- --config daemon.toml` with a file
//! holding e.g. `stall_timeout_s = 0.5` (and optionally `[ipc]` / `[log]`).

use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use runtime::{CommonArgs, Cx, Daemon, Exit, Flow, Inputs, IpcConfig, LogConfig, Node, Schedule, Totals};
use runtime::{PortConfig, Subscriber, Timing, load_toml};
use shared_types::messages::ImuSample;

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct DaemonToml {
    #[serde(default)]
    ipc: IpcConfig,
    #[serde(default)]
    log: LogConfig,
    /// IMU silence after which the input counts as stalled [s].
    stall_timeout_s: f64,
}

#[derive(Debug, Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// The node: its port lives outside it, the loop waits on the port's listener.
struct Example<'p> {
    imu: &'p Subscriber<ImuSample>,
    received: u64,
}

impl<'p> Node<'p> for Example<'p> {
    type Error = anyhow::Error;

    fn inputs(&self) -> Inputs<'p> {
        Inputs::Ports(vec![self.imu])
    }

    fn status(&self) -> String {
        "waiting for IMU samples".to_string()
    }

    fn on_input(&mut self, _input: usize, cx: &mut Cx<'_>) -> anyhow::Result<Flow> {
        let n = self.imu.drain(|s| cx.health.set_latest_input_time(s.header.sensor_time_ns))?;
        self.received += n as u64;
        Ok(Flow::Continue)
    }

    fn totals(&self) -> Totals {
        Totals { inputs: self.received, drops: self.imu.drops(), ..Totals::default() }
    }
}

fn run() -> anyhow::Result<Exit> {
    let args = Args::parse();
    let cfg: DaemonToml = load_toml(&args.common.config)?;
    runtime::logging::init(&cfg.log, "sinsd-example")?;
    let mut daemon = Daemon::start("sinsd-example", &cfg.ipc.iceoryx2(&args.common.config)?)?;
    let imu = Subscriber::<ImuSample>::create(daemon.node(), &PortConfig::realtime())?;
    let schedule = Schedule {
        timing: Timing::Realtime,
        stall_timeout: Duration::try_from_secs_f64(cfg.stall_timeout_s)?,
    };
    let exit = daemon.serve(&mut Example { imu: &imu, received: 0 }, schedule);
    daemon.stop(exit.as_ref().err().map(|e| format!("{e:#}")).as_deref());
    exit
}

fn main() -> ExitCode {
    match run() {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sinsd-example: {e:#}");
            ExitCode::FAILURE
        }
    }
}
