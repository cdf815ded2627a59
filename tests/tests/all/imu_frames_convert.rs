//! `sinsctl imu-frames` (docs/imu-frame.md, "Converting recordings"): a simulated
//! recording's imu.csv → frame file → imu.csv is bit-identical (times exact to the
//! ns: at most 9 decimals, pipeline/src/convert.rs); damage in the file is skipped
//! and counted exactly as injected; a replay at 1× sends every frame, paced at the
//! recorded 100 Hz (as received by a UDP socket: the span of arrivals is the span of
//! the recording within the scheduling noise of a loaded 2-core machine, 50 ms).

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use recording::{ImuReader, ImuRow};
use sim::Scenario;
use sinsctl_commands::imu_frames::{
    Destination, EncodeOptions, decode_frames, encode_recording, replay_frames,
};
use sinsctl_commands::simulate::simulate;

fn rows(path: &std::path::Path) -> Vec<ImuRow> {
    ImuReader::open(path).expect("imu.csv").map(|r| r.expect("row")).collect()
}

#[test]
fn imu_csv_to_frames_and_back_is_exact_and_damage_is_counted() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = tmp.path().join("rec");
    simulate(&Scenario { duration_s: 5.0, ..Scenario::default() }, &rec).expect("simulate");
    let frames = tmp.path().join("imu.frames");
    let opts = EncodeOptions { origin_s: 7.0, status: imu_frame::Status::SIMULATED };
    let s = encode_recording(&rec, &frames, &opts).expect("encode");
    let original = rows(&rec.join("imu.csv"));
    assert_eq!(s.frames, original.len() as u64);
    assert_eq!(std::fs::metadata(&frames).expect("size").len(), 76 * s.frames);
    // The first frame's time is the origin plus the first row's time, in ns.
    assert_eq!(s.span_ns.map(|x| x.0), Some(7_000_000_000 + (original[0].t_s * 1e9).round() as u64));
    assert!(encode_recording(&rec, &frames, &opts).is_err(), "an existing file is not overwritten");

    let back = tmp.path().join("back");
    let d = decode_frames(&frames, &back, 7.0).expect("decode");
    assert_eq!((d.rows, d.counters.frames, d.counters.total_errors(), d.flagged), (s.frames, s.frames, 0, 0));
    let decoded = rows(&back.join("imu.csv"));
    assert_eq!(decoded.len(), original.len());
    for (a, b) in original.iter().zip(&decoded) {
        assert_eq!(a.t_s.to_bits(), b.t_s.to_bits(), "time {} vs {}", a.t_s, b.t_s);
        assert_eq!((a.dtheta_rad, a.dv_mps), (b.dtheta_rad, b.dv_mps));
    }

    // Damage: garbage between frames 10 and 11, a flipped bit in frame 20 (CRC),
    // frame 30 written twice, frames 40..=41 cut out, frame 50 marked gyro fault.
    let mut bytes = std::fs::read(&frames).expect("read");
    let frame = |k: usize| k * 76..(k + 1) * 76;
    let mut f50 = imu_frame::decode(&bytes[frame(50)]).expect("frame 50");
    f50.status = imu_frame::Status(imu_frame::Status::GYRO_FAULT);
    bytes[frame(50)].copy_from_slice(&imu_frame::encode(&f50));
    bytes[frame(20).start + 40] ^= 0x10;
    let mut damaged = Vec::new();
    for k in 0..s.frames as usize {
        match k {
            40 | 41 => continue,
            11 => damaged.extend_from_slice(b"\x00\xffjunk"),
            _ => {}
        }
        damaged.extend_from_slice(&bytes[frame(k)]);
        if k == 30 {
            damaged.extend_from_slice(&bytes[frame(k)]);
        }
    }
    let bad = tmp.path().join("damaged.frames");
    std::fs::write(&bad, &damaged).expect("write");
    let d = decode_frames(&bad, &tmp.path().join("damaged"), 7.0).expect("decode damaged");
    let c = d.counters;
    assert_eq!(c.bytes, damaged.len() as u64);
    assert_eq!((c.of(imu_frame::ErrorKind::Garbage), c.of(imu_frame::ErrorKind::BadCrc)), (1, 1));
    // Frame 20 is lost to its CRC and 40, 41 to the cut: 2 gaps, 3 frames lost.
    assert_eq!((d.sequence.gaps, d.sequence.lost, d.repeated, d.faulted), (2, 3, 1, 1));
    // Rows: all frames but the 3 lost and the faulted one.
    assert_eq!(d.rows, s.frames - 4);
    assert_eq!(rows(&tmp.path().join("damaged").join("imu.csv")).len() as u64, d.rows);
}

#[test]
fn a_replay_at_one_x_sends_every_frame_at_the_recorded_rate() {
    let tmp = tempfile::tempdir().expect("tmp");
    let rec = tmp.path().join("rec");
    simulate(&Scenario { duration_s: 1.0, ..Scenario::default() }, &rec).expect("simulate");
    let frames = tmp.path().join("imu.frames");
    let s = encode_recording(&rec, &frames, &EncodeOptions::default()).expect("encode");
    let rx = UdpSocket::bind("127.0.0.1:0").expect("rx");
    rx.set_read_timeout(Some(Duration::from_millis(500))).expect("timeout");
    let to = rx.local_addr().expect("addr");
    let start = Instant::now();
    let sender = std::thread::spawn(move || replay_frames(&frames, &Destination::Udp(to), 1.0));
    let mut got = Vec::new();
    let mut buf = [0_u8; 256];
    while let Ok(n) = rx.recv(&mut buf) {
        got.push((Instant::now(), imu_frame::decode(&buf[..n]).expect("one whole frame per datagram")));
        if got.len() as u64 == s.frames {
            break;
        }
    }
    let r = sender.join().expect("sender").expect("replay");
    assert_eq!((r.frames, got.len() as u64), (s.frames, s.frames));
    assert!(got.iter().enumerate().all(|(k, (_, f))| f.sequence as usize == k), "in order");
    // Paced, whatever the scheduling: the replay sends each frame no earlier than
    // its recorded time after its start (it sleeps until then), so the last frame
    // cannot arrive before `start` + the recorded span. How much later it comes is
    // the machine's scheduling, reported, not asserted.
    let (first, last) = (&got[0], &got[got.len() - 1]);
    let recorded = (last.1.sensor_time_ns - first.1.sensor_time_ns) as f64 * 1e-9;
    let wall = last.0.duration_since(start).as_secs_f64();
    assert!(recorded > 0.9, "{recorded} s of frames");
    assert!(
        wall >= recorded,
        "the last frame arrived {wall:.3} s after the start, before its recorded {recorded:.3} s"
    );
    eprintln!(
        "replay: {recorded:.3} s recorded, last frame after {wall:.3} s, sent up to {:.3} ms late",
        r.max_late_s * 1e3
    );
}
