//! The serial output of the real `sinsd-nmea-out` process (issue 5): `[output]
//! serial` on a pseudo-terminal, fed `NavState` at 100 Hz over iceoryx2; the test
//! reads the other end of the pty like a radar or autopilot on the line would.
//!
//! Expected values, each from the configuration and docs/nmea.md ("Output"), not
//! from a run:
//! * every line is `$…*hh<CR><LF>`, at most 82 characters, with the checksum an
//!   independent XOR here computes, and decodes with the project's codec;
//! * which solution a sentence shows: the test heading grows by 0.05° per sample,
//!   so the heading of HDT/THS/PASHR/PRDID names its sample; a sentence at rate r
//!   from a 100 Hz stream is at every (100/r)-th sample (the grid k / rate of the
//!   sensor time), so consecutive ones are exactly 100/r samples apart;
//! * the counts of every kind relative to HDT are the ratio of the rates, within
//!   one sentence at either end of the run;
//! * in wall time, HDT arrives at 50 Hz within 20 % (the test publishes in bursts
//!   of 10 samples every 100 ms on a shared 2-core machine);
//! * the values: heading to 2 decimals, ROT = K̇·60 to 1 decimal, VTG's speed and
//!   course and GGA's position to their decimals.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use nmea0183::{Decoder, Sentence};
use runtime::{IpcConfig, PortConfig, Publisher, create_node, remove_global_segment};
use shared_types::messages::{AidingMode, NavMode, NavState};
use sinsd::system::unique_prefix;

/// Heading of sample k: 10° + 0.05° k (a 5°/s turn, 300°/min).
const HEADING0_DEG: f64 = 10.0;
const STEP_DEG: f64 = 0.05;
/// Seconds of sensor time published after the first sentence came back.
const RUN_S: f64 = 4.0;

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_sinsd-nmea-out"))
}

fn nav(k: i64) -> NavState {
    let mut n = NavState {
        heading: (HEADING0_DEG + STEP_DEG * k as f64).to_radians(),
        pitch: 1.5_f64.to_radians(),
        roll: (-2.25_f64).to_radians(),
        // 5 m/s to the north-east.
        v_n: [5.0 * std::f64::consts::FRAC_1_SQRT_2, 5.0 * std::f64::consts::FRAC_1_SQRT_2, 0.0],
        lat: 59.9_f64.to_radians(),
        lon: 10.5_f64.to_radians(),
        h: 12.0,
        // K̇ = 5°/s.
        attitude_rates: [(STEP_DEG * 100.0).to_radians(), 0.0, 0.0],
        sigma_heading: 0.01_f64.to_radians(),
        sigma_level_n: [0.005_f64.to_radians(); 2],
        ..NavState::default()
    };
    n.mode = NavMode::Navigating.as_raw();
    n.aiding = AidingMode::Observation.as_raw();
    n.header.flags = NavState::HEADING_VALID
        | NavState::ATTITUDE_VALID
        | NavState::VELOCITY_VALID
        | NavState::POSITION_VALID;
    n.header.sensor_time_ns = k * 10_000_000;
    n.header.sequence = k as u64;
    n
}

fn config(dir: &Path, prefix: &str, pty: &str) -> PathBuf {
    let p = dir.join("nmea-out.toml");
    let text = format!(
        "timing = \"realtime\"\nstall_timeout_s = 5.0\n[ipc]\nprefix = {prefix:?}\n[log]\nlevel = \"info\"\njournald = \"off\"\n\
         [output]\ntalker = \"IN\"\nserial = {pty:?}\nbaud = 38400\n\
         [output.rates_hz]\nHDT = 50.0\nTHS = 10.0\nROT = 10.0\nPASHR = 10.0\nPRDID = 5.0\nVTG = 1.0\nGGA = 1.0\n"
    );
    std::fs::write(&p, text).expect("config");
    p
}

