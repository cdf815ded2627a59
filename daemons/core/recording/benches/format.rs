//! The text of one number as the CSV writers write it: `recording::shortest`
//! (zmij's digits in ryu's form) against `ryu` itself, on the values of 20 000
//! imu.csv rows (~17 significant digits each, as a simulator writes them).
//! Criterion prints numbers/s as "elem/s".

use std::hint::black_box;

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let values: Vec<f64> = common::rows(20_000)
        .iter()
        .flat_map(|r| std::iter::once(r.t_s).chain(r.dtheta_rad).chain(r.dv_mps))
        .collect();
    let mut g = c.benchmark_group("format_number");
    g.throughput(Throughput::Elements(values.len() as u64));
    let mut out = Vec::with_capacity(32);
    g.bench_function("ryu", |b| {
        b.iter(|| {
            let mut n = 0;
            let mut buf = ryu::Buffer::new();
            for &v in &values {
                out.clear();
                out.extend_from_slice(buf.format_finite(black_box(v)).as_bytes());
                n += out.len();
            }
            black_box(n)
        });
    });
    g.bench_function("shortest", |b| {
        b.iter(|| {
            let mut n = 0;
            let mut fmt = recording::shortest::Shortest::new();
            for &v in &values {
                out.clear();
                fmt.push(&mut out, black_box(v));
                n += out.len();
            }
            black_box(n)
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
