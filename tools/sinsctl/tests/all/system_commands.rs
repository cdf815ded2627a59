//! `sinsctl status`, `monitor` and `record` against publishers made by the test
//! itself (no daemons): each test has its own iceoryx2 prefix, publishes what
//! the daemons would (Health, NavState, the three sensor streams) with the
//! runtime's real-time ports, runs the command function and checks what it
//! printed and returned. Commands that block run in a thread with a generous
//! timeout, so a failure is a failed test rather than a hung one. The shared
//! memory of each prefix is removed at the end (after every node is gone).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use recording::{GnssRow, ImuRow, LogRow};
use runtime::{IpcConfig, Message, PortConfig, Publisher, create_node};
use shared_types::messages::{
    Advice, AidingMode, GnssFix, Header, Health, ImuSample, LogSpeed, NavMode, NavState,
};
use shared_types::services::{self, Topic};
use sinsctl_commands::monitor::{MonitorOptions, monitor};
use sinsctl_commands::record::{RecordOptions, StopReason, record};
use sinsctl_commands::status::status;
use sinsd::system::launch::DAEMONS;
use sinsd::system::unique_prefix;

/// Anything that blocks waits at most this long (the tests take about a second or two).
const TIMEOUT: Duration = Duration::from_secs(30);

fn cfg_file() -> &'static Path {
    Path::new("--iceoryx2-config")
}

/// The test's prefix; removes what iceoryx2 keeps for it when dropped. Create it
/// first, so that it is dropped after every node of the test.
struct Prefix {
    ipc: IpcConfig,
}

impl Prefix {
    fn new(tag: &str) -> Self {
        Self { ipc: IpcConfig::with_prefix(&unique_prefix(tag)) }
    }
    fn name(&self) -> &str {
        self.ipc.prefix.as_deref().unwrap_or_default()
    }
}

impl Drop for Prefix {
    fn drop(&mut self) {
        if let Ok(iox) = self.ipc.iceoryx2(cfg_file()) {
            let _ = runtime::remove_global_segment(&iox);
        }
    }
}

/// A thread that publishes until told to stop; it creates its own node and
/// ports (iceoryx2 ports cannot move between threads) and says when they exist.
struct Background {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<anyhow::Result<()>>>,
}

impl Background {
    fn start(
        ipc: &IpcConfig,
        body: impl FnOnce(&IpcConfig, &dyn Fn(), &AtomicBool) -> anyhow::Result<()> + Send + 'static,
    ) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = mpsc::channel();
        let (ipc, flag) = (ipc.clone(), Arc::clone(&stop));
        let handle = std::thread::spawn(move || {
            let ready = move || {
                let _ = ready_tx.send(());
            };
            body(&ipc, &ready, &flag)
        });
        ready_rx.recv_timeout(TIMEOUT).expect("publisher thread ready");
        Self { stop, handle: Some(handle) }
    }

    fn finish(mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(h) = self.handle.take() {
            h.join().expect("publisher thread panicked").expect("publisher thread failed");
        }
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// Run `f` on its own thread and wait for it at most [`TIMEOUT`].
fn with_timeout<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(TIMEOUT).expect("the command finished in time")
}

