//! The daemons fed through the real sensor interfaces — GNSS and log as NMEA 0183
//! over UDP loopback, the IMU as binary frames (docs/imu-frame.md) over a
//! pseudo-terminal — navigate like the CSV replay of what they received, and
//! `sinsd-nmea-out` sends a heading that a test consumer receives and parses.
//!
//! Data: a simulated 40 s of the paper's ship (sensor errors, GNSS and log at
//! 1 Hz). The GNSS and log rows are written as NMEA (GGA, RMC, GST, VBW; a garbage
//! datagram every 10 s); the receiver first sends one epoch without a fix, as a
//! receiver does before its first fix. The IMU rows are sent as frames on the
//! IMU's own clock (origin 7 s, unrelated to the host's), with a few garbage bytes
//! on the line every 5 s. Everything is paced at 1x by one thread: each item
//! leaves at T0 + t.
//!
//! Two comparisons, each with what it can be expected to show whatever the
//! machine's scheduling:
//! 1. **The interfaces** against what was sent: every frame, fix and log sample
//!    arrives, the increments bit for bit, the IMU time base is the IMU's clock
//!    plus one offset that moves at most at the slew limit (100 ppm,
//!    docs/imu-frame.md "Time"), no measurement is stamped before it was sent.
//!    The NMEA, imported by `sinsctl import-nmea`, is also the CSV of a `sinsctl
//!    run` whose solution is reported beside the live one (its difference depends
//!    on the scheduling of the first frame and of the receipts: docs/nmea.md,
//!    "The interfaces test's findings").
//! 2. **The navigation** against `sinsctl run` on the daemons' own input messages
//!    as they were stamped (captured by this test from the ingest daemons'
//!    services): the same samples and measurements on the same time stamps, so
//!    the time-base effects (the first frame's delay, the receipt delays) are in
//!    both runs. What real time still changes is bounded in the test below.
//!    The HDT heard must be the daemons' heading to its 2 decimals (inside the
//!    range of the daemon rows' headings ± 0.015°: rounding plus the motion
//!    between rows).

use std::io::Write;
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use e2e_tests::{Table, daemon_binaries, nmea_writer};
use imu_frame::{Frame, Status, encode};
use nmea0183::Sentence;
use pipeline::convert::{gnss_row, imu_row, log_row};
use recording::{
    GnssReader, GnssRow, GnssWriter, ImuReader, ImuRow, ImuWriter, LogReader, LogRow, LogWriter,
};
use runtime::{Input, IpcConfig, Message, PortConfig, Subscriber, create_node, remove_global_segment};
use shared_types::messages::{FilterEpoch, GnssFix, Header, ImuSample, LogSpeed};
use sim::Scenario;
use sinsctl_commands::import_nmea::import_nmea;
use sinsctl_commands::run::{FileOutputs, run_with_config_file};
use sinsctl_commands::simulate::simulate;
use sinsd::system::launch::{health_subscriber, signal};
use sinsd::system::recorder::Recorder;
use sinsd::system::unique_prefix;

const DURATION_S: f64 = 40.0;
/// The first seconds of filtering, whose corrections are large (the first fix moves
/// the position by metres): reported apart in the comparison with the import.
const SETTLE_S: f64 = 3.0;
/// Queue of the test's own subscribers to the ingest daemons' messages: more than
/// the run's 4001 IMU samples, so that none is overwritten however late the test
/// reads them.
const CAPTURE_BUFFER: usize = 8192;
/// The rows within this time after a whole second, where the 1 Hz epochs are: one
/// run may have applied the epoch's correction and the other not yet (a real-time
/// correction lands when it arrives). Compared apart, against the size of a
/// correction.
const EPOCH_ROWS_S: f64 = 0.05;
/// What real time may still change at the other rows (≥ 90 ms after an epoch's
/// sample), between the daemons and the replay of their own inputs. A measurement
/// paired a few samples late is compared with the state at its own time (the
/// estimator propagates it over the difference), and a correction that lands L
/// late leaves what its parts move in L: δv̂·L of position, g·δψ̂·L of velocity.
/// With L < 90 ms (else the row would still show the whole correction) and the
/// largest corrections of the replay (the jumps of its rows at the epochs: 0.04 m/s
/// of velocity, level below 0.07° with the roll motion in it): 0.004 m and
/// 0.001 m/s. Bounds: ten times that, 0.05 m and 0.01 m/s; heading and level
/// 0.05 σ (an attitude correction lands whole; what remains is the coupling of
/// the velocity difference, below 1e-3 σ). Measured on the loaded 2-core machine
/// (load 7–9, first-frame delay τ up to 12 ms, fixes paired up to 2 samples
/// late): at most 0.001 m, 0.0002 m/s, 0.003 σ, 0.002 σ.
const REAL_TIME_POSITION_M: f64 = 0.05;
const REAL_TIME_VELOCITY_MPS: f64 = 0.01;
const REAL_TIME_HEADING_SIGMA: f64 = 0.05;
const REAL_TIME_LEVEL_SIGMA: f64 = 0.05;
/// At the epoch rows the difference is at most the correction still pending in one
/// run: the largest is the first fix's, 3.3 m (the replay's jump at 1 s).
const EPOCH_ROW_POSITION_M: f64 = 6.0;
/// The IMU clock's reading at recording time 0 [ns].
const IMU_ORIGIN_NS: u64 = 7_000_000_000;

