//! What a sinsd daemon's `main` looks like with the runtime: subscribe to the IMU
//! samples, report health at 1 Hz, reload on SIGHUP, exit cleanly on SIGTERM.
//! Run: `cargo run -p runtime --example daemon -- --config daemon.toml` with a file
//! holding e.g. `stall_timeout_s = 0.5` (and optionally `[ipc]` / `[log]`).

use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use runtime::event_loop::Input;
use runtime::{CommonArgs, EventLoop, Exit, Flow, HealthReporter, IpcConfig, LogConfig, LoopOptions};
use runtime::{PortConfig, Publisher, Signals, Subscriber, Systemd, Wake, create_node, load_toml};
use shared_types::messages::{Health, ImuSample};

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

fn run() -> anyhow::Result<Exit> {
    let args = Args::parse();
    let cfg: DaemonToml = load_toml(&args.common.config)?;
    runtime::logging::init(&cfg.log, "sinsd-example")?;
    let (node, _cleanup) = create_node("sinsd-example", &cfg.ipc.iceoryx2(&args.common.config)?)?;
    let signals = Signals::register()?;
    let imu = Subscriber::<ImuSample>::create(&node, &PortConfig::realtime())?;
    let health_out = Publisher::<Health>::create(&node, &PortConfig::realtime())?;
    let mut health = HealthReporter::new("sinsd-example")?;
    let systemd = Systemd::from_env();
    systemd.ready("waiting for IMU samples");

    let stall = Duration::try_from_secs_f64(cfg.stall_timeout_s)?;
    let ev = EventLoop::new(LoopOptions {
        stall_timeout: Some(stall),
        tick: Some(Duration::from_secs(1)),
        ..LoopOptions::default()
    })?;
    let inputs: [&dyn Input; 1] = [&imu];
    let exit = ev.run(&inputs, Some(&signals), &systemd, |wake| {
        match wake {
            Wake::Input(_) => match imu.drain(|s| health.set_latest_input_time(s.header.sensor_time_ns)) {
                Ok(n) => {
                    health.inputs(n as u64);
                    health.set_flag(Health::INPUT_STALE, false);
                }
                Err(e) => health.error(1, &e.to_string()),
            },
            Wake::Stalled(_) => health.set_flag(Health::INPUT_STALE, true),
            Wake::Reload => tracing::info!("nothing to reload in this example"),
            Wake::Tick => {
                health.set_drops(imu.drops());
                if let Err(e) = health.publish(&health_out) {
                    tracing::warn!("{e}");
                }
            }
        }
        Flow::Continue
    })?;
    systemd.stopping();
    health.set_flag(Health::STOPPING, true);
    health.publish(&health_out)?;
    Ok(exit)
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