fn wait(child: &mut Child, within: Duration) -> Option<i32> {
    let end = Instant::now() + within;
    while Instant::now() < end {
        if let Ok(Some(s)) = child.try_wait() {
            return s.code();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// The checksum of a line `$body*hh`, computed here independently of the codec
/// (IEC 61162-1 §7.2.3: XOR of the characters between `$` and `*`).
fn checksum_ok(line: &str) -> bool {
    let Some(body) = line.strip_prefix('$') else { return false };
    let Some((text, hh)) = body.rsplit_once('*') else { return false };
    let x = text.bytes().fold(0_u8, |a, b| a ^ b);
    hh == format!("{x:02X}")
}

/// The sample a heading [deg] names.
fn sample_of(heading_deg: f64) -> i64 {
    ((heading_deg - HEADING0_DEG) / STEP_DEG).round() as i64
}

#[test]
fn nmea_out_writes_checked_sentences_at_their_rates_to_a_serial_line() {
    let tmp = tempfile::tempdir().expect("tmp");
    let prefix = unique_prefix("nmea-serial");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(Path::new("test")).expect("iox");
    let (mut master, slave) = serialport::TTYPort::pair().expect("pty pair");
    let pty = serialport::SerialPort::name(&slave).expect("pty name");
    serialport::SerialPort::set_timeout(&mut master, Duration::from_millis(50)).expect("timeout");
    let log_path = tmp.path().join("out.log");
    let mut out = Command::new(bin())
        .args(["--config", &config(tmp.path(), &prefix, &pty).display().to_string()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log_path).expect("log"))
        .spawn()
        .expect("spawn sinsd-nmea-out");

    // The line's reader: bytes with the wall time they arrived.
    let received = Arc::new(Mutex::new(Vec::<(Instant, Vec<u8>)>::new()));
    let stop = Arc::new(AtomicBool::new(false));
    let reader = {
        let (received, stop) = (received.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut buf = [0_u8; 4096];
            while !stop.load(Ordering::Relaxed) {
                match master.read(&mut buf) {
                    Ok(n) if n > 0 => {
                        received.lock().expect("lock").push((Instant::now(), buf[..n].to_vec()))
                    }
                    _ => {}
                }
            }
            master
        })
    };
    let heard_any = || !received.lock().expect("lock").is_empty();
    {
        let (node, _) = create_node("nmea-serial-test", &iox).expect("node");
        let publisher = Publisher::<NavState>::create(&node, &PortConfig::realtime()).expect("publisher");
        let start = Instant::now();
        let mut first_heard: Option<i64> = None;
        let mut k = 0_i64;
        // 100 Hz in bursts of 10 every 100 ms, until RUN_S after the first sentence
        // (the daemon connects to the publisher in the first few hundred ms).
        while first_heard.is_none_or(|f| k < f + (RUN_S * 100.0) as i64)
            && start.elapsed() < Duration::from_secs(30)
        {
            for _ in 0..10 {
                publisher.send(nav(k)).expect("publish");
                k += 1;
            }
            publisher.flush().expect("flush");
            std::thread::sleep(Duration::from_millis(100));
            if first_heard.is_none() && heard_any() {
                first_heard = Some(k);
            }
        }
        // Let the last sentences drain through the pty.
        std::thread::sleep(Duration::from_millis(300));
    }
    sinsd::system::launch::signal(out.id(), rustix::process::Signal::TERM);
    let code = wait(&mut out, Duration::from_secs(10));
    stop.store(true, Ordering::Relaxed);
    let _master = reader.join().expect("reader");
    let log = std::fs::read_to_string(&log_path).unwrap_or_default();
    assert_eq!(code, Some(0), "clean stop\n{log}");
    drop(slave);
    drop(create_node("nmea-serial-cleanup", &iox));
    let _ = remove_global_segment(&iox);

    // Lines: every one framed, short enough, with a correct checksum.
    let chunks = received.lock().expect("lock").clone();
    let bytes: Vec<u8> = chunks.iter().flat_map(|(_, b)| b.iter().copied()).collect();
    let text = String::from_utf8(bytes.clone()).expect("ASCII");
    assert!(
        text.ends_with("\r\n"),
        "the line ends with a whole sentence: {:?}",
        &text[text.len().saturating_sub(90)..]
    );
    let lines: Vec<&str> = text.split_terminator("\r\n").collect();
    assert!(lines.len() > 250, "{} lines\n{log}", lines.len());
    for l in &lines {
        assert!(l.len() + 2 <= 82, "{} characters: {l}", l.len() + 2);
        assert!(checksum_ok(l), "checksum: {l}");
    }
    // Decoded by the codec, stream-wise as a serial consumer sees it; each sentence
    // with the wall time of the chunk that completed it.
    let mut dec = Decoder::new();
    let mut got: Vec<(Instant, Sentence)> = Vec::new();
    for (at, b) in &chunks {
        dec.feed(b, |r| got.push((*at, r.expect("every sentence decodes").sentence)));
    }
    assert_eq!(got.len(), lines.len(), "one sentence per line");

    // Which sample each heading-bearing sentence shows, per kind.
    let mut samples: std::collections::BTreeMap<&str, Vec<i64>> = Default::default();
    let mut count: std::collections::BTreeMap<&str, usize> = Default::default();
    let mut hdt_times = Vec::new();
    for (at, s) in &got {
        let (name, heading) = match s {
            Sentence::Hdt(h) => {
                hdt_times.push(*at);
                ("HDT", h.heading_deg)
            }
            Sentence::Ths(t) => {
                assert_eq!(t.mode, nmea0183::sentence::Mode::Autonomous, "GNSS-aided: THS mode A");
                ("THS", t.heading_deg)
            }
            Sentence::Pashr(p) => {
                assert_eq!((p.roll_deg, p.pitch_deg), (Some(-2.25), Some(1.5)), "PASHR roll/pitch unchanged");
                assert_eq!((p.gnss_quality, p.ins_status), (Some(1), Some(3)));
                ("PASHR", p.heading_deg)
            }
            Sentence::Prdid(p) => {
                assert_eq!((p.pitch_deg, p.roll_deg), (Some(1.5), Some(-2.25)), "PRDID pitch, roll");
                ("PRDID", p.heading_deg)
            }
            Sentence::Rot(r) => {
                // 5°/s = 300.0°/min, written with 1 decimal.
                assert_eq!((r.rate_deg_per_min, r.valid), (Some(300.0), true));
                ("ROT", None)
            }
            Sentence::Vtg(v) => {
                // 5 m/s = 9.719 kn, to 0.01 kn; course 45° to 0.01°.
                let sog = v.sog_kn.expect("sog");
                assert!((sog - 5.0 / nmea0183::KNOT_MPS).abs() <= 0.005 + 1e-9, "VTG {sog} kn");
                assert!((v.cog_true_deg.expect("cog") - 45.0).abs() <= 0.005 + 1e-9);
                ("VTG", None)
            }
            Sentence::Gga(g) => {
                // 1e-5 minute of latitude is 1.7e-7°.
                assert!(
                    (g.lat_deg.expect("lat") - 59.9).abs() < 2e-7
                        && (g.lon_deg.expect("lon") - 10.5).abs() < 2e-7
                );
                assert_eq!(g.quality, Some(nmea0183::sentence::GgaQuality::Autonomous));
                ("GGA", None)
            }
            other => panic!("unexpected sentence {other:?}"),
        };
        *count.entry(name).or_default() += 1;
        if let Some(h) = heading {
            // The heading names a sample exactly (2 decimals of a multiple of 0.05°).
            let k = sample_of(h);
            assert!((h - (HEADING0_DEG + STEP_DEG * k as f64)).abs() < 1e-6, "{name} {h}");
            samples.entry(name).or_default().push(k);
        }
    }
    eprintln!("counts {count:?}, {} lines, {} bytes", lines.len(), bytes.len());
    // Every heading-bearing sentence exactly on its grid: 100 / rate samples apart.
    // The first one goes out at the first sample the daemon received, which under
    // load may be off the grid (it connected after the first samples were sent);
    // the second is on the grid (Scheduler::due), and from there the spacing is exact.
    for (name, every) in [("HDT", 2), ("THS", 10), ("PASHR", 10), ("PRDID", 20)] {
        let ks = &samples[name];
        assert!(ks.len() >= 3, "{name}: {ks:?}");
        assert!(
            ks[1] > ks[0] && ks[1] - ks[0] <= every,
            "{name} first two at samples {} and {}",
            ks[0],
            ks[1]
        );
        for w in ks.windows(2).skip(1) {
            assert_eq!(w[1] - w[0], every, "{name} at samples {} then {}", w[0], w[1]);
        }
        assert_eq!(ks[1].rem_euclid(every), 0, "{name} on the grid k / rate: second at sample {}", ks[1]);
    }
    // Counts against HDT: rate ratio, ± 1 at either end.
    let n_hdt = count["HDT"] as f64;
    for (name, rate) in
        [("THS", 10.0), ("ROT", 10.0), ("PASHR", 10.0), ("PRDID", 5.0), ("VTG", 1.0), ("GGA", 1.0)]
    {
        let expected = n_hdt * rate / 50.0;
        let n = count.get(name).copied().unwrap_or(0) as f64;
        assert!(
            (n - expected).abs() <= 1.5,
            "{name}: {n} sentences, {expected:.1} expected from {n_hdt} HDT"
        );
    }
    // Wall-clock rate of HDT.
    let span = hdt_times.last().expect("hdt").duration_since(hdt_times[0]).as_secs_f64();
    let rate = (hdt_times.len() - 1) as f64 / span;
    assert!((rate - 50.0).abs() < 10.0, "HDT at {rate:.1} Hz over {span:.2} s of wall time");
}
