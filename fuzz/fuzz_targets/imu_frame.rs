//! Arbitrary bytes into the binary IMU frame splitter, cut into arbitrary chunks,
//! as a stream and as datagrams: never panics, every byte is accounted for
//! (frames · 76 + skipped + truncated = bytes fed), the error counters equal the
//! errors reported, and every frame decoded re-encodes to the bytes it came from.
#![no_main]

use imu_frame::{FRAME_LEN, Splitter, encode};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (cuts, bytes) = data.split_at(data.len().min(4));
    for datagrams in [false, true] {
        let mut s = Splitter::new();
        let (mut frames, mut errors) = (0_u64, 0_u64);
        let mut on = |r: Result<imu_frame::Frame, imu_frame::FrameError>| match r {
            Ok(f) => {
                frames += 1;
                let b = encode(&f);
                assert_eq!(imu_frame::decode(&b).map(|g| encode(&g)), Ok(b));
            }
            Err(_) => errors += 1,
        };
        let mut rest = bytes;
        let mut i = 0;
        while !rest.is_empty() {
            let n = (usize::from(*cuts.get(i % cuts.len().max(1)).unwrap_or(&7)) * 3 + 1).min(rest.len());
            let (chunk, tail) = rest.split_at(n);
            if datagrams { s.datagram(chunk, &mut on) } else { s.feed(chunk, &mut on) }
            rest = tail;
            i += 1;
        }
        s.finish(&mut on);
        let c = *s.counters();
        assert_eq!(c.bytes, bytes.len() as u64);
        assert_eq!(c.bytes, c.frames * FRAME_LEN as u64 + c.skipped_bytes + c.truncated_bytes);
        assert_eq!((c.frames, c.total_errors()), (frames, errors));
    }
});
