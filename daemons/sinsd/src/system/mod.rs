//! The system as a whole: start the daemons ([`launch`]), replay a recording into
//! them ([`replay`]), record their outputs as `sinsctl run` writes them ([`recorder`]),
//! and the one function that does all three ([`run_system`]).

pub mod launch;
pub mod recorder;
pub mod replay;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use pipeline::{NavSink, RunConfig};
use runtime::{IpcConfig, PortConfig, Signals, create_node, remove_global_segment};

use crate::config::{Sensors, Timing};
use launch::{DaemonCommand, System, SystemSpec, health_subscriber};
use recorder::{Recorded, Recorder};
use replay::{Replay, Speed};

/// How long the launcher waits for a lockstep system to stop by itself after the
/// end of the stream before stopping it: the supervisor's wait for its last
/// advice (`run::supervisor::ADVICE_AT_END`) plus 30 s for the others' last work
/// on a loaded machine. Equal to that wait, a slow advice got the supervisor
/// killed and the run reported as failed.
pub const LOCKSTEP_EXIT_TIMEOUT: Duration =
    Duration::from_secs(crate::run::supervisor::ADVICE_AT_END.as_secs() + 30);

/// One run of the whole system on a recording.
#[derive(Debug, Clone)]
pub struct SystemRun {
    /// The recording (CSV or binary).
    pub recording: PathBuf,
    /// Its navigation config (`nav.toml`).
    pub nav_toml: PathBuf,
    /// Directory for the daemons' configs and logs.
    pub work: PathBuf,
    /// Lockstep or real time.
    pub timing: Timing,
    /// Replay pacing.
    pub speed: Speed,
    /// How to start the daemons.
    pub command: DaemonCommand,
    /// iceoryx2 prefix (unique per run; its shared memory is removed at the end).
    pub prefix: String,
}

/// What a system run did.
#[derive(Debug, Clone, Copy)]
pub struct SystemRunSummary {
    /// The recorder's counts.
    pub recorded: Recorded,
    /// IMU samples replayed.
    pub imu_samples: u64,
    /// Wall time from the first sample sent to the last row written.
    pub wall: Duration,
}

/// A prefix no other run uses: `sinsd_<tag>_<pid>_<n>_`.
#[must_use]
pub fn unique_prefix(tag: &str) -> String {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    format!("sinsd_{tag}_{}_{}_", std::process::id(), N.fetch_add(1, Ordering::Relaxed))
}

/// Start the six daemons, replay the recording into them, write what they publish
/// into `sink` (the rows of `nav.csv` and `estimates.csv`), stop them and remove
/// the run's shared memory. `progress(t_s, t_end_s)` about once a second.
pub fn run_system(
    run: &SystemRun,
    sink: &mut impl NavSink,
    progress: impl FnMut(f64),
) -> anyhow::Result<SystemRunSummary> {
    run_system_until(run, &[], sink, None, progress)
}

/// [`run_system`] with more daemons beside the six (`extra`, `sinsctl demo
/// --web`: they start once the six are ready, before the replay, and stop with
/// them), ended early by SIGTERM or SIGINT when `signals` are given (the
/// launcher's own handlers, `sinsctl demo`): the daemons are stopped, the run's
/// shared memory removed, and the error is [`recorder::StoppedBySignal`].
pub fn run_system_until(
    run: &SystemRun,
    extra: &[launch::ExtraDaemon],
    sink: &mut impl NavSink,
    signals: Option<&Signals>,
    mut progress: impl FnMut(f64),
) -> anyhow::Result<SystemRunSummary> {
    let stopped = || signals.is_some_and(Signals::stop_requested);
    let cfg = RunConfig::from_file(&run.nav_toml)?;
    let streams = recording::binary::open_sensor_streams(&run.recording, None)?;
    let sensors = Sensors { gnss: streams.gnss.is_some(), log: streams.log.is_some() };
    drop(streams);
    let iox = IpcConfig::with_prefix(&run.prefix).iceoryx2(&run.nav_toml)?;
    let result = (|| -> anyhow::Result<SystemRunSummary> {
        let ports = match run.timing {
            Timing::Lockstep => PortConfig::lockstep(),
            Timing::Realtime => PortConfig::realtime(),
        };
        let (node, _) = create_node("sinsctl-recorder", &iox)?;
        let mut replay = Replay::prepare(&run.recording, &iox, ports, run.speed)?;
        let recorder = Recorder::new(&node, &ports)?;
        let health = health_subscriber(&node)?;
        let spec = SystemSpec {
            work: run.work.clone(),
            nav_toml: std::path::absolute(&run.nav_toml)?,
            timing: run.timing,
            sensors,
            prefix: run.prefix.clone(),
            command: run.command.clone(),
        };
        let mut system = System::start(&spec)?;
        system.wait_ready_until(&health, Duration::from_secs(60), stopped)?;
        for d in extra {
            system.spawn_extra(d)?;
        }
        // The recorder's own handshake: its inputs' publishers exist now.
        for i in recorder.inputs() {
            i.connect()?;
        }
        let join = pipeline::output_join(&cfg, sensors.gnss, sensors.log)?;
        let start = Instant::now();
        replay.go();
        let recorded = recorder.run(join, sink, signals, |t| {
            progress(t);
            system.check_alive()
        });
        let recorded = match recorded {
            Ok(r) => r,
            Err(e) => {
                system.check_alive()?;
                return Err(e);
            }
        };
        let wall = start.elapsed();
        let sent = replay.join()?;
        match run.timing {
            Timing::Lockstep => system.wait_exit_until(LOCKSTEP_EXIT_TIMEOUT, stopped)?,
            Timing::Realtime => system.stop(),
        }
        Ok(SystemRunSummary { recorded, imu_samples: sent[0].1.messages, wall })
    })();
    // Whatever happened: the daemons are stopped (System's Drop) and the node is
    // gone; what iceoryx2 keeps per prefix goes too.
    if let Err(e) = remove_global_segment(&iox) {
        tracing::warn!("removing the run's iceoryx2 segment: {e}");
    }
    result
}
