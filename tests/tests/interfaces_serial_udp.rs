//! Issue 5, "What must be shown": the daemons fed through the real sensor
//! interfaces — GNSS and log as NMEA 0183 over UDP loopback, the IMU as binary
//! frames (docs/imu-frame.md) over a pseudo-terminal — navigate like the CSV replay
//! of the same data, and `sinsd-nmea-out` sends a heading that a test consumer
//! receives and parses.
//!
//! Data: a simulated 40 s of the paper's ship (sensor errors, GNSS and log at
//! 1 Hz). The GNSS and log rows are written as NMEA (GGA, RMC, GST, VBW; a garbage
//! datagram every 10 s), and that NMEA log is imported back (`sinsctl import-nmea`)
//! into the CSV that the reference `sinsctl run` reads, so both runs see the same
//! quantised values. The IMU rows are sent as frames on the IMU's own clock (origin
//! 7 s, unrelated to the host's), with a few garbage bytes on the line every 5 s.
//! Everything is paced at 1x by one thread: each item leaves at T0 + t.
//!
//! Expected: the same navigation to within what real-time delivery changes
//! (docs/nmea.md, "The interfaces test's findings"). (1) The first GNSS epoch: a
//! live receiver's epoch is complete only when the next second's sentences arrive
//! (nothing tells the assembler an epoch's last sentence), so the daemons' filter
//! takes its first fix 1 s after the batch run, which reads the whole file: the
//! position differs by the batch run's first correction (3.2–3.3 m measured) until
//! 2 s, reported and bounded before SETTLE_S. (2) sinsd-imu stamps the samples late
//! by the first frame's excess delay τ (µs, up to a sample under load), decaying at
//! 100 ppm: the level bound grows with τ. (3) Corrections land a few samples later
//! than in the batch run. The daemon rows stay on the batch grid unless τ decays
//! past it (the deadband of the clock map, docs/imu-frame.md). The HDT heard must
//! be the daemons' heading to its 2 decimals (inside the range of the daemon
//! rows' headings ± 0.015°: rounding plus the motion between rows).

use std::io::Write;
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use e2e_tests::{Table, daemon_binaries, nmea_writer};
use imu_frame::{Frame, Status, encode};
use nmea0183::Sentence;
use recording::{GnssReader, GnssRow, ImuReader, ImuRow, LogReader, LogRow};
use runtime::{IpcConfig, PortConfig, create_node, remove_global_segment};
use sim::Scenario;
use sinsctl_commands::import_nmea::import_nmea;
use sinsctl_commands::run::{FileOutputs, run_with_config_file};
use sinsctl_commands::simulate::simulate;
use sinsd::system::launch::{health_subscriber, signal};
use sinsd::system::recorder::Recorder;
use sinsd::system::unique_prefix;

const DURATION_S: f64 = 40.0;
/// The first seconds of filtering, whose corrections are large (the first fix moves
/// the position by metres) and land a few samples later in real time: reported,
/// compared after.
const SETTLE_S: f64 = 3.0;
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

