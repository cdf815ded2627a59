//! IMU fault events from the daemons (issue 8): an IMU stream with a gap, an
//! over-range (saturated) sample and a NaN sample is published on the IMU
//! injection service into the six daemons in lockstep; the events that
//! `sinsd-integrator` logs equal, in time, kind and detail, those the in-process
//! navigator (`sinsctl run`'s `Navigator`) writes for the samples the integrator
//! receives.
//!
//! The NaN reaches the integrator: `sinsd-imu` passes non-finite IMU samples on
//! (commit 2cb9357), the integrator node holds the state and reports them.
//!
//! Data: the default scenario (paper ship, ideal-free settings) for 60 s at
//! 100 Hz, free inertial (no GNSS/log: one stream, published from this thread);
//! faults at 20 s (10 samples missing: 0.11 s hole), 30 s (z gyro at 400°/s
//! against `gyro_range_dps = 300`), 40 s (NaN). Expected events (docs/faults-imu.md):
//! `imu_gap_bridged` at 20.11 s; for each of the saturated and the NaN sample
//! `imu_sample_unusable` at its time, then `imu_sample_unusable_end` and
//! `imu_gap_bridged` at the next sample (the unusable sample's interval is a hole
//! the next one bridges).

use std::path::Path;
use std::time::{Duration, Instant};

use pipeline::{MemorySink, Navigator, RunConfig};
use recording::ImuRow;
use runtime::{IpcConfig, PortConfig, Publisher, create_node, remove_global_segment};
use shared_types::messages::{GnssFix, Header, ImuSample, LogSpeed};
use sinsd::config::{Sensors, Timing};
use sinsd::ingest::{Gnss, Log, Stream};
use sinsd::system::launch::{DaemonCommand, System, SystemSpec, health_subscriber};
use sinsd::system::unique_prefix;

/// One event: time, kind, detail (commas as `;`, as `events.csv`).
#[derive(Debug, Clone, PartialEq)]
struct Ev {
    t_s: f64,
    kind: String,
    detail: String,
}

