//! Static ship at 60°N with GNSS velocity: the filter run in closed loop on the
//! test's own mechanization (common.rs), with feedback. The level errors and the
//! heading error converge; the heading σ reaches the gyrocompassing limit
//! `σ_εE/(Ω cosφ)` (Titterton & Weston §10.2, Groves §14.4.2: east drift and
//! heading error enter φ̇_E only as −ω_N α + ε_E, so static data cannot separate
//! them) — the convergence of α from 1° shows its observability through ω_N α.

use crate::common::{Nav, Rng, apply_errors, nav_error, orthonormalize, rk4, snapshot};
use estimator::state::ATT;
use estimator::{EstimationMask, Estimator, EstimatorConfig, Measurement};
use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::{Attitude, skew};
use shared_types::earth;
use shared_types::units::{DEG, DEG_PER_HOUR};

#[test]
fn static_gnss_velocity_aligns_heading_to_the_gyrocompass_limit() {
    let lat = 60.0 * DEG;
    let truth = Nav {
        c: Attitude { heading: 30.0 * DEG, pitch: 0.0, roll: 0.0 }.c_o_n(),
        v: Vector3::zeros(),
        lat,
        lon: 0.5,
        h: 0.0,
    };
    // Static truth: the sensors read Earth rate and the reaction to gravity.
    let w_true = truth.c.transpose() * earth::earth_rate_n(lat);
    let f_true = truth.c.transpose() * Vector3::new(0.0, 0.0, earth::gravity(lat, 0.0));
    let drift = Vector3::new(0.005, -0.008, 0.01) * DEG_PER_HOUR;
    let bias = Vector3::new(1e-4, -2e-4, 1e-4);

    let mut cfg = EstimatorConfig::default();
    cfg.initial_sigma.attitude_rad = Vector3::new(0.05, 0.05, 1.0) * DEG;
    cfg.initial_sigma.gyro_drift_radps = Vector3::repeat(0.01 * DEG_PER_HOUR);
    cfg.initial_sigma.accel_bias_mps2 = Vector3::repeat(1e-3);
    let sigma_h = cfg.measurement_noise.gnss_velocity_horizontal_mps;
    let sigma_u = cfg.measurement_noise.gnss_velocity_vertical_mps;
    let mut est = Estimator::new(cfg).expect("valid");

    // Computed state: 0.5° heading error, 0.02° level errors, 0.05 m/s, 5 m.
    let mut comp = truth;
    comp.c = (Matrix3::identity() - skew(&Vector3::new(0.02 * DEG, -0.02 * DEG, 0.5 * DEG))) * truth.c;
    comp.v = Vector3::new(0.05, -0.05, 0.0);
    let mut comp_drift = Vector3::zeros();
    let mut comp_bias = Vector3::zeros();
    let mut rng = Rng::new(60);
    let imu_dt = 0.1;
    let minutes = 10;
    let mut nis_sum = 0.0;
    let mut rejected = 0;
    for sec in 0..minutes * 60 {
        let t0 = f64::from(sec);
        let sensors = |_t: f64| (w_true + drift - comp_drift, f_true + bias - comp_bias);
        let mut mean_c = Matrix3::zeros();
        for k in 0..10 {
            comp = rk4(&comp, t0 + f64::from(k) * imu_dt, imu_dt, &sensors);
            mean_c += comp.c / 10.0;
        }
        let (w, f) = sensors(t0);
        let mut snap = snapshot(&comp, t0 + 1.0, &w, &f);
        snap.c_b_n = mean_c;
        snap.f_n = mean_c * f;
        est.predict(1.0, &snap).expect("valid");
        let meas = Measurement::GnssVelocity {
            v_n: truth.v + Vector3::new(rng.gauss() * sigma_h, rng.gauss() * sigma_h, rng.gauss() * sigma_u),
            sigma_mps: None,
        };
        let out = est.update(&meas, &snap, &EstimationMask::ALL);
        // Every NIS is returned, accepted or gated, so the mean is unbiased.
        match out {
            estimator::UpdateOutcome::Accepted { nis, .. } => nis_sum += nis,
            estimator::UpdateOutcome::Rejected { nis, .. } => {
                nis_sum += nis;
                rejected += 1;
            }
            other => panic!("t = {sec}: {other:?}"),
        }
        let corr = est.take_correction();
        // Apply the correction as the integrator does.
        let dr = Vector3::new(
            corr.d_lon * crate::common::metric(comp.lat, comp.h).1,
            corr.d_lat * crate::common::metric(comp.lat, comp.h).0,
            corr.d_h,
        );
        comp = apply_errors(&comp, &corr.phi_n, &corr.dv_n, &dr);
        comp.c = orthonormalize(&comp.c);
        comp_drift += corr.gyro_drift_b;
        comp_bias += corr.accel_bias_b;
    }
    let s = est.sigma();
    let err = nav_error(&comp, &truth);
    let omega_n = earth::OMEGA_E * lat.cos();
    let heading_floor = 0.01 * DEG_PER_HOUR / omega_n; // σ_εE/(Ω cosφ) = 1.33e-3 rad = 0.076°
    let level_floor = 1e-3 / earth::gravity(lat, 0.0); // σ_b/g = 1.0e-4 rad
    let sa = s[ATT.at(2)];
    eprintln!(
        "after {minutes} min: σ_α {:.4}° (limit {:.4}°), heading error {:.4}°, σ_level {:.2e}/{:.2e} rad (σ_b/g {:.2e}), level errors {:.2e}/{:.2e}",
        sa / DEG,
        heading_floor / DEG,
        err[2] / DEG,
        s[ATT.at(0)],
        s[ATT.at(1)],
        level_floor,
        err[0],
        err[1]
    );
    // Cannot beat the limit (≥ 0.95: the drift random walk only raises it); after
    // 10 min (the paper's ~10 min transient) within 1.5× of it (measured 1.0x–1.2x
    // expected from the velocity noise, 0.05 m/s at 1 Hz).
    assert!(
        sa >= 0.95 * heading_floor && sa <= 1.5 * heading_floor,
        "σ_α {:.4}° vs limit {:.4}°",
        sa / DEG,
        heading_floor / DEG
    );
    for i in 0..2 {
        let sl = s[ATT.at(i)];
        assert!(sl <= 1.5 * level_floor, "σ level {i}: {sl:.3e} vs σ_b/g {level_floor:.3e}");
        assert!(err[i].abs() <= 3.0 * sl, "level error {i}: {:.3e} vs 3σ {:.3e}", err[i], 3.0 * sl);
    }
    // Consistency: the mean NIS of 600 3-dof updates is 3 ± 0.1 (1σ, χ²(3)/600);
    // the truth has no IMU noise while Q has it, so slightly below 3 is expected.
    let mean_nis = nis_sum / f64::from(minutes * 60);
    eprintln!("mean NIS {mean_nis:.3}");
    assert!((2.6..3.3).contains(&mean_nis), "mean NIS {mean_nis}");
    // 600 draws at the 99.9 % gate: 0.6 rejections expected; P(> 4) ≈ 4e-4.
    assert!(rejected <= 4, "{rejected} gate rejections");
    // The actual heading error converged from 0.5° to within 3σ.
    assert!(err[2].abs() <= 3.0 * sa, "heading error {:.4}° vs 3σ {:.4}°", err[2] / DEG, 3.0 * sa / DEG);
}
