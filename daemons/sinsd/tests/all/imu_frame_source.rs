//! The binary IMU frame source at library level: over a pseudo-terminal (the serial
//! path) and UDP loopback; the IMU-clock map on synthetic delays.
//!
//! Expected values: the increments and flags are those encoded (bit-exact); the
//! sample times are the IMU times plus one offset, which lies between the smallest
//! true delay and that plus the scheduling noise of a loaded 2-core machine; the
//! counters are those of the faults injected, counted by hand.

use std::io::Write;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

use imu_frame::{Frame, Status, encode};
use shared_types::messages::ImuSample;
use sinsd::ingest::imu_frame::{ClockMap, FrameSource};
use sinsd::ingest::transport::Transport;
use sinsd::ingest::{Poll, Source};

const DT_NS: u64 = 10_000_000;

fn frame(seq: u32, t0_ns: u64) -> Frame {
    Frame {
        sequence: seq,
        sensor_time_ns: t0_ns + u64::from(seq) * DT_NS,
        status: Status(0),
        temperature_cdeg: 2500,
        delta_angle: [7.3e-7 * f64::from(seq), -1e-9, 2e-9],
        delta_velocity: [1e-5, 2e-5, 0.0981],
    }
}

fn collect(src: &mut dyn Source<ImuSample>, n: usize, within: Duration) -> Vec<ImuSample> {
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
fn frames_over_a_pty_become_samples_with_faults_counted() {
    let (mut master, slave) = serialport::TTYPort::pair().expect("pty pair");
    let name = serialport::SerialPort::name(&slave).expect("slave name");
    let t = Transport::serial(&name, 460_800).expect("open pty slave");
    let mut src = FrameSource::new(t, 0.0, 100.0);
    // The IMU clock: its own origin (1 s at the first frame), unrelated to the host clock.
    let start = runtime::clock::monotonic_ns();
    let t0 = 1_000_000_000_u64;
    let wall0 = Instant::now();
    let n = 150_u32;
    let mut expected = Vec::new();
    let mut writes = Vec::new();
    for seq in 0..n {
        let mut f = frame(seq, t0);
        let mut bytes = Vec::new();
        match seq {
            20 => bytes.extend_from_slice(b"\x00\xff noise"),
            30 => {
                let mut bad = encode(&frame(999, t0));
                bad[50] ^= 4;
                bytes.extend_from_slice(&bad); // bad CRC, then frame 30
            }
            40 | 41 => continue, // lost
            60 => f.status = Status(Status::GYRO_FAULT | Status::TEMPERATURE_FAULT),
            _ => {}
        }
        bytes.extend_from_slice(&encode(&f));
        if seq == 70 {
            bytes.extend_from_slice(&encode(&f)); // repeated
        }
        expected.push(f);
        writes.push((seq, bytes));
    }
    // The IMU writes at its rate on its own thread while the source reads: the
    // offset estimate needs real delays.
    let writer = std::thread::spawn(move || {
        for (seq, bytes) in writes {
            let due = wall0 + Duration::from_nanos(u64::from(seq) * DT_NS);
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            master.write_all(&bytes).expect("write pty");
        }
        master
    });
    let samples = collect(&mut src, expected.len(), Duration::from_secs(5));
    let _master = writer.join().expect("writer");
    assert_eq!(samples.len(), expected.len(), "counters {:?}", src.counters());
    let offset = src.clock.offset().expect("offset acquired");
    for (s, f) in samples.iter().zip(&expected) {
        assert_eq!((s.delta_angle_b, s.delta_velocity_b), (f.delta_angle, f.delta_velocity));
    }
    // The offset moves by at most 100 ppm of the interval per sample (1 us per 10 ms).
    for (w, f) in samples.windows(2).zip(expected.windows(2)) {
        let mapped = w[1].header.sensor_time_ns - w[0].header.sensor_time_ns;
        let imu = (f[1].sensor_time_ns - f[0].sensor_time_ns) as i64;
        assert!((mapped - imu).abs() * 10_000 <= imu + 10_000, "seq {}: {mapped} vs {imu}", f[1].sequence);
    }
    // The offset maps IMU time onto the receipt clock: IMU time t0 was sent at
    // `start`, so offset ≈ start − t0 plus the smallest transport delay (≥ 0, and
    // under 20 ms even on a loaded machine).
    let delay = offset - (start - t0 as i64);
    assert!((-1_000_000..20_000_000).contains(&delay), "smallest delay {delay} ns");
    let faulted = &samples[expected.iter().position(|f| f.sequence == 60).expect("60")];
    assert!(faulted.header.has(ImuSample::GYRO_FAULT) && !faulted.is_usable());
    let c = src.counters();
    // 150 counters, 2 never sent, 1 sent twice: 149 frames.
    assert_eq!(
        (c.frames, c.of(imu_frame::ErrorKind::BadCrc), c.of(imu_frame::ErrorKind::Garbage)),
        (149, 1, 1)
    );
    let q = src.sequence.counters;
    assert_eq!((q.gaps, q.lost, q.repeats, q.restarts), (1, 2, 1, 0));
    assert_eq!((src.status.gyro_fault, src.status.temperature_fault, src.status.accel_fault), (1, 1, 0));
    drop(slave);
}

#[test]
fn frames_over_udp_several_per_datagram() {
    let t = Transport::udp("127.0.0.1:0".parse().expect("addr"), None, None).expect("bind");
    let Transport::Udp(sock) = &t else { panic!("udp") };
    let to = sock.local_addr().expect("addr");
    let mut src = FrameSource::new(t, 0.002, 100.0);
    let tx = UdpSocket::bind("127.0.0.1:0").expect("sender");
    let wall0 = Instant::now();
    // 120 frames, 4 per datagram (a 25 Hz packet rate), over 1.2 s of IMU time; one
    // datagram cut short in its last frame.
    let writer = std::thread::spawn(move || {
        for k in 0..30_u32 {
            let mut d = Vec::new();
            for seq in 4 * k..4 * k + 4 {
                d.extend_from_slice(&encode(&frame(seq, 0)));
            }
            if k == 10 {
                d.truncate(d.len() - 30);
            }
            let due = wall0 + Duration::from_nanos(u64::from(4 * k + 3) * DT_NS);
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            tx.send_to(&d, to).expect("send");
        }
    });
    let samples = collect(&mut src, 119, Duration::from_secs(5));
    writer.join().expect("writer");
    assert_eq!(samples.len(), 119);
    let c = src.counters();
    assert_eq!((c.frames, c.of(imu_frame::ErrorKind::Truncated)), (119, 1));
    assert_eq!((src.sequence.counters.gaps, src.sequence.counters.lost), (1, 1));
    // Consecutive samples 10 ms apart to within the slew (1 us per sample).
    for w in samples.windows(2) {
        let dt = w[1].header.sensor_time_ns - w[0].header.sensor_time_ns;
        let steps = ((dt as f64) / DT_NS as f64).round() as i64;
        assert!((dt - steps * DT_NS as i64).abs() <= 1_000, "dt {dt}");
    }
}

/// The map on synthetic arrivals: a true delay of 3 ms plus exponential queueing
/// jitter (mean 2 ms, its minimum over a 1 s window of 100 frames is ~20 us), an IMU
/// clock 30 ppm slow against the host. Expected: the offset starts at the first
/// frame's delay, converges at 100 ppm towards the minimum delay (error ≤ the first
/// excess − 100 ppm · (t − 1 s), and ≥ −(30 ppm drift over two windows)), follows the 30 ppm drift
/// (below the limit), and no interval moves by more than 100 ppm of 10 ms; every
/// bound on the offset is widened by the deadband (`DEADBAND_NS`) it may sit in.
#[test]
fn the_clock_map_follows_drift_within_its_slew_limit() {
    let mut m = ClockMap::new(100.0);
    let mut x = 0x2545_F491_4F6C_DD1D_u64;
    let mut uniform = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1_u64 << 53) as f64
    };
    let (base, drift) = (5_000_000_000_i64, 30e-6);
    let mut last: Option<(i64, i64)> = None;
    let mut worst_step = 0_i64;
    let mut err_end = 0_i64;
    let mut first_excess = 0_i64;
    for k in 0..60_000_i64 {
        // 10 min at 100 Hz.
        let imu = k * 10_000_000;
        let host_true = base + imu + (imu as f64 * drift) as i64; // the host time when the IMU stamped
        let jitter = (-2e6 * uniform().max(1e-12).ln()) as i64;
        let arrival = host_true + 3_000_000 + jitter;
        m.observe(imu, arrival);
        let Some(off) = m.offset() else { continue };
        let mapped = imu + off;
        if let Some((pi, pm)) = last {
            worst_step = worst_step.max(((mapped - pm) - (imu - pi)).abs());
        }
        last = Some((imu, mapped));
        let e = mapped - (host_true + 3_000_000);
        if k == 0 {
            first_excess = e;
        }
        // Never ahead of the true delay by more than two windows of drift (the target is
        // a window old and the truth moves on during the next one: 60 us) plus 10 us; never further behind than the first excess decayed at 100 ppm
        // (floor: the window minimum's own excess, ~20 us, plus a window of drift).
        // The deadband lets the offset sit up to DEADBAND_NS either side of the target.
        let band = sinsd::ingest::imu_frame::DEADBAND_NS;
        assert!(e >= -70_000 - band, "k {k}: error {e} ns");
        // The slew starts when the first window closes, after 1 s.
        let decayed = first_excess as f64 - 100e-6 * (imu - 1_000_000_000).max(0) as f64;
        assert!(e as f64 <= decayed.max(60_000.0 + band as f64) + 1_000.0, "k {k}: error {e} ns");
        err_end = e;
    }
    // The window minimum trails the drift by one window (30 us) plus its jitter floor.
    assert!(
        err_end.abs() < 100_000 + sinsd::ingest::imu_frame::DEADBAND_NS,
        "offset error after 10 min of 30 ppm drift: {err_end} ns"
    );
    assert!(worst_step <= 1_000, "an interval changed by {worst_step} ns (limit 1 us)");
    assert_eq!(m.reseats, 0);
    // A clock step of 1 s is re-seated, not slewed.
    let imu = 60_000 * 10_000_000;
    let off = m.observe(imu, base + imu - 1_000_000_000);
    assert_eq!((off, m.reseats), (Some(base - 1_000_000_000), 1));
}