fn strip_ansi(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// Lines `... INFO target: DETAIL t_s=T kind="K"` of a daemon log.
fn logged_events(path: &Path) -> Vec<Ev> {
    let text = std::fs::read_to_string(path).expect("daemon log");
    text.lines()
        .map(strip_ansi)
        .filter_map(|l| {
            let (t_at, k_at) = (l.rfind(" t_s=")?, l.rfind(" kind=")?);
            if k_at < t_at || !l.contains(" INFO ") {
                return None;
            }
            let t_s = l[t_at + 5..k_at].trim().parse().ok()?;
            let kind = l[k_at + 6..].trim().trim_matches('"').to_string();
            let after_level = l.find(" INFO ")? + 6;
            let detail = l[after_level..t_at].split_once(": ")?.1.replace(',', ";");
            Some(Ev { t_s, kind, detail })
        })
        .collect()
}

const T_GAP: f64 = 20.0;
const T_SATURATED: f64 = 30.0;
const T_NAN: f64 = 40.0;

/// The simulated rows with the gap, the saturated sample and the NaN sample.
fn rows(rec: &sim::VecSink) -> (Vec<ImuRow>, usize) {
    let near = |t: f64, u: f64| (t - u).abs() < 1e-6;
    let mut v: Vec<ImuRow> = Vec::new();
    for r in &rec.imu {
        // 10 samples missing after 20.00 s: 20.01 … 20.10.
        if r.t_s > T_GAP + 1e-6 && r.t_s < T_GAP + 0.105 {
            continue;
        }
        let mut r = *r;
        if near(r.t_s, T_SATURATED) {
            r.dtheta_rad[2] = 400.0_f64.to_radians() * 0.01;
        }
        v.push(r);
    }
    let nan_at = v.iter().position(|r| near(r.t_s, T_NAN)).expect("a row at 40 s");
    v[nan_at].dtheta_rad[0] = f64::NAN;
    (v, nan_at)
}

#[test]
fn integrator_daemon_logs_the_imu_fault_events_of_the_in_process_run() {
    let tmp = tempfile::tempdir().expect("tmp");
    let scenario = sim::Scenario { duration_s: 60.0, turns: Vec::new(), ..sim::Scenario::default() };
    let mut rec = sim::VecSink::default();
    sim::simulate(&scenario, &mut rec).expect("simulate");
    let nav_text = sinsctl_commands::simulate::nav_toml_text(&rec.truth[0], &scenario);
    assert!(nav_text.contains("[imu]\n"), "nav.toml has an [imu] table");
    let nav_text = nav_text.replacen("[imu]\n", "[imu]\ngyro_range_dps = 300.0\n", 1);
    let nav_toml = tmp.path().join("nav.toml");
    std::fs::write(&nav_toml, &nav_text).expect("nav.toml");
    let (rows, _) = rows(&rec);

    // In process: the same rows.
    let cfg = RunConfig::from_toml_str(&nav_text, "nav.toml").expect("config");
    let mut nav = Navigator::new(cfg, false, false).expect("navigator");
    let mut out = MemorySink::default();
    nav.run(&mut pipeline::merge_rows(&rows, None, None), &mut out).expect("in-process run");
    let expected: Vec<Ev> = out
        .events
        .iter()
        .filter(|e| e.kind.starts_with("imu_"))
        .map(|e| Ev { t_s: e.t_s, kind: e.kind.to_string(), detail: e.detail.replace(',', ";") })
        .collect();
    let kinds: Vec<(f64, &str)> = expected.iter().map(|e| (e.t_s, e.kind.as_str())).collect();
    let near = |a: f64, b: f64| (a - b).abs() < 1e-6;
    assert!(
        kinds.len() == 7
            && kinds[0] == (kinds[0].0, "imu_gap_bridged")
            && near(kinds[0].0, T_GAP + 0.11)
            && [T_SATURATED, T_NAN].iter().enumerate().all(|(k, t)| {
                let e = &kinds[1 + 3 * k..4 + 3 * k];
                e[0].1 == "imu_sample_unusable"
                    && near(e[0].0, *t)
                    && e[1].1 == "imu_sample_unusable_end"
                    && e[2].1 == "imu_gap_bridged"
                    && near(e[1].0, t + 0.01)
                    && near(e[2].0, t + 0.01)
            }),
        "in-process events: {kinds:?}"
    );

    // The daemons, lockstep, free inertial.
    let prefix = unique_prefix("imuev");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(Path::new("test")).expect("iox");
    let work = tmp.path().join("daemons");
    let bins = Path::new(env!("CARGO_BIN_EXE_sinsd-integrator")).parent().expect("bin dir").to_path_buf();
    // The IMU stream from its own thread and node (as `sinsctl replay`): under
    // lockstep back-pressure a send may wait for the daemons, which wait for this
    // thread's navigation subscriber to be drained.
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<()>();
    let (go_tx, go_rx) = std::sync::mpsc::channel::<()>();
    let (thread_iox, thread_rows) = (iox.clone(), rows.clone());
    let sender = std::thread::spawn(move || -> anyhow::Result<()> {
        let (node, _) = create_node("imuev-imu", &thread_iox)?;
        // Lockstep injects the IMU in batches (issue 19; `sinsctl replay` does the same).
        let out = runtime::ItemPublisher::<shared_types::messages::ImuBatch>::batched_on(
            &node,
            &PortConfig::lockstep(),
            shared_types::services::batches::INJECT_IMU_BATCH,
        )?;
        let _ = ready_tx.send(());
        if go_rx.recv().is_err() {
            return Ok(());
        }
        let mut previous = None;
        for r in &thread_rows {
            let m = pipeline::convert::imu_sample(r, previous);
            previous = Some(r.t_s);
            out.send(m)?;
        }
        let mut end = ImuSample::default();
        end.header.set(Header::END_OF_STREAM, true);
        out.send(end)?;
        out.flush()?;
        Ok(())
    });
    let result = (|| -> anyhow::Result<()> {
        ready_rx.recv()?;
        let ports = PortConfig::lockstep();
        let (node, _) = create_node("imuev-test", &iox)?;
        let gnss_out = Publisher::<GnssFix>::create_on(&node, &ports, Gnss::INJECT)?;
        let log_out = Publisher::<LogSpeed>::create_on(&node, &ports, Log::INJECT)?;
        let nav_in =
            runtime::ItemSubscriber::<shared_types::messages::NavStateBatch>::batched(&node, &ports)?;
        let health = health_subscriber(&node)?;
        let spec = SystemSpec {
            work: work.clone(),
            nav_toml: nav_toml.clone(),
            timing: Timing::Lockstep,
            sensors: Sensors { gnss: false, log: false },
            prefix: prefix.clone(),
            command: DaemonCommand::Binaries(bins),
        };
        let mut system = System::start(&spec)?;
        system.wait_ready(&health, Duration::from_secs(60))?;
        nav_in.connect()?;
        // No GNSS or log: their ingest daemons get the end of stream at once.
        let mut g = GnssFix::default();
        g.header.set(Header::END_OF_STREAM, true);
        gnss_out.send(g)?;
        gnss_out.flush()?;
        let mut l = LogSpeed::default();
        l.header.set(Header::END_OF_STREAM, true);
        log_out.send(l)?;
        log_out.flush()?;
        go_tx.send(())?;
        // Every sample (the NaN one held, mode Fault), plus the end marker.
        let expected_states = rows.len() as u64 + 1;
        let mut received = 0_u64;
        let deadline = Instant::now() + Duration::from_secs(60);
        while received < expected_states && Instant::now() < deadline {
            nav_in.drain(|_| received += 1)?;
            system.check_alive()?;
            std::thread::sleep(Duration::from_millis(1));
        }
        anyhow::ensure!(received == expected_states, "{received} NavStates for {} rows", rows.len());
        system.wait_exit(Duration::from_secs(30))?;
        Ok(())
    })();
    drop(go_tx);
    let sent = sender.join().map_err(|_| anyhow::anyhow!("IMU thread panicked")).and_then(|r| r);
    let _ = remove_global_segment(&iox);
    if let Err(e) = result.and(sent) {
        for d in sinsd::system::launch::DAEMONS {
            let log = std::fs::read_to_string(work.join(format!("{d}.log"))).unwrap_or_default();
            eprintln!("== {d}\n{log}");
        }
        panic!("daemon run: {e:#}");
    }
    let got: Vec<Ev> = logged_events(&work.join("sinsd-integrator.log"))
        .into_iter()
        .filter(|e| e.kind.starts_with("imu_"))
        .collect();
    assert_eq!(got, expected, "integrator daemon's events vs in-process");
}
