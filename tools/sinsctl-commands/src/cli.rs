//! Command-line definitions (clap) and the entry point. Exit codes: 0 success,
//! 1 runtime failure (bad input data, I/O), 2 usage or configuration error.

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

/// sinsd command line: simulate recordings, run the navigation in-process, report accuracy.
#[derive(Debug, Parser)]
#[command(name = "sinsctl", version, about)]
pub struct Cli {
    /// Log filter (tracing EnvFilter syntax), e.g. `info`, `sinsctl=debug`.
    #[arg(long, global = true, default_value = "info")]
    pub log: String,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate a ship and its sensors from a scenario file into a recording directory.
    Simulate {
        /// Scenario TOML (see tools/sim/README.md); without it the paper's case.
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Output recording directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run the navigation in-process on a recording directory.
    Run {
        /// Recording directory (imu.csv, optional gnss.csv and log.csv).
        dir: PathBuf,
        /// nav.toml (default: DIR/nav.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory for nav.csv, estimates.csv, events.csv.
        #[arg(long)]
        out: PathBuf,
    },
    /// Which turn, when, buys how much accuracy (docs/advisor.md): predict the 1σ of
    /// heading, drifts and biases after no turn and ±30/60/90/135/180° turns, rank
    /// them by the RMS heading σ over the horizon, print a table.
    Advise {
        /// nav.toml of the run (filter, detector, window; `[initial]` position,
        /// heading and speed unless overridden).
        #[arg(long)]
        config: PathBuf,
        /// Decision time since the start [h].
        #[arg(long, default_value_t = 2.0)]
        time_h: f64,
        /// GNSS for this long from the start, then the log [h].
        #[arg(long, default_value_t = 0.3)]
        gnss_h: f64,
        /// Heading at the decision [deg] (default `[initial] heading_deg`).
        #[arg(long)]
        heading_deg: Option<f64>,
        /// Speed through the water [m/s] (default the `[initial]` speed).
        #[arg(long)]
        speed_mps: Option<f64>,
        /// Turn rate of the candidates [deg/s].
        #[arg(long, default_value_t = 1.0)]
        rate_dps: f64,
        /// Delays of the candidate turns [min], comma separated.
        #[arg(long, value_delimiter = ',', default_value = "0")]
        delay_min: Vec<f64>,
        /// Prediction and scoring horizon [h].
        #[arg(long, default_value_t = 6.0)]
        horizon_h: f64,
        /// RMS of the ship's yaw oscillation about its course [deg] (the paper's 1° yaw: 0.71).
        #[arg(long, default_value_t = 0.0)]
        yaw_rms_deg: f64,
        /// Predict with GNSS over the horizon instead of the log.
        #[arg(long)]
        gnss: bool,
        /// Write the predicted σ curves as PNG into this directory.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Start from a system's state files instead of config + time: the
        /// estimator's and the integrator's `state_file` (in that order).
        #[arg(long, num_args = 2, value_names = ["ESTIMATOR_STATE", "INTEGRATOR_STATE"])]
        state: Option<Vec<PathBuf>>,
    },
    /// Report on a run: tables and plots in OUTDIR/report. Without --truth (real
    /// data): attitude and σ, modes and turns, GNSS − INS, rejected measurements,
    /// events; with --truth the errors against the simulator's truth.
    Report {
        /// The run's output directory.
        out_dir: PathBuf,
        /// The recording directory holding truth.csv and truth_sensors.csv.
        #[arg(long)]
        truth: Option<PathBuf>,
        /// The recording directory whose gnss.csv is compared with the solution
        /// (report without truth).
        #[arg(long)]
        recording: Option<PathBuf>,
    },
    /// Convert a recording between CSV and the binary `.sinsrec` format (docs/formats.md).
    Convert {
        /// Input recording directory.
        dir: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Target format: `binary` (imu/gnss/log.csv → .sinsrec) or `csv` (the reverse).
        #[arg(long, value_parser = ["binary", "csv"])]
        to: String,
    },
    /// End to end: simulate the paper's case (or a scenario, or take a recording),
    /// navigate it with the six daemons over iceoryx2 (lockstep, as fast as
    /// possible, by default), report accuracy with vs without maneuver estimation.
    Demo {
        /// Working directory for the recording, the run and the report.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// Length of the simulated voyage [h] (the turn is at 2 h).
        #[arg(long, default_value_t = 8.0)]
        hours: f64,
        /// Simulate this scenario instead of the paper's case.
        #[arg(long, conflicts_with = "recording")]
        scenario: Option<PathBuf>,
        /// Navigate this recording instead of simulating.
        #[arg(long)]
        recording: Option<PathBuf>,
        /// nav.toml (default: the recording's).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Lockstep replay as fast as possible (the default).
        #[arg(long, conflicts_with_all = ["speed", "in_process"])]
        lockstep: bool,
        /// Real time, the recording replayed at N× speed.
        #[arg(long, conflicts_with = "in_process")]
        speed: Option<f64>,
        /// No daemons: navigate in process (`sinsctl run`).
        #[arg(long)]
        in_process: bool,
        /// Serve the status page at http://ADDR/ while the daemons run (with
        /// --speed), e.g. `--web 127.0.0.1:8080`.
        #[arg(long, value_name = "ADDR")]
        web: Option<String>,
    },
    /// Publish a recording into a running system (the ingest daemons with
    /// `[source] kind = "inject"`).
    Replay {
        /// Recording directory (CSV or binary).
        dir: PathBuf,
        /// Speed: 1 = real time, N = N× faster, `max` = as fast as the system takes it.
        #[arg(long, default_value = "1")]
        speed: String,
        /// Lockstep back-pressure (the daemons must run with `timing = "lockstep"`).
        #[arg(long)]
        lockstep: bool,
        /// iceoryx2 prefix of the system (its daemons' `[ipc] prefix`).
        #[arg(long)]
        prefix: Option<String>,
        /// iceoryx2 config file of the system (its daemons' `[ipc] iceoryx2_config`).
        #[arg(long)]
        iceoryx2_config: Option<PathBuf>,
    },
    /// Show the running daemons from their health reports (1 Hz): pid, uptime,
    /// rates, drops, gate rejections, flags, last error; the expected daemons that
    /// did not report; dead iceoryx2 nodes. Exit 0 if all six report without a
    /// stale/stopping/degraded flag, 1 otherwise.
    Status {
        /// iceoryx2 prefix of the system (its daemons' `[ipc] prefix`).
        #[arg(long)]
        prefix: Option<String>,
        /// iceoryx2 config file of the system (its daemons' `[ipc] iceoryx2_config`).
        #[arg(long)]
        iceoryx2_config: Option<PathBuf>,
        /// How long to listen [s] (at least one report period, 1 s).
        #[arg(long, default_value_t = 2.5, value_parser = crate::status::parse_wait_s)]
        wait_s: f64,
    },
    /// Print the navigation solution (NavState) of a running real-time system:
    /// attitude, rates, position, speed, 1σ heading, mode, validity. Ctrl-C stops.
    Monitor {
        /// iceoryx2 prefix of the system (its daemons' `[ipc] prefix`).
        #[arg(long)]
        prefix: Option<String>,
        /// iceoryx2 config file of the system (its daemons' `[ipc] iceoryx2_config`).
        #[arg(long)]
        iceoryx2_config: Option<PathBuf>,
        /// Lines per second.
        #[arg(long, default_value_t = 1.0, value_parser = crate::monitor::parse_rate_hz)]
        rate_hz: f64,
        /// Stop after N lines.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        count: Option<u64>,
    },
    /// Record the sensor streams of a running real-time system (what the ingest
    /// daemons publish) into a binary recording directory that `sinsctl run` reads.
    /// Stops at Ctrl-C/SIGTERM, after --seconds, or at the end of the IMU stream.
    Record {
        /// Output directory (new or without a recording in it).
        #[arg(long)]
        out: PathBuf,
        /// iceoryx2 prefix of the system (its daemons' `[ipc] prefix`).
        #[arg(long)]
        prefix: Option<String>,
        /// iceoryx2 config file of the system (its daemons' `[ipc] iceoryx2_config`).
        #[arg(long)]
        iceoryx2_config: Option<PathBuf>,
        /// Also export imu.csv, gnss.csv, log.csv at the end.
        #[arg(long)]
        csv: bool,
        /// Stop after this many seconds.
        #[arg(long, value_parser = crate::record::parse_seconds)]
        seconds: Option<f64>,
    },
    /// Convert an NMEA 0183 log (GNSS and/or log sentences, one per line, optionally
    /// prefixed by a receipt time) into gnss.csv / log.csv for `sinsctl run`
    /// (docs/nmea.md).
    ImportNmea {
        /// The NMEA log file.
        file: PathBuf,
        /// Output recording directory (gnss.csv, log.csv; existing ones are not overwritten).
        #[arg(long)]
        out: PathBuf,
        /// Clock of the times written: `receipt` (the line prefixes), `utc` (the
        /// sentences' UTC), `auto` (receipt if the first sentence line has a prefix).
        #[arg(long, default_value = "auto", value_parser = ["auto", "receipt", "utc"])]
        time: String,
        /// GNSS latency subtracted from receipt times [s].
        #[arg(long, default_value_t = 0.0)]
        gnss_latency_s: f64,
        /// Log latency subtracted from receipt times [s].
        #[arg(long, default_value_t = 0.0)]
        log_latency_s: f64,
        /// Longest sentence read, from `$` to the checksum (real receivers exceed
        /// the standard's 80; longer ones are counted `long_sentence`).
        #[arg(long, default_value_t = nmea0183::ReadOptions::default().max_len)]
        max_sentence_len: usize,
        /// Accept sentences without a `*hh` checksum (counted); a checksum that is
        /// present is always checked.
        #[arg(long)]
        accept_missing_checksum: bool,
    },
    /// Binary IMU frames (docs/imu-frame.md): a recording's IMU stream to a frame
    /// file and back, or a frame file replayed at its timing to a serial port or UDP.
    ImuFrames {
        /// What to do.
        #[command(subcommand)]
        action: crate::imu_frames::Action,
    },
    /// Run one daemon in this process (`sinsd-integrator`, ...): the same code as the
    /// `sinsd-*` binaries, for machines where only sinsctl is installed.
    #[command(hide = true)]
    Daemon {
        /// Daemon name.
        name: String,
        /// Its config file.
        #[arg(long)]
        config: PathBuf,
    },
}

/// Parse the command line, run, map errors to exit codes.
#[must_use]
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Command::Daemon { name, config } = &cli.command {
        // The daemon sets up its own logging (journald under systemd).
        return crate::system::daemon(name, config);
    }
    let filter = tracing_subscriber::EnvFilter::try_new(&cli.log)
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    // Colour only on a terminal, and not with NO_COLOR (no-color.org): a log
    // redirected to a file or a pipe is plain text.
    let ansi = runtime::logging::stderr_ansi();
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).with_ansi(ansi).init();
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sinsctl: error: {e:#}");
            if e.downcast_ref::<pipeline::config::ConfigError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// Run one subcommand (all but `daemon`, which [`main`] runs before logging is set up).
fn dispatch(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Simulate { scenario, out } => simulate(scenario.as_deref(), &out),
        Command::Run { dir, config, out } => run(&dir, config.as_deref(), &out),
        Command::Convert { dir, out, to } => convert(&dir, &out, &to),
        Command::Advise {
            config,
            time_h,
            gnss_h,
            heading_deg,
            speed_mps,
            rate_dps,
            delay_min,
            horizon_h,
            yaw_rms_deg,
            gnss,
            plot,
            state,
        } => advise(&crate::advise::AdviseArgs {
            config,
            time_h,
            gnss_h,
            heading_deg,
            speed_mps,
            rate_dps,
            delays_min: delay_min,
            horizon_h,
            yaw_rms_deg,
            gnss,
            plot,
            state: state.as_deref().and_then(state_files),
        }),
        Command::Report { out_dir, truth: Some(truth), recording: _ } => {
            crate::report::report(&out_dir, &truth).map(drop)
        }
        Command::Report { out_dir, truth: None, recording } => {
            crate::report::report_without_truth(&out_dir, recording.as_deref()).map(drop)
        }
        Command::Demo { out, hours, scenario, recording, config, lockstep: _, speed, in_process, web } => {
            let mode = demo_mode(in_process, speed)?;
            crate::demo::demo(&crate::demo::DemoArgs { out, hours, scenario, recording, config, mode, web })
        }
        Command::Replay { dir, speed, lockstep, prefix, iceoryx2_config } => {
            replay(&dir, &speed, lockstep, &ipc(prefix, iceoryx2_config))
        }
        Command::Status { prefix, iceoryx2_config, wait_s } => status(&ipc(prefix, iceoryx2_config), wait_s),
        Command::Monitor { prefix, iceoryx2_config, rate_hz, count } => {
            monitor(&ipc(prefix, iceoryx2_config), crate::monitor::MonitorOptions { rate_hz, count })
        }
        Command::Record { out, prefix, iceoryx2_config, csv, seconds } => record(
            &ipc(prefix, iceoryx2_config),
            &crate::record::RecordOptions { out, csv, duration: seconds.map(Duration::from_secs_f64) },
        ),
        Command::ImportNmea {
            file,
            out,
            time,
            gnss_latency_s,
            log_latency_s,
            max_sentence_len,
            accept_missing_checksum,
        } => {
            let read = nmea0183::ReadOptions { max_len: max_sentence_len, accept_missing_checksum };
            import_nmea(&file, &out, &time, (gnss_latency_s, log_latency_s), read)
        }
        Command::ImuFrames { action } => crate::imu_frames::main(action),
        Command::Daemon { .. } => unreachable!("handled before logging is set up"),
    }
}

