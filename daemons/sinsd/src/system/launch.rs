//! Start the six daemons as child processes with their own iceoryx2 prefix (for
//! `sinsctl demo` and the tests), wait until each has reported, stop them.
//!
//! The launcher owns its children. Each is started with [`LAUNCHER_PID_ENV`], and
//! a daemon that finds it asks the kernel for SIGTERM when its parent dies
//! ([`die_with_launcher`], prctl(2) `PR_SET_PDEATHSIG`): a launcher killed by any
//! signal, even SIGKILL, takes its daemons with it, and they remove their own
//! shared memory as on any SIGTERM. A launcher that catches SIGTERM/SIGINT
//! (`sinsctl demo`: `system::run_system_until`) stops them itself
//! ([`System::stop`], also by `Drop`) and removes the prefix's segment.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use iceoryx2::prelude::Node;
use runtime::{PortConfig, Subscriber, Svc};
use shared_types::messages::{Health, TIME_NONE_NS};

use super::recorder::StoppedBySignal;
use crate::config::{Sensors, Timing};

/// The six daemons, in start order (consumers before producers is not needed:
/// each waits for its inputs' publishers in lockstep).
pub const DAEMONS: [&str; 6] =
    ["sinsd-supervisor", "sinsd-estimator", "sinsd-integrator", "sinsd-imu", "sinsd-gnss", "sinsd-log"];

/// The environment variable a launcher sets to its pid in each daemon it starts
/// ([`die_with_launcher`]); systemd sets none, so an installed daemon is unaffected.
pub const LAUNCHER_PID_ENV: &str = "SINSD_LAUNCHER_PID";

/// Started by a launcher ([`LAUNCHER_PID_ENV`]): die with it. The daemon asks for
/// SIGTERM at its parent's death (prctl `PR_SET_PDEATHSIG`, which survives no
/// exec, hence set here, after it), then checks that its parent is still the
/// launcher: one that died between fork and the prctl has left the daemon to
/// init, which would never send the signal.
///
/// The kernel sends the signal when the parent *thread* that forked the daemon
/// exits; a launcher's [`System`] lives in that thread.
///
/// # Errors
/// The variable is not a pid, the prctl fails, or the launcher is already gone.
pub fn die_with_launcher() -> anyhow::Result<()> {
    let Ok(v) = std::env::var(LAUNCHER_PID_ENV) else { return Ok(()) };
    let launcher: i32 = v.parse().map_err(|_| anyhow::anyhow!("{LAUNCHER_PID_ENV}={v:?} is not a pid"))?;
    rustix::process::set_parent_process_death_signal(Some(rustix::process::Signal::TERM))
        .map_err(|e| anyhow::anyhow!("prctl(PR_SET_PDEATHSIG): {e}"))?;
    let parent = rustix::process::Pid::as_raw(rustix::process::getppid());
    anyhow::ensure!(
        parent == launcher,
        "the launcher (pid {launcher}) has exited before this daemon started"
    );
    Ok(())
}

/// How to start a daemon.
#[derive(Debug, Clone)]
pub enum DaemonCommand {
    /// The installed or built binaries `sinsd-*` in this directory.
    Binaries(PathBuf),
    /// `EXE daemon NAME --config FILE` (sinsctl runs the same daemon bodies when
    /// the binaries are not beside it).
    MultiCall(PathBuf),
}

impl DaemonCommand {
    /// The binaries beside `exe` if all six are there and none is older than
    /// `exe` (a stale build would run old code), else `exe` in multi-call mode.
    #[must_use]
    pub fn beside(exe: &Path) -> Self {
        let modified = |p: &Path| fs::metadata(p).and_then(|m| m.modified()).ok();
        let exe_time = modified(exe);
        match exe.parent() {
            Some(dir)
                if DAEMONS.iter().all(|d| {
                    let t = modified(&dir.join(d));
                    t.is_some() && t >= exe_time
                }) =>
            {
                Self::Binaries(dir.to_path_buf())
            }
            _ => Self::MultiCall(exe.to_path_buf()),
        }
    }

    fn command(&self, name: &str, config: &Path) -> Command {
        match self {
            Self::Binaries(dir) => {
                let mut c = Command::new(dir.join(name));
                c.arg("--config").arg(config);
                c
            }
            Self::MultiCall(exe) => {
                let mut c = Command::new(exe);
                c.arg("daemon").arg(name).arg("--config").arg(config);
                c
            }
        }
    }
}

/// A daemon started beside the six ([`System::spawn_extra`]).
#[derive(Debug, Clone)]
pub struct ExtraDaemon {
    /// Its name (`sinsd-web`).
    pub name: &'static str,
    /// How to start it.
    pub command: DaemonCommand,
    /// Its whole config file.
    pub config_text: String,
}

