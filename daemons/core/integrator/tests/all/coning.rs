//! Test 4: classical coning. The multi-sample algorithm's attitude drift about the
//! cone axis matches its theoretical residual, and is far below the uncompensated
//! (single-sample) drift.
//!
//! Motion: `q(t) = [cos(β/2), 0, sin(β/2) cos Ωt, sin(β/2) sin Ωt]` (rotation by β
//! about an axis turning in the y–z plane), body rate
//! `ω = [−2Ω sin²(β/2), −Ω sinβ sin Ωt, Ω sinβ cos Ωt]` (Titterton & Weston
//! §11.2.1, Savage §7.1.1.1), so the increments are exact:
//! `Δθ = [−2Ω sin²(β/2) h, sinβ (cos Ωt_k − cos Ωt_{k−1}), sinβ (sin Ωt_k − sin Ωt_{k−1})]`.
//!
//! Expected drift rate about x (independent closed form, x = Ωh, per step / h):
//! the algorithm's x component is `−(1 − cos β) x + 4 sin²β sin²(x/2) Σ k_j sin(jx)`
//! (from the increments above), the exact one is `−(1 − cos β) sin x · (a/2)/sin(a/2)`
//! with `cos(a/2) = cos²(β/2) + sin²(β/2) cos x` (from `q(t_{k−1})* q(t_k)`).
//! Leading orders: `−β²x³/12` (no compensation; Titterton & Weston eq. 11.26 form
//! `Ω(1 − cos β)(1 − sin x/x)`), `−β²x⁵/60` (1 previous sample),
//! `−β²x⁷/280` (2 previous) — derived in `src/coning.rs`.
use integrator::coning::{COEFFICIENTS, MultiSample};
use integrator::rotation::{quat_from_rotation_vector, rotation_vector_from_quat};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::f64::consts::PI;

fn q_true(beta: f64, w: f64, t: f64) -> UnitQuaternion<f64> {
    let (s, c) = (0.5 * beta).sin_cos();
    UnitQuaternion::new_unchecked(Quaternion::new(c, 0.0, s * (w * t).cos(), s * (w * t).sin()))
}

fn dtheta(beta: f64, w: f64, t0: f64, t1: f64) -> Vector3<f64> {
    Vector3::new(
        -2.0 * w * (0.5 * beta).sin().powi(2) * (t1 - t0),
        beta.sin() * ((w * t1).cos() - (w * t0).cos()),
        beta.sin() * ((w * t1).sin() - (w * t0).sin()),
    )
}

/// Theoretical per-step residual about x (module docs).
fn residual(beta: f64, x: f64, k: &[f64]) -> f64 {
    let sum: f64 = k.iter().enumerate().map(|(i, kj)| kj * ((i + 1) as f64 * x).sin()).sum();
    let algo = -(1.0 - beta.cos()) * x + 4.0 * beta.sin().powi(2) * (0.5 * x).sin().powi(2) * sum;
    let (sb, cb) = (0.5 * beta).sin_cos();
    let half = (cb * cb + sb * sb * x.cos()).acos();
    algo + (1.0 - beta.cos()) * x.sin() * half / half.sin()
}

/// Simulated drift rate about the reference x axis [rad/s] with `n` previous
/// samples, over `steps` steps after `n` warm-up steps that fill the history (the
/// lower-order start-up steps would leave a one-off error of ~1e-6 rad that is not
/// part of the drift).
fn simulated_drift(beta: f64, w: f64, h: f64, steps: usize, n: usize) -> f64 {
    let mut m = MultiSample::new(n);
    let mut q = q_true(beta, w, n as f64 * h);
    for k in 1..=steps + n {
        let (t0, t1) = ((k - 1) as f64 * h, k as f64 * h);
        let (phi, _) = m.update(&dtheta(beta, w, t0, t1), &Vector3::zeros(), h);
        if k > n {
            q = UnitQuaternion::new_normalize((q * quat_from_rotation_vector(&phi)).into_inner());
        }
    }
    let t = (steps + n) as f64 * h;
    // Error in reference axes: q_algo = R(e) q_true.
    rotation_vector_from_quat(&(q * q_true(beta, w, t).inverse())).x / (steps as f64 * h)
}

#[test]
fn coning_drift_matches_the_algorithm_residual() {
    // 100 Hz, 5 Hz coning (x = 0.314), β = 1°, 100 s = 500 whole cone periods.
    let (beta, h) = (1f64.to_radians(), 0.01);
    let w = 2.0 * PI * 5.0;
    let x = w * h;
    let mut drift = [0.0; 4];
    for (n, d) in drift.iter_mut().enumerate() {
        *d = simulated_drift(beta, w, h, 10_000, n);
        let expected = residual(beta, x, &COEFFICIENTS[n][..n]) / h;
        // With 3 previous samples the residual (≈ 7e-10 rad/s) is so small that the
        // cross-axis terms neglected in the x-only formula (y/z per-step errors
        // projected through the β excursion, second-order error propagation) are
        // ~20 % of it: checked to 25 % only. 0–2 previous samples: 1 %.
        let tol = if n == 3 { 0.25 } else { 0.01 };
        assert!((*d / expected - 1.0).abs() < tol, "{n} previous: drift {d:e} vs theory {expected:e} rad/s");
    }
    // Leading-order (small β) check of the derivation: within 1 % for the
    // uncompensated algorithm, and within the Taylor remainder for 1 previous.
    let b2 = beta * beta;
    assert!((drift[0] / (-b2 * x.powi(3) / 12.0 / h) - 1.0).abs() < 0.02);
    assert!((drift[1] / (-b2 * x.powi(5) / 60.0 / h) - 1.0).abs() < 0.05);
    // The integrator's algorithm (2 previous samples) is far better than none.
    assert!(drift[2].abs() < 1e-3 * drift[0].abs(), "{drift:?}");
}

#[test]
fn low_rate_coning_at_20_hz() {
    // Sea-trial rate 20 Hz, 1 Hz coning (x = 0.314 again, other h): same residual law.
    let (beta, h) = (0.5f64.to_radians(), 0.05);
    let w = 2.0 * PI * 1.0;
    for n in 1..=2 {
        let d = simulated_drift(beta, w, h, 4000, n);
        let expected = residual(beta, w * h, &COEFFICIENTS[n][..n]) / h;
        assert!((d / expected - 1.0).abs() < 0.01, "{n} previous: {d:e} vs {expected:e}");
    }
}
