//! Classical sculling: angular oscillation θ_x = A sin Ωt with an in-phase
//! specific force f_y = B sin Ωt in body axes. In the reference frame the
//! specific force is `R_x(θ) f_b`, whose z component averages over whole periods to
//! `B·(1/T)∫ sin(A sin Ωt) sin Ωt dt = B J1(A)` (Bessel function, Abramowitz &
//! Stegun 9.1.21) and whose y component averages to zero (Savage §7.2.2.2,
//! Titterton & Weston §11.2.2.3: the rectified "sculling" acceleration).
//! Checks: the compensated velocity matches this, and each added previous sample
//! reduces the sculling error by a large factor (same order law as coning).
use integrator::coning::MultiSample;
use integrator::rotation::quat_from_rotation_vector;
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// J1(a) by its power series (A&S 9.1.10).
fn bessel_j1(a: f64) -> f64 {
    let (mut term, mut sum) = (a / 2.0, 0.0);
    for k in 0..20 {
        sum += term;
        let k = k as f64;
        term *= -(a * a / 4.0) / ((k + 1.0) * (k + 2.0));
    }
    sum
}

/// Mean reference-frame specific force over `steps` steps with `n` previous samples.
fn mean_force(a: f64, b: f64, w: f64, h: f64, steps: usize, n: usize) -> Vector3<f64> {
    let mut m = MultiSample::new(n);
    let mut q = UnitQuaternion::identity();
    let mut v = Vector3::zeros();
    for k in 1..=steps {
        let (t0, t1) = ((k - 1) as f64 * h, k as f64 * h);
        let dtheta = Vector3::new(a * ((w * t1).sin() - (w * t0).sin()), 0.0, 0.0);
        let dv = Vector3::new(0.0, b / w * ((w * t0).cos() - (w * t1).cos()), 0.0);
        let (phi, dv_sf) = m.update(&dtheta, &dv, h);
        v += q * dv_sf;
        q = UnitQuaternion::new_normalize((q * quat_from_rotation_vector(&phi)).into_inner());
    }
    v / (steps as f64 * h)
}

#[test]
fn sculling_compensation_recovers_the_rectified_acceleration() {
    // 100 Hz, 5 Hz sculling, A = 1°, B = 1 m/s², 100 s = 500 whole periods.
    let (a, b, h) = (1f64.to_radians(), 1.0, 0.01);
    let w = 2.0 * PI * 5.0;
    let expected = b * bessel_j1(a);
    let err: Vec<f64> = (0..=2).map(|n| (mean_force(a, b, w, h, 10_000, n).z - expected).abs()).collect();
    // Without sculling terms (only ½Δθ×Δv) the error is a few % of the rectified
    // term at x = Ωh = 0.31; each previous sample must buy at least a factor 10
    // (x⁻² ≈ 10; the simulation gives 1.6 %, 3.2e-4, 7.2e-6 relative).
    assert!(err[0] > 1e-3 * expected, "{err:?}");
    assert!(err[1] < err[0] / 10.0 && err[2] < err[1] / 10.0, "{err:?}");
    assert!(err[2] < 1e-5 * expected, "2 previous: error {} of {expected}", err[2]);
    let y = mean_force(a, b, w, h, 10_000, 2).y;
    assert!(y.abs() < 1e-6 * expected, "mean f_y {y}");
}
