//! The random processes have the configured σ and correlation time.
//!
//! Tolerances come from the sample size: for an AR(1) sequence with lag-one
//! correlation a over N samples, the sample variance has relative standard
//! deviation ≈ √(2(1 + a²)/((1 − a²)N)) and the lag-L autocorrelation estimate a
//! standard deviation ≈ √((1 + a²)(1 + ρ_L²)/((1 − a²)N)) (Bartlett's formula
//! for an exponential autocorrelation). Each check allows 5 of those deviations.

use sim::current::CurrentModel;
use sim::imu_errors::ImuErrorModel;
use sim::rng::{Markov, Normal, Stream};
use sim::{Current, ImuErrors};

struct Stats {
    sigma: f64,
    rho_lag: f64,
    sigma_tol: f64,
    rho_tol: f64,
}

/// σ and the autocorrelation at `lag` samples of `x`, with the tolerances for a
/// process of lag-one correlation `a`.
fn stats(x: &[f64], lag: usize, a: f64) -> Stats {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let cov = x.windows(lag + 1).map(|w| (w[0] - mean) * (w[lag] - mean)).sum::<f64>() / (n - lag as f64);
    let rho = cov / var;
    let g = (1.0 + a * a) / (1.0 - a * a);
    let rho_expected = a.powi(lag as i32);
    Stats {
        sigma: var.sqrt(),
        rho_lag: rho,
        // Relative σ deviation is half the relative variance deviation.
        sigma_tol: 5.0 * 0.5 * (2.0 * g / n).sqrt(),
        rho_tol: 5.0 * (g * (1.0 + rho_expected * rho_expected) / n).sqrt(),
    }
}

#[test]
fn markov_process_has_its_sigma_and_correlation_time() {
    let (sigma, tau, dt) = (0.7, 10.0, 0.1);
    let mut rng = Normal::new(11, Stream::GyroMarkov);
    let mut m = Markov::new(sigma, tau, dt, rng.draw());
    let x: Vec<f64> = (0..1_000_000).map(|_| m.step(rng.draw())).collect();
    let lag = (tau / dt) as usize;
    let s = stats(&x, lag, (-dt / tau).exp());
    assert!((s.sigma / sigma - 1.0).abs() < s.sigma_tol, "σ {} vs {sigma} (tol {})", s.sigma, s.sigma_tol);
    // At lag τ the autocorrelation of a first-order Markov process is e^{−1}.
    assert!((s.rho_lag - (-1f64).exp()).abs() < s.rho_tol, "ρ(τ) = {} (tol {})", s.rho_lag, s.rho_tol);
}

#[test]
fn sensor_markov_drift_and_bias_have_their_sigma_and_tau() {
    // Only the Markov parts switched on; read back through the sensor-truth accessors.
    let e = ImuErrors {
        gyro_drift_dph: [0.0; 3],
        accel_bias_mps2: [0.0; 3],
        gyro_markov_sigma_dph: [0.01, 0.02, 0.005],
        gyro_markov_tau_s: 20.0,
        accel_markov_sigma_mps2: [3e-4, 1e-4, 2e-4],
        accel_markov_tau_s: 5.0,
        gyro_noise_dph_per_sqrt_hz: 0.0,
        accel_noise_mps2_per_sqrt_hz: 0.0,
        ..ImuErrors::default()
    };
    let dt = 0.1;
    let mut m = ImuErrorModel::new(&e, 5, dt);
    let z = nalgebra::Vector3::zeros();
    let n = 400_000;
    let mut g: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut a: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(n));
    for _ in 0..n {
        m.apply(&z, &z);
        for i in 0..3 {
            g[i].push(m.gyro_drift()[i] / shared_types::units::DEG_PER_HOUR);
            a[i].push(m.accel_bias()[i]);
        }
    }
    for i in 0..3 {
        for (x, sigma, tau, what) in [
            (&g[i], e.gyro_markov_sigma_dph[i], e.gyro_markov_tau_s, "gyro"),
            (&a[i], e.accel_markov_sigma_mps2[i], e.accel_markov_tau_s, "accel"),
        ] {
            let s = stats(x, (tau / dt) as usize, (-dt / tau).exp());
            assert!((s.sigma / sigma - 1.0).abs() < s.sigma_tol, "{what}[{i}] σ {} vs {sigma}", s.sigma);
            assert!((s.rho_lag - (-1f64).exp()).abs() < s.rho_tol, "{what}[{i}] ρ(τ) {}", s.rho_lag);
        }
    }
}

#[test]
fn current_has_its_sigma_and_correlation_time() {
    // The spline at its knots: (P_{j−1} + 4P_j + P_{j+1})/6 of the Markov samples,
    // whose variance is σ²(18 + 16a + 2a²)/36 (a = e^{−Δ/τ}); with Δ/τ = 1/120 that is
    // 0.23 % below σ², well inside the tolerance.
    let c = Current { sigma_mps: 0.2, tau_s: 7200.0, knot_spacing_s: 60.0, mean_en_mps: [0.0, 0.0] };
    let mut m = CurrentModel::new(&c, 9);
    let n = 600_000;
    let mut e = Vec::with_capacity(n);
    let mut nn = Vec::with_capacity(n);
    for j in 0..n {
        let s = m.at(j as f64 * 60.0);
        e.push(s.v_en.x);
        nn.push(s.v_en.y);
    }
    let a = (-60.0f64 / 7200.0).exp();
    let smoothing = ((18.0 + 16.0 * a + 2.0 * a * a) / 36.0).sqrt();
    for (x, axis) in [(&e, "east"), (&nn, "north")] {
        let s = stats(x, 120, a);
        assert!(
            (s.sigma / (0.2 * smoothing) - 1.0).abs() < s.sigma_tol,
            "{axis} σ {} (tol {})",
            s.sigma,
            s.sigma_tol
        );
        assert!(
            (s.rho_lag - (-1f64).exp()).abs() < s.rho_tol,
            "{axis} ρ(τ) {} (tol {})",
            s.rho_lag,
            s.rho_tol
        );
    }
}

#[test]
fn white_noise_increments_have_density_times_root_dt() {
    // Only white noise on: dθ = N_g √dt n, dv = N_a √dt n.
    let e = ImuErrors {
        gyro_drift_dph: [0.0; 3],
        accel_bias_mps2: [0.0; 3],
        gyro_markov_sigma_dph: [0.0; 3],
        accel_markov_sigma_mps2: [0.0; 3],
        ..ImuErrors::default()
    };
    let dt = 0.01;
    let mut m = ImuErrorModel::new(&e, 5, dt);
    let z = nalgebra::Vector3::zeros();
    let n = 200_000;
    let (mut sg, mut sa) = (0.0, 0.0);
    for _ in 0..n {
        let (g, a) = m.apply(&z, &z);
        sg += g.norm_squared();
        sa += a.norm_squared();
    }
    let expected_g = 0.02 * shared_types::units::DEG_PER_HOUR * dt.sqrt();
    let expected_a = 3e-4 * dt.sqrt();
    // White: relative σ deviation 1/√(2·3N); 5 of them.
    let tol = 5.0 / (6.0 * n as f64).sqrt();
    assert!(((sg / (3.0 * n as f64)).sqrt() / expected_g - 1.0).abs() < tol);
    assert!(((sa / (3.0 * n as f64)).sqrt() / expected_a - 1.0).abs() < tol);
}
