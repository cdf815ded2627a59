//! The stream splitter: resynchronisation after garbage, partial frames and bad
//! CRCs, datagram ends, the byte accounting, and the sequence tracker.
//!
//! Expected values are counted by hand from the bytes each test builds; the
//! randomised test checks against the list of frames it deliberately left intact.

use imu_frame::{
    Counters, ErrorKind, FRAME_LEN, Frame, FrameError, SeqEvent, SequenceTracker, Splitter, Status, encode,
};

fn frame(seq: u32) -> Frame {
    Frame {
        sequence: seq,
        sensor_time_ns: 1_000_000_000 + u64::from(seq) * 10_000_000,
        status: Status(0),
        temperature_cdeg: 2500,
        delta_angle: [1e-7 * f64::from(seq), 2e-7, -3e-7],
        delta_velocity: [0.0981, -1e-4, 1e-5 * f64::from(seq)],
    }
}

fn run(s: &mut Splitter, chunks: &[&[u8]]) -> (Vec<Frame>, Vec<FrameError>) {
    let (mut frames, mut errors) = (Vec::new(), Vec::new());
    for c in chunks {
        s.feed(c, |r| match r {
            Ok(f) => frames.push(f),
            Err(e) => errors.push(e),
        });
    }
    s.finish(|r| match r {
        Ok(f) => frames.push(f),
        Err(e) => errors.push(e),
    });
    (frames, errors)
}

fn accounted(c: &Counters) -> bool {
    c.bytes == c.frames * FRAME_LEN as u64 + c.skipped_bytes + c.truncated_bytes
}

#[test]
fn frames_split_across_chunks_of_every_size() {
    let mut bytes = Vec::new();
    for i in 0..5 {
        bytes.extend_from_slice(&encode(&frame(i)));
    }
    for chunk in 1..=bytes.len() {
        let mut s = Splitter::new();
        let chunks: Vec<&[u8]> = bytes.chunks(chunk).collect();
        let (frames, errors) = run(&mut s, &chunks);
        assert_eq!(frames, (0..5).map(frame).collect::<Vec<_>>(), "chunk {chunk}");
        assert!(errors.is_empty(), "chunk {chunk}: {errors:?}");
        assert!(accounted(s.counters()));
    }
}

#[test]
fn garbage_bad_crc_and_false_syncs_are_skipped_and_counted() {
    let mut bytes = b"$GPHDT,90.0,T*0C\r\n".to_vec(); // 18 bytes of NMEA on the wrong port
    bytes.extend_from_slice(&encode(&frame(1)));
    let mut bad = encode(&frame(2));
    bad[30] ^= 0xFF;
    bytes.extend_from_slice(&bad);
    bytes.extend_from_slice(&[0xA5, 0x5A, 7, 76, 0, 0]); // unknown version
    bytes.extend_from_slice(&[0xA5, 0x5A, 1, 99]); // bad length
    bytes.extend_from_slice(&encode(&frame(3)));
    bytes.extend_from_slice(&[0xA5; 3]); // lone first sync bytes
    bytes.extend_from_slice(&encode(&frame(4)));
    bytes.extend_from_slice(&encode(&frame(5))[..40]); // cut off by the end of the stream
    let mut s = Splitter::new();
    let (frames, errors) = run(&mut s, &[&bytes]);
    assert_eq!(frames.iter().map(|f| f.sequence).collect::<Vec<_>>(), [1, 3, 4]);
    let kinds: Vec<ErrorKind> = errors.iter().map(FrameError::kind).collect();
    assert_eq!(
        kinds,
        [
            ErrorKind::Garbage,
            ErrorKind::BadCrc,
            ErrorKind::UnknownVersion,
            ErrorKind::BadLength,
            ErrorKind::Garbage,
            ErrorKind::Truncated
        ]
    );
    assert_eq!(errors[0], FrameError::Garbage { skipped: 18 });
    assert_eq!(errors[4], FrameError::Garbage { skipped: 3 });
    assert_eq!(errors[5], FrameError::Truncated { have: 40 });
    let c = s.counters();
    assert_eq!((c.frames, c.of(ErrorKind::BadCrc), c.of(ErrorKind::Garbage), c.total_errors()), (3, 1, 2, 6));
    // 18 + (76 bad) + 6 + 4 + 3 skipped, 40 truncated.
    assert_eq!((c.skipped_bytes, c.truncated_bytes), (18 + 76 + 6 + 4 + 3, 40));
    assert!(accounted(c));
}