fn rows<R: Iterator<Item = Result<T, E>>, T, E: std::fmt::Debug>(r: R) -> Vec<T> {
    r.map(|x| x.expect("row")).collect()
}

/// What the sender sends when.
enum Item {
    Imu(Vec<u8>),
    Gnss(String),
    Log(String),
}

/// The NMEA of the GNSS and log rows (`e2e_tests::nmea_writer`: GGA, RMC, GST and
/// VBW; a garbage line between GGA and RMC every 10 s), as (time, item) and as the
/// prefixed log that `import-nmea` reads.
fn nmea(gnss: &[GnssRow], log: &[LogRow]) -> (Vec<(f64, Item)>, String) {
    let (mut items, mut text) = (Vec::new(), String::new());
    let mut put = |t: f64, line: String, gnss: bool| {
        text += &format!("{t:.3} {line}");
        items.push((t, if gnss { Item::Gnss(line) } else { Item::Log(line) }));
    };
    // One epoch without a fix a second before the first fix. A live epoch is
    // complete once it has every sentence kind of the epochs before it
    // (`nmea0183::gnss::EpochAssembler`); the first epoch has none before it and
    // would wait for the next second's GGA, so its fix would reach the filter 1 s
    // after its time. A receiver talks before its first fix, and this epoch teaches
    // the assembler its sentence set.
    if let Some(first) = gnss.first() {
        let t = first.t_s - 1.0;
        for line in nmea_writer::no_fix_lines(t) {
            put(t, line, true);
        }
    }
    for (k, g) in gnss.iter().enumerate() {
        let [gga, rmc, gst] = nmea_writer::gnss_lines(g);
        put(g.t_s, gga, true);
        if k % 10 == 5 {
            put(g.t_s, "\x01\x02garbage\r\n".into(), true);
        }
        put(g.t_s, rmc, true);
        put(g.t_s, gst, true);
    }
    for l in log {
        put(l.t_s, nmea_writer::log_line(l), false);
    }
    (items, text)
}

fn imu_items(imu: &[ImuRow]) -> Vec<(f64, Item)> {
    imu.iter()
        .enumerate()
        .map(|(k, r)| {
            let f = Frame {
                sequence: k as u32,
                sensor_time_ns: IMU_ORIGIN_NS + (r.t_s * 1e9).round() as u64,
                status: Status(0),
                temperature_cdeg: 2500,
                delta_angle: r.dtheta_rad,
                delta_velocity: r.dv_mps,
            };
            let mut b = Vec::new();
            if k % 500 == 250 {
                b.extend_from_slice(b"\xa5\x00noise");
            }
            b.extend_from_slice(&encode(&f));
            (r.t_s, Item::Imu(b))
        })
        .collect()
}

struct Daemons(Vec<(String, Child)>);

impl Daemons {
    fn check_alive(&mut self, work: &Path) -> anyhow::Result<()> {
        for (name, c) in &mut self.0 {
            if let Some(s) = c.try_wait()? {
                let log = std::fs::read_to_string(work.join(format!("{name}.log"))).unwrap_or_default();
                anyhow::bail!("{name} exited with {s}:\n{log}");
            }
        }
        Ok(())
    }
}

