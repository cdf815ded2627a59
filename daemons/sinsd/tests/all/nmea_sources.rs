//! The NMEA sources of the ingest daemons at library level: UDP loopback (IEC
//! 61162-450 datagrams and plain datagrams splitting a sentence), TCP client, and
//! file replay. Checks the messages' values, their sensor time (receipt − latency),
//! and that malformed input and "no measurement" sentences never become messages.

use std::io::Write;
use std::net::{TcpListener, UdpSocket};
use std::time::{Duration, Instant};

use nmea0183::frame::checksum;
use nmea0183::iec450::DatagramWriter;
use shared_types::messages::{FixQuality, GnssFix, LogSpeed};
use sinsd::ingest::nmea::NmeaSource;
use sinsd::ingest::transport::Transport;
use sinsd::ingest::{Poll, Source};

fn line(body: &str) -> String {
    format!("${body}*{:02X}\r\n", checksum(body.as_bytes()))
}

fn epoch(t: &str) -> Vec<String> {
    vec![
        line(&format!("GPGGA,{t},5955.00000,N,01030.00000,E,4,12,0.8,10.00,M,20.00,M,1.0,0001")),
        line(&format!("GPRMC,{t},A,5955.00000,N,01030.00000,E,10.00,90.00,191226,,,R")),
    ]
}

/// Poll until `n` messages or the deadline.
fn collect<M>(src: &mut dyn Source<M>, n: usize, within: Duration) -> Vec<M> {
    let (mut out, end) = (Vec::new(), Instant::now() + within);
    while out.len() < n && Instant::now() < end {
        match src.poll().expect("poll") {
            Poll::Ready(m) => out.push(m),
            Poll::Wait(_) => {}
            Poll::End => break,
        }
    }
    out
}

#[test]
fn udp_450_and_plain_datagrams_to_gnss_fixes() {
    let t = Transport::udp("127.0.0.1:0".parse().expect("addr"), None, None).expect("bind");
    let Transport::Udp(sock) = &t else { panic!("udp") };
    let to = sock.local_addr().expect("addr");
    let mut src = NmeaSource::<GnssFix>::new(t, 0.05, 0.5);
    let tx = UdpSocket::bind("127.0.0.1:0").expect("sender");
    let mut w = DatagramWriter::new("GP0001");
    let before = runtime::clock::monotonic_ns();
    for (i, t) in ["120000.00", "120001.00", "120002.00"].iter().enumerate() {
        let e = epoch(t);
        if i == 1 {
            // Plain UDP, the GGA split across two datagrams, garbage datagram between.
            let all = format!("{}{}", e[0], e[1]);
            tx.send_to(&all.as_bytes()[..20], to).expect("send");
            tx.send_to(&all.as_bytes()[20..], to).expect("send");
            tx.send_to(b"\x00\xffnot nmea\r\n", to).expect("send");
            tx.send_to(
                line("GPGGA,120001.50,5955.0,N,01030.0,E,1,12,0.8,10.0,M,20.0,M,,")
                    .replace("*", "*0")
                    .as_bytes(),
                to,
            )
            .expect("send");
        } else {
            let refs: Vec<&str> = e.iter().map(String::as_str).collect();
            tx.send_to(&w.datagram(&refs, None).expect("datagram"), to).expect("send");
        }
        std::thread::sleep(Duration::from_millis(30));
    }
    // A fourth time starts: the third epoch is complete by the learnt pattern anyway.
    let fixes = collect(&mut src, 3, Duration::from_secs(3));
    let after = runtime::clock::monotonic_ns();
    assert_eq!(fixes.len(), 3, "{:?}", src.counters());
    for f in &fixes {
        assert_eq!(f.fix_quality(), Ok(FixQuality::RtkFixed));
        // 59°55' N, 10°30' E, h = 10 + 20 m, 10 kn east (docs/nmea.md mapping).
        assert!(
            (f.lat.to_degrees() - (59.0 + 55.0 / 60.0)).abs() < 1e-9
                && (f.lon.to_degrees() - 10.5).abs() < 1e-9
        );
        assert!((f.h - 30.0).abs() < 1e-9 && (f.v_n[0] - 10.0 * 1852.0 / 3600.0).abs() < 1e-9);
        // Sensor time = receipt − 50 ms latency; receipt is between the first send and now.
        let t = f.header.sensor_time_ns + 50_000_000;
        assert!(t >= before && t <= after, "{before} ≤ {t} ≤ {after}");
    }
    assert!(fixes.windows(2).all(|w| w[1].header.sensor_time_ns > w[0].header.sensor_time_ns));
    let c = src.counters();
    assert!(c.malformed() >= 2, "garbage and a bad checksum counted: {c:?}");
}

