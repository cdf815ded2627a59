//! imu.csv read and write throughput on a generated 200 000-row file (100 Hz,
//! full-precision values as a simulator writes them). Criterion prints rows/s
//! as "elem/s". The file lives in a temp dir and is removed at the end.

use std::hint::black_box;
use std::path::PathBuf;

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use recording::{ImuReader, ImuRow, ImuWriter};

const ROWS: usize = 200_000;

fn write_file(path: &PathBuf, rows: &[ImuRow]) {
    let mut w = ImuWriter::create(path, &[] as &[&str]).expect("create bench file");
    for r in rows {
        w.write(r).expect("write bench row");
    }
    w.flush().expect("flush bench file");
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("recording-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("imu.csv");
    let data = common::rows(ROWS);
    write_file(&path, &data);
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    println!("imu.csv: {ROWS} rows, {bytes} bytes ({:.0} bytes/row)", bytes as f64 / ROWS as f64);

    let mut g = c.benchmark_group("imu_csv");
    g.throughput(Throughput::Elements(ROWS as u64));
    g.sample_size(20);
    g.bench_function("read_200k_rows", |b| {
        b.iter(|| {
            let reader = ImuReader::open(&path).expect("open");
            let mut n = 0usize;
            let mut sum = 0.0;
            for row in reader {
                let row = row.expect("valid row");
                sum += row.dv_mps[2];
                n += 1;
            }
            assert_eq!(n, ROWS);
            black_box(sum)
        });
    });
    g.bench_function("write_200k_rows", |b| {
        let out = dir.join("imu_w.csv");
        b.iter(|| write_file(&out, black_box(&data)));
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