impl Drop for Daemons {
    fn drop(&mut self) {
        for (_, c) in &self.0 {
            signal(c.id(), rustix::process::Signal::TERM);
        }
        let end = Instant::now() + Duration::from_secs(5);
        for (_, c) in &mut self.0 {
            while c.try_wait().ok().flatten().is_none() && Instant::now() < end {
                std::thread::sleep(Duration::from_millis(10));
            }
            if c.try_wait().ok().flatten().is_none() {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

/// The config of daemon `name`: each daemon's file has only its own keys.
fn config(work: &Path, name: &str, nav_toml: &Path, prefix: &str, extra: &str) -> PathBuf {
    let mut t = "timing = \"realtime\"\nstall_timeout_s = 5.0\n".to_string();
    if matches!(name, "sinsd-integrator" | "sinsd-estimator" | "sinsd-supervisor") {
        t += &format!("nav = {:?}\n", nav_toml.display().to_string());
    }
    if matches!(name, "sinsd-integrator" | "sinsd-estimator") {
        t += "[sensors]\ngnss = true\nlog = true\n";
    }
    t += &format!("[ipc]\nprefix = {prefix:?}\n[log]\nlevel = \"info\"\njournald = \"off\"\n");
    t += extra;
    let p = work.join(format!("{name}.toml"));
    std::fs::write(&p, t).expect("config");
    p
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("port")
}

fn col(t: &Table, n: &str) -> usize {
    t.columns.iter().position(|c| c == n).expect("column")
}

/// The largest differences of a live solution from a reference one: heading and
/// level in the reference's σ, position and velocity (E, N).
#[derive(Debug, Default)]
struct Diff {
    compared: usize,
    heading_sigma: f64,
    level_sigma: f64,
    position_m: f64,
    velocity_mps: f64,
    /// Times of the largest level and position differences [s since T0].
    at: (f64, f64),
    /// Position and level before `SETTLE_S`, where `Diff::position_m` and
    /// `Diff::level_sigma` are after it (`compare_interpolated` only).
    early: Option<(f64, f64)>,
    near: Option<(f64, f64)>,
}

impl std::fmt::Display for Diff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} rows, heading {:.3} σ, level {:.3} σ, position {:.3} m, velocity {:.4} m/s \
             (largest level difference at {:.2} s, position at {:.2} s)",
            self.compared,
            self.heading_sigma,
            self.level_sigma,
            self.position_m,
            self.velocity_mps,
            self.at.0,
            self.at.1
        )?;
        if let Some((p, l)) = self.near {
            write!(f, "; at the epoch rows: position {p:.3} m, level {l:.3} σ")?;
        }
        if let Some((p, l)) = self.early {
            write!(f, "; before {SETTLE_S} s: position {p:.2} m, level {l:.3} σ")?;
        }
        Ok(())
    }
}

impl Diff {
    /// Add the differences of live row `r` from the reference row `q` (`q` gives
    /// the σ; `at(name)` the reference value at `r`'s time).
    fn add(&mut self, t: f64, r: &[f64], b: &Table, q: &[f64], a: &Table, at: impl Fn(&str) -> f64) {
        let angle = |n: &str| ((r[col(b, n)] - at(n) + 540.0).rem_euclid(360.0) - 180.0).abs();
        let dlat = (r[col(b, "lat_deg")] - at("lat_deg")).to_radians() * 6.37e6;
        let dlon =
            (r[col(b, "lon_deg")] - at("lon_deg")).to_radians() * 6.37e6 * at("lat_deg").to_radians().cos();
        let level = angle("pitch_deg").max(angle("roll_deg")) / q[col(a, "level_sigma_deg")];
        self.compared += 1;
        if self.early.is_some() && t < SETTLE_S {
            let e = self.early.get_or_insert((0.0, 0.0));
            *e = (e.0.max(dlat.hypot(dlon)), e.1.max(level));
            return;
        }
        self.heading_sigma = self.heading_sigma.max(angle("heading_deg") / q[col(a, "heading_sigma_deg")]);
        if level > self.level_sigma {
            (self.level_sigma, self.at.0) = (level, t);
        }
        if dlat.hypot(dlon) > self.position_m {
            (self.position_m, self.at.1) = (dlat.hypot(dlon), t);
        }
        for n in ["ve_mps", "vn_mps"] {
            self.velocity_mps = self.velocity_mps.max((r[col(b, n)] - at(n)).abs());
        }
    }
}