/// The name errors give an iceoryx2 config that came from the command line.
const ICEORYX2_CONFIG_ARG: &str = "--iceoryx2-config";

/// The iceoryx2 settings of the system the command talks to (`--prefix`, `--iceoryx2-config`).
fn ipc(prefix: Option<String>, iceoryx2_config: Option<PathBuf>) -> runtime::IpcConfig {
    runtime::IpcConfig { iceoryx2_config, prefix, root_path: None }
}

fn simulate(scenario: Option<&Path>, out: &Path) -> anyhow::Result<()> {
    let sc = match scenario {
        Some(p) => sim::Scenario::from_file(p)?,
        None => sim::Scenario::default(),
    };
    let s = crate::simulate::simulate(&sc, out)?;
    println!(
        "simulated {:.0} s: {} IMU rows, {} GNSS, {} log rows into {}",
        s.t_end_s,
        s.imu_rows,
        s.gnss_rows,
        s.log_rows,
        out.display()
    );
    Ok(())
}

fn run(dir: &Path, config: Option<&Path>, out: &Path) -> anyhow::Result<()> {
    let start = std::time::Instant::now();
    let s = crate::run::run_with_config_file(dir, config, out)?;
    let secs = start.elapsed().as_secs_f64();
    let c = s.counters;
    println!(
        "{} IMU samples in {secs:.2} s ({:.0} samples/s), {} GNSS, {} log, {} filter epochs, \
         {} gate rejections, {} turns -> {}",
        c.imu_samples,
        c.imu_samples as f64 / secs,
        c.gnss_fixes,
        c.log_samples,
        c.filter_epochs,
        c.gate_rejections,
        c.turns,
        s.out_dir.display()
    );
    Ok(())
}