/// The deadband: window minima that wander by ±60 µs around the first frame's delay
/// (the pty's, measured in tests/tests/interfaces_serial_udp.rs: 57–121 µs) leave
/// the offset exactly where the first frame put it, so the sample times stay on the
/// IMU's grid; a minimum 1 ms lower is followed to the band's edge.
#[test]
fn the_clock_map_holds_still_inside_its_deadband() {
    use sinsd::ingest::imu_frame::DEADBAND_NS;
    let mut m = ClockMap::new(100.0);
    let base = 2_000_000_000_i64;
    let first = base + 80_000;
    assert_eq!(m.observe(0, first), Some(first));
    // 20 s: window k's minimum is 80 µs ± 60 µs (alternating), other frames later.
    for k in 1..2_000_i64 {
        let imu = k * 10_000_000;
        let window = imu / 1_000_000_000;
        let min_excess = if window % 2 == 0 { 20_000 } else { 140_000 };
        let excess = if k % 100 == 50 { min_excess } else { min_excess + 500_000 };
        m.observe(imu, base + imu + excess);
        assert_eq!(m.offset(), Some(first), "k {k}");
    }
    // The true delay drops by 1 ms: followed at 100 ppm to DEADBAND_NS above it.
    for k in 2_000..4_000_i64 {
        let imu = k * 10_000_000;
        m.observe(imu, base + imu - 920_000);
    }
    assert_eq!(m.offset(), Some(base - 920_000 + DEADBAND_NS));
    assert_eq!(m.reseats, 0);
}