/// Live rows `b` against the import's replay `a`, whose rows are on the 0.1 s grid
/// from 0: a live row is at a sample of its own (T0 + t + τ), so the batch state is
/// interpolated linearly to its time (10 ms at most from a batch row; the
/// interpolation error is below 1e-4 m at the ship's accelerations).
fn compare_interpolated(a: &Table, b: &Table, t0_s: f64) -> Diff {
    let mut d = Diff { early: Some((0.0, 0.0)), ..Diff::default() };
    for r in &b.rows {
        let t = r[0] - t0_s;
        let k = (t * 10.0).floor() as usize;
        let (Some(q0), Some(q1)) = (a.rows.get(k), a.rows.get(k + 1)) else { continue };
        let f = (t - q0[0]) / (q1[0] - q0[0]);
        let at = |n: &str| {
            let i = col(a, n);
            let d = if n.ends_with("_deg") && !n.starts_with("la") && !n.starts_with("lo") {
                (q1[i] - q0[i] + 540.0).rem_euclid(360.0) - 180.0
            } else {
                q1[i] - q0[i]
            };
            q0[i] + f * d
        };
        d.add(t, r, b, q0, a, at);
    }
    d
}

/// Live rows `b` against the replay `a` of the daemons' own inputs: both write a row
/// at the first sample at or after each slot of the grid anchored at their first
/// sample, and the samples and their times are the same, so each live row has a
/// reference row at its exact time.
fn compare_same_times(a: &Table, b: &Table) -> Diff {
    let key = |t: f64| (t * 1e6).round() as i64;
    let rows: std::collections::HashMap<i64, &Vec<f64>> = a.rows.iter().map(|q| (key(q[0]), q)).collect();
    let t_first = a.rows.first().map_or(0.0, |q| q[0]);
    let mut d = Diff::default();
    for r in &b.rows {
        let Some(q) = rows.get(&key(r[0])) else { continue };
        let t = r[0] - t_first;
        if t.fract() < EPOCH_ROWS_S {
            let mut e = Diff::default();
            e.add(t, r, b, q, a, |n| q[col(a, n)]);
            let n = d.near.get_or_insert((0.0, 0.0));
            *n = (n.0.max(e.position_m), n.1.max(e.level_sigma));
            d.compared += 1;
            continue;
        }
        d.add(t, r, b, q, a, |n| q[col(a, n)]);
    }
    d
}

/// The captured messages as a recording directory (imu.csv, gnss.csv, log.csv) on
/// the daemons' time stamps.
fn write_recording(dir: &Path, imu: &[ImuSample], gnss: &[GnssFix], log: &[LogSpeed]) {
    std::fs::create_dir_all(dir).expect("recording dir");
    let none: &[&str] = &[];
    let mut w = ImuWriter::create(dir.join("imu.csv"), none).expect("imu.csv");
    for m in imu {
        w.write(&imu_row(m)).expect("imu row");
    }
    w.flush().expect("imu.csv");
    let mut w = GnssWriter::create(dir.join("gnss.csv"), none).expect("gnss.csv");
    for m in gnss {
        w.write(&gnss_row(m)).expect("gnss row");
    }
    w.flush().expect("gnss.csv");
    let mut w = LogWriter::create(dir.join("log.csv"), none).expect("log.csv");
    for m in log {
        w.write(&log_row(m)).expect("log row");
    }
    w.flush().expect("log.csv");
}

/// Every message the subscriber holds (the end-of-stream marker left out); fails
/// if the queue lost any.
fn captured<T: Message>(sub: &Subscriber<T>) -> Vec<T> {
    let mut v = Vec::new();
    sub.drain(|m| {
        if !m.header().has(Header::END_OF_STREAM) {
            v.push(m);
        }
    })
    .expect("drain the capture");
    assert_eq!(sub.drops(), 0, "the capture of {} lost messages", T::TOPIC.service);
    v
}

fn sleep_until_ns(due: i64) {
    let now = runtime::clock::monotonic_ns();
    if due > now {
        std::thread::sleep(Duration::from_nanos((due - now) as u64));
    }
}

