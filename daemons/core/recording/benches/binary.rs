//! Binary (`.sinsrec`) vs CSV read throughput on the same 2 000 000 IMU rows
//! (100 Hz, full-precision values as a simulator writes them, 5.6 h of data).
//! Criterion prints rows/s as "elem/s"; the ratio binary/CSV is printed at
//! the end, and the time of the CRC-32 alone over the binary file's bytes
//! (its share of the binary read). Files live in a temp dir that is removed at the end.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use recording::binary::{CreationInfo, ImuBinReader, ImuBinWriter};
use recording::{ImuReader, ImuWriter};

const ROWS: usize = 2_000_000;

fn read_binary(path: &Path) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for row in ImuBinReader::open(path).expect("open binary") {
        sum += row.expect("valid record").dv_mps[2];
        n += 1;
    }
    assert_eq!(n, ROWS);
    sum
}

fn read_csv(path: &Path) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for row in ImuReader::open(path).expect("open csv") {
        sum += row.expect("valid row").dv_mps[2];
        n += 1;
    }
    assert_eq!(n, ROWS);
    sum
}

/// Best of `k` timed passes [s] (the ratio printed at the end).
fn best_of(k: usize, f: impl Fn() -> f64) -> f64 {
    (0..k)
        .map(|_| {
            let t = Instant::now();
            black_box(f());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let bin = dir.path().join("imu.sinsrec");
    let csv = dir.path().join("imu.csv");
    let data = common::rows(ROWS);
    let mut w = ImuBinWriter::create(&bin, &CreationInfo::now("bench")).expect("create binary");
    let mut wc = ImuWriter::create(&csv, &[] as &[&str]).expect("create csv");
    for r in &data {
        w.write(r).expect("write binary");
        wc.write(r).expect("write csv");
    }
    w.finish().expect("finish binary");
    wc.flush().expect("flush csv");
    drop(data);
    let size = |p: &Path| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0);
    println!(
        "{ROWS} IMU rows: imu.sinsrec {} bytes ({:.1} B/row), imu.csv {} bytes ({:.1} B/row)",
        size(&bin),
        size(&bin) as f64 / ROWS as f64,
        size(&csv),
        size(&csv) as f64 / ROWS as f64
    );

    let mut g = c.benchmark_group("imu_read_2M");
    g.throughput(Throughput::Elements(ROWS as u64));
    g.sample_size(10);
    g.bench_function("binary", |b| b.iter(|| black_box(read_binary(&bin))));
    g.bench_function("csv", |b| b.iter(|| black_box(read_csv(&csv))));
    // The CRC-32 share of the binary read: the checksum alone over the file's bytes in memory.
    let bytes = std::fs::read(&bin).expect("read binary file");
    g.bench_function("crc32_only", |b| b.iter(|| black_box(crc32fast::hash(black_box(&bytes)))));
    g.finish();
    drop(bytes);

    let tb = best_of(3, || read_binary(&bin));
    let tc = best_of(3, || read_csv(&csv));
    println!(
        "best of 3: binary {:.3} s ({:.1} M rows/s), csv {:.3} s ({:.2} M rows/s): binary is {:.1}x faster",
        tb,
        ROWS as f64 / tb / 1e6,
        tc,
        ROWS as f64 / tc / 1e6,
        tc / tb
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