fn convert(dir: &Path, out: &Path, to: &str) -> anyhow::Result<()> {
    let s = if to == "binary" {
        recording::binary::csv_to_binary(dir, out, &recording::binary::CreationInfo::now("sinsctl convert"))?
    } else {
        recording::binary::binary_to_csv(dir, out)?
    };
    let n = |x: Option<u64>| x.map_or_else(|| "no".to_owned(), |n| n.to_string());
    println!(
        "converted {} IMU, {} GNSS, {} log rows into {} ({to})",
        s.imu,
        n(s.gnss),
        n(s.log),
        out.display()
    );
    Ok(())
}

/// `--state ESTIMATOR_STATE INTEGRATOR_STATE` (clap gives exactly two values).
fn state_files(paths: &[PathBuf]) -> Option<(PathBuf, PathBuf)> {
    match paths {
        [e, i] => Some((e.clone(), i.clone())),
        _ => None,
    }
}

fn advise(args: &crate::advise::AdviseArgs) -> anyhow::Result<()> {
    crate::advise::advise(args, &mut std::io::stdout().lock())?;
    Ok(())
}

fn demo_mode(in_process: bool, speed: Option<f64>) -> anyhow::Result<crate::demo::DemoMode> {
    Ok(match (in_process, speed) {
        (true, _) => crate::demo::DemoMode::InProcess,
        (false, Some(k)) => {
            anyhow::ensure!(k > 0.0 && k.is_finite(), "--speed must be positive, got {k}");
            crate::demo::DemoMode::Speed(k)
        }
        (false, None) => crate::demo::DemoMode::Lockstep,
    })
}

