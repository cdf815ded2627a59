//! Test 3: textbook error responses of the free-inertial (horizontal) solution,
//! stationary at 59.9° N, ship level, heading 0 (b = n axes: x east, y north, z up).
//!
//! Error model in OUR conventions (Titterton & Weston §12.3, ψ-angle form; our φ is
//! their ψ since `C_b^{n'} = (I − [φ×]) C_b^n`), δ = computed − true, stationary,
//! gyro error ε_n = C_b^n·drift_b, accelerometer error b_n = C_b^n·bias_b:
//!
//! ```text
//! φ̇ = −ω_ie × φ + δω_in − ε_n,   δω_en = [−δv_N/R, δv_E/R, δv_E tanφ/R],
//!                                 δω_ie = [0, −Ω sinφ δL, Ω cosφ δL]
//! δv̇ = f_n × φ + b_n  (f_n = [0,0,g])  ⇒  δv̇_E = −g φ_N + b_E,  δv̇_N = g φ_E + b_N
//! ```
//!
//! (derivation of the first line: differentiate `C' = (I − Φ)C` with the erroneous
//! rates and keep first-order terms; the second: `f' = (I − Φ) C f_b = f + f × φ`).
//!
//! * Tilt φ_E(0) = φ0: Schuler oscillation `φ_E = φ0 cos ω_s t`,
//!   `δv_N = (g φ0/ω_s) sin ω_s t`, modulated by the Foucault rate `cos(Ω sinφ t)`.
//! * Bias: setting δv̇ = 0 gives the mean tilt `φ_E = −b_N/g`, `φ_N = +b_E/g`
//!   (averaged over whole Schuler periods).
//! * Gyro drift, long-period (Schuler-averaged: δv̇ ≈ 0 ⇒ φ_E, φ_N ≈ 0) solution,
//!   `C = cosφ, S = sinφ`:
//!
//!   ```text
//!   φ̇_U = (Ω/C) δL + tanφ ε_N − ε_U,   δL̇ = −Ω C φ_U − ε_E
//!   ε_E only:   φ_U = δK = −ε_E/(Ω C) (1 − cos Ωt)
//!   ε_N, ε_U:   φ_U = (tanφ ε_N − ε_U) sin(Ωt)/Ω,
//!               δL = (S ε_N − C ε_U)(cos Ωt − 1)/Ω,
//!               east error E = R_N [C (C ε_N + S ε_U) t + S (S ε_N − C ε_U) sin(Ωt)/Ω]
//!   ```
//!
//!   The simulated errors are averaged over one Schuler period (centred window) and
//!   compared with this analytic long-period solution averaged over the same
//!   window (a sinusoid of frequency Ω is scaled by sinc(ΩT_s/2)).

use crate::common::*;
use integrator::{Integrator, IntegratorConfig, NavCorrection};
use nalgebra::{Matrix3, Vector3};
use shared_types::earth::{self, OMEGA_E};
use shared_types::units::DEG_PER_HOUR;
use std::f64::consts::PI;

struct Series {
    t: Vec<f64>,
    phi: Vec<Vector3<f64>>,
    dv: Vec<Vector3<f64>>,
    dp: Vec<Vector3<f64>>,
}

fn run(err: NavCorrection, drift_b: Vector3<f64>, bias_b: Vector3<f64>, dt: f64, t_end: f64) -> Series {
    let truth = stationary_truth(&Matrix3::identity(), lat(), 0.5, 0.0);
    let mut nav = Integrator::new(IntegratorConfig::default(), err.corrupt(&truth));
    let mut s = Series { t: vec![], phi: vec![], dv: vec![], dp: vec![] };
    run_stationary(&mut nav, &truth, dt, t_end, &drift_b, &bias_b, |t, phi, dv, dp| {
        s.t.push(t);
        s.phi.push(*phi);
        s.dv.push(*dv);
        s.dp.push(*dp);
    });
    s
}

fn g() -> f64 {
    earth::gravity(lat(), 0.0)
}

#[test]
fn initial_tilt_gives_the_schuler_amplitude() {
    let phi0 = 1e-4;
    let ws = schuler_frequency(lat());
    let wf = OMEGA_E * lat().sin();
    let ts = 2.0 * PI / ws;
    let err = NavCorrection { phi_n: Vector3::new(phi0, 0.0, 0.0), ..Default::default() };
    let s = run(err, Vector3::zeros(), Vector3::zeros(), 0.05, ts);
    // Peak north velocity error at ≈ T_s/4: (g φ0/ω_s)·cos(ω_f T_s/4).
    let vmax = s.dv.iter().map(|v| v.y).fold(f64::MIN, f64::max);
    let expected = g() * phi0 / ws * (wf * ts / 4.0).cos();
    assert!((vmax / expected - 1.0).abs() < 0.01, "peak δv_N {vmax} vs {expected}");
    // Tilt at T_s/2: −φ0 cos(ω_f T_s/2).
    let phimin = s.phi.iter().map(|p| p.x).fold(f64::MAX, f64::min);
    let expected = -phi0 * (wf * ts / 2.0).cos();
    assert!((phimin / expected - 1.0).abs() < 0.01, "min φ_E {phimin} vs {expected}");
}

fn mean_errors(bias: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let ts = 2.0 * PI / schuler_frequency(lat());
    let s = run(NavCorrection::default(), Vector3::zeros(), bias, 0.05, 2.0 * ts);
    let n = s.t.len() as f64;
    (
        s.phi.iter().fold(Vector3::zeros(), |a, p| a + p) / n,
        s.dv.iter().fold(Vector3::zeros(), |a, v| a + v) / n,
    )
}

