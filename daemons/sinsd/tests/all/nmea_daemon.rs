//! The real `sinsd-gnss` and `sinsd-log` processes with `[source] kind = "nmea"`
//! over UDP loopback: NMEA in, `GnssFix` / `LogSpeed` out on iceoryx2, read by a
//! test subscriber; bad input is dropped; SIGTERM stops them cleanly (exit 0) and
//! nothing of the prefix is left in /dev/shm. Also: an NMEA source in lockstep is a
//! configuration error (exit 2).

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use nmea0183::frame::checksum;
use runtime::{IpcConfig, PortConfig, Subscriber, create_node, remove_global_segment};
use shared_types::messages::{FixQuality, GnssFix, LogSpeed};
use sinsd::system::unique_prefix;

fn bin(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_sinsd-gnss")).with_file_name(name)
}

fn line(body: &str) -> String {
    format!("${body}*{:02X}\r\n", checksum(body.as_bytes()))
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("port")
}

fn config(dir: &Path, name: &str, prefix: &str, port: u16, timing: &str) -> PathBuf {
    let p = dir.join(format!("{name}.toml"));
    let text = format!(
        "timing = \"{timing}\"\nstall_timeout_s = 5.0\n[ipc]\nprefix = {prefix:?}\n[log]\nlevel = \"info\"\njournald = \"off\"\n\
         [source]\nkind = \"nmea\"\ntransport = \"udp\"\naddress = \"127.0.0.1:{port}\"\nlatency_s = 0.1\n"
    );
    std::fs::write(&p, text).expect("config");
    p
}

fn spawn(name: &str, cfg: &Path, log: &Path) -> Child {
    Command::new(bin(name))
        .args(["--config", &cfg.display().to_string()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log).expect("log"))
        .spawn()
        .expect("spawn")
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
    None
}

#[test]
fn gnss_and_log_daemons_publish_what_arrives_over_udp() {
    let tmp = tempfile::tempdir().expect("tmp");
    let prefix = unique_prefix("nmea");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(Path::new("test")).expect("iox");
    let (gport, lport) = (free_udp_port(), free_udp_port());
    let mut gnss = spawn(
        "sinsd-gnss",
        &config(tmp.path(), "gnss", &prefix, gport, "realtime"),
        &tmp.path().join("gnss.log"),
    );
    let mut log = spawn(
        "sinsd-log",
        &config(tmp.path(), "log", &prefix, lport, "realtime"),
        &tmp.path().join("log.log"),
    );
    let (fixes, speeds) = {
        let (node, _) = create_node("nmea-test", &iox).expect("node");
        let ports = PortConfig::realtime();
        let gsub = Subscriber::<GnssFix>::create(&node, &ports).expect("gnss sub");
        let lsub = Subscriber::<LogSpeed>::create(&node, &ports).expect("log sub");
        let tx = UdpSocket::bind("127.0.0.1:0").expect("tx");
        let (mut fixes, mut speeds) = (Vec::new(), Vec::new());
        let end = Instant::now() + Duration::from_secs(20);
        let mut k = 0_u32;
        // Send a 5 Hz stream until 3 fixes and 3 speeds arrived (the daemons and the
        // subscribers connect in the first few hundred ms: early samples may be lost).
        while (fixes.len() < 3 || speeds.len() < 3) && Instant::now() < end {
            let t = format!("1200{:02}.{}0", k / 5 % 60, (k % 5) * 2);
            let quality = if k % 7 == 3 { 6 } else { 1 }; // every 7th epoch dead reckoning
            let epoch = [
                line(&format!("GPGGA,{t},5955.00000,N,01030.00000,E,{quality},10,0.9,10.00,M,20.00,M,,")),
                line(&format!("GPRMC,{t},A,5955.00000,N,01030.00000,E,10.00,90.00,191226,,,A")),
            ]
            .concat();
            tx.send_to(epoch.as_bytes(), ("127.0.0.1", gport)).expect("send gnss");
            tx.send_to(b"\xff\xfe garbage\r\n", ("127.0.0.1", gport)).expect("send garbage");
            let status = if k % 4 == 1 { 'V' } else { 'A' };
            tx.send_to(
                line(&format!("VDVBW,{}.00,-0.50,{status},,,V", 10 + k % 3)).as_bytes(),
                ("127.0.0.1", lport),
            )
            .expect("send log");
            k += 1;
            std::thread::sleep(Duration::from_millis(200));
            gsub.drain(|m| fixes.push(m)).expect("gnss recv");
            lsub.drain(|m| speeds.push(m)).expect("log recv");
            let _ = gsub.connect();
            let _ = lsub.connect();
        }
        (fixes, speeds)
    };
    for c in [&mut gnss, &mut log] {
        sinsd::system::launch::signal(c.id(), rustix::process::Signal::TERM);
    }
    let codes = (wait(&mut gnss, Duration::from_secs(10)), wait(&mut log, Duration::from_secs(10)));
    let logs = || {
        ["gnss.log", "log.log"]
            .map(|f| std::fs::read_to_string(tmp.path().join(f)).unwrap_or_default())
            .join("\n")
    };
    assert!(
        fixes.len() >= 3 && speeds.len() >= 3,
        "{} fixes, {} speeds\n{}",
        fixes.len(),
        speeds.len(),
        logs()
    );
    for f in &fixes {
        // Dead-reckoning epochs are never published; values as sent (docs/nmea.md).
        assert_eq!(f.fix_quality(), Ok(FixQuality::Autonomous));
        assert!((f.lat.to_degrees() - (59.0 + 55.0 / 60.0)).abs() < 1e-9 && (f.h - 30.0).abs() < 1e-9);
    }
    let k = 1852.0 / 3600.0;
    for s in &speeds {
        let kn = s.v_long / k;
        assert!([10.0, 11.0, 12.0].iter().any(|v| (kn - v).abs() < 1e-9), "{kn} kn");
        assert!((s.v_trans + 0.5 * k).abs() < 1e-12);
    }
    assert_eq!(codes, (Some(0), Some(0)), "clean stop on SIGTERM\n{}", logs());
    assert!(logs().contains("NMEA source done"), "{}", logs());
    drop(create_node("nmea-cleanup", &iox));
    let _ = remove_global_segment(&iox);
    let left: Vec<String> = std::fs::read_dir("/dev/shm")
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned())).collect())
        .unwrap_or_default();
    assert!(!left.iter().any(|n| n.starts_with(&prefix)), "left in /dev/shm: {left:?}");
}