fn replay(dir: &Path, speed: &str, lockstep: bool, ipc: &runtime::IpcConfig) -> anyhow::Result<()> {
    let speed = match speed {
        "max" => sinsd::system::replay::Speed::Max,
        s => {
            let k: f64 = s.parse().map_err(|_| anyhow::anyhow!("--speed: `{s}` is not a number or `max`"))?;
            anyhow::ensure!(k > 0.0 && k.is_finite(), "--speed must be positive, got {k}");
            sinsd::system::replay::Speed::Times(k)
        }
    };
    crate::system::replay(dir, ipc, Path::new(ICEORYX2_CONFIG_ARG), lockstep, speed)
}

fn status(ipc: &runtime::IpcConfig, wait_s: f64) -> anyhow::Result<()> {
    let s = crate::status::status(
        ipc,
        Path::new(ICEORYX2_CONFIG_ARG),
        Duration::from_secs_f64(wait_s),
        &mut std::io::stdout().lock(),
    )?;
    // Exit 1 (the message on stderr) so that scripts can test `sinsctl status`.
    anyhow::ensure!(s.healthy(), "system not healthy: {}", s.problems().join("; "));
    Ok(())
}

fn monitor(ipc: &runtime::IpcConfig, opts: crate::monitor::MonitorOptions) -> anyhow::Result<()> {
    let signals = runtime::Signals::register()?;
    crate::monitor::monitor(
        ipc,
        Path::new(ICEORYX2_CONFIG_ARG),
        opts,
        Some(&signals),
        &mut std::io::stdout().lock(),
    )?;
    Ok(())
}

