//! The commands that talk to the daemons: `demo`'s system run, `replay`, and the
//! multi-call `daemon NAME` (the daemon bodies, when the `sinsd-*` binaries are not
//! installed beside sinsctl).

use std::io::Write;
use std::path::Path;
use std::time::Duration;

use sinsd::Timing;
use sinsd::system::launch::DaemonCommand;
use sinsd::system::launch::ExtraDaemon;
use sinsd::system::replay::{Replay, Speed};
use sinsd::system::{SystemRun, SystemRunSummary, run_system_until, unique_prefix};

use pipeline::config::RunConfig;

/// Run the six daemons on `rec` with `nav_toml`, writing `nav.csv` and
/// `estimates.csv` into `out` (the daemons log their events instead of an
/// `events.csv`); their configs and logs go to `out/daemons`.
pub fn run_daemons(
    rec: &Path,
    nav_toml: &Path,
    out: &Path,
    timing: Timing,
    speed: Speed,
    duration_s: Option<f64>,
    web: Option<&str>,
) -> anyhow::Result<SystemRunSummary> {
    let cfg = RunConfig::from_file(nav_toml)?;
    let streams = recording::binary::open_sensor_streams(rec, None)?;
    let with_filter = cfg.filter_on(streams.gnss.is_some(), streams.log.is_some());
    drop(streams);
    let mut sink = super::run::FileOutputs::create(out, with_filter)?;
    let exe = std::env::current_exe()?;
    let run = SystemRun {
        recording: rec.to_path_buf(),
        nav_toml: nav_toml.to_path_buf(),
        work: out.join("daemons"),
        timing,
        speed,
        command: DaemonCommand::beside(&exe),
        prefix: unique_prefix("demo"),
    };
    let extra: Vec<ExtraDaemon> = web.map(|addr| web_daemon(&exe, &run.prefix, addr)).into_iter().collect();
    if let Some(addr) = web {
        println!("status page: http://{addr}/ (sinsd-web, for as long as the demo runs)");
    }
    let mut t0 = None;
    // A bar redrawn in place on a terminal; in a log (CI, journal) a line per 10 %.
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let mut last_decile = -1_i32;
    // SIGTERM/SIGINT (`timeout`, Ctrl-C, systemd) stop the daemons and remove the
    // run's shared memory before sinsctl exits (sinsd::system::launch, module doc).
    let signals = runtime::Signals::register()?;
    let result = run_system_until(&run, &extra, &mut sink, Some(&signals), |t| {
        let t0 = *t0.get_or_insert(t);
        let done = t - t0;
        let mut err = std::io::stderr();
        if !tty {
            if let Some(total) = duration_s.filter(|d| *d > 0.0) {
                let decile = ((done / total) * 10.0).floor() as i32;
                if decile > last_decile {
                    last_decile = decile;
                    let _ = writeln!(
                        err,
                        "{:3.0}%  {:.2} h of {:.2} h",
                        (done / total * 100.0).min(100.0),
                        done / 3600.0,
                        total / 3600.0
                    );
                }
            }
            return;
        }
        match duration_s {
            Some(total) if total > 0.0 => {
                let f = (done / total).clamp(0.0, 1.0);
                let n = (f * 40.0) as usize;
                let _ = write!(
                    err,
                    "\r[{}{}] {:3.0}%  {:.2} h of {:.2} h",
                    "#".repeat(n),
                    " ".repeat(40 - n),
                    f * 100.0,
                    done / 3600.0,
                    total / 3600.0
                );
            }
            _ => {
                let _ = write!(err, "\r{:.2} h navigated", done / 3600.0);
            }
        }
        let _ = err.flush();
    });
    if tty {
        eprintln!();
    }
    let flushed = sink.flush();
    drop(sink);
    // The daemons log their events (turns, mode changes, gate rejections) to the
    // journal or `out/daemons/*.log`; no events.csv from a system run.
    let _ = std::fs::remove_file(out.join("events.csv"));
    let s = result?;
    flushed?;
    anyhow::ensure!(
        timing != Timing::Lockstep || s.recorded.drops == 0,
        "lockstep run lost {} messages (back-pressure failed)",
        s.recorded.drops
    );
    Ok(s)
}

/// `sinsd-web` on `addr` for the demo's system (prefix `prefix`): the binary beside
/// sinsctl if it is there and not older, else `sinsctl daemon sinsd-web`.
fn web_daemon(exe: &Path, prefix: &str, addr: &str) -> ExtraDaemon {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let command = match exe.parent() {
        Some(dir) if modified(&dir.join(sinsd_web::NAME)).is_some_and(|t| Some(t) >= modified(exe)) => {
            DaemonCommand::Binaries(dir.to_path_buf())
        }
        _ => DaemonCommand::MultiCall(exe.to_path_buf()),
    };
    let config_text = format!(
        "# Written by sinsctl demo --web (docs/daemons.md \"sinsd-web\").\ntiming = \"realtime\"\n\
         stall_timeout_s = 5.0\n\n[ipc]\nprefix = {prefix:?}\n\n[log]\nlevel = \"info\"\njournald = \"off\"\n\n\
         [http]\nlisten = {addr:?}\n"
    );
    ExtraDaemon { name: sinsd_web::NAME, command, config_text }
}

/// `sinsctl replay DIR`: publish a recording into a running system.
pub fn replay(
    dir: &Path,
    ipc: &runtime::IpcConfig,
    config_file: &Path,
    lockstep: bool,
    speed: Speed,
) -> anyhow::Result<()> {
    let iox = ipc.iceoryx2(config_file)?;
    let ports = if lockstep { runtime::PortConfig::lockstep() } else { runtime::PortConfig::realtime() };
    let mut replay = Replay::prepare(dir, &iox, ports, speed)?;
    // Give the ingest daemons a moment to see the new publishers (they connect on
    // their 100 ms tick); a real-time system loses nothing it would not anyway.
    std::thread::sleep(Duration::from_millis(300));
    replay.go();
    for (name, sent) in replay.join()? {
        println!("{name}: {} messages", sent.messages);
    }
    Ok(())
}

/// `sinsctl daemon NAME --config FILE`: run a daemon body in this process.
pub fn daemon(name: &str, config: &Path) -> std::process::ExitCode {
    if name == sinsd_web::NAME {
        let args = runtime::CommonArgs { config: config.to_path_buf() };
        return sinsd::daemon::main_with(sinsd_web::NAME, &args, sinsd_web::body);
    }
    let Some((static_name, body)) = sinsd::system::launch::DAEMONS
        .iter()
        .find(|d| **d == name)
        .and_then(|d| sinsd::daemon::body(d).map(|b| (*d, b)))
    else {
        eprintln!(
            "sinsctl: no daemon `{name}` (one of {}, {})",
            sinsd::system::launch::DAEMONS.join(", "),
            sinsd_web::NAME
        );
        return std::process::ExitCode::from(2);
    };
    sinsd::daemon::main_with(static_name, &runtime::CommonArgs { config: config.to_path_buf() }, body)
}
