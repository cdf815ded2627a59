//! Throughput of the frame splitter (frames/s): a clean stream fed in 4 KiB chunks
//! (a serial read), and the same stream with 10 % of the frames corrupted (one
//! flipped bit each: the resynchronisation path).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use imu_frame::{FRAME_LEN, Frame, Splitter, Status, encode};

const FRAMES: usize = 10_000;

fn stream(corrupt_every: Option<usize>) -> Vec<u8> {
    let mut out = Vec::with_capacity(FRAMES * FRAME_LEN);
    for i in 0..FRAMES {
        let mut b = encode(&Frame {
            sequence: i as u32,
            sensor_time_ns: i as u64 * 10_000_000,
            status: Status(0),
            temperature_cdeg: 2500,
            delta_angle: [7.3e-7, 1e-9, -2e-9],
            delta_velocity: [1e-5, 2e-5, 0.0981],
        });
        if corrupt_every.is_some_and(|n| i % n == 0) {
            b[40] ^= 1;
        }
        out.extend_from_slice(&b);
    }
    out
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("imu_frame_splitter");
    g.throughput(Throughput::Elements(FRAMES as u64));
    for (name, data) in [("clean", stream(None)), ("10pct_bad_crc", stream(Some(10)))] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut s = Splitter::new();
                let mut n = 0_u64;
                for chunk in data.chunks(4096) {
                    s.feed(chunk, |r| n += u64::from(r.is_ok()));
                }
                s.finish(|_| {});
                std::hint::black_box(n)
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
