//! Samples per second of the simulator at 100 Hz with the paper's full error model
//! (one simulated minute per iteration, rows counted and dropped).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sim::{CountingSink, Scenario, simulate};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate");
    // One minute around the turn, so the ramps and sideslip are exercised.
    let mut sc = Scenario { duration_s: 60.0, ..Scenario::default() };
    sc.turns[0].start_s = 20.0;
    g.throughput(Throughput::Elements(sc.imu_periods()));
    g.bench_function("paper_100hz_60s", |b| {
        b.iter(|| {
            let mut sink = CountingSink::default();
            simulate(&sc, &mut sink).map(|s| s.imu_rows)
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