/// A log line without its terminal colour codes (`ESC [ … m`).
fn strip_ansi(l: &str) -> String {
    let (mut out, mut esc) = (String::new(), false);
    for c in l.chars() {
        match (esc, c) {
            (false, '\x1b') => esc = true,
            (true, 'm') => esc = false,
            (false, c) => out.push(c),
            (true, _) => {}
        }
    }
    out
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
    drop(daemons);
    drop(recorder);
    drop(health);
    drop(node);
    let _ = remove_global_segment(&iox);
    let imu_log = std::fs::read_to_string(work.join("sinsd-imu.log")).unwrap_or_default();
    eprintln!("{}", imu_log.lines().filter(|l| l.contains("IMU")).collect::<Vec<_>>().join("\n"));

    // Compare at the common output times.
    let a = Table::read(&batch.join("nav.csv")).expect("batch nav");
    let b = Table::read(&out.join("nav.csv")).expect("daemon nav");
    let col = |t: &Table, n: &str| t.columns.iter().position(|c| c == n).expect("column");
    let t0_s = t0_ns as f64 * 1e-9;
    // The batch rows are on the 0.1 s grid; a daemon row is at a sample of its own
    // (T0 + t + δ, and the real-time output may fall one sample later): the batch
    // state is interpolated linearly to its time (10 ms at most from a batch row;
    // the interpolation error is below 1e-4 m at the ship's accelerations).
    let (mut compared, mut dh, mut dl, mut dp, mut dv) = (0, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut headings = Vec::new();
    let (mut tp, mut tl) = (0.0, 0.0);
    let mut early = (0.0_f64, 0.0_f64);
    let c = |n: &str| (col(&a, n), col(&b, n));
    for r in &b.rows {
        headings.push(r[col(&b, "heading_deg")]);
        let t = r[0] - t0_s;
        let k = (t * 10.0).floor() as usize;
        let (Some(q0), Some(q1)) = (a.rows.get(k), a.rows.get(k + 1)) else { continue };
        let f = (t - q0[0]) / (q1[0] - q0[0]);
        let at = |n: &str| {
            let i = col(&a, n);
            let d = if n.ends_with("_deg") && !n.starts_with("la") && !n.starts_with("lo") {
                (q1[i] - q0[i] + 540.0).rem_euclid(360.0) - 180.0
            } else {
                q1[i] - q0[i]
            };
            q0[i] + f * d
        };
        compared += 1;
        if t < SETTLE_S {
            // Report the transient of the first corrections, assert after it.
            let angle = |n: &str| ((r[c(n).1] - at(n) + 540.0).rem_euclid(360.0) - 180.0).abs();
            let dlat = (r[c("lat_deg").1] - at("lat_deg")).to_radians() * 6.37e6;
            let dlon = (r[c("lon_deg").1] - at("lon_deg")).to_radians() * 6.37e6 * 0.5;
            early.0 = early.0.max(dlat.hypot(dlon));
            early.1 = early.1.max(angle("pitch_deg").max(angle("roll_deg")) / q0[col(&a, "level_sigma_deg")]);
            continue;
        }
        let angle = |n: &str| ((r[c(n).1] - at(n) + 540.0).rem_euclid(360.0) - 180.0).abs();
        dh = dh.max(angle("heading_deg") / q0[col(&a, "heading_sigma_deg")]);
        for n in ["pitch_deg", "roll_deg"] {
            if angle(n) / q0[col(&a, "level_sigma_deg")] > dl {
                tl = t;
            }
            dl = dl.max(angle(n) / q0[col(&a, "level_sigma_deg")]);
        }
        let dlat = (r[c("lat_deg").1] - at("lat_deg")).to_radians() * 6.37e6;
        let dlon = (r[c("lon_deg").1] - at("lon_deg")).to_radians() * 6.37e6 * 0.5;
        if dlat.hypot(dlon) > dp {
            tp = t;
        }
        dp = dp.max(dlat.hypot(dlon));
        for n in ["ve_mps", "vn_mps"] {
            dv = dv.max((r[c(n).1] - at(n)).abs());
        }
    }
    let hdt = heard.lock().expect("lock").clone();
    if std::env::var_os("INTERFACES_TEST_KEEP").is_some() {
        let _ = tmp.keep();
    }
    eprintln!(
        "live vs CSV replay over {compared} rows: heading {dh:.3} σ, level {dl:.3} σ, position {dp:.2e} m, velocity {dv:.2e} m/s (largest position difference at t = {tp:.2} s, level at {tl:.2} s); before {SETTLE_S} s: position {:.2} m, level {:.3} σ; {} HDT",
        early.0,
        early.1,
        hdt.len()
    );
    assert!(compared as f64 > 8.0 * (DURATION_S - 3.0), "{compared} rows compared");
    // The time base's excess τ: how much later than its true time sinsd-imu stamps
    // the samples at the start (the first frame's delay beyond the smallest; it
    // decays at 100 ppm, docs/imu-frame.md "Time"). Under load the first frame can
    // come a whole sample late (10.9 ms measured). A time-tag error τ shifts the
    // attitude compared at one time by at most (largest attitude rate) · τ.
    let offset_ns: i64 = imu_log
        .lines()
        .find(|l| l.contains("IMU clock offset set"))
        .map(strip_ansi)
        .and_then(|l| {
            l.split("offset_ns=")
                .nth(1)
                .map(|r| r.chars().take_while(char::is_ascii_digit).collect::<String>())
        })
        .and_then(|d| d.parse().ok())
        .expect("sinsd-imu logs its clock offset");
    let tau_s = (offset_ns - (t0_ns - IMU_ORIGIN_NS as i64)) as f64 * 1e-9;
    let rate_dps = a.rows.iter().fold(0.0_f64, |m, q| {
        m.max(q[col(&a, "pitch_rate_dps")].abs()).max(q[col(&a, "roll_rate_dps")].abs())
    });
    let sigma_min = a
        .rows
        .iter()
        .filter(|q| q[0] >= SETTLE_S)
        .fold(f64::MAX, |m, q| m.min(q[col(&a, "level_sigma_deg")]));
    let level_allowance = rate_dps * tau_s.max(0.0) / sigma_min;
    eprintln!("first-frame excess τ = {:.3} ms: level allowance {level_allowance:.3} σ", tau_s * 1e3);
    // Tolerances: twice the worst of two measured runs (01:58 and 02:25 UTC, load
    // ≈ 8: heading 0.007 / 0.029 σ, position 0.024 / 0.24 m, velocity 0.0033 /
    // 0.021 m/s; the second with τ = 10.8 ms), and for the level 0.3 σ (measured
    // 0.08 σ at τ ≈ 0) plus the allowance of τ (1.79 σ for the second run, which
    // measured 1.57 σ).
    assert!(dh < 0.1, "heading differs by up to {dh} σ");
    assert!(dl < 0.3 + level_allowance, "pitch/roll differ by up to {dl} σ (τ = {tau_s} s)");
    assert!(dp < 0.5, "position differs by up to {dp} m");
    assert!(dv < 0.05, "velocity differs by up to {dv} m/s");
    assert!(early.0 < 6.0, "position differs by up to {} m before {SETTLE_S} s", early.0);
    // HDT at 10 Hz over ~37 s of navigation; each value is a daemon heading rounded.
    assert!(hdt.len() as f64 > 5.0 * (DURATION_S - 3.0), "{} HDT heard", hdt.len());
    let (lo, hi) = headings.iter().fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(*x), h.max(*x)));
    for h in &hdt {
        assert!(*h >= lo - 0.015 && *h <= hi + 0.015, "HDT {h} outside the daemons' headings [{lo}, {hi}]");
    }
}