#[test]
fn tcp_client_to_log_speeds() {
    let server = TcpListener::bind("127.0.0.1:0").expect("listen");
    let addr = server.local_addr().expect("addr");
    let feeder = std::thread::spawn(move || {
        let (mut s, _) = server.accept().expect("accept");
        let text = [
            line("VDVBW,12.00,-0.50,A,12.20,-0.40,A"),
            line("VDVBW,11.00,,V,,,V"), // status V: no measurement
            line("VDVBW,,,A,,,V"),      // null speed: no measurement
            line("VWVHW,,T,,M,10.00,N,18.52,K"),
        ]
        .concat();
        // Byte by byte: lines span reads.
        for b in text.as_bytes() {
            s.write_all(&[*b]).expect("write");
        }
        s.flush().expect("flush");
        std::thread::sleep(Duration::from_millis(300));
    });
    let mut src = NmeaSource::<LogSpeed>::new(Transport::tcp(addr), 0.0, 0.5);
    let got = collect(&mut src, 2, Duration::from_secs(5));
    feeder.join().expect("feeder");
    assert_eq!(got.len(), 2);
    let k = 1852.0 / 3600.0;
    assert!((got[0].v_long - 12.0 * k).abs() < 1e-12 && (got[0].v_trans + 0.5 * k).abs() < 1e-12);
    assert!((got[1].v_long - 10.0 * k).abs() < 1e-12 && got[1].v_trans.is_nan(), "VHW: longitudinal only");
    assert_eq!((src.map.drops.log_invalid, src.map.drops.log_missing), (1, 1));
}

#[test]
fn file_replay_uses_the_prefix_times() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("log.nmea");
    let mut text = String::new();
    for (i, t) in ["120000.00", "120001.00"].iter().enumerate() {
        for l in epoch(t) {
            text.push_str(&format!("{}.000 {l}", 1000 + i));
        }
    }
    std::fs::write(&p, text).expect("write");
    let mut src = NmeaSource::<GnssFix>::new(Transport::file(&p, 0.0).expect("open"), 0.25, 0.5);
    let fixes = collect(&mut src, 10, Duration::from_secs(2));
    assert_eq!(fixes.len(), 2, "the last epoch is flushed at the end of the file");
    assert_eq!(
        fixes.iter().map(|f| f.header.sensor_time_ns).collect::<Vec<_>>(),
        vec![999_750_000_000, 1_000_750_000_000]
    );
    assert!(matches!(src.poll().expect("poll"), Poll::End));
}

/// Issue 16, "the same counts through the live sinsd-gnss": the 20 real logs of
/// the codec's regression suite (daemons/core/nmea/tests/data/nmea-real, whose
/// expected files were checked against pynmea2) read by the live NMEA source,
/// (a) as a replayed file and (b) as a byte stream over TCP (the path serial
/// input takes: `Decoder::feed` on arbitrary chunks), publish as many fixes as
/// the expected file has `G,` rows. Over TCP the stream never ends, so the last
/// epoch of a log is published only if it is complete (it has every sentence
/// kind of the epochs before it): one fewer is then allowed, and counted.
#[test]
fn real_logs_publish_the_fixes_of_the_regression_suite() {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../core/nmea/tests/data/nmea-real");
    let mut logs: Vec<std::path::PathBuf> = ["gpsd", "signalk"]
        .iter()
        .flat_map(|d| std::fs::read_dir(data.join(d)).expect("data dir"))
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "log"))
        .collect();
    logs.sort();
    assert_eq!(logs.len(), 20);
    let (mut total, mut tcp_last_pending) = (0, 0);
    for log in &logs {
        let name = log.file_name().and_then(|n| n.to_str()).expect("name").to_string();
        let expected =
            std::fs::read_to_string(data.join("expected").join(format!("{name}.out"))).expect("expected");
        let n = expected.lines().filter(|l| l.starts_with("G,")).count();
        total += n;
        let mut src = NmeaSource::<GnssFix>::new(Transport::file(log, 0.0).expect("open"), 0.0, 0.5);
        let got = collect(&mut src, n + 10, Duration::from_secs(20));
        assert_eq!(got.len(), n, "{name}: file replay");
        assert_eq!(src.map.drops.fixes, n as u64, "{name}: fixes counter");
        // (b) TCP byte stream in 1 kB pieces.
        let server = TcpListener::bind("127.0.0.1:0").expect("listen");
        let addr = server.local_addr().expect("addr");
        let bytes = std::fs::read(log).expect("log");
        let writer = std::thread::spawn(move || {
            let (mut s, _) = server.accept().expect("accept");
            for piece in bytes.chunks(1024) {
                s.write_all(piece).expect("send");
            }
            std::thread::sleep(Duration::from_millis(200));
        });
        let mut src = NmeaSource::<GnssFix>::new(Transport::tcp(addr), 0.0, 0.5);
        let got = collect(&mut src, n, Duration::from_millis(1500));
        writer.join().expect("writer");
        assert!(got.len() == n || got.len() + 1 == n, "{name}: TCP stream {} of {n}", got.len());
        tcp_last_pending += n - got.len();
    }
    assert_eq!(total, 778, "G rows of the 20 expected files");
    assert!(tcp_last_pending <= 20, "{tcp_last_pending}");
    eprintln!("{total} fixes; over TCP {tcp_last_pending} last epochs pending at the end of the stream");
}