#[test]
fn nmea_over_udp_and_imu_frames_over_a_pty_navigate_like_the_csv_replay() {
    let tmp = tempfile::tempdir().expect("tempdir");
    if std::env::var_os("INTERFACES_TEST_KEEP").is_some() {
        eprintln!("keeping {}", tmp.path().display());
    }
    let rec = tmp.path().join("rec");
    simulate(&Scenario { duration_s: DURATION_S, ..Scenario::default() }, &rec).expect("simulate");
    let imu: Vec<ImuRow> = rows(ImuReader::open(rec.join("imu.csv")).expect("imu.csv"));
    let gnss: Vec<GnssRow> = rows(GnssReader::open(rec.join("gnss.csv")).expect("gnss.csv"));
    let log: Vec<LogRow> = rows(LogReader::open(rec.join("log.csv")).expect("log.csv"));
    // The receiver and the log start talking 1 s after the IMU: a fix stamped at the
    // very first IMU sample would be used or not depending on which of the two
    // transports' delays is smaller (tens of µs), a coin toss the comparison must
    // not depend on.
    let gnss: Vec<GnssRow> = gnss.into_iter().filter(|g| g.t_s >= 0.5).collect();
    let log: Vec<LogRow> = log.into_iter().filter(|l| l.t_s >= 0.5).collect();
    let (nmea_items, nmea_text) = nmea(&gnss, &log);

    // The reference: the NMEA imported back to CSV, beside the same imu.csv.
    let imported = tmp.path().join("imported");
    std::fs::write(tmp.path().join("voyage.nmea"), &nmea_text).expect("write nmea");
    import_nmea(&tmp.path().join("voyage.nmea"), &imported, &Default::default()).expect("import");
    std::fs::copy(rec.join("imu.csv"), imported.join("imu.csv")).expect("copy imu");
    let nav_toml = tmp.path().join("nav.toml");
    let text =
        std::fs::read_to_string(rec.join("nav.toml")).expect("nav.toml") + "\n[output]\nnav_rate_hz = 10\n";
    std::fs::write(&nav_toml, text).expect("nav.toml");
    let batch = tmp.path().join("batch");
    run_with_config_file(&imported, Some(&nav_toml), &batch).expect("batch run");

    // The daemons, on their sensor interfaces.
    let (master, slave) = serialport::TTYPort::pair().expect("pty pair");
    let pty = serialport::SerialPort::name(&slave).expect("pty name");
    let (gport, lport) = (free_udp_port(), free_udp_port());
    let consumer = UdpSocket::bind("127.0.0.1:0").expect("consumer");
    consumer.set_read_timeout(Some(Duration::from_millis(50))).expect("timeout");
    let prefix = unique_prefix("ifaces");
    let work = tmp.path().join("daemons");
    std::fs::create_dir_all(&work).expect("work");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(&nav_toml).expect("iox");
    let ports = PortConfig::realtime();
    let (node, _) = create_node("interfaces-test", &iox).expect("node");
    let recorder = Recorder::new(&node, &ports).expect("recorder");
    let health = health_subscriber(&node).expect("health");
    // The ingest daemons' messages, created before the daemons so that the services
    // have room for the whole run in this queue.
    let capture = PortConfig { buffer: CAPTURE_BUFFER, ..PortConfig::realtime() };
    let imu_in = Subscriber::<ImuSample>::create(&node, &capture).expect("IMU capture");
    let gnss_in = Subscriber::<GnssFix>::create(&node, &capture).expect("GNSS capture");
    let log_in = Subscriber::<LogSpeed>::create(&node, &capture).expect("log capture");
    let epoch_in = Subscriber::<FilterEpoch>::create(&node, &capture).expect("filter epoch capture");
    let bins = daemon_binaries();
    let sources = [
        ("sinsd-supervisor", String::new()),
        ("sinsd-estimator", String::new()),
        ("sinsd-integrator", String::new()),
        ("sinsd-imu", format!("[source]\nkind = \"imu-frame\"\ntransport = \"serial\"\ndevice = {pty:?}\n")),
        (
            "sinsd-gnss",
            format!("[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"127.0.0.1:{gport}\"\n"),
        ),
        (
            "sinsd-log",
            format!("[source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"127.0.0.1:{lport}\"\n"),
        ),
        (
            "sinsd-nmea-out",
            format!(
                "[output]\ntalker = \"HE\"\nudp = \"{}\"\niec450_source = \"HE0001\"\n[output.rates_hz]\nHDT = 10.0\n",
                consumer.local_addr().expect("addr")
            ),
        ),
    ];
    let mut daemons = Daemons(Vec::new());
    for (name, extra) in &sources {
        let cfg = config(&work, name, &nav_toml, &prefix, extra);
        let log = std::fs::File::create(work.join(format!("{name}.log"))).expect("log");
        let child = Command::new(bins.join(name))
            .arg("--config")
            .arg(&cfg)
            .env("RUST_LOG", "info")
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .spawn()
            .expect("spawn");
        daemons.0.push(((*name).to_string(), child));
    }
    // Ready: every daemon has reported health.
    let mut seen = std::collections::HashSet::new();
    let end = Instant::now() + Duration::from_secs(30);
    while seen.len() < sources.len() {
        health
            .drain(|h| {
                if let Ok(n) = h.daemon_name() {
                    seen.insert(n.to_string());
                }
            })
            .expect("health");
        daemons.check_alive(&work).expect("daemons alive");
        assert!(Instant::now() < end, "not ready: {seen:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
    for i in recorder.inputs() {
        i.connect().expect("connect");
    }
    for i in [&imu_in as &dyn Input, &gnss_in, &log_in, &epoch_in] {
        i.connect().expect("connect the capture");
    }

    // T0 on a whole second of CLOCK_MONOTONIC (the output grids then fall on the
    // batch run's times), 0.5 s or more ahead.
    let t0_ns = (runtime::clock::monotonic_ns() / 1_000_000_000 + 2) * 1_000_000_000;
    let mut items = imu_items(&imu);
    items.extend(nmea_items);
    items.sort_by(|a, b| a.0.total_cmp(&b.0));
    let sender = std::thread::spawn(move || {
        let mut master = master;
        // The pty's write timeout (the pair's default is short): a loaded machine
        // may deschedule sinsd-imu long enough to fill the pty buffer for a moment.
        serialport::SerialPort::set_timeout(&mut master, Duration::from_secs(5)).expect("pty timeout");
        let tx = UdpSocket::bind("127.0.0.1:0").expect("sender");
        for (t, item) in items {
            sleep_until_ns(t0_ns + (t * 1e9).round() as i64);
            match item {
                Item::Imu(b) => master.write_all(&b).expect("pty write"),
                Item::Gnss(l) => drop(tx.send_to(l.as_bytes(), ("127.0.0.1", gport)).expect("gnss send")),
                Item::Log(l) => drop(tx.send_to(l.as_bytes(), ("127.0.0.1", lport)).expect("log send")),
            }
        }
        master
    });
    // The heading consumer.
    let heard = std::sync::Arc::new(std::sync::Mutex::new(Vec::<f64>::new()));
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let listener = {
        let (heard, stop) = (heard.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut dec = nmea0183::Decoder::new();
            let mut buf = [0_u8; 2048];
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                if let Ok(n) = consumer.recv(&mut buf) {
                    dec.datagram(&buf[..n], |r| {
                        if let Ok(d) = r
                            && let Sentence::Hdt(h) = d.sentence
                            && let Some(deg) = h.heading_deg
                        {
                            heard.lock().expect("lock").push(deg);
                        }
                    });
                }
            }
        })
    };

    let t_end_s = (t0_ns as f64) * 1e-9 + imu.last().expect("imu").t_s - 0.05;
    let deadline = Instant::now() + Duration::from_secs_f64(DURATION_S + 15.0);
    let cfg = pipeline::config::RunConfig::from_file(&nav_toml).expect("cfg");
    let join = pipeline::output_join(&cfg, true, true).expect("join");
    let out = tmp.path().join("live");
    let mut sink = FileOutputs::create(&out, true).expect("outputs");
    let r = recorder.run(join, &mut sink, None, |t| {
        daemons.check_alive(&work)?;
        anyhow::ensure!(t < t_end_s && Instant::now() < deadline, "end of data");
        Ok(())
    });
    match r {
        Err(e) if e.to_string() == "end of data" => {}
        other => panic!("recorder: {other:?}"),
    }
    sink.flush().expect("flush");
    let _master = sender.join().expect("sender");
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    listener.join().expect("listener");
    let got_imu = captured(&imu_in);
    let got_gnss = captured(&gnss_in);
    let got_log = captured(&log_in);
    let got_epochs = captured(&epoch_in);
    drop(daemons);
    drop((imu_in, gnss_in, log_in, epoch_in));
    drop(recorder);
    drop(health);
    drop(node);
    let _ = remove_global_segment(&iox);
    let imu_log = std::fs::read_to_string(work.join("sinsd-imu.log")).unwrap_or_default();
    eprintln!("{}", imu_log.lines().filter(|l| l.contains("IMU")).collect::<Vec<_>>().join("\n"));

    let t0_s = t0_ns as f64 * 1e-9;
    let hdt = heard.lock().expect("lock").clone();

    // 1. The interfaces, against what was sent. Every frame arrived, bit for bit.
    assert_eq!(got_imu.len(), imu.len(), "IMU samples published by sinsd-imu");
    let frame_ns = |r: &ImuRow| (IMU_ORIGIN_NS + (r.t_s * 1e9).round() as u64) as i64;
    let offset0 = got_imu[0].header.sensor_time_ns - frame_ns(&imu[0]);
    let mut worst_drift = (0.0_f64, 0.0_f64);
    for (m, r) in got_imu.iter().zip(&imu) {
        assert_eq!(
            (m.delta_angle_b, m.delta_velocity_b),
            (r.dtheta_rad, r.dv_mps),
            "increments of the frame at {} s",
            r.t_s
        );
        // The time base is the IMU clock plus an offset that moves at most at the
        // slew limit, 100 ppm of IMU time (docs/imu-frame.md, "Time"), whatever the
        // delays of the reads; 1 µs for the rounding of the times to ns.
        let drift = ((m.header.sensor_time_ns - frame_ns(r)) - offset0) as f64;
        let allowed = 1e-4 * (r.t_s - imu[0].t_s) * 1e9 + 1_000.0;
        assert!(
            drift.abs() <= allowed,
            "IMU time base moved {drift} ns by {} s (slew limit {allowed} ns)",
            r.t_s
        );
        if drift.abs() > worst_drift.0.abs() {
            worst_drift = (drift, r.t_s);
        }
    }
    // The first frame's delay beyond the time it was sent: how late sinsd-imu stamps
    // every sample at the start (it decays at the slew limit).
    let tau_s = (offset0 - (t0_ns - IMU_ORIGIN_NS as i64)) as f64 * 1e-9;
    // Every reference epoch and log sample arrived, none stamped before it was sent
    // (sensor time = receipt, latency_s = 0), with the imported values (the same
    // codec: to 1e-9° and 1e-9 m, m/s after the degree-radian round trip).
    let imported_gnss: Vec<GnssRow> =
        rows(GnssReader::open(imported.join("gnss.csv")).expect("imported gnss"));
    let imported_log: Vec<LogRow> = rows(LogReader::open(imported.join("log.csv")).expect("imported log"));
    assert_eq!((got_gnss.len(), imported_gnss.len()), (gnss.len(), gnss.len()), "GNSS fixes");
    assert_eq!((got_log.len(), imported_log.len()), (log.len(), log.len()), "log samples");
    // NMEA has no vertical velocity: NaN in both.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 || (a.is_nan() && b.is_nan());
    let mut receipt_delay_s = 0.0_f64;
    for ((m, sent), want) in got_gnss.iter().zip(&gnss).zip(&imported_gnss) {
        let due = t0_ns + (sent.t_s * 1e9).round() as i64;
        assert!(m.header.sensor_time_ns >= due, "GNSS fix of {} s stamped before it was sent", sent.t_s);
        receipt_delay_s = receipt_delay_s.max((m.header.sensor_time_ns - due) as f64 * 1e-9);
        let g = gnss_row(m);
        let same = close(g.lat_deg, want.lat_deg)
            && close(g.lon_deg, want.lon_deg)
            && close(g.h_m, want.h_m)
            && (0..3).all(|i| close(g.v_enu_mps[i], want.v_enu_mps[i]))
            && g.sigma_pos_m.zip(want.sigma_pos_m).is_some_and(|(a, b)| close(a, b));
        assert!(same, "GNSS fix of {} s: {g:?}, imported {want:?}", sent.t_s);
    }
    for ((m, sent), want) in got_log.iter().zip(&log).zip(&imported_log) {
        let due = t0_ns + (sent.t_s * 1e9).round() as i64;
        assert!(m.header.sensor_time_ns >= due, "log sample of {} s stamped before it was sent", sent.t_s);
        receipt_delay_s = receipt_delay_s.max((m.header.sensor_time_ns - due) as f64 * 1e-9);
        let l = log_row(m);
        assert!(
            close(l.v_long_mps, want.v_long_mps),
            "log sample of {} s: {l:?}, imported {want:?}",
            sent.t_s
        );
    }
    eprintln!(
        "interfaces: {} frames, {} fixes, {} log samples; first-frame delay τ = {:.3} ms, time base moved by at most {:.1} µs (at {:.1} s), receipt delays up to {:.3} ms",
        got_imu.len(),
        got_gnss.len(),
        got_log.len(),
        tau_s * 1e3,
        worst_drift.0 * 1e-3,
        worst_drift.1,
        receipt_delay_s * 1e3
    );

    // The live solution against the batch run of the imported NMEA, reported: its
    // difference depends on the first frame's delay τ and on the receipt delays,
    // which decide at which IMU sample each fix is used (GNSS and log, stamped
    // right, are paired with IMU samples stamped τ late; docs/nmea.md, "The
    // interfaces test's findings"): the machine's scheduling, not the code.
    let a = Table::read(&batch.join("nav.csv")).expect("batch nav");
    let b = Table::read(&out.join("nav.csv")).expect("daemon nav");
    let vs_import = compare_interpolated(&a, &b, t0_s);
    eprintln!("live vs the import's replay: {vs_import}");

    // 2. The navigation against `sinsctl run` on the daemons' own inputs. What real
    // time still changes: the integrator pairs a measurement with the first sample
    // it integrates after the measurement arrived (the replay: the first sample at
    // or after its time), and applies a correction when it arrives (the replay: at
    // its epoch's sample).
    let sample_ns: Vec<i64> = got_imu.iter().map(|m| m.header.sensor_time_ns).collect();
    let late_by = |meas_ns: i64, epoch_ns: i64| {
        sample_ns.partition_point(|&t| t < epoch_ns) - sample_ns.partition_point(|&t| t < meas_ns)
    };
    let (mut late_gnss, mut late_log) = (0, 0);
    for e in &got_epochs {
        if e.header.has(FilterEpoch::HAS_GNSS) {
            late_gnss = late_gnss.max(late_by(e.gnss.header.sensor_time_ns, e.header.sensor_time_ns));
        }
        if e.header.has(FilterEpoch::HAS_LOG) {
            late_log = late_log.max(late_by(e.log.header.sensor_time_ns, e.header.sensor_time_ns));
        }
    }
    eprintln!(
        "pairing: {} epochs, GNSS up to {late_gnss} samples late, log up to {late_log}",
        got_epochs.len()
    );
    let received = tmp.path().join("received");
    write_recording(&received, &got_imu, &got_gnss, &got_log);
    let reference = tmp.path().join("reference");
    run_with_config_file(&received, Some(&nav_toml), &reference).expect("reference run");
    let r = Table::read(&reference.join("nav.csv")).expect("reference nav");
    let vs_reference = compare_same_times(&r, &b);
    eprintln!("live vs the replay of its own inputs: {vs_reference}; {} HDT", hdt.len());
    if std::env::var_os("INTERFACES_TEST_KEEP").is_some() {
        let _ = tmp.keep();
    }
    assert_eq!(vs_reference.compared, b.rows.len(), "every live row has its replay row at the same time");
    assert!(
        vs_reference.compared as f64 > 9.0 * (DURATION_S - 1.0),
        "{} rows compared",
        vs_reference.compared
    );
    assert!(vs_reference.heading_sigma < REAL_TIME_HEADING_SIGMA, "heading: {vs_reference}");
    assert!(vs_reference.level_sigma < REAL_TIME_LEVEL_SIGMA, "level: {vs_reference}");
    assert!(vs_reference.position_m < REAL_TIME_POSITION_M, "position: {vs_reference}");
    assert!(vs_reference.velocity_mps < REAL_TIME_VELOCITY_MPS, "velocity: {vs_reference}");
    let (near_position_m, _) = vs_reference.near.unwrap_or_default();
    assert!(near_position_m < EPOCH_ROW_POSITION_M, "position at the epoch rows: {vs_reference}");

    // HDT at 10 Hz over ~39 s of navigation; each value is a daemon heading rounded.
    let headings: Vec<f64> = b.rows.iter().map(|r| r[col(&b, "heading_deg")]).collect();
    assert!(hdt.len() as f64 > 5.0 * (DURATION_S - 3.0), "{} HDT heard", hdt.len());
    let (lo, hi) = headings.iter().fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(*x), h.max(*x)));
    for h in &hdt {
        assert!(*h >= lo - 0.015 && *h <= hi + 0.015, "HDT {h} outside the daemons' headings [{lo}, {hi}]");
    }
}