/// What the system runs on.
#[derive(Debug, Clone)]
pub struct SystemSpec {
    /// Directory for the daemon configs and logs.
    pub work: PathBuf,
    /// The navigation config (absolute).
    pub nav_toml: PathBuf,
    /// Pacing.
    pub timing: Timing,
    /// References present.
    pub sensors: Sensors,
    /// The iceoryx2 prefix (isolates this system from any other).
    pub prefix: String,
    /// How to start a daemon.
    pub command: DaemonCommand,
}

/// The running children.
#[derive(Debug)]
pub struct System {
    children: Vec<(&'static str, Child)>,
    work: PathBuf,
}

impl System {
    /// Write the configs into `spec.work` and start the six daemons.
    pub fn start(spec: &SystemSpec) -> anyhow::Result<Self> {
        fs::create_dir_all(&spec.work)?;
        let mut sys = Self { children: Vec::new(), work: spec.work.clone() };
        for name in DAEMONS {
            // A fresh system starts from its configuration, not from an old run's state.
            let _ = fs::remove_file(spec.work.join(format!("{name}.state")));
            let cfg = spec.work.join(format!("{name}.toml"));
            fs::write(&cfg, config_text(spec, name))?;
            let log = fs::File::create(spec.work.join(format!("{name}.log")))?;
            let child = spec
                .command
                .command(name, &cfg)
                .env(LAUNCHER_PID_ENV, std::process::id().to_string())
                .env("RUST_LOG", std::env::var("SINSD_LOG").unwrap_or_else(|_| "info".into()))
                .stdin(Stdio::null())
                .stdout(log.try_clone()?)
                .stderr(log)
                .spawn()
                .map_err(|e| anyhow::anyhow!("cannot start {name} ({:?}): {e}", spec.command))?;
            sys.children.push((name, child));
        }
        Ok(sys)
    }

    /// Wait until every daemon has published its first health report (it does so
    /// once its ports exist and, in lockstep, are connected).
    pub fn wait_ready(&mut self, health: &Subscriber<Health>, timeout: Duration) -> anyhow::Result<()> {
        self.wait_ready_until(health, timeout, || false)
    }