#[test]
fn a_frame_starting_inside_a_rejected_one_is_found() {
    // The first frame's tail is lost (a serial overrun), the next frame follows at
    // once: the false candidate's CRC fails and the real frame inside it is kept.
    let mut bytes = encode(&frame(1))[..50].to_vec();
    bytes.extend_from_slice(&encode(&frame(2)));
    let mut s = Splitter::new();
    let (frames, errors) = run(&mut s, &[&bytes[..10], &bytes[10..]]);
    assert_eq!(frames, [frame(2)]);
    assert_eq!(errors.iter().map(FrameError::kind).collect::<Vec<_>>(), [ErrorKind::BadCrc]);
    assert!(accounted(s.counters()));
}

#[test]
fn a_datagram_end_drops_a_partial_frame() {
    let mut s = Splitter::new();
    let mut d = encode(&frame(1)).to_vec();
    d.extend_from_slice(&encode(&frame(2))[..20]);
    let (mut frames, mut errors) = (Vec::new(), Vec::new());
    let mut on = |r: Result<Frame, FrameError>| match r {
        Ok(f) => frames.push(f.sequence),
        Err(e) => errors.push(e),
    };
    s.datagram(&d, &mut on);
    // The rest of frame 2 in the next datagram is no frame: datagrams do not join.
    s.datagram(&encode(&frame(2))[20..], &mut on);
    s.datagram(&encode(&frame(3)), &mut on);
    assert_eq!(frames, [1, 3]);
    assert_eq!(errors, [FrameError::Truncated { have: 20 }, FrameError::Garbage { skipped: 56 }]);
    assert_eq!(s.pending(), 0);
    assert!(accounted(s.counters()));
}

/// Deterministic xorshift, so the test needs no RNG crate and always sees the same bytes.
struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

#[test]
fn every_intact_frame_survives_random_corruption() {
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    let mut bytes = Vec::new();
    let mut intact = Vec::new();
    for seq in 0..5_000 {
        let mut b = encode(&frame(seq)).to_vec();
        match rng.next() % 10 {
            0 => {
                let i = (rng.next() % FRAME_LEN as u64) as usize;
                b[i] ^= 1 << (rng.next() % 8); // one flipped bit: rejected
            }
            1 => b.truncate((rng.next() % FRAME_LEN as u64) as usize), // lost tail
            2 => {
                // Garbage before the frame, sync bytes included.
                for _ in 0..rng.next() % 20 {
                    b.insert(0, [0xA5, 0x5A, 0x00, (rng.next() & 0xFF) as u8][(rng.next() % 4) as usize]);
                }
                intact.push(seq);
            }
            _ => intact.push(seq),
        }
        bytes.extend_from_slice(&b);
    }
    let mut s = Splitter::new();
    let mut chunks = Vec::new();
    let mut rest = bytes.as_slice();
    while !rest.is_empty() {
        let n = ((rng.next() % 200) as usize + 1).min(rest.len());
        chunks.push(&rest[..n]);
        rest = &rest[n..];
    }
    let (frames, _) = run(&mut s, &chunks);
    let got: Vec<u32> = frames.iter().map(|f| f.sequence).collect();
    assert_eq!(got, intact, "every intact frame, nothing else");
    for f in &frames {
        assert_eq!(*f, frame(f.sequence));
    }
    assert!(accounted(s.counters()));
    assert!(s.counters().of(ErrorKind::BadCrc) > 0);
}

#[test]
fn the_sequence_tracker_handles_wrap_gaps_repeats_and_restarts() {
    let mut t = SequenceTracker::new();
    let events: Vec<SeqEvent> =
        [u32::MAX - 1, u32::MAX, 0, 1, 1, 4, 5, 2].into_iter().map(|s| t.push(s)).collect();
    assert_eq!(
        events,
        [
            SeqEvent::First,
            SeqEvent::Next,
            SeqEvent::Next, // 2^32 - 1 -> 0 is the next frame, not a restart
            SeqEvent::Next,
            SeqEvent::Repeat,
            SeqEvent::Gap { lost: 2 },
            SeqEvent::Next,
            SeqEvent::Restart { from: 5, to: 2 },
        ]
    );
    assert_eq!((t.counters.gaps, t.counters.lost, t.counters.repeats, t.counters.restarts), (1, 2, 1, 1));
    // A gap across the wrap: 2^32 - 2 -> 1 loses 2^32 - 1 and 0.
    let mut t = SequenceTracker::new();
    t.push(u32::MAX - 1);
    assert_eq!(t.push(1), SeqEvent::Gap { lost: 2 });
}
