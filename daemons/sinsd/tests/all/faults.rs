//! Faults with real processes (issue 4, "What must be shown"), in real time with
//! the recording replayed at 30× (3 kHz of IMU samples):
//!
//! * `kill -9` of the estimator mid-run: the attitude keeps flowing at the IMU
//!   rate; the restarted estimator resumes from its state file (its covariance is
//!   the one it had, not the initial one);
//! * `kill -9` of the integrator, restarted after 1 s at 5× (the drill of issue
//!   20): it resumes its saved state and catches up from the IMU publisher's
//!   history — no sample lost, valid, the same solution;
//! * `kill -9` of the integrator with an outage longer than that history (30×,
//!   1.5 s): it resumes its last state and publishes it with the validity bits
//!   cleared (mode `Aligning`), never a stale attitude presented as valid;
//! * `kill -9` of the IMU daemon after the turn, restarted after 1 s at 5× (the
//!   drill of issue 20 with samples truly lost): the integrator carries the
//!   solution across the gap, publishes it degraded with its grown σ, and the
//!   heading error stays within 3 published σ;
//! * a consumer that stops reading does not slow the integrator.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use runtime::{IpcConfig, PortConfig, Subscriber, create_node, remove_global_segment};
use shared_types::messages::{Estimates, NavMode, NavState};
use sinsd::config::{Sensors, Timing};
use sinsd::system::launch::{DaemonCommand, System, SystemSpec, health_subscriber, signal};
use sinsd::system::replay::{Replay, Speed};
use sinsd::system::unique_prefix;

const SPEED: f64 = 30.0;
const IMU_HZ: f64 = 100.0;

fn binaries() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_sinsd-integrator")).parent().expect("bin dir").to_path_buf()
}

struct Harness {
    _tmp: tempfile::TempDir,
    spec: SystemSpec,
    system: Option<System>,
    replay: Option<Replay>,
    node: Option<iceoryx2::prelude::Node<runtime::Svc>>,
    iox: iceoryx2::config::Config,
}

impl Harness {
    fn start(minutes: f64) -> (Self, Subscriber<NavState>, Subscriber<Estimates>) {
        Self::start_at(minutes, SPEED)
    }

    fn start_at(minutes: f64, speed: f64) -> (Self, Subscriber<NavState>, Subscriber<Estimates>) {
        let scenario =
            sim::Scenario { duration_s: minutes * 60.0, turns: Vec::new(), ..sim::Scenario::default() };
        Self::start_with(&scenario, speed)
    }

    fn start_with(
        scenario: &sim::Scenario,
        speed: f64,
    ) -> (Self, Subscriber<NavState>, Subscriber<Estimates>) {
        let tmp = tempfile::tempdir().expect("tmp");
        let rec = tmp.path().join("rec");
        sinsctl_commands::simulate::simulate(scenario, &rec).expect("simulate");
        let prefix = unique_prefix("faults");
        let iox = IpcConfig::with_prefix(&prefix).iceoryx2(Path::new("test")).expect("iox");
        let (node, _) = create_node("faults-test", &iox).expect("node");
        let ports = PortConfig::realtime();
        let nav = Subscriber::<NavState>::create(&node, &ports).expect("nav sub");
        let est = Subscriber::<Estimates>::create(&node, &ports).expect("est sub");
        let health = health_subscriber(&node).expect("health");
        let mut replay = Replay::prepare(&rec, &iox, ports, Speed::Times(speed)).expect("replay");
        let spec = SystemSpec {
            work: tmp.path().join("daemons"),
            nav_toml: rec.join("nav.toml"),
            timing: Timing::Realtime,
            sensors: Sensors { gnss: true, log: true },
            prefix,
            command: DaemonCommand::Binaries(binaries()),
        };
        let mut system = System::start(&spec).expect("start daemons");
        system.wait_ready(&health, Duration::from_secs(30)).expect("ready");
        std::thread::sleep(Duration::from_millis(300));
        replay.go();
        let h = Self { _tmp: tmp, spec, system: Some(system), replay: Some(replay), node: Some(node), iox };
        (h, nav, est)
    }

    fn system(&mut self) -> &mut System {
        self.system.as_mut().expect("system")
    }