    /// [`System::wait_ready`], given up with [`StoppedBySignal`] once `stopped()`.
    pub fn wait_ready_until(
        &mut self,
        health: &Subscriber<Health>,
        timeout: Duration,
        stopped: impl Fn() -> bool,
    ) -> anyhow::Result<()> {
        let deadline = Instant::now() + timeout;
        let mut seen = [false; DAEMONS.len()];
        while !seen.iter().all(|&s| s) {
            health.drain(|h| {
                if let Ok(name) = h.daemon_name()
                    && let Some(i) = DAEMONS.iter().position(|d| *d == name)
                {
                    seen[i] = true;
                }
            })?;
            self.check_alive()?;
            if stopped() {
                return Err(StoppedBySignal.into());
            }
            if Instant::now() > deadline {
                let missing: Vec<&str> =
                    DAEMONS.iter().zip(seen).filter(|(_, s)| !s).map(|(d, _)| *d).collect();
                anyhow::bail!("daemons not ready after {timeout:?}: {}", missing.join(", "));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(())
    }

    /// An error naming the first daemon that has exited with a failure, with the
    /// end of its log.
    pub fn check_alive(&mut self) -> anyhow::Result<()> {
        for (name, child) in &mut self.children {
            if let Some(status) = child.try_wait()?
                && !status.success()
            {
                let log = fs::read_to_string(self.work.join(format!("{name}.log"))).unwrap_or_default();
                let tail: Vec<&str> = log.lines().rev().take(12).collect();
                let tail: Vec<&str> = tail.into_iter().rev().collect();
                anyhow::bail!("{name} exited with {status}:\n{}", tail.join("\n"));
            }
        }
        Ok(())
    }

    /// Wait for every daemon to exit by itself (lockstep daemons stop after the end
    /// of the stream); after `timeout`, stop them.
    pub fn wait_exit(&mut self, timeout: Duration) -> anyhow::Result<()> {
        self.wait_exit_until(timeout, || false)
    }

    /// [`System::wait_exit`], given up with [`StoppedBySignal`] once `stopped()`
    /// (the daemons are then stopped by [`System::stop`] or `Drop`).
    pub fn wait_exit_until(&mut self, timeout: Duration, stopped: impl Fn() -> bool) -> anyhow::Result<()> {
        let deadline = Instant::now() + timeout;
        loop {
            self.check_alive()?;
            if stopped() {
                return Err(StoppedBySignal.into());
            }
            let mut running = 0;
            for (_, c) in &mut self.children {
                if c.try_wait()?.is_none() {
                    running += 1;
                }
            }
            if running == 0 {
                self.children.clear();
                return Ok(());
            }
            if Instant::now() > deadline {
                self.stop();
                anyhow::bail!(
                    "{running} daemons still running {timeout:?} after the end of the stream; stopped"
                );
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Start one more daemon beside the six (e.g. `sinsd-web` for `sinsctl demo
    /// --web`): its config `config_text` written to `work/NAME.toml`, its log to
    /// `work/NAME.log`; it is checked and stopped with the others.
    pub fn spawn_extra(&mut self, d: &ExtraDaemon) -> anyhow::Result<()> {
        let cfg = self.work.join(format!("{}.toml", d.name));
        fs::write(&cfg, &d.config_text)?;
        let log = fs::File::create(self.work.join(format!("{}.log", d.name)))?;
        let child = d
            .command
            .command(d.name, &cfg)
            .env("RUST_LOG", std::env::var("SINSD_LOG").unwrap_or_else(|_| "info".into()))
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log)
            .spawn()
            .map_err(|e| anyhow::anyhow!("cannot start {} ({:?}): {e}", d.name, d.command))?;
        self.children.push((d.name, child));
        Ok(())
    }

    /// The process id of a daemon.
    #[must_use]
    pub fn pid(&self, name: &str) -> Option<u32> {
        self.children.iter().find(|(n, _)| *n == name).map(|(_, c)| c.id())
    }

    /// Replace a daemon's child (after the caller killed and restarted it).
    pub fn restart(&mut self, spec: &SystemSpec, name: &'static str) -> anyhow::Result<()> {
        let cfg = spec.work.join(format!("{name}.toml"));
        let log =
            fs::OpenOptions::new().append(true).create(true).open(spec.work.join(format!("{name}.log")))?;
        let child = spec
            .command
            .command(name, &cfg)
            .env(LAUNCHER_PID_ENV, std::process::id().to_string())
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log)
            .spawn()?;
        if let Some(slot) = self.children.iter_mut().find(|(n, _)| *n == name) {
            let _ = slot.1.wait();
            slot.1 = child;
        } else {
            self.children.push((name, child));
        }
        Ok(())
    }

    /// SIGTERM to every daemon, SIGKILL to those still running after 5 s.
    pub fn stop(&mut self) {
        for (_, c) in &self.children {
            signal(c.id(), rustix::process::Signal::TERM);
        }
        let deadline = Instant::now() + Duration::from_secs(5);
        for (_, c) in &mut self.children {
            while c.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(10));
            }
            if c.try_wait().ok().flatten().is_none() {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
        self.children.clear();
    }
}

impl Drop for System {
    fn drop(&mut self) {
        self.stop();
    }
}

/// Send `sig` to process `pid` (ignoring a process that is already gone).
pub fn signal(pid: u32, sig: rustix::process::Signal) {
    if let Some(p) = i32::try_from(pid).ok().and_then(rustix::process::Pid::from_raw) {
        let _ = rustix::process::kill_process(p, sig);
    }
}

/// The config of daemon `name` in this system: each daemon gets the keys it has
/// (its config refuses the others).
fn config_text(spec: &SystemSpec, name: &str) -> String {
    let timing = match spec.timing {
        Timing::Lockstep => "lockstep",
        Timing::Realtime => "realtime",
    };
    let mut t = format!(
        "# Written by sinsctl for one run (docs/daemons.md).\ntiming = \"{timing}\"\nstall_timeout_s = 5.0\n"
    );
    let navigation = matches!(name, "sinsd-integrator" | "sinsd-estimator" | "sinsd-supervisor");
    let restartable = matches!(name, "sinsd-integrator" | "sinsd-estimator");
    if navigation {
        t += &format!("nav = {:?}\n", spec.nav_toml.display().to_string());
    }
    // A lockstep replay starts from its configuration (its configs refuse a state file).
    if restartable && spec.timing == Timing::Realtime {
        t += &format!("state_file = {:?}\n", spec.work.join(format!("{name}.state")).display().to_string());
    }
    if restartable {
        t += &format!("\n[sensors]\ngnss = {}\nlog = {}\n", spec.sensors.gnss, spec.sensors.log);
    }
    t += &format!("\n[ipc]\nprefix = {:?}\n\n[log]\nlevel = \"info\"\njournald = \"off\"\n", spec.prefix);
    if matches!(name, "sinsd-imu" | "sinsd-gnss" | "sinsd-log") {
        t += "\n[source]\nkind = \"inject\"\n";
    }
    t
}

/// A health subscriber for [`System::wait_ready`] (create it before the daemons).
pub fn health_subscriber(node: &Node<Svc>) -> anyhow::Result<Subscriber<Health>> {
    Ok(Subscriber::create(node, &PortConfig::realtime())?)
}

/// Whether a health report carries an error.
#[must_use]
pub fn has_error(h: &Health) -> bool {
    h.last_error_time_ns != TIME_NONE_NS
}