#[test]
fn nmea_source_in_lockstep_is_a_config_error() {
    let tmp = tempfile::tempdir().expect("tmp");
    let prefix = unique_prefix("nmea-lock");
    let cfg = config(tmp.path(), "gnss", &prefix, free_udp_port(), "lockstep");
    let mut c = spawn("sinsd-gnss", &cfg, &tmp.path().join("gnss.log"));
    let code = wait(&mut c, Duration::from_secs(10));
    let log = std::fs::read_to_string(tmp.path().join("gnss.log")).unwrap_or_default();
    assert_eq!(code, Some(2), "{log}");
    assert!(log.contains("realtime"), "{log}");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(Path::new("test")).expect("iox");
    drop(create_node("nmea-cleanup", &iox));
    let _ = remove_global_segment(&iox);
}

#[test]
fn nmea_out_process_sends_heading_that_a_consumer_parses() {
    use runtime::Publisher;
    use shared_types::messages::{AidingMode, NavMode, NavState};

    let tmp = tempfile::tempdir().expect("tmp");
    let prefix = unique_prefix("nmea-out");
    let iox = IpcConfig::with_prefix(&prefix).iceoryx2(Path::new("test")).expect("iox");
    let rx = UdpSocket::bind("127.0.0.1:0").expect("consumer socket");
    rx.set_read_timeout(Some(Duration::from_millis(200))).expect("timeout");
    let cfg = tmp.path().join("nmea-out.toml");
    std::fs::write(
        &cfg,
        format!(
            "timing = \"realtime\"\nstall_timeout_s = 5.0\n[ipc]\nprefix = {prefix:?}\n[log]\nlevel = \"info\"\njournald = \"off\"\n\
             [output]\ntalker = \"HE\"\nudp = \"{}\"\niec450_source = \"HE0001\"\n[output.rates_hz]\nHDT = 50.0\nTHS = 10.0\n",
            rx.local_addr().expect("addr")
        ),
    )
    .expect("config");
    let mut out = spawn("sinsd-nmea-out", &cfg, &tmp.path().join("out.log"));
    let mut heard = Vec::new();
    {
        let (node, _) = create_node("nmea-out-test", &iox).expect("node");
        let publisher = Publisher::<NavState>::create(&node, &PortConfig::realtime()).expect("publisher");
        let mut nav = NavState { heading: 271.234_f64.to_radians(), ..NavState::default() };
        nav.mode = NavMode::Navigating.as_raw();
        nav.aiding = AidingMode::Autonomous.as_raw();
        nav.header.flags = NavState::HEADING_VALID | NavState::ATTITUDE_VALID;
        let mut dec = nmea0183::Decoder::new();
        let mut buf = [0_u8; 2048];
        let end = Instant::now() + Duration::from_secs(20);
        let mut k = 0_i64;
        // 100 Hz of NavState until 20 HDT came back (the daemon connects first).
        while heard.iter().filter(|s| matches!(s, nmea0183::Sentence::Hdt(_))).count() < 20
            && Instant::now() < end
        {
            for _ in 0..10 {
                nav.header.sensor_time_ns = k * 10_000_000;
                nav.header.sequence = k as u64;
                k += 1;
                publisher.send(nav).expect("publish");
            }
            publisher.flush().expect("flush");
            std::thread::sleep(Duration::from_millis(100));
            while let Ok(n) = rx.recv(&mut buf) {
                assert!(buf.starts_with(b"UdPbC\0"), "IEC 61162-450 header");
                dec.datagram(&buf[..n], |r| heard.push(r.expect("every datagram decodes").sentence));
            }
        }
    }
    sinsd::system::launch::signal(out.id(), rustix::process::Signal::TERM);
    let code = wait(&mut out, Duration::from_secs(10));
    let log = std::fs::read_to_string(tmp.path().join("out.log")).unwrap_or_default();
    let hdt: Vec<f64> = heard
        .iter()
        .filter_map(|s| match s {
            nmea0183::Sentence::Hdt(h) => h.heading_deg,
            _ => None,
        })
        .collect();
    assert!(hdt.len() >= 20, "{} HDT\n{log}", hdt.len());
    assert!(hdt.iter().all(|h| (h - 271.23).abs() < 1e-9), "2 decimals of 271.234°: {hdt:?}");
    let ths: Vec<_> = heard.iter().filter(|s| matches!(s, nmea0183::Sentence::Ths(_))).collect();
    // THS at 10 Hz against HDT at 50 Hz: about one in five; mode A (log-aided: a
    // reference, compose::ths_mode).
    assert!(!ths.is_empty() && ths.len() * 3 < hdt.len(), "{} THS, {} HDT", ths.len(), hdt.len());
    assert!(
        ths.iter().all(
            |s| matches!(s, nmea0183::Sentence::Ths(t) if t.mode == nmea0183::sentence::Mode::Autonomous)
        )
    );
    assert_eq!(code, Some(0), "clean stop\n{log}");
    drop(create_node("nmea-cleanup", &iox));
    let _ = remove_global_segment(&iox);
}
