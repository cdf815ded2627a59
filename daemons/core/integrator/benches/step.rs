//! One `Integrator::step` at 100 Hz on a stationary IMU at 59.9° N (the work per
//! step does not depend on the motion: every term is computed every step).

use criterion::{Criterion, criterion_group, criterion_main};
use integrator::{ImuIncrement, Integrator, IntegratorConfig};
use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::Attitude;
use shared_types::earth;
use std::hint::black_box;

/// An integrator at 59.9° N with the ship's attitude (30°, 1°, −2°) and velocity
/// `v_n`, and the 100 Hz increments of an IMU at rest there (Earth rate plus a
/// small rate, gravity): (integrator, dt, Δθ_b, Δv_b).
fn stationary_imu(v_n: Vector3<f64>) -> (Integrator, f64, Vector3<f64>, Vector3<f64>) {
    let lat = 59.9_f64.to_radians();
    let att = Attitude::from_degrees(30.0, 1.0, -2.0);
    let nav = Integrator::from_ship_attitude(IntegratorConfig::default(), 0.0, lat, 0.5, 0.0, v_n, &att);
    let c_n_b: Matrix3<f64> = nav.c_b_n().transpose();
    let dt = 0.01;
    let dtheta_b = c_n_b * earth::earth_rate_n(lat) * dt + Vector3::new(1e-5, -2e-5, 3e-5);
    let dv_b = c_n_b * Vector3::new(0.0, 0.0, earth::gravity(lat, 0.0)) * dt;
    (nav, dt, dtheta_b, dv_b)
}

fn bench_step(c: &mut Criterion) {
    let (mut nav, dt, dtheta_b, dv_b) = stationary_imu(Vector3::zeros());
    let mut t = 0.0;
    c.bench_function("integrator_step_100hz", |b| {
        b.iter(|| {
            t += dt;
            let imu = ImuIncrement { t, dtheta_b, dv_b };
            black_box(nav.step(black_box(&imu))).ok();
        });
    });
    black_box(nav.solution());
}

/// What a daemon asks of the integrator per IMU sample (pipeline
/// `IntegratorNode::on_imu`, every state published): the step, `C_b^n` (interval
/// means and the published quaternion), the ship's attitude and its Euler rates.
/// The in-process navigator asks less: `bench_sample_heading_rate`.
fn bench_nav_sample(c: &mut Criterion) {
    let (mut nav, dt, dtheta_b, dv_b) = stationary_imu(Vector3::new(4.8, 8.4, 0.0));
    let mut t = 0.0;
    c.bench_function("integrator_nav_sample_100hz", |b| {
        b.iter(|| {
            t += dt;
            let imu = ImuIncrement { t, dtheta_b, dv_b };
            black_box(nav.step(black_box(&imu))).ok();
            black_box(nav.c_b_n());
            black_box(nav.ship_attitude());
            black_box(nav.euler_rates());
            black_box(nav.c_b_n());
        });
    });
    black_box(nav.solution());
}

/// What the in-process navigator asks per IMU sample since issue 22 (pipeline
/// `IntegratorNode::step_imu`, the state assembled only for the rows written):
/// the step, `C_b^n` (interval means) and the heading rate.
fn bench_sample_heading_rate(c: &mut Criterion) {
    let (mut nav, dt, dtheta_b, dv_b) = stationary_imu(Vector3::new(4.8, 8.4, 0.0));
    let mut t = 0.0;
    c.bench_function("integrator_sample_heading_rate_100hz", |b| {
        b.iter(|| {
            t += dt;
            let imu = ImuIncrement { t, dtheta_b, dv_b };
            black_box(nav.step(black_box(&imu))).ok();
            black_box(nav.c_b_n());
            black_box(nav.heading_rate());
        });
    });
    black_box(nav.solution());
}

criterion_group!(benches, bench_step, bench_nav_sample, bench_sample_heading_rate);
criterion_main!(benches);
