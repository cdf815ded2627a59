//! One predict (dt = 1 s) plus one GNSS position update: the per-second cost of
//! the filter in observation mode.

use criterion::{Criterion, criterion_group, criterion_main};
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement, NavSnapshot};
use nalgebra::{Matrix3, Vector3};
use std::hint::black_box;

/// A ship at 60° N, 30° E, 10 m/s on a course of 30°, with attitude `c_b_n`.
fn ship_at_60n(c_b_n: Matrix3<f64>) -> NavSnapshot {
    NavSnapshot {
        t: 0.0,
        lat: 60f64.to_radians(),
        lon: 30f64.to_radians(),
        h: 0.0,
        v_n: Vector3::new(5.0, 8.66, 0.0),
        c_b_n,
        f_n: Vector3::new(0.0, 0.0, 9.819),
        w_ib_b: Vector3::zeros(),
    }
}

fn bench(c: &mut Criterion) {
    let nav = ship_at_60n(Matrix3::identity());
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

/// The epoch's largest products, nalgebra's dense form against the exact sparse
/// form of `exact_product` (same bits), at a moving ship's Φ and a P after 600
/// epochs of GNSS updates (`phi_p_phit_dense`: the scale of the propagation).
fn products(c: &mut Criterion) {
    use estimator::error_model::discretize_augmented;
    use estimator::error_model::{augmented_system_matrix, continuous_noise, discretize};
    use estimator::exact_product::{report_covariance, top_rows_congruence};
    use estimator::state::{AugMatrix, report_matrix};
    let nav = ship_at_60n(Matrix3::new(0.8, -0.6, 0.0, 0.6, 0.8, 0.0, 0.0, 0.0, 1.0));
    let Ok(mut est) = Estimator::new(EstimatorConfig::default()) else {
        return;
    };
    let meas = Measurement::GnssPosition { lat: nav.lat, lon: nav.lon, h: 0.0, sigma_m: None };
    for _ in 0..600 {
        let _ = est.predict(1.0, &nav);
        est.update(&meas, &nav, &EstimationMask::ALL);
    }
    let p = *est.augmented_covariance();
    let (phi, _) = discretize_augmented(&nav, &est.config().process_noise, 1.0);
    let t = report_matrix();
    c.bench_function("phi_p_phit_dense", |b| b.iter(|| black_box(&phi) * black_box(&p) * phi.transpose()));
    c.bench_function("phi_p_phit_top_rows", |b| {
        b.iter(|| top_rows_congruence::<9, 25>(black_box(&phi), black_box(&p)))
    });
    c.bench_function("t_p_tt_dense", |b| b.iter(|| black_box(&t) * black_box(&p) * t.transpose()));
    c.bench_function("t_p_tt_report_covariance", |b| b.iter(|| report_covariance(black_box(&p))));
    let f = augmented_system_matrix(&nav, &est.config().process_noise);
    let qc = continuous_noise(&nav, &est.config().process_noise);
    c.bench_function("discretize_dense", |b| {
        b.iter(|| {
            let fdt = black_box(&f) * 1.0;
            let phi = AugMatrix::identity() + fdt + 0.5 * fdt * fdt;
            let q = 0.5 * (phi * black_box(&qc) * phi.transpose() + qc) * 1.0;
            (phi, q)
        })
    });
    c.bench_function("discretize_exact_sparse", |b| {
        b.iter(|| discretize(black_box(&f), black_box(&qc), 1.0))
    });
    c.bench_function("discretize_augmented", |b| {
        b.iter(|| discretize_augmented(black_box(&nav), &est.config().process_noise, 1.0))
    });
}

criterion_group!(benches, bench, products);
criterion_main!(benches);