#[test]
fn north_accelerometer_bias_gives_mean_tilt_and_no_mean_velocity() {
    // b_N alone: the Schuler-averaged initial state is the equilibrium
    // (φ_E = −b_N/g, δL = b_N/g), so nothing but the Schuler oscillation moves.
    let b_n = -2e-3;
    let (mean, mean_v) = mean_errors(Vector3::new(0.0, b_n, 0.0));
    let expected = -b_n / g();
    assert!((mean.x / expected - 1.0).abs() < 0.01, "mean φ_E {} vs {expected}", mean.x);
    assert!(mean.y.abs() < 0.01 * expected.abs(), "mean φ_N {}", mean.y);
    // Schuler velocity amplitude b/ω_s ≈ 1.6 m/s; its mean over two periods is zero
    // but for the Foucault rotation of the oscillation into the east channel, of
    // relative size Ω sinφ/ω_s ≈ 5 % (the simulation gives 4.7 % east, 1.6 % north).
    let amp = b_n.abs() / schuler_frequency(lat());
    let foucault = OMEGA_E * lat().sin() / schuler_frequency(lat());
    assert!(mean_v.norm() < 1.2 * foucault * amp, "mean δv {mean_v}");
}

#[test]
fn east_accelerometer_bias_gives_mean_tilt_b_over_g() {
    // b_E: mean φ_N = +b_E/g. (It also excites the 24 h mode, since the equilibrium
    // heading error tanφ·b_E/g is not the initial one: no velocity check here.)
    let b_e = 1e-3;
    let (mean, _) = mean_errors(Vector3::new(b_e, 0.0, 0.0));
    let expected = b_e / g();
    assert!((mean.y / expected - 1.0).abs() < 0.01, "mean φ_N {} vs {expected}", mean.y);
    assert!(mean.x.abs() < 0.01 * expected, "mean φ_E {}", mean.x);
}

/// Compare a simulated series, Schuler-averaged, with a model at hourly points;
/// returns the largest difference relative to `scale`.
fn compare(t: &[f64], x: &[f64], model: impl Fn(f64) -> f64, window: usize, scale: f64) -> f64 {
    let mut worst = 0.0_f64;
    let mut i = window;
    while i + window / 2 < t.len() {
        let d = (centred_mean(x, i, window) - model(t[i])).abs() / scale;
        worst = worst.max(d);
        i += window;
    }
    worst
}

#[test]
fn east_gyro_drift_gives_the_long_period_heading_error() {
    let eps_e = 0.01 * DEG_PER_HOUR;
    let (dt, hours) = (0.1, 13.0);
    let s =
        run(NavCorrection::default(), Vector3::new(eps_e, 0.0, 0.0), Vector3::zeros(), dt, hours * 3600.0);
    let c = lat().cos();
    let ts = 2.0 * PI / schuler_frequency(lat());
    let window = (ts / dt).round() as usize;
    let sinc = (OMEGA_E * ts / 2.0).sin() / (OMEGA_E * ts / 2.0);
    let amp = eps_e / (OMEGA_E * c);
    // Heading error δK = φ_U = −ε_E/(Ω cosφ)(1 − cos Ωt), peak −2ε_E/(Ω cosφ) at 12 h.
    let model = |t: f64| -amp * (1.0 - (OMEGA_E * t).cos() * sinc);
    let phi_u: Vec<f64> = s.phi.iter().map(|p| p.z).collect();
    let worst = compare(&s.t, &phi_u, model, window, 2.0 * amp);
    assert!(worst < 0.01, "heading error differs from the closed form by {:.2} % of its peak", worst * 100.0);
}

#[test]
fn north_and_up_gyro_drift_give_east_position_growth() {
    let (eps_n, eps_u) = (0.01 * DEG_PER_HOUR, 0.005 * DEG_PER_HOUR);
    let (dt, hours) = (0.1, 13.0);
    let s =
        run(NavCorrection::default(), Vector3::new(0.0, eps_n, eps_u), Vector3::zeros(), dt, hours * 3600.0);
    let (sn, c) = lat().sin_cos();
    let r_n = earth::radii(lat()).prime_vertical;
    let ts = 2.0 * PI / schuler_frequency(lat());
    let window = (ts / dt).round() as usize;
    let sinc = (OMEGA_E * ts / 2.0).sin() / (OMEGA_E * ts / 2.0);
    let k = sn * eps_n - c * eps_u;
    let east =
        |t: f64| r_n * (c * (c * eps_n + sn * eps_u) * t + sn * k * (OMEGA_E * t).sin() * sinc / OMEGA_E);
    let e: Vec<f64> = s.dp.iter().map(|p| p.x).collect();
    let scale = east(hours * 3600.0).abs();
    let worst = compare(&s.t, &e, east, window, scale);
    assert!(
        worst < 0.01,
        "east error differs from the closed form by {:.2} % of its final value",
        worst * 100.0
    );
    // Heading error φ_U = (tanφ ε_N − ε_U) sin(Ωt)/Ω.
    let a = (lat().tan() * eps_n - eps_u) / OMEGA_E;
    let phi_u: Vec<f64> = s.phi.iter().map(|p| p.z).collect();
    let worst = compare(&s.t, &phi_u, |t| a * (OMEGA_E * t).sin() * sinc, window, a.abs());
    assert!(worst < 0.01, "heading error differs from the closed form by {:.2} % of its peak", worst * 100.0);
}
