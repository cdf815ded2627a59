//! Cost of one IMU step of the supervisor: K̇ from the gyro (eq. 1) plus the exact
//! FOH cascade update and threshold logic (eq. 2), and one schedule step.

#![allow(missing_docs, clippy::unwrap_used)] // bench harness

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::Attitude;
use std::hint::black_box;
use supervisor::{DetectorConfig, EstimationConfig, Schedule, ScheduleConfig, TurnDetector, heading_rate};

fn bench(c: &mut Criterion) {
    let a = Attitude::from_degrees(30.0, 2.0, 6.0);
    let w = Vector3::new(1e-3, -2e-3, 5e-3);
    let w_in = Vector3::new(0.0, 3.6e-5, 6.3e-5);
    let m = Matrix3::identity();
    c.bench_function("heading_rate", |b| {
        b.iter(|| heading_rate(black_box(&w), black_box(&m), black_box(&a), black_box(&w_in)))
    });
    let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
    let mut t = 0.0;
    c.bench_function("detector_update_100Hz", |b| {
        b.iter(|| {
            t += 0.01;
            det.update(black_box(t), black_box(1e-3 * (t * 0.4).sin())).unwrap()
        })
    });
    let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
    let mut t = 0.0;
    let mut k = 0u32;
    c.bench_function("detector_update_uneven_dt", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            t += 0.005 + 0.01 * f64::from(k % 7) / 7.0; // every step a new dt: coefficients recomputed
            det.update(black_box(t), black_box(1e-3 * (t * 0.4).sin())).unwrap()
        })
    });
    let mut s = Schedule::new(ScheduleConfig::default(), EstimationConfig::default()).unwrap();
    let mut ts = 0.0;
    c.bench_function("schedule_update", |b| {
        b.iter(|| {
            ts += 1.0;
            let p = s.update(black_box(ts), true, &[]).unwrap();
            s.drain_events().count();
            p
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
