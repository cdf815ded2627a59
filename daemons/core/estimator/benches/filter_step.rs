//! One predict (dt = 1 s) plus one GNSS position update: the per-second cost of
//! the filter in observation mode.

use criterion::{Criterion, criterion_group, criterion_main};
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot};
use nalgebra::{Matrix3, Vector3};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let nav = NavSnapshot {
        t: 0.0,
        lat: 60f64.to_radians(),
        lon: 30f64.to_radians(),
        h: 0.0,
        v_n: Vector3::new(5.0, 8.66, 0.0),
        c_b_n: Matrix3::identity(),
        f_n: Vector3::new(0.0, 0.0, 9.819),
        w_ib_b: Vector3::zeros(),
    };
    let meas = Measurement::GnssPosition { lat: nav.lat, lon: nav.lon, h: 0.0, sigma_m: None };
    let Ok(mut est) = Estimator::new(EstimatorConfig::default()) else {
        return;
    };
    c.bench_function("predict_1s_plus_gnss_position_update", |b| {
        b.iter(|| {
            let _ = est.predict(black_box(1.0), black_box(&nav));
            black_box(est.update(black_box(&meas), &nav, &EstimationMask::ALL));
            est.take_correction();
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