    fn kill(&mut self, name: &str) {
        let pid = self.system().pid(name).expect("pid");
        signal(pid, rustix::process::Signal::KILL);
    }
}

impl Drop for Harness {
    fn drop(&mut self) {
        if std::thread::panicking() {
            for d in sinsd::system::launch::DAEMONS {
                let log =
                    std::fs::read_to_string(self.spec.work.join(format!("{d}.log"))).unwrap_or_default();
                let tail: Vec<&str> = log.lines().rev().take(6).collect();
                eprintln!("== {d}\n{}", tail.into_iter().rev().collect::<Vec<_>>().join("\n"));
            }
        }
        if let Some(mut s) = self.system.take() {
            s.stop();
        }
        drop(self.replay.take());
        drop(self.node.take());
        // The daemons killed with SIGKILL left their resources; a new node removes
        // those of dead nodes (runtime::create_node), then the prefix's last file.
        drop(create_node("faults-cleanup", &self.iox));
        let _ = remove_global_segment(&self.iox);
        let left: Vec<String> = std::fs::read_dir("/dev/shm")
            .map(|d| d.filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned())).collect())
            .unwrap_or_default();
        let prefix = self.spec.prefix.clone();
        let left: Vec<&String> = left.iter().filter(|n| n.starts_with(&prefix)).collect();
        if !std::thread::panicking() {
            assert!(left.is_empty(), "left in /dev/shm: {left:?}");
        }
    }
}

