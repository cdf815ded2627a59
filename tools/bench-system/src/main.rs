//! `sinsd-bench`: system benchmarks of the six sinsd daemons (docs/benchmarks.md,
//! "The daemons").
//!
//! * `latency`: IMU sample published → attitude received, two hops, real time at
//!   100 Hz, against a bare iceoryx2 two-hop path in the same run; filter on/off.
//! * `resources`: CPU and memory per daemon at 100 Hz.
//! * `throughput`: lockstep system vs in-process `sinsctl run`, paper case.
//! * `targets`: rounds of the three, the medians against every target of
//!   issue 19, with `uptime` before and after.
//!
//! Every run uses its own iceoryx2 prefixes, removes what they leave in shared
//! memory and lists anything that is still there. Results go to
//! `OUT/{latency,resources,throughput}.{json,md}` (default OUT: target/bench-system).

mod common;
mod latency;
mod probe;
mod resources;
mod targets;
mod throughput;
mod web;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

#[derive(Debug, Parser)]
#[command(name = "sinsd-bench", about = "System benchmarks of the sinsd daemons")]
struct Cli {
    /// Work and result directory.
    #[arg(long, global = true, default_value = "target/bench-system")]
    out: PathBuf,
    /// Directory of the sinsd-* binaries (default: beside this executable; build
    /// them with `cargo build --release -p sinsd -p sinsctl`).
    #[arg(long, global = true)]
    bin_dir: Option<PathBuf>,
    /// Run the daemons as `sinsd-bench daemon NAME --config F` (the same daemon
    /// bodies, linked into this binary): one release link instead of seven, for
    /// experiments on a busy build machine. Not with `--bin-dir`.
    #[arg(long, global = true, conflicts_with = "bin_dir")]
    multi_call: bool,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum VariantArg {
    FilterOn,
    FilterOff,
    /// filter-on with sinsd-web and 50 SSE clients.
    FilterOnWeb50,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Latency IMU → attitude (two hops) vs a bare iceoryx2 two-hop path.
    Latency {
        /// IMU samples per variant (100 Hz: 100000 = 1000 s of real time each).
        #[arg(long, default_value_t = 100_000)]
        samples: u64,
        /// Blocks per variant; the variants alternate block by block.
        #[arg(long, default_value_t = 4)]
        blocks: u32,
        /// Busy-looping threads in the bench during the measurement (extra CPU load).
        #[arg(long, default_value_t = 0)]
        load_threads: u32,
        /// Variants (default: both).
        #[arg(long, value_enum, value_delimiter = ',', default_values_t = [VariantArg::FilterOn, VariantArg::FilterOff])]
        variants: Vec<VariantArg>,
    },
    /// CPU and memory of each daemon at 100 Hz real time.
    Resources {
        /// Measurement window [s].
        #[arg(long, default_value_t = 60)]
        seconds: u64,
    },
    /// Lockstep system vs in-process throughput on the paper case.
    Throughput {
        /// Hours of the paper case.
        #[arg(long, default_value_t = 8.0)]
        hours: f64,
        /// Runs per path (the median is reported).
        #[arg(long, default_value_t = 3)]
        runs: u32,
        /// Skip the binary-recording runs.
        #[arg(long)]
        no_binary: bool,
    },
    /// Every target in one command: rounds of resources, latency and throughput,
    /// medians against the targets, `uptime` before and after (`targets.md`).
    Targets {
        /// Rounds (medians over them; ≥ 3 for a verdict).
        #[arg(long, default_value_t = 3)]
        rounds: u32,
        /// Resources window per round [s].
        #[arg(long, default_value_t = 30)]
        seconds: u64,
        /// Latency samples per variant per round (100 Hz: 6000 = 60 s).
        #[arg(long, default_value_t = 6000)]
        samples: u64,
        /// Hours of the paper case for the throughput (the requirement: 8).
        #[arg(long, default_value_t = 8.0)]
        hours: f64,
        /// Skip the binary-recording throughput runs.
        #[arg(long)]
        no_binary: bool,
    },
    /// Remove what runs with these iceoryx2 prefixes left (dead nodes' resources,
    /// the global segment) and list what is still there.
    Cleanup {
        /// Prefixes (e.g. `sinsd_blat_9269_0_`).
        #[arg(required = true)]
        prefixes: Vec<String>,
    },
    /// A sinsd daemon body (`--multi-call`; what `sinsctl daemon` does).
    #[command(hide = true)]
    Daemon {
        /// `sinsd-imu`, `sinsd-integrator`, ...
        name: String,
        #[command(flatten)]
        common: runtime::CommonArgs,
    },
    /// The middle of the bare two-hop path (started by `latency`).
    #[command(hide = true)]
    Relay {
        /// iceoryx2 prefix.
        #[arg(long)]
        prefix: String,
        /// What the process does.
        #[arg(long, value_enum)]
        stage: probe::Stage,
        /// `forward`: subscribers to wait for on the output before subscribing.
        #[arg(long, default_value_t = 0)]
        wait_subscribers: usize,
    },
}

/// `sinsd-bench daemon NAME --config F`: the daemon's exit status.
fn daemon(name: &str, common: &runtime::CommonArgs) -> ExitCode {
    let Some(body) = sinsd::daemon::body(name) else {
        eprintln!("sinsd-bench: no daemon named {name:?}");
        return ExitCode::from(2);
    };
    // `main_with` names the daemon for its whole life (logs, node, health).
    let Some(&name) = sinsd::system::launch::DAEMONS.iter().find(|d| **d == name) else {
        eprintln!("sinsd-bench: no daemon named {name:?}");
        return ExitCode::from(2);
    };
    sinsd::daemon::main_with(name, common, body)
}

fn run(cli: Cli) -> anyhow::Result<()> {
    if let Cmd::Relay { prefix, stage, wait_subscribers } = &cli.cmd {
        return probe::relay(prefix, *stage, *wait_subscribers);
    }
    if let Cmd::Cleanup { prefixes } = &cli.cmd {
        return common::cleanup(prefixes);
    }
    let command = if cli.multi_call {
        sinsd::system::launch::DaemonCommand::MultiCall(std::env::current_exe()?)
    } else {
        common::daemon_command(cli.bin_dir.as_deref())?
    };
    std::fs::create_dir_all(&cli.out)?;
    let out = std::path::absolute(&cli.out)?;
    match cli.cmd {
        Cmd::Latency { samples, blocks, load_threads, variants } => latency::run(&latency::Args {
            samples,
            blocks,
            load_threads,
            variants: variants
                .into_iter()
                .map(|v| match v {
                    VariantArg::FilterOn => latency::Variant::FilterOn,
                    VariantArg::FilterOff => latency::Variant::FilterOff,
                    VariantArg::FilterOnWeb50 => latency::Variant::Web50,
                })
                .collect(),
            out,
            command,
        })
        .map(|_| ()),
        Cmd::Resources { seconds } => resources::run(&resources::Args { seconds, out, command }).map(|_| ()),
        Cmd::Throughput { hours, runs, no_binary } => {
            throughput::run(&throughput::Args { hours, runs, binary: !no_binary, out, command }).map(|_| ())
        }
        Cmd::Targets { rounds, seconds, samples, hours, no_binary } => {
            targets::run(&targets::Args { rounds, seconds, samples, hours, binary: !no_binary, out, command })
        }
        Cmd::Relay { .. } | Cmd::Cleanup { .. } | Cmd::Daemon { .. } => Ok(()),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Cmd::Daemon { name, common } = &cli.cmd {
        return daemon(name, common);
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sinsd-bench: {e:#}");
            ExitCode::FAILURE
        }
    }
}
