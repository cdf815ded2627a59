//! Vertical channel: free (unstable) and damped (third-order loop, gains in
//! `VerticalDamping`), stationary IMU with a vertical accelerometer bias.

use crate::common::*;
use integrator::{Integrator, IntegratorConfig, NavCorrection, VerticalChannel, VerticalDamping};
use nalgebra::{Matrix3, Vector3};
use shared_types::earth;

fn run(
    vertical: VerticalChannel,
    bias_up: f64,
    t_end: f64,
    h_ref: Option<Option<f64>>,
) -> (Vec<f64>, Integrator) {
    let truth = stationary_truth(&Matrix3::identity(), lat(), 0.0, 0.0);
    let mut nav = Integrator::new(IntegratorConfig { vertical, ..Default::default() }, truth);
    if let Some(r) = h_ref {
        nav.set_height_reference(r);
    }
    let mut h = Vec::new();
    let z = Vector3::zeros();
    run_stationary(&mut nav, &truth, 0.05, t_end, &z, &Vector3::new(0.0, 0.0, bias_up), |_, _, _, dp| {
        h.push(dp.z)
    });
    (h, nav)
}

#[test]
fn free_channel_diverges_as_cosh() {
    // δḧ = k_g δh + b with k_g = −∂γ/∂h (≈ 2g/R): δh = b/k_g (cosh(√k_g t) − 1)
    // (Titterton & Weston §3.5.3). k_g by finite differences of the WGS-84 model.
    let b = 1e-4;
    let kg = (earth::gravity(lat(), -10.0) - earth::gravity(lat(), 10.0)) / 20.0;
    let t = 3600.0;
    let (h, _) = run(VerticalChannel::Free, b, t, None);
    let expected = b / kg * ((kg.sqrt() * t).cosh() - 1.0);
    let got = *h.last().unwrap_or(&f64::NAN);
    assert!((got / expected - 1.0).abs() < 0.01, "δh {got} vs {expected} m");
}

#[test]
fn damped_channel_absorbs_a_vertical_bias() {
    // Triple pole at −1/τ and an integrator of the height error: a constant bias
    // leaves no steady error; the transient peak is of order b τ² and decays as
    // (t/τ)² e^(−t/τ). After 30 τ: below 1 mm, and δa has converged to b.
    let b = 1e-3;
    let tau = 50.0;
    let d = VerticalDamping { h_ref: 0.0, time_constant_s: tau };
    let (h, nav) = run(VerticalChannel::Damped(d), b, 30.0 * tau, None);
    let peak = h.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    assert!(peak > 0.1 * b * tau * tau && peak < 2.0 * b * tau * tau, "peak {peak} m");
    assert!(h.last().is_some_and(|x| x.abs() < 1e-3), "final {:?} m", h.last());
    assert!((nav.vertical_accel_error() - b).abs() < 1e-6, "δa {}", nav.vertical_accel_error());
}

#[test]
fn height_reference_is_followed_and_can_be_withdrawn() {
    let d = VerticalDamping { h_ref: 0.0, time_constant_s: 20.0 };
    // New reference 5 m: the height converges to it (no bias, no steady error).
    let (h, _) = run(VerticalChannel::Damped(d), 0.0, 1200.0, Some(Some(5.0)));
    assert!(h.last().is_some_and(|x| (x - 5.0).abs() < 1e-3), "final {:?}", h.last());
    // Withdrawn reference with an initial height error: the loop stops pulling,
    // the channel behaves as free over a short span (height error stays ~1 m).
    let truth = stationary_truth(&Matrix3::identity(), lat(), 0.0, 0.0);
    let err = NavCorrection { d_h: 1.0, ..Default::default() };
    let mut nav = Integrator::new(
        IntegratorConfig { vertical: VerticalChannel::Damped(d), ..Default::default() },
        err.corrupt(&truth),
    );
    nav.set_height_reference(None);
    let z = Vector3::zeros();
    run_stationary(&mut nav, &truth, 0.05, 60.0, &z, &z, |_, _, _, _| {});
    // Free: δh = cosh(√k_g t) ≈ 1 + k_g t²/2 = 1.006 m at 60 s.
    assert!((nav.solution().h - 1.0).abs() < 0.01, "h {}", nav.solution().h);
}