/// Receive into `v` until `done` holds for the last message or `wall` passed.
fn collect_until<T: runtime::Message + Copy>(
    sub: &Subscriber<T>,
    v: &mut Vec<T>,
    wall: Duration,
    done: impl Fn(&T) -> bool,
) {
    let end = Instant::now() + wall;
    while Instant::now() < end && !v.last().is_some_and(&done) {
        sub.drain(|m| v.push(m)).expect("receive");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Receive for `wall` and return what came.
fn collect<T: runtime::Message>(sub: &Subscriber<T>, wall: Duration) -> Vec<T> {
    let end = Instant::now() + wall;
    let mut v = Vec::new();
    while Instant::now() < end {
        sub.drain(|m| v.push(m)).expect("receive");
        std::thread::sleep(Duration::from_millis(2));
    }
    v
}

#[test]
fn killed_estimator_does_not_stop_the_attitude_and_resumes_its_covariance() {
    let (mut h, nav, est) = Harness::start(10.0);
    // 4 s of wall time = 120 s of sensor time: the filter has converged in GNSS mode.
    let before = collect(&est, Duration::from_secs(4));
    let last = *before.last().expect("estimates before the kill");
    h.kill("sinsd-estimator");
    let _ = nav.drain(|_| {});
    let wall = Duration::from_secs(2);
    let during = collect(&nav, wall);
    // Expected rate: 100 Hz × 30 = 3000 samples/s of wall time; allow 25 % for a
    // loaded 2-core machine (safe overflow never blocks the integrator).
    let expected = IMU_HZ * SPEED * wall.as_secs_f64();
    assert!(
        during.len() as f64 > 0.75 * expected,
        "{} NavStates in 2 s without the estimator, expected ~{expected}",
        during.len()
    );
    let spec = h.spec.clone();
    h.system().restart(&spec, "sinsd-estimator").expect("restart");
    let after = collect(&est, Duration::from_secs(4));
    let first = after.first().expect("estimates after the restart");
    // The covariance survived: every 1σ after the restart is the one before the
    // kill grown by at most some seconds of process noise — and not the initial
    // one (the position σ, pinned by two minutes of GNSS, is far below it).
    // Lower bound 0.85: the first estimate after the restart follows the GNSS
    // epochs that arrived while it restarted (2 s of wall time at 30× is up to a
    // minute of sensor time), and the states still converging 2 minutes into GNSS
    // keep shrinking: one CI run saw dv_u at 0.934 of its value before the kill.
    for i in 0..shared_types::messages::N_STATES {
        let (b, a) = (last.sigma[i], first.sigma[i]);
        assert!(
            a <= 1.05 * b + 1e-12 && a >= 0.85 * b,
            "{}: σ {b} before, {a} after the restart",
            Estimates::STATE_NAMES[i]
        );
    }
    let cfg = pipeline::RunConfig::from_file(&h.spec.nav_toml).expect("nav.toml");
    let initial = pipeline::EstimatorNode::initial_sigma(&cfg).expect("initial σ");
    let pos_e = first.sigma[Estimates::POS];
    assert!(pos_e < 0.5 * initial[3], "position E σ {pos_e} m after the restart vs initial {} m", initial[3]);
}

#[test]
fn killed_integrator_resumes_flagged_not_valid() {
    let (mut h, nav, _est) = Harness::start(10.0);
    let before = collect(&nav, Duration::from_secs(3));
    let last = *before.last().expect("navigation before the kill");
    assert!(last.header.has(NavState::ATTITUDE_VALID) && last.mode() == Ok(NavMode::Navigating));
    h.kill("sinsd-integrator");
    // 1.5 s at 30× is 45 s of sensor time, more than the IMU history holds
    // (runtime::IMU_HISTORY, 20.48 s at 100 Hz): samples are truly lost.
    std::thread::sleep(Duration::from_millis(1500));
    let _ = nav.drain(|_| {});
    let spec = h.spec.clone();
    h.system().restart(&spec, "sinsd-integrator").expect("restart");
    let after = collect(&nav, Duration::from_secs(3));
    let first = after.first().expect("navigation after the restart");
    assert_eq!(
        first.header.flags & (NavState::ATTITUDE_VALID | NavState::POSITION_VALID),
        0,
        "validity bits cleared"
    );
    assert_eq!(first.mode(), Ok(NavMode::Aligning));
    // Resumed, not reinitialised: the position is the one before the kill, moved by
    // at most the ship's speed (10 m/s) over the sensor time of the outage.
    let gap_s = (first.header.sensor_time_ns - last.header.sensor_time_ns) as f64 * 1e-9;
    let (mn, me) = (6.36e6, 6.36e6 * last.lat.cos());
    let d = (((first.lat - last.lat) * mn).powi(2) + ((first.lon - last.lon) * me).powi(2)).sqrt();
    assert!(d < 12.0 * gap_s + 50.0, "moved {d} m in a {gap_s} s outage");
    assert!(first.heading.is_finite() && first.v_n.iter().all(|v| v.is_finite()));
}

#[test]
fn a_consumer_that_stops_reading_does_not_slow_the_integrator() {
    let (h, nav, _est) = Harness::start(5.0);
    // A subscriber that never reads: its queue fills, iceoryx2 overwrites the
    // oldest samples (safe overflow), the publisher never waits for it.
    let stuck = Subscriber::<NavState>::create(h.node.as_ref().expect("node"), &PortConfig::realtime())
        .expect("stuck");
    std::thread::sleep(Duration::from_secs(1));
    let _ = nav.drain(|_| {});
    let wall = Duration::from_secs(2);
    let got = collect(&nav, wall);
    let expected = IMU_HZ * SPEED * wall.as_secs_f64();
    assert!(
        got.len() as f64 > 0.75 * expected,
        "{} NavStates in 2 s with a stuck consumer, expected ~{expected}",
        got.len()
    );
    assert!(stuck.has_pending().expect("pending"), "the stuck consumer's queue holds samples");
    drop(stuck);
}

/// The crash drill for the integrator (issue 20, "Done when"): replay at 5×,
/// `kill -9` mid-run, restart after 1 s as `Restart=on-failure` with
/// `RestartSec=1` would. 1 s of wall time plus the start-up is 5–10 s of sensor
/// time, inside the IMU history (20.48 s at 100 Hz), so the restarted integrator
/// integrates every sample after its saved state: the states it publishes again
/// for the times it had already published are the same solution, its sequence
/// numbers continue, and it is valid from its first state on.
///
/// Bounds from the physics, not from timing: a state re-integrated from the saved
/// one over the same samples differs only by the coning history the restart
/// forgets (≪ 1 µrad over a second of a ship's rates) and the last correction
/// if it came after the save; both far below 0.1 σ of the heading (σ ≈ 1e-3 rad
/// two minutes into GNSS). So the heading at an overlapping sequence number must
/// agree to 0.1 published σ, and no sensor time may be missing after the restart.
#[test]
fn crash_drill_killed_integrator_catches_up_without_losing_a_sample() {
    let (mut h, nav, _est) = Harness::start_at(10.0, 5.0);
    // 24.3 s of wall time at 5× ≈ 121.5 s of sensor time: converged in GNSS mode,
    // and killed between two saves (they follow the 1 Hz epochs), so that some
    // states are published a second time.
    let before = collect(&nav, Duration::from_millis(24_300));
    let last = *before.last().expect("navigation before the kill");
    assert!(last.header.has(NavState::HEADING_VALID) && last.mode() == Ok(NavMode::Navigating));
    h.kill("sinsd-integrator");
    let mut before = before;
    before.extend(collect(&nav, Duration::from_millis(1000)));
    let spec = h.spec.clone();
    h.system().restart(&spec, "sinsd-integrator").expect("restart");
    let after = collect(&nav, Duration::from_secs(8));
    let first = *after.first().expect("navigation after the restart");
    let last = *before.last().expect("before");
    // Valid from the first state on, no jump announced.
    assert!(
        first.header.has(NavState::ATTITUDE_VALID | NavState::HEADING_VALID),
        "flags {:#x}",
        first.header.flags
    );
    assert_eq!(first.mode(), Ok(NavMode::Navigating));
    assert_eq!(first.header.reset_counter, last.header.reset_counter);
    // It resumed at or before the last state published before the kill (the
    // state file is at most one epoch or one second old), not after a gap.
    assert!(
        first.header.sequence <= last.header.sequence + 1,
        "first sequence after the restart {} after the last before it {}",
        first.header.sequence,
        last.header.sequence
    );
    // Every IMU sample after the saved state was integrated: consecutive states
    // 10 ms apart (the IMU interval) until the stream of the test ends.
    for w in after.windows(2) {
        let dt = w[1].header.sensor_time_ns - w[0].header.sensor_time_ns;
        let ds = w[1].header.sequence.wrapping_sub(w[0].header.sequence);
        assert!(
            ds != 1 || dt == 10_000_000,
            "sample missing after the restart: {} ns between sequences {} and {}",
            dt,
            w[0].header.sequence,
            w[1].header.sequence
        );
    }
    let received_seqs: std::collections::BTreeSet<u64> = after.iter().map(|n| n.header.sequence).collect();
    let (lo, hi) = (first.header.sequence, after.last().expect("after").header.sequence);
    let lost = (lo..=hi).filter(|q| !received_seqs.contains(q)).count();
    // The test's own subscriber may lose samples on a loaded machine (safe
    // overflow, 256 samples = 0.5 s at 5×); the integrator's sequence has no gap
    // (checked above where two consecutive arrived). Most must have arrived.
    assert!(lost * 10 < (hi - lo) as usize, "{lost} of {} sequences not received", hi - lo);
    // The same solution at the sequences published both before and after.
    let by_seq: std::collections::HashMap<u64, NavState> =
        before.iter().map(|n| (n.header.sequence, *n)).collect();
    let mut overlap = 0;
    for a in &after {
        if let Some(b) = by_seq.get(&a.header.sequence) {
            overlap += 1;
            assert_eq!(a.header.sensor_time_ns, b.header.sensor_time_ns);
            let d = shared_types::conventions::wrap_pi(a.heading - b.heading).abs();
            assert!(
                d <= 0.1 * b.sigma_heading,
                "heading at sequence {} differs by {d} rad, σ {}",
                a.header.sequence,
                b.sigma_heading
            );
        }
    }
    eprintln!(
        "drill: {} states before, {} after; first after the restart: sequence {} (last before {}), {overlap} overlapping",
        before.len(),
        after.len(),
        first.header.sequence,
        last.header.sequence
    );
}

/// The crash drill for the IMU daemon (issue 20, "Done when"): a 10-minute
/// voyage with a 90° turn (90–190 s), GNSS until 250 s then the log, replayed at
/// 5×; `kill -9` of `sinsd-imu` after the turn, restarted after 1 s. The samples
/// the replay sent meanwhile are lost for good (its injection service keeps one),
/// so the integrator sees a gap of several seconds of sensor time and carries the
/// solution across it (docs/faults-imu.md, "Gap recovery").
///
/// Bounds from the physics, not from timing: the first state after the gap must
/// already be fit to use (valid, or degraded with its σ), and over the next 250 s
/// of sensor time the heading error against the simulation's truth must be
/// within 3 published σ in ≥ 95 % of the 1 Hz rows — whatever the gap's length
/// came out as on the loaded machine. The wall time from the kill to that state
/// is printed (1 s of restart plus the daemon's start-up).
#[test]
fn crash_drill_killed_imu_daemon_is_carried_across_degraded_with_an_honest_heading_sigma() {
    let mut scenario = sim::Scenario {
        duration_s: 480.0,
        nav_schedule: sim::NavSchedule::Automatic,
        turns: vec![sim::Turn { start_s: 90.0, ..sim::Turn::default() }],
        ..sim::Scenario::default()
    };
    scenario.gnss.available_until_s = Some(250.0);
    let (mut h, nav, _est) = Harness::start_with(&scenario, 5.0);
    let ns = |t_s: f64| (t_s * 1e9) as i64;
    let mut before = Vec::new();
    // The kill after the turn and 30 s of straight leg (the history the bounds
    // come from), with GNSS.
    collect_until(&nav, &mut before, Duration::from_secs(120), |n: &NavState| {
        n.header.sensor_time_ns >= ns(222.0)
    });
    let last = *before.last().expect("navigation before the kill");
    assert!(last.header.sensor_time_ns >= ns(222.0), "replay too slow: at {} ns", last.header.sensor_time_ns);
    assert_eq!(last.header.flags & NavState::VALID_MASK, NavState::VALID_MASK);
    h.kill("sinsd-imu");
    let killed = Instant::now();
    std::thread::sleep(Duration::from_secs(1));
    let spec = h.spec.clone();
    h.system().restart(&spec, "sinsd-imu").expect("restart");
    let t_kill = last.header.sensor_time_ns;
    let mut after = Vec::new();
    // Drain what was in flight, then wait for the first state after the gap.
    let gap_end = |n: &NavState| n.header.sensor_time_ns > t_kill + ns(0.5);
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut first_after: Option<(NavState, Duration)> = None;
    while Instant::now() < deadline && first_after.is_none() {
        nav.drain(|m| {
            if first_after.is_none() && gap_end(&m) {
                first_after = Some((m, killed.elapsed()));
            }
            after.push(m);
        })
        .expect("receive");
        std::thread::sleep(Duration::from_millis(1));
    }
    let (first, delay) = first_after.expect("navigation after the IMU restart");
    let last_before_gap =
        after.iter().chain(before.iter()).filter(|n| !gap_end(n)).map(|n| n.header.sensor_time_ns).max();
    let gap_s = (first.header.sensor_time_ns - last_before_gap.unwrap_or(t_kill)) as f64 * 1e-9;
    eprintln!(
        "imu drill: gap {gap_s:.2} s of sensor time; first state after it {:.3} s of wall time after the kill, \
         flags {:#x}, heading σ {:.3}° (before {:.4}°), level σ {:.4}°, reset_counter {} (before {})",
        delay.as_secs_f64(),
        first.header.flags,
        first.sigma_heading.to_degrees(),
        last.sigma_heading.to_degrees(),
        first.sigma_level_n[0].to_degrees(),
        first.header.reset_counter,
        last.header.reset_counter
    );
    assert!(gap_s > 0.25, "no sample lost ({gap_s} s): the drill did not make a gap");
    // Fit to use from the first state on: degraded (not invalid) with its σ, or valid.
    assert_eq!(first.mode(), Ok(NavMode::Navigating));
    assert!(
        first.header.has(NavState::DEGRADED) || first.header.has(NavState::VALID_MASK),
        "flags {:#x}",
        first.header.flags
    );
    assert!(first.header.has(NavState::POSITION_VALID | NavState::VELOCITY_VALID));
    assert!(first.sigma_heading.is_finite() && first.sigma_heading > last.sigma_heading);
    assert_eq!(first.header.reset_counter, last.header.reset_counter + 1, "the jump is announced");
    // 250 s of sensor time after the kill.
    collect_until(&nav, &mut after, Duration::from_secs(120), |n: &NavState| {
        n.header.sensor_time_ns >= t_kill + ns(250.0)
    });
    let truth: std::collections::HashMap<i64, recording::NavRow> =
        recording::Recording::open(h.spec.nav_toml.parent().expect("rec"))
            .expect("recording")
            .truth()
            .expect("truth")
            .expect("truth.csv")
            .map(|r| r.expect("truth row"))
            .map(|r| ((r.t_s * 1e9).round() as i64, r))
            .collect();
    let mut rows = 0;
    let mut within = 0;
    let mut worst: f64 = 0.0;
    for n in after.iter().filter(|n| {
        n.header.sensor_time_ns >= t_kill
            && n.header.sensor_time_ns <= t_kill + ns(250.0)
            && n.header.sensor_time_ns % 1_000_000_000 == 0
    }) {
        let Some(tr) = truth.get(&n.header.sensor_time_ns) else { continue };
        let err = shared_types::conventions::wrap_pi(n.heading - tr.heading_deg.to_radians()).abs();
        let ratio = err / n.sigma_heading;
        worst = worst.max(ratio);
        rows += 1;
        within += usize::from(ratio <= 3.0);
    }
    eprintln!(
        "imu drill: heading within 3σ in {within} of {rows} 1 Hz rows ({:.1} %), worst |error|/σ {worst:.2}",
        100.0 * within as f64 / rows.max(1) as f64
    );
    // The test's subscriber may lose states on a loaded machine (safe overflow):
    // most of the 250 rows must have arrived.
    assert!(rows >= 200, "{rows} rows of 250");
    assert!(within as f64 >= 0.95 * rows as f64, "{within} of {rows}");
}

/// After `kill -9` of all six daemons the next start cleans up their dead
/// iceoryx2 nodes without a warning storm (issue 20, item 7): every daemon finds
/// the same six dead nodes at once; one that another daemon is cleaning up is
/// waited for (`runtime::create_node`), not reported. Counted in the daemons' own
/// logs after the restart: no warning about dead-node cleanup, and the cleanup
/// itself reported (info lines).
#[test]
fn after_kill_9_of_all_six_the_next_start_cleans_up_without_a_warning_storm() {
    let (mut h, nav, _est) = Harness::start(2.0);
    let _ = collect(&nav, Duration::from_secs(2));
    let daemons = sinsd::system::launch::DAEMONS;
    for d in daemons {
        h.kill(d);
    }
    std::thread::sleep(Duration::from_millis(500));
    let work = h.spec.work.clone();
    let log = |d: &str| std::fs::read_to_string(work.join(format!("{d}.log"))).unwrap_or_default();
    let before: Vec<usize> = daemons.iter().map(|d| log(d).len()).collect();
    let spec = h.spec.clone();
    for d in daemons {
        h.system().restart(&spec, d).expect("restart");
    }
    // Running again: states flow (the replay goes on, 2 min of recording at 30×).
    let again = collect(&nav, Duration::from_secs(3));
    let (mut cleanup_warnings, mut warnings, mut cleaned) = (0, 0, 0);
    for (d, b) in daemons.iter().zip(&before) {
        let text = log(d);
        for line in text.get(*b..).unwrap_or_default().lines() {
            let warn = line.contains("WARN");
            warnings += usize::from(warn);
            let about_cleanup = line.contains("dead node")
                || line.contains("AnotherInstance")
                || line.contains("stale resources");
            cleanup_warnings += usize::from(warn && about_cleanup);
            cleaned += usize::from(line.contains("dead iceoryx2 nodes cleaned up"));
            if warn {
                eprintln!("{d}: {line}");
            }
        }
    }
    eprintln!(
        "restart after kill -9 of all six: {cleanup_warnings} cleanup warnings, {warnings} warnings in all, \
         {cleaned} daemons reported a cleanup, {} states received in 3 s",
        again.len()
    );
    assert_eq!(cleanup_warnings, 0, "cleanup warnings after the restart");
    assert!(cleaned >= 1, "no daemon reported the dead nodes' cleanup");
    assert!(!again.is_empty(), "no navigation after the restart");
}