fn record(ipc: &runtime::IpcConfig, opts: &crate::record::RecordOptions) -> anyhow::Result<()> {
    let signals = runtime::Signals::register()?;
    crate::record::record(
        ipc,
        Path::new(ICEORYX2_CONFIG_ARG),
        opts,
        Some(&signals),
        &mut std::io::stdout().lock(),
    )?;
    Ok(())
}

fn import_nmea(
    file: &Path,
    out: &Path,
    time: &str,
    (gnss_latency_s, log_latency_s): (f64, f64),
    read: nmea0183::ReadOptions,
) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=nmea0183::frame::MAX_READ_LEN).contains(&read.max_len),
        "--max-sentence-len {} is not in 1..={}",
        read.max_len,
        nmea0183::frame::MAX_READ_LEN
    );
    let time = match time {
        "receipt" => Some(nmea0183::import::TimeBase::Receipt),
        "utc" => Some(nmea0183::import::TimeBase::Utc),
        _ => None,
    };
    for (name, v) in [("--gnss-latency-s", gnss_latency_s), ("--log-latency-s", log_latency_s)] {
        if !v.is_finite() {
            anyhow::bail!("{name} {v} is not a number of seconds");
        }
    }
    let opts =
        nmea0183::import::ImportOptions { time, gnss_latency_s, log_latency_s, read, ..Default::default() };
    let s = crate::import_nmea::import_nmea(file, out, &opts)?;
    println!(
        "{}: {} lines, time base {:?}; gnss.csv {} rows ({} epochs not a reference or incomplete), log.csv {} rows; {} malformed, {} unsupported",
        file.display(),
        s.lines,
        s.time_base,
        s.gnss_rows.map_or("not written".to_string(), |n| n.to_string()),
        s.gnss_skipped,
        s.log_rows.map_or("not written".to_string(), |n| n.to_string()),
        s.malformed,
        s.unsupported
    );
    print!("{}", s.table());
    Ok(())
}