/// Publish a Health report for each of `names` every 100 ms (`tweak` edits each).
fn health_publisher(ipc: &IpcConfig, names: Vec<&'static str>, tweak: fn(&str, &mut Health)) -> Background {
    Background::start(ipc, move |ipc, ready, stop| {
        let iox = ipc.iceoryx2(cfg_file())?;
        let (node, _) = create_node("test-health", &iox)?;
        let out = Publisher::<Health>::create(&node, &PortConfig::realtime())?;
        ready();
        while !stop.load(Ordering::SeqCst) {
            for (i, name) in names.iter().enumerate() {
                let mut h = Health::new(name)?;
                h.pid = 4000 + u32::try_from(i)?;
                h.uptime_ns = 3_723_000_000_000;
                h.input_rate_hz = 100.0;
                h.output_rate_hz = 100.0;
                tweak(name, &mut h);
                out.send(h)?;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        Ok(())
    })
}

#[test]
fn status_lists_daemons_flags_and_the_missing_one() {
    let p = Prefix::new("st_missing");
    let names: Vec<&str> = DAEMONS.iter().copied().filter(|d| *d != "sinsd-gnss").collect();
    let bg = health_publisher(&p.ipc, names, |name, h| {
        if name == "sinsd-estimator" {
            h.header.set(Health::INPUT_STALE, true);
        }
        if name == "sinsd-integrator" {
            h.set_last_error(2, runtime::clock::monotonic_ns() - 5_000_000_000, "gate burst");
        }
    });
    let mut buf = Vec::new();
    let t0 = Instant::now();
    let s = status(&p.ipc, cfg_file(), Duration::from_millis(1500), &mut buf).expect("status");
    assert!(t0.elapsed() >= Duration::from_millis(1500));
    bg.finish();
    let text = String::from_utf8_lossy(&buf);
    assert!(!s.healthy(), "{text}");
    assert_eq!(s.missing, vec!["sinsd-gnss"], "{text}");
    assert_eq!(s.daemons.len(), 5, "{text}");
    let est = s.daemon("sinsd-estimator").expect("estimator seen");
    assert_eq!(est.bad_flags(), vec!["stale"]);
    let integ = s.daemon("sinsd-integrator").expect("integrator seen");
    assert!(integ.has_error() && integ.bad_flags().is_empty());
    assert_eq!(s.dead_nodes, 0);
    assert!(text.lines().any(|l| l.starts_with("sinsd-gnss") && l.contains("not running")), "{text}");
    assert!(text.lines().any(|l| l.starts_with("sinsd-estimator") && l.contains("stale")), "{text}");
    assert!(
        text.contains("code 2, 5 s ago: gate burst") || text.contains("code 2, 6 s ago: gate burst"),
        "{text}"
    );
    assert!(text.contains("1:02:03") && text.contains("4001"), "{text}");
    assert!(text.contains("NOT healthy: sinsd-gnss not running; sinsd-estimator stale"), "{text}");
    assert!(text.contains("5 of 6 daemons reporting") && text.contains("no dead iceoryx2 nodes"), "{text}");
}

#[test]
fn status_of_a_healthy_system() {
    let p = Prefix::new("st_ok");
    let bg = health_publisher(&p.ipc, DAEMONS.to_vec(), |_, _| {});
    let mut buf = Vec::new();
    let s = status(&p.ipc, cfg_file(), Duration::from_millis(1200), &mut buf).expect("status");
    bg.finish();
    let text = String::from_utf8_lossy(&buf);
    assert!(s.healthy(), "{text}");
    assert!(s.missing.is_empty() && s.daemons.len() == 6, "{text}");
    assert!(s.daemons.iter().all(|d| d.reports >= 2), "{text}");
    assert!(text.contains("6 of 6 daemons reporting") && text.trim_end().ends_with("healthy"), "{text}");
}

/// The supervisor's advice, published once before `status` starts (as once a
/// minute in a real system): the real-time port's history of 1 hands it to the
/// late-joining status at the publisher's next `update_connections` (the
/// supervisor calls it on every tick), and status prints it (docs/advisor.md).
#[test]
fn status_shows_the_latest_maneuver_advice() {
    let p = Prefix::new("st_advice");
    let bg = health_publisher(&p.ipc, DAEMONS.to_vec(), |_, _| {});
    let adv = Background::start(&p.ipc, |ipc, ready, stop| {
        let iox = ipc.iceoryx2(cfg_file())?;
        let (node, _) = create_node("test-advice", &iox)?;
        let out = Publisher::<Advice>::create(&node, &PortConfig::realtime())?;
        out.send(Advice {
            best_angle: 90f64.to_radians(),
            best_rate: 1f64.to_radians(),
            heading_sigma_rms_best: (4.44 / 60.0f64).to_radians(),
            heading_sigma_rms_straight: (10.48 / 60.0f64).to_radians(),
            heading_sigma_now: (12.0 / 60.0f64).to_radians(),
            best_delay_ns: 0,
            horizon_ns: 6 * 3_600_000_000_000,
            candidates: 11,
            ..Advice::default()
        })?;
        ready();
        // What sinsd-supervisor does on each tick: hand the history to late joiners.
        while !stop.load(Ordering::SeqCst) {
            out.update_connections()?;
            std::thread::sleep(Duration::from_millis(100));
        }
        Ok(())
    });
    let mut buf = Vec::new();
    let s = status(&p.ipc, cfg_file(), Duration::from_millis(1200), &mut buf).expect("status");
    adv.finish();
    bg.finish();
    let text = String::from_utf8_lossy(&buf);
    assert!(s.advice.is_some_and(|a| a.candidates == 11), "{text}");
    assert!(
        text.contains("turn 90° to starboard at 1.00°/s now") && text.contains("4.44′ against 10.48′"),
        "{text}"
    );
    assert!(s.healthy() && text.trim_end().ends_with("healthy"), "{text}");
}

/// A NavState publisher at 200 Hz: heading 123.456°, navigating with GNSS.
fn nav_publisher(ipc: &IpcConfig) -> Background {
    Background::start(ipc, |ipc, ready, stop| {
        let iox = ipc.iceoryx2(cfg_file())?;
        let (node, _) = create_node("test-nav", &iox)?;
        let out = Publisher::<NavState>::create(&node, &PortConfig::realtime())?;
        ready();
        let mut k: i64 = 0;
        while !stop.load(Ordering::SeqCst) {
            let mut n = NavState::default();
            n.header.sensor_time_ns = 1_000_000_000 + k * 10_000_000;
            n.header.set(NavState::ATTITUDE_VALID | NavState::HEADING_VALID, true);
            n.heading = 123.456f64.to_radians();
            n.pitch = 0.5f64.to_radians();
            n.roll = -1.25f64.to_radians();
            n.attitude_rates = [0.01f64.to_radians(), 0.0, 0.0];
            n.lat = 59.9f64.to_radians();
            n.lon = 30.3f64.to_radians();
            n.h = 1.5;
            n.v_n = [3.0, 4.0, 0.0];
            n.sigma_heading = 0.05f64.to_radians();
            n.set_mode(NavMode::Navigating);
            n.set_aiding(AidingMode::Observation);
            out.send(n)?;
            k += 1;
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(())
    })
}

#[test]
fn monitor_prints_count_lines() {
    let p = Prefix::new("mon");
    let bg = nav_publisher(&p.ipc);
    let ipc = p.ipc.clone();
    let (s, text) = with_timeout(move || {
        let mut buf = Vec::new();
        let s = monitor(&ipc, cfg_file(), MonitorOptions { rate_hz: 20.0, count: Some(3) }, None, &mut buf)
            .map_err(|e| format!("{e:#}"));
        (s, String::from_utf8_lossy(&buf).into_owned())
    });
    bg.finish();
    let s = s.expect("monitor");
    let data: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!((s.lines, data.len()), (3, 3), "{text}");
    for l in &data {
        assert!(l.contains("hdg 123.456 pitch  +0.500 roll  -1.250 deg"), "{l}");
        assert!(l.contains("lat 59.900000 lon 30.300000 deg h 1.5 m"), "{l}");
        assert!(l.contains("speed 5.00 m/s") && l.contains("sigma_hdg 0.050 deg"), "{l}");
        assert!(l.contains("Navigating/Observation  valid att,hdg"), "{l}");
    }
    assert!(s.received >= 3 && s.drops == 0 && !s.by_signal, "{s:?}");
}

#[test]
fn monitor_refuses_a_service_of_another_layout() {
    let p = Prefix::new("mon_layout");
    let iox = p.ipc.iceoryx2(cfg_file()).expect("iceoryx2 config");
    let (node, _) = create_node("test-wrong", &iox).expect("node");
    // Health messages on the NavState service: what a build from other message
    // definitions would look like to this one.
    let wrong = Topic { service: services::NAV_STATE, event: services::NAV_STATE_EVENT, ..Health::TOPIC };
    let squatter = Publisher::<Health>::create_on(&node, &PortConfig::realtime(), wrong).expect("publisher");
    let mut buf = Vec::new();
    let e = monitor(&p.ipc, cfg_file(), MonitorOptions { rate_hz: 10.0, count: Some(1) }, None, &mut buf)
        .expect_err("another layout must be refused");
    let text = format!("{e:#}");
    assert!(text.contains("sinsd/nav_state/v1"), "{text}");
    assert!(text.contains("layout hash") || text.contains("payload type"), "{text}");
    drop(squatter);
    drop(node);
}

#[test]
fn monitor_and_record_explain_a_lockstep_system() {
    let p = Prefix::new("mon_lockstep");
    let iox = p.ipc.iceoryx2(cfg_file()).expect("iceoryx2 config");
    let (node, _) = create_node("test-lockstep", &iox).expect("node");
    let nav = Publisher::<NavState>::create(&node, &PortConfig::lockstep()).expect("nav publisher");
    let imu = Publisher::<ImuSample>::create(&node, &PortConfig::lockstep()).expect("imu publisher");
    let mut buf = Vec::new();
    let e = monitor(&p.ipc, cfg_file(), MonitorOptions { rate_hz: 10.0, count: Some(1) }, None, &mut buf)
        .expect_err("a lockstep service cannot be opened in real time");
    let text = format!("{e:#}");
    assert!(text.contains("sinsd/nav_state/v1") && text.contains("lockstep"), "{text}");
    let tmp = tempfile::tempdir().expect("tempdir");
    let opts = RecordOptions { out: tmp.path().join("r"), csv: false, duration: Some(TIMEOUT) };
    let e = record(&p.ipc, cfg_file(), &opts, None, &mut buf).expect_err("lockstep");
    let text = format!("{e:#}");
    assert!(text.contains("sinsd/imu/v1") && text.contains("lockstep"), "{text}");
    drop((nav, imu));
    drop(node);
}

const NAV_TOML: &str = "[initial]\nlat_deg = 59.9\nlon_deg = 30.3\nh_m = 0\nheading_deg = 0\n\
    pitch_deg = 0\nroll_deg = 0\nve_mps = 0\nvn_mps = 0\nvu_mps = 0\n";

#[test]
fn record_writes_what_was_published_and_sinsctl_run_reads_it() {
    let p = Prefix::new("rec");
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("rec");
    // What the ingest daemons would publish: 2 s of a stationary IMU at 100 Hz,
    // GNSS and log at 1 Hz.
    let imu_rows: Vec<ImuRow> = (1..=200)
        .map(|k| ImuRow {
            // k / 100, the double nearest the decimal time (what a CSV gives): it
            // survives the integer-nanosecond message time exactly.
            t_s: f64::from(k) / 100.0,
            dtheta_rad: [1e-7 * f64::from(k % 7), 7.3e-7, 0.0],
            dv_mps: [0.0, 0.0, 0.0981],
        })
        .collect();
    let gnss_rows: Vec<GnssRow> = (1..=2)
        .map(|k| GnssRow {
            t_s: f64::from(k),
            lat_deg: 59.9,
            lon_deg: 30.3,
            h_m: 0.0,
            v_enu_mps: [0.0, 0.0, 0.0],
            sigma_pos_m: Some(3.0),
            sigma_vel_mps: if k == 1 { None } else { Some(0.1) },
        })
        .collect();
    let log_rows: Vec<LogRow> =
        (1..=2).map(|k| LogRow { t_s: f64::from(k), v_long_mps: 0.0, v_trans_mps: None }).collect();

    let iox = p.ipc.iceoryx2(cfg_file()).expect("iceoryx2 config");
    let (node, _) = create_node("test-sensors", &iox).expect("node");
    let ports = PortConfig::realtime();
    let imu_out = Publisher::<ImuSample>::create(&node, &ports).expect("imu publisher");
    let gnss_out = Publisher::<GnssFix>::create(&node, &ports).expect("gnss publisher");
    let log_out = Publisher::<LogSpeed>::create(&node, &ports).expect("log publisher");

    let (ipc, out_dir) = (p.ipc.clone(), dir.clone());
    let (done_tx, done_rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        let opts = RecordOptions { out: out_dir, csv: true, duration: Some(TIMEOUT) };
        let r = record(&ipc, cfg_file(), &opts, None, &mut buf).map_err(|e| format!("{e:#}"));
        let _ = done_tx.send((r, String::from_utf8_lossy(&buf).into_owned()));
    });
    // Send only once the recorder subscribes (fewer than its queue of 256 per
    // stream, so nothing can overflow even before it reads).
    let deadline = Instant::now() + TIMEOUT;
    while imu_out.subscribers() == 0 || gnss_out.subscribers() == 0 || log_out.subscribers() == 0 {
        assert!(Instant::now() < deadline, "the recorder never subscribed");
        std::thread::sleep(Duration::from_millis(5));
    }
    for r in &gnss_rows {
        gnss_out.send(pipeline::convert::gnss_fix(r)).expect("send gnss");
    }
    for r in &log_rows {
        log_out.send(pipeline::convert::log_speed(r)).expect("send log");
    }
    let mut prev = None;
    for r in &imu_rows {
        imu_out.send(pipeline::convert::imu_sample(r, prev)).expect("send imu");
        prev = Some(r.t_s);
    }
    for end in [&imu_out as &dyn SendEnd, &gnss_out, &log_out] {
        end.send_end();
    }
    let (r, text) = done_rx.recv_timeout(TIMEOUT).expect("record finished in time");
    drop((imu_out, gnss_out, log_out));
    drop(node);
    let s = r.unwrap_or_else(|e| panic!("record failed: {e}\n{text}"));
    assert_eq!(s.stopped, StopReason::EndOfStream, "{text}");
    assert_eq!((s.imu.written, s.gnss.written, s.log.written), (200, 2, 2), "{text}");
    assert_eq!((s.drops(), s.imu.refused + s.gnss.refused + s.log.refused), (0, 0), "{text}");
    assert!(s.imu.ended && text.contains("end of the IMU stream"), "{text}");

    let streams = recording::binary::open_sensor_streams(&dir, None).expect("open the recording");
    assert_eq!(streams.format, recording::binary::Format::Binary);
    let imu: Vec<ImuRow> = streams.imu.collect::<Result<_, _>>().expect("imu rows");
    let gnss: Vec<GnssRow> = streams.gnss.expect("gnss file").collect::<Result<_, _>>().expect("gnss rows");
    let log: Vec<LogRow> = streams.log.expect("log file").collect::<Result<_, _>>().expect("log rows");
    assert_same(&imu, &imu_rows);
    // GNSS angles went to radians and back: compare with what the message says.
    let sent_gnss: Vec<GnssRow> =
        gnss_rows.iter().map(|r| pipeline::convert::gnss_row(&pipeline::convert::gnss_fix(r))).collect();
    assert_same(&gnss, &sent_gnss);
    assert_same(&log, &log_rows);
    let csv = s.csv.expect("csv export");
    assert_eq!((csv.imu, csv.gnss, csv.log), (200, Some(2), Some(2)));
    assert!(dir.join("imu.csv").is_file() && dir.join("gnss.csv").is_file());

    // `sinsctl run DIR` navigates it (binary recordings are detected).
    std::fs::write(tmp.path().join("nav.toml"), NAV_TOML).expect("write nav.toml");
    let run_out = tmp.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_sinsctl"))
        .arg("run")
        .arg(&dir)
        .arg("--config")
        .arg(tmp.path().join("nav.toml"))
        .arg("--out")
        .arg(&run_out)
        .output()
        .expect("spawn sinsctl run");
    assert!(o.status.success(), "sinsctl run: {}", String::from_utf8_lossy(&o.stderr));
    let nav = std::fs::read_to_string(run_out.join("nav.csv")).expect("nav.csv");
    assert!(nav.lines().count() > 1, "nav.csv: {nav}");

    // A second recording into the same directory is refused (it would mix files).
    let e = record(
        &p.ipc,
        cfg_file(),
        &RecordOptions { out: dir.clone(), csv: false, duration: None },
        None,
        &mut Vec::new(),
    )
    .expect_err("existing recording");
    assert!(format!("{e:#}").contains("imu.sinsrec already exists"), "{e:#}");
}

/// Equal row lists, reporting the first difference only.
fn assert_same<T: PartialEq + std::fmt::Debug>(got: &[T], want: &[T]) {
    assert_eq!(got.len(), want.len(), "row count");
    if let Some(i) = (0..got.len()).find(|&i| got[i] != want[i]) {
        panic!("row {i}: got {:?}, want {:?}", got[i], want[i]);
    }
}

/// The END_OF_STREAM marker of any stream.
trait SendEnd {
    fn send_end(&self);
}

impl<M: Message + Default> SendEnd for Publisher<M> {
    fn send_end(&self) {
        let mut m = M::default();
        m.header_mut().set(Header::END_OF_STREAM, true);
        self.send(m).expect("send END_OF_STREAM");
    }
}

#[test]
fn record_stops_after_its_time_limit_without_publishers() {
    let p = Prefix::new("rec_time");
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("empty");
    let ipc = p.ipc.clone();
    let d = dir.clone();
    let (r, text) = with_timeout(move || {
        let mut buf = Vec::new();
        let opts = RecordOptions { out: d, csv: false, duration: Some(Duration::from_millis(300)) };
        let r = record(&ipc, cfg_file(), &opts, None, &mut buf).map_err(|e| format!("{e:#}"));
        (r, String::from_utf8_lossy(&buf).into_owned())
    });
    let s = r.expect("record");
    assert_eq!(s.stopped, StopReason::Duration, "{text}");
    assert_eq!((s.imu.written, s.gnss.file.as_ref(), s.log.file.as_ref()), (0, None, None), "{text}");
    assert!(text.contains("no IMU sample arrived"), "{text}");
    // The empty IMU file is still a complete, readable recording.
    let streams = recording::binary::open_sensor_streams(&dir, None).expect("open");
    assert_eq!(streams.imu.count(), 0);
    assert!(streams.gnss.is_none() && streams.log.is_none());
}

/// `sinsctl monitor` as a process, its stdout read line by line on a thread.
fn spawn_monitor(prefix: &str) -> (Child, mpsc::Receiver<String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sinsctl"))
        .args(["monitor", "--prefix", prefix, "--rate-hz", "20"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn sinsctl monitor");
    let stdout = child.stdout.take().expect("piped stdout");
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (child, rx)
}

/// Wait for the first data line of a monitor.
fn first_data_line(lines: &mpsc::Receiver<String>) -> String {
    let deadline = Instant::now() + TIMEOUT;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let l = lines.recv_timeout(left).expect("a data line from sinsctl monitor");
        if !l.starts_with('#') {
            return l;
        }
    }
}

fn kill(pid: u32, signal: &str) {
    let ok = Command::new("kill").args([signal, &pid.to_string()]).status().expect("run kill").success();
    assert!(ok, "kill {signal} {pid}");
}

fn wait_exit(child: &mut Child) -> std::process::ExitStatus {
    let deadline = Instant::now() + TIMEOUT;
    loop {
        if let Some(s) = child.try_wait().expect("wait") {
            return s;
        }
        assert!(Instant::now() < deadline, "sinsctl monitor did not exit");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn monitor_exits_cleanly_on_sigint() {
    let p = Prefix::new("mon_int");
    let bg = nav_publisher(&p.ipc);
    let (mut child, lines) = spawn_monitor(p.name());
    assert!(first_data_line(&lines).contains("hdg 123.456"));
    kill(child.id(), "-INT");
    let st = wait_exit(&mut child);
    bg.finish();
    assert!(st.success(), "{st}");
    let rest: Vec<String> = lines.try_iter().collect();
    assert!(rest.iter().any(|l| l.contains("stopped by signal")), "{rest:?}");
}

#[test]
fn status_counts_a_dead_node() {
    let p = Prefix::new("st_dead");
    let bg = nav_publisher(&p.ipc);
    let (mut child, lines) = spawn_monitor(p.name());
    first_data_line(&lines);
    // SIGKILL: the monitor's node stays behind as a dead node.
    kill(child.id(), "-KILL");
    wait_exit(&mut child);
    let mut buf = Vec::new();
    let s = status(&p.ipc, cfg_file(), Duration::from_secs(1), &mut buf).expect("status");
    bg.finish();
    let text = String::from_utf8_lossy(&buf);
    assert_eq!(s.dead_nodes, 1, "{text}");
    assert!(text.contains("1 dead iceoryx2 node(s) found, their stale resources removed"), "{text}");
    assert!(!s.healthy() && s.missing.len() == 6, "{text}");
}
